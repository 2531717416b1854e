"""Baseline planners for side-by-side benchmarks against the GA (`rmp.planner`).

`plan_ompl` runs OMPL's RRT* or BIT* on exactly the GA's constraint (the same `SegmentChecker` for every
motion) and returns a `rmp.planner.ga.PlanResult`. OMPL is optional (`pip install -e .[baselines]`):
without it `OMPL_AVAILABLE` is False, `OMPL_MISSING_REASON` says why, and `plan_ompl` raises `RmpError`.
"""

from rmp.baselines.ompl_planner import ALGORITHMS, OMPL_AVAILABLE, OMPL_MISSING_REASON, plan_ompl, point_valid

__all__ = ["ALGORITHMS", "OMPL_AVAILABLE", "OMPL_MISSING_REASON", "plan_ompl", "point_valid"]
