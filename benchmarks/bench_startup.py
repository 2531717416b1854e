"""Start-up of the front door: `import rmp`, `rmp --help` and a warm `rmp plan` (cached field), whole processes.

Baseline in the same run: the parser with every command registered (`build_parser()`, what `rmp --help` did before
commands were imported on demand), and `import rmp` followed by the library's heavy imports (what an eager public
face would cost). Each figure is the median of `--repeat` fresh processes.

    .venv/bin/python benchmarks/bench_startup.py [--repeat 5] [--json docs/bench_startup.json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

TASK1 = ["--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/6"]
CASES = {  # name -> (argv after the interpreter, what it stands for)
    "import rmp": (["-c", "import rmp"], "the public face, names imported on first use"),
    "import rmp + heavy (baseline)": (
        ["-c", "import rmp, rmp.planning.run, rmp.paths.check, rmp.report.plots, scipy.stats, torch"],
        "an eager public face: planners, plots, scipy.stats, torch",
    ),
    "rmp --help": (["-m", "rmp.cli", "--help"], "the commands listed from their table"),
    "rmp --help, every command imported (baseline)": (
        ["-c", "from rmp.cli import build_parser; build_parser().format_help()"],
        "every command module imported to build the parser",
    ),
    "rmp plan, warm": (["-m", "rmp.cli", "plan", *TASK1], "the graph planner on the cached field"),
}


def timed(argv: list[str], repeat: int) -> float:
    """Median wall time [s] of `repeat` fresh processes running `python argv`."""
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run([sys.executable, *argv], check=True, capture_output=True)
        out.append(time.perf_counter() - t)
    return statistics.median(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="processes per case (default 5)")
    ap.add_argument("--json", type=Path, help="write the figures here")
    args = ap.parse_args()
    timed(CASES["rmp plan, warm"][0], 1)  # the field and the kernels cached
    rows = {name: timed(argv, args.repeat) for name, (argv, _) in CASES.items()}
    rows["ratio import (baseline / rmp)"] = rows["import rmp + heavy (baseline)"] / rows["import rmp"]
    rows["ratio --help (baseline / rmp)"] = rows["rmp --help, every command imported (baseline)"] / rows["rmp --help"]
    for name, v in rows.items():
        print(f"{name:48s} {v:8.3f}" + ("" if name.startswith("ratio") else " s"))
    if args.json:
        args.json.write_text(json.dumps({"repeat": args.repeat, "seconds": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
