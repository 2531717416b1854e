"""Monte Carlo engine: time per pose at n_s = 40,000 against a naive numpy baseline, same run.

The baseline is what one writes first: for each pose, the paper's eq. (18) IK over all samples
with numpy broadcasting, A' per sample (eqs. 22-25) and ``np.linalg.svd`` of the (S, 3, 3) stack.

    python benchmarks/bench_monte_carlo.py [--poses 300] [--baseline-poses 20] [--samples 40000]

The planar 3RPR (assets/robots/3rpr.toml: joint errors of 0.5 mm) is timed in the same run on poses of its own
workspace, next to the 3RRR's with and without joint errors.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from _common import timer, workspace_poses

from rmp import arch
from rmp.arch.rrr3.model import PAPER
from rmp.arch.rrr3.uncertainty import PAPER_UNCERTAINTY, sample_links
from rmp.io.robot import PAPER_ROBOT, Robot, load_robot
from rmp.reliability.monte_carlo import monte_carlo, resolve_backend


def naive_icn(pose: np.ndarray, l1: np.ndarray, l2: np.ndarray, m=PAPER) -> np.ndarray:
    """Eqs. (18)-(26) per sample with numpy and np.linalg.svd; pose (3,), l1/l2 (S, 3) -> (S,)."""
    x, y, a = pose
    g = np.asarray(m.gamma)
    cx = x + m.h * np.cos(a + g) - m.a * np.cos(g)
    cy = y + m.h * np.sin(a + g) - m.a * np.sin(g)
    e1 = cx**2 + cy**2 + l1**2 - l2**2
    e2 = -2 * l1 * cx
    e3 = -2 * l1 * cy
    disc = e2**2 + e3**2 - e1**2
    with np.errstate(invalid="ignore"):
        theta = 2 * np.arctan((-e3 - np.sqrt(disc)) / (e1 - e2))  # eq. (18), "-" mode
    beta = np.arctan2(cy - l1 * np.sin(theta), cx - l1 * np.cos(theta))  # eq. (22)
    rows = np.stack([l2 * np.cos(beta), l2 * np.sin(beta), l2 * m.h * np.sin(beta - g - a) / m.lc], axis=-1)
    ok = (disc >= 0).all(axis=1)
    s = np.linalg.svd(np.where(ok[:, None, None], rows, np.eye(3)), compute_uv=False)
    return np.where(ok, s[:, -1] / s[:, 0], 0.0)


def naive_p_f(poses: np.ndarray, n_samples: int, seed: int, cicn: float = 0.1) -> np.ndarray:
    l1, l2 = sample_links(PAPER, PAPER_UNCERTAINTY, n_samples, seed)
    out = []
    for p in poses:
        v = naive_icn(p, l1, l2)
        out.append((v <= cicn).mean())
    return np.asarray(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=300)
    ap.add_argument("--baseline-poses", type=int, default=20)
    ap.add_argument("--samples", type=int, default=40_000)
    ap.add_argument("--backend", default="auto")
    args = ap.parse_args()
    poses = workspace_poses(args.poses)
    t: dict[str, float] = {}
    monte_carlo(PAPER_ROBOT, poses[:2], samples=1000, backend=args.backend)  # JIT warm-up (cached after first run)
    with timer(t, "engine"):
        est = monte_carlo(PAPER_ROBOT, poses, samples=args.samples, backend=args.backend)
    with timer(t, "naive"):
        ref = naive_p_f(poses[: args.baseline_poses], args.samples, 0)
    # same samples, same answer (the engine counts ICN_e <= CICN incl. zeros, as P_WS + P_ICN)
    agree = np.array_equal(est.p_f_count[: args.baseline_poses], ref)
    from rmp.arch.rrr3.uncertainty import Uncertainty

    joints = Uncertainty(sigma_base_joint=0.0003, sigma_platform_joint=0.0003)
    monte_carlo(Robot(uncertainty=joints), poses[:2], samples=1000)  # JIT warm-up of the joint-error kernel
    with timer(t, "joints"):
        monte_carlo(Robot(uncertainty=joints), poses, samples=args.samples, backend="numba")
    rpr = load_robot(Path(__file__).resolve().parents[1] / "assets" / "robots" / "3rpr.toml", on_warning=None)
    rng = np.random.default_rng(0)
    cand = np.column_stack(
        [
            rng.uniform(-0.3, 0.3, 40 * len(poses)),
            rng.uniform(-0.3, 0.3, 40 * len(poses)),
            rng.uniform(-np.pi / 6, np.pi / 6, 40 * len(poses)),
        ]
    )
    rpr_poses = cand[arch.in_workspace(rpr.manipulator, cand)][: len(poses)]
    monte_carlo(rpr, rpr_poses[:2], samples=1000)  # warm-up
    with timer(t, "rpr3"):
        monte_carlo(rpr, rpr_poses, samples=args.samples, backend="numba")
    engine_ms = 1e3 * t["engine"] / len(poses)
    naive_ms = 1e3 * t["naive"] / args.baseline_poses
    result = {
        "backend": resolve_backend(args.backend),
        "n_samples": args.samples,
        "poses": len(poses),
        "engine_ms_per_pose": round(engine_ms, 3),
        "naive_ms_per_pose": round(naive_ms, 2),
        "speedup": round(naive_ms / engine_ms, 1),
        "paper_s_per_pose": 8.7,
        "same_counts": bool(agree),
        "with_joint_errors_ms_per_pose": round(1e3 * t["joints"] / len(poses), 3),
        "us_per_pose": {
            "3RRR": round(1e6 * t["engine"] / len(poses), 1),
            "3RRR with joint errors": round(1e6 * t["joints"] / len(poses), 1),
            "3RPR (joint errors)": round(1e6 * t["rpr3"] / len(rpr_poses), 1),
        },
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
