"""The 3RRR planar parallel manipulator of the paper (Sec. 3, eqs. 18-26).

Poses are arrays ``X = (x, y, alpha)`` of shape ``(N, 3)`` in metres and radians.
Chains are indexed i = 0, 1, 2 (the paper's i = 1, 2, 3).

Inverse kinematics is written without eq. (18)'s half-angle division: with
``d_i = C_i - A_i``, eq. (18) is ``e_i1 + e_i2 cos(theta) + e_i3 sin(theta) = 0``, i.e.
``cos(theta - phi) = -e_i1 / (2 l_i1 |d_i|)`` with ``phi = atan2(e_i3, e_i2)``. The paper's
"-" working mode is ``theta = phi + psi`` (checked numerically against eq. (18) itself; it
is the mode with ``sin(beta_i - theta_i) > 0``), the "+" mode is ``theta = phi - psi``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, ClassVar, Literal, cast

import numpy as np

from rmp.arch.poses import as_poses
from rmp.errors import InvalidParameter

WorkingMode = Literal[-1, 1]

_PAPER_GAMMA = (math.pi / 2, 11 * math.pi / 6, 7 * math.pi / 6)


def _triple(value: float | tuple[float, ...], name: str) -> tuple[float, float, float]:
    if isinstance(value, (int, float)):
        value = (float(value),) * 3
    value = tuple(float(v) for v in value)
    if len(value) != 3:
        raise InvalidParameter(f"{name} needs 3 values (one per chain), got {len(value)}")
    return value


@dataclass(frozen=True)
class Manipulator:
    """Geometry of a 3RRR manipulator; defaults are the paper's (Sec. 3).

    Attributes:
        a: distance from the workspace centre O to each base joint A_i [m].
        h: distance from the platform centre X to each platform joint C_i [m].
        l1: proximal link lengths |A_i B_i| per chain [m].
        l2: distal link lengths |B_i C_i| per chain [m].
        gamma: angular positions gamma_i of the chains [rad].
        modes: working mode per chain, the sign in eq. (18) (-1 is the paper's "-").
    """

    a: float = 0.2598
    h: float = 0.0597
    l1: tuple[float, float, float] = (0.191, 0.191, 0.191)
    l2: tuple[float, float, float] = (0.232, 0.232, 0.232)
    gamma: tuple[float, float, float] = _PAPER_GAMMA
    modes: tuple[int, int, int] = (-1, -1, -1)
    if TYPE_CHECKING:  # per instance, set by `_derive` (ClassVar here only so that they are no dataclass fields)
        _base: ClassVar[np.ndarray]
        _symmetric: ClassVar[bool]

    def __post_init__(self) -> None:
        for name in ("l1", "l2", "gamma"):
            object.__setattr__(self, name, _triple(getattr(self, name), name))
        modes = tuple(int(m) for m in _triple(self.modes, "modes"))
        if any(m not in (-1, 1) for m in modes):
            raise InvalidParameter(f"working modes must be -1 or +1, got {modes}")
        object.__setattr__(self, "modes", modes)
        values = (self.a, self.h, *self.l1, *self.l2)
        if not all(math.isfinite(v) and v > 0 for v in values):
            raise InvalidParameter(
                f"lengths must be finite and > 0, got a={self.a}, h={self.h}, l1={self.l1}, l2={self.l2}"
            )
        self._derive()

    @property
    def lc(self) -> float:
        """Characteristic length L_c = sqrt(2) h used to homogenize A (eq. 25) [m]."""
        return math.sqrt(2.0) * self.h

    @property
    def base(self) -> np.ndarray:
        """Base joints A_i, shape (3, 2) [m] (read-only)."""
        return self._base

    @property
    def is_symmetric(self) -> bool:
        """True when the three chains are identical and 120 degrees apart (Sec. 3)."""
        return self._symmetric

    def _derive(self) -> None:
        """Cache what the properties above return (the dataclass is frozen, so they never go stale)."""
        g = np.asarray(self.gamma)
        base = self.a * np.stack([np.cos(g), np.sin(g)], axis=1)
        base.flags.writeable = False
        g0, g1, g2 = self.gamma
        steps = [(b - a) % (2 * math.pi) for a, b in ((g0, g1), (g1, g2), (g2, g0))]
        spaced = any(all(abs(st - target) < 1e-12 for st in steps) for target in (2 * math.pi / 3, 4 * math.pi / 3))
        same = len(set(self.l1)) == 1 and len(set(self.l2)) == 1 and len(set(self.modes)) == 1
        object.__setattr__(self, "_base", base)
        object.__setattr__(self, "_symmetric", bool(spaced and same))

    def with_links(self, l1: tuple[float, ...] | float, l2: tuple[float, ...] | float) -> Manipulator:
        """Copy with other link lengths."""
        return replace(self, l1=_triple(l1, "l1"), l2=_triple(l2, "l2"))

    def to_dict(self) -> dict:
        return {
            "a": self.a,
            "h": self.h,
            "l1": list(self.l1),
            "l2": list(self.l2),
            "gamma": list(self.gamma),
            "modes": list(self.modes),
        }


PAPER = Manipulator()


def platform_joints(m: Manipulator, poses: np.ndarray) -> np.ndarray:
    """Platform joints C_i = (x, y) + h (cos(alpha + gamma_i), sin(alpha + gamma_i)), shape (N, 3, 2) [m]."""
    ang = poses[:, 2:3] + np.asarray(m.gamma)[None, :]
    return poses[:, None, :2] + m.h * np.stack([np.cos(ang), np.sin(ang)], axis=-1)


def chain_vectors(m: Manipulator, poses: np.ndarray) -> np.ndarray:
    """d_i = C_i - A_i, shape (N, 3, 2) [m]; |d_i| does not depend on the link lengths."""
    return platform_joints(m, poses) - m.base[None]


def chain_reachable(d_norm: np.ndarray, l1: np.ndarray, l2: np.ndarray) -> np.ndarray:
    """Closed-form reach condition |l1 - l2| <= |d| <= l1 + l2 (broadcasting)."""
    return (d_norm >= np.abs(l1 - l2)) & (d_norm <= l1 + l2)


@dataclass(frozen=True)
class InverseKinematics:
    """Inverse kinematics of N poses (eqs. 18-22).

    Attributes:
        theta: actuator angles theta_i, (N, 3) [rad] (NaN where unreachable).
        beta: distal link angles beta_i, (N, 3) [rad] (NaN where unreachable).
        reachable: (N, 3) bool, chain i can close its loop.
        A, B, C: joints A_i, B_i, C_i, each (N, 3, 2) [m].
    """

    theta: np.ndarray
    beta: np.ndarray
    reachable: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray = field(repr=False)

    @property
    def in_workspace(self) -> np.ndarray:
        """(N,) bool: all three chains reachable."""
        return cast(np.ndarray, self.reachable.all(axis=1))  # an array: reachable is (N, 3)


def inverse_kinematics(m: Manipulator, poses: np.ndarray) -> InverseKinematics:
    """Solve eqs. (18)-(22) for N poses (N, 3)."""
    poses = as_poses(poses)
    C = platform_joints(m, poses)
    A = np.broadcast_to(m.base[None], C.shape)
    d = C - A
    dist = np.hypot(d[..., 0], d[..., 1])
    l1 = np.asarray(m.l1)[None]
    l2 = np.asarray(m.l2)[None]
    reachable = chain_reachable(dist, l1, l2)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos_psi = np.clip(-(dist**2 + l1**2 - l2**2) / (2 * l1 * dist), -1.0, 1.0)  # -e1 / sqrt(e2^2+e3^2)
        phi = np.arctan2(-d[..., 1], -d[..., 0])  # atan2(e3, e2), eqs. (20)-(21)
    sign = -np.asarray(m.modes)[None]  # paper's "-" is theta = phi + psi
    theta = phi + sign * np.arccos(cos_psi)
    theta = np.where(reachable, np.mod(theta + np.pi, 2 * np.pi) - np.pi, np.nan)
    B = A + l1[..., None] * np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    w = C - B
    beta = np.arctan2(w[..., 1], w[..., 0])  # eq. (22), quadrant-correct
    return InverseKinematics(theta=theta, beta=beta, reachable=reachable, A=np.array(A), B=B, C=C)


def jacobians(m: Manipulator, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Jacobians of A Xdot = B Thetadot (eqs. 23-24): A (N, 3, 3) and diag(B) (N, 3).

    Rows of unreachable chains are NaN.
    """
    poses = as_poses(poses)
    ik = inverse_kinematics(m, poses)
    l1 = np.asarray(m.l1)[None]
    l2 = np.asarray(m.l2)[None]
    beta, theta = ik.beta, ik.theta
    ang = beta - np.asarray(m.gamma)[None] - poses[:, 2:3]
    a_mat = np.stack([l2 * np.cos(beta), l2 * np.sin(beta), l2 * m.h * np.sin(ang)], axis=-1)  # eq. (23)
    b_diag = l1 * l2 * np.sin(beta - theta)  # eq. (24)
    return a_mat, b_diag


def homogenized_a(m: Manipulator, poses: np.ndarray) -> np.ndarray:
    """A' (eq. 25): A with its third column divided by L_c, shape (N, 3, 3)."""
    a_mat, _ = jacobians(m, poses)
    return a_mat / np.array([1.0, 1.0, m.lc])


def icn(m: Manipulator, poses: np.ndarray) -> np.ndarray:
    """Inverse condition number of A' (eq. 26), shape (N,); 0 outside the workspace.

    This is the reference implementation (numpy SVD); the Monte Carlo engine uses a
    closed-form equivalent that is tested against it.
    """
    a_prime = homogenized_a(m, poses)
    out = np.zeros(a_prime.shape[0])
    ok = np.isfinite(a_prime).all(axis=(1, 2))
    if ok.any():
        s = np.linalg.svd(a_prime[ok], compute_uv=False)
        out[ok] = s[:, -1] / s[:, 0]
    return out


def in_workspace(m: Manipulator, poses: np.ndarray) -> np.ndarray:
    """(N,) bool: every chain can reach its platform joint (real IK for all three)."""
    poses = as_poses(poses)
    d = chain_vectors(m, poses)
    dist = np.hypot(d[..., 0], d[..., 1])
    return cast(np.ndarray, chain_reachable(dist, np.asarray(m.l1)[None], np.asarray(m.l2)[None]).all(axis=1))


def reach_radius(m: Manipulator) -> float:
    """Radius [m] around O beyond which no pose is in the workspace.

    |X - A_i| <= l_i1 + l_i2 + h for every chain; in each direction the farthest point of the
    intersection of those three disks is found in closed form, and the largest over 3600
    directions (plus 1 mm) is returned.
    """
    phi = np.linspace(0, 2 * np.pi, 3600, endpoint=False)
    rho = np.asarray(m.l1) + np.asarray(m.l2) + m.h
    delta = phi[:, None] - np.asarray(m.gamma)[None]
    t = -m.a * np.cos(delta) + np.sqrt(np.maximum(rho**2 - (m.a * np.sin(delta)) ** 2, 0))
    return float(t.min(axis=1).max() + 1e-3)
