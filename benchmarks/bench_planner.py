"""The GA planner: 15,000 generations of the compiled loop against a naive per-generation numpy loop.

The naive baseline is the same steady-state GA written generation by generation over numpy
arrays and the library's batched calls (what the planner was before its loop was compiled);
both run the paper's task 1 with the paper's settings, with stalling disabled so every run
does exactly 15,000 generations. The planner is timed with both checks: the whole path (default)
and the waypoints only (the paper's method, which the naive baseline implements).

    python benchmarks/bench_planner.py [--generations 15000] [--naive-generations 3000]
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from rmp.arch import segments_valid
from rmp.arch.rrr3.model import PAPER
from rmp.io.assets import load_estimator, load_paper_map
from rmp.maps.reliable_cicn import reliable_cicn_at
from rmp.planning.costs import cost_reliable
from rmp.planning.ga import GASettings, plan
from rmp.planning.ga_population import initial_population
from rmp.reliability.estimator import p_bar_f

TASK1 = ((-0.045, 0.215, math.pi / 6), (0.14, -0.18, math.pi / 6))


def naive_generations(est, wp, rcicn, generations: int, seed: int = 0) -> float:
    """Run the reliable GA loop in numpy on population wp (P, n + 2, 3); returns seconds per generation."""
    rng = np.random.default_rng(seed)
    s = GASettings()
    from rmp.arch.rrr3.kernels import nominal_icn

    P, m, _ = wp.shape
    n = m - 2
    icn = nominal_icn(PAPER, wp.reshape(-1, 3)).reshape(P, m)
    pb = p_bar_f(est, wp.reshape(-1, 3), icn.ravel(), rcicn).reshape(P, m)
    cost = cost_reliable(wp, icn, pb, reliable_cicn=rcicn)
    std = s.mutation_std
    t0 = time.perf_counter()
    for _ in range(generations):
        cum = np.cumsum(cost)
        r1 = min(int(np.searchsorted(cum, rng.random() * cum[-1], side="right")), P - 1)
        r2 = r1
        while r2 == r1:
            r2 = min(int(np.searchsorted(cum, rng.random() * cum[-1], side="right")), P - 1)
        cw, ci, cp = wp[[r1, r2]].copy(), icn[[r1, r2]].copy(), pb[[r1, r2]].copy()
        k = int(rng.integers(1, n))
        if segments_valid(PAPER, np.array([wp[r1, k], wp[r2, k]]), np.array([wp[r2, k + 1], wp[r1, k + 1]])).all():
            for arr in (cw, ci, cp):
                arr[[0, 1], k + 1 :] = arr[[1, 0], k + 1 :]
        for w, j in zip(*np.nonzero(rng.random((2, n)) < s.p_mutation)):
            j = int(j) + 1
            for _ in range(10_000):
                cand = cw[w, j] + std * rng.standard_normal((32, 3))
                ok = segments_valid(PAPER, cw[w, j - 1], cand) & segments_valid(PAPER, cand, cw[w, j + 1])
                if ok.any():
                    cw[w, j] = cand[int(np.argmax(ok))]
                    ci[w, j] = nominal_icn(PAPER, cw[w, j][None])[0]
                    cp[w, j] = p_bar_f(est, cw[w, j][None], ci[w, j][None], rcicn)[0]
                    break
        worst = np.argpartition(cost, 1)[:2]
        wp[worst], icn[worst], pb[worst] = cw, ci, cp
        cost[worst] = cost_reliable(cw, ci, cp, reliable_cicn=rcicn)
    return (time.perf_counter() - t0) / generations


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--generations", type=int, default=15_000)
    ap.add_argument("--naive-generations", type=int, default=3_000, help="the baseline is timed on fewer")
    args = ap.parse_args()
    fmap = load_paper_map()
    rc = reliable_cicn_at(fmap, math.pi / 6)
    out = {"generations": args.generations}
    for check in ("path", "waypoints"):
        s = GASettings(max_generations=args.generations, stall_fraction=1.0, check=check)
        for name in ("first-order", "ann"):
            est = load_estimator(name, PAPER, cicn=fmap.cicn)
            for strategy in ("reliable", "unreliable"):
                plan(
                    PAPER,
                    est,
                    *TASK1,
                    strategy=strategy,
                    reliable_cicn=rc,
                    settings=GASettings(max_generations=50, check=check),
                    seed=0,
                )  # compile / warm up
                best = min(
                    plan(PAPER, est, *TASK1, strategy=strategy, reliable_cicn=rc, settings=s, seed=k).elapsed_s
                    for k in range(3 if name == "first-order" else 1)
                )
                key = f"{strategy}_{name}_s" if check == "waypoints" else f"{strategy}_{name}_path_check_s"
                out[key] = round(best, 3)
    est = load_estimator("first-order", PAPER, cicn=fmap.cicn)
    pop = initial_population(PAPER, np.array(TASK1[0]), np.array(TASK1[1]), 8, 120, np.random.default_rng(0))
    naive = naive_generations(est, pop, rc, args.naive_generations)
    out["naive_numpy_reliable_first-order_s"] = round(naive * args.generations, 3)
    out["speedup_vs_naive"] = round(naive * args.generations / out["reliable_first-order_s"], 1)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
