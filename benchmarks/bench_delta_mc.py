"""Delta Monte Carlo: time per pose against the planar 3RRR at the same n_s, with a naive numpy baseline, same run.

The baseline is what one writes first: for each pose, the elbow-out inverse kinematics of every drawn robot with
numpy broadcasting (arctan2, arccos), A and B per robot, and ``np.linalg.svd`` of the (S, 3, 3) stack B^-1 A.

    python benchmarks/bench_delta_mc.py [--poses 300] [--baseline-poses 10] [--samples 40000]

Target: the Delta's per-pose cost at most 1.5 x the 3RRR's (assets/robots/delta.toml: arm errors only, as the
paper's 3RRR; the Delta with joint errors of 0.3 mm is timed too).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
from _common import timer, workspace_poses

from rmp import arch
from rmp.arch.delta.uncertainty import ArmUncertainty
from rmp.io.robot import PAPER_ROBOT, load_robot
from rmp.reliability.monte_carlo import monte_carlo

EXAMPLE = Path(__file__).resolve().parents[1] / "assets" / "robots" / "delta.toml"


def delta_poses(m, n: int, seed: int = 0) -> np.ndarray:
    """n seeded poses of the Delta's workspace in the box |x|, |y| < 0.5 m, -1.1 < z < -0.5 m."""
    rng = np.random.default_rng(seed)
    box = ((-0.5, 0.5), (-0.5, 0.5), (-1.1, -0.5))
    p = np.column_stack([rng.uniform(lo, hi, 20 * n) for lo, hi in box])
    return p[arch.in_workspace(m, p)][:n]


def naive_icn(m, pose: np.ndarray, la: np.ndarray, lb: np.ndarray) -> np.ndarray:
    """ICN_e of the drawn robots la, lb (S, 3) [m] at one pose (3,) with numpy and np.linalg.svd -> (S,)."""
    u, ez = m.frames[:, 0], np.array([0.0, 0.0, 1.0])
    P = pose + m.platform_radius * u  # (3, 3)
    q = P - m.base_radius * u
    a, w = (q * u).sum(1), -q[:, 2]  # (3,)
    K = ((q * q).sum(1) + la**2 - lb**2) / (2 * la)  # (S, 3)
    rho = np.hypot(a, w)
    ok = (np.abs(K) < rho).all(axis=1)
    with np.errstate(invalid="ignore"):
        th = np.arctan2(w, a) - np.where(w >= 0, 1.0, -1.0) * np.arccos(np.clip(K / rho, -1, 1))
    E = m.base_radius * u + la[..., None] * (np.cos(th)[..., None] * u - np.sin(th)[..., None] * ez)  # (S, 3, 3)
    s = (P - E) / lb[..., None]
    b = (s * la[..., None] * (-np.sin(th)[..., None] * u - np.cos(th)[..., None] * ez)).sum(-1)  # (S, 3)
    rows = np.where(ok[:, None, None], s / np.where(ok[:, None], b, 1.0)[..., None], np.eye(3))
    sv = np.linalg.svd(rows, compute_uv=False)
    return np.where(ok, sv[:, -1] / sv[:, 0], 0.0)


def naive_p_f(robot, poses: np.ndarray, n_samples: int, seed: int) -> np.ndarray:
    m = robot.manipulator
    smp = robot.arch.sample_robots(m, robot.uncertainty, n_samples, seed)
    return np.array([(naive_icn(m, p, smp.la, smp.lb) <= robot.cicn).mean() for p in poses])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=300)
    ap.add_argument("--baseline-poses", type=int, default=10)
    ap.add_argument("--samples", type=int, default=40_000)
    ap.add_argument("--repeat", type=int, default=5, help="timed runs of each engine; the fastest counts")
    args = ap.parse_args()
    delta = load_robot(EXAMPLE, on_warning=None)
    joints = replace(delta, uncertainty=ArmUncertainty(sigma_base_joint=0.0003, sigma_platform_joint=0.0003))
    rrr, dp = workspace_poses(args.poses), delta_poses(delta.manipulator, args.poses)
    runs = {"3RRR": (PAPER_ROBOT, rrr), "delta": (delta, dp), "delta with joint errors": (joints, dp)}
    t: dict[str, float] = {}
    best = dict.fromkeys(runs, np.inf)
    for robot, p in runs.values():
        monte_carlo(robot, p[:2], samples=1000, backend="numba")  # JIT warm-up (cached after the first run)
    for _ in range(args.repeat):  # round robin, the fastest of each: a shared machine's load hits all alike
        for name, (robot, p) in runs.items():
            with timer(t, name):
                est = monte_carlo(robot, p, samples=args.samples, backend="numba")
            best[name] = min(best[name], t[name])
            if name == "delta":
                counts = est.p_f_count[: args.baseline_poses]
    t.update(best)
    with timer(t, "naive"):
        ref = naive_p_f(delta, dp[: args.baseline_poses], args.samples, 0)
    us = {name: 1e6 * t[name] / len(runs[name][1]) for name in runs}
    naive_us = 1e6 * t["naive"] / args.baseline_poses
    result = {
        "n_samples": args.samples,
        "poses": {name: len(p) for name, (_, p) in runs.items()},
        "us_per_pose": {k: round(v, 1) for k, v in us.items()},
        "naive_delta_us_per_pose": round(naive_us, 1),
        "delta_over_3RRR": round(us["delta"] / us["3RRR"], 2),
        "delta_joints_over_3RRR": round(us["delta with joint errors"] / us["3RRR"], 2),
        "target_delta_over_3RRR": 1.5,
        "naive_over_delta": round(naive_us / us["delta"], 1),
        "same_counts": bool(np.array_equal(counts, ref)),
        "count_difference": float(np.abs(counts - ref).max()),
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
