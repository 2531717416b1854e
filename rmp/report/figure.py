"""A figure of the map, the plan and (optionally) the mechanism, for a paper: SVG (vector) or PNG (2x, 3x), drawn
with matplotlib from the same library data as the app's scene (`rmp.report.scene.map_texture`, `rmp.report.mapstyle`).
No GUI code, no browser.

The figure is cropped to everything it draws (the map's pixels, the paths, the endpoints, the mechanism and its
base), each item padded by its drawn size, plus a small margin (`crop_box`); lengths are in mm and angles in degrees,
as the app shows them; the caption is short and uses the app's symbols (P̄_F).
"""

from __future__ import annotations

import dataclasses
import io
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle as CirclePatch
from matplotlib.patches import Polygon as PolygonPatch

from rmp.collision.obstacles import Obstacles
from rmp.errors import InvalidParameter
from rmp.report.mapstyle import CONTOUR_RGB, QUANTITY, cmap_for, percent

if TYPE_CHECKING:
    from rmp.report.scene import MapImage

FORMATS = ("png", "svg")
SCALES = (1, 2, 3)
MARGIN = 0.005  # [m] beyond the drawn extent of everything in the picture
BASE_WIDTH_IN = 4.0  # [in] the figure's width (a column of a paper); PNG: 100 px per inch times the scale
LEFT_IN, CAPTION_LEFT_IN = 0.55, 0.12  # [in] the map's left edge (room for the y labels), the caption's
AXES_WIDTH_IN = BASE_WIDTH_IN - LEFT_IN - 0.12  # [in] the map's drawn width in `draw` (its height: equal aspect)
TOP_IN, XLABEL_IN, COLORBAR_IN, COLORBAR_TICKS_IN = 0.08, 0.42, 0.09, 0.2  # [in] rows of `draw`, from the top
LINE_IN, CAPTION_PAD_IN = 0.15, 0.08  # [in] one line of 7 pt text; above the caption
OBSTACLE_FILL, OBSTACLE_EDGE, OBSTACLE_EDGE_PT = "0.85", "0.25", 0.8  # light grey, dark edge [pt]
CAPTION_CHARS = 82  # caption lines are wrapped at this many characters (7 pt on the figure's width)


def _rgb(c: Sequence[float]) -> tuple[float, float, float]:
    r, g, b = (float(v) / 255.0 for v in c)
    return r, g, b


@dataclass(frozen=True)
class FigureSpec:
    """What a figure shows. Coordinates [m]; `image` a `rmp.report.scene.MapImage` of `field` ("failure" or
    "conditioning"); `contour` polylines (n, 2) of the threshold line named `contour_label`; `path` (n, 2) of the
    current plan, `risky` (n - 1,) bool where it is above EPS; `kept`: (xy (n, 2), rgb, label) per kept plan;
    `mechanism`: (L, 2, 2) link segments or None, `joints` (K, 2) its joints (drawn as dots by the app) or None;
    `base` (E, 2, 2) the fixed base's edges or None; `waypoints` (m, 2) the plan's waypoints (dots in the app);
    `outlines` (N, 2, 2) the platform's edges at each waypoint (drawn along the plan by the app) or None;
    `obstacles` (K, 2) points of the obstacles' outlines (framed by the crop) or None; `obstacle_shapes` the
    obstacles themselves (`rmp.collision.obstacles.Obstacles`, drawn by `draw`; framed by their points where
    `obstacles` is None) or None; `caption`: short lines."""

    image: MapImage
    field: str
    source: str
    contour: list = dataclasses.field(default_factory=list)  # (dataclasses.: `field` names a field of this class)
    contour_label: str = ""
    path: np.ndarray | None = None
    risky: np.ndarray | None = None
    stale: bool = False
    start: tuple[float, float] | None = None
    goal: tuple[float, float] | None = None
    kept: list = dataclasses.field(default_factory=list)
    mechanism: np.ndarray | None = None
    base: np.ndarray | None = None
    caption: tuple[str, ...] = ()
    joints: np.ndarray | None = None
    waypoints: np.ndarray | None = None
    outlines: np.ndarray | None = None
    obstacles: np.ndarray | None = None
    obstacle_shapes: Obstacles | None = None


