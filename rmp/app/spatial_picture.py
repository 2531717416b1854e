"""The PNG picture of a spatial robot's scene (the Delta): the browser's 3-D render from a fixed three-quarter camera
(`rmp.app.spatial.three_quarter_view`) that frames the 3-D bounding box of everything the picture shows (the
base and mechanism at its drawn pose unless left out, the map's slice at its height, the current and kept plans'
paths, the endpoints and the obstacles' solids), with the planar PNG's band under it (`rmp.report.annotate`): the
colorbar of the slice's field, the threshold's name, the kept plans and a short caption in mm.

No scale bar: in perspective a length on screen depends on its depth, so no one bar holds across the picture. No
SVG: the vector figure (`rmp.report.figure`) is a top view of a planar map (`rmp.app.pictures.NOT_SPATIAL_SVG`).
"""

from __future__ import annotations

import numpy as np

from rmp.app.mapview import map_source
from rmp.app.spatial import lift, solids_mesh, three_quarter_view
from rmp.app.wording import third_words
from rmp.report.annotate import annotate_figure
from rmp.report.figure import short_caption
from rmp.report.scene import View

ASPECT = 4.0 / 3.0  # the app's spatial PNG: width / height (its height `rmp.app.pictures.BASE_PX` times the scale)
REACH = 0.02  # [m] added to the box on every side: the joints' dots, the links' widths, the handles' arrows


def spatial_points(app, *, mechanism: bool = True) -> np.ndarray:
    """(K, 3) points [m] the picture must hold: the endpoints, the base and the mechanism at its drawn pose (unless
    left out), the map slice's drawn nodes at the slice's height, the current plan's path, the shown kept plans and
    the obstacles' solids (their mesh vertices)."""
    s, v = app.session, app.view
    m = s.m
    pts = [np.asarray(p, float).reshape(1, 3) for p in s.task.poses()]  # the endpoints
    if mechanism:  # the base, links and joints: hidden with the mechanism (`rmp.app.pictures.hidden_for_render`)
        pts.append(lift(v.sc.base_triangle(m), 0.0).reshape(-1, 3))
        mech = v.sc.mechanism(m, v.mechanism_pose)
        pts += [lift(p.segments, 0.0).reshape(-1, 3) for p in mech.parts()]
        pts.append(lift(mech.joints(), 0.0).reshape(-1, 3))
    if app.map_tab.map_visible.value:
        alpha, _ = app.map_alpha()
        layer = s.map_layer(alpha)
        pts.append(lift(s.fmap.xy[np.unique(layer.triangles)], float(getattr(v, "map_height", alpha))))
    r = s.result
    if r is not None:
        pts.append(np.asarray(r.path.samples.poses if r.path is not None else r.waypoints, float).reshape(-1, 3))
    pts += [np.asarray(p.result.waypoints, float).reshape(-1, 3) for p in app.book.plans if p.visible]
    verts, _ = solids_mesh(s.task.obstacles)
    pts.append(np.asarray(verts, float).reshape(-1, 3))
    return np.concatenate(pts)


def spatial_view(app, width: int, height: int, *, mechanism: bool = True) -> View:
    """The camera of the picture (a `rmp.report.scene.View`, +z up) for a render of width x height px."""
    pts = spatial_points(app, mechanism=mechanism)
    v3 = three_quarter_view(pts.min(axis=0) - REACH, pts.max(axis=0) + REACH, width / height)
    return View(position=v3.position, target=v3.target, up=(0.0, 0.0, 1.0), fov=v3.fov)


def spatial_caption(app) -> list[str]:
    """The short caption in mm: the task's endpoints (x, y, z), the map's slice, then the plan's line
    (`rmp.report.figure.short_caption`)."""
    s = app.session
    t, third = s.task, s.fmap.third
    alpha, _ = app.map_alpha()

    def mm(name: str) -> str:
        xy = getattr(t, name)
        return f"({1000 * xy[0]:.1f}, {1000 * xy[1]:.1f}, {1000 * t.endpoint_alpha(name):.1f})"

    lines = [f"{t.strategy} task {mm('start')} → {mm('goal')} mm; map slice at {third_words(alpha, third)}"]
    return lines + list(short_caption(t, s.result, s.path_report, alpha)[1:])


def annotated_spatial_png(app, render: np.ndarray, scale: int) -> np.ndarray:
    """A render (H, W, 3) over white -> the picture: the band of legend and caption under it, fonts at `scale`."""
    s = app.session
    alpha, _ = app.map_alpha()
    field = app.map_tab.field.value
    layer = s.map_layer(alpha)
    level, name = app.maps.threshold_at(alpha)
    img = app.maps.texture(layer, field)
    return annotate_figure(
        render,
        field=field,
        vmin=img.vmin,
        vmax=img.vmax,
        source=map_source(layer, s.fmap.third),
        contour=f"ICN = {name} {level:.4f} at {third_words(alpha, s.fmap.third)}",
        caption=spatial_caption(app),
        scale=scale,
        kept=[(p.colour, p.label) for p in app.book.plans if p.visible],
        m_per_px=None,  # no scale bar in perspective
    )
