"""Refining a lattice path against an exact segment check: any-angle shortcuts, then smoothing toward chords.

`ok(a, b, is_last)` is the exact check of the segment a -> b (the graph planner's `SegmentChecker`); lengths
are in the metric M of eq. (11).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from rmp.arch import Geometry, metric_of, nominal_icn
from rmp.arch.poses import M_DIAG
from rmp.reliability.estimator import p_bar_f

_W = np.asarray(M_DIAG, float)


def distance_m(a: np.ndarray, b: np.ndarray, w: np.ndarray = _W) -> float:
    """Distance in the metric M of weights w (the plane's distance at equal third coordinate)."""
    if a[2] == b[2]:
        return math.dist(a[:2], b[:2])
    return float(np.linalg.norm((b - a) * w))


def shortcut(
    pts: np.ndarray,
    ok: Callable[[np.ndarray, np.ndarray, bool], bool],
    seg_cost: Callable[[np.ndarray, np.ndarray], float] | None = None,
) -> np.ndarray:
    """Any-angle shortcutting: from each kept vertex, the farthest later vertex reachable by one checked segment.

    With `seg_cost` (risk-weighted planning) a shortcut must also cost no more than the stretch it replaces.
    """
    out = [pts[0]]
    i, last = 0, len(pts) - 1
    if seg_cost is not None:
        edge = np.array([seg_cost(p, q) for p, q in zip(pts[:-1], pts[1:])])
        prefix = np.concatenate([[0.0], np.cumsum(edge)])
    while i < last:
        lo, hi = i + 1, last  # lo is always reachable (an already checked edge); find the farthest
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if ok(pts[i], pts[mid], mid == last):
                lo = mid
            else:
                hi = mid - 1
        if seg_cost is not None:
            while lo > i + 1 and seg_cost(pts[i], pts[lo]) > prefix[lo] - prefix[i] + 1e-12:
                lo -= 1
                while lo > i + 1 and not ok(pts[i], pts[lo], lo == last):
                    lo -= 1
        out.append(pts[lo])
        i = lo
    return np.array(out)


def smooth(
    pts: np.ndarray, ok: Callable[[np.ndarray, np.ndarray, bool], bool], rounds: int, w: np.ndarray = _W
) -> np.ndarray:
    """Move interior vertices toward the chord of their neighbours (in the metric of weights w) while both new
    segments stay valid."""
    pts = pts.copy()
    for _ in range(rounds):
        moved = False
        for i in range(1, len(pts) - 1):
            a, v, b = pts[i - 1], pts[i], pts[i + 1]
            d = (b - a) * w  # in the metric M: the plane's at constant alpha
            t = float(np.clip(np.dot((v - a) * w, d) / max(np.dot(d, d), 1e-30), 0.0, 1.0))
            target = a + t * (b - a)
            for lam in (1.0, 0.5, 0.25):
                cand = v + lam * (target - v)
                if np.linalg.norm((cand - v) * w) < 1e-7:
                    break
                if ok(a, cand, False) and ok(cand, b, i + 1 == len(pts) - 1):
                    pts[i] = cand
                    moved = True
                    break
        if not moved:
            break
    return pts


def risk_cost(m: Geometry, estimator, cicn: float, weight: float) -> Callable[[np.ndarray, np.ndarray], float]:
    """Cost of a segment: length + W * integral of P_bar_F ds (trapezoid, 1 mm samples)."""

    w = metric_of(m)

    def cost(a: np.ndarray, b: np.ndarray) -> float:
        length = float(np.linalg.norm((b - a) * w))
        n = max(2, int(math.ceil(length / 0.001)) + 1)
        q = a + np.linspace(0, 1, n)[:, None] * (b - a)
        p = p_bar_f(estimator, q, nominal_icn(m, q), cicn)
        return length + weight * float(np.trapezoid(p, dx=length / (n - 1)))

    return cost
