"""Route seeds of the GA's first population among obstacles: paths through random intermediate points spread over
the whole workspace, each the shortest route through its point on a coarse roadmap of clear and reliable poses.

Uniform waypoints (`rmp.planning.ga_population`) almost never make a whole path that is clear and reliable where the
only detour is narrow or far: the GA then converges on whichever corridor its first population favours, a near one
below the threshold included. The seeds put every homotopy class the roadmap holds (paths round each side of each
obstacle and each singular region) into the population, so that selection can rank them by the GA's own cost.

Roadmap: the graph planner's lattice field (`rmp.planning.field`, ROUTE_SPACING) at the task's alpha (the middle
one for a turning task), a node kept where ICN > threshold, P_bar_F <= EPS and the mechanism is clear (with the GA's
clearance margin); 16-neighbourhood edges (`rmp.planning.layers._layer_edges`), weighted by length times
1 + CENTRE / d (d: the distance to the nearest node not kept), so that routes keep to the middle of corridors. One
Dijkstra from the start's node and one from the goal's give the route through any node v: start -> v -> goal. A via
node is drawn uniformly over the nodes both reach; the route's loops are cut (a later node beside an earlier one),
its vertices thinned greedily to those the GA's own segment evaluation (`rmp.planning.ga_kernel.seg_eval`: ICN above
the threshold, clear) joins by straight segments, then fitted to n waypoints (the least violating vertex dropped,
or the longest segment split). A seed is a start, not a plan: the GA's cost and the exact final check judge it.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numba as nb
import numpy as np
from scipy.ndimage import distance_transform_edt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from rmp.arch import Geometry, metric_of
from rmp.collision.obstacles import Obstacles
from rmp.maps.thresholds import Threshold
from rmp.planning.field import clear_field, field_for
from rmp.planning.ga_kernel import EST_INLINE, N_SEG, SEG_LOW, SEG_ZERO, seg_eval, seg_samples
from rmp.planning.layers import _layer_edges

ROUTE_SHARE = 0.25  # the share of the first population drawn as route seeds
ROUTE_SPACING = 0.005  # [m] the roadmap's lattice spacing
CENTRE = 0.01  # [m] edge weight factor 1 + CENTRE / d: the routes keep to the middle of corridors


@nb.njit(cache=True)
def _violations(a, b, last, kin, pc, reliable, est_mode, fo, pre):  # pragma: no cover - compiled
    """Samples of a -> b that the GA counts as failures (below the threshold, P_bar_F > EPS, outside, or in
    collision); pre: P_bar_F of its samples for an estimator called from Python."""
    out = np.zeros(N_SEG)
    seg_eval(a, b, last, kin, pc, reliable, est_mode, fo, pre, out)
    return out[SEG_LOW] + out[SEG_ZERO]


def route_seeds(
    m: Geometry,
    estimator,
    start: np.ndarray,
    goal: np.ndarray,
    n: int,
    k: int,
    rng: np.random.Generator,
    *,
    threshold: Threshold,
    eps: float,
    obstacles: Obstacles,
    link_radius: float,
    reliable: bool,
    kin,
    pc: tuple,
    est_mode: int,
    fo,
    fill_pre: Callable[[np.ndarray, np.ndarray, np.ndarray], None],
) -> np.ndarray:
    """Up to k paths (k', n + 2, 3) from start to goal through random via nodes of the roadmap (module docstring);
    none (0, n + 2, 3) when the roadmap does not join start and goal. link_radius: with the GA's margin; kin, pc,
    est_mode, fo: the GA's kernel arguments (pc with the obstacles); fill_pre(a, b, out): P_bar_F at the samples of
    segments a -> b into out, for an estimator called from Python (`rmp.planning.ga._fill_pre`)."""
    empty = np.empty((0, n + 2, 3))
    alpha = 0.5 * (float(start[2]) + float(goal[2]))
    f = field_for(m, estimator, alpha, ROUTE_SPACING)
    thr = max(float(threshold.at(float(start[2]))), float(threshold.at(float(goal[2]))), float(threshold.at(alpha)))
    valid = (f.icn > thr) & (f.p_f <= eps) & clear_field(m, f, obstacles, link_radius)
    ny, nx = valid.shape
    h = f.spacing
    d = distance_transform_edt(valid).ravel() * h
    rows, cols, w = (np.concatenate(x) for x in _layer_edges(valid, f.p_f, h, 0.0))
    w = w * (1.0 + CENTRE / np.maximum(0.5 * (d[rows] + d[cols]), h))
    graph = csr_matrix((w, (rows, cols)), shape=(ny * nx, ny * nx))

    def node_near(p: np.ndarray) -> int | None:
        """The kept node nearest p (x, y) within 3 h, or None."""
        i0, j0 = int(round((p[1] - f.y[0]) / h)), int(round((p[0] - f.x[0]) / h))
        best, where = math.inf, None
        for i in range(max(0, i0 - 3), min(ny, i0 + 4)):
            for j in range(max(0, j0 - 3), min(nx, j0 + 4)):
                r = math.hypot(f.x[j] - p[0], f.y[i] - p[1])
                if valid[i, j] and r < best and r <= 3 * h:
                    best, where = r, i * nx + j
        return where

    s_node, g_node = node_near(start), node_near(goal)
    if s_node is None or g_node is None:
        return empty
    dist, pred = dijkstra(graph, directed=False, indices=[s_node, g_node], return_predecessors=True)
    reach = np.nonzero(np.isfinite(dist[0]) & np.isfinite(dist[1]))[0]
    if len(reach) == 0:
        return empty

    def chain(row: int, v: int) -> list[int]:
        out = [v]
        while out[-1] != (s_node, g_node)[row]:
            out.append(int(pred[row, out[-1]]))
        return out

    def violations(a: np.ndarray, b: np.ndarray, last: bool) -> float:
        pre = np.zeros((1, 1))
        if reliable and est_mode != EST_INLINE:
            pre = np.zeros((1, seg_samples(a, b, pc[1], pc[3])[0]))
            fill_pre(a[None], b[None], pre)
        return float(_violations(a, b, last, kin, pc, reliable, est_mode, fo, pre[0]))

    seeds = []
    for v in rng.choice(reach, size=min(k, len(reach)), replace=len(reach) < k):
        nodes = np.array(chain(0, int(v))[::-1] + chain(1, int(v))[1:])
        ij = np.column_stack([nodes // nx, nodes % nx])
        keep = [0]
        while keep[-1] < len(nodes) - 1:  # cut loops: jump to the last node beside this one
            i = keep[-1]
            near = np.nonzero(np.abs(ij[i + 1 :] - ij[i]).max(1) <= 1)[0]
            keep.append(i + 1 + (int(near[-1]) if len(near) else 0))
        xy = np.vstack([start[:2], np.column_stack([f.x[ij[keep, 1]], f.y[ij[keep, 0]]]), goal[:2]])
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
        a = start[2] + (goal[2] - start[2]) * s / max(s[-1], 1e-12)
        pts = _thin(np.column_stack([xy, a]), violations)
        seeds.append(_fit(pts, n, violations, metric_of(m)))
    return np.array(seeds) if seeds else empty


def _thin(pts: np.ndarray, violations) -> np.ndarray:
    """Greedy: from each kept vertex, the farthest later one (exponential, then binary search) that a segment
    without violations reaches; the next vertex when none does."""
    last = len(pts) - 1
    out = [0]
    while out[-1] < last:
        i = out[-1]

        def ok(j: int, i: int = i) -> bool:
            return violations(pts[i], pts[j], j == last) == 0

        if ok(last):
            out.append(last)
            break
        lo, step = i + 1, 1
        hi = last
        while lo + step < last:
            if not ok(lo + step):
                hi = lo + step
                break
            lo, step = lo + step, 2 * step
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (mid, hi) if ok(mid) else (lo, mid)
        out.append(lo)
    return pts[out]


def _fit(route: np.ndarray, n: int, violations, mdiag: np.ndarray) -> np.ndarray:
    """The polyline pts (start .. goal) with exactly n interior vertices: while too many, drop the one whose
    neighbours' segment has the fewest violations (the shortest such segment on ties); while too few, split the
    longest segment (M-length, metric weights mdiag) at its middle."""
    pts = list(route)
    while len(pts) - 2 > n:
        last = len(pts) - 2
        score = [
            (violations(pts[i - 1], pts[i + 1], i == last), float(np.linalg.norm((pts[i + 1] - pts[i - 1]) * mdiag)))
            for i in range(1, len(pts) - 1)
        ]
        del pts[1 + min(range(len(score)), key=score.__getitem__)]
    while len(pts) - 2 < n:
        lengths = [float(np.linalg.norm((b - a) * mdiag)) for a, b in zip(pts[:-1], pts[1:])]
        i = int(np.argmax(lengths))
        pts.insert(i + 1, 0.5 * (pts[i] + pts[i + 1]))
    return np.array(pts)
