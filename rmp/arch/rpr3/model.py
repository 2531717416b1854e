"""The planar 3RPR: revolute base joint, actuated prismatic leg, revolute platform joint (issue 18, Sec. 1).

Poses are arrays ``X = (x, y, alpha)`` of shape ``(N, 3)`` in metres and radians; legs are indexed
i = 0, 1, 2. For leg i with base joint A_i (base frame) and platform joint c_i (platform frame):

- B_i = (x, y) + R(alpha) c_i, d_i = B_i - A_i, leg length rho_i = |d_i|, direction u_i = d_i / rho_i;
- the inverse Jacobian J (rho_dot = J X_dot) has rows [u_ix, u_iy, (R(alpha) c_i) x u_i] (2-D cross product);
- homogenized by dividing its third column by the characteristic length L_c; ICN = sigma_min / sigma_max;
- the pose is outside the workspace when some rho_i is outside [stroke_min, stroke_max]; its ICN is then 0.

The type II singularities (det J = 0) are where the three leg lines meet in one point or are parallel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, cast

import numpy as np

from rmp.arch.poses import as_poses
from rmp.errors import InvalidParameter

Pair = tuple[float, float]


def _joints(value, name: str) -> tuple[Pair, Pair, Pair]:
    pts = tuple(tuple(float(v) for v in p) for p in value)
    if len(pts) != 3 or any(len(p) != 2 for p in pts):
        raise InvalidParameter(f"{name} must be three (x, y) points [m], got {value!r}")
    if not all(math.isfinite(v) for p in pts for v in p):
        raise InvalidParameter(f"{name} must be finite, got {value!r}")
    return cast(tuple[Pair, Pair, Pair], pts)  # checked above: three pairs


@dataclass(frozen=True)
class Planar3RPR:
    """Geometry of a planar 3RPR; defaults are the documented example (assets/robots/3rpr.toml).

    Attributes:
        base_joints: A_i, three (x, y) [m] in the base frame.
        platform_joints: c_i, three (x, y) [m] in the platform frame.
        stroke: (stroke_min, stroke_max) [m], the range of every leg length.
        characteristic_length: L_c [m] that homogenizes the Jacobian; None: sqrt(2) x the mean |c_i|.
    """

    base_joints: tuple[Pair, Pair, Pair] = ((-0.25, -0.145), (0.25, -0.145), (0.0, 0.29))
    platform_joints: tuple[Pair, Pair, Pair] = ((-0.07, -0.004), (0.058, -0.035), (0.033, -0.019))
    stroke: Pair = (0.10, 0.45)
    characteristic_length: float | None = 0.08
    if TYPE_CHECKING:  # per instance, set by __post_init__ (ClassVar here only so that they are no dataclass fields)
        _base: ClassVar[np.ndarray]
        _plat: ClassVar[np.ndarray]

    def __post_init__(self) -> None:
        object.__setattr__(self, "base_joints", _joints(self.base_joints, "base_joints"))
        object.__setattr__(self, "platform_joints", _joints(self.platform_joints, "platform_joints"))
        st = tuple(float(v) for v in self.stroke)
        if len(st) != 2 or not all(math.isfinite(v) for v in st) or not 0 < st[0] < st[1]:
            raise InvalidParameter(f"stroke must be [min, max] with 0 < min < max [m], got {list(self.stroke)}")
        object.__setattr__(self, "stroke", st)
        c = np.asarray(self.platform_joints)
        lc = self.characteristic_length
        lc = float(math.sqrt(2.0) * np.hypot(c[:, 0], c[:, 1]).mean()) if lc is None else float(lc)
        if not (math.isfinite(lc) and lc > 0):
            raise InvalidParameter(f"characteristic_length must be > 0 [m], got {lc}")
        object.__setattr__(self, "characteristic_length", lc)
        for name, v in (("_base", np.asarray(self.base_joints, float)), ("_plat", c.astype(float))):
            v.flags.writeable = False
            object.__setattr__(self, name, v)

    @property
    def lc(self) -> float:
        """L_c [m]."""
        return float(cast(float, self.characteristic_length))  # __post_init__ resolved None

    @property
    def base(self) -> np.ndarray:
        """A_i, (3, 2) [m] (read-only)."""
        return self._base

    @property
    def platform(self) -> np.ndarray:
        """c_i, (3, 2) [m] in the platform frame (read-only)."""
        return self._plat

    def to_dict(self) -> dict:
        return {
            "base_joints": [list(p) for p in self.base_joints],
            "platform_joints": [list(p) for p in self.platform_joints],
            "stroke": list(self.stroke),
            "characteristic_length": self.lc,
        }


DEFAULT = Planar3RPR()


def from_dict(d: dict[str, Any]) -> Planar3RPR:
    """The inverse of `Planar3RPR.to_dict`."""
    base: Any = tuple(tuple(p) for p in d["base_joints"])  # three pairs: checked by Planar3RPR
    platform: Any = tuple(tuple(p) for p in d["platform_joints"])
    return Planar3RPR(
        base_joints=base,
        platform_joints=platform,
        stroke=tuple(d["stroke"]),
        characteristic_length=d["characteristic_length"],
    )


def rotated_platform(m: Planar3RPR, poses: np.ndarray) -> np.ndarray:
    """R(alpha) c_i, (N, 3, 2) [m]."""
    ca, sa = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    c = m.platform[None]
    return np.stack([ca * c[..., 0] - sa * c[..., 1], sa * c[..., 0] + ca * c[..., 1]], axis=-1)


def platform_joints(m: Planar3RPR, poses: np.ndarray) -> np.ndarray:
    """B_i = (x, y) + R(alpha) c_i, (N, 3, 2) [m]."""
    return poses[:, None, :2] + rotated_platform(m, poses)


@dataclass(frozen=True)
class InverseKinematics:
    """Inverse kinematics of N poses.

    Attributes:
        theta: actuated joint values, the leg lengths rho_i, (N, 3) [m].
        beta: leg directions atan2(u_iy, u_ix), (N, 3) [rad] (passive base-joint angles).
        reachable: (N, 3) bool, rho_i within the stroke.
        A, B: base and platform joints, (N, 3, 2) [m].
    """

    theta: np.ndarray
    beta: np.ndarray
    reachable: np.ndarray
    A: np.ndarray
    B: np.ndarray

    @property
    def in_workspace(self) -> np.ndarray:
        """(N,) bool: every leg within its stroke."""
        return cast(np.ndarray, self.reachable.all(axis=1))  # an array: reachable is (N, 3)


def inverse_kinematics(m: Planar3RPR, poses: np.ndarray) -> InverseKinematics:
    """Leg lengths and directions of N poses (N, 3)."""
    poses = as_poses(poses)
    B = platform_joints(m, poses)
    A = np.broadcast_to(m.base[None], B.shape)
    d = B - A
    rho = np.hypot(d[..., 0], d[..., 1])
    lo, hi = m.stroke
    return InverseKinematics(
        theta=rho, beta=np.arctan2(d[..., 1], d[..., 0]), reachable=(rho >= lo) & (rho <= hi), A=np.array(A), B=B
    )


def in_workspace(m: Planar3RPR, poses: np.ndarray) -> np.ndarray:
    """(N,) bool: every leg length within [stroke_min, stroke_max]."""
    return inverse_kinematics(m, poses).in_workspace


def jacobians(m: Planar3RPR, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(J (N, 3, 3), diag B (N, 3)): rho_dot = J X_dot, so B is the identity; rows of a zero-length leg are NaN."""
    poses = as_poses(poses)
    r = rotated_platform(m, poses)
    d = poses[:, None, :2] + r - m.base[None]
    with np.errstate(invalid="ignore", divide="ignore"):
        u = d / np.hypot(d[..., 0], d[..., 1])[..., None]
    cross = r[..., 0] * u[..., 1] - r[..., 1] * u[..., 0]
    return np.stack([u[..., 0], u[..., 1], cross], axis=-1), np.ones(d.shape[:2])


