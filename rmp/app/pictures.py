"""Pictures for a paper from the app's state: the SVG figure (`rmp.report.figure`, no browser) and the PNG at 2x or 3x
(the browser's render of the scene, cropped to everything the render draws with a small margin, with the legend
and a short caption). Both optionally leave the mechanism out. Used by the Files tab and by
`app.py --headless --screenshot`. A spatial robot's PNG is a 3-D render from a three-quarter camera
(`rmp.app.spatial_picture`); its SVG is refused (`NOT_SPATIAL_SVG`)."""

from __future__ import annotations

import contextlib

import numpy as np

from rmp.app.mapview import map_source
from rmp.app.obstacle_view import obstacle_mesh
from rmp.app.scene_view import (
    BASE_WIDTH,
    DOT_RADIUS,
    HANDLE_SCALE,
    JOINT_SIZE,
    KEPT_UNDER_WIDTH,
    PATH_UNDER_WIDTH,
    PLATFORMS_WIDTH,
    RING_WIDTH,
    RISK_WIDTH,
    WAYPOINT_SIZE,
    WORST_RADIUS,
)
from rmp.app.spatial_picture import ASPECT, annotated_spatial_png, spatial_view
from rmp.errors import InvalidParameter
from rmp.report.annotate import annotate_figure, top_view_scale
from rmp.report.figure import DrawnSizes, FigureSpec, crop_box, figure_bytes, short_caption
from rmp.report.scene import PLANE_SLIDER_SIDE, default_view, over_white
from rmp.session.planner_session import png_bytes

CHOICES = ("PNG 2x", "PNG 3x", "SVG")
BASE_PX = 600  # [px] the PNG's height at 1x (the crop's aspect sets its width)
NOT_SPATIAL_SVG = (
    "an SVG picture of a spatial robot is not made: the vector figure is a top view of a planar map; "
    "choose a PNG (the browser's 3-D render)"
)


def refuse_spatial(app) -> None:
    """InvalidParameter (one line) for a spatial robot: the SVG figure and the planar crop are a top view of a planar
    map (`rmp.report.figure`); a spatial robot's PNG is `rmp.app.spatial_picture`'s."""
    if app.view.spatial:
        raise InvalidParameter(NOT_SPATIAL_SVG)


MAX_PX = 4096


def parse_choice(choice: str) -> tuple[str, int]:
    """ "PNG 2x" -> ("png", 2); "SVG" -> ("svg", 1)."""
    if choice not in CHOICES:
        raise InvalidParameter(f"picture must be one of {', '.join(CHOICES)}, got {choice!r}")
    return ("svg", 1) if choice == "SVG" else ("png", int(choice.split()[1].rstrip("x")))


def figure_spec(app, *, mechanism: bool = True) -> FigureSpec:
    """What the app shows now, as a `rmp.report.figure.FigureSpec`: the map at `App.map_alpha` with its contour, the
    current plan (dashed if stale) with its waypoints and the platform outlines along it, the shown kept plans, the
    endpoints, the mechanism where the scene draws it (its links and joints where it can take that pose, the base
    always) and the obstacles."""
    refuse_spatial(app)
    s = app.session
    alpha, _ = app.map_alpha()
    field = app.map_tab.field.value
    layer = s.map_layer(alpha)
    level, name = app.maps.threshold_at(alpha)
    r = s.result
    path = risky = None
    if r is not None:
        rep = r.path
        path = rep.samples.poses[:, :2] if rep is not None else r.waypoints[:, :2]
        if rep is not None:
            over = rep.p_f > min(r.max_p_f, 1.0)
            risky = over[:-1] | over[1:]
    mech = app.view.sc.mechanism(s.m, app.view.mechanism_pose)
    waypoints = outlines = None
    if r is not None and app.view.platforms.visible:
        waypoints = r.waypoints[1:-1, :2] if app.view.waypoints.visible else None
        outlines = app.view.sc.platform_outlines(s.m, r.waypoints)
    kept = [(p.result.waypoints[:, :2], p.colour, p.label) for p in app.book.plans if p.visible]
    label = f"ICN = {name} {level:.4f} at α {np.degrees(alpha):.4g}°"
    return FigureSpec(
        image=app.maps.texture(layer, field),
        field=field,
        source=map_source(layer),
        contour=app.maps.contour(layer, level),
        contour_label=label,
        path=path,
        risky=risky,
        stale=app.view.stale,
        start=s.task.start,
        goal=s.task.goal,
        kept=kept,
        mechanism=mech.link_segments() if mechanism and mech.ok else None,
        joints=mech.joints() if mechanism and mech.ok else None,
        base=app.view.sc.base_triangle(s.m) if mechanism else None,
        waypoints=waypoints,
        outlines=outlines,
        obstacles=obstacle_mesh(s.task.obstacles)[0][:, :2],
        obstacle_shapes=s.task.obstacles,
        caption=short_caption(s.task, r, s.path_report, alpha, label),
    )


