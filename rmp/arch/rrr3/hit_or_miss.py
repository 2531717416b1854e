"""Hit-or-miss (Alg. 1): exact at constant alpha, conservative by at most 1 um when alpha changes.

With alpha fixed along a segment, each platform joint moves on a straight line too:
q_i(t) = d_i(X0) + t (X1 - X0)_xy, t in [0, 1]. Chain i stays closed iff
|l_i1 - l_i2| <= |q_i(t)| <= l_i1 + l_i2 for every t. |q_i(t)|^2 is a convex quadratic in t, so
its maximum is at an end and its minimum at the clamped vertex: the test is exact, with no sampling.

When alpha changes linearly too (a turning motion), q_i(t) = p_i(t) + h u(alpha(t) + gamma_i) with p_i linear
and u on the unit circle. On a piece of the segment over which alpha turns by at most delta, q_i stays within
the sagitta e = h (1 - cos(delta / 2)) of the chord q_i^c(t) (the same linear motion with u replaced by its
chord between the piece's ends): |q_i(t) - q_i^c(t)| = h |u(t) - chord(t)| <= e. The test therefore runs the
exact chord test on pieces with delta chosen so that e <= SAGITTA (1 um), with the annulus shrunk by e on
both sides. It never accepts a segment that leaves the workspace, and rejects only segments that come
within e of its boundary (tested against dense sampling).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from rmp.arch.rrr3.model import Manipulator

SAGITTA = 1e-6  # [m] the largest distance of a platform joint from its chord on one piece


@nb.njit(cache=True, inline="always")
def _chord_ok(px, py, ex, ey, r_in2, r_out2):  # pragma: no cover - compiled
    """|(px, py) + t (ex, ey)| within [sqrt(r_in2), sqrt(r_out2)] for all t in [0, 1] (exact)."""
    dd = ex * ex + ey * ey
    n0 = px * px + py * py
    n1 = (px + ex) ** 2 + (py + ey) ** 2
    t = 0.0
    if dd > 0.0:
        t = min(1.0, max(0.0, -(px * ex + py * ey) / dd))
    nmin = (px + t * ex) ** 2 + (py + t * ey) ** 2
    return not (max(n0, n1) > r_out2 or nmin < r_in2)


@nb.njit(cache=True, inline="always")
def segment_ok(x0, y0, a0, x1, y1, a1, base, gamma, h, r_in2, r_out2):  # pragma: no cover - compiled
    """True if the segment (x0, y0, a0) -> (x1, y1, a1) lies inside the workspace (see module docstring)."""
    ex = x1 - x0
    ey = y1 - y0
    if a1 == a0:  # the paper's constant-alpha motion: exact
        for i in range(3):
            ang = a0 + gamma[i]
            dx = x0 + h * math.cos(ang) - base[i, 0]
            dy = y0 + h * math.sin(ang) - base[i, 1]
            if not _chord_ok(dx, dy, ex, ey, r_in2[i], r_out2[i]):
                return False
        return True
    delta = 2.0 * math.acos(max(-1.0, 1.0 - SAGITTA / h))  # the turn per piece whose sagitta is SAGITTA
    n = max(1, int(math.ceil(abs(a1 - a0) / delta)))
    e = h * (1.0 - math.cos(abs(a1 - a0) / n / 2.0))
    for i in range(3):
        r_in = math.sqrt(r_in2[i]) + e
        r_out = math.sqrt(r_out2[i]) - e
        if r_out <= r_in:
            return False
        lo2, hi2 = r_in * r_in, r_out * r_out
        for k in range(n):
            s0 = k / n
            s1 = (k + 1) / n
            ang0 = a0 + s0 * (a1 - a0) + gamma[i]
            ang1 = a0 + s1 * (a1 - a0) + gamma[i]
            px = x0 + s0 * ex + h * math.cos(ang0) - base[i, 0]
            py = y0 + s0 * ey + h * math.sin(ang0) - base[i, 1]
            qx = x0 + s1 * ex + h * math.cos(ang1) - base[i, 0]
            qy = y0 + s1 * ey + h * math.sin(ang1) - base[i, 1]
            if not _chord_ok(px, py, qx - px, qy - py, lo2, hi2):
                return False
    return True


@nb.njit(cache=True)
def _segments_valid(p0, p1, base, gamma, h, r_in2, r_out2, out):  # pragma: no cover - compiled
    for k in range(p0.shape[0]):
        out[k] = segment_ok(p0[k, 0], p0[k, 1], p0[k, 2], p1[k, 0], p1[k, 1], p1[k, 2], base, gamma, h, r_in2, r_out2)


def segments_valid(m: Manipulator, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """(K,) bool: the segment p0[k] -> p1[k] (both (K, 3); alpha linear between them) lies inside the workspace."""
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
