"""Your own robot's sigma: its P_F and the tolerances a motion needs.

Writes a variant of a robot file (default assets/robots/paper.toml) with every sigma times --sigma-scale into --out,
loads it as your robot, shows that its P_F differs from the file's robot at the same poses (same seed, same draw),
and finds how tight it must be built for P_F(path) <= EPS along task 1's reliable plan (`rmp.tolerances`, no map).

    .venv/bin/python examples/own_robot_tolerances.py [--robot FILE.toml] [--sigma-scale K] [--max-p-f-path EPS]

The motion is planned for the file's robot: for the paper's geometry on its shipped map; for another geometry its map
is built on first use (about a minute) and cached, and --start/--goal must lie in its workspace.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
from pathlib import Path

import rmp
from rmp.reliability.intervals import fmt_p

ROOT = Path(__file__).resolve().parents[1]
POSES = [(-0.045, 0.215, 30.0), (-0.0375, 0.105, 30.0), (0.0475, 0.25, 30.0)]  # [m, m, deg]


def main(argv: list[str] | None = None) -> None:
    """Parse the options, write and load the variant, compare P_F, plan and allocate its tolerances."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", type=Path, default=ROOT / "assets" / "robots" / "paper.toml", help="robot TOML file")
    ap.add_argument("--sigma-scale", type=float, default=1.5, help="your robot's sigmas: the file's times this")
    ap.add_argument(
        "--pose",
        nargs=3,
        type=float,
        action="append",
        metavar=("X", "Y", "ALPHA_DEG"),
        help="a pose to compare P_F at [m, m, deg] (repeatable; default: three poses near task 1)",
    )
    ap.add_argument("--start", nargs=3, type=float, default=(-0.045, 0.215, 30.0), metavar=("X", "Y", "ALPHA_DEG"))
    ap.add_argument("--goal", nargs=3, type=float, default=(0.14, -0.18, 30.0), metavar=("X", "Y", "ALPHA_DEG"))
    ap.add_argument("--max-p-f-path", type=float, default=0.01, help="EPS of the whole motion's P_F(path)")
    ap.add_argument("--samples", type=int, help="n_s, robots drawn (default 40,000; quick 4,000)")
    ap.add_argument("--seed", type=int, default=0, help="seed of every draw and of the planner")
    ap.add_argument("--quick", action="store_true", help="small settings (also RMP_EXAMPLES_QUICK=1)")
    ap.add_argument("--out", type=Path, default=Path("out/examples"), help="output folder (created)")
    a = ap.parse_args(argv)
    quick = a.quick or os.environ.get("RMP_EXAMPLES_QUICK") == "1"
    samples = a.samples or (4_000 if quick else 40_000)

    base = rmp.load_robot(a.robot)
    variant = dataclasses.replace(
        base,
        name=f"{base.name}, sigma x {a.sigma_scale:g}",
        uncertainty=base.uncertainty.scaled(a.sigma_scale),
        source=None,
    )
    a.out.mkdir(parents=True, exist_ok=True)
    robot_file = a.out / "own_robot.toml"
    robot_file.write_text(variant.to_toml())
    robot = rmp.load_robot(robot_file)  # your robot, from its TOML file
    print(f"wrote {robot_file}: {robot.name} ({robot.hash}), sigmas {robot.uncertainty.values()}")

    poses = [(x, y, math.radians(deg)) for x, y, deg in (a.pose or POSES)]
    mine = rmp.monte_carlo(robot, poses, samples=samples, seed=a.seed)
    theirs = rmp.monte_carlo(base, poses, samples=samples, seed=a.seed)
    print(f"P_F by Monte Carlo, n_s = {samples:,}, seed {a.seed}:")
    for i, (x, y, alpha) in enumerate(mine.poses):
        print(
            f"pose ({x:+.4f}, {y:+.4f}) m, alpha {math.degrees(alpha):+.1f} deg: ICN {mine.icn[i]:.4f}, "
            f"{base.name} P_F {fmt_p(float(theirs.p_f[i]), theirs.p_f_ci95[i])}, "
            f"yours P_F {fmt_p(float(mine.p_f[i]), mine.p_f_ci95[i])}"
        )

    start, goal = ((x, y, math.radians(deg)) for x, y, deg in (a.start, a.goal))
    result = rmp.plan(base, start, goal, seed=a.seed)
    print(f"motion: {base.name}'s reliable plan, {len(result.waypoints)} waypoints, {result.path_length:.4f} m")
    alloc = rmp.tolerances(robot, result.waypoints, max_p_f_path=a.max_p_f_path, samples=samples, seed=a.seed)
    print("\n".join(alloc.summary()))


if __name__ == "__main__":
    main()
