"""The app on the example Delta in a real browser (Debian chromium, headless): the goal dragged up along its z
arrow and typed, a plan, and the path, the mechanism and the map's slice seen in the render (pixel checks)."""

import numpy as np
import pytest

from rmp.app.headless import render_view
from rmp.app.scene_view import BLUE, ORANGE
from rmp.report.browser import HeadlessPage, hide_software_webgl_notice, wait_connected
from rmp.report.scene import View, project
from tests.app.test_app import _chromium, _plan_and_wait, _wait
from tests.app.test_app_delta import DELTA
from tests.conftest import open_app
from tests.waiting import BROWSER_WAIT_MS, wait_until

W = H = 600


def _view(a) -> View:
    v = a.view.view3
    return View(position=v.position, target=v.target, up=(0.0, 0.0, 1.0), fov=v.fov)


def _pixels(view, points) -> np.ndarray:
    return project(np.asarray(points, float).reshape(-1, 3), view.position, view.wxyz, view.fov, W, H)


def _near(img, uv, rgb, half=4, tol=40) -> int:
    """How many pixels within `half` px of `uv` are within `tol` of colour `rgb`."""
    u, v = int(round(uv[0])), int(round(uv[1]))
    win = img[max(v - half, 0) : v + half + 1, max(u - half, 0) : u + half + 1].reshape(-1, 3).astype(int)
    return int((np.abs(win - np.array(rgb)).max(axis=1) <= tol).sum())


def _on_screen(a, page, xyz):
    """The page pixel of a world point in the first tab's current view."""
    client = next(iter(a.server.get_clients().values()))
    cam = client.camera
    box = page.locator("canvas").first.bounding_box()
    u, v = project(np.array([xyz]), cam.position, cam.wxyz, cam.fov, box["width"], box["height"])[0]
    return box["x"] + u, box["y"] + v


@pytest.mark.e2e
@pytest.mark.slow
def test_delta_goal_dragged_and_typed_then_planned_shows_path_and_mechanism(tmp_path):
    _chromium()
    with open_app(tmp_path, DELTA) as a:
        url = f"http://127.0.0.1:{a.server.get_port()}/"
        with HeadlessPage(url, width=1280, height=800) as page:
            page.context.set_default_timeout(BROWSER_WAIT_MS)
            wait_connected(page)
            assert _wait(lambda: len(a.server.get_clients()) == 1)
            page.wait_for_timeout(1500)
            hide_software_webgl_notice(page)
            view = _view(a)
            img = render_view(a.server, page, view, W, H)
            # the mechanism at the start: its upper arms blue, its platform orange, each where the IK puts it
            j = np.asarray(a.view.joints.points, float)
            arms = _pixels(view, 0.5 * (j[0:3] + j[3:6]))
            assert sum(_near(img, uv, BLUE) > 0 for uv in arms) >= 2, arms
            plat = _pixels(view, j[6:9].mean(axis=0))
            assert _near(img, plat[0], ORANGE, half=6) > 0
            assert len(np.unique(img.reshape(-1, 3), axis=0)) > 50  # the map's slice in many colours

            # drag the goal's z arrow up on screen: the goal rises
            g = np.array(a.view.handles["goal"].position, float)
            z0 = g[2]
            arrow = g + np.array([0.0, 0.0, 0.13])  # on the z arrow (the control is 0.2 m across)
            u, v = _on_screen(a, page, arrow)
            page.mouse.move(u, v)
            page.mouse.down()
            for k in range(1, 11):
                page.mouse.move(u, v - 4 * k, steps=2)
                page.wait_for_timeout(30)
            page.mouse.up()
            dragged = wait_until(lambda: a.session.task.alpha_goal > z0 + 0.005, 5)
            # and type the goal's x in the panel (the Task tab)
            page.get_by_role("tab", name="Task").click()
            goal_x = page.locator(f'[id="{a.task_tab.goal_in._impl.uuid}"]')  # viser: the first input has the uuid
            goal_x.click()
            goal_x.press("Control+a")
            goal_x.press_sequentially("120", delay=40)
            goal_x.press("Enter")
            assert wait_until(lambda: a.session.task.goal[0] == pytest.approx(0.12), 10)
            assert np.allclose(a.view.handles["goal"].position[0], 0.12)
            assert dragged, (z0, a.session.task.alpha_goal)  # the drag moved it in z
            r = _plan_and_wait(a)
            assert r.feasible
            page.mouse.move(5, 5)
            img = render_view(a.server, page, view, W, H)
            # the path: white on black, along its whole length (most sample points show white or black nearby)
            pts = r.path.samples.poses[:: max(1, len(r.path.samples.poses) // 20)]
            seen = [
                (_near(img, uv, (255, 255, 255), 3, 30) + _near(img, uv, (0, 0, 0), 3, 40)) > 0
                for uv in _pixels(view, pts)
            ]
            assert np.mean(seen) > 0.7, seen
            # the 3-D mechanism still drawn at the start
            j = np.asarray(a.view.joints.points, float)
            assert sum(_near(img, uv, BLUE) > 0 for uv in _pixels(view, 0.5 * (j[0:3] + j[3:6]))) >= 2
            # the Obstacles tab adds a sphere from the browser: a solid mesh and a 3-D handle at the task's middle
            page.get_by_role("tab", name="Obstacles").click()
            page.get_by_role("button", name="Add sphere").click()
            assert wait_until(lambda: a.view.stale, 10)  # the plan was made without it
            assert len(a.session.task.obstacles.spheres) == 1
            assert a.obstacle_view.mesh is not None and len(a.obstacles.handles) == 1
