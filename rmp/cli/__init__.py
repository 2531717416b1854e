"""The ``rmp`` command: the headless scripted mode, and ``rmp app``.

One module per command or family (`evaluate`, `estimates`, `maps`, `assets_cmd`, `plan`, `check_path`,
`reproduce`, `tolerances`, `cache_cmd`), listed with their help in `commands`; shared argument types in `args`,
the task's arguments in `task_args`, inputs in `inputs`, printing in `fmt`. Every failure becomes one line on
stderr and exit 2 (`rmp.io.guard`). ``rmp CMD`` imports only CMD's module: ``rmp --help`` and a plan on a
cached field start fast.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence

from rmp import __version__
from rmp.cli.args import OneLineParser, protect_negative
from rmp.cli.commands import COMMANDS
from rmp.io.guard import run_guarded


def build_parser(command: str | None = None, *, every: bool = True) -> OneLineParser:
    """The `rmp` parser. With `command` (a name of `COMMANDS`) only that command's module is imported and
    registers its full parser, the others listed by name and help; without it, every command is full
    (`every`, for tests and docs) or only listed (``rmp --help``)."""
    parser = OneLineParser(
        prog="rmp",
        description="Reliable motion planning for parallel manipulators.",
        epilog="Any failure prints one line; add --debug (or set RMP_DEBUG=1) to see the traceback.",
    )
    parser.add_argument("--version", action="version", version=f"rmp {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    if command is not None:
        full = {COMMANDS[command][0]}
    else:
        full = {m for m, _ in COMMANDS.values()} if every else set()
    for module in dict.fromkeys(m for m, _ in COMMANDS.values()):
        if module in full and module != "app":
            mod = importlib.import_module(f"rmp.cli.{module}")
            mod.register(sub, main) if module == "assets_cmd" else mod.register(sub)
    for name, (_, text) in COMMANDS.items():
        if name not in sub.choices:  # listed only (or `rmp app`, whose flags are the app's own)
            sub.add_parser(name, help=text, add_help=False)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run `rmp` with `argv` (default: sys.argv[1:]); returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["app"]:  # the app's own front door and flags (`rmp app --help`)
        from rmp.app.main import main as app_main

        return app_main(argv[1:], prog="rmp app")

    def body(args_list: list[str]) -> int:
        command = next((a for a in args_list if not a.startswith("-")), None)
        known = command if command in COMMANDS else None
        args = build_parser(known, every=False).parse_args(protect_negative(args_list))
        return args.func(args)

    return run_guarded("rmp", argv, body)
