"""``python -m rmp.app``: the app (`rmp.app.main`)."""

import sys

from rmp.app.main import main

sys.exit(main(prog="python -m rmp.app"))
