"""The compiled loops that every architecture's Monte Carlo shares: over poses and drawn robots, in chunks, with
fixed-order sums; over a path's points in blocks of robots; the delta method's central differences and the
edge samples' moments of the first-order P_F.

Each loop reads a sample set sc (the architecture's NamedTuple of kernel constants) only through the compiled
interface ``compiled.n_samples(sc)`` and ``compiled.sample_icn(sc, t, j)`` (`rmp.arch.compiled`), which every
architecture overloads for its own sample-set types, inline: each loop compiles one specialisation per sample-set
type, with the architecture's kernel fused into it, and numba caches it on disk like any other function.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from rmp.arch import compiled
from rmp.arch.linalg3 import FM, fixed_order_sums

CHUNK = 4096  # ICN values computed before they are summed (fixed order: bit-identical across processes)
BLOCK = 1024  # drawn robots per thread in the path Monte Carlo


@nb.njit(parallel=True, cache=True, fastmath=FM)
def icn_matrix(terms, sc, out):  # pragma: no cover - compiled
    """out[i, j]: ICN of pose i (terms (N, ...) per-pose scratch) for drawn robot j of sc; out (N, S)."""
    n, s = out.shape
    for i in nb.prange(n):
        t = terms[i]
        for j in range(s):
            out[i, j] = compiled.sample_icn(sc, t, j)


@nb.njit(cache=True, fastmath=FM)
def icn_matrix_serial(terms, sc, out):  # pragma: no cover - compiled
    """`icn_matrix` on one thread (small work: waking threads costs more)."""
    n, s = out.shape
    for i in range(n):
        t = terms[i]
        for j in range(s):
            out[i, j] = compiled.sample_icn(sc, t, j)


@nb.njit(parallel=True, cache=True, fastmath=FM)
def icn_stats(terms, sc, cicn, shift, out):  # pragma: no cover - compiled
    """out[i] = (n_zero, n_low, n_nonzero, sum(icn - shift), sum((icn - shift)^2)) over nonzero samples.

    ICN values are computed in chunks of CHUNK, then summed in a fixed order, so results are bit-identical
    across processes (Dask workers) whatever the arrays' alignment.
    """
    n = terms.shape[0]
    s = compiled.n_samples(sc)
    for i in nb.prange(n):
        t = terms[i]
        buf = np.empty(CHUNK)
        acc = np.zeros(5)
        for a in range(0, s, CHUNK):
            m = min(CHUNK, s - a)
            for j in range(m):
                buf[j] = compiled.sample_icn(sc, t, a + j)
            fixed_order_sums(buf, m, shift[i], cicn, acc)
        out[i, 0] = acc[0]
        out[i, 1] = acc[1]
        out[i, 2] = s - acc[0]
        out[i, 3] = acc[3]
        out[i, 4] = acc[4]


@nb.njit(parallel=True, cache=True, fastmath=FM)
def path_fail(terms, sc, cicn, fail, counts):  # pragma: no cover - compiled
    """fail[j]: robot j of sc fails (ICN_e <= CICN, 0 included) at some point of terms (K, ...); counts[b, p]:
    failures at point p among the robots of block b (blocks of BLOCK robots, one thread each)."""
    s = compiled.n_samples(sc)
    n_blocks = (s + BLOCK - 1) // BLOCK
    for b in nb.prange(n_blocks):
        j0 = b * BLOCK
        n = min(BLOCK, s - j0)
        buf = np.empty(BLOCK)
        hit = np.zeros(BLOCK, np.bool_)
        for p in range(terms.shape[0]):
            t = terms[p]
            for jj in range(n):
                buf[jj] = compiled.sample_icn(sc, t, j0 + jj)
            c = 0
            for jj in range(n):
                if buf[jj] <= cicn:
                    c += 1
                    hit[jj] = True
            counts[b, p] = c
        for jj in range(n):
            fail[j0 + jj] = hit[jj]


def path_failures(terms: np.ndarray, sc, cicn: float, n_samples: int) -> tuple[np.ndarray, np.ndarray]:
    """(fail (S,) bool: robot j fails at some point, counts (K,): failing robots per point) at the K points whose
    per-pose scratch is terms, for the S robots of the sample set sc."""
    fail = np.zeros(n_samples, np.bool_)
    counts = np.zeros(((n_samples + BLOCK - 1) // BLOCK, terms.shape[0]), np.int64)
    path_fail(terms, sc, float(cicn), fail, counts)
    return fail, counts.sum(axis=0)


def screened_path_failures(
    todo: np.ndarray, terms_of, samples_of, cicn: float, n_samples: int
) -> tuple[np.ndarray, np.ndarray, int]:
    """An architecture's `path_failures` once it has screened its K points: (fail (S,), per_point (K,) failure
    fraction, number of points evaluated), evaluating only the points where `todo` (K,) holds. `terms_of(idx)` gives
    their per-pose scratch and `samples_of()` the sample set (both built only when a point is left to evaluate)."""
    idx = np.nonzero(todo)[0]
    fail = np.zeros(n_samples, np.bool_)
    per_point = np.zeros(len(todo))
    if len(idx):
        fail, counts = path_failures(terms_of(idx), samples_of(), cicn, n_samples)
        per_point[idx] = counts / n_samples
    return fail, per_point, len(idx)


@nb.njit(cache=True, inline="always", fastmath=FM)
def delta(t, sc, second):  # pragma: no cover - compiled
    """Delta-method (ICN, mean, std) of one pose from the step sets sc (nominal, then +/- sigma_q for each of the
    (S - 1) / 2 parameters q). A step that leaves the workspace gives no slope: the other side is used."""
    f0 = compiled.sample_icn(sc, t, 0)
    var = 0.0
    shift = 0.0
    nq = (compiled.n_samples(sc) - 1) // 2
    for q in range(nq):
        fp = compiled.sample_icn(sc, t, 1 + 2 * q)
        fm = compiled.sample_icn(sc, t, 2 + 2 * q)
        if fp > 0.0 and fm > 0.0:
            g = 0.5 * (fp - fm)  # slope times sigma_q
            shift += 0.5 * (fp - 2.0 * f0 + fm)  # 1/2 H_qq sigma_q^2
        elif fp > 0.0:
            g = fp - f0
        elif fm > 0.0:
            g = f0 - fm
        else:
            g = 0.0
        var += g * g
    return f0, f0 + (shift if second else 0.0), math.sqrt(var)


@nb.njit(cache=True, inline="always", fastmath=FM)
def first_order_p_f(t, p_ws, steps, edge, n_edge, second, cicn):  # pragma: no cover - compiled
    """Raw first-order P_F of one pose (`rmp.reliability.first_order`): P_WS + (1 - P_WS) P(0 < ICN_e <= CICN)
    (eq. 5) with ICN_e ~ N(mean, std) from the delta method over the step sets `steps`, or, near the workspace
    edge (P_WS in (1e-3, 0.999)), from the ICN moments of the first n_edge robots of `edge` that close."""
    f0, mean, std = delta(t, steps, second)
    if f0 <= 0.0:
        return 1.0
    if n_edge > 0 and p_ws > 1e-3 and p_ws < 0.999:
        s1 = 0.0  # one pass over the samples: sums of (ICN - f0) and its square over closed samples
        s2 = 0.0
        cnt = 0
        for j in range(n_edge):
            v = compiled.sample_icn(edge, t, j)
            if v > 0.0:
                dv = v - f0
                s1 += dv
                s2 += dv * dv
                cnt += 1
        if cnt >= 8:
            mean = f0 + s1 / cnt
            std = math.sqrt(max(s2 - s1 * s1 / cnt, 0.0) / (cnt - 1))
    sd = max(std, 1e-300)
    r2 = 1.0 / math.sqrt(2.0)
    p_icn = 0.5 * math.erfc(-(cicn - mean) / sd * r2) - 0.5 * math.erfc(mean / sd * r2)
    return p_ws + (1.0 - p_ws) * p_icn


@nb.njit(parallel=True, cache=True)
def spread(terms, steps, out):  # pragma: no cover - compiled
    """out[p] = sqrt(sum_q g_q^2), the delta-method ICN standard deviation at point p (steps: as `delta`)."""
    for p in nb.prange(terms.shape[0]):
        out[p] = delta(terms[p], steps, False)[2]
