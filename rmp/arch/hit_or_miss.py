"""Hit-or-miss (Alg. 1) for a planar 3-chain robot whose chain i closes iff the distance from its base joint A_i
to a platform point P_i lies in [lo_i, hi_i] (the annulus of a two-link chain, the range of a prismatic leg).
P_i sits at radius h_i and polar angle alpha + g_i about the platform centre; each architecture gives its
`Reach` (``rmp/arch/<name>/hit_or_miss.py``).

At constant alpha, P_i moves on a straight line: q_i(t) = d_i(X0) + t (X1 - X0)_xy, t in [0, 1], and |q_i(t)|^2 is a
convex quadratic in t: its maximum is at an end and its minimum at the clamped vertex, so the test is exact, with
no sampling.

When alpha changes linearly too (a turning motion), q_i(t) = p_i(t) + h_i u(alpha(t) + g_i) with p_i linear and u
on the unit circle. On a piece of the segment over which alpha turns by at most delta, q_i stays within the
sagitta e = h_i (1 - cos(delta / 2)) of its chord (the same linear motion with u replaced by its chord between the
piece's ends). The test therefore runs the exact chord test on pieces with delta chosen so that e <= SAGITTA
(1 um), with [lo_i, hi_i] shrunk by e at both ends. It never accepts a segment that leaves the workspace, and
rejects only segments that come within e of its boundary (tested against dense sampling).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

SAGITTA = 1e-6  # [m] the largest distance of a platform point from its chord on one piece


class Reach(NamedTuple):
    """The chains' reach conditions, each (3,): chain i closes iff lo_i <= |P_i - A_i| <= hi_i."""

    base: np.ndarray  # (3, 2) A_i [m]
    h: np.ndarray  # radius of P_i about the platform centre [m]
    g: np.ndarray  # polar angle of P_i in the platform frame [rad]
    lo: np.ndarray  # [m]
    hi: np.ndarray  # [m]
    lo2: np.ndarray  # lo^2 [m^2]
    hi2: np.ndarray  # hi^2 [m^2]


def reach(base, h, g, lo, hi, lo2, hi2) -> Reach:
    """A `Reach` of contiguous float arrays (scalars broadcast to the three chains)."""

    def c(v):
        return np.ascontiguousarray(np.broadcast_to(np.asarray(v, float), (3,)))

    return Reach(np.ascontiguousarray(base, float), c(h), c(g), c(lo), c(hi), c(lo2), c(hi2))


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
def segment_ok(x0, y0, a0, x1, y1, a1, base, hs, g, lo, hi, lo2, hi2):  # pragma: no cover - compiled
    """True if the segment (x0, y0, a0) -> (x1, y1, a1) lies inside the workspace (see module docstring)."""
    ex = x1 - x0
    ey = y1 - y0
    if a1 == a0:  # the paper's constant-alpha motion: exact
        for i in range(3):
            ang = a0 + g[i]
            dx = x0 + hs[i] * math.cos(ang) - base[i, 0]
            dy = y0 + hs[i] * math.sin(ang) - base[i, 1]
            if not chord_ok(dx, dy, ex, ey, lo2[i], hi2[i]):
                return False
        return True
    for i in range(3):
        h = max(hs[i], 1e-300)
        delta = 2.0 * math.acos(max(-1.0, 1.0 - SAGITTA / h))  # the turn per piece; 2 pi for a point at the centre
        n = max(1, int(math.ceil(abs(a1 - a0) / delta)))
        e = h * (1.0 - math.cos(abs(a1 - a0) / n / 2.0))
        r_in = lo[i] + e
        r_out = hi[i] - e
        if r_out <= r_in:
            return False
        r_in2, r_out2 = r_in * r_in, r_out * r_out
        for k in range(n):
            s0 = k / n
            s1 = (k + 1) / n
            ang0 = a0 + s0 * (a1 - a0) + g[i]
            ang1 = a0 + s1 * (a1 - a0) + g[i]
            px = x0 + s0 * ex + h * math.cos(ang0) - base[i, 0]
            py = y0 + s0 * ey + h * math.sin(ang0) - base[i, 1]
            qx = x0 + s1 * ex + h * math.cos(ang1) - base[i, 0]
            qy = y0 + s1 * ey + h * math.sin(ang1) - base[i, 1]
            if not chord_ok(px, py, qx - px, qy - py, r_in2, r_out2):
                return False
    return True


@nb.njit(cache=True)
def _segments_valid(p0, p1, r, out):  # pragma: no cover - compiled
    for k in range(p0.shape[0]):
        out[k] = segment_ok(
            p0[k, 0], p0[k, 1], p0[k, 2], p1[k, 0], p1[k, 1], p1[k, 2], r.base, r.h, r.g, r.lo, r.hi, r.lo2, r.hi2
        )


def segments_valid(r: Reach, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """(K,) bool: the segment p0[k] -> p1[k] (both (K, 3), broadcast; alpha linear between them) lies inside."""
    shape = np.broadcast_shapes(np.shape(p0), np.shape(p1))
    p0 = np.ascontiguousarray(np.broadcast_to(p0, shape), float).reshape(-1, 3)
    p1 = np.ascontiguousarray(np.broadcast_to(p1, shape), float).reshape(-1, 3)
    out = np.empty(p0.shape[0], np.bool_)
    _segments_valid(p0, p1, r, out)
    return out
