"""cogarch: a PDDL-driven layered cognitive architecture for social robots."""

import logging

__version__ = "0.1.0"

# A library leaves the console to the application: components' log lines (Component.log)
# reach Python's logging only where the application configured a handler.
logging.getLogger("cogarch").addHandler(logging.NullHandler())
