"""The lattice graphs of the graph planner (`rmp.planning.graph`): the 16-neighbourhood graph of one lattice at
constant alpha (`_lattice_graph`, cached per field and constraint) and, for a turning task, the layered lattice over
alpha (`Layers`, `layer_alphas`, `layers_for`), with the edges between neighbouring layers. Nodes are kept where
they meet the constraint; edges where every lattice node whose cell they cross is kept too. The search on these
graphs is `rmp.planning.graph`'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix

from rmp.arch import Geometry, metric_of, reach_radius
from rmp.errors import InvalidParameter
from rmp.maps.thresholds import Threshold
from rmp.planning.field import Field, field_for

_OFFSETS = [(1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 2), (2, -1), (1, -2)]  # undirected 16-neighbourhood

MAX_EDGE_SLOTS = 40_000_000  # lattice nodes x edges per node of a turning task's graph (~1 GB of work arrays)
_GRAPHS: dict[tuple, tuple] = {}


def _lattice_graph(
    f: Field, threshold: float, eps: float, risk_weight: float, clear: np.ndarray | None = None
) -> tuple:
    """(valid (ny, nx) bool, CSR adjacency over all lattice nodes); cached per field and constraint. clear: the
    nodes clear of the obstacles (`rmp.planning.field.clear_field`), None without obstacles."""
    key = (id(f), threshold, eps, risk_weight, None if clear is None else id(clear))
    g = _GRAPHS.get(key)
    if g is not None and g[0] is f and g[3] is clear:
        return g[1], g[2]
    ny, nx = f.icn.shape
    valid = (f.icn > threshold) & (f.p_f <= eps)
    if clear is not None:
        valid &= clear
    rows, cols, w = _layer_edges(valid, f.p_f, f.spacing, risk_weight)
    n = ny * nx
    adj = csr_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    if len(_GRAPHS) > 32:
        _GRAPHS.clear()
    _GRAPHS[key] = (f, valid, adj, clear)
    return valid, adj


def _layer_edges(valid: np.ndarray, p_f: np.ndarray, h: float, risk_weight: float, offset: int = 0) -> tuple:
    """The 16-neighbourhood edges of one lattice layer (node ids + offset): lists of rows, cols, weights."""
    ny, nx = valid.shape
    idx = np.arange(ny * nx).reshape(ny, nx) + offset
    pf = p_f.ravel()
    rows, cols, w = [], [], []
    for dx, dy in _OFFSETS:
        # the lattice nodes whose cells the edge crosses: for (2,1) the two nodes beside its middle
        need = [(0, 0), (dx, dy)]
        if abs(dx) == 2:
            need += [(1, 0), (1, dy)]
        elif abs(dy) == 2:
            need += [(0, 1), (dx, 1)]
        ys, ye = max(0, -min(o[1] for o in need)), ny - max(0, max(o[1] for o in need))
        xs, xe = max(0, -min(o[0] for o in need)), nx - max(0, max(o[0] for o in need))
        ok = np.ones((ye - ys, xe - xs), bool)
        for ox, oy in need:
            ok &= valid[ys + oy : ye + oy, xs + ox : xe + ox]
        a = idx[ys:ye, xs:xe][ok]
        b = idx[ys + dy : ye + dy, xs + dx : xe + dx][ok]
        length = h * math.hypot(dx, dy)
        wt = np.full(len(a), length)
        if risk_weight > 0:
            pa, pb = pf[a - offset], pf[b - offset]
            wt = wt + risk_weight * 0.5 * (pa + pb) * length
        rows += [a, b]
        cols += [b, a]
        w += [wt, wt]
    return rows, cols, w


@dataclass(frozen=True)
class Layers:
    """A turning task's lattice: one `Field` per alpha layer (alphas from the start's to the goal's), and the
    graph over all of them: node id = layer * (ny * nx) + i * nx + j."""

    fields: list
    alphas: np.ndarray
    valid: np.ndarray  # (n_layers, ny, nx)
    adj: csr_matrix

    @property
    def per_layer(self) -> int:
        return self.valid.shape[1] * self.valid.shape[2]

    def pose(self, k: int) -> np.ndarray:
        layer, r = divmod(k, self.per_layer)
        nx = self.valid.shape[2]
        f = self.fields[layer]
        return np.array([f.x[r % nx], f.y[r // nx], self.alphas[layer]])


def layer_alphas(
    a0: float, a1: float, step: float, margin: float = 0.0, allowed: tuple[float, float] = (-math.inf, math.inf)
) -> np.ndarray:
    """Ascending layer alphas [rad]: a0 and a1 exactly, at most `step` apart, from min - margin to max + margin
    (clipped to `allowed`)."""
    lo, hi = sorted((float(a0), float(a1)))
    ext_lo, ext_hi = max(lo - margin, allowed[0]), min(hi + margin, allowed[1])

    def piece(a: float, b: float) -> np.ndarray:
        n = max(1, int(math.ceil((b - a) / step - 1e-12))) if b > a else 0
        return np.linspace(a, b, n + 1)[:-1] if n else np.zeros(0)

    out = np.concatenate([piece(min(ext_lo, lo), lo), piece(lo, hi), piece(hi, max(ext_hi, hi)), [max(ext_hi, hi)]])
    out[np.argmin(np.abs(out - lo))], out[np.argmin(np.abs(out - hi))] = lo, hi  # exact, whatever the rounding
    return out


WIDEN_MARGINS = (0.05, 0.1, 0.2, 0.4)  # [m] a spatial robot's z layers beyond the endpoints', tried in turn


def wider_margins(a0: float, a1: float, margin: float, allowed: tuple[float, float]) -> list[float]:
    """The layer margins [m] of the graph planner's widening retry for a spatial robot among obstacles (a wall to
    rise over, a beam to pass under): those of WIDEN_MARGINS beyond `margin` (the one already searched), each kept
    only while it adds layers inside `allowed`, then the one that reaches both ends of `allowed`; a bounded list."""
    lo, hi = sorted((float(a0), float(a1)))
    full = max(lo - allowed[0], allowed[1] - hi, 0.0)
    if not math.isfinite(full):  # no range known: the largest margin of the list
        full = WIDEN_MARGINS[-1]
    out = [mg for mg in WIDEN_MARGINS if margin < mg < full]
    return out + ([full] if full > margin else [])


def layers_for(
    m: Geometry,
    estimator,
    start: np.ndarray,
    goal: np.ndarray,
    threshold: Threshold,
    eps: float,
    settings,
    allowed: tuple[float, float] = (-math.inf, math.inf),
    clear=None,
) -> Layers:
    """The layered lattice of a turning task (`rmp.planning.graph`'s module docstring, "Turning tasks"); with
    `turn_margin` the layers extend beyond the endpoints' alphas within `allowed` [rad]. settings: the planner's
    `rmp.planning.graph.GraphSettings` (its turn_* fields and risk_weight). clear(field) -> (ny, nx) bool: the nodes
    clear of the obstacles (None: no obstacles)."""
    s = settings
    alphas = layer_alphas(float(start[2]), float(goal[2]), s.turn_alpha_step, s.turn_margin, allowed)
    n_layers = len(alphas)
    side = 2 * int(math.ceil(reach_radius(m) / s.turn_spacing)) + 1
    slots = n_layers * side * side * (len(_OFFSETS) + (2 * s.turn_stencil + 1) ** 2)
    if slots > MAX_EDGE_SLOTS:
        raise InvalidParameter(
            f"the turning lattice would have {n_layers} alpha layers of {side} x {side} nodes and up "
            f"to {slots / 1e6:.0f} M edges (limit {MAX_EDGE_SLOTS / 1e6:.0f} M); raise the turning "
            "spacing or the alpha step, or lower the stencil"
        )
    fields = [field_for(m, estimator, float(a), s.turn_spacing) for a in alphas]
    ny, nx = fields[0].icn.shape
    per = ny * nx
    valid = np.stack(
        [
            (f.icn > threshold.at(float(a))) & (f.p_f <= eps) & (True if clear is None else clear(f))
            for f, a in zip(fields, alphas)
        ]
    )
    rows, cols, w = [], [], []
    for k, f in enumerate(fields):
        r, c, wt = _layer_edges(valid[k], f.p_f, f.spacing, s.risk_weight, k * per)
        rows += r
        cols += c
        w += wt
    h, R = s.turn_spacing, s.turn_stencil
    d_alpha = abs(alphas[1] - alphas[0]) * float(metric_of(m)[2])  # one layer step in the metric M [m]
    idx = np.arange(per).reshape(ny, nx)
    for k in range(n_layers - 1):
        for di in range(-R, R + 1):
            for dj in range(-R, R + 1):
                ys, ye = max(0, -di), ny - max(0, di)
                xs, xe = max(0, -dj), nx - max(0, dj)
                ok = valid[k, ys:ye, xs:xe] & valid[k + 1, ys + di : ye + di, xs + dj : xe + dj]
                # the nodes beside the edge's middle (for a 2-step), in both layers, as within a layer
                fi, fj = int(di / 2), int(dj / 2)  # toward zero: for a 1-step these are the ends themselves
                ci, cj = di - fi, dj - fj
                ok &= (
                    valid[k, ys + fi : ye + fi, xs + fj : xe + fj] & valid[k + 1, ys + ci : ye + ci, xs + cj : xe + cj]
                )
                a = idx[ys:ye, xs:xe][ok] + k * per
                b = idx[ys + di : ye + di, xs + dj : xe + dj][ok] + (k + 1) * per
                length = math.sqrt((di * h) ** 2 + (dj * h) ** 2 + d_alpha**2)
                wt = np.full(len(a), length)
                if s.risk_weight > 0:
                    pa = fields[k].p_f.ravel()[a - k * per]
                    pb = fields[k + 1].p_f.ravel()[b - (k + 1) * per]
                    wt = wt + s.risk_weight * 0.5 * (pa + pb) * length
                rows += [a, b]
                cols += [b, a]
                w += [wt, wt]
    n = n_layers * per
    adj = csr_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    return Layers(fields=fields, alphas=alphas, valid=valid, adj=adj)
