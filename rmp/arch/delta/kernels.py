"""Fast ICN of the Delta over (poses x drawn robots): the arithmetic core of its Monte Carlo.

Per sample and chain everything is algebraic (no trigonometric call; `rmp.arch.delta.model` has the notation):
with the chain coordinates (a, b, c) of q_i = P_i - B_i (the drawn robot's joint errors added: dq = dP - dB in the
chain frame, whose axes stay nominal), w = -c, rho^2 = a^2 + w^2, K = (|q|^2 + L_A^2 - L_B^2) / (2 L_A) and
S = sqrt(rho^2 - K^2) (the chain cannot close when rho^2 < K^2), the elbow-out angle is
cos theta = (a K + s w S) / rho^2, sin theta = (w K - s a S) / rho^2 with s = sign(w) (+1 at w = 0). The forearm is
f = P_i - E_i = (a - L_A cos theta, b, c + L_A sin theta) and s_i . dE_i/dtheta_i = s L_A S / L_B, so the row i of
B^-1 A is s f / (L_A S) (its sign does not change singular values): rotated into the base frame, the ICN of the rows
is `rmp.arch.linalg3.icn_of_rows`, 1 / cond(A^-1 B). S = 0 (the boundary) gives ICN 0.

Pose terms t (3, 6) per pose: a, b, c (nominal chain coordinates), |q|^2, cos phi_i, sin phi_i.
Sample sets: `LinkSamples` (arm lengths only, each (3, S)) and `JointSamples` (with dq (3, 3, S) [m]).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from rmp.arch import loops
from rmp.arch.delta.model import Delta
from rmp.arch.linalg3 import FM, icn_of_rows

SERIAL_BELOW = 20_000  # work items under which a kernel runs on one thread


@nb.njit(cache=True, inline="always")
def terms_one(x, y, z, cphi, sphi, dr, t):  # pragma: no cover - compiled
    """Fill t (3, 6) with the pose terms of p = (x, y, z); dr = r - R [m]."""
    for i in range(3):
        a = x * cphi[i] + y * sphi[i] + dr
        b = -x * sphi[i] + y * cphi[i]
        t[i, 0] = a
        t[i, 1] = b
        t[i, 2] = z
        t[i, 3] = a * a + b * b + z * z
        t[i, 4] = cphi[i]
        t[i, 5] = sphi[i]


@nb.njit(cache=True)
def _pose_terms(poses, cphi, sphi, dr, out):  # pragma: no cover - compiled
    for n in range(poses.shape[0]):
        terms_one(poses[n, 0], poses[n, 1], poses[n, 2], cphi, sphi, dr, out[n])


def frame_constants(m: Delta) -> tuple[np.ndarray, np.ndarray, float]:
    """(cos phi_i (3,), sin phi_i (3,), r - R [m]) for the kernels."""
    u = m.frames[:, 0]
    return np.ascontiguousarray(u[:, 0]), np.ascontiguousarray(u[:, 1]), m.platform_radius - m.base_radius


def pose_terms(m: Delta, poses: np.ndarray) -> np.ndarray:
    """Per-pose terms (N, 3, 6); see the module docstring."""
    poses = np.ascontiguousarray(np.asarray(poses, float).reshape(-1, 3))
    out = np.empty((poses.shape[0], 3, 6))
    _pose_terms(poses, *frame_constants(m), out)
    return out


@nb.njit(cache=True, inline="always", fastmath=FM)
def row(a, b, c, q2, cphi, sphi, k, inv2la, la):  # pragma: no cover - compiled
    """Row of B^-1 A in the base frame for chain coordinates (a, b, c), |q|^2 = q2; k = L_A^2 - L_B^2,
    inv2la = 1 / (2 L_A). ok: the chain closes (strictly inside: S > 0)."""
    w = -c
    rho2 = a * a + w * w
    kk = (q2 + k) * inv2la
    s2 = rho2 - kk * kk
    ok = s2 > 0.0
    sq = math.sqrt(max(s2, 0.0))
    inv_r2 = 1.0 / rho2 if rho2 > 0.0 else 0.0
    sg = 1.0 if w >= 0.0 else -1.0
    ct = (a * kk + sg * w * sq) * inv_r2
    st = (w * kk - sg * a * sq) * inv_r2
    fa = a - la * ct
    fc = c + la * st
    inv = 1.0 / (la * sq) if sq > 0.0 else 0.0  # 0 exactly where the chain cannot close (not ok)
    pad = 0.0 if ok else 1.0  # then the row (1, 0, 0): its ICN is discarded, and all-zero rows would divide by 0
    return ok, (fa * cphi - b * sphi) * inv + pad, (fa * sphi + b * cphi) * inv, fc * inv


@nb.njit(cache=True, inline="always", fastmath=FM)
def icn_one(t, k, inv2la, la, j):  # pragma: no cover - compiled
    """ICN of one pose (t: (3, 6)) for arm-length sample j (k, inv2la, la: (3, S)); 0 if a chain cannot close."""
    ok0, x0, y0, z0 = row(t[0, 0], t[0, 1], t[0, 2], t[0, 3], t[0, 4], t[0, 5], k[0, j], inv2la[0, j], la[0, j])
    ok1, x1, y1, z1 = row(t[1, 0], t[1, 1], t[1, 2], t[1, 3], t[1, 4], t[1, 5], k[1, j], inv2la[1, j], la[1, j])
    ok2, x2, y2, z2 = row(t[2, 0], t[2, 1], t[2, 2], t[2, 3], t[2, 4], t[2, 5], k[2, j], inv2la[2, j], la[2, j])
    v = icn_of_rows(x0, y0, z0, x1, y1, z1, x2, y2, z2)
    return v if (ok0 & ok1 & ok2) else 0.0


@nb.njit(cache=True, inline="always", fastmath=FM)
def _row_joints(t, i, k, inv2la, la, dq, j):  # pragma: no cover - compiled
    a = t[i, 0] + dq[i, 0, j]
    b = t[i, 1] + dq[i, 1, j]
    c = t[i, 2] + dq[i, 2, j]
    return row(a, b, c, a * a + b * b + c * c, t[i, 4], t[i, 5], k[i, j], inv2la[i, j], la[i, j])


@nb.njit(cache=True, inline="always", fastmath=FM)
def icn_one_joints(t, k, inv2la, la, dq, j):  # pragma: no cover - compiled
    """ICN of one pose for sample j with joint errors dq (3, 3, S) (chain-frame dP - dB [m])."""
    ok0, x0, y0, z0 = _row_joints(t, 0, k, inv2la, la, dq, j)
    ok1, x1, y1, z1 = _row_joints(t, 1, k, inv2la, la, dq, j)
    ok2, x2, y2, z2 = _row_joints(t, 2, k, inv2la, la, dq, j)
    v = icn_of_rows(x0, y0, z0, x1, y1, z1, x2, y2, z2)
    return v if (ok0 & ok1 & ok2) else 0.0


def arm_terms(la: np.ndarray, lb: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-sample constants from arm lengths (S, 3) [m], each (3, S): L_A^2 - L_B^2, 1 / (2 L_A), L_A."""
    la = np.asarray(la, float).T
    lb = np.asarray(lb, float).T
    return np.ascontiguousarray(la * la - lb * lb), np.ascontiguousarray(0.5 / la), np.ascontiguousarray(la)


