"""Hit-or-miss (Alg. 1), exact for constant alpha.

With alpha fixed along a segment, each platform joint moves on a straight line too:
q_i(t) = d_i(X0) + t (X1 - X0)_xy, t in [0, 1]. Chain i stays closed iff
|l_i1 - l_i2| <= |q_i(t)| <= l_i1 + l_i2 for every t. |q_i(t)|^2 is a convex quadratic in t, so
its maximum is at an end and its minimum at the clamped vertex: the test is exact, with no sampling.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from rmp.arch.rrr3.model import Manipulator


@nb.njit(cache=True, inline="always")
def segment_ok(x0, y0, a0, x1, y1, base, gamma, h, r_in2, r_out2):  # pragma: no cover - compiled
    """True if the segment (x0, y0) -> (x1, y1) at alpha a0 lies inside the workspace."""
    ex = x1 - x0
    ey = y1 - y0
    dd = ex * ex + ey * ey
    for i in range(3):
        ang = a0 + gamma[i]
        dx = x0 + h * math.cos(ang) - base[i, 0]
        dy = y0 + h * math.sin(ang) - base[i, 1]
        n0 = dx * dx + dy * dy
        n1 = (dx + ex) ** 2 + (dy + ey) ** 2
        t = 0.0
        if dd > 0.0:
            t = min(1.0, max(0.0, -(dx * ex + dy * ey) / dd))
        nmin = (dx + t * ex) ** 2 + (dy + t * ey) ** 2
        if max(n0, n1) > r_out2[i] or nmin < r_in2[i]:
            return False
    return True


@nb.njit(cache=True)
def _segments_valid(p0, p1, base, gamma, h, r_in2, r_out2, out):  # pragma: no cover - compiled
    for k in range(p0.shape[0]):
        out[k] = segment_ok(p0[k, 0], p0[k, 1], p0[k, 2], p1[k, 0], p1[k, 1], base, gamma, h, r_in2, r_out2)


def segments_valid(m: Manipulator, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """(K,) bool: the segment p0[k] -> p1[k] (both (K, 3), alpha of p0 held) lies inside the workspace."""
    shape = np.broadcast_shapes(np.shape(p0), np.shape(p1))
    p0 = np.ascontiguousarray(np.broadcast_to(p0, shape), float).reshape(-1, 3)
    p1 = np.ascontiguousarray(np.broadcast_to(p1, shape), float).reshape(-1, 3)
    out = np.empty(p0.shape[0], np.bool_)
    c = constants(m)
    _segments_valid(p0, p1, c[0], c[1], m.h, c[2], c[3], out)
    return out


_CACHE: dict[Manipulator, tuple] = {}


def constants(m: Manipulator) -> tuple:
    """(base (3, 2), gamma (3,), (l1 - l2)^2, (l1 + l2)^2) for the compiled tests."""
    c = _CACHE.get(m)
    if c is None:
        l1, l2 = np.asarray(m.l1), np.asarray(m.l2)
        c = _CACHE[m] = (np.ascontiguousarray(m.base, float), np.asarray(m.gamma, float), (l1 - l2) ** 2,
                         (l1 + l2) ** 2)
    return c