@dataclass(frozen=True)
class DrawnSizes:
    """How far each item of a picture reaches beyond its points [m]: a dot's radius, half a line's width (a
    square's half side); None: the picture does not draw that item, so it is not framed."""

    path: float | None = 0.0  # the current plan (and what is drawn on it: risky stretches, the worst point)
    kept: float | None = 0.0  # the kept plans
    endpoints: float | None = 0.0  # the start and goal markers (or handles)
    links: float | None = 0.0  # the mechanism's links
    joints: float | None = None  # the mechanism's joints
    base: float | None = 0.0  # the fixed base's edges
    waypoints: float | None = None  # the plan's waypoints
    outlines: float | None = None  # the platform outlines along the plan
    obstacles: float | None = None  # the obstacles


# `draw`'s own sizes [pt] (line widths halved, the endpoints' marker radius with its edge): no joints, waypoints or
# platform outlines in the figure
FIGURE_SIZES_PT = DrawnSizes(path=1.3, kept=1.2, endpoints=2.9, links=0.8, base=0.6, obstacles=0.5 * OBSTACLE_EDGE_PT)


def figure_sizes(width_m: float) -> DrawnSizes:
    """`FIGURE_SIZES_PT` in metres for a figure whose map is `width_m` [m] wide (its scale in `draw`), 10 % over
    (the padded box is a little wider than the one the scale was taken from)."""
    m_per_pt = 1.1 * width_m / (72.0 * AXES_WIDTH_IN)
    pt = FIGURE_SIZES_PT
    return DrawnSizes(
        **{k: None if getattr(pt, k) is None else getattr(pt, k) * m_per_pt for k in pt.__dataclass_fields__}
    )


def _map_box(image) -> np.ndarray | None:
    """(2, 2) corners [m] of the map's drawn (non-transparent) pixels, or None if none is drawn."""
    inside = image.rgba[..., 3] > 0
    rows, cols = np.nonzero(inside)
    if not len(rows):
        return None
    x0, x1, _, y1 = image.extent
    px = (x1 - x0) / inside.shape[1]
    return np.array(
        [[x0 + cols.min() * px, y1 - (rows.max() + 1) * px], [x0 + (cols.max() + 1) * px, y1 - rows.min() * px]]
    )


def _shape_points(obstacles: Obstacles | None) -> np.ndarray | None:
    """(K, 2) [m] points whose bounding box is the obstacles': polygon corners, each circle's four extremes."""
    if not obstacles:
        return None
    pts = [np.array(q.points, float) for q in obstacles.polygons]
    pts += [np.array(c.center) + c.radius * np.array([[1, 0], [-1, 0], [0, 1], [0, -1]]) for c in obstacles.circles]
    return np.concatenate(pts)


def drawn_items(spec: FigureSpec, sizes: DrawnSizes) -> list[tuple[np.ndarray, float]]:
    """(points (K, 2) [m], reach [m]) of every item of `spec` that a picture with `sizes` draws."""
    obstacles = spec.obstacles if spec.obstacles is not None else _shape_points(spec.obstacle_shapes)
    items = [
        (spec.path, sizes.path),
        *((k[0], sizes.kept) for k in spec.kept),
        (np.array([p for p in (spec.start, spec.goal) if p is not None]), sizes.endpoints),
        (spec.mechanism, sizes.links),
        (spec.joints, sizes.joints),
        (spec.base, sizes.base),
        (spec.waypoints, sizes.waypoints),
        (spec.outlines, sizes.outlines),
        (obstacles, sizes.obstacles),
    ]
    out = []
    for pts, reach in items:
        if pts is None or reach is None:
            continue
        pts = np.asarray(pts, float)
        if pts.size:
            out.append((pts.reshape(-1, pts.shape[-1])[:, :2], float(reach)))
    return out


def crop_box(spec: FigureSpec, margin: float = MARGIN, sizes: DrawnSizes | None = None) -> np.ndarray:
    """(2, 2) [[xmin, ymin], [xmax, ymax]] [m]: the map's drawn pixels and every item that is drawn (`drawn_items`),
    each point padded by its item's drawn size, plus `margin`. `sizes` default: `draw`'s own (`figure_sizes`)."""
    m = _map_box(spec.image)
    lo_hi = [] if m is None else [m]
    if sizes is None:
        tight = crop_box(spec, margin, DrawnSizes(obstacles=0.0))  # what `draw` draws, unpadded: its scale
        sizes = figure_sizes(float(tight[1, 0] - tight[0, 0]))
    for pts, reach in drawn_items(spec, sizes):
        lo_hi.append(np.array([pts.min(0) - reach, pts.max(0) + reach]))
    if not lo_hi:
        raise InvalidParameter("the picture draws nothing: no map pixels, paths or mechanism to frame")
    allp = np.concatenate(lo_hi)
    return np.array([allp.min(0) - margin, allp.max(0) + margin])


