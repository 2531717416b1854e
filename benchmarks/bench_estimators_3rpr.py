"""First-order P_F of the planar 3RPR (assets/robots/3rpr.toml) against count Monte Carlo on the stratified
design of `bench_estimators.py` (CICN band, workspace edge, usable).

    python benchmarks/bench_estimators_3rpr.py [--counts 300 150 100] [--samples 40000]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from rmp.io.robot import load_robot
from rmp.reliability.evaluation import compare, stratified_poses
from rmp.reliability.first_order import FirstOrderEstimator


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", type=int, nargs=3, default=[300, 150, 100])
    ap.add_argument("--samples", type=int, default=40_000)
    args = ap.parse_args()
    r = load_robot(Path(__file__).resolve().parents[1] / "assets" / "robots" / "3rpr.toml", on_warning=None)
    m, u = r.manipulator, r.uncertainty
    poses, strata = stratified_poses(m, cicn=r.cicn, counts=tuple(args.counts), seed=1, uncertainty=u)
    table = compare(
        {"first-order": FirstOrderEstimator(m, u, cicn=r.cicn)},
        m,
        poses,
        strata,
        n_samples=args.samples,
        cicn=r.cicn,
        uncertainty=u,
    )
    print(json.dumps({"counts": args.counts, "n_samples": args.samples, **table}, indent=2))


if __name__ == "__main__":
    main()
