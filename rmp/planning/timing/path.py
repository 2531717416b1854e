"""The geometric path that a timing follows: poses as a function of arc length s [m] in the pose metric M, and the
actuated joint values q(s) along it.

A `PosePath` is a chain of lines and circular arcs in the scaled space u = w * pose (w: the architecture's metric
diagonal, `rmp.arch.Architecture.metric`), so that arc length in u is the M-length of the plans and of the
trajectory's ``s_m`` column. A plan's polyline gives one `PosePath` per segment (`segment_paths`); a blended corner
(`rmp.planning.timing.blend`) joins two segments by an arc. `JointPath` is q(s) = the architecture's inverse
kinematics of pose(s), with derivatives dq/ds and d2q/ds2 by central differences (step `FD_STEP`): the form
toppra's constraints read (`toppra.interpolator.AbstractGeometricPath`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from toppra.interpolator import AbstractGeometricPath

from rmp.arch import Geometry, arch_of, inverse_kinematics
from rmp.arch.poses import fmt_pose
from rmp.errors import InvalidTask

FD_STEP = 1e-4  # [m of M-length] the central-difference step of dq/ds and d2q/ds2


@dataclass(frozen=True)
class Piece:
    """One line or circular arc of a `PosePath`, in the scaled space u = w * pose.

    Attributes:
        kind: "line" or "arc".
        s0: the arc length where it starts [m].
        length: its arc length [m].
        a: (3,) line: the start u; arc: the centre.
        d: (3,) line: the unit direction; arc: the unit vector from the centre to the start.
        e2: (3,) arc: the unit direction of motion at the start (orthogonal to d); line: zeros.
        radius: arc: its radius [m]; line: 0.
    """

    kind: str
    s0: float
    length: float
    a: np.ndarray
    d: np.ndarray
    e2: np.ndarray
    radius: float = 0.0

    def u_at(self, s: np.ndarray) -> np.ndarray:
        """(N, 3) scaled poses at arc lengths s (N,) [m] (extrapolated beyond the piece's ends)."""
        r = np.asarray(s, float)[:, None] - self.s0
        if self.kind == "line":
            return self.a + r * self.d
        phi = r / self.radius
        return self.a + self.radius * (np.cos(phi) * self.d + np.sin(phi) * self.e2)


def line(u0: np.ndarray, u1: np.ndarray, s0: float = 0.0) -> Piece:
    """The line piece from u0 to u1 (scaled poses (3,)), starting at arc length s0 [m]."""
    diff = np.asarray(u1, float) - np.asarray(u0, float)
    n = float(np.linalg.norm(diff))
    return Piece("line", s0, n, np.asarray(u0, float), diff / n if n > 0 else diff, np.zeros(3))


@dataclass(frozen=True)
class PosePath:
    """Poses along lines and arcs joined with a common tangent, by arc length s in [0, length] [m of M-length].

    Attributes:
        pieces: the lines and arcs, in order (each one's s0 the previous one's end).
        w: (3,) the metric diagonal (pose = u / w).
    """

    pieces: tuple[Piece, ...]
    w: np.ndarray

    @property
    def length(self) -> float:
        """The arc length [m of M-length]."""
        last = self.pieces[-1]
        return last.s0 + last.length

    @property
    def arcs(self) -> int:
        """How many arcs (blended corners) the path has."""
        return sum(p.kind == "arc" for p in self.pieces)

    def poses(self, s: np.ndarray) -> np.ndarray:
        """(N, 3) poses [m, m, rad] at arc lengths s (N,) [m]; beyond the ends the end pieces continue."""
        s = np.atleast_1d(np.asarray(s, float))
        starts = np.array([p.s0 for p in self.pieces])
        k = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, len(self.pieces) - 1)
        u = np.empty((len(s), 3))
        for i in np.unique(k):
            sel = k == i
            u[sel] = self.pieces[i].u_at(s[sel])
        return u / self.w

    def polyline(self, tolerance: float = 2e-6) -> np.ndarray:
        """Waypoints (n, 3) of a polyline within `tolerance` [m of M-length] of the path (arcs as chords whose
        sagitta is at most `tolerance`), for the whole-path check."""
        pts = [self.poses(np.array([0.0]))]
        for p in self.pieces:
            if p.kind == "line":
                if p.length > 0:
                    pts.append(self.poses(np.array([p.s0 + p.length])))
                continue
            step = 2.0 * math.sqrt(max(2.0 * p.radius * tolerance - tolerance**2, 1e-18))
            n = max(2, int(math.ceil(p.length / step)))
            pts.append(self.poses(p.s0 + p.length * np.arange(1, n + 1) / n))
        return np.concatenate(pts)


