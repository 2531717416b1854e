"""What a planner returns (`PlanResult`) and reports while it runs (`Progress`), for every planner."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from rmp.arch.poses import M_DIAG, turns
from rmp.maps.thresholds import Threshold
from rmp.planning.task import Strategy

if TYPE_CHECKING:
    from rmp.collision.obstacles import Obstacles
    from rmp.paths.check import PathReport
    from rmp.planning.ga import GASettings
    from rmp.planning.graph import GraphSettings

StoppedBy = Literal["max_generations", "stall", "cancelled", "done"]  # "done": a planner without generations


def compact_history(generations: np.ndarray, best: np.ndarray, max_points: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    """A best-cost history (non-decreasing) reduced to its first point, every improvement (with the point just
    before it, so a step plot stays exact) and its last point; beyond max_points, improvements are thinned
    evenly (the first and last are kept). Returns (generations (K,), best (K,))."""
    g, b = np.asarray(generations), np.asarray(best)
    if len(b) <= 2:
        return g.copy(), b.copy()
    change = np.nonzero(b[1:] != b[:-1])[0] + 1
    keep = np.unique(np.concatenate([[0, len(b) - 1], change, change - 1]))
    if len(keep) > max_points:
        keep = np.unique(
            np.concatenate([[0, len(b) - 1], keep[np.linspace(0, len(keep) - 1, max_points - 2).astype(int)]])
        )
    return g[keep].copy(), b[keep].copy()


@dataclass(frozen=True)
class Progress:
    """What the planner reports while it runs."""

    generation: int
    best_cost: float
    best_waypoints: np.ndarray
    mean_icn: float
    mean_p_f: float


@dataclass
class PlanResult:
    """A finished (or stopped) plan; per-point arrays have n_wp + 2 rows including start and goal."""

    strategy: Strategy
    seed: int
    waypoints: np.ndarray
    icn: np.ndarray
    p_f: np.ndarray
    p_f_reliable: np.ndarray
    cost: float
    generations: int
    stopped_by: StoppedBy
    history: np.ndarray  # best cost, compacted (`compact_history`): at generations `history_generations`
    cicn: float
    reliable_cicns: Threshold  # the Reliable CICN over alpha (a constant for a constant-alpha task)
    estimator: str
    elapsed_s: float
    settings: GASettings | GraphSettings | None = None  # the planner's settings, given by every planner
    population: np.ndarray | None = field(default=None, repr=False)  # final (P, n_wp + 2, 3), not in to_dict
    icn_threshold: Threshold | None = None  # the one ICN threshold no point between the endpoints
    # may reach (after endpoint warnings), over alpha; the planners decide it (`rmp.planning.task.task_thresholds`)
    max_p_f: float = 1.0  # EPS of the chance constraint (1: none, the unreliable strategy)
    path: PathReport | None = field(default=None, repr=False)  # the path check of the returned plan
    warnings: list[str] = field(default_factory=list)
    planner: str = "ga"
    bound_length_m: float | None = None  # graph planner: the lattice path's length (optimal up to the lattice)
    history_generations: np.ndarray = field(default_factory=lambda: np.zeros(0))
    obstacles: Obstacles | None = None  # the obstacles the plan avoids (None: none)
    link_radius: float | None = None  # [m] the collision model's capsule radius, with obstacles
    robot: dict | None = None  # the robot's {"name", "hash"}, when made by `rmp.plan` (first in `to_dict`)
    metric: tuple[float, float, float] = field(default=M_DIAG, repr=False)  # the pose metric's weights (`arch.metric`)

    @property
    def feasible(self) -> bool:
        """No point between the endpoints at or below `threshold`, and P_bar_F <= max_p_f everywhere."""
        return bool(self.path.feasible) if self.path is not None else False

    def failure(self) -> str | None:
        """None when the plan meets its own final check; else what fails and where, in one line (the words of
        `rmp plan`'s exit code 3 and of the app's red line). The unreliable strategy is judged by its own
        constraint (ICN above CICN, clear of the obstacles)."""
        if self.feasible:
            return None
        why = "; ".join(self.path.violations()) if self.path is not None else "it was not checked"
        return f"the {self.strategy} plan fails its check: {why or 'not feasible'}"

    @property
    def turns(self) -> bool:
        """Whether the platform turns between the endpoints."""
        return turns(float(self.waypoints[0, 2]), float(self.waypoints[-1, 2]))

    @property
    def threshold(self) -> float:
        """The ICN threshold at the start's alpha (the task's only one at constant alpha)."""
        if self.icn_threshold is None:
            return math.nan
        return float(self.icn_threshold.at(float(self.waypoints[0, 2])))

    @property
    def threshold_curve(self) -> Threshold | None:
        """The ICN threshold over alpha for a turning task; None at constant alpha."""
        return self.icn_threshold if self.turns else None

    @property
    def reliable_cicn(self) -> float:
        """The Reliable CICN at the start's alpha."""
        return float(self.reliable_cicns.at(float(self.waypoints[0, 2])))

    @property
    def reliable_cicn_curve(self) -> Threshold | None:
        """The Reliable CICN over alpha for a turning task; None at constant alpha."""
        return self.reliable_cicns if self.turns else None

    @property
    def mean_icn(self) -> float:
        return float(self.icn.mean())

    @property
    def mean_p_f(self) -> float:
        return float(self.p_f.mean())

    @property
    def path_length(self) -> float:
        """Length in the metric M = diag(1, 1, 1.8/pi) of eq. (11): the plane's length [m] at constant alpha."""
        d = np.diff(self.waypoints, axis=0) * np.asarray(self.metric, float)
        return float(np.linalg.norm(d, axis=1).sum())

    def to_dict(self) -> dict[str, Any]:
        """What `rmp plan --json` writes (the robot first, when known; without the chance bound's keys)."""
        assert self.settings is not None  # every planner gives its settings
        return {
            **({"robot": self.robot} if self.robot is not None else {}),
            "strategy": self.strategy,
            "seed": self.seed,
            "start": self.waypoints[0].tolist(),
            "goal": self.waypoints[-1].tolist(),
            "waypoints": self.waypoints.tolist(),
            "icn": self.icn.tolist(),
            "p_f": self.p_f.tolist(),
            "p_f_reliable": self.p_f_reliable.tolist(),
            "estimator": self.estimator,
            "mean_icn": self.mean_icn,
            "mean_p_f": self.mean_p_f,
            "cost": self.cost,
            "generations": self.generations,
            "stopped_by": self.stopped_by,
            "history": self.history.tolist(),
            "history_generations": self.history_generations.astype(int).tolist(),
            "cicn": self.cicn,
            "reliable_cicn": self.reliable_cicn,
            "elapsed_s": self.elapsed_s,
            "path_length_m": self.path_length,
            "length_m": self.path_length,
            "planner": self.planner,
            "bound_length_m": self.bound_length_m,
            "check": self.settings.check,
            "threshold": self.threshold,
            "eps": self.max_p_f,
            "feasible": self.feasible,
            "violations": self.path.violations() if self.path is not None else [],
            "warnings": list(self.warnings),
            "settings": asdict(self.settings),
            **({"threshold_curve": self.threshold_curve.to_dict()} if self.threshold_curve is not None else {}),
            **(
                {"reliable_cicn_curve": self.reliable_cicn_curve.to_dict()}
                if self.reliable_cicn_curve is not None
                else {}
            ),
            **(self._obstacle_dict(self.obstacles) if self.obstacles else {}),
        }

    def _obstacle_dict(self, obstacles: Obstacles) -> dict[str, Any]:
        """The obstacles (the obstacle file's keys), the link radius and the path's smallest clearance."""
        clear = getattr(self.path, "clearance", None)
        return {
            "obstacles": obstacles.to_dict(),
            "link_radius_m": self.link_radius,
            **(
                {"min_clearance_m": clear.min, "min_clearance_at": clear.to_dict()["min_clearance_at"]}
                if clear is not None
                else {}
            ),
        }
