"""The planning task being edited: endpoints with their own orientations, strategy, seed, EPS, the planner and
its settings, and the obstacles. The app, the session and task files share this one record."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from rmp.arch import arch_of
from rmp.arch.poses import PoseCoordinate, turns
from rmp.collision.obstacles import NO_OBSTACLES, Obstacles
from rmp.planning.ga import GASettings
from rmp.planning.graph import GraphSettings
from rmp.planning.run import default_graph_settings
from rmp.planning.task import Strategy
from rmp.reliability.constants import DEFAULT_MAX_P_F

if TYPE_CHECKING:
    from rmp.planning.run import Planner

DEFAULT_ALPHA = float(np.pi / 6)  # [rad] the paper's task 1


@dataclass(init=False, frozen=True)
class Task:
    """The task being edited: endpoints (x, y) [m] with their own platform orientations [rad], strategy, seed,
    EPS and the planners' settings. A path is linear in (x, y, alpha) between waypoints, so a task with
    alpha_start != alpha_goal turns the platform along the way.

    `Task(alpha=a)` (and `replace(task, alpha=a)`, `session.update(alpha=a)`) sets both alphas: a
    constant-orientation task, as before endpoints had their own. `task.alpha` reads the start's alpha (the
    task's only alpha when it does not turn). Frozen and hashable: `endpoints()` is what makes two plans plans
    of the same task (Compare).
    """

    start: tuple[float, float]
    goal: tuple[float, float]
    alpha_start: float
    alpha_goal: float
    strategy: Strategy
    seed: int
    settings: GASettings
    max_p_f: float  # EPS of the chance constraint (reliable strategy)
    planner: Planner  # "graph" (shortest reliable motion) or "ga" (the paper's)
    graph_settings: GraphSettings
    obstacles: Obstacles  # the work cell's obstacles (`rmp.collision.obstacles`; none by default)
    max_p_f_path: float | None  # EPS_PATH: P_F(path) held by its upper 95 % bound (rmp.planning.chance); None: off

    def __init__(
        self,
        start: tuple[float, float] = (-0.045, 0.215),
        goal: tuple[float, float] = (0.14, -0.18),
        alpha_start: float = DEFAULT_ALPHA,
        alpha_goal: float | None = None,
        strategy: Strategy = "reliable",
        seed: int = 0,
        settings: GASettings | None = None,
        max_p_f: float = DEFAULT_MAX_P_F,
        planner: Planner = "graph",
        graph_settings: GraphSettings | None = None,
        obstacles: Obstacles | None = None,
        max_p_f_path: float | None = None,
        *,
        alpha: float | None = None,
    ) -> None:
        if alpha is not None:  # one alpha for both endpoints
            alpha_start = alpha_goal = alpha
        values = dict(
            start=tuple(start),
            goal=tuple(goal),
            alpha_start=float(alpha_start),
            alpha_goal=float(alpha_start if alpha_goal is None else alpha_goal),
            strategy=strategy,
            seed=seed,
            settings=GASettings() if settings is None else settings,
            max_p_f=max_p_f,
            planner=planner,
            graph_settings=GraphSettings() if graph_settings is None else graph_settings,
            obstacles=NO_OBSTACLES if obstacles is None else obstacles,
            max_p_f_path=None if max_p_f_path is None else float(max_p_f_path),
        )
        for name, value in values.items():
            object.__setattr__(self, name, value)

    @property
    def alpha(self) -> float:
        """The start's alpha [rad] (the only one of a task that does not turn)."""
        return self.alpha_start

    @property
    def turns(self) -> bool:
        """Whether the platform turns: alpha_start != alpha_goal (beyond 1e-12 rad)."""
        return turns(self.alpha_start, self.alpha_goal)

    def endpoint_alpha(self, name: str) -> float:
        """alpha [rad] of "start" or "goal"."""
        return self.alpha_start if name == "start" else self.alpha_goal

    def poses(self) -> tuple[np.ndarray, np.ndarray]:
        """(start, goal) as (x, y, alpha) arrays (3,) [m, m, rad]."""
        return (np.array([*self.start, self.alpha_start]), np.array([*self.goal, self.alpha_goal]))

    def endpoints(self) -> Task:
        """The task's endpoints alone, rounded to 0.1 mm and 1e-6 rad (the panel shows 4 decimals), every other
        field its default: equal for two plans of the same task, whatever their strategy, planner or seed."""
        r = lambda v: round(float(v), 4) + 0.0  # noqa: E731 (+ 0.0: no -0.0)
        a0, a1 = round(self.alpha_start, 6) + 0.0, round(self.alpha_goal, 6) + 0.0
        return Task(
            (r(self.start[0]), r(self.start[1])), (r(self.goal[0]), r(self.goal[1])), a0, a1, obstacles=self.obstacles
        )

    def describe(self, coord: PoseCoordinate | None = None) -> str:
        """The endpoints in words, in the app's units (the task tables and captions show it): "start (x, y) mm →
        goal (x, y) mm, α A°" (or the turn A0 → A1°); where `coord`, the third pose coordinate, is a length (a
        spatial robot's z): "start (x, y, z) mm → goal (x, y, z) mm"."""
        if coord is not None and not coord.angle:
            mm = lambda xy, z: ", ".join(f"{1000 * v:.1f}" for v in (*xy, z))  # noqa: E731
            return f"start ({mm(self.start, self.alpha_start)}) mm → goal ({mm(self.goal, self.alpha_goal)}) mm"
        turn = (
            f"α {math.degrees(self.alpha_start):.1f}° → {math.degrees(self.alpha_goal):.1f}°"
            if self.turns
            else f"α {math.degrees(self.alpha_start):.0f}°"
        )
        return (
            f"start ({1000 * self.start[0]:.1f}, {1000 * self.start[1]:.1f}) mm → goal "
            f"({1000 * self.goal[0]:.1f}, {1000 * self.goal[1]:.1f}) mm, {turn}"
        )


def default_task(m, fmap) -> Task:
    """The task a new session edits: the paper's task 1 for a robot whose third coordinate is an angle; else (a
    spatial robot, poses (x, y, z)) a motion across its map's middle slice, between the two points of that slice
    nearest (-d, 0) and (d, d / 2), d half the slice's reach, where the ICN is above twice the CICN, with the
    graph planner's defaults of its architecture (`rmp.planning.run.default_graph_settings`)."""
    if arch_of(m).third.angle:
        return Task()
    order = np.argsort(fmap.alphas)
    k = int(order[len(order) // 2])
    inside = fmap.in_workspace[k] & (fmap.icn[k] > 2.0 * fmap.cicn)
    if not inside.any():
        inside = fmap.in_workspace[k] & (fmap.icn[k] > fmap.cicn)
    xy = fmap.xy[inside]
    d = 0.5 * float(np.hypot(*xy.T).max())

    def nearest(p) -> tuple[float, float]:
        x, y = xy[int(np.argmin(np.hypot(*(xy - p).T)))]
        return round(float(x), 4) + 0.0, round(float(y), 4) + 0.0

    return Task(
        nearest((-d, 0.0)), nearest((d, 0.5 * d)), alpha=float(fmap.alphas[k]), graph_settings=default_graph_settings(m)
    )