def joint_terms(dq: np.ndarray) -> np.ndarray:
    """Joint errors dP - dB (S, 3, 3) (chain, chain-frame coordinate) -> the kernels' (3, 3, S)."""
    return np.ascontiguousarray(np.transpose(dq, (1, 2, 0)), float)


class LinkSamples(NamedTuple):
    """Drawn robots with arm-length errors only, for `rmp.arch.loops` (each (3, S))."""

    k: np.ndarray  # L_A^2 - L_B^2 [m^2]
    inv2la: np.ndarray  # 1 / (2 L_A) [1/m]
    la: np.ndarray  # L_A [m]


class JointSamples(NamedTuple):
    """Drawn robots with arm-length and joint errors, for `rmp.arch.loops`."""

    k: np.ndarray
    inv2la: np.ndarray
    la: np.ndarray
    dq: np.ndarray  # (3, 3, S) dP - dB in the chain frames [m]


def kernel_samples(m: Delta, samples) -> LinkSamples | JointSamples:
    """The sample set of drawn robots (`rmp.arch.delta.uncertainty.Samples`): `JointSamples` with joint errors."""
    terms = arm_terms(samples.la, samples.lb)
    return LinkSamples(*terms) if samples.dq is None else JointSamples(*terms, joint_terms(samples.dq))


