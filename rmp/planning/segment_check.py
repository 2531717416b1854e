"""The exact check of one straight segment against the planning constraint, for the planners.

Constraint (the same as `rmp check-path`): at every point, P_bar_F <= EPS and the nominal ICN >
threshold. With the first-order estimator the check is compiled (`segment_violation`): samples every
`step` of M-length, the estimator's kernel inline, and golden-section refinement of every local
minimum of the ICN samples near the threshold (as `rmp.paths.check.sample_path` does), so a dip between two
samples is found. Other estimators go through `rmp.paths.check.check_path` on the segment.

The segment's first point is not checked (it is the start, or the end of the previous segment,
checked there); its last point is checked, with the ICN test skipped when it is the goal (the
task's own pose, accepted with a warning when it lies below the threshold).

With obstacles, every point (but a) must also keep a clearance > 0 (`rmp.collision.clearance.segment_collision`: the
same samples, dips of the clearance refined), the goal included.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from rmp.arch import Geometry, compiled, kernel_constants, metric_of
from rmp.collision.clearance import check_fits, packed, segment_collision
from rmp.maps.thresholds import Threshold, as_threshold, threshold_at
from rmp.reliability.constants import DEFAULT_LINK_RADIUS
from rmp.reliability.estimator import inlines_for

compiled.loaded()

_GOLD = 0.6180339887498949


@nb.njit(cache=True)
def _icn_t(a, b, t, kin, buf):  # pragma: no cover - compiled
    compiled.pose_terms(kin, a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2]), buf)
    return compiled.nominal_icn(kin, buf)


@nb.njit(cache=True)
def _golden_min(a, b, lo, hi, kin, buf):  # pragma: no cover - compiled
    c = hi - _GOLD * (hi - lo)
    d = lo + _GOLD * (hi - lo)
    fc = _icn_t(a, b, c, kin, buf)
    fd = _icn_t(a, b, d, kin, buf)
    for _ in range(40):
        if fc <= fd:
            hi, d, fd = d, c, fc
            c = hi - _GOLD * (hi - lo)
            fc = _icn_t(a, b, c, kin, buf)
        else:
            lo, c, fc = c, d, fd
            d = lo + _GOLD * (hi - lo)
            fd = _icn_t(a, b, d, kin, buf)
    return min(fc, fd)


@nb.njit(cache=True)
def segment_violation(a, b, step, thr, eps, exempt_end, m_diag, kin, fo, check_p_f):  # pragma: no cover
    """t in (0, 1] of the first point of a -> b that breaks the constraint, or -1.0 if none does.
    thr: the threshold table over alpha (`rmp.maps.thresholds.Threshold.table`)."""
    q = 0.0
    for c in range(3):
        d = (b[c] - a[c]) * m_diag[c]
        q += d * d
    n = max(1, int(math.ceil(math.sqrt(q) / step)))
    buf = compiled.new_scratch(kin)
    prev2 = np.inf
    prev = _icn_t(a, b, 0.0, kin, buf)
    th_prev2 = threshold_at(thr, a[2])
    th_prev = th_prev2
    for j in range(1, n + 1):
        t = j / n
        al = a[2] + t * (b[2] - a[2])
        compiled.pose_terms(kin, a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), al, buf)
        v = compiled.nominal_icn(kin, buf)
        threshold = threshold_at(thr, al)
        last = j == n
        if v <= threshold and not (last and exempt_end):
            return t
        if check_p_f and (v <= 0.0 or (v > 0.0 and compiled.first_order_p_f(fo, buf) > eps)):
            return t
        if j >= 2 and prev <= prev2 and prev <= v and prev < th_prev + 0.02:
            if _golden_min(a, b, (j - 2) / n, t, kin, buf) <= max(th_prev2, th_prev, threshold):
                return (j - 1) / n
        prev2 = prev
        prev = v
        th_prev2 = th_prev
        th_prev = threshold
    return -1.0


class SegmentChecker:
    """`ok(a, b, is_last)` for one robot, estimator and constraint (see module docstring)."""

    def __init__(
        self,
        m: Geometry,
        estimator,
        *,
        cicn: float,
        threshold: float | Threshold,
        eps: float,
        step: float = 0.0005,
        obstacles=None,
        link_radius: float = DEFAULT_LINK_RADIUS,
    ) -> None:
        self.m, self.estimator, self.cicn, self.eps, self.step = m, estimator, cicn, eps, step
        self.obstacles, self.link_radius = obstacles, link_radius
        check_fits(m, obstacles)
        self._ob = packed(obstacles, link_radius) if obstacles else None
        self.threshold = as_threshold(threshold)
        self._thr = self.threshold.table()
        self._kin = kernel_constants(m)
        self._m_diag = metric_of(m)
        inline = inlines_for(estimator, m)
        self._fo = estimator.kernel_args() if inline else None
        self.compiled = inline
        self.calls = 0

    def ok(self, a: np.ndarray, b: np.ndarray, is_last: bool = False) -> bool:
        """True if every point of a -> b (but a) meets the constraint."""
        self.calls += 1
        a, b = np.asarray(a, float), np.asarray(b, float)
        if not self._ok_icn(a, b, is_last):
            return False
        return self._ob is None or segment_collision(a, b, self.step, self._m_diag, self._kin, self._ob) < 0.0

    def _ok_icn(self, a: np.ndarray, b: np.ndarray, is_last: bool) -> bool:
        if self.compiled:
            return (
                segment_violation(
                    a, b, self.step, self._thr, self.eps, is_last, self._m_diag, self._kin, self._fo, self.eps < 1.0
                )
                < 0.0
            )
        from rmp.paths.check import check_path_of

        rep = check_path_of(
            self.m,
            np.array([a, b]),
            self.estimator,
            cicn=self.cicn,
            threshold=self.threshold,
            max_p_f=self.eps,
            n_samples=None,
            step=self.step,
        )
        sl = slice(1, None) if not is_last else slice(1, -1)
        inner, alphas = rep.samples.icn[sl], rep.samples.poses[sl, 2]
        return bool((inner > self.threshold.at(alphas)).all() and rep.p_f[1:].max() <= self.eps)
