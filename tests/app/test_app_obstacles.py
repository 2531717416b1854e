"""The app's Obstacles tab: add, move, resize and remove a fixture (a circle or a box; a file's polygon moves); each
marks the plan stale and every plan then keeps the mechanism clear of it (checked by the path's clearance)."""

import json
from types import SimpleNamespace

import numpy as np
import pytest

from rmp.app.panels.obstacles import box_problem
from rmp.collision.clearance import clearance
from rmp.report.browser import HeadlessPage, wait_connected
from tests.app.test_app import _chromium, _wait
from tests.app.test_app_browser import _canvas_pixel
from tests.waiting import BROWSER_WAIT_MS

FIXTURE = (-0.095, 0.03)  # on the obstacle-free plan of paper task 1 (tests/data/obstacles_task1.toml)


def _plan(a):
    assert a.plan()
    assert _wait(lambda: not a.session.running and a.session.result is not None, 60)
    return a.session.result


def _min_clearance(a, r):
    pts = np.concatenate([np.linspace(p, q, 200) for p, q in zip(r.waypoints[:-1], r.waypoints[1:])])
    return float(clearance(a.session.m, pts, a.session.task.obstacles, a.session.robot.link_radius).value.min())


def test_add_resize_move_remove_and_plan_around(app):
    a = app
    free = _plan(a)
    assert a.obstacles.add(center=FIXTURE, radius_mm=10.0)
    ob = a.session.task.obstacles
    assert len(ob.circles) == 1 and ob.circles[0].center == FIXTURE and ob.circles[0].radius == pytest.approx(0.010)
    assert a.view.stale and a.obstacle_view.mesh is not None and len(a.obstacles.handles) == 1
    assert _min_clearance(a, free) < 0  # the old plan drives a link through it
    detour = _plan(a)
    assert detour.path_length > free.path_length + 0.01 and _min_clearance(a, detour) > 0
    assert a.obstacles.set_radius(20.0) and a.session.task.obstacles.circles[0].radius == pytest.approx(0.02)
    assert a.view.stale
    assert a.obstacles.move(0, (0.3, 0.3)) and a.session.task.obstacles.circles[0].center == (0.3, 0.3)
    assert not a.obstacles.set_radius(-3.0) and "radius" in a.obstacles.msg.content  # refused in one line
    assert a.obstacles.remove() and not a.session.task.obstacles and a.obstacle_view.mesh is None
    assert a.obstacles.handles == [] and a.obstacles.remove_btn.disabled


def test_a_radius_out_of_range_is_refused_with_no_circle_selected(app):
    a = app
    assert a.obstacles.pick.value == "(none)"
    for bad in (0.1, 900.0):
        a.obstacles.radius.value = bad  # typed for the next Add obstacle
        why = f"radius = {bad:g} mm is outside [0.5, 500] mm"
        assert a.obstacles.msg.content == f"**Not applied:** {why}" and a.obstacles.radius.value == bad
        assert not a.obstacles.add(center=FIXTURE) and not a.session.task.obstacles  # nothing added
        assert a.obstacles.msg.content == f"**Not added:** {why}"
        assert not a.obstacles.add(center=FIXTURE, radius_mm=bad) and not a.session.task.obstacles
    a.obstacles.radius.value = 12.25
    assert a.obstacles.msg.content == ""
    assert a.obstacles.add(center=FIXTURE) and a.session.task.obstacles.circles[0].radius == pytest.approx(0.01225)


def test_the_browser_takes_four_decimals_in_every_size_field(app):
    """viser takes an input's decimals from its initial value and step (0.5: one) unless `precision` is set."""
    ob = app.obstacles
    assert [w.precision for w in (ob.radius, ob.width, ob.height, ob.rotation)] == [4, 4, 4, 4]


def test_box_sizes_are_checked_as_every_typed_number_is():
    assert box_problem(40.0, 20.0, 0.0) is None
    assert box_problem("abc", 20.0, 0.0) == "width must be a number, got 'abc'"  # as `Range` words it
    assert box_problem(40.0, 0.2, 0.0) == "height = 0.2 mm is outside [0.5, 400] mm"
    assert box_problem(40.0, 20.0, 180.5) == "rotation = 180.5 deg is outside [-180, 180] deg"


