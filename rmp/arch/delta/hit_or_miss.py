"""Hit-or-miss (Alg. 1) for the Delta: exact, by a polynomial certificate (no sampling, no Lipschitz step).

Chain i closes iff F_i = 4 L_A^2 rho^2 - K'^2 >= 0 with rho^2 = a^2 + c^2 and K' = |q|^2 + L_A^2 - L_B^2
(`rmp.arch.delta.model`: F_i / (4 L_A^2) = rho^2 - K^2). On a segment linear in (x, y, z) the chain coordinates
q(t) = q0 + t e are linear in t, so rho^2 and K' are quadratics and F_i(t) is a quartic polynomial in t in [0, 1].
It is written in the Bernstein basis of degree 4 on [0, 1]: F_i(t) lies between its smallest and largest
coefficient, and its end coefficients are F_i(0) and F_i(1). The test

- accepts an interval whose five coefficients are all >= tol (then F_i >= tol on it: certified inside);
- rejects an interval with an end value < tol (a point of the segment is outside, or within tol of the boundary);
- otherwise halves it (de Casteljau), to at most MAX_DEPTH halvings (2^-40 of the segment), and rejects what is
  still uncertain there.

So it never accepts a segment that leaves the workspace; it rejects only segments that come within tol of the
boundary: tol = 1e-13 x the size of F's terms, about 1e-12 m of reach slack (F ~ 8 L_A rho L_B x slack near the
boundary), far below rounding elsewhere in rmp. Halvings are needed only where F comes close to 0, and the control
polygon closes on F quadratically, so a segment passing 1 um from the boundary costs about ten.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from rmp.arch.delta.kernels import frame_constants
from rmp.arch.delta.model import Delta

MAX_DEPTH = 40  # halvings of [0, 1] before an uncertain piece is rejected
REL_TOL = 1e-13  # tol / (the size of F's terms)


@nb.njit(cache=True, inline="always")
def _all_at_least(c, tol):  # pragma: no cover - compiled
    return c[0] >= tol and c[1] >= tol and c[2] >= tol and c[3] >= tol and c[4] >= tol


@nb.njit(cache=True)
def chain_ok(a0, b0, c0, ea, eb, ec, k, la):  # pragma: no cover - compiled
    """F_i(t) >= tol on [0, 1] for q(t) = (a0, b0, c0) + t (ea, eb, ec) [m]; k = L_A^2 - L_B^2 [m^2], la = L_A [m]."""
    r0 = a0 * a0 + c0 * c0  # rho^2 = r0 + r1 t + r2 t^2
    r1 = 2.0 * (a0 * ea + c0 * ec)
    r2 = ea * ea + ec * ec
    k0 = r0 + b0 * b0 + k  # K' = k0 + k1 t + k2 t^2
    k1 = r1 + 2.0 * b0 * eb
    k2 = r2 + eb * eb
    l4 = 4.0 * la * la
    p0 = l4 * r0 - k0 * k0  # power-basis coefficients of F
    p1 = l4 * r1 - 2.0 * k0 * k1
    p2 = l4 * r2 - k1 * k1 - 2.0 * k0 * k2
    p3 = -2.0 * k1 * k2
    p4 = -k2 * k2
    ka = abs(k0) + abs(k1) + abs(k2)
    tol = REL_TOL * (l4 * (r0 + abs(r1) + r2) + ka * ka)
    c = np.empty(5)
    c[0] = p0
    c[1] = p0 + p1 / 4.0
    c[2] = p0 + p1 / 2.0 + p2 / 6.0
    c[3] = p0 + 0.75 * p1 + p2 / 2.0 + p3 / 4.0
    c[4] = p0 + p1 + p2 + p3 + p4
    if c[0] < tol or c[4] < tol:
        return False
    if _all_at_least(c, tol):
        return True
    stack = np.empty((MAX_DEPTH + 2, 5))
    depth = np.empty(MAX_DEPTH + 2, np.int64)
    stack[0] = c
    depth[0] = 0
    n = 1
    w = np.empty((5, 5))
    while n > 0:
        n -= 1
        c = stack[n].copy()
        d = depth[n]
        if _all_at_least(c, tol):
            continue
        if c[0] < tol or c[4] < tol or d >= MAX_DEPTH:
            return False
        w[0] = c  # de Casteljau at 1/2: the left half's coefficients are w[j, 0], the right half's w[4 - j, j]
        for r in range(1, 5):
            for j in range(5 - r):
                w[r, j] = 0.5 * (w[r - 1, j] + w[r - 1, j + 1])
        for j in range(5):
            stack[n, j] = w[4 - j, j]  # right half first: the left one is examined next
            stack[n + 1, j] = w[j, 0]
        depth[n] = d + 1
        depth[n + 1] = d + 1
        n += 2
    return True


@nb.njit(cache=True)
def segment_ok(x0, y0, z0, x1, y1, z1, cphi, sphi, dr, k, la):  # pragma: no cover - compiled
    """True if the segment (x0, y0, z0) -> (x1, y1, z1) [m] lies inside the workspace (module docstring);
    cphi, sphi (3,), dr = r - R, k (3,) = L_A^2 - L_B^2, la (3,) = L_A."""
    ex, ey, ez = x1 - x0, y1 - y0, z1 - z0
    for i in range(3):
        a0 = x0 * cphi[i] + y0 * sphi[i] + dr
        b0 = -x0 * sphi[i] + y0 * cphi[i]
        ea = ex * cphi[i] + ey * sphi[i]
        eb = -ex * sphi[i] + ey * cphi[i]
        if not chain_ok(a0, b0, z0, ea, eb, ez, k[i], la[i]):
            return False
    return True


@nb.njit(cache=True)
def _segments_valid(p0, p1, cphi, sphi, dr, k, la, out):  # pragma: no cover - compiled
    for n in range(p0.shape[0]):
        out[n] = segment_ok(p0[n, 0], p0[n, 1], p0[n, 2], p1[n, 0], p1[n, 1], p1[n, 2], cphi, sphi, dr, k, la)


def reach_constants(m: Delta) -> tuple[np.ndarray, np.ndarray, float, np.ndarray, np.ndarray]:
    """(cos phi_i, sin phi_i, r - R, L_A^2 - L_B^2, L_A) for `segment_ok`."""
    cphi, sphi, dr = frame_constants(m)
    return cphi, sphi, dr, np.ascontiguousarray(m.la**2 - m.lb**2), np.ascontiguousarray(m.la)


def segments_valid(m: Delta, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """(K,) bool: the segment p0[k] -> p1[k] (both (K, 3), broadcast; linear in (x, y, z)) lies inside."""
    shape = np.broadcast_shapes(np.shape(p0), np.shape(p1))
    a = np.ascontiguousarray(np.broadcast_to(p0, shape), float).reshape(-1, 3)
    b = np.ascontiguousarray(np.broadcast_to(p1, shape), float).reshape(-1, 3)
    out = np.empty(a.shape[0], np.bool_)
    _segments_valid(a, b, *reach_constants(m), out)
    return out
