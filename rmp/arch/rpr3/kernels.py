"""Fast ICN of the 3RPR over (poses x robot samples): the arithmetic core of its Monte Carlo.

Per sample and leg everything is algebraic: the joint errors move A_i (base frame, dA) and c_i (platform frame,
dc, turned by R(alpha)), so d_i = (x, y) + R(alpha)(c_i + dc_i) - (A_i + dA_i), rho_i = |d_i|, u_i = d_i / rho_i,
and the row of the homogenized Jacobian is (u_ix, u_iy, ((R(alpha)(c_i + dc_i)) x u_i) / L_c). A sample whose
leg leaves the stroke has ICN 0. The ICN of the rows is `rmp.arch.linalg3.icn_of_rows`. No inverse kinematics
is solved: the 3RPR's is the leg length itself.

Pose terms t (3, 6) per pose: dx, dy (nominal d_i), rx, ry (nominal R(alpha) c_i), cos alpha, sin alpha.
Sample arrays (3, 2, S): da (world x, y of A_i's error), dc (platform-frame x, y of c_i's error); sample 0 of
the nominal constants is all zeros.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from rmp.arch import loops
from rmp.arch.linalg3 import FM, icn_of_rows
from rmp.arch.rpr3.model import Planar3RPR

SERIAL_BELOW = 20_000  # work items under which a kernel runs on one thread


@nb.njit(cache=True, inline="always")
def terms_one(x, y, al, base, plat, t):  # pragma: no cover - compiled
    """Fill t (3, 6) with the pose terms of (x, y, alpha)."""
    ca, sa = math.cos(al), math.sin(al)
    for i in range(3):
        rx = ca * plat[i, 0] - sa * plat[i, 1]
        ry = sa * plat[i, 0] + ca * plat[i, 1]
        t[i, 0] = x + rx - base[i, 0]
        t[i, 1] = y + ry - base[i, 1]
        t[i, 2] = rx
        t[i, 3] = ry
        t[i, 4] = ca
        t[i, 5] = sa


@nb.njit(cache=True)
def _pose_terms(poses, base, plat, out):  # pragma: no cover - compiled
    for n in range(poses.shape[0]):
        terms_one(poses[n, 0], poses[n, 1], poses[n, 2], base, plat, out[n])


def pose_terms(m: Planar3RPR, poses: np.ndarray) -> np.ndarray:
    """Per-pose terms (N, 3, 6); see the module docstring."""
    poses = np.ascontiguousarray(np.asarray(poses, float).reshape(-1, 3))
    out = np.empty((poses.shape[0], 3, 6))
    _pose_terms(poses, np.ascontiguousarray(m.base, float), np.ascontiguousarray(m.platform, float), out)
    return out


@nb.njit(cache=True, inline="always", fastmath=FM)
def _row(t, i, dax, day, dcx, dcy, lo2, hi2, inv_lc):  # pragma: no cover - compiled
    """Row i of the homogenized Jacobian with joint errors; ok: the leg is within its stroke."""
    ca, sa = t[i, 4], t[i, 5]
    ox = ca * dcx - sa * dcy
    oy = sa * dcx + ca * dcy
    rx = t[i, 2] + ox
    ry = t[i, 3] + oy
    dx = t[i, 0] + ox - dax
    dy = t[i, 1] + oy - day
    r2 = dx * dx + dy * dy
    ok = (r2 >= lo2) & (r2 <= hi2)
    inv = 1.0 / math.sqrt(r2) if r2 > 0.0 else 0.0
    ux, uy = dx * inv, dy * inv
    return ok, ux, uy, (rx * uy - ry * ux) * inv_lc


@nb.njit(cache=True, inline="always", fastmath=FM)
def icn_one(t, da, dc, j, lo2, hi2, inv_lc):  # pragma: no cover - compiled
    """ICN of one pose (t: (3, 6)) for robot sample j (da, dc: (3, 2, S)); 0 if a leg leaves its stroke."""
    ok0, x0, y0, z0 = _row(t, 0, da[0, 0, j], da[0, 1, j], dc[0, 0, j], dc[0, 1, j], lo2, hi2, inv_lc)
    ok1, x1, y1, z1 = _row(t, 1, da[1, 0, j], da[1, 1, j], dc[1, 0, j], dc[1, 1, j], lo2, hi2, inv_lc)
    ok2, x2, y2, z2 = _row(t, 2, da[2, 0, j], da[2, 1, j], dc[2, 0, j], dc[2, 1, j], lo2, hi2, inv_lc)
    v = icn_of_rows(x0, y0, z0, x1, y1, z1, x2, y2, z2)
    return v if (ok0 & ok1 & ok2) else 0.0


def limits(m: Planar3RPR) -> tuple[float, float, float]:
    """(stroke_min^2, stroke_max^2, 1 / L_c) for the kernels."""
    return m.stroke[0] ** 2, m.stroke[1] ** 2, 1.0 / m.lc


class JointSamples(NamedTuple):
    """Drawn robots (or the delta method's step sets) for `rmp.arch.loops`: joint errors (3, 2, S) and the limits."""

    da: np.ndarray  # world x, y of A_i's error [m]
    dc: np.ndarray  # platform-frame x, y of c_i's error [m]
    lo2: float  # stroke_min^2 [m^2]
    hi2: float  # stroke_max^2 [m^2]
    inv_lc: float  # 1 / L_c [1/m]


def joint_samples(m: Planar3RPR, da: np.ndarray, dc: np.ndarray) -> JointSamples:
    """The `JointSamples` of joint errors da, dc (3, 2, S) [m] on the geometry m."""
    return JointSamples(da, dc, *limits(m))


_NOMINAL = (np.zeros((3, 2, 1)), np.zeros((3, 2, 1)))


def _icn_matrix(m: Planar3RPR, poses: np.ndarray, sc: JointSamples) -> np.ndarray:
    out = np.empty((len(poses), sc.da.shape[2]))
    fn = loops.icn_matrix_serial if out.size < SERIAL_BELOW else loops.icn_matrix
    fn(pose_terms(m, poses), sc, out)
    return out


def icn_samples(m: Planar3RPR, poses: np.ndarray, samples) -> np.ndarray:
    """ICN for every pose (N, 3) and robot sample (`rmp.arch.rpr3.uncertainty.Samples`): (N, S)."""
    return _icn_matrix(m, poses, joint_samples(m, samples.da, samples.dc))


def nominal_icn(m: Planar3RPR, poses: np.ndarray) -> np.ndarray:
    """ICN at the nominal geometry, (N,): the fast equivalent of `rmp.arch.rpr3.model.icn`."""
    return _icn_matrix(m, poses, joint_samples(m, *_NOMINAL))[:, 0]


def icn_stats(m: Planar3RPR, poses: np.ndarray, samples, cicn: float, shift: np.ndarray) -> np.ndarray:
    """Counts and shifted moments per pose, (N, 5); see `rmp.arch.loops.icn_stats`."""
    out = np.empty((len(poses), 5))
    loops.icn_stats(
        pose_terms(m, poses),
        joint_samples(m, samples.da, samples.dc),
        float(cicn),
        np.ascontiguousarray(shift, float),
        out,
    )
    return out


@nb.njit(cache=True, inline="always")
def p_ws_one(t, lo, hi, s):  # pragma: no cover - compiled
    """First-order workspace-failure probability of one pose: rho_i ~ N(|d_i|, s) (s: the error's projection on
    u_i, sqrt(sigma_A^2 + sigma_c^2) for isotropic errors), every leg inside [lo, hi] independently."""
    r2 = 1.0 / math.sqrt(2.0)
    p = 1.0
    for i in range(3):
        rho = math.sqrt(t[i, 0] * t[i, 0] + t[i, 1] * t[i, 1])
        p *= 0.5 * math.erfc(-(hi - rho) / s * r2) - 0.5 * math.erfc(-(lo - rho) / s * r2)
    return 1.0 - p


@nb.njit(cache=True)
def _p_ws(terms, lo, hi, s, out):  # pragma: no cover - compiled
    for n in range(terms.shape[0]):
        out[n] = p_ws_one(terms[n], lo, hi, s)


def p_ws(m: Planar3RPR, u, poses: np.ndarray) -> np.ndarray:
    """First-order workspace-failure probability (N,) of poses (N, 3) under uncertainty u."""
    out = np.empty(len(poses))
    _p_ws(pose_terms(m, poses), m.stroke[0], m.stroke[1], max(u.leg_sigma, 1e-300), out)
    return out