def homogenized_jacobian(m: Planar3RPR, poses: np.ndarray) -> np.ndarray:
    """J with its third column divided by L_c, (N, 3, 3)."""
    return jacobians(m, poses)[0] / np.array([1.0, 1.0, m.lc])


def icn(m: Planar3RPR, poses: np.ndarray) -> np.ndarray:
    """ICN = sigma_min / sigma_max of the homogenized J (numpy SVD, the reference), (N,); 0 outside the workspace."""
    poses = as_poses(poses)
    j = homogenized_jacobian(m, poses)
    out = np.zeros(len(poses))
    ok = in_workspace(m, poses) & np.isfinite(j).all(axis=(1, 2))
    if ok.any():
        s = np.linalg.svd(j[ok], compute_uv=False)
        out[ok] = s[:, -1] / s[:, 0]
    return out


def reach_radius(m: Planar3RPR) -> float:
    """Radius [m] around O beyond which no pose is in the workspace.

    |X - A_i| <= stroke_max + |c_i| for every leg; in each direction the farthest point of the intersection of
    those three disks is found in closed form, and the largest over 3600 directions (plus 1 mm) is returned.
    """
    phi = np.linspace(0, 2 * np.pi, 3600, endpoint=False)
    u = np.stack([np.cos(phi), np.sin(phi)], axis=1)  # (P, 2)
    rad = m.stroke[1] + np.hypot(m.platform[:, 0], m.platform[:, 1])  # (3,)
    b = u @ m.base.T  # (P, 3): u . A_i
    disc = rad[None] ** 2 - (m.base**2).sum(axis=1)[None] + b**2
    t = np.where(disc >= 0, b + np.sqrt(np.maximum(disc, 0.0)), -np.inf)
    return float(max(t.min(axis=1).max(), 0.0) + 1e-3)


def is_three_fold(m: Planar3RPR, tol: float = 1e-12) -> bool:
    """True when a 120 deg rotation about O maps the legs onto each other (A_i and c_i relabelled alike)."""
    c, s = math.cos(2 * math.pi / 3), math.sin(2 * math.pi / 3)
    rot = np.array([[c, -s], [s, c]])
    ra, rc = m.base @ rot.T, m.platform @ rot.T
    for perm in ((1, 2, 0), (2, 0, 1)):
        if np.allclose(ra, m.base[list(perm)], rtol=0, atol=tol) and np.allclose(
            rc, m.platform[list(perm)], rtol=0, atol=tol
        ):
            return True
    return False


def similar_triangles(m: Planar3RPR, tol: float = 1e-3) -> bool:
    """True when the platform triangle c_i is directly similar to the base triangle A_i (same leg order): then at
    the orientation that aligns them every leg passes through the centre of the homothety, so every position is
    singular. tol: relative difference of the complex shape ratios."""
    a = m.base[:, 0] + 1j * m.base[:, 1]
    c = m.platform[:, 0] + 1j * m.platform[:, 1]
    if abs(a[2] - a[0]) == 0 or abs(c[2] - c[0]) == 0:
        return False
    za, zc = (a[1] - a[0]) / (a[2] - a[0]), (c[1] - c[0]) / (c[2] - c[0])
    return bool(abs(za - zc) <= tol * max(abs(za), 1e-300))
