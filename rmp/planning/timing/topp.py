"""Time-optimal timing of one path from rest to rest under the joint limits: TOPP-RA (toppra) on q(s).

Problem: along a `JointPath` q(s), s in [0, L] [m], find the path speed sd(s) >= 0 with sd(0) = sd(L) = 0 that
minimizes the duration T = integral ds / sd subject to, for every actuated joint j,
|q_j'(s) sd| <= v_j and |q_j''(s) sd^2 + q_j'(s) sdd| <= a_j, and |p'(s)| sd <= tool_speed (p: the platform's
translational coordinates). TOPP-RA solves it on a grid of s (the "interpolation" discretization of the
acceleration constraint); between gridpoints the path acceleration sdd is constant (toppra's
``ParametrizeConstAccel``), which is what `Timing` integrates exactly.

The constraints hold at the gridpoints; between them q'(s), q''(s) change. `time_optimal` therefore checks the
joint speeds and accelerations at the quarter points of every grid interval and doubles the grid until they meet
the limits to within `tol` (default 0.2 %); it runs TOPP-RA at the limits times (1 - `margin`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint
from toppra.constraint import DiscretizationType

from rmp.errors import InvalidTask
from rmp.planning.timing.limits import JointLimits
from rmp.planning.timing.path import JointPath

MAX_GRID = 1 << 16  # gridpoints of one path at most
GRID_STEP = 0.001  # [m of M-length] the first grid's spacing (at least 100 intervals)
_UNBOUNDED = 1e12  # [m^2/s^2] an sd^2 bound that is no bound


class ToolSpeedConstraint(toppra.constraint.LinearConstraint):
    """|p'(s)| sd <= tool_speed, as a bound on x = sd^2 at each gridpoint (p: the translational coordinates)."""

    def __init__(self, tool_speed: float):
        super().__init__()
        self.tool_speed = float(tool_speed)
        self.dof = -1  # any path
        self._format_string = f"    Tool speed limit: {self.tool_speed} m/s\n"

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        rate = path.tool_rate(gridpoints)
        with np.errstate(divide="ignore"):
            x_max = np.where(rate > 1e-12, (self.tool_speed / np.maximum(rate, 1e-300)) ** 2, _UNBOUNDED)
        xbound = np.column_stack([np.zeros(len(gridpoints)), np.minimum(x_max, _UNBOUNDED)])
        return None, None, None, None, None, None, xbound


@dataclass(frozen=True)
class Timing:
    """A rest-to-rest timing of one path: the path speed at gridpoints, constant path acceleration between them.

    Attributes:
        s: (N,) gridpoints [m of M-length], 0 to the path's length.
        sd: (N,) path speed ds/dt at them [m/s]; sd[0] = sd[-1] = 0.
    """

    s: np.ndarray
    sd: np.ndarray

    @property
    def sdd(self) -> np.ndarray:
        """(N - 1,) the constant path acceleration on each grid interval [m/s^2]."""
        return np.diff(self.sd**2) / (2 * np.diff(self.s))

    @property
    def t(self) -> np.ndarray:
        """(N,) the time at each gridpoint [s]."""
        dt = 2 * np.diff(self.s) / np.maximum(self.sd[:-1] + self.sd[1:], 1e-300)
        return np.concatenate([[0.0], np.cumsum(dt)])

    @property
    def duration(self) -> float:
        """T [s]."""
        return float(self.t[-1])

    def state(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, sd, sdd) at times t (M,) in [0, T] [s]: [m], [m/s], [m/s^2]."""
        tg, u = self.t, self.sdd
        t = np.clip(np.asarray(t, float), 0.0, tg[-1])
        i = np.clip(np.searchsorted(tg, t, side="right") - 1, 0, len(u) - 1)
        tau = t - tg[i]
        sd = np.maximum(self.sd[i] + u[i] * tau, 0.0)
        s = np.minimum(self.s[i] + self.sd[i] * tau + 0.5 * u[i] * tau**2, self.s[i + 1])
        return np.clip(s, 0.0, self.s[-1]), sd, u[i]


def _solve(path: JointPath, limits: JointLimits, grid: np.ndarray, scale: float) -> Timing:
    v = np.asarray(limits.joint_speed, float) * scale
    a = np.asarray(limits.joint_acceleration, float) * scale
    cons: list = [
        toppra.constraint.JointVelocityConstraint(v),
        toppra.constraint.JointAccelerationConstraint(a, discretization_scheme=DiscretizationType.Interpolation),
    ]
    if limits.tool_speed is not None:
        cons.append(ToolSpeedConstraint(limits.tool_speed * scale))
    algo = toppra.algorithm.TOPPRA(cons, path, gridpoints=grid, solver_wrapper="seidel")
    _, sd, _ = algo.compute_parameterization(0.0, 0.0)
    if sd is None or not np.isfinite(sd).all():
        raise InvalidTask(
            f"TOPP-RA found no timing of the path of {path.pose_path.length:.4f} m (it may cross a singularity)"
        )
    sd = np.maximum(np.asarray(sd, float), 0.0)
    sd[0] = sd[-1] = 0.0
    return Timing(s=np.asarray(grid, float), sd=sd)


def limit_ratios(path: JointPath, limits: JointLimits, s: np.ndarray, sd: np.ndarray, sdd: np.ndarray) -> dict:
    """The largest |joint speed| / v_j, |joint acceleration| / a_j and tool speed / tool_speed over states
    (s, sd, sdd), each (M,): {"joint_speed", "joint_acceleration", "tool_speed"} (1 = at the limit)."""
    _, dq, ddq = path.derivatives(s)
    vel = np.abs(dq * sd[:, None]) / np.asarray(limits.joint_speed)
    acc = np.abs(ddq * sd[:, None] ** 2 + dq * sdd[:, None]) / np.asarray(limits.joint_acceleration)
    out = {"joint_speed": float(vel.max(initial=0.0)), "joint_acceleration": float(acc.max(initial=0.0))}
    if limits.tool_speed is not None:
        out["tool_speed"] = float((path.tool_rate(s) * sd).max(initial=0.0) / limits.tool_speed)
    return out


def interval_states(timing: Timing, fractions=(0.25, 0.5, 0.75)) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s, sd, sdd) at the given fractions of every grid interval's duration (the states between gridpoints)."""
    t = timing.t
    times = np.concatenate([t[:-1] + f * np.diff(t) for f in fractions] + [t])
    return timing.state(times)


