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

A spatial robot among obstacles (`rmp.planning.task.free_third`: a Delta, whose path may have to rise over a wall
whatever its endpoints' z) gets a roadmap over several z layers instead (`z_range`): the graph planner's layered
lattice (`rmp.planning.layers.layers_for`, the architecture's graph turn_spacing in x, y, layers at most
ROUTE_Z_STEP apart from ROUTE_Z_MARGIN below the lower endpoint to as far above the higher one, inside the map's z
range), each node held to the threshold at its own z, with edges within a layer and between neighbouring ones; the
same centre weighting (its distance d taken in 3-D), the same routes, and the route's vertices keep their own z.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from types import SimpleNamespace

import numba as nb
import numpy as np
from scipy.ndimage import distance_transform_edt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from rmp.arch import Geometry, arch_of, metric_of
from rmp.collision.obstacles import Obstacles
from rmp.maps.thresholds import Threshold
from rmp.planning.field import clear_field, field_for
from rmp.planning.ga_kernel import EST_INLINE, N_SEG, SEG_LOW, SEG_ZERO, seg_eval, seg_samples
from rmp.planning.layers import _layer_edges, layers_for

ROUTE_SHARE = 0.25  # the share of the first population drawn as route seeds
ROUTE_SPACING = 0.005  # [m] the roadmap's lattice spacing
CENTRE = 0.01  # [m] edge weight factor 1 + CENTRE / d: the routes keep to the middle of corridors
ROUTE_SPACING_SPATIAL = 0.015  # [m] a spatial robot's roadmap spacing in x, y where its architecture sets no graph
# turn_spacing (`rmp.arch.Architecture.graph_defaults`; the Delta sets one, which its roadmap uses)
ROUTE_Z_STEP = 0.02  # [m] largest spacing of its z layers
ROUTE_Z_MARGIN = 0.2  # [m] its layers reach this far beyond the endpoints' z (inside the map's z range)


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
    z_range: tuple[float, float] | None = None,
) -> np.ndarray:
    """Up to k paths (k', n + 2, 3) from start to goal through random via nodes of the roadmap (module docstring);
    none (0, n + 2, 3) when the roadmap does not join start and goal. link_radius: with the GA's margin; kin, pc,
    est_mode, fo: the GA's kernel arguments (pc with the obstacles); fill_pre(a, b, out): P_bar_F at the samples of
    segments a -> b into out, for an estimator called from Python (`rmp.planning.ga._fill_pre`). z_range: a spatial
    robot's roadmap over z layers within it (module docstring), None: the plane's at one alpha."""
    empty = np.empty((0, n + 2, 3))
    if z_range is None:
        graph, s_node, g_node, cells, points = _plane_roadmap(
            m, estimator, start, goal, threshold, eps, obstacles, link_radius
        )
    else:
        graph, s_node, g_node, cells, points = _layer_roadmap(
            m, estimator, start, goal, threshold, eps, obstacles, link_radius, z_range
        )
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
        ij = cells(nodes)
        keep = [0]
        while keep[-1] < len(nodes) - 1:  # cut loops: jump to the last node beside this one
            i = keep[-1]
            near = np.nonzero(np.abs(ij[i + 1 :] - ij[i]).max(1) <= 1)[0]
            keep.append(i + 1 + (int(near[-1]) if len(near) else 0))
        pts = _thin(points(nodes[keep]), violations)
        seeds.append(_fit(pts, n, violations, metric_of(m)))
    return np.array(seeds) if seeds else empty


def _plane_roadmap(
    m: Geometry,
    estimator,
    start: np.ndarray,
    goal: np.ndarray,
    threshold: Threshold,
    eps: float,
    obstacles: Obstacles,
    link_radius: float,
) -> tuple:
    """The plane's roadmap at the task's (middle) alpha: (graph, start's node, goal's node (None: none near),
    cells(nodes) -> (K, 2) lattice indices, points(nodes) -> the route start, nodes, goal (K + 2, 3) on the linear
    alpha schedule)."""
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

    def cells(nodes: np.ndarray) -> np.ndarray:
        return np.column_stack([nodes // nx, nodes % nx])

    def points(nodes: np.ndarray) -> np.ndarray:
        ij = cells(nodes)
        xy = np.vstack([start[:2], np.column_stack([f.x[ij[:, 1]], f.y[ij[:, 0]]]), goal[:2]])
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
        a = start[2] + (goal[2] - start[2]) * s / max(s[-1], 1e-12)
        return np.column_stack([xy, a])

    return graph, _node_near(f, valid, start), _node_near(f, valid, goal), cells, points


def _layer_roadmap(
    m: Geometry,
    estimator,
    start: np.ndarray,
    goal: np.ndarray,
    threshold: Threshold,
    eps: float,
    obstacles: Obstacles,
    link_radius: float,
    z_range: tuple[float, float],
) -> tuple:
    """A spatial robot's roadmap over z layers (module docstring), as `_plane_roadmap` gives it; cells: (layer, i,
    j), points: the nodes' own poses."""
    h = float(dict(arch_of(m).graph_defaults).get("turn_spacing", ROUTE_SPACING_SPATIAL))
    gs = SimpleNamespace(
        turn_alpha_step=ROUTE_Z_STEP,
        turn_margin=ROUTE_Z_MARGIN,
        turn_spacing=h,
        turn_stencil=2,
        risk_weight=0.0,
    )
    lay = layers_for(
        m, estimator, start, goal, threshold, eps, gs, z_range, lambda f: clear_field(m, f, obstacles, link_radius)
    )
    _, ny, nx = lay.valid.shape
    per = lay.per_layer
    dz = float(np.diff(lay.alphas).min()) if len(lay.alphas) > 1 else h
    d = distance_transform_edt(lay.valid, sampling=(dz, h, h)).ravel()
    coo = lay.adj.tocoo()
    w = coo.data * (1.0 + CENTRE / np.maximum(0.5 * (d[coo.row] + d[coo.col]), h))
    graph = csr_matrix((w, (coo.row, coo.col)), shape=lay.adj.shape)

    def node_near(p: np.ndarray) -> int | None:
        k = int(np.flatnonzero(lay.alphas == p[2])[0])  # p's own layer (`layer_alphas` holds it exactly)
        return _node_near(lay.fields[k], lay.valid[k], p, k * per)

    def cells(nodes: np.ndarray) -> np.ndarray:
        return np.column_stack([nodes // per, (nodes % per) // nx, nodes % nx])

    def points(nodes: np.ndarray) -> np.ndarray:
        return np.vstack([start, np.array([lay.pose(int(k)) for k in nodes]).reshape(-1, 3), goal])

    return graph, node_near(start), node_near(goal), cells, points


def _node_near(f, valid: np.ndarray, p: np.ndarray, offset: int = 0) -> int | None:
    """The kept node of field f nearest p (x, y) within 3 lattice spacings, as its id + offset, or None."""
    ny, nx = valid.shape
    h = f.spacing
    i0, j0 = int(round((p[1] - f.y[0]) / h)), int(round((p[0] - f.x[0]) / h))
    best, where = math.inf, None
    for i in range(max(0, i0 - 3), min(ny, i0 + 4)):
        for j in range(max(0, j0 - 3), min(nx, j0 + 4)):
            r = math.hypot(f.x[j] - p[0], f.y[i] - p[1])
            if valid[i, j] and r < best and r <= 3 * h:
                best, where = r, offset + i * nx + j
    return where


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
