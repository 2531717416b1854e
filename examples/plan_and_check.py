"""Plan the paper's task 1 and check the whole path.

Plans task 1 of the paper's 3RRR with the graph planner (reliable strategy), checks the whole motion against the
Reliable CICN with a Monte Carlo P_F(path) (`rmp.check_path`), prints feasibility, min ICN and P_F(path) with its
exact 95 % interval, and writes the figure and the check's JSON into --out.

    .venv/bin/python examples/plan_and_check.py [--samples N] [--max-p-f EPS] [--seed S] [--quick]
"""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path

import rmp
from rmp.reliability.intervals import ci95, fmt_p

START = (-0.045, 0.215, math.pi / 6)  # task 1 [m, m, rad]
GOAL = (0.14, -0.18, math.pi / 6)


def main(argv: list[str] | None = None) -> None:
    """Parse the options, plan, check the path, print the result and write the figure and JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, help="n_s of the whole-path Monte Carlo (default 40,000; quick 10,000)")
    ap.add_argument("--max-p-f", type=float, default=0.001, help="EPS of the chance constraint P_bar_F <= EPS")
    ap.add_argument("--seed", type=int, default=0, help="seed of the planner and the Monte Carlo")
    ap.add_argument("--quick", action="store_true", help="small settings (also RMP_EXAMPLES_QUICK=1)")
    ap.add_argument("--out", type=Path, default=Path("out/examples"), help="output folder (created)")
    a = ap.parse_args(argv)
    quick = a.quick or os.environ.get("RMP_EXAMPLES_QUICK") == "1"
    samples = a.samples or (10_000 if quick else 40_000)

    robot = rmp.load_robot()
    fmap = rmp.failure_map(robot)
    result = rmp.plan(
        robot, START, GOAL, planner="graph", strategy="reliable", seed=a.seed, max_p_f=a.max_p_f, fmap=fmap
    )
    report = rmp.check_path(
        robot, result.waypoints, threshold="reliable", max_p_f=a.max_p_f, samples=samples, seed=a.seed
    )

    mc = report.mc
    print(f"plan: {len(result.waypoints)} waypoints, length {result.path_length:.4f} m ({result.planner} planner)")
    print(
        f"feasible: {report.feasible} (ICN above the Reliable CICN {report.threshold:.4f}, "
        f"P_bar_F <= {a.max_p_f:g} along the whole path)"
    )
    print(f"min ICN: {report.min_icn:.4f}; max P_bar_F (first-order): {report.max_p_f:.3g}")
    print(f"P_F(path): {fmt_p(mc.p_f_path, ci95(mc.p_f_path, mc.n_samples))} (Monte Carlo, n_s = {mc.n_samples:,})")
    for v in report.violations():
        print(f"  violation: {v}")

    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "plan_and_check.json").write_text(json.dumps(report.to_dict(), indent=2))
    print(f"wrote {a.out / 'plan_and_check.json'}")
    print(f"wrote {rmp.plot_plan(fmap, result, a.out / 'plan_and_check.png')}")


if __name__ == "__main__":
    main()
