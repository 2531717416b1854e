"""The failure and conditioning maps at any platform orientation alpha, on the map's own lattice.

A `rmp.maps.failure_map.FailureMap` stores Monte Carlo maps at a few alphas (the paper's five, -30..30 deg). A motion
whose platform turns passes every alpha in between, and the app shows the map at the alpha of the endpoint
being edited or of a point scrubbed along the plan. `layer_at(fmap, m, estimator, alpha)` gives that map on
the lattice nodes `fmap.xy`:

- at one of the map's alphas (within 1e-9 rad): exactly the stored values (nominal ICN, workspace, and
  P_bar_F of eq. (6) from the map's Monte Carlo count), bit for bit;
- at any other alpha in the map's range: the estimator's values at those nodes: nominal ICN (eq. 26) from
  `rmp.arch.nominal_icn`, workspace = ICN > 0 (as `build_map` stores it), and P_bar_F =
  `rmp.reliability.estimator.p_bar_f(estimator, poses, icn, CICN)` (eq. 6).

Choice (the other reading: interpolate the stored layers linearly in alpha): the estimator. ICN is not
linear in alpha, so blending two layers 15 deg apart smears the thin high-P_F band along the CICN contour
and the holes' edges into two ghost copies; the estimator is also what the planners and the whole-path
check use between waypoints, so the map shown off the stored alphas is the one a plan is judged by. The
price is a small step at a stored alpha, where the Monte Carlo map and the estimator differ (paper map,
first-order estimator, measured: P_bar_F differs by 6e-5 on average, by up to 0.07 at the 15 to 19 nodes of
12,883 on the steep band along the CICN contour; ICN by < 1e-6). `MapLayer.source` says which one a layer is.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import Literal

import numpy as np

from rmp.arch import Geometry, nominal_icn
from rmp.errors import InvalidParameter
from rmp.maps.failure_map import FailureMap
from rmp.reliability.estimator import check_alpha, p_bar_f

ALPHA_TOL = 1e-9  # [rad] an alpha this close to a map alpha is that map alpha (as `FailureMap.alpha_index`)


@dataclass(frozen=True)
class MapLayer:
    """One map layer at orientation `alpha` [rad]: per lattice node (M,) of `fmap.xy`.

    Attributes:
        alpha: the orientation [rad] (the map's own value when `source` is "map").
        icn: nominal ICN (eq. 26), 0 outside the workspace.
        p_f: P_bar_F (eq. 6, threshold CICN).
        in_workspace: bool, every chain closes.
        triangles: (T, 3) lattice triangles whose three nodes are in the workspace.
        source: "map" (the stored Monte Carlo layer `k`) or "estimator" (the estimator named `estimator`).
        k: index into `fmap.alphas` for a stored layer, else None.
    """

    alpha: float
    icn: np.ndarray
    p_f: np.ndarray
    in_workspace: np.ndarray
    triangles: np.ndarray
    source: Literal["map", "estimator"]
    k: int | None = None
    estimator: str | None = None

    @property
    def stored(self) -> bool:
        """True for one of the map's own layers."""
        return self.source == "map"

    def display_field(self, name: str) -> tuple[np.ndarray, float, float]:
        """What a map figure shows: "failure" (P_bar_F, eq. 6) or "conditioning" (ICN), as per-node values (M,)
        and their colour range (vmin, vmax); the same as `FailureMap.display_field` for a stored layer."""
        if name == "failure":
            return self.p_f, 0.0, 1.0
        if name == "conditioning":
            return self.icn, 0.0, float(self.icn.max())
        raise InvalidParameter(f"map field must be failure or conditioning, got {name!r}")


def map_alpha_index(fmap: FailureMap, alpha: float) -> int | None:
    """Index of the map alpha within 1e-9 rad of `alpha`, or None."""
    d = np.abs(np.asarray(fmap.alphas, float) - float(alpha))
    k = int(np.argmin(d))
    return k if d[k] <= ALPHA_TOL else None


def stored_layer(fmap: FailureMap, k: int) -> MapLayer:
    """The map's own layer at alpha index k (no estimator needed)."""
    return MapLayer(
        alpha=float(fmap.alphas[k]),
        icn=fmap.icn[k],
        p_f=fmap.p_f()[k],
        in_workspace=fmap.in_workspace[k],
        triangles=fmap.inside_triangles(k),
        source="map",
        k=int(k),
    )


def layer_at(fmap: FailureMap, m: Geometry, estimator, alpha: float) -> MapLayer:
    """The map at orientation `alpha` [rad] on the map's lattice: the stored layer at a map alpha, else the
    estimator's nominal ICN and P_bar_F (eq. 6) at the nodes (see the module docstring for the choice).

    Raises InvalidParameter (one line) for an alpha outside the map's range or the estimator's.
    """
    alpha = float(alpha)
    if not math.isfinite(alpha):
        raise InvalidParameter(f"alpha must be a finite angle [rad], got {alpha}")
    fmap.check_alpha_range(alpha)
    k = map_alpha_index(fmap, alpha)
    if k is not None:
        return stored_layer(fmap, k)
    poses = np.column_stack([fmap.xy, np.full(len(fmap.xy), alpha)])
    check_alpha(estimator, poses[:1])
    icn = nominal_icn(m, poses)
    inside = icn > 0
    tri = fmap.triangles()
    return MapLayer(
        alpha=alpha,
        icn=icn,
        p_f=p_bar_f(estimator, poses, icn, fmap.cicn),
        in_workspace=inside,
        triangles=tri[inside[tri].all(axis=1)],
        source="estimator",
        estimator=estimator.name,
    )


class MapLayers:
    """`layer_at` for one map, manipulator and estimator, cached per alpha rounded to 1e-9 rad; the `size` most
    recently used layers are kept (a layer of the paper's map is ~0.4 MB). Safe to call from several threads."""

    def __init__(self, fmap: FailureMap, m: Geometry, estimator, *, size: int = 64) -> None:
        self.fmap, self.m, self.estimator, self.size = fmap, m, estimator, int(size)
        self._cache: OrderedDict[float, MapLayer] = OrderedDict()
        self._lock = threading.Lock()

    @staticmethod
    def key(alpha: float) -> float:
        """The cache key of an alpha [rad]: rounded to 1e-9 (+ 0.0: no -0.0)."""
        return round(float(alpha), 9) + 0.0

    def at(self, alpha: float) -> MapLayer:
        """The layer at `alpha` [rad] (see `layer_at`)."""
        key = self.key(alpha)
        with self._lock:
            if key in self._cache:
                self._cache.move_to_end(key)
                return self._cache[key]
        layer = layer_at(self.fmap, self.m, self.estimator, alpha)
        with self._lock:
            self._cache[key] = layer
            self._cache.move_to_end(key)
            while len(self._cache) > self.size:
                self._cache.popitem(last=False)
        return layer


@dataclass(frozen=True)
class MapReading:
    """The map's values at one point, as the map is drawn (linear on the layer's triangle holding the point).

    Attributes:
        x, y: the point [m].
        alpha: the layer's orientation [rad].
        icn: nominal ICN (eq. 26), interpolated.
        p_f: P_bar_F (eq. 6), interpolated.
        source: the layer's source ("map" or "estimator").
        n_samples: for a stored layer, the fewest Monte Carlo samples of the triangle's three nodes (what a zero
            P_bar_F is a bound of); None for an estimator layer.
    """

    x: float
    y: float
    alpha: float
    icn: float
    p_f: float
    source: str
    n_samples: int | None


def read_layer(fmap: FailureMap, layer: MapLayer, x: float, y: float) -> MapReading | None:
    """The layer's ICN and P_bar_F at (x, y) [m], linear on the lattice triangle holding the point, as the map
    texture draws them (`rmp.report.scene.map_texture`); None where the map draws nothing (outside the workspace,
    a hole).
    """
    tri = layer.triangles
    if not len(tri) or not (math.isfinite(x) and math.isfinite(y)):
        return None
    a, b, c = (fmap.xy[tri[:, i]] for i in range(3))  # (T, 2) each
    v0, v1, p = b - a, c - a, np.array([x, y], float) - a
    det = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        w1 = (p[:, 0] * v1[:, 1] - p[:, 1] * v1[:, 0]) / det
        w2 = (v0[:, 0] * p[:, 1] - v0[:, 1] * p[:, 0]) / det
    w0 = 1.0 - w1 - w2
    tol = 1e-12
    hit = np.flatnonzero((w0 >= -tol) & (w1 >= -tol) & (w2 >= -tol) & (det != 0))
    if not len(hit):
        return None
    t = int(hit[0])
    w = np.array([w0[t], w1[t], w2[t]])
    nodes = tri[t]
    n = int(fmap.n_samples[layer.k][nodes].min()) if layer.stored else None
    return MapReading(
        x=float(x),
        y=float(y),
        alpha=layer.alpha,
        icn=float(w @ layer.icn[nodes]),
        p_f=float(np.clip(w @ layer.p_f[nodes], 0.0, 1.0)),
        source=layer.source,
        n_samples=n,
    )