def test_the_task_file_restores_the_obstacles_and_their_handles(app):
    a = app
    assert a.obstacles.add(center=FIXTURE, radius_mm=10.0)
    name, content = a.files.payload("task")
    assert a.obstacles.remove() and not a.session.task.obstacles
    assert a.load_task(name, content)
    assert a.session.task.obstacles.circles[0].center == FIXTURE and len(a.obstacles.handles) == 1


def _drop(handle, xy):
    """What a drag of `handle` to `xy` [m] does: the browser sets its position, then the drag ends."""
    handle.position = (*xy, handle.position[2])
    for cb in list(handle._impl_aux.update_cb):
        cb(SimpleNamespace(phase="end"))


def _corners(center, half_x, half_y):
    """An axis-aligned box's corners [m] (worked by hand, no rmp code), sorted for comparing as a set."""
    x, y = center
    return sorted(
        [(x - half_x, y - half_y), (x + half_x, y - half_y), (x + half_x, y + half_y), (x - half_x, y + half_y)]
    )


def test_add_a_box_plan_around_it_resize_rotate_and_drag_it(app):
    a = app
    free = _plan(a)
    assert a.obstacles.add_box(center=FIXTURE)  # the default 40 x 20 mm, axis-aligned
    ob = a.session.task.obstacles
    assert len(ob.polygons) == 1 and not ob.circles and a.obstacles.pick.value == "polygon 1 (box)"
    assert np.allclose(sorted(ob.polygons[0].points), _corners(FIXTURE, 0.02, 0.01), atol=1e-15)
    assert a.view.stale and a.obstacle_view.mesh is not None and len(a.obstacles.handles) == 1
    assert np.allclose(a.obstacles.handles[0].position[:2], FIXTURE)  # its square sits at its centroid
    assert _min_clearance(a, free) < 0  # the old plan drives a link through it
    detour = _plan(a)
    assert detour.feasible and detour.obstacles == ob
    assert detour.path.clearance.min > 0 and _min_clearance(a, detour) > 0
    assert json.loads(a.session.plan_json())["obstacles"] == ob.to_dict()  # the export carries the box

    a.obstacles.width.value = 30.0  # typed in the panel
    assert np.allclose(sorted(a.session.task.obstacles.polygons[0].points), _corners(FIXTURE, 0.015, 0.01), atol=1e-15)
    assert a.view.stale and "30 x 20 mm" in a.obstacles.msg.content
    a.obstacles.rotation.value = 90.0  # about its center: the 30 mm side now runs along y
    assert np.allclose(sorted(a.session.task.obstacles.polygons[0].points), _corners(FIXTURE, 0.01, 0.015), atol=1e-15)
    assert a.obstacles.set_box(height_mm=10.0, rotation_deg=30.0)
    c, s = np.cos(np.radians(30.0)), np.sin(np.radians(30.0))
    want = [
        (FIXTURE[0] + c * u - s * v, FIXTURE[1] + s * u + c * v)
        for u, v in ((-0.015, -0.005), (0.015, -0.005), (0.015, 0.005), (-0.015, 0.005))
    ]
    assert np.allclose(a.session.task.obstacles.polygons[0].points, want, atol=1e-15)
    assert (a.obstacles.width.value, a.obstacles.height.value, a.obstacles.rotation.value) == (30.0, 10.0, 30.0)

    before = a.session.task.obstacles
    for field, bad, why in (
        (a.obstacles.width, -3.0, "width = -3 mm is outside [0.5, 400] mm"),
        (a.obstacles.height, 1000.0, "height = 1000 mm is outside [0.5, 400] mm"),
        (a.obstacles.rotation, 270.0, "rotation = 270 deg is outside [-180, 180] deg"),
    ):
        field.value = bad
        assert a.session.task.obstacles == before and field.value == bad  # refused, never clamped
        assert a.obstacles.msg.content == f"**Not applied:** {why}; polygon 1 stays as it was"

    a.obstacles.width.value, a.obstacles.height.value, a.obstacles.rotation.value = 30.0, 10.0, 30.0
    pts = np.array(a.session.task.obstacles.polygons[0].points)
    _drop(a.obstacles.handles[0], (FIXTURE[0] + 0.05, FIXTURE[1] - 0.02))
    moved = np.array(a.session.task.obstacles.polygons[0].points)
    assert np.allclose(moved - pts, (0.05, -0.02), atol=1e-15) and a.view.stale
    assert np.allclose(a.obstacles.handles[0].position[:2], (FIXTURE[0] + 0.05, FIXTURE[1] - 0.02))


