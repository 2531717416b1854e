"""Pictures frame everything they draw: the map's pixels, the paths, the endpoints and, when shown, the mechanism's
joints (padded by their drawn radius), links and base, also at a pose the mechanism cannot take
(`rmp.report.figure.crop_box`, `rmp.app.pictures.picture_box`). The browser's PNG is checked in test_app_browser.py."""

import numpy as np
import pytest

from rmp.app import scene_view as sv
from rmp.app.pictures import figure_spec, picture_box, scene_sizes
from rmp.arch.rrr3.model import PAPER
from rmp.report.figure import MARGIN, DrawnSizes, FigureSpec, crop_box, draw
from rmp.report.scene import MapImage, base_triangle, mechanism
from tests.app.test_app import _plan_and_wait

POSE = (-0.045, 0.215, np.pi / 6)  # the paper's task 1 start: the top joint at y = 426 mm, far above the map
SCENE = DrawnSizes(joints=0.011, links=0.0025, base=0.001, endpoints=0.013)


def _map(half: float = 0.05, drawn: float = 0.03, pixel: float = 0.001) -> MapImage:
    """A square map image [-half, half]^2 whose drawn (opaque) pixels cover [-drawn, drawn]^2."""
    n = int(round(2 * half / pixel))
    rgba = np.zeros((n, n, 4), np.uint8)
    k0, k1 = int(round((half - drawn) / pixel)), int(round((half + drawn) / pixel))
    rgba[k0:k1, k0:k1] = (68, 1, 84, 255)
    return MapImage(rgba, (-half, half, -half, half), np.zeros((n, n)), 0.0, 1.0)


def _contains(box: np.ndarray, pts: np.ndarray, reach: float) -> bool:
    pts = np.asarray(pts, float).reshape(-1, 2)
    return bool(np.all(pts - reach >= box[0] - 1e-12) and np.all(pts + reach <= box[1] + 1e-12))


def test_without_the_mechanism_the_box_is_the_map_and_the_path():
    path = np.array([[-0.02, -0.01], [0.01, 0.02]])
    spec = FigureSpec(image=_map(), field="failure", source="", path=path, start=tuple(path[0]), goal=tuple(path[-1]))
    for sizes in (None, DrawnSizes()):  # the SVG's own sizes, and none
        assert crop_box(spec, sizes=sizes) == pytest.approx(
            np.array([[-0.03, -0.03], [0.03, 0.03]]) + [[-MARGIN], [MARGIN]]
        )
    out = FigureSpec(image=_map(), field="failure", source="", path=np.array([[0.0, 0.0], [0.06, 0.01]]))
    assert crop_box(out, sizes=DrawnSizes())[1, 0] == pytest.approx(0.06 + MARGIN)
    assert crop_box(out, sizes=DrawnSizes(path=0.004))[1, 0] == pytest.approx(0.06 + 0.004 + MARGIN)


def test_the_box_holds_every_joint_padded_by_its_radius_and_the_base():
    mech = mechanism(PAPER, POSE)
    assert mech.ok
    spec = FigureSpec(
        image=_map(),
        field="failure",
        source="",
        mechanism=mech.link_segments(),
        joints=mech.joints(),
        base=base_triangle(PAPER),
    )
    box = crop_box(spec, sizes=SCENE)
    assert _contains(box, mech.joints(), SCENE.joints + MARGIN)
    assert _contains(box, base_triangle(PAPER), SCENE.base + MARGIN)
    top = mech.joints()[:, 1].max()
    assert top > 0.4 and box[1, 1] == pytest.approx(top + SCENE.joints + MARGIN)  # tight: the margin stays 5 mm
    svg = crop_box(spec)  # the SVG draws no joint dots: links and base only, with its own line widths
    assert _contains(svg, mech.link_segments(), MARGIN) and svg[1, 1] < box[1, 1]
    ax = draw(spec).axes[0]
    assert ax.get_ylim()[1] == pytest.approx(1000 * svg[1, 1])


def test_at_a_pose_it_cannot_take_the_base_is_still_framed():
    mech = mechanism(PAPER, (0.4, 0.4, 0.0))
    assert not mech.ok
    spec = FigureSpec(image=_map(), field="failure", source="", base=base_triangle(PAPER))
    for sizes in (None, SCENE):
        box = crop_box(spec, sizes=sizes)
        assert _contains(box, base_triangle(PAPER), MARGIN)
        assert box[0, 0] == pytest.approx(base_triangle(PAPER)[..., 0].min() - (sizes or SCENE).base - MARGIN, abs=2e-3)


def test_the_apps_png_frames_what_the_scene_draws(running_app):
    """After a plan and a scrub: the mechanism where the scene draws it (joints with their dots' radius), the
    platform outlines along the plan and the handles; without the mechanism only the plan's items."""
    a = running_app
    a.task_tab.planner.value = "graph"
    r = _plan_and_wait(a)
    a.run.scrub.value = 40.0
    pose = a.view.mechanism_pose
    assert pose == pytest.approx(a.session.pose_along(0.4))
    mech = mechanism(a.session.m, pose)
    box = picture_box(a)
    assert _contains(box, mech.joints(), sv.JOINT_SIZE + MARGIN)
    assert _contains(box, base_triangle(a.session.m), MARGIN)
    outlines = a.view.sc.platform_outlines(a.session.m, r.waypoints)
    assert _contains(box, outlines, MARGIN)
    handle = scene_sizes(a).endpoints
    assert handle >= 0.5 * sv.sc.PLANE_SLIDER_SIDE * sv.HANDLE_SCALE
    assert _contains(box, np.array([a.session.task.start, a.session.task.goal]), handle + MARGIN)
    spec = figure_spec(a)
    assert spec.joints == pytest.approx(mech.joints())
    bare = picture_box(a, mechanism=False)
    assert _contains(bare, outlines, MARGIN) and np.all(bare[0] >= box[0]) and np.all(bare[1] <= box[1])
    assert figure_spec(a, mechanism=False).joints is None and figure_spec(a, mechanism=False).base is None
