"""Plan the paper's task 1 around obstacles and report the clearance along the path.

Plans task 1 of the paper's 3RRR with the fixtures of docs/obstacles_example.toml (`rmp.load_obstacles`), checks
the whole path with them (`rmp.check_path(..., obstacles=...)`), prints the clearance between the mechanism (links
as capsules of the robot's link radius) and the obstacles along it, and writes the figure into --out.

    .venv/bin/python examples/obstacles.py [--obstacles FILE.toml] [--samples N] [--seed S] [--quick]
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

import numpy as np

import rmp
from rmp.reliability.intervals import ci95, fmt_p

ROOT = Path(__file__).resolve().parents[1]
START = (-0.045, 0.215, math.pi / 6)  # task 1 [m, m, rad]
GOAL = (0.14, -0.18, math.pi / 6)


def main(argv: list[str] | None = None) -> None:
    """Parse the options, plan with and without the obstacles, check the path and print its clearance."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--obstacles", type=Path, default=ROOT / "docs" / "obstacles_example.toml", help="obstacle TOML")
    ap.add_argument("--samples", type=int, help="n_s of the whole-path Monte Carlo (default 40,000; quick 10,000)")
    ap.add_argument("--rows", type=int, default=10, help="rows of the clearance profile")
    ap.add_argument("--seed", type=int, default=0, help="seed of the planner and the Monte Carlo")
    ap.add_argument("--quick", action="store_true", help="small settings (also RMP_EXAMPLES_QUICK=1)")
    ap.add_argument("--out", type=Path, default=Path("out/examples"), help="output folder (created)")
    a = ap.parse_args(argv)
    quick = a.quick or os.environ.get("RMP_EXAMPLES_QUICK") == "1"
    samples = a.samples or (10_000 if quick else 40_000)

    robot = rmp.load_robot()
    obstacles = rmp.load_obstacles(a.obstacles)
    free = rmp.plan(robot, START, GOAL, seed=a.seed)
    result = rmp.plan(robot, START, GOAL, seed=a.seed, obstacles=obstacles)
    report = rmp.check_path(
        robot, result.waypoints, threshold="reliable", samples=samples, seed=a.seed, obstacles=obstacles
    )
    print(f"{obstacles.count_text()} from {a.obstacles.name}; link radius {1000 * robot.link_radius:g} mm")
    print(
        f"plan: {len(result.waypoints)} waypoints, length {result.path_length:.4f} m "
        f"(without obstacles {free.path_length:.4f} m)"
    )
    mc = report.mc
    print(
        f"feasible: {report.feasible}; min ICN {report.min_icn:.4f}; "
        f"P_F(path) {fmt_p(mc.p_f_path, ci95(mc.p_f_path, mc.n_samples))} (n_s = {mc.n_samples:,})"
    )

    c = report.clearance  # rmp.collision.clearance.PathClearance: (K,) samples along the path
    print(f"min clearance: {1000 * c.min:.2f} mm at s = {c.s[c.index]:.4f} m, {c.body_name} to {c.obstacle_name}")
    print("clearance along the path (s [m], x [m], y [m], clearance [mm], nearest obstacle):")
    for i in np.linspace(0, len(c.s) - 1, a.rows).round().astype(int):
        x, y, _ = c.poses[i]
        print(f"  {c.s[i]:.4f}  {x:+.4f}  {y:+.4f}  {1000 * c.value[i]:7.2f}  {obstacles.name(int(c.obstacle[i]))}")
    for k in range(len(obstacles)):
        near = c.obstacle == k
        if near.any():
            print(f"closest to {obstacles.name(k)}: {1000 * c.value[near].min():.2f} mm")

    a.out.mkdir(parents=True, exist_ok=True)
    print(f"wrote {rmp.plot_plan(rmp.failure_map(robot), result, a.out / 'obstacles.png', m=robot.manipulator)}")


if __name__ == "__main__":
    main()
