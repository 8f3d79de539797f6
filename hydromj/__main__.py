"""``python -m hydromj``: the command line, as the ``hydromj`` script."""

import sys

from hydromj.cli import main

sys.exit(main())
