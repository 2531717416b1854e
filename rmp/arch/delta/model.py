"""The 3-DOF translational Delta robot: geometry, inverse kinematics, Jacobians, reference ICN, reach.

Poses are arrays ``p = (x, y, z)`` of shape ``(N, 3)`` in metres (`rmp.arch.poses.SPATIAL`); chains are indexed
i = 0, 1, 2 (the robot file's 1..3). The base frame has z up, the base plane is z = 0 and the platform hangs below
it (z < 0). With u_i = (cos phi_i, sin phi_i, 0), v_i = e_z x u_i (the actuated joint's axis) and e_z:

- actuated joint B_i = R u_i; upper-arm angle theta_i from the base plane, positive downward:
  elbow E_i = B_i + L_A,i (cos theta_i u_i - sin theta_i e_z);
- forearm's platform end P_i = p + r u_i; the chain closes when |P_i - E_i| = L_B,i.

Chain frame: q_i = P_i - B_i = a u_i + b v_i + c e_z and w = -c (the depth of P_i below B_i). The loop equation is
a cos theta + w sin theta = K with K = (|q|^2 + L_A^2 - L_B^2) / (2 L_A): with rho = |(a, w)|, chain i closes iff
|K| <= rho, i.e. F = rho^2 - K^2 >= 0 (equivalently: the distances from P_i to the nearest and to the farthest point
of the elbow circle bracket L_B). Working mode "elbow out": of the two solutions theta = psi +/- acos(K / rho)
(psi = atan2(w, a)) the one with the larger cos theta (E_i farther out along u_i): psi - acos(K / rho) where w >= 0.

Jacobian: with s_i = (P_i - E_i) / L_B,i, A has rows s_i^T and B = diag(s_i . dE_i/dtheta_i), A p_dot = B theta_dot;
ICN = 1 / cond(A^-1 B) (2-norm), dimensionless (every pose coordinate is a length); 0 outside the workspace.
s_i . dE_i/dtheta_i = sign(w) L_A sqrt(F) / L_B: B is singular exactly on the workspace boundary.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, cast

import numpy as np

from rmp.arch.poses import as_poses
from rmp.errors import InvalidParameter

Triple = tuple[float, float, float]


def _triple(value: Any, name: str) -> Triple:
    v: tuple[float, ...] = (float(value),) * 3 if isinstance(value, (int, float)) else tuple(float(x) for x in value)
    if len(v) != 3:
        raise InvalidParameter(f"{name} needs 3 values (one per chain), got {len(v)}")
    return v


@dataclass(frozen=True)
class Delta:
    """Geometry of a Delta robot; defaults are the example (assets/robots/delta.toml, an industrial Delta).

    Attributes:
        base_radius: R [m], the actuated joints B_i on this circle in the base plane.
        platform_radius: r [m], the forearms' platform ends on this circle about the platform centre.
        upper_arm: L_A,i [m] per chain.
        forearm: L_B,i [m] per chain.
        chain_angles_deg: phi_i [deg], the chains' directions about z.
    """

    base_radius: float = 0.2
    platform_radius: float = 0.05
    upper_arm: Triple = (0.35, 0.35, 0.35)
    forearm: Triple = (0.8, 0.8, 0.8)
    chain_angles_deg: Triple = (0.0, 120.0, 240.0)
    if TYPE_CHECKING:  # per instance, set by __post_init__ (ClassVar here only so that they are no dataclass fields)
        _frames: ClassVar[np.ndarray]

    def __post_init__(self) -> None:
        for name in ("upper_arm", "forearm", "chain_angles_deg"):
            object.__setattr__(self, name, _triple(getattr(self, name), name))
        object.__setattr__(self, "base_radius", float(self.base_radius))
        object.__setattr__(self, "platform_radius", float(self.platform_radius))
        lengths = (*self.upper_arm, *self.forearm)
        if not all(math.isfinite(v) and v > 0 for v in lengths):
            raise InvalidParameter(f"arm lengths must be finite and > 0 [m], got {self.upper_arm}, {self.forearm}")
        for name in ("base_radius", "platform_radius"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise InvalidParameter(f"{name} must be finite and >= 0 [m], got {v}")
        if not all(math.isfinite(v) for v in self.chain_angles_deg):
            raise InvalidParameter(f"chain_angles_deg must be finite, got {self.chain_angles_deg}")
        phi = np.radians(np.asarray(self.chain_angles_deg))
        c, s = np.cos(phi), np.sin(phi)
        z = np.zeros(3)
        frames = np.stack([np.stack([c, s, z], 1), np.stack([-s, c, z], 1), np.stack([z, z, z + 1.0], 1)], axis=1)
        frames.flags.writeable = False
        object.__setattr__(self, "_frames", frames)

    @property
    def frames(self) -> np.ndarray:
        """(3, 3, 3): frames[i] = (u_i, v_i, e_z) as rows (read-only)."""
        return self._frames

    @property
    def la(self) -> np.ndarray:
        """L_A,i, (3,) [m]."""
        return np.asarray(self.upper_arm, float)

    @property
    def lb(self) -> np.ndarray:
        """L_B,i, (3,) [m]."""
        return np.asarray(self.forearm, float)

    @property
    def base(self) -> np.ndarray:
        """B_i = R u_i, (3, 3) [m]."""
        return self.base_radius * self._frames[:, 0]

    def to_dict(self) -> dict:
        return {
            "base_radius": self.base_radius,
            "platform_radius": self.platform_radius,
            "upper_arm": list(self.upper_arm),
            "forearm": list(self.forearm),
            "chain_angles_deg": list(self.chain_angles_deg),
        }


DEFAULT = Delta()


def from_dict(d: dict[str, Any]) -> Delta:
    """The inverse of `Delta.to_dict`."""
    return Delta(
        base_radius=d["base_radius"],
        platform_radius=d["platform_radius"],
        upper_arm=tuple(d["upper_arm"]),
        forearm=tuple(d["forearm"]),
        chain_angles_deg=tuple(d["chain_angles_deg"]),
    )


def platform_points(m: Delta, poses: np.ndarray) -> np.ndarray:
    """P_i = p + r u_i, (N, 3, 3) [m]."""
    return poses[:, None, :] + m.platform_radius * m.frames[None, :, 0]


def chain_coordinates(m: Delta, poses: np.ndarray) -> np.ndarray:
    """(a, b, c) of q_i = P_i - B_i in the chain frames (u_i, v_i, e_z), (N, 3, 3) [m]."""
    q = platform_points(m, poses) - m.base[None]
    return np.einsum("ikj,nij->nik", m.frames, q)


def loop_terms(abc: np.ndarray, la: np.ndarray, lb: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rho^2 [m^2], K [m], F = rho^2 - K^2 [m^2]) of chain coordinates abc (..., 3) with arm lengths la, lb."""
    a, b, c = abc[..., 0], abc[..., 1], abc[..., 2]
    rho2 = a * a + c * c
    k = (rho2 + b * b + la * la - lb * lb) / (2.0 * la)
    return rho2, k, rho2 - k * k


