"""Tolerance allocation (`rmp tolerances`): time for a 0.5 m path at n_s = 40,000 against a naive baseline, same run.

Path: the graph planner's plan of paper task 1 (0.48 m; `rmp plan --start -0.045 0.215 pi/6 --goal 0.14 -0.18
pi/6`), EPS = 1e-3 on P_F(path). `rmp.reliability.tolerances.allocate_tolerances` samples the path once, brackets the
factor with full evaluations (the path Monte Carlo's screening), bisects on only the robots between the bracket's ends
(common random numbers), then evaluates both final ends with every robot again.
The naive baseline runs the same bracket and bisection (same seed, so the same robots and the same answer) with
every robot at every path sample at every step (``exhaustive=True``: no screening, no reuse across steps).

    python benchmarks/bench_tolerances.py [--samples 40000] [--eps 1e-3] [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from rmp.io.robot import PAPER_ROBOT
from rmp.paths.check import path_monte_carlo
from rmp.paths.sample import sample_path
from rmp.planning.run import run_plan
from rmp.reliability.tolerance_search import RTOL, max_failures
from rmp.reliability.tolerances import allocate_tolerances

TASK1 = ((-0.045, 0.215, math.pi / 6), (0.14, -0.18, math.pi / 6))


def naive_scale(wp: np.ndarray, eps: float, n_samples: int, seed: int = 0) -> tuple[float, int]:
    """(k, Monte Carlo evaluations): bracket by doubling/halving from 1, then bisection to RTOL, every step over
    every robot and every path sample."""
    robot = PAPER_ROBOT
    m, u = robot.manipulator, robot.uncertainty
    c_max = max_failures(eps, n_samples)
    steps = 0

    def ok(k: float) -> bool:
        nonlocal steps
        steps += 1
        sm = sample_path(m, wp)  # no reuse: the path too is sampled again
        r = path_monte_carlo(
            m,
            sm.poses,
            sm.icn,
            uncertainty=u.scaled(k),
            cicn=robot.cicn,
            n_samples=n_samples,
            seed=seed,
            exhaustive=True,
        )
        return round(r.p_f_path * n_samples) <= c_max

    lo = hi = 1.0
    if ok(1.0):
        hi = 2.0
        while ok(hi):
            lo, hi = hi, 2 * hi
    else:
        lo = 0.5
        while not ok(lo):
            hi, lo = lo, lo / 2
    while hi / lo > 1 + RTOL:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo, steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=40_000)
    ap.add_argument("--eps", type=float, default=1e-3)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    wp = run_plan(*TASK1)[1].waypoints
    allocate_tolerances(PAPER_ROBOT, wp, 1e-2, n_samples=2000)  # JIT warm-up (cached after the first run)
    fast, slow = [], []
    for _ in range(args.repeat):
        t = time.perf_counter()
        res = allocate_tolerances(PAPER_ROBOT, wp, args.eps, n_samples=args.samples)
        fast.append(time.perf_counter() - t)
    t = time.perf_counter()
    k_naive, naive_steps = naive_scale(wp, args.eps, args.samples)
    slow.append(time.perf_counter() - t)
    d = res.to_dict()
    print(
        json.dumps(
            {
                "n_samples": args.samples,
                "eps": args.eps,
                "length_m": round(res.samples.length, 4),
                "path_points": len(res.samples.s),
                "scale": res.scale,
                "scale_naive": k_naive,
                "bisection_steps": sum(s["points"] is None for s in d["bisection"]),
                "full_evaluations": sum(s["points"] is not None for s in d["bisection"]),
                "allocate_s_min": round(min(fast), 3),
                "allocate_s_median": round(float(np.median(fast)), 3),
                "naive_s": round(slow[0], 3),
                "naive_evaluations": naive_steps,
                "speedup": round(slow[0] / float(np.median(fast)), 1),
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
