"""The app's front door: its arguments, and which of the two runs it starts.

    rmp app [--host 127.0.0.1] [--port 8080] [--robot FILE.toml] [--obstacles FILE.toml] [--out out]
    rmp app --headless --start X Y A0 --goal X Y A1 [the task flags of `rmp plan`]
            --screenshot OUT.png|OUT.svg [--scale 1|2|3] [--no-mechanism] [--json [OUT.json]]

The same as ``python -m rmp.app`` and, in a checkout, ``python app.py``. It starts `rmp.app.serve` (the
interactive app) or `rmp.app.headless` (the scripted mode); the package's docstring gives the layout.
"""

from __future__ import annotations

import argparse
import sys

from rmp.app.headless import run_headless
from rmp.app.serve import serve
from rmp.cli.args import OneLineParser, integer, protect_negative
from rmp.cli.task_args import add_task_args
from rmp.errors import InvalidParameter
from rmp.io.guard import run_guarded

PORTS = (1, 65535)
SCREENSHOT_ONLY = ("width", "height", "browser", "scale", "no_mechanism")  # flags that shape the screenshot alone
INTERACTIVE_ONLY = ("host", "port")  # --headless serves on a free local port


class AppParser(OneLineParser):
    """The app's parser: also knows which flags apply only with --headless."""

    headless_only: tuple[str, ...] = ()  # the dests of the --headless group's flags (set by `build_parser`)


def build_parser(prog: str = "app.py") -> AppParser:
    p = AppParser(prog=prog, description="rmp planner app (viser GUI, or --headless).")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=integer, default=8080, help=f"port in {PORTS[0]}..{PORTS[1]} (default 8080)")
    p.add_argument("--estimator", default="first-order", help="first-order (default) or ann")
    p.add_argument(
        "--ann",
        metavar="FILE.pt",
        help="with --estimator ann: a metamodel trained for the robot by rmp train --robot (default: the shipped "
        "one, the paper robot's)",
    )
    p.add_argument("--robot", metavar="FILE.toml", help="the robot (default: the paper's, assets/robots/paper.toml)")
    p.add_argument(
        "--obstacles",
        metavar="FILE.toml",
        help="obstacles of the work cell ([[circle]] center, radius; [[polygon]] points [m]; for a spatial robot "
        "[[sphere]] center, radius and [[box]] center, size, rotation_deg), drawn grey and "
        "avoided by every plan (default: none)",
    )
    p.add_argument("--out", default="out", help="folder for server-side exports (default out/)")
    h = p.add_argument_group("headless scripted mode")
    h.add_argument("--headless", action="store_true", help="plan without a GUI and write the outputs below")
    add_task_args(h, required=False)  # the same task arguments as `rmp plan`
    h.add_argument("--verify", action="store_true", help="Monte Carlo P_F at every point (into --json)")
    h.add_argument(
        "--map",
        choices=("failure", "conditioning"),
        default="failure",
        help="map in the screenshot and the HTML scene (default failure)",
    )
    h.add_argument(
        "--screenshot",
        metavar="OUT.png|OUT.svg",
        help="picture cropped to the map and path with legend and caption: .png rendered by headless "
        "Chromium, .svg drawn as vectors (no browser)",
    )
    h.add_argument(
        "--scale", type=integer, default=1, help="PNG screenshot at 1, 2 or 3 times --width x --height (default 1)"
    )
    h.add_argument(
        "--no-mechanism",
        action="store_true",
        help="leave the mechanism out of the screenshot (default: drawn at the start)",
    )
    h.add_argument("--width", type=integer, default=1200, help="screenshot width [px] (default 1200)")
    h.add_argument("--height", type=integer, default=900, help="screenshot height [px] (default 900)")
    h.add_argument(
        "--json",
        metavar="OUT.json",
        nargs="?",
        const="-",
        help="the plan, as `rmp plan --json` writes it: into OUT.json, or alone (or -) on stdout",
    )
    h.add_argument("--export-html", metavar="OUT.html", help="the scene as a standalone HTML file")
    h.add_argument("--browser", metavar="PATH", help="Chromium executable (default /usr/bin/chromium)")
    h.add_argument("--force", action="store_true", help="replace existing output files")
    p.headless_only = tuple(a.dest for a in h._group_actions if a.dest != "headless")
    return p


def check_flags(args: argparse.Namespace, argv: list[str]) -> None:
    """InvalidParameter (one line, naming the flag) for a port outside PORTS or a flag given where it does not
    apply (the command line is parsed again with every default suppressed: what is left was typed)."""
    if not PORTS[0] <= args.port <= PORTS[1]:
        raise InvalidParameter(f"--port must be in {PORTS[0]}..{PORTS[1]}, got {args.port}")
    parser = build_parser()
    flag = {a.dest: a.option_strings[0] for a in parser._actions}
    for a in parser._actions:
        a.default = argparse.SUPPRESS
    given = set(vars(parser.parse_args(argv)))
    if not args.headless:
        for dest in (d for d in parser.headless_only if d in given):
            raise InvalidParameter(f"{flag[dest]} applies only with --headless")
        return
    for dest in (d for d in INTERACTIVE_ONLY if d in given):
        raise InvalidParameter(
            f"{flag[dest]} applies only to the interactive app; --headless serves on a free local port"
        )
    for dest in (d for d in SCREENSHOT_ONLY if d in given and not args.screenshot):
        raise InvalidParameter(f"{flag[dest]} applies only with --screenshot")
    if "map" in given and not (args.screenshot or args.export_html):
        raise InvalidParameter("--map applies only with --screenshot or --export-html")


def main(argv: list[str] | None = None, prog: str = "app.py") -> int:
    """Run the app with `argv` (default: sys.argv[1:]); `prog` names it in messages. Returns the exit code."""

    def body(argv_list: list[str]) -> int:
        argv_list = protect_negative(argv_list)
        args = build_parser(prog).parse_args(argv_list)
        args.prog = prog  # the name its messages carry
        check_flags(args, argv_list)
        if args.headless:
            if args.start is None or args.goal is None:
                raise InvalidParameter("--headless needs --start X Y A0 and --goal X Y A1")
            return run_headless(args)
        return serve(args)

    return run_guarded(prog, list(sys.argv[1:] if argv is None else argv), body)
