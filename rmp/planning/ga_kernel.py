"""The GA's generation loop (Fig. 2, Algs. 2-3, eqs. 8-17) compiled with numba.

One call runs generations until a chunk boundary (for progress and cancellation), a stall, or
a generation whose new waypoints need P_bar_F from an estimator that has no compiled kernel
(then Python evaluates them, writes them into ``child_pb`` and calls again with ``resume``).
With the first-order estimator its kernel (`rmp.arch.compiled.first_order_p_f`) runs inline. The loop knows no
architecture: it calls only `rmp.arch.compiled` (pose terms, ICN, first-order P_F, hit-or-miss).

The random stream is a numpy ``Generator`` passed in, so a seed gives the same plan everywhere.

Path mode (``pc.on``, the default ``check="path"``): every segment is sampled every ``pc.step`` of
M-length, and each individual keeps per-segment sums (`SEG_*` slots) so that a mutation re-evaluates
only its two segments and a crossover its one new junction segment. Penalty counts and the means of
ICN and P_bar_F then run over the path's samples (arc-length weighted) instead of the waypoints.
Each local minimum of a segment's samples near the threshold is refined by golden-section search,
so a dip between samples is counted too. The goal is exempt from the counts (it is the task's).

Obstacles (``pc[5]``, `rmp.collision.clearance.packed`; None without obstacles): in path mode a sample whose
clearance is <= 0 counts as a failure like one below the threshold (the same penalty, eqs. 12-14), so the
population is pushed off the obstacles; the exact final check (`rmp.paths.check.check_path` with the obstacles) then
picks the best individual that is clear everywhere, dips between samples included.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from rmp.arch import compiled
from rmp.collision.clearance import collides
from rmp.maps.thresholds import threshold_at
from rmp.planning.segment_check import _golden_min, _icn_t

compiled.loaded()

# return codes of `evolve`
CHUNK_DONE, NEED_P_F, STALLED, NEED_SEG_P_F = 0, 1, 2, 3
# per-segment slots in path mode: counts below the threshold, outside the workspace, and M-length-weighted
# sums of ICN and P_bar_F, and the M-length itself
SEG_LOW, SEG_ZERO, SEG_ICN, SEG_PB, SEG_W = 0, 1, 2, 3, 4
N_SEG = 5
# estimator modes
EST_INLINE, EST_CALLBACK = 1, 2
# st (float64 state vector) slots
G, BEST_COST, BEST, LAST_IMPROVED = 0, 1, 2, 3


@nb.njit(cache=True, inline="always")
def _spread(wp, m_diag):  # pragma: no cover - compiled
    """(sum of |M dX|, sum of |M dX|^2) over the segments of one path (eq. 11's two factors)."""
    s1 = 0.0
    s2 = 0.0
    for k in range(wp.shape[0] - 1):
        q = 0.0
        for c in range(3):
            d = (wp[k + 1, c] - wp[k, c]) * m_diag[c]
            q += d * d
        s1 += math.sqrt(q)
        s2 += q
    return s1, s2


@nb.njit(cache=True)
def cost_one(wp, icn, pb, reliable, threshold, lam, nu1, nu2, m_diag):  # pragma: no cover - compiled
    """C_reliable (eqs. 12-14, threshold = Reliable CICN) or C_unreliable (eqs. 8-11, threshold = CICN)."""
    n = wp.shape[0]
    s1, s2 = _spread(wp, m_diag)
    n_low = 0
    n_zero = 0
    mean_icn = 0.0
    mean_pb = 0.0
    for k in range(n):
        if icn[k] <= 0.0:
            n_zero += 1
        elif icn[k] <= threshold:
            n_low += 1
        mean_icn += icn[k]
        mean_pb += pb[k]
    mean_icn /= n
    mean_pb /= n
    nu = nu1 ** (n_low + nu2 * n_zero)
    if reliable:
        return lam * (2.0 - mean_pb) / (nu * s1 * s2)
    return lam * mean_icn / (nu * s1 * s2)


@nb.njit(cache=True)
def costs(wp, icn, pb, reliable, threshold, lam, nu1, nu2, m_diag):  # pragma: no cover - compiled
    out = np.empty(wp.shape[0])
    for i in range(wp.shape[0]):
        out[i] = cost_one(wp[i], icn[i], pb[i], reliable, threshold, lam, nu1, nu2, m_diag)
    return out


@nb.njit(cache=True)
def cost_path(wp, seg, reliable, lam, nu1, nu2, m_diag):  # pragma: no cover - compiled
    """Eqs. (8)-(14) with the counts and means over the path's samples (seg: (n_wp + 1, N_SEG))."""
    n = wp.shape[0]
    s1, s2 = _spread(wp, m_diag)
    n_low = 0.0
    n_zero = 0.0
    w = 0.0
    si = 0.0
    sp = 0.0
    for k in range(n - 1):
        n_low += seg[k, SEG_LOW]
        n_zero += seg[k, SEG_ZERO]
        si += seg[k, SEG_ICN]
        sp += seg[k, SEG_PB]
        w += seg[k, SEG_W]
    mean_icn = si / w if w > 0.0 else 0.0
    mean_pb = sp / w if w > 0.0 else 1.0
    nu = nu1 ** (n_low + nu2 * n_zero)
    if reliable:
        return lam * (2.0 - mean_pb) / (nu * s1 * s2)
    return lam * mean_icn / (nu * s1 * s2)


@nb.njit(cache=True)
def seg_samples(a, b, step, m_diag):  # pragma: no cover - compiled
    """Number of samples n of the segment a -> b (at t = j / n, j = 1..n) and its M-length."""
    q = 0.0
    for c in range(3):
        d = (b[c] - a[c]) * m_diag[c]
        q += d * d
    length = math.sqrt(q)
    return max(1, int(math.ceil(length / step))), length


@nb.njit(cache=True)
def seg_eval(a, b, is_last, kin, pc, reliable, est_mode, fo, pre, out):  # pragma: no cover
    """Path-mode sums of the segment a -> b into out (N_SEG,); pre: P_bar_F of its samples from Python
    (EST_CALLBACK), unused otherwise. pc = (on, step, eps, m_diag, thr, ob): thr the threshold table over alpha
    (`rmp.maps.thresholds`), a single knot for a constant threshold; ob the obstacles
    (`rmp.collision.clearance.packed`, or None)."""
    step, eps, m_diag, thr, ob = pc[1], pc[2], pc[3], pc[4], pc[5]
    n, length = seg_samples(a, b, step, m_diag)
    t = compiled.new_scratch(kin)
    w = length / n
    low = 0.0
    zero = 0.0
    si = 0.0
    sp = 0.0
    v_prev2 = 0.0
    v_prev = _icn_t(a, b, 0.0, kin, t)
    th_prev2 = threshold_at(thr, a[2])
    th_prev = th_prev2
    for j in range(1, n + 1):
        tj = j / n
        al = a[2] + tj * (b[2] - a[2])
        compiled.pose_terms(kin, a[0] + tj * (b[0] - a[0]), a[1] + tj * (b[1] - a[1]), al, t)
        v = compiled.nominal_icn(kin, t)
        threshold = threshold_at(thr, al)
        counted = not (is_last and j == n)  # the goal is the task's, not the planner's
        pb = 0.0
        if reliable:
            if v <= threshold:
                pb = 1.0  # eq. (7)
            elif est_mode == EST_INLINE:
                pb = compiled.first_order_p_f(fo, t)
            else:
                pb = pre[j - 1]
        if counted:
            if v <= 0.0:
                zero += 1.0
            elif v <= threshold or (reliable and pb > eps):
                low += 1.0
            elif collides(kin, ob, a[0] + tj * (b[0] - a[0]), a[1] + tj * (b[1] - a[1]), al):
                low += 1.0
        si += w * v
        sp += w * pb
        # a local minimum at sample j - 1 (interior) that might hide a dip below the threshold (the largest
        # threshold of the bracket: the same number at constant alpha)
        if j >= 2 and v_prev <= v_prev2 and v_prev <= v and th_prev < v_prev < th_prev + 0.02:
            if _golden_min(a, b, (j - 2) / n, j / n, kin, t) <= max(th_prev2, th_prev, threshold):
                low += 1.0
        v_prev2 = v_prev
        v_prev = v
        th_prev2 = th_prev
        th_prev = threshold
    out[SEG_LOW] = low
    out[SEG_ZERO] = zero
    out[SEG_ICN] = si
    out[SEG_PB] = sp
    out[SEG_W] = length


@nb.njit(cache=True)
def all_segments(wp, kin, pc, reliable, est_mode, fo, pre, seg):  # pragma: no cover
    """seg[i, k] for every individual i and segment k of wp (P, n_wp + 2, 3); pre (P, n_wp + 1, cap)."""
    P, m, _ = wp.shape
    for i in range(P):
        for k in range(m - 1):
            seg_eval(wp[i, k], wp[i, k + 1], k == m - 2, kin, pc, reliable, est_mode, fo, pre[i, k], seg[i, k])


@nb.njit(cache=True)
def _roulette(cum, u):  # pragma: no cover - compiled
    """First index with cum[i] > u (searchsorted, side='right'), clamped."""
    for i in range(cum.shape[0]):
        if cum[i] > u:
            return i
    return cum.shape[0] - 1


@nb.njit(cache=True)
def _eval_dirty(child_wp, dirty, child_seg, kin, pc, reliable, est_mode, fo, pre):  # pragma: no cover
    m = child_wp.shape[1]
    for w in range(2):
        for k in range(m - 1):
            if dirty[w, k]:
                seg_eval(
                    child_wp[w, k],
                    child_wp[w, k + 1],
                    k == m - 2,
                    kin,
                    pc,
                    reliable,
                    est_mode,
                    fo,
                    pre[w, k],
                    child_seg[w, k],
                )
                dirty[w, k] = False


@nb.njit(cache=True)
def _breed(
    wp,
    cost,
    rng,
    ga,
    kin,
    est_mode,
    fo,
    child_wp,
    child_icn,
    child_pb,
    pending,
    icn,
    pb,
    pc,
    seg,
    child_seg,
    dirty,
    pre,
):  # pragma: no cover - compiled
    """Selection (eq. 15), crossover (Alg. 2) and mutation (Alg. 3) into the child buffers.

    Returns how many new waypoints (waypoint mode) or segments (path mode) wait for P_bar_F from
    Python (EST_CALLBACK only).
    """
    p_mut, per_waypoint, std, reliable, threshold = ga[0], ga[1], ga[2], ga[3], ga[4]
    alpha_lo, alpha_hi = ga[9], ga[10]
    path = pc[0]
    P, m, _ = wp.shape
    n = m - 2
    cum = np.cumsum(cost)
    r1 = _roulette(cum, rng.random() * cum[-1])
    r2 = r1
    tries = 0
    while r2 == r1:
        tries += 1
        if tries > 1000:  # all the wheel's mass on one individual: take any other
            r2 = (r1 + 1 + int(rng.integers(0, P - 1))) % P
        else:
            r2 = _roulette(cum, rng.random() * cum[-1])
    child_wp[0] = wp[r1]
    child_wp[1] = wp[r2]
    child_icn[0] = icn[r1]
    child_icn[1] = icn[r2]
    child_pb[0] = pb[r1]
    child_pb[1] = pb[r2]
    if path:
        child_seg[0] = seg[r1]
        child_seg[1] = seg[r2]
        dirty[:] = False
    ncr = int(rng.integers(1, n))  # crossover point in [1, n_wp - 1]
    if compiled.segment_inside(kin, wp[r1, ncr], wp[r2, ncr + 1]) and compiled.segment_inside(
        kin, wp[r2, ncr], wp[r1, ncr + 1]
    ):
        for k in range(ncr + 1, m):
            child_wp[0, k] = wp[r2, k]
            child_wp[1, k] = wp[r1, k]
            child_icn[0, k] = icn[r2, k]
            child_icn[1, k] = icn[r1, k]
            child_pb[0, k] = pb[r2, k]
            child_pb[1, k] = pb[r1, k]
        if path:
            for k in range(ncr + 1, m - 1):
                child_seg[0, k] = seg[r2, k]
                child_seg[1, k] = seg[r1, k]
            dirty[0, ncr] = True
            dirty[1, ncr] = True
    pending[:] = False
    n_pending = 0
    t = compiled.new_scratch(kin)
    cand = np.empty(3)
    for w in range(2):
        whole = rng.random() < p_mut if per_waypoint == 0.0 else False
        for k in range(1, n + 1):
            hit = rng.random() < p_mut if per_waypoint != 0.0 else whole
            if not hit:
                continue
            for _ in range(10_000):
                for c in range(3):
                    cand[c] = child_wp[w, k, c] + std[c] * rng.standard_normal()
                if cand[2] < alpha_lo or cand[2] > alpha_hi:  # the estimator's (and task's) alpha range
                    continue
                if compiled.segment_inside(kin, child_wp[w, k - 1], cand) and compiled.segment_inside(
                    kin, cand, child_wp[w, k + 1]
                ):
                    child_wp[w, k] = cand
                    compiled.pose_terms(kin, cand[0], cand[1], cand[2], t)
                    v = compiled.nominal_icn(kin, t)
                    child_icn[w, k] = v
                    if path:
                        dirty[w, k - 1] = True
                        dirty[w, k] = True
                        child_pb[w, k] = 0.0  # path mode: P_bar_F lives in the segment sums
                    elif reliable == 0.0:
                        child_pb[w, k] = 0.0  # not used by C_unreliable
                    elif v <= threshold:
                        child_pb[w, k] = 1.0  # eq. (7)
                    elif est_mode == EST_INLINE:
                        child_pb[w, k] = compiled.first_order_p_f(fo, t)
                    else:
                        pending[w, k] = True
                        n_pending += 1
                    break
    if path:
        if reliable != 0.0 and est_mode == EST_CALLBACK:
            for w in range(2):
                for k in range(m - 1):
                    if dirty[w, k]:
                        n_pending += 1
            return n_pending
        _eval_dirty(child_wp, dirty, child_seg, kin, pc, reliable != 0.0, est_mode, fo, pre)
    return n_pending


@nb.njit(cache=True)
def evolve(
    wp,
    icn,
    pb,
    cost,
    st,
    history,
    rng,
    g_end,
    stall,
    resume,
    ga,
    kin,
    est_mode,
    fo,
    child_wp,
    child_icn,
    child_pb,
    pending,
    pc,
    seg,
    child_seg,
    dirty,
    pre,
):  # pragma: no cover - compiled
    """Run generations st[G] + 1 .. g_end in place; returns CHUNK_DONE, NEED_P_F, NEED_SEG_P_F or STALLED.

    ga = (p_mut, per_waypoint, std (3,), reliable, threshold, lambda, nu1, nu2, m_diag (3,), alpha_lo, alpha_hi);
    pc = (path mode, step, eps, m_diag (3,), thr (K, 2) the threshold over alpha, ob the obstacles);
    seg (P, n_wp + 1, N_SEG) and its child buffers (path mode).
    """
    reliable, threshold, lam, nu1, nu2, m_diag = ga[3], ga[4], ga[5], ga[6], ga[7], ga[8]
    path = pc[0]
    while True:
        if not resume:
            if st[G] >= g_end:
                return CHUNK_DONE
            if (
                _breed(
                    wp,
                    cost,
                    rng,
                    ga,
                    kin,
                    est_mode,
                    fo,
                    child_wp,
                    child_icn,
                    child_pb,
                    pending,
                    icn,
                    pb,
                    pc,
                    seg,
                    child_seg,
                    dirty,
                    pre,
                )
                > 0
            ):
                return NEED_SEG_P_F if path else NEED_P_F
        elif path:
            _eval_dirty(child_wp, dirty, child_seg, kin, pc, reliable != 0.0, est_mode, fo, pre)
        resume = False
        g = int(st[G]) + 1
        # the two children replace the two worst
        w0 = 0
        for i in range(1, cost.shape[0]):
            if cost[i] < cost[w0]:
                w0 = i
        w1 = 1 if w0 == 0 else 0
        for i in range(cost.shape[0]):
            if i != w0 and cost[i] < cost[w1]:
                w1 = i
        for c, w in ((0, w0), (1, w1)):
            wp[w] = child_wp[c]
            icn[w] = child_icn[c]
            pb[w] = child_pb[c]
            if path:
                seg[w] = child_seg[c]
                cost[w] = cost_path(child_wp[c], child_seg[c], reliable != 0.0, lam, nu1, nu2, m_diag)
            else:
                cost[w] = cost_one(
                    child_wp[c], child_icn[c], child_pb[c], reliable != 0.0, threshold, lam, nu1, nu2, m_diag
                )
        b = int(np.argmax(cost))
        best = int(st[BEST])
        if cost[b] > st[BEST_COST]:
            st[BEST_COST] = cost[b]
            st[BEST] = b
            st[LAST_IMPROVED] = g
        elif best == w0 or best == w1:  # the best was replaced (only when all are equal): follow the argmax
            st[BEST] = b
        history[g - 1] = cost[int(st[BEST])]
        st[G] = g
        if g - st[LAST_IMPROVED] >= stall:
            return STALLED
