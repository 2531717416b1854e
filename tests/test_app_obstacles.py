"""The app's Obstacles tab: add, move, resize and remove a fixture; each marks the plan stale and every plan then
keeps the mechanism clear of it (checked by the path's clearance)."""

import numpy as np
import pytest

from rmp.browser import HeadlessPage, wait_connected
from rmp.clearance import clearance
from test_app import _chromium, _wait
from test_app_browser import _canvas_pixel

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


def test_the_task_file_restores_the_obstacles_and_their_handles(app):
    a = app
    assert a.obstacles.add(center=FIXTURE, radius_mm=10.0)
    name, content = a.files.payload("task")
    assert a.obstacles.remove() and not a.session.task.obstacles
    assert a.load_task(name, content)
    assert a.session.task.obstacles.circles[0].center == FIXTURE and len(a.obstacles.handles) == 1


@pytest.mark.e2e
def test_in_the_browser_add_drag_and_remove_an_obstacle_then_plan(app):
    _chromium()
    a = app
    url = f"http://127.0.0.1:{a.server.get_port()}/"
    with HeadlessPage(url, width=1280, height=800) as page:
        wait_connected(page)
        assert _wait(lambda: len(a.server.get_clients()) == 1)
        page.wait_for_timeout(1000)
        page.get_by_role("tab", name="Obstacles").click()
        page.get_by_role("button", name="Add obstacle").click()
        assert _wait(lambda: len(a.session.task.obstacles.circles) == 1, 10)
        page.wait_for_timeout(1500)  # the new handle reaches the browser
        c0 = np.array(a.session.task.obstacles.circles[0].center)
        for _attempt in range(3):  # a drag that starts before the handle is hit-testable is not a drag: again
            h = a.obstacles.handles[0]
            _, box, (u, v) = _canvas_pixel(a, page, np.array([*h.position]))
            page.mouse.move(u, v)
            page.mouse.down()
            page.wait_for_timeout(200)
            for k in range(1, 9):
                page.mouse.move(u + 5 * k, v, steps=3)  # right on screen: +x in the top view
                page.wait_for_timeout(60)
            page.wait_for_timeout(200)
            page.mouse.up()
            if _wait(lambda: a.session.task.obstacles.circles[0].center[0] > c0[0] + 0.005, 5):
                break
        assert a.session.task.obstacles.circles[0].center[0] > c0[0] + 0.005
        assert a.session.task.obstacles.circles[0].center[1] == pytest.approx(c0[1], abs=0.005)
        page.get_by_role("button", name="Remove").click()
        assert _wait(lambda: not a.session.task.obstacles, 10)
        page.get_by_role("tab", name="Plan").click()
        page.get_by_role("button", name="Plan", exact=True).click()
        assert _wait(lambda: a.session.result is not None and not a.session.running, 60)
        assert a.session.result.feasible
