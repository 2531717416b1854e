"""The shortest reliable motion: a graph search that is optimal up to its lattice, then any-angle.

Problem (constant alpha): minimize the path length in the metric M = diag(1, 1, 1.8/pi) (the plane's
length at constant alpha), subject to P_bar_F <= EPS and nominal ICN > threshold at every point
(the constraint of `rmp check-path`; EPS = 1 for the unreliable strategy, which then only keeps
ICN > CICN). ``risk_weight`` W > 0 minimizes length + W * integral of P_bar_F ds instead.

Method:
1. Field (cached per robot, estimator, alpha and spacing): nominal ICN and P_bar_F (eq. 6) on a
   square lattice of spacing h (default 2.5 mm) over the reach disk.
2. Graph: a node is valid when it meets the constraint; edges to the 16-neighbourhood (offsets
   (1,0), (1,1), (2,1) and their symmetric versions), kept when every lattice node whose cell the
   edge crosses is valid too. Weight: edge length (+ W * mean of the two P_bar_F * length).
   Start and goal join every valid node within 2 h by an exactly checked segment.
3. Search: Dijkstra (`scipy.sparse.csgraph.dijkstra`). Lazy validation: every edge of the found
   lattice path is checked exactly (`rmp.planning.segment_check`); failing edges are removed and the
   search repeats. The lattice path's length is reported as ``bound_length_m``: the optimum up to
   the lattice.
4. Any-angle shortcutting: from each vertex, the farthest later vertex that a straight, exactly
   checked segment reaches (binary search over the vertex index, confirmed exactly).
5. Smoothing: each interior vertex moves toward the chord of its neighbours (steps 1, 1/2, 1/4),
   kept only when both new segments pass the exact check; then shortcutting again.
6. The final path gets the same whole-path check as every plan (`rmp.paths.check.check_path`); the result
   says ``feasible`` from it.
A direct start-goal segment that passes the exact check is returned at once (it is optimal).

Turning tasks (start alpha != goal alpha): the problem is the same in (x, y, alpha) with the metric M and
each point held to the threshold at its own alpha (the Reliable CICN over alpha). The lattice has
layers at alphas evenly spaced from the start's to the goal's (at most `turn_alpha_step` apart, 2 deg by
default), each a square lattice of spacing `turn_spacing` (7.5 mm) with its own field; edges join the
16-neighbourhood within a layer and, between neighbouring layers, every (i + di, j + dj) with
|di|, |dj| <= `turn_stencil` (2), weighted by their M-length. Start and goal join their own layers. The
search, lazy validation, shortcutting and smoothing are those above, in (x, y, alpha). Choices: by default the
layers span only the alphas between the endpoints (a motion that turns beyond them and back is longer in M);
`turn_margin` extends them beyond both ends, inside the range where the Reliable CICN and the estimator are
known (on 40 benchmark tasks margins of 10, 30 and 60 deg solved no task more). A spatial robot among obstacles
(`rmp.planning.task.free_third`: a Delta's z) may have to rise over a wall or pass under a beam whatever its
endpoints' z, equal ones included: when the search within them finds no path, it is repeated on z layers widened
beyond both ends (`rmp.planning.layers.wider_margins`: 5, 10, 20, 40 cm, then the whole map's z range). The
lattice is coarser than at constant alpha to keep the graph within a few million edges on a laptop; the reported
bound is the optimum on that lattice.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from rmp.arch import Geometry, arch_of, metric_of, nominal_icn
from rmp.arch.poses import M_DIAG, fmt_pose
from rmp.collision.clearance import refuse_colliding_endpoints
from rmp.collision.obstacles import Obstacles
from rmp.errors import InvalidParameter, InvalidTask
from rmp.maps.thresholds import Threshold, span_text
from rmp.paths.check import check_path_of
from rmp.paths.sample import segment_lengths
from rmp.planning.field import Field, clear_field, field_for
from rmp.planning.ga import validate_task
from rmp.planning.layers import Layers, _lattice_graph, layers_for, wider_margins
from rmp.planning.refine import distance_m as _dist
from rmp.planning.refine import risk_cost as _risk_cost
from rmp.planning.refine import shortcut, smooth
from rmp.planning.result import PlanResult, Progress
from rmp.planning.segment_check import SegmentChecker
from rmp.planning.task import Strategy, check_max_p_f, free_third, task_thresholds, turning
from rmp.planning.timing.objective import lattice_poses, layers_poses
from rmp.reliability.constants import DEFAULT_LINK_RADIUS, PAPER_CICN
from rmp.reliability.estimator import p_bar_f

if TYPE_CHECKING:
    from rmp.planning.timing.objective import TimeCost


@dataclass(frozen=True)
class GraphSettings:
    """Settings of the graph planner."""

    spacing: float = 0.0025  # lattice spacing h [m]
    risk_weight: float = 0.0  # W: minimize length + W * integral of P_bar_F ds [m]
    check_step: float = 0.0005  # [m] sample step of the exact segment check
    smoothing_rounds: int = 4
    check: str = "path"  # the graph planner always checks the whole path
    turn_spacing: float = 0.0075  # [m] lattice spacing in x, y for a turning task
    turn_alpha_step: float = math.radians(2.0)  # [rad] largest spacing of the alpha layers ([m]: a Delta's z layers)
    turn_stencil: int = 2  # edges between neighbouring alpha layers reach (i + di, j + dj), |di|, |dj| <= this
    turn_margin: float = 0.0  # [rad] ([m] for z) layers also this far beyond the endpoints' (inside the allowed range)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.spacing) and 0.0005 <= self.spacing <= 0.02):
            raise InvalidParameter(f"lattice spacing must lie in [0.0005, 0.02] m, got {self.spacing}")
        if not (math.isfinite(self.risk_weight) and self.risk_weight >= 0):
            raise InvalidParameter(f"risk weight must be >= 0, got {self.risk_weight}")
        if not (math.isfinite(self.check_step) and 1e-5 <= self.check_step <= self.spacing):
            raise InvalidParameter(f"check step must lie in [1e-5, spacing] m, got {self.check_step}")
        if self.smoothing_rounds < 0:
            raise InvalidParameter(f"smoothing rounds must be >= 0, got {self.smoothing_rounds}")
        if not (math.isfinite(self.turn_spacing) and 0.0025 <= self.turn_spacing <= 0.02):
            raise InvalidParameter(f"turning lattice spacing must lie in [0.0025, 0.02] m, got {self.turn_spacing}")
        if not (math.isfinite(self.turn_alpha_step) and math.radians(0.25) <= self.turn_alpha_step <= math.radians(10)):
            raise InvalidParameter(  # the third coordinate's unit: rad (alpha) or m (a Delta's z)
                f"layer step of the third pose coordinate must lie in [{math.radians(0.25):.4g}, "
                f"{math.radians(10):.4g}] (rad for alpha, [0.25, 10] deg; m for z), got {self.turn_alpha_step:.4g}"
            )
        if not (math.isfinite(self.turn_margin) and 0.0 <= self.turn_margin <= math.pi / 2):
            raise InvalidParameter(
                f"layer margin of the third pose coordinate must lie in [0, {math.pi / 2:.4g}] (rad for alpha, "
                f"[0, 90] deg; m for z), got {self.turn_margin:.4g}"
            )
        if not (isinstance(self.turn_stencil, int) and 1 <= self.turn_stencil <= 4):
            raise InvalidParameter(f"turning stencil must be an integer in [1, 4], got {self.turn_stencil!r}")


_W = np.asarray(M_DIAG, float)  # the planar robots' metric (eq. 11): the default of the functions below


def solve_layers(
    lay: Layers,
    start: np.ndarray,
    goal: np.ndarray,
    ok: Callable[[np.ndarray, np.ndarray, bool], bool],
    settings: GraphSettings,
    report: Callable[[np.ndarray], None] = lambda pts: None,
    cancel: threading.Event | None = None,
    seg_cost: Callable[[np.ndarray, np.ndarray], float] | None = None,
    w: np.ndarray = _W,
) -> tuple[np.ndarray, np.ndarray] | None:
    """Steps 3-5 on a turning task's layers: (final path, lattice path), or None when not connected; w: the pose
    metric's weights (`rmp.arch.metric_of`)."""
    radius = 2.01 * settings.turn_spacing
    ks, kg = int(np.flatnonzero(lay.alphas == start[2])[0]), int(np.flatnonzero(lay.alphas == goal[2])[0])
    near_s = _near(lay.fields[ks], lay.valid[ks], start, radius, ks * lay.per_layer)
    near_g = _near(lay.fields[kg], lay.valid[kg], goal, radius, kg * lay.per_layer)
    lattice = _search(lay.adj, lay.adj.shape[0], lay.pose, near_s, near_g, start, goal, ok, cancel, 500, w)
    if lattice is None:
        return None
    return _refine(lattice, ok, settings, report, cancel, seg_cost, w), lattice


