"""rmp app: plan reliable motions of a parallel robot in the browser (viser), or headless.

    python app.py [--host 127.0.0.1] [--port 8080] [--robot FILE.toml] [--obstacles FILE.toml] [--out out]
    python app.py --headless --start X Y A0 --goal X Y A1 [the task flags of `rmp plan`]
                  --screenshot OUT.png|OUT.svg [--scale 1|2|3] [--no-mechanism] [--json [OUT.json]]

A thin alias, in a checkout, of `rmp app` (installed with the package) and ``python -m rmp.app``: the front
door itself is `rmp.app.main`. `python app.py --help` lists every flag.
"""

import sys

from rmp.app.main import build_parser, check_flags, main

__all__ = ["build_parser", "check_flags", "main"]

if __name__ == "__main__":
    sys.exit(main())
