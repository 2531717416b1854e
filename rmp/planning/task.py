"""The planning task, shared by every planner: which endpoints are acceptable, and the ICN threshold.

Endpoints are the task's, not the planner's: each must be in the workspace with ICN > CICN. One with
CICN < ICN <= the strategy's threshold (the Reliable CICN for the reliable strategy) is accepted with a
warning that gives its P_bar_F, and the threshold for that task is lowered to 0.005 below its ICN (never
below CICN), so that a path can leave it.

Turning tasks (start alpha != goal alpha) are planned with the threshold as a function of alpha
(`rmp.maps.thresholds.Threshold`: the Reliable CICN over alpha from the map, `rmp.maps.reliable_cicn.reliable_curve`);
every point is held to the threshold at its own alpha. A number is a constant threshold. So is a spatial robot's
task among obstacles (`free_third`: its path may leave the endpoints' z to rise over a wall), at equal start and goal
z too.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from rmp.arch import Geometry, arch_of, nominal_icn
from rmp.arch.poses import as_poses, fmt_pose, turns
from rmp.errors import InvalidParameter, InvalidTask
from rmp.maps.thresholds import Threshold, as_threshold
from rmp.reliability.estimator import check_alpha, p_bar_f

Strategy = Literal["reliable", "unreliable"]
STRATEGIES: tuple[str, ...] = ("reliable", "unreliable")


def threshold_for(strategy: Strategy, cicn: float, reliable_cicn: float | Threshold) -> tuple[Threshold, str]:
    """The ICN threshold (over alpha) a strategy plans against, and its name."""
    if strategy == "reliable":
        return as_threshold(reliable_cicn), "Reliable CICN"
    return Threshold.constant(cicn), "CICN"


def endpoint_problem(m: Geometry, pose: np.ndarray, cicn: float) -> str | None:
    """Why one start or goal pose (3,) cannot be planned from: "outside the workspace", "ICN ... <= CICN ...",
    or None."""
    v = float(nominal_icn(m, np.asarray(pose, float)[None])[0])
    if v <= 0:
        return "outside the workspace"
    if v <= cicn:
        return f"ICN {v:.4f} <= CICN {cicn:.4f}"
    return None


def endpoint_warning(m: Geometry, estimator, pose: np.ndarray, cicn: float, threshold: float, label: str) -> str | None:
    """A warning for an endpoint with CICN < ICN <= threshold (it is accepted), giving its P_bar_F; else None."""
    v = float(nominal_icn(m, np.asarray(pose, float)[None])[0])
    if not (cicn < v <= threshold):
        return None
    p = float(p_bar_f(estimator, np.asarray(pose, float)[None], np.array([v]), cicn)[0])
    pf = f"{100 * p:.3g} %" if 100 * p >= 1e-9 else "< 1e-9 %"  # as the app prints a tiny probability
    return f"ICN {v:.4f} <= {label} {threshold:.4f} (P̄_F {pf})"


def task_threshold(
    m: Geometry, start: np.ndarray, goal: np.ndarray, cicn: float, threshold: float | Threshold
) -> Threshold:
    """The strategy's threshold, lowered to 0.005 below an endpoint's ICN that lies under the threshold at its
    alpha (never below CICN)."""
    thr = as_threshold(threshold)
    ends = np.array([start, goal])
    v = nominal_icn(m, ends)
    under = v <= np.array([thr.at(float(p[2])) for p in ends])
    if not under.any():
        return thr
    return thr.lowered(float(v[under].min()) - 0.005, cicn)


def turning(start: np.ndarray, goal: np.ndarray) -> bool:
    """True when the task's orientation changes (start alpha != goal alpha)."""
    return turns(float(start[2]), float(goal[2]))


def free_third(m: Geometry, obstacles) -> bool:
    """True when a path may leave the endpoints' range of the third pose coordinate whatever the task: a spatial
    robot's z (a length, not an angle) among obstacles, which it may have to rise over or pass under."""
    return arch_of(m).third.unit == "m" and bool(obstacles)


def task_reliable_cicn(
    reliable_cicn: float | Threshold, start: np.ndarray, goal: np.ndarray, *, curve: bool = False
) -> Threshold:
    """The Reliable CICN a task plans against: the curve for a turning task (or with `curve`: `free_third`), its
    constant value at the task's alpha otherwise (so a constant-alpha task computes exactly as before curves
    existed)."""
    thr = as_threshold(reliable_cicn)
    return thr if curve or turning(start, goal) else Threshold.constant(float(thr.at(float(start[2]))))


def task_thresholds(
    m: Geometry,
    start: np.ndarray,
    goal: np.ndarray,
    strategy: Strategy,
    cicn: float,
    reliable_cicn: float | Threshold,
    *,
    lower: bool = True,
    curve: bool = False,
) -> tuple[Threshold, Threshold, str]:
    """What every planner plans against, for a validated task: (the Reliable CICN, the strategy's ICN threshold,
    its name), each over alpha (constants for a constant-alpha task, unless `curve`: `free_third`); `lower`: the
    threshold lowered for an endpoint accepted below it (`task_threshold`)."""
    rc = task_reliable_cicn(reliable_cicn, start, goal, curve=curve)
    thr, label = threshold_for(strategy, cicn, rc)
    return rc, (task_threshold(m, start, goal, cicn, thr) if lower else thr), label


def check_max_p_f(max_p_f: float) -> None:
    """Every planner's EPS of the chance constraint P_bar_F <= EPS: InvalidParameter unless it lies in (0, 1]."""
    if not (math.isfinite(max_p_f) and 0.0 < max_p_f <= 1.0):
        raise InvalidParameter(f"max P_F (EPS) must lie in (0, 1], got {max_p_f}")


def validate_task(
    m: Geometry, estimator, start, goal, strategy: Strategy, cicn: float, reliable_cicn: float | Threshold
) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Check a task; returns start, goal as (3,) arrays and warnings (one line each). Start and goal may have
    different alphas (a turning motion); both must lie in the estimator's alpha range.

    Raises InvalidTask / InvalidParameter.
    """
    if strategy not in ("reliable", "unreliable"):
        raise InvalidParameter(f"strategy must be reliable or unreliable, got {strategy!r}")
    start, goal = as_poses(start, name="start")[0], as_poses(goal, name="goal")[0]
    if np.allclose(start, goal, atol=1e-12):
        raise InvalidTask(f"start and goal are the same pose {fmt_pose(start, arch_of(m).pose_coordinates)}")
    if not turning(start, goal):
        goal = np.array([goal[0], goal[1], start[2]])  # within 1e-12 rad: the same orientation, exactly
    check_alpha(estimator, np.array([start, goal]), arch_of(m).pose_coordinates)
    thr, label = threshold_for(strategy, cicn, reliable_cicn)
    warnings = []
    for name, p in (("start", start), ("goal", goal)):
        why = endpoint_problem(m, p, cicn)
        if why is not None:
            verb = "is" if why.startswith("outside") else "has"
            raise InvalidTask(f"{name} {fmt_pose(p, arch_of(m).pose_coordinates)} {verb} {why}")
        w = endpoint_warning(m, estimator, p, cicn, float(thr.at(float(p[2]))), label)
        if w is not None:
            warnings.append(f"{name} {fmt_pose(p, arch_of(m).pose_coordinates)} has {w}; accepted")
    return start, goal, warnings