def _path_length(pts: np.ndarray, w: np.ndarray = _W) -> float:
    """Length in the metric M of weights w: the plane's length at constant alpha."""
    return float(segment_lengths(pts, w).sum())


def shortest_lattice_path(
    f: Field,
    valid: np.ndarray,
    adj: csr_matrix,
    start: np.ndarray,
    goal: np.ndarray,
    ok: Callable[[np.ndarray, np.ndarray, bool], bool],
    *,
    connect_radius: float,
    cancel: threading.Event | None = None,
    max_repairs: int = 500,
    w: np.ndarray = _W,
) -> np.ndarray | None:
    """Dijkstra from start to goal (both (3,)) over the lattice with exactly checked start/goal links and
    lazily validated lattice edges; the path as poses (K, 3), or None if they are not connected."""
    ny, nx = valid.shape
    alpha = start[2]

    def pose(k: int) -> np.ndarray:
        return np.array([f.x[k % nx], f.y[k // nx], alpha])

    near_s = _near(f, valid, start, connect_radius)
    near_g = _near(f, valid, goal, connect_radius)
    return _search(adj, ny * nx, pose, near_s, near_g, start, goal, ok, cancel, max_repairs, w)


def _near(f: Field, valid: np.ndarray, p: np.ndarray, radius: float, offset: int = 0) -> list[int]:
    """Valid nodes of one lattice layer within `radius` of p in (x, y), as node ids + offset."""
    ny, nx = valid.shape
    h = f.spacing
    i0, j0 = int(round((p[1] - f.y[0]) / h)), int(round((p[0] - f.x[0]) / h))
    r = int(math.ceil(radius / h))
    out = []
    for i in range(max(0, i0 - r), min(ny, i0 + r + 1)):
        for j in range(max(0, j0 - r), min(nx, j0 + r + 1)):
            if valid[i, j] and math.hypot(f.x[j] - p[0], f.y[i] - p[1]) <= radius:
                out.append(offset + i * nx + j)
    return out


def _search(
    adj: csr_matrix,
    n: int,
    pose: Callable[[int], np.ndarray],
    near_s: list[int],
    near_g: list[int],
    start: np.ndarray,
    goal: np.ndarray,
    ok: Callable[[np.ndarray, np.ndarray, bool], bool],
    cancel: threading.Event | None,
    max_repairs: int,
    w: np.ndarray = _W,
) -> np.ndarray | None:
    """Dijkstra over n lattice nodes (`pose(k)` gives node k's pose) plus start and goal, joined to the nodes
    near_s / near_g by exactly checked links; lattice edges of each found path are checked exactly and the
    failing ones removed until a path passes (lazy validation)."""
    s_links = [(k, _dist(start, pose(k), w)) for k in near_s if ok(start, pose(k), False)]
    g_links = [(k, _dist(goal, pose(k), w)) for k in near_g if ok(pose(k), goal, True)]
    if not s_links or not g_links:
        return None
    s, g = n, n + 1
    extra_r = [s] * len(s_links) + [k for k, _ in g_links]
    extra_c = [k for k, _ in s_links] + [g] * len(g_links)
    extra_w = [d for _, d in s_links] + [d for _, d in g_links]
    coo = adj.tocoo()
    checked: set[tuple[int, int]] = set()  # lattice edges already found valid: never checked twice
    for _ in range(max_repairs):
        if cancel is not None and cancel.is_set():
            return None
        r = np.concatenate([coo.row, extra_r])
        c = np.concatenate([coo.col, extra_c])
        w = np.concatenate([coo.data, extra_w])
        graph = csr_matrix((w, (r, c)), shape=(n + 2, n + 2))
        dist, pred = dijkstra(graph, directed=True, indices=s, return_predecessors=True)
        if not np.isfinite(dist[g]):
            return None
        nodes = [g]
        while nodes[-1] != s:
            nodes.append(int(pred[nodes[-1]]))
        nodes = nodes[::-1]
        pts = np.array([start] + [pose(k) for k in nodes[1:-1]] + [goal])
        bad = []
        for i in range(1, len(nodes) - 2):
            edge = (min(nodes[i], nodes[i + 1]), max(nodes[i], nodes[i + 1]))
            if edge in checked:
                continue
            if ok(pts[i], pts[i + 1], False):
                checked.add(edge)
            else:
                bad.append(edge)
        if not bad:
            return pts
        # drop the failing edges in both directions (keys row * n + col), vectorized
        a, b = np.array(bad).T
        drop = np.concatenate([a * n + b, b * n + a])
        keep = ~np.isin(coo.row.astype(np.int64) * n + coo.col, drop)
        coo = csr_matrix((coo.data[keep], (coo.row[keep], coo.col[keep])), shape=(n, n)).tocoo()
    raise InvalidTask(
        f"the lattice search gave up after {max_repairs} repairs (lattice edges that failed the exact "
        "check); try a finer lattice spacing"
    )


def solve_on_field(
    f: Field,
    valid: np.ndarray,
    adj: csr_matrix,
    start: np.ndarray,
    goal: np.ndarray,
    ok: Callable[[np.ndarray, np.ndarray, bool], bool],
    settings: GraphSettings,
    report: Callable[[np.ndarray], None] = lambda pts: None,
    cancel: threading.Event | None = None,
    seg_cost: Callable[[np.ndarray, np.ndarray], float] | None = None,
    w: np.ndarray = _W,
) -> tuple[np.ndarray, np.ndarray] | None:
    """Steps 3-5 of the module docstring on any field and segment check: (final path, lattice path), or None
    when start and goal are not connected; w: the pose metric's weights (`rmp.arch.metric_of`)."""
    lattice = shortest_lattice_path(
        f, valid, adj, start, goal, ok, connect_radius=2.01 * settings.spacing, cancel=cancel, w=w
    )
    if lattice is None:
        return None
    return _refine(lattice, ok, settings, report, cancel, seg_cost, w), lattice


def _refine(
    lattice: np.ndarray,
    ok: Callable[[np.ndarray, np.ndarray, bool], bool],
    settings: GraphSettings,
    report: Callable[[np.ndarray], None],
    cancel: threading.Event | None,
    seg_cost: Callable[[np.ndarray, np.ndarray], float] | None,
    w: np.ndarray = _W,
) -> np.ndarray:
    """Steps 4-5: shortcutting, then smoothing (in the metric of weights w) and shortcutting again."""
    report(lattice)
    pts = shortcut(lattice, ok, seg_cost)
    report(pts)
    if (
        settings.risk_weight == 0
        and settings.smoothing_rounds > 0
        and len(pts) > 2
        and not (cancel is not None and cancel.is_set())
    ):
        pts = shortcut(smooth(pts, ok, settings.smoothing_rounds, w), ok)
        report(pts)
    return pts


def _value(v: float, coord) -> str:
    """A layer's value for messages: "-30 deg" (alpha), "-0.7 m" (a Delta's z)."""
    return f"{math.degrees(v):.4g} deg" if coord.angle else f"{v:.4g} m"


def plan_graph(
    m: Geometry,
    estimator,
    start,
    goal,
    *,
    strategy: Strategy = "reliable",
    cicn: float = PAPER_CICN,
    reliable_cicn: float | Threshold,
    max_p_f: float = 0.001,
    settings: GraphSettings = GraphSettings(),
    on_progress: Callable[[Progress], None] | None = None,
    cancel: threading.Event | None = None,
    seed: int = 0,
    obstacles: Obstacles | None = None,
    link_radius: float = DEFAULT_LINK_RADIUS,
    edge_cost: TimeCost | None = None,
) -> PlanResult:
    """The shortest motion from start to goal that meets the constraint (see module docstring).

    Deterministic (`seed` is recorded only). `on_progress` is called after each stage; `cancel` stops
    between stages (InvalidTask "cancelled"). With `obstacles` (`rmp.collision.obstacles`) every point also keeps a
    clearance > 0 (`rmp.collision.clearance`, capsules of `link_radius` [m]): lattice nodes are kept only when clear
    (`rmp.planning.field.clear_field`), and every segment's exact check and the final path check include it.
    With `edge_cost` (``--objective time``, `rmp.planning.timing.objective.TimeCost`) lattice edges weigh their
    durations at the joint speed limits and shortcuts are kept only where they take no longer.
    """
    t0 = time.perf_counter()
    s = settings
    check_max_p_f(max_p_f)
    start, goal, warnings = validate_task(m, estimator, start, goal, strategy, cicn, reliable_cicn)
    refuse_colliding_endpoints(m, start, goal, obstacles, link_radius)
    obstacles = obstacles or None
    turns, free = turning(start, goal), free_third(m, obstacles)
    rc_curve, thr, label = task_thresholds(m, start, goal, strategy, cicn, reliable_cicn, curve=free)
    threshold = float(thr.at(float(start[2])))  # constant-alpha tasks: the threshold
    eps = float(max_p_f) if strategy == "reliable" else 1.0
    ends = np.array([start, goal])
    p_ends = p_bar_f(estimator, ends, nominal_icn(m, ends), cicn)
    for name, p, pe in (("start", start, p_ends[0]), ("goal", goal, p_ends[1])):
        if pe > eps:
            raise InvalidTask(
                f"{name} {fmt_pose(p, arch_of(m).pose_coordinates)} has P_F {pe:.3g} > EPS {eps:g}: no motion from "
                "it meets the chance constraint (raise --max-p-f or move the endpoint)"
            )
    w, third = metric_of(m), arch_of(m).third
    checker = SegmentChecker(
        m, estimator, cicn=cicn, threshold=thr, eps=eps, step=s.check_step, obstacles=obstacles, link_radius=link_radius
    )
    clear = None if obstacles is None else (lambda f: clear_field(m, f, obstacles, link_radius))
    ok = checker.ok
    stage = [0]

    def report(pts: np.ndarray) -> None:
        stage[0] += 1
        if on_progress is not None:
            on_progress(Progress(stage[0], -_path_length(pts, w), pts.copy(), float("nan"), float("nan")))

    def cancelled() -> bool:
        return cancel is not None and cancel.is_set()

    bound = None
    if ok(start, goal, True):
        pts = np.array([start, goal])
        bound = _path_length(pts, w)
    else:
        seg_cost = _risk_cost(m, estimator, cicn, s.risk_weight) if s.risk_weight > 0 else None
        seg_cost = seg_cost if edge_cost is None else edge_cost.segment
        lo, hi = getattr(estimator, "alpha_range", (-math.inf, math.inf))
        if len(rc_curve.alphas) > 1:  # the Reliable CICN is known over the map's alphas only
            lo, hi = max(lo, rc_curve.alphas[0]), min(hi, rc_curve.alphas[-1])

        def on_layers(gs: GraphSettings) -> tuple[tuple[np.ndarray, np.ndarray] | None, str]:
            """Steps 2-5 on the layers of settings gs: (what `solve_layers` gives, where it searched)."""
            lay = layers_for(m, estimator, start, goal, thr, eps, gs, (lo, hi), clear)
            if edge_cost is not None:
                lay = replace(lay, adj=edge_cost.reweigh(lay.adj, layers_poses(lay.fields, lay.alphas)))
            if cancelled():
                raise InvalidTask("planning cancelled")
            return solve_layers(lay, start, goal, ok, gs, report, cancel, seg_cost, w), (
                f"graph search on a {1000 * gs.turn_spacing:g} mm lattice in {len(lay.alphas)} {third.name} layers "
                f"from {_value(lay.alphas[0], third)} to {_value(lay.alphas[-1], third)}"
            )

        if turns:
            found, where = on_layers(s)
        else:
            f = field_for(m, estimator, start[2], s.spacing)
            valid, adj = _lattice_graph(f, threshold, eps, s.risk_weight, None if clear is None else clear(f))
            if edge_cost is not None:
                adj = edge_cost.reweigh(adj, lattice_poses(f.x, f.y, float(start[2])))
            if cancelled():
                raise InvalidTask("planning cancelled")
            found = solve_on_field(f, valid, adj, start, goal, ok, s, report, cancel, seg_cost, w)
            where = f"graph search on a {1000 * s.spacing:g} mm lattice"
        # a wall to rise over (a beam to pass under): z layers beyond the endpoints', widened while none joins them
        for margin in wider_margins(start[2], goal[2], s.turn_margin if turns else 0.0, (lo, hi)) if free else ():
            if found is not None or cancelled():
                break
            try:
                found, where = on_layers(replace(s, turn_margin=min(margin, math.pi / 2)))
            except InvalidParameter:  # too many layers for the edge limit: the widest that fit were searched
                break
        if cancelled():
            raise InvalidTask("planning cancelled")
        if found is None:
            lo, hi = thr.span(float(start[2]), float(goal[2]))
            level = span_text(lo, hi, f" (over {third.name})")
            kept = f" and clear of the {obstacles.count_text()}" if obstacles else ""
            raise InvalidTask(
                f"start and goal are not connected by any motion that keeps ICN > {label} "
                f"{level} and P_F <= {eps:g}{kept} everywhere ({where})"
            )
        pts, lattice = found
        bound = _path_length(lattice, w)
        candidates = [pts, lattice]
    judged: dict[str, Any] = dict(obstacles=obstacles, link_radius=link_radius)
    rep = check_path_of(
        m, pts, estimator, cicn=cicn, threshold=thr, threshold_name=label, max_p_f=eps, n_samples=None, **judged
    )
    if not rep.feasible and bound is not None and len(pts) > 2:  # should not happen: fall back, and say so below
        for alt in candidates[1:]:
            r2 = check_path_of(
                m, alt, estimator, cicn=cicn, threshold=thr, threshold_name=label, max_p_f=eps, n_samples=None, **judged
            )
            if r2.feasible:
                pts, rep = alt, r2
                break
    icn = nominal_icn(m, pts)
    length = _path_length(pts, w)
    res = PlanResult(
        strategy=strategy,
        seed=int(seed),
        waypoints=pts,
        icn=icn,
        p_f=p_bar_f(estimator, pts, icn, cicn),
        p_f_reliable=p_bar_f(estimator, pts, icn, rc_curve.at(pts[:, 2])),
        cost=length,
        generations=0,
        stopped_by="done",
        history=np.zeros(0),
        cicn=cicn,
        reliable_cicns=rc_curve,
        estimator=estimator.name,
        elapsed_s=time.perf_counter() - t0,
        settings=s,
        icn_threshold=thr,
        max_p_f=eps,
        path=rep,
        warnings=warnings,
        planner="graph",
        bound_length_m=bound,
        obstacles=obstacles,
        link_radius=link_radius if obstacles else None,
        metric=arch_of(m).metric,
    )
    report(pts)
    return res
