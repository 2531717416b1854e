"""Hit-or-miss (Alg. 1) for the 3RPR: a segment is inside if every leg length stays within the stroke along it.

At constant alpha, B_i moves on a straight line: d_i(t) = d_i(X0) + t (X1 - X0)_xy, t in [0, 1], and the leg
length |d_i(t)| is the distance from A_i to a point moving on a line. |d_i(t)|^2 is a convex quadratic in t:
its maximum is at an end and its minimum at the clamped vertex, so the test is exact, with no sampling.

When alpha turns linearly too, d_i(t) = p_i(t) + |c_i| u(alpha(t) + gamma_i) with p_i linear (gamma_i the polar
angle of c_i). On a piece over which alpha turns by at most delta, B_i stays within the sagitta
e = |c_i| (1 - cos(delta / 2)) of its chord, so the exact chord test runs on pieces whose sagitta is at most
SAGITTA (1 um) with the stroke shrunk by e at both ends: never accepting a segment that leaves the workspace,
rejecting only segments that come within e of a stroke limit (tested against dense sampling).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from rmp.arch.rpr3.model import Planar3RPR

SAGITTA = 1e-6  # [m]


@nb.njit(cache=True, inline="always")
def chord_ok(px, py, ex, ey, lo2, hi2):  # pragma: no cover - compiled
    """|(px, py) + t (ex, ey)|^2 within [lo2, hi2] for all t in [0, 1] (exact)."""
    dd = ex * ex + ey * ey
    n0 = px * px + py * py
    n1 = (px + ex) ** 2 + (py + ey) ** 2
    t = 0.0
    if dd > 0.0:
        t = min(1.0, max(0.0, -(px * ex + py * ey) / dd))
    nmin = (px + t * ex) ** 2 + (py + t * ey) ** 2
    return not (max(n0, n1) > hi2 or nmin < lo2)


@nb.njit(cache=True, inline="always")
def segment_ok(x0, y0, a0, x1, y1, a1, base, plat_r, plat_g, lo, hi):  # pragma: no cover - compiled
    """True if the segment (x0, y0, a0) -> (x1, y1, a1) lies inside the workspace (module docstring)."""
    ex = x1 - x0
    ey = y1 - y0
    if a1 == a0:
        for i in range(3):
            ang = a0 + plat_g[i]
            dx = x0 + plat_r[i] * math.cos(ang) - base[i, 0]
            dy = y0 + plat_r[i] * math.sin(ang) - base[i, 1]
            if not chord_ok(dx, dy, ex, ey, lo * lo, hi * hi):
                return False
        return True
    for i in range(3):
        h = max(plat_r[i], 1e-300)
        delta = 2.0 * math.acos(max(-1.0, 1.0 - SAGITTA / h))  # 2 pi for a joint (almost) at the centre
        n = max(1, int(math.ceil(abs(a1 - a0) / delta)))
        e = h * (1.0 - math.cos(abs(a1 - a0) / n / 2.0))
        r_in = lo + e
        r_out = hi - e
        if r_out <= r_in:
            return False
        lo2, hi2 = r_in * r_in, r_out * r_out
        for k in range(n):
            s0 = k / n
            s1 = (k + 1) / n
            ang0 = a0 + s0 * (a1 - a0) + plat_g[i]
            ang1 = a0 + s1 * (a1 - a0) + plat_g[i]
            px = x0 + s0 * ex + h * math.cos(ang0) - base[i, 0]
            py = y0 + s0 * ey + h * math.sin(ang0) - base[i, 1]
            qx = x0 + s1 * ex + h * math.cos(ang1) - base[i, 0]
            qy = y0 + s1 * ey + h * math.sin(ang1) - base[i, 1]
            if not chord_ok(px, py, qx - px, qy - py, lo2, hi2):
                return False
    return True


@nb.njit(cache=True)
def _segments_valid(p0, p1, base, plat_r, plat_g, lo, hi, out):  # pragma: no cover - compiled
    for k in range(p0.shape[0]):
        out[k] = segment_ok(p0[k, 0], p0[k, 1], p0[k, 2], p1[k, 0], p1[k, 1], p1[k, 2], base, plat_r, plat_g, lo, hi)


def polar_platform(m: Planar3RPR) -> tuple[np.ndarray, np.ndarray]:
    """(|c_i| (3,) [m], gamma_i (3,) [rad]): the platform joints in polar form."""
    c = m.platform
    return np.hypot(c[:, 0], c[:, 1]), np.arctan2(c[:, 1], c[:, 0])


def segments_valid(m: Planar3RPR, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """(K,) bool: the segment p0[k] -> p1[k] (both (K, 3); alpha linear between them) lies inside the workspace."""
    shape = np.broadcast_shapes(np.shape(p0), np.shape(p1))
    p0 = np.ascontiguousarray(np.broadcast_to(p0, shape), float).reshape(-1, 3)
    p1 = np.ascontiguousarray(np.broadcast_to(p1, shape), float).reshape(-1, 3)
    out = np.empty(p0.shape[0], np.bool_)
    r, g = polar_platform(m)
    _segments_valid(p0, p1, np.ascontiguousarray(m.base, float), r, g, m.stroke[0], m.stroke[1], out)
    return out
