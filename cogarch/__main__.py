"""``python -m cogarch``: the same as the ``cogarch`` command."""

import sys

from cogarch.cli import main

# Guarded so that importing the module (the API reference generator walks every module) does
# not run the command.
if __name__ == "__main__":
    sys.exit(main())