def _icn_matrix(m: Delta, poses: np.ndarray, sc: LinkSamples | JointSamples) -> np.ndarray:
    out = np.empty((len(poses), sc.la.shape[1]))
    fn = loops.icn_matrix_serial if out.size < SERIAL_BELOW else loops.icn_matrix
    fn(pose_terms(m, poses), sc, out)
    return out


def icn_samples(m: Delta, poses: np.ndarray, samples) -> np.ndarray:
    """ICN for every pose (N, 3) and drawn robot: (N, S)."""
    return _icn_matrix(m, poses, kernel_samples(m, samples))


def nominal_icn(m: Delta, poses: np.ndarray) -> np.ndarray:
    """ICN at the nominal geometry, (N,): the fast equivalent of `rmp.arch.delta.model.icn`."""
    return _icn_matrix(m, poses, LinkSamples(*arm_terms(m.la[None], m.lb[None])))[:, 0]


def icn_stats(m: Delta, poses: np.ndarray, samples, cicn: float, shift: np.ndarray) -> np.ndarray:
    """Counts and shifted moments per pose, (N, 5); see `rmp.arch.loops.icn_stats`."""
    out = np.empty((len(poses), 5))
    sc = kernel_samples(m, samples)
    loops.icn_stats(pose_terms(m, poses), sc, float(cicn), np.ascontiguousarray(shift, float), out)
    return out


# -- first-order workspace failure --------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def p_ws_one(t, la, lb, s_la, s_lb, s_j2):  # pragma: no cover - compiled
    """First-order workspace-failure probability of one pose: chain i closes iff g1 = L_B - D_min >= 0 and
    g2 = D_max - L_B >= 0 (D_min, D_max = sqrt(b^2 + (rho -/+ L_A)^2): the distances from P_i to the nearest and
    farthest point of the elbow circle); each g is Gaussian to first order (|grad_q D| = 1, |dD/dL_A| =
    |rho -/+ L_A| / D), the two taken independent, the chains too.
    s_j2 = sigma_base_joint^2 + sigma_platform_joint^2 [m^2]."""
    r2 = 1.0 / math.sqrt(2.0)
    p = 1.0
    for i in range(3):
        a, b, c = t[i, 0], t[i, 1], t[i, 2]
        rho = math.sqrt(a * a + c * c)
        dmin = math.sqrt(b * b + (rho - la[i]) ** 2)
        dmax = math.sqrt(b * b + (rho + la[i]) ** 2)
        g1 = lb[i] - dmin
        g2 = dmax - lb[i]
        c1 = (rho - la[i]) / dmin if dmin > 0.0 else 1.0
        c2 = (rho + la[i]) / dmax if dmax > 0.0 else 1.0
        s1 = max(math.sqrt(s_lb[i] ** 2 + (c1 * s_la[i]) ** 2 + s_j2), 1e-300)
        s2 = max(math.sqrt(s_lb[i] ** 2 + (c2 * s_la[i]) ** 2 + s_j2), 1e-300)
        p *= 0.5 * math.erfc(-g1 / s1 * r2) * 0.5 * math.erfc(-g2 / s2 * r2)
    return 1.0 - p


@nb.njit(cache=True)
def _p_ws(terms, la, lb, s_la, s_lb, s_j2, out):  # pragma: no cover - compiled
    for n in range(terms.shape[0]):
        out[n] = p_ws_one(terms[n], la, lb, s_la, s_lb, s_j2)


def p_ws_args(m: Delta, u) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """(L_A, L_B, sigma_L_A, sigma_L_B (3,) each [m], sigma_B^2 + sigma_P^2 [m^2]) for `p_ws_one`."""
    return (
        m.la,
        m.lb,
        np.asarray(u.sigma_upper_arm, float),
        np.asarray(u.sigma_forearm, float),
        u.sigma_base_joint**2 + u.sigma_platform_joint**2,
    )


def p_ws(m: Delta, u, poses: np.ndarray) -> np.ndarray:
    """First-order workspace-failure probability (N,) of poses (N, 3) under uncertainty u."""
    out = np.empty(len(poses))
    _p_ws(pose_terms(m, poses), *p_ws_args(m, u), out)
    return out
