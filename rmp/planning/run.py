"""One entry point for every planner: a task in, a `PlanResult` out.

    plan_task(m, estimator, fmap, start, goal, planner="graph" | "ga", ...)

- ``graph`` (default): the shortest motion meeting the constraint along the whole path, optimal up to
  its lattice (`rmp.planning.graph`).
- ``ga``: the paper's genetic planner (`rmp.planning.ga`), with the whole-path check by default and the
  paper's waypoint check as ``GASettings(check="waypoints")``.
Both take ``on_progress`` and ``cancel`` and return the same `PlanResult` (planner-specific settings
in ``result.settings``), so the CLI, the session and the app treat them alike. `run_plan` does the
same on the shipped map and estimator (the README's Python entry point).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Literal

from numpy.typing import ArrayLike

from rmp.arch import Geometry, arch_of
from rmp.arch.poses import as_poses
from rmp.collision.obstacles import Obstacles
from rmp.errors import InvalidParameter
from rmp.io.assets import EstimatorName, check_map_for, estimator_for, map_for
from rmp.io.robot import Robot
from rmp.maps.failure_map import FailureMap
from rmp.planning.ga import GASettings, PlanResult, Progress
from rmp.planning.ga import plan as plan_ga
from rmp.planning.graph import GraphSettings, plan_graph
from rmp.planning.task import free_third
from rmp.reliability.constants import DEFAULT_LINK_RADIUS, DEFAULT_MAX_P_F
from rmp.reliability.estimator import Estimator

if TYPE_CHECKING:
    from rmp.planning.timing.objective import TimeCost

Planner = Literal["graph", "ga"]
Strategy = Literal["reliable", "unreliable"]
PLANNERS = ("graph", "ga")


def default_graph_settings(m: Geometry) -> GraphSettings:
    """The graph planner's default settings for geometry m's architecture (`Architecture.graph_defaults` over the
    planar defaults)."""
    values: dict[str, Any] = dict(arch_of(m).graph_defaults)
    return GraphSettings(**values)


def plan_task(
    m: Geometry,
    estimator: Estimator,
    fmap: FailureMap,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    planner: Planner = "graph",
    strategy: Strategy = "reliable",
    seed: int = 0,
    max_p_f: float = 0.001,
    ga_settings: GASettings | None = None,
    graph_settings: GraphSettings | None = None,
    on_progress: Callable[[Progress], None] | None = None,
    report_every: int = 50,
    cancel: threading.Event | None = None,
    obstacles: Obstacles | None = None,
    link_radius: float = DEFAULT_LINK_RADIUS,
    edge_cost: TimeCost | None = None,
) -> PlanResult:
    """Plan start -> goal (each (x, y, alpha)) with the chosen planner; the map gives CICN and the Reliable CICN.
    With `obstacles` the plan keeps the mechanism (capsules of `link_radius` [m]) clear of them
    (`rmp.collision.clearance`). `edge_cost`: the graph planner's time objective (`plan_graph`)."""
    from rmp.maps.reliable_cicn import reliable_cicn_at, reliable_curve

    if planner not in PLANNERS:
        raise InvalidParameter(f"planner must be one of {', '.join(PLANNERS)}, got {planner!r}")
    if edge_cost is not None and planner != "graph":
        raise InvalidParameter("the time objective is the graph planner's (--planner graph)")
    alphas = [float(as_poses(p, name=n)[0, 2]) for p, n in ((start, "start"), (goal, "goal"))]
    for a in alphas:
        fmap.check_alpha_range(a)
    # the Reliable CICN over alpha (a constant-alpha task uses its value there, as `reliable_cicn_at` gives it)
    # (and over z for a spatial robot among obstacles, whose path may leave the endpoints' z: `free_third`)
    curve = abs(alphas[1] - alphas[0]) > 1e-12 or free_third(m, obstacles)
    rc = reliable_curve(fmap) if curve else reliable_cicn_at(fmap, alphas[0])
    if planner == "graph":
        return plan_graph(
            m,
            estimator,
            start,
            goal,
            strategy=strategy,
            cicn=fmap.cicn,
            reliable_cicn=rc,
            max_p_f=max_p_f,
            settings=graph_settings or default_graph_settings(m),
            on_progress=on_progress,
            cancel=cancel,
            seed=seed,
            obstacles=obstacles,
            link_radius=link_radius,
            edge_cost=edge_cost,
        )
    return plan_ga(
        m,
        estimator,
        start,
        goal,
        strategy=strategy,
        cicn=fmap.cicn,
        reliable_cicn=rc,
        settings=ga_settings or GASettings(),
        seed=seed,
        max_p_f=max_p_f,
        on_progress=on_progress,
        report_every=report_every,
        cancel=cancel,
        obstacles=obstacles,
        link_radius=link_radius,
    )


