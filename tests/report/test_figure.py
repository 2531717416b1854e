"""The SVG figure (`rmp.report.figure.draw`) draws the obstacles (grey discs and polygons under the paths, framed by the
crop) and keeps the start and goal labels inside the figure: a label in the right half of the box grows leftwards."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.patches import Circle, Polygon

from rmp.collision.obstacles import Obstacles, rectangle
from rmp.report.figure import (
    FIGURE_SIZES_PT,
    MARGIN,
    DrawnSizes,
    FigureSpec,
    crop_box,
    draw,
    figure_bytes,
    figure_sizes,
)
from tests.app.test_picture_crop import _map

BOX = rectangle((-0.01, 0.02), 0.02, 0.01, 0.0)  # corners [m]
CELL = Obstacles().with_circle((0.045, -0.01), 0.008).with_polygon(BOX)  # the circle reaches past the map


def _spec(**kw) -> FigureSpec:
    path = np.array([[-0.02, -0.01], [0.01, 0.02]])
    return FigureSpec(image=_map(), field="failure", source="", path=path, **kw)


def test_the_figure_draws_a_circle_and_a_box_under_the_paths():
    ax = draw(_spec(obstacle_shapes=CELL)).axes[0]
    circles = [p for p in ax.patches if isinstance(p, Circle)]
    boxes = [p for p in ax.patches if isinstance(p, Polygon)]
    assert len(circles) == 1 and len(boxes) == 1
    assert circles[0].center == pytest.approx((45.0, -10.0)) and circles[0].radius == pytest.approx(8.0)
    assert np.sort(boxes[0].get_xy()[:4], axis=0) == pytest.approx(np.sort(1000 * np.array(BOX), axis=0))
    path_z = min(ln.get_zorder() for ln in ax.lines if ln.get_label() == "plan")
    assert all(p.get_zorder() < path_z for p in ax.patches)
    assert crop_box(_spec())[1, 0] < 0.045  # without them the box ends at the map
    tight = crop_box(_spec(obstacle_shapes=CELL), sizes=DrawnSizes(obstacles=0.0))
    assert tight[1, 0] == pytest.approx(0.053 + MARGIN)  # the circle's right extreme
    edge = figure_sizes(float(tight[1, 0] - tight[0, 0])).obstacles
    assert FIGURE_SIZES_PT.obstacles > 0 and crop_box(_spec(obstacle_shapes=CELL))[1, 0] == pytest.approx(
        0.053 + edge + MARGIN
    )  # framed, padded by half the edge


def test_the_svg_holds_the_obstacles_paths():
    root = ET.fromstring(figure_bytes(_spec(obstacle_shapes=CELL), "svg"))
    grey = [e for e in root.iter("{http://www.w3.org/2000/svg}path") if "fill: #d9d9d9" in e.get("style", "")]
    assert len(grey) == 2
    assert not [
        e
        for e in ET.fromstring(figure_bytes(_spec(), "svg")).iter("{http://www.w3.org/2000/svg}path")
        if "fill: #d9d9d9" in e.get("style", "")
    ]


def test_a_label_near_the_right_edge_stays_inside_the_figure():
    fig = draw(_spec(start=(-0.03, 0.0), goal=(0.03, 0.0)))
    texts = {t.get_text(): t for t in fig.axes[0].texts}
    assert texts["start"].get_ha() == "left" and texts["start"].xyann == (4, 4)
    assert texts["goal"].get_ha() == "right" and texts["goal"].xyann == (-4, 4)
    renderer = FigureCanvasAgg(fig).get_renderer()
    width = fig.bbox.width
    for t in texts.values():
        box = t.get_window_extent(renderer)
        assert 0 <= box.x0 and box.x1 <= width


def test_kept_plans_are_named_under_the_map_not_over_it():
    kept = [
        (np.array([[-0.02, 0.0], [0.02, 0.01]]), (220, 40, 40), "#1 reliable · graph · seed 0"),
        (np.array([[-0.02, 0.01], [0.02, 0.02]]), (80, 180, 230), "#2 unreliable · ga · seed 3"),
    ]
    fig = draw(_spec(kept=kept, caption=("a caption",)))
    ax = fig.axes[0]
    assert ax.get_legend() is None  # nothing drawn over the map
    texts = {t.get_text(): t for t in fig.texts}
    assert {"plan", "#1 reliable · graph · seed 0", "#2 unreliable · ga · seed 3"} <= set(texts)
    swatches = [
        ln
        for ln in fig.artists
        if tuple(ln.get_color()) in ((220 / 255, 40 / 255, 40 / 255), (80 / 255, 180 / 255, 230 / 255))
    ]
    assert len(swatches) == 2
    bottom = ax.get_position().y0
    assert all(t.get_position()[1] < bottom for k, t in texts.items() if k.startswith("#"))  # below the map
    assert texts["a caption"].get_position()[1] < texts["#2 unreliable · ga · seed 3"].get_position()[1]
