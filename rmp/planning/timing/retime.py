"""A path in, a time-optimal trajectory at a fixed time step out (`rmp retime`, `rmp plan --timing`).

    retime(robot, waypoints, dt=0.001, blend=None, rules=None) -> TimedTrajectory

The path is cut into stop-to-stop pieces (`rmp.planning.timing.blend`: one per segment, or segments joined by the
corner arcs that passed the check), each timed time-optimally from rest to rest (`rmp.planning.timing.topp`) and
sampled every dt (`rmp.planning.timing.sampling`). The rows are then checked as a user would check them: finite
differences of the written joint positions, against the limits; where they exceed a limit by more than 1 % the
TOPP-RA grid is refined and the path timed again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from rmp.errors import InvalidParameter
from rmp.maps.thresholds import Threshold
from rmp.paths.sample import as_path
from rmp.paths.trajectory import trajectory_columns
from rmp.planning.timing.blend import Corner, PathRules, blended_paths
from rmp.planning.timing.limits import JointLimits, actuated
from rmp.planning.timing.path import JointPath, PosePath
from rmp.planning.timing.sampling import Samples, finite_difference_ratios, rate_columns, sample_pieces
from rmp.planning.timing.topp import GRID_STEP, Timing, binding, time_optimal

if TYPE_CHECKING:
    from rmp.io.robot import Robot

DEFAULT_DT = 0.001  # [s] the trajectory's time step
FD_TOLERANCE = 0.01  # the written positions may exceed a limit by this fraction at most (finite differences)


def check_dt(dt: float) -> float:
    """A time step [s] in [1e-5, 0.1]; InvalidParameter names it otherwise."""
    dt = float(dt)
    if not (math.isfinite(dt) and 1e-5 <= dt <= 0.1):
        raise InvalidParameter(f"--dt must lie in [1e-05, 0.1] s, got {dt:g}")
    return dt


def limits_of(robot: Robot) -> JointLimits:
    """The robot's [limits]; InvalidParameter in one line, saying what to add, when its file has none."""
    if robot.limits is None:
        unit = actuated(robot.arch).unit
        where = f"add one to {robot.source}" if robot.source else "write a robot file with one and pass it with --robot"
        raise InvalidParameter(
            f"the robot {robot.name} has no [limits] table: {where} (joint_speed [{unit}/s] and "
            f"joint_acceleration [{unit}/s^2], optional tool_speed [m/s]) to time its motions"
        )
    return robot.limits


@dataclass(frozen=True)
class TimedTrajectory:
    """A time-optimal trajectory along a path, at a fixed time step.

    Attributes:
        columns: the CSV's columns by header (``t_s`` first), each (N,).
        dt: the time step [s]; duration: the last row's time [s] (every piece rounded up to whole steps);
        optimal_duration: the sum of the pieces' TOPP-RA durations before rounding [s].
        limits: the limits used; corners: what became of each interior waypoint (`Corner`).
        pieces: per stop-to-stop piece: its arc length, duration, blends, and which limit binds where.
        limit_check: the largest ratio to each limit of the finite differences of the rows' positions.
        path: the whole-path report of the timed path when corners were blended (else None).
    """

    columns: dict[str, np.ndarray]
    dt: float
    duration: float
    optimal_duration: float
    limits: JointLimits
    corners: list[Corner]
    pieces: list[dict[str, Any]]
    limit_check: dict[str, float]
    path: Any = field(default=None)

    def to_dict(self) -> dict[str, Any]:
        """What ``--json`` writes for the trajectory."""
        blends = sum(c.how == "blend" for c in self.corners)
        return {
            "duration_s": self.duration,
            "optimal_duration_s": self.optimal_duration,
            "dt_s": self.dt,
            "rows": len(self.columns["t_s"]),
            "limits": self.limits.to_dict(),
            "corners": "blend where it passes the check, else stop" if blends else "stop at each corner",
            "blended_corners": blends,
            "corner_details": [c.to_dict() for c in self.corners],
            "pieces": self.pieces,
            "limit_check": self.limit_check,
            "starts_and_ends_at_rest": True,
            **({"path": self.path.to_dict()} if self.path is not None else {}),
        }


def time_paths(
    m, paths: list[PosePath], limits: JointLimits, *, grid_step: float = GRID_STEP, tol: float = 0.002
) -> list[tuple[JointPath, Timing]]:
    """Each stop-to-stop path with its time-optimal rest-to-rest `Timing`."""
    jc = actuated(m_arch(m))
    out = []
    for p in paths:
        jp = JointPath(m, p, jc.unit, jc.name)
        out.append((jp, time_optimal(jp, limits, grid_step=grid_step, tol=tol)))
    return out


def m_arch(m):
    """The architecture record of geometry m."""
    from rmp.arch import arch_of

    return arch_of(m)