def run_plan(
    start: ArrayLike,
    goal: ArrayLike,
    *,
    planner: Planner = "graph",
    strategy: Strategy = "reliable",
    seed: int = 0,
    estimator: Estimator | EstimatorName = "first-order",
    settings: GASettings | None = None,
    graph_settings: GraphSettings | None = None,
    max_p_f: float = 0.001,
    on_progress: Callable[[Progress], None] | None = None,
    cancel: threading.Event | None = None,
    robot: Robot | None = None,
    fmap: FailureMap | None = None,
    obstacles: Obstacles | None = None,
    edge_cost: TimeCost | None = None,
) -> tuple[FailureMap, PlanResult]:
    """Plan for a robot (`rmp.io.robot.Robot`, default the paper's) on its map and estimator; returns (map, result).
    obstacles: kept clear of by the robot's collision model (its [collision] link_radius)."""
    from rmp.io.robot import PAPER_ROBOT

    robot = robot or PAPER_ROBOT
    fmap = fmap or map_for(robot)
    result = plan(
        robot,
        start,
        goal,
        planner=planner,
        strategy=strategy,
        seed=seed,
        max_p_f=max_p_f,
        estimator=estimator,
        obstacles=obstacles,
        fmap=fmap,
        ga_settings=settings,
        graph_settings=graph_settings,
        on_progress=on_progress,
        cancel=cancel,
        edge_cost=edge_cost,
    )
    return fmap, result


def plan(
    robot: Robot,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    planner: Planner = "graph",
    strategy: Strategy = "reliable",
    seed: int = 0,
    max_p_f: float = DEFAULT_MAX_P_F,
    estimator: Estimator | EstimatorName = "first-order",
    obstacles: Obstacles | None = None,
    fmap: FailureMap | None = None,
    ga_settings: GASettings | None = None,
    graph_settings: GraphSettings | None = None,
    on_progress: Callable[[Progress], None] | None = None,
    cancel: threading.Event | None = None,
    edge_cost: TimeCost | None = None,
) -> PlanResult:
    """A reliable motion of a robot from `start` to `goal` (`rmp plan`).

    Args:
        robot: the robot (`rmp.load_robot`): its map, estimator, CICN and collision radius are its own.
        start: (3,) pose [m, m, rad] where the motion starts; its alpha may differ from the goal's (a turning
            motion).
        goal: (3,) pose [m, m, rad] where the motion ends.
        planner: "graph" (the shortest motion meeting the constraint along the whole path, optimal up to its
            lattice) or "ga" (the paper's genetic planner).
        strategy: "reliable" (ICN above the Reliable CICN and P_bar_F <= max_p_f everywhere) or "unreliable"
            (the paper's baseline: ICN above CICN only).
        seed: the planner's seed; the same seed gives the same plan.
        max_p_f: EPS of the chance constraint on P_bar_F at every point.
        estimator: "first-order", "ann" or an estimator object made for this robot.
        obstacles: `rmp.load_obstacles`; the mechanism keeps clear of them.
        fmap: the robot's failure map, if already at hand (default `rmp.failure_map(robot)`).
        ga_settings: the GA's own settings (the paper's waypoint check: ``GASettings(check="waypoints")``).
        graph_settings: the graph planner's own settings.
        on_progress: called with a `Progress` as the planner goes.
        cancel: set it to stop the planner (the GA keeps its best path so far).
        edge_cost: the graph planner's time objective (`rmp.planning.timing.objective.TimeCost`); None: length.

    Returns:
        `PlanResult`: `waypoints` (n, 3), `feasible`, `path_length`, `path` (its whole-path report), `to_dict()`.
    """
    fmap = map_for(robot) if fmap is None else fmap
    check_map_for(fmap, robot, "the map given")
    est = estimator_for(robot, estimator) if isinstance(estimator, str) else estimator
    result = plan_task(
        robot.manipulator,
        est,
        fmap,
        start,
        goal,
        planner=planner,
        strategy=strategy,
        seed=seed,
        max_p_f=max_p_f,
        ga_settings=ga_settings,
        graph_settings=graph_settings,
        on_progress=on_progress,
        cancel=cancel,
        obstacles=obstacles,
        link_radius=robot.link_radius,
        edge_cost=edge_cost,
    )
    result.robot = robot.to_dict()
    return result
