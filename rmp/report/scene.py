"""What the app draws, as plain arrays and trimesh meshes (no GUI code here).

- `mechanism`: joints and links of the 3RRR at a pose (from the inverse kinematics).
- `map_mesh`: a failure or conditioning map as a trimesh mesh (lattice nodes as vertices,
  lattice triangles fully inside the workspace as faces, colormapped vertex colors), flat or as
  a height field. A map is given by its alpha index k (a stored layer) or by a `rmp.maps.layer.MapLayer`
  (the map at any alpha).
- `map_texture`: the same mesh rasterized to an RGBA image at a fixed pixel size, by linear
  interpolation of the values on the mesh triangles, then colormapped. Renderers that light and
  tone-map meshes (viser's glTF path does both) change the colors; a texture shown unlit keeps
  exactly the colormap's colors, so the legend (`colorbar_image`) matches what the user sees.
- `metric_grid`, `default_view`, `orbit_position`: the app's labelled millimetre grid and its top-down,
  near-orthographic start view (viser has no orthographic camera).
- `plane_slider_offset`, `square_outline`: where viser's transform control draws its xy plane square, so
  the app can centre it on an endpoint and outline it.
- `platform_outlines`: the platform's edges at every waypoint of a path, so a turning motion shows.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, cast

import numpy as np
import trimesh

from rmp.arch import Geometry, arch_of
from rmp.errors import InvalidParameter
from rmp.maps.failure_map import FailureMap
from rmp.maps.layer import MapLayer, stored_layer
from rmp.report.mapstyle import cmap_for

if TYPE_CHECKING:
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # the canvas once matplotlib.use("Agg")

FIELDS = {"failure": "P_bar_F (eq. 6)", "conditioning": "ICN"}
_TEX = {"failure": r"$\bar{P}_F$ (eq. 6)", "conditioning": "ICN (eq. 26)"}
CMAP = "viridis"


def mechanism(m: Geometry, pose):
    """The mechanism at one pose (x, y, alpha): `joints()` (K, 2), `link_segments()` (L, 2, 2) [m], `ok`."""
    return arch_of(m).mechanism(m, pose)


def base_triangle(m: Geometry) -> np.ndarray:
    """(E, 2, 2) edges of the fixed base (for the 3RRR the triangle A_1 A_2 A_3)."""
    return arch_of(m).base_edges(m)


def colormap(values: np.ndarray, vmin: float, vmax: float, name: str = CMAP) -> np.ndarray:
    """RGB uint8 (N, 3) of values through a matplotlib colormap over [vmin, vmax]."""
    import matplotlib

    t = np.clip((np.asarray(values, float) - vmin) / max(vmax - vmin, 1e-300), 0.0, 1.0)
    lut = (matplotlib.colormaps[name](np.linspace(0, 1, 256))[:, :3] * 255).round().astype(np.uint8)
    return lut[np.round(t * 255).astype(int)]


def platform_outlines(m: Geometry, poses) -> np.ndarray:
    """(N * k, 2, 2) edges of the platform polygon (for the 3RRR the triangle C_1 C_2 C_3) at each pose (N, 3) [m]."""
    poly = arch_of(m).platform_outline(m, np.asarray(poses, float).reshape(-1, 3))  # (N, k, 2)
    return np.stack([poly, np.roll(poly, -1, axis=1)], axis=2).reshape(-1, 2, 2)


def _layer(fmap: FailureMap, k: int | MapLayer) -> MapLayer:
    return k if isinstance(k, MapLayer) else stored_layer(fmap, k)


def _mesh_topology(layer: MapLayer) -> tuple[np.ndarray, np.ndarray]:
    """(nodes used (U,), faces (T, 3) indexing into them) of the map mesh of a layer."""
    tri = layer.triangles
    used, faces = np.unique(tri, return_inverse=True)
    return used, faces.reshape(tri.shape)


def map_mesh(fmap: FailureMap, k: int | MapLayer, field: str, *, height: float = 0.0) -> trimesh.Trimesh:
    """The map at alpha index k (or the layer k) as a mesh: vertices (x, y, height * value / vmax) [m], vertex
    colours from the colormap.

    Holes and the outside have no faces. height = 0 gives a flat map; > 0 a height field.
    """
    layer = _layer(fmap, k)
    values, vmin, vmax = layer.display_field(field)
    used, faces = _mesh_topology(layer)
    z = height * values[used] / max(vmax, 1e-300)
    verts = np.column_stack([fmap.xy[used], z])
    rgba = np.column_stack([colormap(values[used], vmin, vmax, cmap_for(field)), np.full(len(used), 255, np.uint8)])
    return trimesh.Trimesh(verts, faces, vertex_colors=rgba, process=False)


@dataclass(frozen=True)
class MapImage:
    """An RGBA raster of a map: rgba (H, W, 4) uint8, row 0 at the top (y = extent[3])."""

    rgba: np.ndarray
    extent: tuple[float, float, float, float]  # xmin, xmax, ymin, ymax [m]
    values: np.ndarray  # (H, W) interpolated field values, NaN where nothing is drawn
    vmin: float
    vmax: float

    @property
    def size_m(self) -> tuple[float, float]:
        return self.extent[1] - self.extent[0], self.extent[3] - self.extent[2]

    @property
    def center(self) -> tuple[float, float]:
        return 0.5 * (self.extent[0] + self.extent[1]), 0.5 * (self.extent[2] + self.extent[3])

    def with_opacity(self, opacity: float) -> np.ndarray:
        out = self.rgba.copy()
        out[..., 3] = (out[..., 3].astype(float) * float(np.clip(opacity, 0.0, 1.0))).round().astype(np.uint8)
        return out


def map_texture(fmap: FailureMap, k: int | MapLayer, field: str, *, pixel: float = 0.001) -> MapImage:
    """Rasterize `map_mesh` (flat) of alpha index k (or the layer k) at `pixel` metres: linear interpolation on
    its triangles, colormapped."""
    from matplotlib.tri import LinearTriInterpolator, Triangulation

    layer = _layer(fmap, k)
    values, vmin, vmax = layer.display_field(field)
    used, faces = _mesh_topology(layer)  # the flat map_mesh's vertices and faces
    xy = fmap.xy[used]
    node = values[used]
    lo, hi = xy.min(0) - pixel, xy.max(0) + pixel
    nx, ny = int(np.ceil((hi[0] - lo[0]) / pixel)), int(np.ceil((hi[1] - lo[1]) / pixel))
    xs = lo[0] + (np.arange(nx) + 0.5) * pixel
    ys = lo[1] + (np.arange(ny) + 0.5) * pixel
    gx, gy = np.meshgrid(xs, ys[::-1])  # row 0 at the top
    interp = LinearTriInterpolator(Triangulation(xy[:, 0], xy[:, 1], faces), node)
    v = np.ma.filled(interp(gx, gy), np.nan)
    rgba = np.zeros((ny, nx, 4), np.uint8)
    inside = np.isfinite(v)
    rgba[inside, :3] = colormap(v[inside], vmin, vmax, cmap_for(field))
    rgba[inside, 3] = 255
    return MapImage(
        rgba, (float(lo[0]), float(lo[0] + nx * pixel), float(lo[1]), float(lo[1] + ny * pixel)), v, vmin, vmax
    )


@lru_cache(maxsize=8)
def colorbar_image(field: str, vmin: float, vmax: float, width: int = 300, height: int = 80) -> np.ndarray:
    """A horizontal colorbar with ticks and label, RGB uint8 (height, width, 3), drawn with matplotlib."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    fig = plt.figure(figsize=(width / 100, height / 100), dpi=100)
    ax = fig.add_axes((0.04, 0.6, 0.92, 0.32))
    fig.colorbar(matplotlib.cm.ScalarMappable(Normalize(vmin, vmax), cmap_for(field)), cax=ax, orientation="horizontal")
    ax.tick_params(labelsize=7)
    ax.set_xlabel(_TEX[field], fontsize=8, labelpad=1)
    fig.canvas.draw()
    img = np.asarray(cast("FigureCanvasAgg", fig.canvas).buffer_rgba())[..., :3].copy()
    plt.close(fig)
    return img


