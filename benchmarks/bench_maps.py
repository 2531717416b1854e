"""Whole paper dataset (5 alpha, r_s = 5 mm, n_s = 40,000): build time, against a naive baseline.

The baseline is the naive per-pose Monte Carlo (bench_monte_carlo.naive_icn) on every
in-workspace node without symmetry, timed on a sample of nodes and scaled to the full count.

    python benchmarks/bench_maps.py [--baseline-poses 10]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from bench_monte_carlo import naive_icn

from rmp.arch.rrr3.model import PAPER
from rmp.arch.rrr3.uncertainty import PAPER_UNCERTAINTY, sample_links
from rmp.maps.failure_map import MapSpec, build_map, plan_work


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--baseline-poses", type=int, default=10)
    args = ap.parse_args()
    spec = MapSpec()
    build_map(PAPER, MapSpec(alphas=(0.0,), resolution=0.05, n_samples=100))  # JIT warm-up
    t = time.perf_counter()
    fmap = build_map(PAPER, spec)
    built = time.perf_counter() - t
    cells = int(fmap.in_workspace.sum())
    _, _, _, work, _ = plan_work(PAPER, spec)
    l1, l2 = sample_links(PAPER, PAPER_UNCERTAINTY, spec.n_samples, 0)
    poses = np.column_stack(
        [fmap.xy[fmap.in_workspace[4]][: args.baseline_poses], np.full(args.baseline_poses, fmap.alphas[4])]
    )
    t = time.perf_counter()
    for p in poses:
        naive_icn(p, l1, l2)
    naive_per_pose = (time.perf_counter() - t) / len(poses)
    naive_total = naive_per_pose * cells
    print(
        json.dumps(
            {
                "alphas": len(fmap.alphas),
                "resolution_m": spec.resolution,
                "n_samples": spec.n_samples,
                "cells_in_workspace": cells,
                "monte_carlo_runs": int(len(work)),
                "build_s": round(built, 2),
                "naive_estimated_s": round(naive_total, 1),
                "speedup": round(naive_total / built, 1),
                "paper_estimated_s": round(8.7 * cells),
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