def test_a_task_file_restores_an_edited_box_exactly(app):
    a = app
    assert a.obstacles.add_box(center=FIXTURE, width_mm=25.0, height_mm=12.5, rotation_deg=-37.0)
    _drop(a.obstacles.handles[0], (0.01, 0.02))
    box = a.session.task.obstacles
    name, content = a.files.payload("task")
    assert a.obstacles.remove() and not a.session.task.obstacles
    assert a.load_task(name, content)
    assert a.session.task.obstacles == box and len(a.obstacles.handles) == 1
    assert a.obstacles.pick.value == "polygon 1 (box)" and a.obstacles.rotation.value == pytest.approx(-37.0)


ELL = [[-0.11, 0.02], [-0.08, 0.02], [-0.08, 0.03], [-0.1, 0.03], [-0.1, 0.05], [-0.11, 0.05]]  # 6 points


def test_a_file_polygon_that_is_no_rectangle_translates_and_keeps_its_shape(app):
    a = app
    task = json.loads(a.files.payload("task")[1])
    task["obstacles"] = {"polygon": [{"points": ELL}], "circle": [{"center": [0.2, 0.2], "radius": 0.01}]}
    assert a.load_task("cell.json", json.dumps(task).encode())
    a.obstacles.pick.value = "polygon 1 (6 points)"
    o = a.obstacles
    assert o.width.disabled and o.height.disabled and o.rotation.disabled
    assert o.shape_note.content.startswith("Polygon 1 is not a rectangle (6 points): drag its square to move it")
    assert not o.set_box(width_mm=30.0) and a.session.task.obstacles.polygons[0].points == tuple(map(tuple, ELL))
    h = o.handles[1]  # circles first
    c0 = np.array(h.position[:2])
    # its square at the centroid: 3 parts of 30 x 10 mm at (-95, 25) mm and 2 of 10 x 20 mm at (-105, 40) mm
    assert np.allclose(c0, ((3 * -0.095 + 2 * -0.105) / 5, (3 * 0.025 + 2 * 0.04) / 5), atol=1e-15)
    _drop(h, tuple(c0 + (0.04, 0.015)))
    moved = np.array(a.session.task.obstacles.polygons[0].points)
    assert np.allclose(moved - np.array(ELL), (0.04, 0.015), atol=1e-15)  # every point by the handle's move
    assert a.session.task.obstacles.circles[0].center == (0.2, 0.2)  # the others stay
    assert o.pick.value == "polygon 1 (6 points)" and o.width.disabled


def _drag_right(a, page, k, moved) -> None:
    """Drag obstacle k's square 40 px right in the browser until `moved()` (a drag that starts before the handle is
    hit-testable is not a drag: up to 3 tries)."""
    for _attempt in range(3):
        h = a.obstacles.handles[k]
        _, _box, (u, v) = _canvas_pixel(a, page, np.array([*h.position]))
        page.mouse.move(u, v)
        page.mouse.down()
        page.wait_for_timeout(200)
        for step in range(1, 9):
            page.mouse.move(u + 5 * step, v, steps=3)  # right on screen: +x in the top view
            page.wait_for_timeout(60)
        page.wait_for_timeout(200)
        page.mouse.up()
        if _wait(moved, 5):
            return


