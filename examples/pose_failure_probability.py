"""P_F of poses by Monte Carlo.

Estimates the failure probability P_F of a few poses of the paper's 3RRR by Monte Carlo (eqs. 1-5, 27) and prints
each with its exact 95 % (Clopper-Pearson) interval; a pose where no drawn robot fails gets a bound, never "0 %".

    .venv/bin/python examples/pose_failure_probability.py [--pose X Y ALPHA_DEG]... [--samples N] [--quick]

Writes pose_failure_probability.json (`FailureEstimate.to_dict()`, as `rmp evaluate --json`) into --out.
"""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path

import rmp
from rmp.reliability.intervals import fmt_p

# (x [m], y [m], alpha [deg]): the workspace centre, task 1's start and goal, a pose near the CICN
POSES = [(0.0, 0.0, 0.0), (-0.045, 0.215, 30.0), (0.14, -0.18, 30.0), (-0.0375, 0.105, 30.0)]


def main(argv: list[str] | None = None) -> None:
    """Parse the options, run the Monte Carlo, print one line per pose and write the JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--pose",
        nargs=3,
        type=float,
        action="append",
        metavar=("X", "Y", "ALPHA_DEG"),
        help="a pose [m, m, deg] (repeatable; default: four poses of the paper's workspace)",
    )
    ap.add_argument("--samples", type=int, help="n_s, robots drawn (default 40,000; quick 10,000)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the draw (same seed, same answer)")
    ap.add_argument("--quick", action="store_true", help="small settings (also RMP_EXAMPLES_QUICK=1)")
    ap.add_argument("--out", type=Path, default=Path("out/examples"), help="output folder (created)")
    a = ap.parse_args(argv)
    quick = a.quick or os.environ.get("RMP_EXAMPLES_QUICK") == "1"
    samples = a.samples or (10_000 if quick else 40_000)

    robot = rmp.load_robot()
    poses = [(x, y, math.radians(deg)) for x, y, deg in (a.pose or POSES)]
    est = rmp.monte_carlo(robot, poses, samples=samples, seed=a.seed)

    print(f"{robot.name} (CICN {robot.cicn:g}), Monte Carlo n_s = {samples:,}, seed {a.seed}")
    for (x, y, alpha), icn, p_f, ci in zip(est.poses, est.icn, est.p_f, est.p_f_ci95):
        print(
            f"pose ({x:+.4f}, {y:+.4f}) m, alpha {math.degrees(alpha):+.1f} deg: ICN {icn:.4f}, "
            f"P_F {fmt_p(float(p_f), ci)}"
        )

    a.out.mkdir(parents=True, exist_ok=True)
    path = a.out / "pose_failure_probability.json"
    path.write_text(json.dumps(est.to_dict(), indent=2))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