@dataclass(frozen=True)
class InverseKinematics:
    """Inverse kinematics of N poses.

    Attributes:
        theta: upper-arm angles theta_i, (N, 3) [rad] (elbow out; NaN where chain i cannot close).
        reachable: (N, 3) bool, chain i closes.
        B, E, P: actuated joints, elbows (NaN where unreachable) and forearms' platform ends, each (N, 3, 3) [m].
    """

    theta: np.ndarray
    reachable: np.ndarray
    B: np.ndarray
    E: np.ndarray
    P: np.ndarray

    @property
    def in_workspace(self) -> np.ndarray:
        """(N,) bool: every chain closes."""
        return cast(np.ndarray, self.reachable.all(axis=1))  # an array: reachable is (N, 3)


def inverse_kinematics(m: Delta, poses: np.ndarray) -> InverseKinematics:
    """Elbow-out upper-arm angles of N poses (N, 3) [m]."""
    poses = as_poses(poses)
    abc = chain_coordinates(m, poses)
    rho2, k, f = loop_terms(abc, m.la[None], m.lb[None])
    reachable = (f >= 0) & (rho2 > 0)
    a, w = abc[..., 0], -abc[..., 2]
    with np.errstate(invalid="ignore", divide="ignore"):
        delta = np.arccos(np.clip(k / np.sqrt(rho2), -1.0, 1.0))
    psi = np.arctan2(w, a)
    cand = np.stack([psi - delta, psi + delta])  # the two elbows; elbow out: the larger cos theta
    pick = np.take_along_axis(cand, np.argmax(np.cos(cand), axis=0)[None], axis=0)[0]
    theta = np.where(reachable, np.mod(pick + np.pi, 2 * np.pi) - np.pi, np.nan)
    u, ez = m.frames[None, :, 0], m.frames[None, :, 2]
    B = np.broadcast_to(m.base[None], abc.shape)
    E = B + m.la[None, :, None] * (np.cos(theta)[..., None] * u - np.sin(theta)[..., None] * ez)
    return InverseKinematics(theta=theta, reachable=reachable, B=np.array(B), E=E, P=platform_points(m, poses))


