"""The planning task, shared by every planner: which endpoints are acceptable, and the ICN threshold.

Endpoints are the task's, not the planner's: each must be in the workspace with ICN > CICN. One with
CICN < ICN <= the strategy's threshold (the Reliable CICN for the reliable strategy) is accepted with a
warning that gives its P_bar_F, and the threshold for that task is lowered to 0.005 below its ICN (never
below CICN), so that a path can leave it.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from rmp.errors import InvalidParameter, InvalidTask
from rmp.estimators import check_alpha, p_bar_f
from rmp.arch import Geometry, nominal_icn
from rmp.poses import as_poses, fmt_pose

Strategy = Literal["reliable", "unreliable"]


def threshold_for(strategy: Strategy, cicn: float, reliable_cicn: float) -> tuple[float, str]:
    """The ICN threshold a strategy plans against, and its name."""
    return (reliable_cicn, "Reliable CICN") if strategy == "reliable" else (cicn, "CICN")


def endpoint_problem(m: Geometry, pose: np.ndarray, cicn: float) -> str | None:
    """Why one start or goal pose (3,) cannot be planned from: "outside the workspace", "ICN ... <= CICN ...",
    or None."""
    v = float(nominal_icn(m, np.asarray(pose, float)[None])[0])
    if v <= 0:
        return "outside the workspace"
    if v <= cicn:
        return f"ICN {v:.4f} <= CICN {cicn:.4f}"
    return None


def endpoint_warning(m: Geometry, estimator, pose: np.ndarray, cicn: float, threshold: float,
                     label: str) -> str | None:
    """A warning for an endpoint with CICN < ICN <= threshold (it is accepted), giving its P_bar_F; else None."""
    v = float(nominal_icn(m, np.asarray(pose, float)[None])[0])
    if not (cicn < v <= threshold):
        return None
    p = float(p_bar_f(estimator, np.asarray(pose, float)[None], np.array([v]), cicn)[0])
    return f"ICN {v:.4f} <= {label} {threshold:.4f} (P_F {100 * p:.3g} %)"


def task_threshold(m: Geometry, start: np.ndarray, goal: np.ndarray, cicn: float, threshold: float) -> float:
    """The strategy's threshold, lowered to 0.005 below an endpoint's ICN that lies under it (never below CICN)."""
    low = float(nominal_icn(m, np.array([start, goal])).min())
    return threshold if low > threshold else max(cicn, min(threshold, low - 0.005))


def validate_task(m: Geometry, estimator, start, goal, strategy: Strategy, cicn: float,
                  reliable_cicn: float) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Check a task; returns start, goal as (3,) arrays and warnings (one line each).

    Raises InvalidTask / InvalidParameter.
    """
    if strategy not in ("reliable", "unreliable"):
        raise InvalidParameter(f"strategy must be reliable or unreliable, got {strategy!r}")
    start, goal = as_poses(start, name="start")[0], as_poses(goal, name="goal")[0]
    if np.allclose(start, goal, atol=1e-12):
        raise InvalidTask(f"start and goal are the same pose {fmt_pose(start)}")
    if abs(start[2] - goal[2]) > 1e-12:
        raise InvalidTask(f"planning is at constant alpha (as in the paper): start alpha "
                          f"{math.degrees(start[2]):.4g} deg != goal alpha {math.degrees(goal[2]):.4g} deg")
    check_alpha(estimator, np.array([start, goal]))
    threshold, label = threshold_for(strategy, cicn, reliable_cicn)
    warnings = []
    for name, p in (("start", start), ("goal", goal)):
        why = endpoint_problem(m, p, cicn)
        if why is not None:
            verb = "is" if why.startswith("outside") else "has"
            raise InvalidTask(f"{name} {fmt_pose(p)} {verb} {why}")
        w = endpoint_warning(m, estimator, p, cicn, threshold, label)
        if w is not None:
            warnings.append(f"{name} {fmt_pose(p)} has {w}; accepted")
    return start, goal, warnings


