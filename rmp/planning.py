"""One entry point for every planner: a task in, a `PlanResult` out.

    plan_task(m, estimator, fmap, start, goal, planner="graph" | "ga", ...)

- ``graph`` (default): the shortest motion meeting the constraint along the whole path, optimal up to
  its lattice (`rmp.planner.graph`).
- ``ga``: the paper's genetic planner (`rmp.planner.ga`), with the whole-path check by default and the
  paper's waypoint check as ``GASettings(check="waypoints")``.
Both take ``on_progress`` and ``cancel`` and return the same `PlanResult` (planner-specific settings
in ``result.settings``), so the CLI, the session and the app treat them alike. `run_plan` does the
same on the shipped map and estimator (the README's Python entry point).
"""

from __future__ import annotations

import threading
from typing import Callable, Literal


from rmp.constants import DEFAULT_LINK_RADIUS
from rmp.errors import InvalidParameter
from rmp.obstacles import Obstacles
from rmp.arch import Geometry
from rmp.poses import as_poses
from rmp.maps import FailureMap
from rmp.planner.ga import GASettings, PlanResult, Progress, plan
from rmp.planner.graph import GraphSettings, plan_graph

Planner = Literal["graph", "ga"]
PLANNERS = ("graph", "ga")


def plan_task(m: Geometry, estimator, fmap: FailureMap, start, goal, *, planner: Planner = "graph",
              strategy: str = "reliable", seed: int = 0, max_p_f: float = 0.001,
              ga_settings: GASettings | None = None, graph_settings: GraphSettings | None = None,
              on_progress: Callable[[Progress], None] | None = None, report_every: int = 50,
              cancel: threading.Event | None = None, obstacles: Obstacles | None = None,
              link_radius: float = DEFAULT_LINK_RADIUS) -> PlanResult:
    """Plan start -> goal (each (x, y, alpha)) with the chosen planner; the map gives CICN and the Reliable CICN.
    With `obstacles` the plan keeps the mechanism (capsules of `link_radius` [m]) clear of them (`rmp.clearance`)."""
    from rmp.reliable_cicn import reliable_cicn_at, reliable_curve

    if planner not in PLANNERS:
        raise InvalidParameter(f"planner must be one of {', '.join(PLANNERS)}, got {planner!r}")
    alphas = [float(as_poses(p, name=n)[0, 2]) for p, n in ((start, "start"), (goal, "goal"))]
    for a in alphas:
        fmap.check_alpha_range(a)
    # the Reliable CICN over alpha (a constant-alpha task uses its value there, as `reliable_cicn_at` gives it)
    rc = reliable_curve(fmap) if abs(alphas[1] - alphas[0]) > 1e-12 else reliable_cicn_at(fmap, alphas[0])
    if planner == "graph":
        return plan_graph(m, estimator, start, goal, strategy=strategy, cicn=fmap.cicn, reliable_cicn=rc,
                          max_p_f=max_p_f, settings=graph_settings or GraphSettings(), on_progress=on_progress,
                          cancel=cancel, seed=seed, obstacles=obstacles, link_radius=link_radius)
    return plan(m, estimator, start, goal, strategy=strategy, cicn=fmap.cicn, reliable_cicn=rc,
                settings=ga_settings or GASettings(), seed=seed, max_p_f=max_p_f, on_progress=on_progress,
                report_every=report_every, cancel=cancel, obstacles=obstacles, link_radius=link_radius)


def run_plan(start, goal, *, planner: Planner = "graph", strategy: str = "reliable", seed: int = 0,
             estimator: str = "first-order", settings: GASettings | None = None,
             graph_settings: GraphSettings | None = None, max_p_f: float = 0.001, on_progress=None,
             cancel=None, robot=None, fmap: FailureMap | None = None,
             obstacles: Obstacles | None = None) -> tuple[FailureMap, PlanResult]:
    """Plan for a robot (`rmp.robot.Robot`, default the paper's) on its map and estimator; returns (map, result).
    obstacles: kept clear of by the robot's collision model (its [collision] link_radius)."""
    from rmp.assets import estimator_for, map_for
    from rmp.robot import PAPER_ROBOT

    robot = robot or PAPER_ROBOT
    fmap = fmap or map_for(robot)
    est = estimator_for(robot, estimator)
    return fmap, plan_task(robot.manipulator, est, fmap, start, goal, planner=planner, strategy=strategy, seed=seed,
                           max_p_f=max_p_f, ga_settings=settings, graph_settings=graph_settings,
                           on_progress=on_progress, cancel=cancel, obstacles=obstacles,
                           link_radius=robot.link_radius)
