"""Fast ICN over (poses x link-length samples): the arithmetic core of the Monte Carlo engine.

Per sample and chain everything is algebraic (no trigonometric call): with d_i = C_i - A_i
fixed by the pose, cos(psi) = -(|d|^2 + l1^2 - l2^2) / (2 l1 |d|) (eq. 18), the actuator
direction follows from the angle-sum formulas, and the row of A (eq. 23) is
``l2 (cos beta, sin beta) = C_i - B_i``. The ICN (eq. 26) of the rows is `rmp.arch.linalg3.icn_of_rows`.

Two carriers of the same formulas:
- ``numba`` (CPU): the kernel `icn_one` (`icn_one_joints` with joint errors) of one pose and drawn robot, fused
  into the shared loops of `rmp.arch.loops` (through `rmp.arch.rrr3.compiled`'s overloads for `LinkSamples` and
  `JointSamples`); nothing (N, S)-sized is stored when only statistics are wanted.
- ``torch`` (CPU or CUDA): the same formulas as tensor ops over (N, S) chunks.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numba as nb
import numpy as np

from rmp.arch import loops
from rmp.arch.linalg3 import FM as _FM
from rmp.arch.linalg3 import icn_of_rows as _icn_of_rows
from rmp.arch.rrr3.model import Manipulator

if TYPE_CHECKING:
    import torch

_TWO_PI_3 = 2.0 * math.pi / 3.0


@nb.njit(cache=True, inline="always")
def terms_one(x, y, al, base, gamma, h, t):  # pragma: no cover - compiled
    """Fill t (3, 6) with the pose terms of (x, y, alpha); see `pose_terms`."""
    for i in range(3):
        ca, sa = math.cos(al + gamma[i]), math.sin(al + gamma[i])
        dx = x + h * ca - base[i, 0]
        dy = y + h * sa - base[i, 1]
        d2 = dx * dx + dy * dy
        t[i, 0] = dx
        t[i, 1] = dy
        t[i, 2] = d2
        t[i, 3] = 1.0 / math.sqrt(d2) if d2 > 0.0 else 0.0
        t[i, 4] = ca
        t[i, 5] = sa


@nb.njit(parallel=True, cache=True)
def _pose_terms(poses, base, gamma, h, out):  # pragma: no cover - compiled
    for n in nb.prange(poses.shape[0]):
        terms_one(poses[n, 0], poses[n, 1], poses[n, 2], base, gamma, h, out[n])


@nb.njit(cache=True)
def _pose_terms_serial(poses, base, gamma, h, out):  # pragma: no cover - compiled
    for n in range(poses.shape[0]):
        terms_one(poses[n, 0], poses[n, 1], poses[n, 2], base, gamma, h, out[n])


SERIAL_BELOW = 20_000  # work items under which a kernel runs on one thread: waking threads costs more


def pose_terms(m: Manipulator, poses: np.ndarray) -> np.ndarray:
    """Per-pose constants, shape (N, 3, 6): dx, dy, |d|^2, 1/|d|, cos(alpha+gamma), sin(alpha+gamma)
    with d_i = C_i - A_i."""
    out = np.empty((poses.shape[0], 3, 6))
    fn = _pose_terms_serial if poses.shape[0] < SERIAL_BELOW else _pose_terms
    fn(np.ascontiguousarray(poses, float), m.base, np.asarray(m.gamma, float), float(m.h), out)
    return out


@nb.njit(cache=True, inline="always")
def p_ws_one(t, mu_s, mu_d, s):  # pragma: no cover - compiled
    """Closed-form workspace-failure probability of one pose (t: (3, 6) pose terms)."""
    r2 = 1.0 / math.sqrt(2.0)
    p = 1.0
    for i in range(3):
        d = math.sqrt(t[i, 2])
        p_long = 0.5 * math.erfc(-(mu_s[i] - d) / s[i] * r2)
        p_short = 0.5 * math.erfc(-(d - mu_d[i]) / s[i] * r2) - 0.5 * math.erfc(-(-d - mu_d[i]) / s[i] * r2)
        p *= p_long * p_short
    return 1.0 - p


@nb.njit(parallel=True, cache=True)
def _p_ws(terms, mu_s, mu_d, s, out):  # pragma: no cover - compiled
    for n in nb.prange(terms.shape[0]):
        out[n] = p_ws_one(terms[n], mu_s, mu_d, s)


def p_ws_closed_form(m: Manipulator, sigma_l1, sigma_l2, poses: np.ndarray, terms: np.ndarray | None = None):
    """Closed-form workspace-failure probability (N,); see `rmp.reliability.first_order`."""
    terms = pose_terms(m, poses) if terms is None else terms
    out = np.empty(terms.shape[0])
    _p_ws(
        terms,
        np.asarray(m.l1) + np.asarray(m.l2),
        np.asarray(m.l2) - np.asarray(m.l1),
        np.hypot(sigma_l1, sigma_l2),
        out,
    )
    return out


@nb.njit(cache=True, inline="always", fastmath=_FM)
def _row(t, i, k, inv2l1, L1, mode, h_lc):  # pragma: no cover - compiled
    """Row i of A' (eq. 25); k = L1^2 - L2^2, inv2l1 = 1 / (2 L1). ok is False if chain i cannot close."""
    dx, dy, inv = t[i, 0], t[i, 1], t[i, 3]
    c = -(t[i, 2] + k) * inv * inv2l1  # cos(psi), eq. (18)
    ok = (c >= -1.0) & (c <= 1.0) & (inv > 0.0)
    c = min(1.0, max(-1.0, c))
    s = -mode * math.sqrt(1.0 - c * c)
    cphi, sphi = -dx * inv, -dy * inv
    wx = dx - L1 * (cphi * c - sphi * s)
    wy = dy - L1 * (sphi * c + cphi * s)
    return ok, wx, wy, h_lc * (wy * t[i, 4] - wx * t[i, 5])


