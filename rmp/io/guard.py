"""The one-line failure guard below both front doors (the `rmp` CLI and `app.py`) and the session.

Every failure becomes one line on stderr and an exit code: 2 for bad input, files, memory or the
environment (and a task no plan can meet, e.g. a ``--max-p-f-path`` no plan reaches: nothing is delivered), 1 for a
bug. ``--debug`` or ``RMP_DEBUG=1`` shows the traceback. A command that delivers a result that fails its own check
exits `EXIT_FAILS_CHECK` (3), with one line on stderr saying what fails and where, its outputs still written: a
plan that fails its final check (a collision, a point at or below the threshold, P_bar_F over EPS; the JSON says
``feasible: false``), or a subset-simulation estimate that stopped above its target CoV (``target_reached: false``).
"""

from __future__ import annotations

import os
import sys
import traceback
import warnings
import zipfile
from collections.abc import Callable, Sequence

from rmp.errors import RmpError
from rmp.io.quoting import escape

EXIT_FAILS_CHECK = 3  # planned, but the plan fails its own final check

DEBUG_WORDS = ("1", "true", "yes", "on")  # RMP_DEBUG values that show tracebacks (any case); all others do not


def debug_enabled(argv: Sequence[str]) -> bool:
    """--debug, or RMP_DEBUG set to 1, true, yes or on (``RMP_DEBUG=false``, ``0``, ``no``, ``off``: no traceback)."""
    return "--debug" in argv or os.environ.get("RMP_DEBUG", "").strip().lower() in DEBUG_WORDS


def describe_failure(exc: BaseException) -> tuple[str, int]:
    """(one line, exit code) for a failure: 2 for bad input, files, memory or the environment, 1 for a bug.
    Control characters of whatever the message quotes (a file name with a newline) are escaped."""
    line, code = _describe(exc)
    return escape(line), code


def _describe(exc: BaseException) -> tuple[str, int]:
    if isinstance(exc, RmpError):
        return str(exc), 2
    if isinstance(exc, MemoryError):
        return "out of memory; ask for fewer samples, poses, generations or a coarser resolution", 2
    if isinstance(exc, OSError):
        where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        said = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        return f"{exc.strerror or said}{where}", 2  # no strerror (a library's OSError): its own words
    if isinstance(exc, (zipfile.BadZipFile, UnicodeDecodeError, ValueError)):
        return f"{type(exc).__name__}: {exc}".splitlines()[0], 2
    if isinstance(exc, RuntimeError) and "cache" in str(exc).lower():  # numba's cache folder
        return (
            f"the numba cache cannot be used ({str(exc).splitlines()[0]}); set NUMBA_CACHE_DIR to a folder "
            "you can write"
        ), 2
    return (
        f"internal error (a bug): {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}; "
        "rerun with --debug for the traceback",
        1,
    )


def run_guarded(prog: str, argv: Sequence[str], body: Callable[[list[str]], int]) -> int:
    """Run a command body; every failure becomes one line on stderr (the traceback with --debug / RMP_DEBUG=1)."""
    debug = debug_enabled(list(argv))
    argv = [a for a in argv if a != "--debug"]
    if not debug:
        warnings.simplefilter("ignore")  # library warnings would break the one-line contract
    try:
        return int(body(argv) or 0)
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except SystemExit as exc:  # argparse --help / --version
        return int(exc.code or 0) if isinstance(exc.code, int) else 0
    except BaseException as exc:  # noqa: BLE001 - this is the one place that turns failures into one line
        if debug:
            traceback.print_exc()
        line, code = describe_failure(exc)
        print(f"{prog}: error: {line}", file=sys.stderr)
        return code
