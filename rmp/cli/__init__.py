"""The ``rmp`` command: the headless scripted mode.

One module per command or family (`evaluate`, `estimates`, `maps`, `assets_cmd`, `plan`, `check_path`,
`reproduce`, `tolerances`, `cache_cmd`); shared argument types in `args`, the task's arguments in `task_args`,
inputs in `inputs`, printing in `fmt`. Every failure becomes one line on stderr and exit 2 (`rmp.guard`).
"""

from __future__ import annotations

import sys
from typing import Sequence

from rmp import __version__
from rmp.cli import assets_cmd, cache_cmd, check_path, estimates, evaluate, maps, plan, reproduce, tolerances
from rmp.cli.args import OneLineParser, integer, number, protect_negative, seed_value  # noqa: F401  (app.py)
from rmp.progress import robot_map  # noqa: F401  (re-exported)
from rmp.cli.task_args import add_task_args, check_task_flags  # noqa: F401  (app.py)
from rmp.guard import run_guarded  # noqa: F401  (app.py)


def build_parser() -> OneLineParser:
    """The `rmp` parser with every command."""
    parser = OneLineParser(prog="rmp", description="Reliable motion planning for parallel manipulators.",
                           epilog="Any failure prints one line; add --debug (or set RMP_DEBUG=1) to see the "
                                  "traceback.")
    parser.add_argument("--version", action="version", version=f"rmp {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    evaluate.register(sub)
    maps.register(sub)
    estimates.register(sub)
    assets_cmd.register(sub, main)
    plan.register(sub)
    check_path.register(sub)
    reproduce.register(sub)
    tolerances.register(sub)
    cache_cmd.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run `rmp` with `argv` (default: sys.argv[1:]); returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)

    def body(args_list: list[str]) -> int:
        args = build_parser().parse_args(protect_negative(args_list))
        return args.func(args)

    return run_guarded("rmp", argv, body)
