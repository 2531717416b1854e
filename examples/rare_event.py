"""A small P_F by subset simulation, where plain Monte Carlo only gives a bound.

At a pose of the paper's 3RRR whose P_F is about 1e-5 (8.3e-6 by 5e7 robots, docs/bench_rare.json), plain Monte
Carlo with 40,000 robots sees (almost) no failure and gives only a bound; subset simulation (`rmp.subset_simulation`)
resolves P_F with its 95 % interval at a similar cost.

    .venv/bin/python examples/rare_event.py [--pose X Y ALPHA_DEG] [--target-cov C] [--check-samples N] [--quick]
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

import rmp
from rmp.reliability.intervals import fmt_p


def main(argv: list[str] | None = None) -> None:
    """Parse the options, run the plain Monte Carlo and the subset simulation, print both."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--pose",
        nargs=3,
        type=float,
        default=(-0.0025, -0.21, 30.0),
        metavar=("X", "Y", "ALPHA_DEG"),
        help="the pose [m, m, deg]",
    )
    ap.add_argument("--samples", type=int, default=40_000, help="n_s of the plain Monte Carlo")
    ap.add_argument("--target-cov", type=float, help="subset simulation's coefficient of variation (0.1; quick 0.2)")
    ap.add_argument(
        "--check-samples",
        type=int,
        help="n_s of a long plain Monte Carlo to compare with (default 2,000,000; quick 0: none)",
    )
    ap.add_argument("--seed", type=int, default=0, help="seed of both methods")
    ap.add_argument("--quick", action="store_true", help="small settings (also RMP_EXAMPLES_QUICK=1)")
    ap.add_argument("--out", type=Path, default=Path("out/examples"), help="output folder (nothing is written)")
    a = ap.parse_args(argv)
    quick = a.quick or os.environ.get("RMP_EXAMPLES_QUICK") == "1"
    target_cov = a.target_cov or (0.2 if quick else 0.1)
    check = a.check_samples if a.check_samples is not None else (0 if quick else 2_000_000)

    robot = rmp.load_robot()
    x, y, deg = a.pose
    pose = (x, y, math.radians(deg))
    print(f"{robot.name}, pose ({x:+.4f}, {y:+.4f}) m, alpha {deg:+.1f} deg")
    for n in (a.samples, check) if check else (a.samples,):
        est = rmp.monte_carlo(robot, [pose], samples=n, seed=a.seed)
        failures = round(float(est.p_f_count[0]) * n)
        print(
            f"Monte Carlo, n_s = {n:,}: {failures} failures, ICN {est.icn[0]:.4f}, "
            f"P_F {fmt_p(float(est.p_f[0]), est.p_f_ci95[0])}"
        )
    sub = rmp.subset_simulation(robot, pose, target_cov=target_cov, seed=a.seed)
    print(
        f"subset simulation: P_F {fmt_p(sub.p_f, sub.p_f_ci95)}, CoV {sub.cov:.3f} (target {target_cov:g}), "
        f"{sub.n_calls:,} ICN evaluations, {sub.n_runs} runs, seed {a.seed}"
    )


if __name__ == "__main__":
    main()
