"""A timed path sampled at a fixed time step: rows every dt [s], each piece's duration rounded up to whole steps.

Each stop-to-stop piece (a `JointPath` with its `Timing`) lasts T; it is slowed to T' = ceil(T / dt) dt (time
scaled by T / T' <= 1, so speeds scale by T / T' and accelerations by (T / T')^2, both within the limits), so that
every piece starts and ends on a sample, at rest. The columns are the untimed trajectory's
(`rmp.paths.trajectory.trajectory_columns`) after ``t_s``, then each actuated joint's velocity and acceleration,
``d<name>_<j>_<unit>_s`` and ``dd<name>_<j>_<unit>_s2`` (``dtheta_1_rad_s``, ``ddrho_2_m_s2``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rmp.io.columns import column
from rmp.planning.timing.limits import JointLimits
from rmp.planning.timing.path import JointPath
from rmp.planning.timing.topp import Timing

MAX_ROWS = 2_000_000  # rows of one timed trajectory at most (memory guard)


@dataclass(frozen=True)
class Samples:
    """A timed path at fixed steps; every array has one entry per row.

    Attributes:
        t: (N,) time [s]; s: (N,) arc length [m of M-length] from the start of the whole path;
        poses: (N, 3) [m, m, rad]; q: (N, k) actuated joints (angles unwrapped); dq: (N, k) their velocities;
        ddq: (N, k) their accelerations (from q'(s), q''(s) and the path's speed and acceleration).
    """

    t: np.ndarray
    s: np.ndarray
    poses: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


def rounded(duration: float, dt: float) -> float:
    """The duration [s] rounded up to a whole number of steps dt (at least one)."""
    return max(1, math.ceil(duration / dt - 1e-9)) * dt


def sample_pieces(pieces: list[tuple[JointPath, Timing]], dt: float) -> Samples:
    """The pieces one after the other (each from rest to rest), sampled every dt [s]; a corner's sample is shared."""
    total = sum(rounded(tm.duration, dt) for _, tm in pieces)
    if total / dt > MAX_ROWS:
        from rmp.errors import InvalidParameter

        raise InvalidParameter(f"a trajectory of {total:.3f} s at --dt {dt:g} s has more than {MAX_ROWS:,} rows")
    parts: list[tuple[np.ndarray, ...]] = []
    t0 = s0 = 0.0
    for k, (jp, tm) in enumerate(pieces):
        n = round(rounded(tm.duration, dt) / dt)
        lam = tm.duration / (n * dt)
        j = np.arange(0 if k == 0 else 1, n + 1)
        s, sd, sdd = tm.state(lam * j * dt)
        sd, sdd = lam * sd, lam**2 * sdd
        s[j == n], sd[j == n], sdd[j == n] = jp.pose_path.length, 0.0, 0.0  # exactly at rest at the end
        q, dq, ddq = jp.derivatives(s)
        parts.append(
            (
                t0 + j * dt,
                s0 + s,
                jp.pose_path.poses(s),
                q,
                dq * sd[:, None],
                ddq * sd[:, None] ** 2 + dq * sdd[:, None],
            )
        )
        t0 += n * dt
        s0 += jp.pose_path.length
    t, s, poses, q, dq, ddq = (np.concatenate(x) for x in zip(*parts))
    unit = pieces[0][0].unit
    if unit == "rad":
        q = np.unwrap(q, axis=0)
    dq[0] = dq[-1] = 0.0
    ddq[-1] = 0.0
    return Samples(t=np.round(t / dt) * dt, s=s, poses=poses, q=q, dq=dq, ddq=ddq)


def rate_columns(samples: Samples, name: str, unit: str) -> dict[str, np.ndarray]:
    """The velocity and acceleration columns of the actuated joints `name`_1..k in `unit` ("rad" or "m")."""
    out = {}
    k = samples.q.shape[1]
    for j in range(k):
        out[column(f"d{name}_{j + 1}", f"{unit}_s")] = samples.dq[:, j]
    for j in range(k):
        out[column(f"dd{name}_{j + 1}", f"{unit}_s2")] = samples.ddq[:, j]
    return out


def finite_difference_ratios(
    t: np.ndarray, q: np.ndarray, limits: JointLimits, tool: np.ndarray | None = None
) -> dict[str, float]:
    """The largest ratio to its limit of the joint speeds (q[i+1] - q[i]) / dt, joint accelerations
    (q[i+1] - 2 q[i] + q[i-1]) / dt^2 and (with `tool`, (N, d) translational coordinates [m]) tool speed, over the
    rows of a trajectory at a fixed step (t (N,) [s], q (N, k)): what the written positions themselves show."""
    dt = float(np.median(np.diff(t)))
    v = np.diff(q, axis=0) / dt
    a = np.diff(q, 2, axis=0) / dt**2
    out = {
        "joint_speed": float((np.abs(v) / np.asarray(limits.joint_speed)).max(initial=0.0)),
        "joint_acceleration": float((np.abs(a) / np.asarray(limits.joint_acceleration)).max(initial=0.0)),
    }
    if tool is not None and limits.tool_speed is not None:
        out["tool_speed"] = float((np.linalg.norm(np.diff(tool, axis=0), axis=1) / dt).max(initial=0.0)) / (
            limits.tool_speed
        )
    return out
