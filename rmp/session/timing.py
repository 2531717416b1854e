"""The plan's timing in a session: the time-optimal trajectory along the checked path under the robot's [limits]
(stopping at every corner, as ``rmp plan --timing`` does), the time at a point of the path and back, and one run of
Animate at a speed relative to real time. No GUI code: the app's Plan tab shows these values.

    plan_timing(robot, waypoints, estimator) -> PlanTiming | None   (None: the robot file has no [limits])
    Playback(timing, start=0.0, speed=1.0).fraction(elapsed_s)    (the fraction of the path's arc length)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from rmp.errors import InvalidParameter
from rmp.planning.timing.limits import acceleration_unit, speed_unit
from rmp.planning.timing.retime import DEFAULT_DT, TimedTrajectory, retime

if TYPE_CHECKING:
    from rmp.io.robot import Robot

NO_LIMITS = "no [limits] in the robot file: no timing"
UNTIMED_S = 6.0  # [s] one animation along a plan without timing at 1x (the whole plan, linear in arc length)
SPEEDS = ("0.1x", "0.25x", "0.5x", "1x", "2x", "4x", "10x")  # Animate's speed: times real time


def parse_speed(text: str) -> float:
    """ "2x" -> 2.0; InvalidParameter for anything outside `SPEEDS`."""
    if text not in SPEEDS:
        raise InvalidParameter(f"speed must be one of {', '.join(SPEEDS)}, got {text!r}")
    return float(text.rstrip("x"))


@dataclass(frozen=True)
class PlanTiming:
    """A plan's `rmp.planning.timing.retime.TimedTrajectory` read by time and by fraction of its arc length."""

    timed: TimedTrajectory

    @property
    def duration(self) -> float:
        """[s] from rest at the start to rest at the goal."""
        return self.timed.duration

    @property
    def t(self) -> np.ndarray:
        """(N,) the rows' times [s]."""
        return self.timed.columns["t_s"]

    @property
    def _s(self) -> np.ndarray:
        return self.timed.columns["s_m"]

    def fraction_at(self, t: float) -> float:
        """The fraction in [0, 1] of the path's arc length reached at time `t` [s] (clipped to the motion)."""
        s = self._s
        return float(np.interp(t, self.t, s) / s[-1]) if s[-1] > 0 else 1.0

    def time_at(self, fraction: float) -> float:
        """The time [s] at which the motion reaches `fraction` of the arc length (the first such time)."""
        s, t = self._s, self.t
        target = float(np.clip(fraction, 0.0, 1.0)) * s[-1]
        k = int(np.searchsorted(s, target, side="left"))
        if k <= 0:
            return 0.0
        if k >= len(s):
            return float(t[-1])
        return float(t[k - 1] + (t[k] - t[k - 1]) * (target - s[k - 1]) / max(s[k] - s[k - 1], 1e-300))

    def velocities(self) -> dict[str, np.ndarray]:
        """The actuated joints' velocity columns by CSV header (dtheta_1_rad_s, ...), each (N,)."""
        k = len(self.timed.limits.joint_speed)
        names = [c for c in self.timed.columns if c[0] == "d" and c[:2] != "dd" and c.endswith("_s")]
        return {c: self.timed.columns[c] for c in names[:k]}

    def summary(self) -> str:
        """The Plan tab's line: the duration and the limits it was timed under."""
        lim = self.timed.limits
        v, a = (_values(x) for x in (lim.joint_speed, lim.joint_acceleration))
        tool = f", tool speed {lim.tool_speed:g} m/s" if lim.tool_speed is not None else ""
        stops = len(self.timed.corners)
        return (
            f"**Duration {self.duration:.3f} s** (time-optimal, TOPP-RA, under the robot's [limits]: joint speed "
            f"{v} {speed_unit(lim.unit)}, acceleration {a} {acceleration_unit(lim.unit)}{tool}; at rest at the "
            f"start, the goal and each of the {stops} corners)"
        )


def _values(x: tuple[float, ...]) -> str:
    return f"{x[0]:g}" if len(set(x)) == 1 else "/".join(f"{v:g}" for v in x)


def plan_timing(robot: Robot, waypoints: np.ndarray, estimator: Any = None, dt: float = DEFAULT_DT):
    """The `PlanTiming` of `waypoints` (n, 3) for `robot` (stopping at every corner, rows every `dt` [s], icn and p_f
    with `estimator`), or None when the robot has no [limits]."""
    if robot.limits is None:
        return None
    return PlanTiming(retime(robot, waypoints, dt=dt, estimator=estimator))


@dataclass(frozen=True)
class Playback:
    """One run of Animate from `start` (a fraction of the arc length) to the goal at `speed` times real time: along
    the timed trajectory with a `PlanTiming`, else the whole plan in `UNTIMED_S` / speed, linear in arc length."""

    timing: PlanTiming | None
    start: float = 0.0
    speed: float = 1.0

    @property
    def _t0(self) -> float:
        return self.timing.time_at(self.start) if self.timing is not None else self.start * UNTIMED_S

    @property
    def wall_s(self) -> float:
        """[s] of wall-clock time the run takes."""
        end = self.timing.duration if self.timing is not None else UNTIMED_S
        return max(end - self._t0, 0.0) / self.speed

    def fraction(self, elapsed: float) -> float:
        """The fraction of the arc length shown `elapsed` [s] of wall-clock time after the run began."""
        t = self._t0 + max(float(elapsed), 0.0) * self.speed
        if self.timing is None:
            return float(min(t / UNTIMED_S, 1.0))
        return self.timing.fraction_at(min(t, self.timing.duration))

    def plan_time(self, elapsed: float) -> float:
        """The motion's time [s] shown `elapsed` [s] after the run began (the untimed plan's nominal time)."""
        end = self.timing.duration if self.timing is not None else UNTIMED_S
        return float(min(self._t0 + max(float(elapsed), 0.0) * self.speed, end))