def look_at_wxyz(position, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Camera orientation (w, x, y, z) in viser's convention (OpenCV: x right, y down, z forward)
    for a camera at `position` looking at `target`; `up` is the world direction that appears up."""
    from scipy.spatial.transform import Rotation

    f = np.asarray(target, float) - np.asarray(position, float)
    f /= np.linalg.norm(f)
    r = np.cross(f, np.asarray(up, float))
    if np.linalg.norm(r) < 1e-9:
        raise InvalidParameter(f"camera up {tuple(up)} is parallel to the view direction")
    r /= np.linalg.norm(r)
    d = np.cross(f, r)
    x, y, z, w = Rotation.from_matrix(np.column_stack([r, d, f])).as_quat()
    return np.array([w, x, y, z])


def project(points, position, wxyz, fov: float, width: int, height: int) -> np.ndarray:
    """Pixel coordinates (N, 2) (column, row) of world points (N, 3) in a render of that camera
    (vertical field of view `fov` [rad])."""
    from scipy.spatial.transform import Rotation

    w, x, y, z = wxyz
    R = Rotation.from_quat([x, y, z, w]).as_matrix()
    cam = (np.asarray(points, float) - np.asarray(position, float)) @ R  # camera-frame coordinates
    f = 0.5 * height / np.tan(0.5 * fov)
    return np.column_stack([0.5 * width + f * cam[:, 0] / cam[:, 2], 0.5 * height + f * cam[:, 1] / cam[:, 2]])


@dataclass(frozen=True)
class View:
    """A camera: position [m], target [m], up, vertical field of view [rad]."""

    position: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov: float = 0.72

    @property
    def wxyz(self) -> np.ndarray:
        return look_at_wxyz(self.position, self.target, self.up)


TOP_VIEW = View(position=(-0.01, 0.03, 1.0), target=(-0.01, 0.03, 0.0))  # the whole workspace, +y up


def framing_view(points_xy: np.ndarray, aspect: float, *, fov: float = 0.72, margin: float = 0.02) -> View:
    """A top-down view (+y up) that shows every point (K, 2) [m] with `margin` [m] to spare, for an image of
    width / height = aspect."""
    lo, hi = points_xy.min(axis=0) - margin, points_xy.max(axis=0) + margin
    cx, cy = (lo + hi) / 2
    hx, hy = (hi - lo) / 2
    t = np.tan(fov / 2)
    z = max(hy / t, hx / (t * aspect))
    return View(position=(float(cx), float(cy), float(z)), target=(float(cx), float(cy), 0.0), fov=fov)


def scene_extent(m: Geometry, fmap: FailureMap, poses: np.ndarray) -> np.ndarray:
    """Points (K, 2) [m] a picture must contain: the map's workspace and the mechanism at every pose (N, 3)."""
    pts = [fmap.xy[fmap.in_workspace.any(axis=0)], base_triangle(m).reshape(-1, 2)]
    for pose in np.asarray(poses, float).reshape(-1, 3):
        pts.append(mechanism(m, pose).joints())
    return np.concatenate(pts)


def over_white(rgba: np.ndarray) -> np.ndarray:
    """Composite an RGBA render (transparent background) over white: (H, W, 3) uint8."""
    if rgba.shape[-1] == 3:
        return rgba
    a = rgba[..., 3:4].astype(float) / 255.0
    return (rgba[..., :3] * a + 255.0 * (1.0 - a)).round().astype(np.uint8)


# -- the default camera, the metric grid, the plane handles ----------------------------------------
NARROW_FOV = float(np.radians(15.0))  # viser has no orthographic camera: a narrow field of view from far away
TOP_TILT = 2e-4  # [rad] the default camera's tilt off vertical: orbit controls about +z keep +y up on screen


def default_view(points_xy: np.ndarray, aspect: float, *, fov: float = NARROW_FOV, margin: float = 0.03) -> View:
    """The app's start view: top-down, +y up, near-orthographic (fov 15 deg: 0.5 % scale change per cm of
    height at about 3 m), framing every point (K, 2) [m]."""
    return framing_view(points_xy, aspect, fov=fov, margin=margin)


def orbit_position(view: View, tilt: float = TOP_TILT) -> tuple[float, float, float]:
    """The camera position of `view` moved `tilt` [rad] towards -y about its target: looking straight down
    along the up axis (+z) is singular for orbit controls; this tiny tilt fixes the screen's up as +y while
    metres per pixel stay those of the top view (`rmp.report.annotate.top_view_scale` still applies)."""
    p, t = np.asarray(view.position, float), np.asarray(view.target, float)
    d = float(np.linalg.norm(p - t))
    return (float(t[0]), float(t[1] - d * np.sin(tilt)), float(t[2] + d * np.cos(tilt)))


@dataclass(frozen=True)
class MetricGrid:
    """A grid on z = 0: centre and size [m], cell and section sizes [m], and tick labels (text, (x, y), anchor)."""

    center: tuple[float, float]
    size: tuple[float, float]
    cell: float
    section: float
    labels: tuple[tuple[str, tuple[float, float], str], ...]

    @property
    def bounds(self) -> np.ndarray:
        """(2, 2) corners (lo, hi) [m]."""
        c, h = np.array(self.center), np.array(self.size) / 2
        return np.array([c - h, c + h])

    def lines(self, step: float) -> np.ndarray:
        """(N, 2, 2) grid lines every `step` [m] (drawn as opaque lines under the map: viser's own grid is
        transparent and sorts above the map's texture)."""
        (cx, cy), (w, h) = self.center, self.size
        x0, x1, y0, y1 = cx - w / 2, cx + w / 2, cy - h / 2, cy + h / 2
        xs = x0 + step * np.arange(round(w / step) + 1)
        ys = y0 + step * np.arange(round(h / step) + 1)
        vertical = [[(x, y0), (x, y1)] for x in xs]
        horizontal = [[(x0, y), (x1, y)] for y in ys]
        return np.array(vertical + horizontal, float)


def metric_grid(
    points_xy: np.ndarray, *, cell: float = 0.01, section: float = 0.05, label_every: float = 0.1, margin: float = 0.01
) -> MetricGrid:
    """A grid with 10 mm cells and 50 mm sections that covers every point (K, 2) [m] with its edges on
    sections, labelled in millimetres every `label_every` along the bottom and left edges."""
    lo = np.floor((points_xy.min(axis=0) - margin) / section + 1e-9) * section
    hi = np.ceil((points_xy.max(axis=0) + margin) / section - 1e-9) * section

    def ticks(a: float, b: float) -> np.ndarray:
        k0, k1 = int(np.ceil(a / label_every - 1e-9)), int(np.floor(b / label_every + 1e-9))
        return np.arange(k0, k1 + 1) * label_every

    labels = [(f"{1000 * x:.0f}", (float(x), float(lo[1] - 0.004)), "top-center") for x in ticks(lo[0], hi[0])]
    labels += [(f"{1000 * y:.0f}", (float(lo[0] - 0.004), float(y)), "center-right") for y in ticks(lo[1], hi[1])]
    labels += [
        ("x [mm]", (float((lo[0] + hi[0]) / 2 + label_every / 2), float(lo[1] - 0.004)), "top-center"),
        ("y [mm]", (float(lo[0] - 0.004), float(hi[1] + 0.006)), "bottom-right"),
    ]
    return MetricGrid(
        center=(float((lo[0] + hi[0]) / 2), float((lo[1] + hi[1]) / 2)),
        size=(float(hi[0] - lo[0]), float(hi[1] - lo[1])),
        cell=cell,
        section=section,
        labels=tuple(labels),
    )


# viser's transform controls are drei's PivotControls. Its xy plane slider (the only part the app keeps:
# one drag moves x and y) is a square of side 0.225 * scale centred at (1.7 / 7) * scale along x and y from
# the control's origin (drei, PlaneSlider). The app puts each control in a frame shifted by minus that
# offset, so the square sits centred on the endpoint and the control's position is the endpoint.
PLANE_SLIDER_SIDE = 0.225
PLANE_SLIDER_CENTRE = 1.7 / 7


def plane_slider_offset(scale: float) -> tuple[float, float]:
    """(dx, dy) [m] from a transform control's origin to the centre of its xy plane square."""
    c = PLANE_SLIDER_CENTRE * float(scale)
    return (c, c)


def square_outline(side: float) -> np.ndarray:
    """(4, 2, 2) edges of an axis-aligned square of `side` [m] centred at the origin."""
    h = side / 2
    c = np.array([[-h, -h], [h, -h], [h, h], [-h, h]])
    return np.stack([c, np.roll(c, -1, axis=0)], axis=1)


def dashed_segments(xy: np.ndarray, dash: float = 0.004, gap: float = 0.003) -> np.ndarray:
    """A polyline (n, 2) [m] as dashes: (N, 2, 2) segments `dash` long with `gap` between them (a stale path)."""
    xy = np.asarray(xy, float)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
    if s[-1] <= 0.0:
        return np.zeros((0, 2, 2))
    starts = np.arange(0.0, s[-1], dash + gap)
    ends = np.minimum(starts + dash, s[-1])
    at = lambda t: np.column_stack([np.interp(t, s, xy[:, 0]), np.interp(t, s, xy[:, 1])])  # noqa: E731
    return np.stack([at(starts), at(ends)], axis=1)