@pytest.mark.e2e
@pytest.mark.slow
def test_in_the_browser_add_drag_and_remove_an_obstacle_then_plan(app):
    _chromium()
    a = app
    url = f"http://127.0.0.1:{a.server.get_port()}/"
    with HeadlessPage(url, width=1280, height=800) as page:
        page.context.set_default_timeout(BROWSER_WAIT_MS)
        wait_connected(page)
        assert _wait(lambda: len(a.server.get_clients()) == 1)
        page.wait_for_timeout(1000)
        page.get_by_role("tab", name="Obstacles").click()
        page.get_by_role("button", name="Add obstacle").click()
        assert _wait(lambda: len(a.session.task.obstacles.circles) == 1, 10)
        page.wait_for_timeout(1500)  # the new handle reaches the browser
        c0 = np.array(a.session.task.obstacles.circles[0].center)
        _drag_right(a, page, 0, lambda: a.session.task.obstacles.circles[0].center[0] > c0[0] + 0.005)
        assert a.session.task.obstacles.circles[0].center[0] > c0[0] + 0.005
        assert a.session.task.obstacles.circles[0].center[1] == pytest.approx(c0[1], abs=0.005)
        page.get_by_role("button", name="Remove").click()
        assert _wait(lambda: not a.session.task.obstacles, 10)
        page.get_by_role("tab", name="Plan").click()
        page.get_by_role("button", name="Plan", exact=True).click()
        assert _wait(lambda: a.session.result is not None and not a.session.running, 60)
        assert a.session.result.feasible


@pytest.mark.e2e
@pytest.mark.slow
def test_in_the_browser_add_a_box_type_its_width_and_drag_it(app):
    _chromium()
    a = app
    with HeadlessPage(f"http://127.0.0.1:{a.server.get_port()}/", width=1400, height=900) as page:
        page.context.set_default_timeout(BROWSER_WAIT_MS)
        wait_connected(page)
        assert _wait(lambda: len(a.server.get_clients()) == 1)
        page.wait_for_timeout(1000)
        page.get_by_role("tab", name="Obstacles").click()
        page.get_by_role("button", name="Add box").click()
        assert _wait(lambda: len(a.session.task.obstacles.polygons) == 1, 10)
        width = page.get_by_label("Width [mm]")
        width.fill("30")
        width.press("Enter")
        side = lambda: np.ptp(np.array(a.session.task.obstacles.polygons[0].points)[:, 0])  # noqa: E731
        assert _wait(lambda: side() == pytest.approx(0.03), 10), a.obstacles.msg.content
        width.fill("-3")
        width.press("Enter")
        assert _wait(lambda: "Not applied" in a.obstacles.msg.content, 10)
        assert side() == pytest.approx(0.03) and width.input_value() == "-3"  # refused, not clamped
        page.wait_for_timeout(1500)  # the box's handle reaches the browser
        p0 = np.array(a.session.task.obstacles.polygons[0].points)
        moved = lambda: np.array(a.session.task.obstacles.polygons[0].points)[0, 0] > p0[0, 0] + 0.005  # noqa: E731
        _drag_right(a, page, 0, moved)
        d = np.array(a.session.task.obstacles.polygons[0].points) - p0
        assert d[0, 0] > 0.005 and np.allclose(d, d[0], atol=1e-12)  # the whole box, by one move
        assert abs(d[0, 1]) < 0.005


def test_an_obstacle_on_an_endpoint_disables_plan_with_the_reason_and_added_ones_do_not_pile_up(running_app):
    a = running_app
    ob = a.obstacles
    assert ob.add() and ob.add() and ob.add_box()
    centers = [c.center for c in ob.obstacles.circles] + [tuple(np.mean(ob.obstacles.polygons[0].points, axis=0))]
    gaps = [np.hypot(*np.subtract(p, q)) for i, p in enumerate(centers) for q in centers[i + 1 :]]
    assert min(gaps) > 0.03  # [m] side by side, not on top of each other
    goal = a.session.task.goal
    assert ob.add(center=goal, radius_mm=10.0)  # on the goal's platform
    assert a.run.plan_btn.disabled and "goal is in collision" in a.run.status.content
    assert " m, alpha" not in a.run.status.content and "mm" in a.run.status.content  # the GUI's units