def draw(spec: FigureSpec) -> Figure:
    """The matplotlib figure of `spec` (axes in mm, map, contour, obstacles, paths, endpoints, mechanism, colorbar,
    caption). Start and goal labels sit up right of their dot, up left in the right half of the box (as the app's)."""
    box = crop_box(spec)
    (bx0, by0), (bx1, by1) = 1000.0 * box
    aspect = (by1 - by0) / max(bx1 - bx0, 1e-9)
    w_in = BASE_WIDTH_IN
    map_w = AXES_WIDTH_IN
    map_h = map_w * aspect
    caption = [w for line in spec.caption for w in textwrap.wrap(line, CAPTION_CHARS)]
    # the paths named under the map (a legend on the map would cover it): the plan, then each kept plan
    named = (
        [("plan (stale)" if spec.stale else "plan", (255, 255, 255))] if spec.path is not None and spec.kept else []
    ) + [(label, rgb) for _, rgb, label in spec.kept]
    # rows from the top [in]: margin, map, its tick labels and x label, colorbar and its ticks, two legend lines,
    # the named paths, the caption
    below = [
        TOP_IN,
        map_h,
        XLABEL_IN,
        COLORBAR_IN,
        COLORBAR_TICKS_IN,
        LINE_IN,
        LINE_IN,
        LINE_IN * len(named),
        CAPTION_PAD_IN + LINE_IN * len(caption),
    ]
    H = sum(below)
    fig = Figure(figsize=(w_in, H))
    fig.patch.set_facecolor("white")
    left = LEFT_IN / w_in

    def y_of(k: int) -> float:
        """The figure fraction at the bottom of row k."""
        return 1.0 - sum(below[: k + 1]) / H

    ax = fig.add_axes((left, y_of(1), map_w / w_in, map_h / H))
    img = spec.image
    x0, x1, y0, y1 = (1000.0 * v for v in img.extent)
    ax.imshow(img.rgba, extent=(x0, x1, y0, y1), interpolation="nearest", zorder=1)
    for ln in spec.contour:
        ax.plot(1000 * ln[:, 0], 1000 * ln[:, 1], color=_rgb(CONTOUR_RGB), lw=1.0, zorder=2)
    _draw_obstacles(ax, spec.obstacle_shapes)
    if spec.base is not None:
        for e in 1000 * np.asarray(spec.base):
            ax.plot(e[:, 0], e[:, 1], color="0.35", lw=1.2, zorder=3)
    for xy, rgb, label in spec.kept:
        xy = 1000 * np.asarray(xy)[:, :2]
        ax.plot(xy[:, 0], xy[:, 1], color="black", lw=2.4, zorder=4, solid_capstyle="round")
        ax.plot(xy[:, 0], xy[:, 1], color=_rgb(rgb), lw=1.3, zorder=5, label=label)
    if spec.path is not None and len(spec.path) > 1:
        xy = 1000 * np.asarray(spec.path)[:, :2]
        style: dict[str, Any] = dict(ls=(0, (3, 2))) if spec.stale else {}
        ax.plot(xy[:, 0], xy[:, 1], color="black", lw=2.6, zorder=6, **style)
        ax.plot(
            xy[:, 0], xy[:, 1], color="white", lw=1.3, zorder=7, label="plan (stale)" if spec.stale else "plan", **style
        )
        if spec.risky is not None and np.any(spec.risky) and not spec.stale:
            seg = np.stack([xy[:-1], xy[1:]], axis=1)[np.asarray(spec.risky, bool)]
            for s in seg:
                ax.plot(s[:, 0], s[:, 1], color=_rgb(CONTOUR_RGB), lw=2.4, zorder=8)
    if spec.mechanism is not None:
        for i, e in enumerate(1000 * np.asarray(spec.mechanism)):
            color = ("#2846a0", "#6e6e78", "#f08c14")[min(i // 3, 2)]
            ax.plot(e[:, 0], e[:, 1], color=color, lw=1.6, zorder=9, solid_capstyle="round")
    for name, xy, c in (("start", spec.start, "#28b43c"), ("goal", spec.goal, "#28b43c")):
        if xy is not None:
            ax.plot(1000 * xy[0], 1000 * xy[1], "o", ms=5, mfc=c, mec="black", mew=0.8, zorder=10)
            right = 1000 * xy[0] > 0.5 * (bx0 + bx1)
            ax.annotate(
                name,
                (1000 * xy[0], 1000 * xy[1]),
                xytext=(-4 if right else 4, 4),
                textcoords="offset points",
                ha="right" if right else "left",
                fontsize=7,
                zorder=11,
                bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8),
            )
    ax.set_xlim(bx0, bx1)
    ax.set_ylim(by0, by1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]", fontsize=8, labelpad=1)
    ax.set_ylabel("y [mm]", fontsize=8, labelpad=1)
    ax.tick_params(labelsize=7)
    scale = 100.0 if spec.field == "failure" else 1.0
    cax = fig.add_axes((left, y_of(3), 0.5 * map_w / w_in, COLORBAR_IN / H))
    cb = fig.colorbar(
        ScalarMappable(Normalize(img.vmin * scale, img.vmax * scale), cmap_for(spec.field)),
        cax=cax,
        orientation="horizontal",
    )
    cb.ax.tick_params(labelsize=6, pad=1)
    sym, unit, _ = QUANTITY[spec.field]
    fig.text(left, y_of(5) + 0.5 * LINE_IN / H, f"colour: {sym} [{unit}], {spec.source}", fontsize=7, va="center")
    if spec.contour_label:
        fig.text(
            left,
            y_of(6) + 0.5 * LINE_IN / H,
            f"— {spec.contour_label}",
            fontsize=7,
            va="center",
            color=_rgb(CONTOUR_RGB),
        )
    for i, (label, rgb) in enumerate(named):  # a swatch with the paths' black rim, then the name
        y = y_of(6) - (i + 0.5) * LINE_IN / H
        x = [left, left + 0.22 / w_in]
        fig.add_artist(Line2D(x, [y, y], color="black", lw=2.6, solid_capstyle="butt"))
        fig.add_artist(Line2D(x, [y, y], color=_rgb(rgb), lw=1.3, solid_capstyle="butt"))
        fig.text(left + 0.28 / w_in, y, label, fontsize=7, va="center")
    fig.text(
        CAPTION_LEFT_IN / w_in, y_of(7) - CAPTION_PAD_IN / H, "\n".join(caption), fontsize=7, va="top", linespacing=1.3
    )
    return fig


def _draw_obstacles(ax, obstacles: Obstacles | None) -> None:
    """The obstacles in mm: filled light grey with a dark edge, under the base and the paths (zorder 2.5)."""
    style = dict(fc=OBSTACLE_FILL, ec=OBSTACLE_EDGE, lw=OBSTACLE_EDGE_PT, zorder=2.5)
    for c in obstacles.circles if obstacles else ():
        ax.add_patch(CirclePatch((1000 * c.center[0], 1000 * c.center[1]), 1000 * c.radius, **style))
    for q in obstacles.polygons if obstacles else ():
        ax.add_patch(PolygonPatch(1000 * np.array(q.points, float), closed=True, **style))


def figure_bytes(spec: FigureSpec, fmt: str = "svg", scale: int = 2) -> bytes:
    """The figure of `spec` as SVG or PNG (`scale` times 100 px per inch); InvalidParameter for another format."""
    if fmt not in FORMATS:
        raise InvalidParameter(f"picture format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if int(scale) not in SCALES:
        raise InvalidParameter(f"picture scale must be one of {', '.join(map(str, SCALES))}, got {scale!r}")
    fig = draw(spec)
    buf = io.BytesIO()
    FigureCanvasAgg(fig)  # savefig picks the SVG writer for "svg"
    fig.savefig(buf, format=fmt, dpi=100 * int(scale), facecolor="white")
    return buf.getvalue()


def short_caption(task, result, report, map_alpha: float, threshold_label: str = "") -> tuple[str, ...]:
    """At most three caption lines in mm and degrees with the app's symbols: the task, the plan and its risk (the
    threshold line is named in the legend, not again here; `threshold_label` is kept for callers)."""
    a0, a1 = np.degrees(task.alpha_start), np.degrees(task.alpha_goal)
    ang = f"α {a0:.1f}°" if abs(a1 - a0) < 1e-9 else f"α {a0:.1f}° → {a1:.1f}°"
    lines = [
        f"{task.strategy} task ({1000 * task.start[0]:.1f}, {1000 * task.start[1]:.1f}) → "
        f"({1000 * task.goal[0]:.1f}, {1000 * task.goal[1]:.1f}) mm, {ang}; map at α {np.degrees(map_alpha):.1f}°"
    ]
    if result is not None:
        rep = report or result.path
        lines.append(
            f"{result.planner} plan: {1000 * result.path_length:.1f} mm, min ICN {rep.min_icn:.3f}, "
            f"max P̄_F {percent(rep.max_p_f)} (EPS {percent(result.max_p_f)}); "
            f"{'reliable' if rep.feasible else 'not reliable'}"
        )
    return tuple(lines)
