"""``python -m rmp.cli``."""

import sys

from rmp.cli import main

sys.exit(main())
