"""P_F estimators, batched, per pose on this CPU, against direct Monte Carlo (n_s = 40,000) per pose.

    python benchmarks/bench_estimators.py [--poses 200000]
    python benchmarks/bench_estimators.py --alpha-split   # accuracy at grid vs off-grid alpha

`--alpha-split` runs the stratified comparison of `rmp.reliability.evaluation` (300 CICN band, 150 workspace
edge, 100 usable; truth: count Monte Carlo, n_s = 40,000) three times: alpha at the map's grid alphas only,
off-grid only (at least a quarter spacing from every map alpha) and uniform (today's design), and writes
docs/estimators_alpha_split.json.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch
from _common import workspace_poses

from rmp.arch.rrr3.model import PAPER, icn
from rmp.io.assets import load_estimator, load_paper_map
from rmp.io.robot import PAPER_ROBOT
from rmp.reliability.monte_carlo import monte_carlo


def per_pose_us(fn, n: int, repeat: int = 3) -> float:
    fn()
    best = min(_time(fn) for _ in range(repeat))
    return 1e6 * best / n


def _time(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


ALPHA_SPLIT_JSON = Path(__file__).resolve().parent.parent / "docs" / "estimators_alpha_split.json"
_COLS = ("mae", "max_abs", "mae_cicn_band", "mae_workspace_edge", "mae_usable")


def alpha_split(pose_seed: int = 1, mc_seed: int = 7, out: Path = ALPHA_SPLIT_JSON) -> dict:
    """ANN and first-order P_F errors against Monte Carlo at grid, off-grid and uniform alpha; JSON to `out`.

    Seeds: poses `pose_seed` (1, as the comparison stored in assets/ann_metamodel.json), Monte Carlo `mc_seed`
    (7, `compare`'s default); the same for every split.
    """
    from rmp.reliability.evaluation import compare, stratified_poses

    fmap = load_paper_map()
    grid = np.asarray(fmap.alphas, float)  # rad
    margin = float(np.min(np.diff(grid))) / 4  # a quarter of the spacing: 3.75 deg
    est = {"ann": load_estimator("ann"), "first-order": load_estimator("first-order")}
    splits = {"grid": {"alphas": grid}, "off_grid": {"alphas": grid, "alpha_margin": margin}, "uniform": {}}
    res: dict = {
        "setup": {
            "map_alphas_deg": [round(float(a), 6) for a in np.degrees(grid)],
            "off_grid_margin_deg": round(float(np.degrees(margin)), 6),
            "alpha_range_deg": [-30.0, 30.0],
            "pose_seed": pose_seed,
            "mc_seed": mc_seed,
        }
    }
    t0 = time.perf_counter()
    for name, kw in splits.items():
        t = time.perf_counter()
        poses, strata = stratified_poses(PAPER, seed=pose_seed, **kw)
        table = compare(
            est, PAPER, poses, strata, uncertainty=PAPER_ROBOT.uncertainty, cicn=PAPER_ROBOT.cicn, seed=mc_seed
        )
        d = np.degrees(np.abs(poses[:, 2, None] - grid[None, :]).min(axis=1))
        table["_setup"].update(
            {
                "min_deg_to_map_alpha": round(float(d.min()), 4),
                "max_deg_to_map_alpha": round(float(d.max()), 4),
                "seconds": round(time.perf_counter() - t, 1),
            }
        )
        res[name] = table
    res["ratio_off_grid_over_grid"] = {e: {c: res["off_grid"][e][c] / res["grid"][e][c] for c in _COLS} for e in est}
    res["setup"]["seconds"] = round(time.perf_counter() - t0, 1)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=2) + "\n")
    return res


def alpha_split_markdown(res: dict) -> str:
    """The alpha-split result as a markdown table (errors in P_F, absolute)."""
    lines = [
        "| estimator | alpha | MAE | max abs err | MAE band | MAE edge | MAE usable |",
        "|---|---|---|---|---|---|---|",
    ]
    for e in ("first-order", "ann"):
        for split in ("grid", "off_grid", "uniform"):
            r = res[split][e]
            lines.append(f"| {e} | {split.replace('_', '-')} | " + " | ".join(f"{r[c]:.4f}" for c in _COLS) + " |")
        q = res["ratio_off_grid_over_grid"][e]
        lines.append(f"| {e} | off-grid / grid | " + " | ".join(f"{q[c]:.2f}x" for c in _COLS) + " |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--poses", type=int, default=200_000)
    ap.add_argument("--alpha-split", action="store_true", help="accuracy at grid vs off-grid alpha (JSON to docs/)")
    args = ap.parse_args()
    if args.alpha_split:
        res = alpha_split()
        print(alpha_split_markdown(res))
        print(f"\nwrote {ALPHA_SPLIT_JSON} ({res['setup']['seconds']} s)")
        return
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
        "monte_carlo_40000_us": per_pose_us(lambda: monte_carlo(PAPER_ROBOT, poses[:300]), 300, 1),
        "torch_threads": torch.get_num_threads(),
    }
    out["ann_fused_speedup_vs_torch"] = round(out["ann_network_torch_us"] / out["ann_network_us"], 2)
    out["first_order_speedup_vs_mc"] = round(out["monte_carlo_40000_us"] / out["first_order_us"], 1)
    out = {k: round(v, 3) if isinstance(v, float) else v for k, v in out.items()}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
