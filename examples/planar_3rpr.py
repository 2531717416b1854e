"""A planar 3RPR: P_F at a pose, a reliable plan and its whole-path check.

Loads assets/robots/3rpr.toml, estimates P_F at the task's endpoints by Monte Carlo, plans the detour around its
stroke notches, (-0.23, -0.05, 0) -> (-0.06, -0.12, 0), with the graph planner, checks the whole path against the
Reliable CICN and writes the figure into --out.

    .venv/bin/python examples/planar_3rpr.py [--samples N] [--seed S] [--quick]

Its failure map is not shipped: the first run builds it (about 20 s on 2 idle cores, 90 s on a shared machine) and
caches it (~/.cache/rmp, or $RMP_CACHE); the next runs take a few seconds, so --quick only shrinks the Monte Carlo.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from pathlib import Path

import rmp
from rmp.reliability.intervals import ci95, fmt_p

ROOT = Path(__file__).resolve().parents[1]
START = (-0.23, -0.05, 0.0)  # [m, m, rad]
GOAL = (-0.06, -0.12, 0.0)


def main(argv: list[str] | None = None) -> None:
    """Parse the options, evaluate the endpoints, build or load the map, plan, check and plot."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", type=Path, default=ROOT / "assets" / "robots" / "3rpr.toml", help="robot TOML file")
    ap.add_argument("--samples", type=int, help="n_s of each Monte Carlo (default 40,000; quick 10,000)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the planner and the Monte Carlo")
    ap.add_argument("--quick", action="store_true", help="small settings (also RMP_EXAMPLES_QUICK=1)")
    ap.add_argument("--out", type=Path, default=Path("out/examples"), help="output folder (created)")
    a = ap.parse_args(argv)
    quick = a.quick or os.environ.get("RMP_EXAMPLES_QUICK") == "1"
    samples = a.samples or (10_000 if quick else 40_000)

    robot = rmp.load_robot(a.robot)
    est = rmp.monte_carlo(robot, [START, GOAL], samples=samples, seed=a.seed)
    print(f"{robot.name} ({robot.hash}), CICN {robot.cicn:g}, Monte Carlo n_s = {samples:,}")
    for (x, y, alpha), icn, p_f, ci in zip(est.poses, est.icn, est.p_f, est.p_f_ci95):
        print(
            f"pose ({x:+.4f}, {y:+.4f}) m, alpha {math.degrees(alpha):+.1f} deg: ICN {icn:.4f}, "
            f"P_F {fmt_p(float(p_f), ci)}"
        )

    t0, built = time.perf_counter(), []
    fmap = rmp.failure_map(robot, progress=lambda done, total: built.append(done))
    print(f"map: {'built and cached' if built else 'from the cache'} in {time.perf_counter() - t0:.1f} s")
    t0 = time.perf_counter()
    result = rmp.plan(robot, START, GOAL, planner="graph", seed=a.seed, fmap=fmap)
    print(
        f"plan: {len(result.waypoints)} waypoints, length {result.path_length:.4f} m, "
        f"in {time.perf_counter() - t0:.1f} s"
    )
    report = rmp.check_path(robot, result.waypoints, threshold="reliable", samples=samples, seed=a.seed)
    mc = report.mc
    print(f"feasible: {report.feasible}; min ICN {report.min_icn:.4f} (Reliable CICN {report.threshold:.4f})")
    print(f"P_F(path): {fmt_p(mc.p_f_path, ci95(mc.p_f_path, mc.n_samples))} (Monte Carlo, n_s = {mc.n_samples:,})")

    a.out.mkdir(parents=True, exist_ok=True)
    print(f"wrote {rmp.plot_plan(fmap, result, a.out / 'planar_3rpr.png')}")


if __name__ == "__main__":
    main()