def in_workspace(m: Delta, poses: np.ndarray) -> np.ndarray:
    """(N,) bool: every chain closes (F_i >= 0)."""
    poses = as_poses(poses)
    rho2, _, f = loop_terms(chain_coordinates(m, poses), m.la[None], m.lb[None])
    return cast(np.ndarray, ((f >= 0) & (rho2 > 0)).all(axis=1))


def jacobians(m: Delta, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(A (N, 3, 3): rows s_i = (P_i - E_i) / L_B,i, diag B (N, 3) [m/rad]: s_i . dE_i/dtheta_i) of
    A p_dot = B theta_dot; rows of unreachable chains are NaN."""
    ik = inverse_kinematics(m, poses)
    s = (ik.P - ik.E) / m.lb[None, :, None]
    th = ik.theta[..., None]
    de = m.la[None, :, None] * (-np.sin(th) * m.frames[None, :, 0] - np.cos(th) * m.frames[None, :, 2])
    return s, (s * de).sum(axis=-1)


def icn(m: Delta, poses: np.ndarray) -> np.ndarray:
    """ICN = 1 / cond(A^-1 B) (numpy SVD of B^-1 A, the same singular-value ratio: the reference), (N,); 0 outside
    the workspace and where B is singular (the boundary)."""
    poses = as_poses(poses)
    a_mat, b_diag = jacobians(m, poses)
    out = np.zeros(len(poses))
    ok = np.isfinite(a_mat).all(axis=(1, 2)) & (np.abs(b_diag) > 0).all(axis=1)
    if ok.any():
        s = np.linalg.svd(a_mat[ok] / b_diag[ok][..., None], compute_uv=False)
        out[ok] = s[:, -1] / s[:, 0]
    return out


def reach_radius(m: Delta) -> float:
    """Radius [m] about O beyond which no pose is in the workspace.

    Chain i needs |p - c_i| <= L_A,i + L_B,i with c_i = (R - r) u_i, so along a unit direction d no pose is farther
    than min_i (d.c_i + sqrt((d.c_i)^2 - |c_i|^2 + (L_A,i + L_B,i)^2)). Its largest value over 20,000 directions
    (a Fibonacci sphere, covering radius < 0.03 rad) is returned, plus that bound's Lipschitz constant in d
    (2 |R - r|) times 0.03, plus 1 mm.
    """
    n = 20_000
    k = np.arange(n) + 0.5
    zc = 1.0 - 2.0 * k / n
    ang = np.pi * (1.0 + math.sqrt(5.0)) * k
    rxy = np.sqrt(1.0 - zc * zc)
    d = np.stack([rxy * np.cos(ang), rxy * np.sin(ang), zc], axis=1)  # (n, 3)
    c = (m.base_radius - m.platform_radius) * m.frames[:, 0]  # (3, 3)
    dc = d @ c.T  # (n, 3)
    reach = (m.la + m.lb)[None]
    rho = dc + np.sqrt(np.maximum(dc * dc - (c * c).sum(axis=1)[None] + reach**2, 0.0))
    return float(rho.min(axis=1).max() + 2.0 * abs(m.base_radius - m.platform_radius) * 0.03 + 1e-3)


def is_three_fold(m: Delta, tol: float = 1e-9) -> bool:
    """True when a 120 deg turn about z maps each chain onto the next (angles 120 deg apart, equal arms)."""
    phi = sorted(v % 360.0 for v in m.chain_angles_deg)
    steps = [phi[1] - phi[0], phi[2] - phi[1], phi[0] + 360.0 - phi[2]]
    same = len(set(m.upper_arm)) == 1 and len(set(m.forearm)) == 1
    return same and all(abs(s - 120.0) < tol for s in steps)


def axis_depths(m: Delta, n: int = 4001) -> tuple[float, float] | None:
    """(shallowest, deepest) depth -z [m] of the poses on the axis below the base (x = y = 0, z < 0) that close every
    chain (sampled every reach_radius / n), or None when there is none."""
    depth = np.linspace(0.0, reach_radius(m), n)[1:]
    inside = in_workspace(m, np.column_stack([np.zeros_like(depth), np.zeros_like(depth), -depth]))
    if not inside.any():
        return None
    return float(depth[inside].min()), float(depth[inside].max())
