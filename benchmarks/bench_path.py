"""Whole-path check (`rmp check-path`): time per path at n_s = 40,000 against a naive baseline, same run.

Paths: the GA plans of docs/reproduce/report.json (0.3-0.5 m each; the paper's method, so many of them
cross near-singular regions, the hard case for the Monte Carlo). The check runs the refined
nominal-ICN search, P_bar_F along the path and Monte Carlo P_F(path) with point screening.
The naive baseline samples the path uniformly every 0.5 mm and evaluates every (point, sample) pair
with the same compiled ICN kernel (no screening), then takes the any-failure per sample.

    python benchmarks/bench_path.py [--paths 20] [--samples 40000]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from rmp.arch.rrr3.kernels import icn_samples_numba
from rmp.arch.rrr3.model import PAPER
from rmp.arch.rrr3.uncertainty import PAPER_UNCERTAINTY, sample_links
from rmp.io.assets import load_estimator
from rmp.io.robot import PAPER_ROBOT
from rmp.paths.check import check_path
from rmp.paths.trajectory import densify

REPORT = Path(__file__).resolve().parent.parent / "docs" / "reproduce" / "report.json"


def naive_p_f_path(wp: np.ndarray, n_samples: int, step: float = 0.0005, cicn: float = 0.1) -> float:
    poses, _ = densify(wp, step)
    l1, l2 = sample_links(PAPER, PAPER_UNCERTAINTY, n_samples, 0)
    fail = np.zeros(n_samples, bool)
    for a in range(0, len(poses), 64):
        fail |= (icn_samples_numba(PAPER, poses[a : a + 64], l1, l2) <= cicn).any(axis=0)
    return float(fail.mean())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--paths", type=int, default=20)
    ap.add_argument("--samples", type=int, default=40_000)
    args = ap.parse_args()
    runs = json.loads(REPORT.read_text())["runs"]
    pick = np.linspace(0, len(runs) - 1, min(args.paths, len(runs))).round().astype(int)
    paths = [np.array(runs[i]["waypoints"]) for i in pick]
    est = load_estimator("first-order")
    check_path(PAPER_ROBOT, paths[0], estimator=est, samples=1000)  # JIT warm-up (cached after the first run)
    naive_p_f_path(paths[0][:2], 1000)
    fast, slow, lengths, agree = [], [], [], []
    for wp in paths:
        t = time.perf_counter()
        rep = check_path(PAPER_ROBOT, wp, estimator=est, samples=args.samples)
        fast.append(time.perf_counter() - t)
        t = time.perf_counter()
        ref = naive_p_f_path(wp, args.samples)
        slow.append(time.perf_counter() - t)
        lengths.append(rep.samples.length)
        agree.append(abs(rep.mc.p_f_path - ref))
    fast, slow, lengths = map(np.asarray, (fast, slow, lengths))
    print(
        json.dumps(
            {
                "n_samples": args.samples,
                "paths": len(paths),
                "length_m": [round(float(lengths.min()), 3), round(float(lengths.max()), 3)],
                "check_s_median": round(float(np.median(fast)), 3),
                "check_s_max": round(float(fast.max()), 3),
                "check_s_per_0.5m_max": round(float((fast / lengths * 0.5).max()), 3),
                "naive_s_median": round(float(np.median(slow)), 3),
                "speedup_median": round(float(np.median(slow / fast)), 1),
                "max_abs_diff_p_f_path_vs_naive": float(max(agree)),
                "note": "the naive baseline lacks the refinement near dips, so its P_F(path) can be lower",
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
