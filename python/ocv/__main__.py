"""``python -m ocv ARGS``: the ``ocv`` command line (``ocv --help``), with ``--ray``."""

import sys

from . import main

sys.exit(main())
