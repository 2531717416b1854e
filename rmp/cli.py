"""The ``rmp`` command: the headless scripted mode.

Every command turns an `RmpError` (bad input, bad file) into one line on stderr and exit 2.
Numbers may be written as expressions (``pi/6``, ``-pi/12``).
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import sys
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from rmp import __version__
from rmp.errors import InvalidParameter, InvalidPose, RmpError
from rmp.numbers import parse_number

_NEG = re.compile(r"^-(\d|\.|\(|pi|e\b|tau)")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2
        raise InvalidParameter(f"{self.prog}: {message}")


def number(text: str) -> float:
    return parse_number(text)


def integer(text: str) -> int:
    v = parse_number(text)
    if v != int(v):
        raise InvalidParameter(f"not an integer: {text!r}")
    return int(v)


def read_poses_csv(path: str | Path) -> np.ndarray:
    """Poses from a CSV with header ``x,y,alpha`` (angles in radians), (N, 3)."""
    p = Path(path)
    if not p.is_file():
        raise InvalidParameter(f"poses file not found: {p}")
    with p.open(newline="") as f:
        reader = csv.DictReader(f)
        cols = [c.strip() for c in (reader.fieldnames or [])]
        if cols[:3] != ["x", "y", "alpha"]:
            raise InvalidParameter(f"{p}: header must be x,y,alpha, got {','.join(cols) or 'nothing'}")
        rows = []
        for n, row in enumerate(reader, start=2):
            try:
                rows.append([parse_number(row[k]) for k in reader.fieldnames[:3]])
            except (RmpError, TypeError):
                raise InvalidPose(f"{p}:{n}: bad pose row {list(row.values())}") from None
    if not rows:
        raise InvalidParameter(f"{p}: no poses")
    return np.asarray(rows)


def collect_poses(args: argparse.Namespace) -> np.ndarray:
    poses = [list(p) for p in (args.pose or [])]
    out = np.asarray(poses, float).reshape(-1, 3)
    if args.poses_file:
        out = np.vstack([out, read_poses_csv(args.poses_file)])
    if len(out) == 0:
        raise InvalidParameter("give at least one --pose X Y ALPHA or a --poses-file")
    from rmp.manipulator import as_poses

    return as_poses(out)


def _add_pose_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--pose", nargs=3, type=number, action="append", metavar=("X", "Y", "ALPHA"),
                   help="a pose: x [m], y [m], alpha [rad]; repeatable")
    p.add_argument("--poses-file", metavar="FILE.csv", help="CSV with header x,y,alpha")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def _fmt_table(rows: list[dict], cols: Sequence[str]) -> str:
    def f(v):
        return ("yes" if v else "no") if isinstance(v, bool) else f"{v:.6g}" if isinstance(v, float) else str(v)

    cells = [[f(r[c]) for c in cols] for r in rows]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(cols)]
    lines = ["  ".join(c.rjust(w) for c, w in zip(cols, widths))]
    lines += ["  ".join(v.rjust(w) for v, w in zip(row, widths)) for row in cells]
    return "\n".join(lines)


def cmd_evaluate(args: argparse.Namespace) -> int:
    from rmp.manipulator import PAPER
    from rmp.reliability import monte_carlo

    est = monte_carlo(PAPER, collect_poses(args), n_samples=args.samples, cicn=args.cicn, seed=args.seed,
                      method=args.method, backend=args.backend)
    rows = est.rows()
    if args.json:
        print(json.dumps({"cicn": est.cicn, "n_samples": est.n_samples, "seed": est.seed,
                          "method": est.method, "poses": rows}, indent=2))
    else:
        for r, se in zip(rows, est.se_count):
            r["se_count"] = float(se)
        print(f"Monte Carlo: n_s = {est.n_samples}, seed = {est.seed}, CICN = {est.cicn}, p_f by {est.method} "
              f"(eq. 6 applied)")
        print(_fmt_table(rows, ["x", "y", "alpha", "in_workspace", "icn", "p_ws", "p_icn", "p_f", "p_f_count",
                                "se_count", "p_f_gaussian", "icn_mean", "icn_std"]))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="rmp", description="Reliable motion planning for a 3RRR parallel manipulator.")
    parser.add_argument("--version", action="version", version=f"rmp {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("evaluate", help="Monte Carlo failure probabilities of given poses")
    _add_pose_args(p)
    p.add_argument("--samples", type=integer, default=40_000, help="n_s, samples per pose (default 40000)")
    p.add_argument("--cicn", type=number, default=0.1, help="critical ICN (default 0.1)")
    p.add_argument("--seed", type=integer, default=0, help="random seed (default 0)")
    p.add_argument("--method", choices=("count", "gaussian"), default="count",
                   help="estimate reported as p_f (default count)")
    p.add_argument("--backend", choices=("auto", "numba", "torch"), default="auto",
                   help="Monte Carlo carrier: numba (CPU), torch (CUDA when present); auto picks")
    p.set_defaults(func=cmd_evaluate)

    for register in _EXTRA_COMMANDS:
        register(sub)
    return parser


_EXTRA_COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = []


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    # "-pi/6" would look like an option to argparse; a leading space keeps it a value.
    argv = [" " + a if _NEG.match(a) else a for a in argv]
    try:
        args = build_parser().parse_args(argv)
        return int(args.func(args) or 0)
    except RmpError as exc:
        print(f"rmp: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("rmp: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