def retime(
    robot: Robot,
    waypoints: np.ndarray,
    *,
    dt: float = DEFAULT_DT,
    blend: float | None = None,
    rules: PathRules | None = None,
    estimator: Any = None,
    limits: JointLimits | None = None,
) -> TimedTrajectory:
    """The time-optimal trajectory of `robot` along `waypoints` (n, 3) [m, m, rad] at time step `dt` [s].

    Args:
        robot: the robot; its [limits] are used unless `limits` is given.
        waypoints: the path, as planned and checked.
        dt: the rows' time step [s].
        blend: the corner arcs' radius [m of M-length]; None: stop at every corner (the exact path).
        rules: the check a blended corner must pass (needed with `blend`).
        estimator: with it, the rows also give icn and p_f (as the untimed trajectory).
        limits: the limits (default: the robot's).

    Returns:
        `TimedTrajectory`: its `columns` (the CSV) and `to_dict()` (the JSON).
    """
    limits = limits or limits_of(robot)
    dt = check_dt(dt)
    m = robot.manipulator
    wp = as_path(waypoints)
    if blend is not None and not (math.isfinite(blend) and 0 < blend <= 1.0):
        raise InvalidParameter(f"--blend must lie in (0, 1] m, got {blend:g}")
    if blend is not None and rules is None:
        raise InvalidParameter("blending corners needs the plan's check (its threshold, EPS and obstacles)")
    w = np.asarray(robot.arch.metric, float)
    paths, corners = blended_paths(m, wp, w, blend or 0.0, rules if blend else None)
    if not paths:
        raise InvalidParameter("the path has no length: start and goal are the same pose")
    grid_step, tol = GRID_STEP, 0.002
    for _ in range(4):  # refine until the rows' finite differences meet the limits
        timed = time_paths(m, paths, limits, grid_step=grid_step, tol=tol)
        samples = sample_pieces(timed, dt)
        check = finite_difference_ratios(samples.t, samples.q, limits, _tool(robot, samples))
        if max(check.values()) <= 1.0 + FD_TOLERANCE:
            break
        grid_step, tol = grid_step / 4, tol / 2
    jc = actuated(robot.arch)
    cols = {"t_s": samples.t, **trajectory_columns(m, samples.poses, samples.s, estimator=estimator)}
    cols.update(rate_columns(samples, jc.name, jc.unit))
    pieces, s0 = [], 0.0
    for jp, tm in timed:
        pieces.append(
            {
                "s_from_m": s0,
                "s_to_m": s0 + jp.pose_path.length,
                "duration_s": tm.duration,
                "blended_corners": jp.pose_path.arcs,
                "gridpoints": len(tm.s),
                "binding": [
                    {**b, "s_from_m": s0 + b["s_from_m"], "s_to_m": s0 + b["s_to_m"]}
                    for b in binding(jp, limits, tm, jc.name)
                ],
            }
        )
        s0 += jp.pose_path.length
    report = None
    if rules is not None and any(c.how == "blend" for c in corners):
        report = rules.check(m, np.concatenate([p.polyline() for p in paths]))
    return TimedTrajectory(
        columns=cols,
        dt=dt,
        duration=float(samples.t[-1]),
        optimal_duration=float(sum(tm.duration for _, tm in timed)),
        limits=limits,
        corners=corners,
        pieces=pieces,
        limit_check=check,
        path=report,
    )


def _tool(robot: Robot, samples: Samples) -> np.ndarray:
    """(N, d) the rows' translational pose coordinates [m]."""
    trans = [i for i, c in enumerate(robot.arch.pose_coordinates) if c.unit == "m"]
    return samples.poses[:, trans]


def rules_from_plan(robot: Robot, plan: dict, estimator: Any) -> PathRules:
    """The check of a plan JSON (`rmp plan --json`): its threshold (over alpha), EPS and obstacles."""
    from rmp.collision.obstacles import obstacles_from_dict

    curve = plan.get("threshold_curve")
    thr = Threshold(tuple(curve["alphas"]), tuple(curve["values"])) if curve else Threshold.constant(plan["threshold"])
    obstacles = obstacles_from_dict(plan["obstacles"]) if plan.get("obstacles") else None
    return PathRules(
        estimator=estimator,
        cicn=float(plan.get("cicn", robot.cicn)),
        threshold=thr,
        threshold_name="the plan's threshold",
        max_p_f=float(plan.get("eps", 1.0)),
        obstacles=obstacles,
        link_radius=robot.link_radius,
    )


def rules_of_result(result: Any, estimator: Any, link_radius: float) -> PathRules:
    """The check of a `rmp.planning.result.PlanResult`: its threshold (over alpha), EPS and obstacles."""
    return PathRules(
        estimator=estimator,
        cicn=result.cicn,
        threshold=result.icn_threshold,
        threshold_name=result.path.threshold_name if result.path is not None else "the plan's threshold",
        max_p_f=result.max_p_f,
        obstacles=result.obstacles,
        link_radius=link_radius,
    )
