"""Rare-event P_F at one pose: subset simulation (`rmp evaluate --method subset`) against stored crude Monte Carlo.

Poses: seven of the paper's 3RRR with P_F between about 1e-6 and 1e-3, one of them, (0.14, 0.18, 0), with two
disconnected failure regions (chain 3's links both long: an ICN failure; both short: the chain cannot close).
The references are crude Monte Carlo of the project's own engine (`rmp.reliability.monte_carlo.monte_carlo`, count), at
least 10^7 robots per pose in chunks of 2 * 10^6 with seeds SEED + chunk, stored with their seeds in
benchmarks/data/rare_reference.json (`--make-reference`, a few minutes).

Beside it, on the same limit state g(z) (`rmp.reliability.limit_state`, standard-normal space): OpenTURNS'
SubsetSampling (p0 0.1, one run of 10^4 robots per level, its own CoV estimate) and FORM
(AbdoRackwitz from z = 0, P_F = Phi(-beta); flagged when its design point is not on g = 0), from the `baselines` extra;
skipped with the reason when absent; and crude Monte Carlo at the default n_s = 40,000 (what `rmp evaluate` gives
without --method).

    python benchmarks/bench_rare.py [--make-reference] [--target-cov 0.1] [--out docs/bench_rare.json]
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from rmp.io.robot import PAPER_ROBOT
from rmp.reliability.intervals import clopper_pearson, fmt_p
from rmp.reliability.limit_state import limit_state
from rmp.reliability.monte_carlo import monte_carlo_of
from rmp.reliability.subset import subset_p_f

try:
    import openturns as ot
except ImportError:  # the `baselines` extra
    ot = None

ROOT = Path(__file__).resolve().parent.parent
REFERENCE = ROOT / "benchmarks" / "data" / "rare_reference.json"
POSES = [
    (-0.0025, -0.21, math.pi / 6),
    (0.145, -0.01, math.pi / 6),
    (-0.0375, 0.105, math.pi / 6),
    (-0.0075, -0.21, math.pi / 6),
    (0.1875, -0.0425, 0.0),
    (-0.135, -0.1525, 0.0),
    (0.14, 0.18, 0.0),
]
TWO_REGIONS = (0.14, 0.18, 0.0)
SEED = 20_261_215
CHUNK = 2_000_000


def make_reference(path: Path = REFERENCE) -> dict:
    m, u, cicn = PAPER_ROBOT.manipulator, PAPER_ROBOT.uncertainty, PAPER_ROBOT.cicn
    rows = []
    for p in POSES:
        t0 = time.perf_counter()
        first = monte_carlo_of(m, [p], uncertainty=u, n_samples=CHUNK, cicn=cicn, seed=SEED).p_f_count[0]
        chunks = 5 if first > 5e-5 else 25  # 10^7 robots, 5 * 10^7 below P_F = 5e-5
        k = round(first * CHUNK) + sum(
            round(monte_carlo_of(m, [p], uncertainty=u, n_samples=CHUNK, cicn=cicn, seed=SEED + c).p_f_count[0] * CHUNK)
            for c in range(1, chunks)
        )
        n = chunks * CHUNK
        rows.append(
            {
                "pose": list(p),
                "failures": int(k),
                "n_samples": n,
                "p_f": k / n,
                "p_f_ci95": clopper_pearson(k, n).tolist(),
                "seeds": [SEED, SEED + chunks - 1],
                "chunk_samples": CHUNK,
                "elapsed_s": time.perf_counter() - t0,
            }
        )
        print(f"{p}: {k} of {n:.1e} = {k / n:.3e}")
    obj = {
        "what": "crude Monte Carlo (count) of rmp.reliability.monte_carlo.monte_carlo, paper robot, CICN 0.1",
        "seed_rule": "chunk c of chunk_samples robots has seed SEED + c, c = 0..chunks-1",
        "SEED": SEED,
        "poses": rows,
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(obj, indent=2))
    return obj


def _ot_limit_state(g, dim):
    f = ot.PythonFunction(dim, 1, func_sample=lambda x: np.asarray(g(np.asarray(x)))[:, None])
    vec = ot.CompositeRandomVector(f, ot.RandomVector(ot.Normal(dim)))
    return ot.ThresholdEvent(vec, ot.LessOrEqual(), 0.0)


def openturns_subset(g, dim, target_cov: float, seed: int) -> dict:
    ot.RandomGenerator.SetSeed(seed)
    algo = ot.SubsetSampling(_ot_limit_state(g, dim))
    algo.setMaximumOuterSampling(100)  # N = 100 x 100 = 10^4 per level, one run
    algo.setBlockSize(100)
    t0 = time.perf_counter()
    algo.run()
    r = algo.getResult()
    p, cov = r.getProbabilityEstimate(), r.getCoefficientOfVariation()
    return {
        "p_f": p,
        "cov": cov,
        "p_f_ci95": [max(p * (1 - 1.96 * cov), 0.0), p * (1 + 1.96 * cov)],
        "n_calls": g.n_calls,
        "time_s": time.perf_counter() - t0,
    }


def openturns_form(g, dim) -> dict:
    solver = ot.AbdoRackwitz()
    solver.setStartingPoint(ot.Point(dim, 0.0))
    algo = ot.FORM(solver, _ot_limit_state(g, dim))
    t0 = time.perf_counter()
    try:
        algo.run()
    except RuntimeError as exc:  # the solver gave up
        return {
            "p_f": None,
            "converged": False,
            "why": str(exc)[:200],
            "n_calls": g.n_calls,
            "time_s": time.perf_counter() - t0,
        }
    r = algo.getResult()
    beta = r.getHasoferReliabilityIndex()
    u = np.array(r.getStandardSpaceDesignPoint())
    return {
        "p_f": float(r.getEventProbability()),
        "beta": beta,
        "n_calls": g.n_calls,
        "converged": bool(beta < 30 and abs(float(g(u[None])[0])) < 1e-3),
        "design_point": u.tolist(),
        "time_s": time.perf_counter() - t0,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--make-reference", action="store_true", help="recompute the stored crude Monte Carlo")
    ap.add_argument("--target-cov", type=float, default=0.1, help="subset simulation's CoV target (default 0.1)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the estimators (default 0)")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "bench_rare.json", help="results JSON")
    a = ap.parse_args()
    ref = make_reference() if a.make_reference or not REFERENCE.exists() else json.loads(REFERENCE.read_text())
    m, u, cicn = PAPER_ROBOT.manipulator, PAPER_ROBOT.uncertainty, PAPER_ROBOT.cicn
    out = []
    if ot is None:
        print("OpenTURNS SubsetSampling and FORM skipped: openturns is not installed (pip install '.[baselines]')")
    for r in ref["poses"]:
        p = tuple(r["pose"])
        row = {"pose": r["pose"], "reference": r}
        g = limit_state(m, p, uncertainty=u, cicn=cicn)
        res = subset_p_f(g, g.dim, target_cov=a.target_cov, seed=a.seed)
        row["subset"] = {
            **res.to_dict(),
            "n_calls": g.n_calls,
            "time_s": res.elapsed_s,
            "z_vs_reference": (res.p_f - r["p_f"])
            / math.hypot(res.se, math.sqrt(r["p_f"] * (1 - r["p_f"]) / r["n_samples"])),
        }
        t0 = time.perf_counter()
        e = monte_carlo_of(m, [p], uncertainty=u, n_samples=40_000, cicn=cicn, seed=a.seed)
        k = round(e.p_f_count[0] * 40_000)
        row["crude_40000"] = {
            "p_f": k / 40_000,
            "p_f_ci95": clopper_pearson(k, 40_000).tolist(),
            "n_calls": 40_000,
            "time_s": time.perf_counter() - t0,
        }
        if ot is not None:
            row["openturns_subset"] = openturns_subset(
                limit_state(m, p, uncertainty=u, cicn=cicn), g.dim, a.target_cov, a.seed
            )
            row["openturns_form"] = openturns_form(limit_state(m, p, uncertainty=u, cicn=cicn), g.dim)
        out.append(row)
        s = row["subset"]
        line = (
            f"{p[0]:+.4f} {p[1]:+.4f} {math.degrees(p[2]):+.0f} deg | reference {fmt_p(r['p_f'], r['p_f_ci95'])}"
            f" | subset {fmt_p(s['p_f'], s['p_f_ci95'])} cov {s['cov']:.3f} {s['n_calls']} calls "
            f"{s['time_s']:.2f} s (z {s['z_vs_reference']:+.2f})"
        )
        if ot is not None:
            o, f = row["openturns_subset"], row["openturns_form"]
            line += (
                f" | OT subset {o['p_f']:.3e} cov {o['cov']:.3f} {o['n_calls']} calls {o['time_s']:.2f} s"
                f" | FORM {f['p_f'] if f['p_f'] is not None else 'failed'} ({f['n_calls']} calls, "
                f"converged {f['converged']})"
            )
        print(line)
    a.out.write_text(
        json.dumps(
            {"target_cov": a.target_cov, "seed": a.seed, "two_regions_pose": list(TWO_REGIONS), "rows": out}, indent=2
        )
    )
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