@nb.njit(cache=True, inline="always", fastmath=_FM)
def icn_one(t, k, inv2l1, l1, j, modes, h_lc):  # pragma: no cover - compiled
    """ICN of one pose (t: (3, 6) pose terms) with link sample j (k, inv2l1, l1: (3, S))."""
    ok0, x0, y0, z0 = _row(t, 0, k[0, j], inv2l1[0, j], l1[0, j], modes[0], h_lc)
    ok1, x1, y1, z1 = _row(t, 1, k[1, j], inv2l1[1, j], l1[1, j], modes[1], h_lc)
    ok2, x2, y2, z2 = _row(t, 2, k[2, j], inv2l1[2, j], l1[2, j], modes[2], h_lc)
    v = _icn_of_rows(x0, y0, z0, x1, y1, z1, x2, y2, z2)
    return v if (ok0 & ok1 & ok2) else 0.0


def sample_terms(l1: np.ndarray, l2: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-sample constants, each (3, S): L1^2 - L2^2, 1 / (2 L1), L1."""
    l1 = np.asarray(l1, float).T
    l2 = np.asarray(l2, float).T
    return (np.ascontiguousarray(l1 * l1 - l2 * l2), np.ascontiguousarray(0.5 / l1), np.ascontiguousarray(l1))


class LinkSamples(NamedTuple):
    """Drawn robots with link errors only, for `rmp.arch.loops` (each (3, S) but the last two)."""

    k: np.ndarray  # L1^2 - L2^2 [m^2]
    inv2l1: np.ndarray  # 1 / (2 L1) [1/m]
    l1: np.ndarray  # L1 [m]
    modes: np.ndarray  # (3,) working modes as floats
    h_lc: float  # h / L_c


def link_samples(m: Manipulator, l1: np.ndarray, l2: np.ndarray) -> LinkSamples:
    """The `LinkSamples` of link lengths l1, l2 (S, 3) [m] on the geometry m."""
    return LinkSamples(*sample_terms(l1, l2), np.asarray(m.modes, float), m.h / m.lc)


def icn_samples_numba(m: Manipulator, poses: np.ndarray, l1: np.ndarray, l2: np.ndarray) -> np.ndarray:
    """ICN for every pose and link-length sample: poses (N, 3), l1, l2 (S, 3) [m] -> (N, S)."""
    out = np.empty((poses.shape[0], np.shape(l1)[0]))
    fn = loops.icn_matrix_serial if out.size < SERIAL_BELOW else loops.icn_matrix
    fn(pose_terms(m, poses), link_samples(m, l1, l2), out)
    return out


def nominal_icn(m: Manipulator, poses: np.ndarray) -> np.ndarray:
    """ICN at the nominal link lengths, (N,): the fast equivalent of `rmp.arch.rrr3.model.icn`."""
    return icn_samples_numba(m, poses, np.asarray(m.l1)[None], np.asarray(m.l2)[None])[:, 0]


def icn_stats_numba(
    m: Manipulator, poses: np.ndarray, l1: np.ndarray, l2: np.ndarray, cicn: float, shift: np.ndarray
) -> np.ndarray:
    """Counts and shifted moments per pose, (N, 5); see `rmp.arch.loops.icn_stats`."""
    out = np.empty((poses.shape[0], 5))
    loops.icn_stats(pose_terms(m, poses), link_samples(m, l1, l2), float(cicn), np.ascontiguousarray(shift, float), out)
    return out


# -- joint-position errors (base joints A_i, platform joints C_i) -------------------------------------
# The same formulas with per-sample joint offsets. The offsets change d_i = C_i - A_i, |d_i| and the
# platform lever C_i - X per sample; everything else is as above. Kept apart from the link-only kernels so
# those keep their speed and their bits when the joints are exact.


@nb.njit(cache=True, inline="always", fastmath=_FM)
def _row_joints(t, i, k, inv2l1, L1, mode, dax, day, dcr, dct, h, inv_lc):  # pragma: no cover - compiled
    """Row i of A' with base-joint error (dax, day) and platform-joint error (dcr, dct); ok: chain i closes."""
    ca, sa = t[i, 4], t[i, 5]
    ox = dcr * ca - dct * sa
    oy = dcr * sa + dct * ca
    dx = t[i, 0] + ox - dax
    dy = t[i, 1] + oy - day
    d2 = dx * dx + dy * dy
    inv = 1.0 / math.sqrt(d2) if d2 > 0.0 else 0.0
    c = -(d2 + k) * inv * inv2l1
    ok = (c >= -1.0) & (c <= 1.0) & (inv > 0.0)
    c = min(1.0, max(-1.0, c))
    sn = -mode * math.sqrt(1.0 - c * c)
    cphi, sphi = -dx * inv, -dy * inv
    wx = dx - L1 * (cphi * c - sphi * sn)
    wy = dy - L1 * (sphi * c + cphi * sn)
    return ok, wx, wy, inv_lc * ((h * ca + ox) * wy - (h * sa + oy) * wx)


@nb.njit(cache=True, inline="always", fastmath=_FM)
def icn_one_joints(t, k, inv2l1, l1, da, dc, j, modes, h, inv_lc):  # pragma: no cover - compiled
    """ICN of one pose with sample j of links (k, inv2l1, l1: (3, S)) and joint errors da, dc: (3, 2, S)
    (da: world x, y of A_i; dc: radial, tangential of C_i)."""
    ok0, x0, y0, z0 = _row_joints(
        t, 0, k[0, j], inv2l1[0, j], l1[0, j], modes[0], da[0, 0, j], da[0, 1, j], dc[0, 0, j], dc[0, 1, j], h, inv_lc
    )
    ok1, x1, y1, z1 = _row_joints(
        t, 1, k[1, j], inv2l1[1, j], l1[1, j], modes[1], da[1, 0, j], da[1, 1, j], dc[1, 0, j], dc[1, 1, j], h, inv_lc
    )
    ok2, x2, y2, z2 = _row_joints(
        t, 2, k[2, j], inv2l1[2, j], l1[2, j], modes[2], da[2, 0, j], da[2, 1, j], dc[2, 0, j], dc[2, 1, j], h, inv_lc
    )
    v = _icn_of_rows(x0, y0, z0, x1, y1, z1, x2, y2, z2)
    return v if (ok0 & ok1 & ok2) else 0.0


def joint_terms(d_a: np.ndarray, d_c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint errors (S, 3, 2) -> the kernels' contiguous (3, 2, S) layout."""
    return (
        np.ascontiguousarray(np.transpose(d_a, (1, 2, 0)), float),
        np.ascontiguousarray(np.transpose(d_c, (1, 2, 0)), float),
    )


class JointSamples(NamedTuple):
    """Drawn robots with link and joint errors, for `rmp.arch.loops` (links as `LinkSamples`, joints (3, 2, S))."""

    k: np.ndarray
    inv2l1: np.ndarray
    l1: np.ndarray
    da: np.ndarray  # world x, y of A_i's error [m]
    dc: np.ndarray  # radial, tangential error of C_i [m]
    modes: np.ndarray
    h: float  # [m]
    inv_lc: float  # 1 / L_c [1/m]


def joint_samples(m: Manipulator, samples) -> JointSamples:
    """The `JointSamples` of robot samples (`rmp.arch.rrr3.uncertainty.Samples` with joint errors) on m."""
    return JointSamples(
        *sample_terms(samples.l1, samples.l2),
        *joint_terms(samples.d_a, samples.d_c),
        np.asarray(m.modes, float),
        float(m.h),
        1.0 / m.lc,
    )


def kernel_samples(m: Manipulator, samples) -> LinkSamples | JointSamples:
    """The sample set of `rmp.arch.loops` for robot samples: `JointSamples` with joint errors, else `LinkSamples`
    (whose kernel keeps its speed and its bits)."""
    if samples.d_a is None:
        return link_samples(m, samples.l1, samples.l2)
    return joint_samples(m, samples)


def icn_samples_robots(m: Manipulator, poses: np.ndarray, samples) -> np.ndarray:
    """ICN for every pose and robot sample (`rmp.arch.rrr3.uncertainty.Samples`): (N, S); joint errors included."""
    if samples.d_a is None:
        return icn_samples_numba(m, poses, samples.l1, samples.l2)
    out = np.empty((poses.shape[0], samples.l1.shape[0]))
    loops.icn_matrix(pose_terms(m, poses), joint_samples(m, samples), out)
    return out


def icn_stats_robots(m: Manipulator, poses: np.ndarray, samples, cicn: float, shift: np.ndarray) -> np.ndarray:
    """`icn_stats_numba` for robot samples (joint errors included when present), (N, 5)."""
    out = np.empty((poses.shape[0], 5))
    loops.icn_stats(
        pose_terms(m, poses), kernel_samples(m, samples), float(cicn), np.ascontiguousarray(shift, float), out
    )
    return out


def icn_samples_torch(m: Manipulator, poses: np.ndarray, l1, l2, *, device: str = "cpu") -> torch.Tensor:
    """Same as `icn_samples_numba` as torch ops; l1, l2 may already be tensors on `device`.

    Returns a float64 tensor (N, S) on `device`.
    """
    import torch

    t = torch.as_tensor(pose_terms(m, poses), dtype=torch.float64, device=device)[:, None]  # (N, 1, 3, 6)
    L1 = torch.as_tensor(l1, dtype=torch.float64, device=device)[None]  # (1, S, 3)
    L2 = torch.as_tensor(l2, dtype=torch.float64, device=device)[None]
    modes = torch.as_tensor(m.modes, dtype=torch.float64, device=device)
    dx, dy, d2, inv, ca, sa = t.unbind(-1)  # each (N, 1, 3)
    c = -(d2 + L1 * L1 - L2 * L2) * inv / (2.0 * L1)
    ok = ((c >= -1.0) & (c <= 1.0) & (inv > 0)).all(-1)  # (N, S)
    c = c.clamp(-1.0, 1.0)
    s = -modes * torch.sqrt(1.0 - c * c)
    cphi, sphi = -dx * inv, -dy * inv
    wx = dx - L1 * (cphi * c - sphi * s)
    wy = dy - L1 * (sphi * c + cphi * s)
    rows = torch.stack([wx, wy, (m.h / m.lc) * (wy * ca - wx * sa)], dim=-1)  # (N, S, 3 chains, 3)
    g = rows.transpose(-1, -2) @ rows
    det = torch.linalg.det(rows)
    q = g.diagonal(dim1=-2, dim2=-1).sum(-1) / 3.0
    a0, a1, a2 = g[..., 0, 0] - q, g[..., 1, 1] - q, g[..., 2, 2] - q
    g01, g02, g12 = g[..., 0, 1], g[..., 0, 2], g[..., 1, 2]
    p = torch.sqrt((a0 * a0 + a1 * a1 + a2 * a2 + 2.0 * (g01 * g01 + g02 * g02 + g12 * g12)) / 6.0)
    pp = torch.where(p > 1e-300, p, torch.ones_like(p))
    detb = (a0 * (a1 * a2 - g12 * g12) - g01 * (g01 * a2 - g12 * g02) + g02 * (g01 * g12 - a1 * g02)) / pp**3
    hr = (0.5 * detb).clamp(-1.0, 1.0)
    lmax = q + 2.0 * p * torch.cos(torch.acos(hr) / 3.0)
    ssum = 3.0 * q - lmax
    prod = det * det / lmax
    disc = (ssum * ssum - 4.0 * prod).clamp(min=0.0)
    lmin = torch.where(ssum > 0, 2.0 * prod / (ssum + torch.sqrt(disc)), torch.zeros_like(ssum))
    out = torch.sqrt(lmin.clamp(min=0.0) / lmax)
    out = torch.where(p > 1e-300, out, torch.ones_like(out))
    return torch.where(ok, out, torch.zeros_like(out))