def segment_paths(waypoints: np.ndarray, w: np.ndarray) -> list[PosePath]:
    """One `PosePath` per segment of a polyline (n, 3) [m, m, rad] with a non-zero length."""
    u = np.asarray(waypoints, float) * w
    out = []
    for a, b in zip(u[:-1], u[1:]):
        if np.linalg.norm(b - a) > 0:
            out.append(PosePath((line(a, b),), w))
    return out


class JointPath(AbstractGeometricPath):
    """q(s): the actuated joint values (N, k) along a `PosePath`, with dq/ds and d2q/ds2 (toppra's path interface).

    Angles [rad] are differenced modulo 2 pi (a joint crossing +-pi is smooth); lengths [m] as they are.
    """

    def __init__(self, m: Geometry, path: PosePath, unit: str, name: str = "theta"):
        self.m, self.pose_path, self.unit, self.name = m, path, unit, name
        self.source = next(jc.source for jc in arch_of(m).joint_columns if jc.actuated)
        self._k = int(np.asarray(getattr(inverse_kinematics(m, path.poses(np.zeros(1))), self.source)).shape[1])

    @property
    def dof(self) -> int:
        return self._k

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([0.0, self.pose_path.length])

    def joints(self, s: np.ndarray) -> np.ndarray:
        """(N, k) actuated joint values at arc lengths s (N,); InvalidTask where a pose leaves the workspace."""
        poses = self.pose_path.poses(s)
        q = np.asarray(getattr(inverse_kinematics(self.m, poses), self.source), float)
        bad = ~np.isfinite(q).all(axis=1)
        if bad.any():
            i = int(np.argmax(bad))
            raise InvalidTask(f"the path leaves the workspace at {fmt_pose(poses[i])}: it cannot be timed there")
        return q

    def _diff(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        d = a - b
        return (d + np.pi) % (2 * np.pi) - np.pi if self.unit == "rad" else d

    def derivatives(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, dq/ds, d2q/ds2), each (N, k), at arc lengths s (N,) [m]."""
        s = np.atleast_1d(np.asarray(s, float))
        h = FD_STEP
        q = self.joints(np.concatenate([s - h, s, s + h])).reshape(3, len(s), -1)
        lo, mid, hi = self._diff(q[0], q[1]), q[1], self._diff(q[2], q[1])
        return mid, (hi - lo) / (2 * h), (hi + lo) / (h * h)

    def __call__(self, path_positions, order: int = 0) -> np.ndarray:
        s = np.atleast_1d(np.asarray(path_positions, float))
        out = self.derivatives(s)[order]
        return out if np.ndim(path_positions) else out[0]

    def tool_rate(self, s: np.ndarray) -> np.ndarray:
        """(N,) |dp/ds|: the platform's translational speed per unit of path speed (p: the pose coordinates in
        metres; x, y for the planar robots)."""
        s = np.atleast_1d(np.asarray(s, float))
        trans = np.array([c.unit == "m" for c in arch_of(self.m).pose_coordinates])
        h = FD_STEP
        d = (self.pose_path.poses(s + h) - self.pose_path.poses(s - h))[:, trans] / (2 * h)
        return np.linalg.norm(d, axis=1)
