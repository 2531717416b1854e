"""Compile (and cache) every numba kernel once, so the first plan or map build starts at full speed.

    python -m rmp.cli.warmup

`scripts/setup.sh` runs it, so the app and the CLI start with compiled kernels.
"""

from __future__ import annotations

import math
import sys
import time


def warm_up() -> float:
    """Run each compiled path on a tiny input; returns the seconds it took."""
    from dataclasses import replace

    import numpy as np

    from rmp.io.assets import load_estimator
    from rmp.io.robot import PAPER_ROBOT
    from rmp.reliability.estimator import p_bar_f

    PAPER = PAPER_ROBOT.manipulator
    from rmp.paths.check import check_path
    from rmp.planning.ga import GASettings, plan
    from rmp.reliability.monte_carlo import monte_carlo

    t = time.perf_counter()
    poses = np.array([[0.0, 0.0, 0.0], [0.05, -0.02, math.pi / 6]])
    monte_carlo(PAPER_ROBOT, poses, samples=64)
    small = GASettings(population=6, max_generations=3)
    for name in ("first-order", "ann"):
        est = load_estimator(name, PAPER)
        p_bar_f(est, poses, np.array([0.5, 0.5]), 0.1)
        for strategy in ("reliable", "unreliable"):
            for check in ("path", "waypoints"):
                plan(
                    PAPER,
                    est,
                    (-0.045, 0.215, math.pi / 6),
                    (0.14, -0.18, math.pi / 6),
                    strategy=strategy,
                    reliable_cicn=0.105,
                    settings=replace(small, check=check),
                )
    check_path(
        PAPER_ROBOT, np.array([[-0.045, 0.215, math.pi / 6], [0.0, 0.1, math.pi / 6]]), estimator=est, samples=64
    )
    return time.perf_counter() - t


if __name__ == "__main__":
    print(f"rmp: kernels compiled and cached in {warm_up():.1f} s", file=sys.stderr)


def load_kernels(m, estimator, obstacles=None) -> float:
    """Load the planners' compiled kernels from numba's disk cache into this process (numba's start-up, ~0.4 s
    once per process; nothing is compiled when the cache is warm), so that a front door can do it before a plan's
    clock starts (`rmp plan`: its ``elapsed_s`` then times the planning). Returns the seconds it took."""
    import numpy as np

    from rmp.arch import arch_of, nominal_icn
    from rmp.collision.clearance import clearance
    from rmp.planning.segment_check import SegmentChecker
    from rmp.reliability.estimator import p_bar_f

    t = time.perf_counter()
    slices = arch_of(m).map_slices  # a third coordinate inside the workspace (a Delta's z); else alpha 0
    third = sorted(slices(m))[len(slices(m)) // 2] if slices is not None else 0.0
    p = np.array([[0.0, 0.0, third]])
    p_bar_f(estimator, p, nominal_icn(m, p), estimator.cicn)
    SegmentChecker(m, estimator, cicn=estimator.cicn, threshold=estimator.cicn, eps=1.0, obstacles=obstacles).ok(
        p[0], p[0]
    )
    if obstacles:
        clearance(m, p, obstacles)
    return time.perf_counter() - t