def scene_sizes(app) -> DrawnSizes:
    """How far each item of the scene's render reaches beyond its points [m] (`rmp.app.scene_view`'s sizes): the
    endpoint handles' squares with their ring, the widest link, the joints' and waypoints' dots."""
    parts = app.view.sc.mechanism(app.session.m, app.view.mechanism_pose).parts()
    handle = 0.5 * PLANE_SLIDER_SIDE * HANDLE_SCALE + 0.5 * RING_WIDTH
    return DrawnSizes(
        path=max(0.5 * PATH_UNDER_WIDTH, 0.5 * RISK_WIDTH, WORST_RADIUS),
        kept=0.5 * KEPT_UNDER_WIDTH,
        endpoints=max(handle, DOT_RADIUS),
        links=0.5 * max((p.width for p in parts), default=0.0),
        joints=JOINT_SIZE,
        base=0.5 * BASE_WIDTH,
        waypoints=WAYPOINT_SIZE,
        outlines=0.5 * PLATFORMS_WIDTH,
        obstacles=0.0,
    )


def picture_box(app, *, mechanism: bool = True) -> np.ndarray:
    """(2, 2) corners [m] of the PNG's crop: everything the scene's render draws (`figure_spec`, `scene_sizes`)
    plus `rmp.report.figure.MARGIN`."""
    refuse_spatial(app)
    return crop_box(figure_spec(app, mechanism=mechanism), sizes=scene_sizes(app))


def svg_bytes(app, *, mechanism: bool = True) -> bytes:
    return figure_bytes(figure_spec(app, mechanism=mechanism), "svg")


def png_view(app, scale: int, *, mechanism: bool = True):
    """(view, width, height) of the cropped top view for a PNG at `scale`."""
    box = picture_box(app, mechanism=mechanism)
    aspect = float((box[1, 0] - box[0, 0]) / (box[1, 1] - box[0, 1]))
    h = BASE_PX * int(scale)
    w = int(round(h * aspect))
    if max(w, h) > MAX_PX:
        f = MAX_PX / max(w, h)
        w, h = int(w * f), int(h * f)
    return default_view(box.reshape(-1, 2), w / h, margin=0.0), w, h


def hidden_for_render(app, hide_mechanism: bool):
    """A context manager: while a render is taken, the nodes that belong to the live view and not to a figure are
    hidden (the map readout's dot, the kept plans' labels and leader lines, which point to a column outside the
    picture: the picture lists the kept plans under it instead), and the mechanism's when `hide_mechanism`."""

    @contextlib.contextmanager
    def cm():
        nodes = [*app.view.links, app.view.joints, app.view.base] if hide_mechanism else []
        nodes.append(app.probe.dot)
        nodes += [n for kept in app.view.kept.values() for n in kept[2:]]  # leader line and label of each
        was = [n.visible for n in nodes]
        app.probe.suppressed = True  # a hover during the render leaves the dot hidden
        for n in nodes:
            n.visible = False
        try:
            yield
        finally:
            app.probe.suppressed = False
            for n, v in zip(nodes, was):
                n.visible = v

    return cm()


def annotated_png(app, render: np.ndarray, view, height: int, scale: int, *, mechanism: bool = True) -> np.ndarray:
    """A render of `png_view` with the legend (and contour) and the short caption below, fonts at `scale`."""
    spec = figure_spec(app, mechanism=mechanism)
    img = spec.image
    return annotate_figure(
        over_white(render),
        field=spec.field,
        vmin=img.vmin,
        vmax=img.vmax,
        source=spec.source,
        contour=spec.contour_label,
        caption=list(spec.caption),
        scale=scale,
        kept=[(rgb, label) for _, rgb, label in spec.kept],
        m_per_px=top_view_scale(view.position, view.target, view.fov, height),
    )


def png_picture(app, client, scale: int, *, mechanism: bool = True) -> bytes:
    """The PNG at `scale` rendered by `client`'s browser (a spatial robot's: `rmp.app.spatial_picture`)."""
    if app.view.spatial:
        return spatial_png_picture(app, client, scale, mechanism=mechanism)
    view, w, h = png_view(app, scale, mechanism=mechanism)
    with hidden_for_render(app, not mechanism):
        render = client.get_render(
            height=h, width=w, wxyz=view.wxyz, position=view.position, fov=view.fov, transport_format="png", timeout=60
        )
    return png_bytes(annotated_png(app, render, view, h, scale, mechanism=mechanism))


def spatial_png_picture(app, client, scale: int, *, mechanism: bool = True) -> bytes:
    """A spatial robot's PNG at `scale`: BASE_PX * scale high, `rmp.app.spatial_picture.ASPECT` wide, rendered by
    `client`'s browser from the three-quarter camera, the band under it (no scale bar: the view is in perspective)."""
    h = BASE_PX * int(scale)
    w = int(round(h * ASPECT))
    view = spatial_view(app, w, h, mechanism=mechanism)
    with hidden_for_render(app, not mechanism):
        render = client.get_render(
            height=h, width=w, wxyz=view.wxyz, position=view.position, fov=view.fov, transport_format="png", timeout=60
        )
    return png_bytes(annotated_spatial_png(app, over_white(render), scale))
