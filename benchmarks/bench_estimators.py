"""P_F estimators, batched, per pose on this CPU, against direct Monte Carlo (n_s = 40,000) per pose.

    python benchmarks/bench_estimators.py [--poses 200000]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import torch

from _common import workspace_poses
from rmp.assets import load_estimator
from rmp.arch.rrr3.model import PAPER, icn
from rmp.reliability import monte_carlo


def per_pose_us(fn, n: int, repeat: int = 3) -> float:
    fn()
    best = min(_time(fn) for _ in range(repeat))
    return 1e6 * best / n


def _time(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--poses", type=int, default=200_000)
    args = ap.parse_args()
    base = workspace_poses(20_000, seed=3)
    base = base[icn(PAPER, base) > 0.1]
    poses = np.tile(base, (args.poses // len(base) + 1, 1))[: args.poses]
    v = icn(PAPER, poses)
    fo = load_estimator("first-order")
    ann = load_estimator("ann")
    feats = ann.features(poses, v)
    out = {
        "poses": len(poses),
        "ann_network_us": per_pose_us(lambda: ann.predict_features(feats), len(poses)),
        "ann_network_torch_us": per_pose_us(lambda: ann.predict_features_torch(feats), len(poses)),
        "ann_with_icn_and_fold_us": per_pose_us(lambda: ann.p_f(poses), len(poses), 1),
        "first_order_us": per_pose_us(lambda: fo.p_f(poses), len(poses)),
        "monte_carlo_40000_us": per_pose_us(lambda: monte_carlo(PAPER, poses[:300]), 300, 1),
        "torch_threads": torch.get_num_threads(),
    }
    out["ann_fused_speedup_vs_torch"] = round(out["ann_network_torch_us"] / out["ann_network_us"], 2)
    out["first_order_speedup_vs_mc"] = round(out["monte_carlo_40000_us"] / out["first_order_us"], 1)
    out = {k: round(v, 3) if isinstance(v, float) else v for k, v in out.items()}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