def time_optimal(
    path: JointPath, limits: JointLimits, *, tol: float = 0.002, margin: float = 0.001, grid_step: float = GRID_STEP
) -> Timing:
    """The time-optimal rest-to-rest `Timing` of `path` under `limits` (module docstring), its grid doubled until
    the joint speeds and accelerations between gridpoints exceed no limit by more than `tol` (a fraction)."""
    length = path.pose_path.length
    n = max(100, int(math.ceil(length / grid_step)))
    while True:
        grid = np.linspace(0.0, length, n + 1)
        timing = _solve(path, limits, grid, 1.0 - margin)
        worst = max(limit_ratios(path, limits, *interval_states(timing)).values())
        if worst <= 1.0 + tol or 2 * n > MAX_GRID:
            return timing
        n *= 2


def binding(path: JointPath, limits: JointLimits, timing: Timing, name: str, level: float = 0.98) -> list[dict]:
    """Which limit binds where: stretches of s [m] over which one constraint is within `level` of its limit
    (at the grid intervals' midpoints), as {"s_from_m", "s_to_m", "limit", "joint"}; `name` is the joints'
    column prefix (e.g. "theta"). A stretch where none binds is not listed."""
    s, sd, sdd = interval_states(timing, (0.5,))
    k = len(timing.s) - 1
    s, sd, sdd = s[:k], sd[:k], sdd[:k]
    _, dq, ddq = path.derivatives(s)
    cand = [np.abs(dq * sd[:, None]) / np.asarray(limits.joint_speed)]
    cand.append(np.abs(ddq * sd[:, None] ** 2 + dq * sdd[:, None]) / np.asarray(limits.joint_acceleration))
    labels: list[tuple[str, str | None]] = [("joint_speed", f"{name}_{j + 1}") for j in range(path.dof)]
    labels += [("joint_acceleration", f"{name}_{j + 1}") for j in range(path.dof)]
    if limits.tool_speed is not None:
        cand.append((path.tool_rate(s) * sd / limits.tool_speed)[:, None])
        labels.append(("tool_speed", None))
    ratios = np.concatenate(cand, axis=1)
    best = np.argmax(ratios, axis=1)
    active = ratios[np.arange(k), best] >= level
    out: list[dict] = []
    for i in range(k):
        if not active[i]:
            continue
        limit, joint = labels[best[i]]
        lo, hi = float(timing.s[i]), float(timing.s[i + 1])
        if out and out[-1]["limit"] == limit and out[-1]["joint"] == joint and out[-1]["s_to_m"] == lo:
            out[-1]["s_to_m"] = hi
        else:
            out.append({"s_from_m": lo, "s_to_m": hi, "limit": limit, "joint": joint})
    return out
