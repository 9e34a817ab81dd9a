"""``python -m cogarch``: the same as the ``cogarch`` command."""

import sys

from cogarch.cli import main

sys.exit(main())
