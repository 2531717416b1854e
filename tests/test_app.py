"""The viser app: its wiring without a browser, then end to end in headless Chromium (marker e2e)."""

import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import viser

import app as rmp_app
from rmp.browser import HeadlessPage, find_chromium, wait_connected
from rmp.errors import RmpError
from rmp.scene import TOP_VIEW, colormap, project

ROOT = Path(__file__).resolve().parent.parent
TASK = ["--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/6"]


@pytest.fixture()
def running_app(tmp_path):
    server = viser.ViserServer(host="127.0.0.1", port=rmp_app.free_port(), verbose=False)
    session = rmp_app.make_session("first-order", str(tmp_path / "out"))
    a = rmp_app.App(server, session)
    yield a
    session.stop()
    server.stop()


def _long_run(a):
    a.planner.value = "ga"
    a.g_max.value = 5_000_000
    a.stall.value = 1.0


def _wait(cond, timeout=20.0):
    t = time.monotonic()
    while time.monotonic() - t < timeout:
        if cond():
            return True
        time.sleep(0.02)
    return False


# -- wiring, no browser ------------------------------------------------------------------------
def test_plan_twice_does_not_start_a_second_run_and_stop_keeps_the_best(running_app):
    a = running_app
    _long_run(a)
    assert a.session.task.settings.max_generations == 5_000_000  # the GUI number reached the session
    assert a.plan()
    assert _wait(lambda: a.session.snapshot().progress is not None)
    first = a.session._thread
    assert not a.plan() and a.session._thread is first and "already running" in a.status.content
    time.sleep(0.3)
    a.stop()
    assert not a.session.running
    assert _wait(lambda: a.session.result is not None)
    assert a.session.result.stopped_by == "cancelled" and "stopped by" not in a.status.content
    assert _wait(lambda: "cancelled" in a.status.content)
    assert len(a.plot.data[0]) >= 2 and a.path.visible and not a.json_btn.disabled


def test_convergence_streams_at_least_five_times_a_second(running_app):
    a = running_app
    _long_run(a)
    pushes = []
    push = a.push
    a.push = lambda: (pushes.append(time.monotonic()), push())
    assert a.plan()
    time.sleep(1.5)
    a.stop()
    during = [t for t in pushes if t <= pushes[0] + 1.0]
    assert len(during) >= 5
    assert len(a.plot.data[0]) >= 5 and np.all(np.diff(a.plot.data[0]) > 0)


def test_invalid_handle_disables_plan_and_says_why(running_app):
    a = running_app
    a.handles["goal"].position = (0.5, 0.5, rmp_app.Z_HANDLE)
    a._handle_moved("goal")(None)
    assert a.session.task.goal == (0.5, 0.5)
    assert tuple(a.goal_in.value) == (0.5, 0.5)
    assert a.plan_btn.disabled and "outside the workspace" in a.status.content
    assert a.dots["goal"].color == rmp_app.RED and "outside" in a.labels["goal"].text
    assert not a.plan()
    a.goal_in.value = (0.14, -0.18)  # typing a valid goal moves the handle back
    assert np.allclose(a.handles["goal"].position[:2], (0.14, -0.18))
    assert not a.plan_btn.disabled and a.dots["goal"].color == rmp_app.GREEN


def test_alpha_slider_switches_map_and_reliable_cicn(running_app):
    a = running_app
    before = a.map_flat.image.copy()
    a.alpha.value = 0
    assert a.session.task.alpha == 0.0
    assert "0.1742" in a.thresholds.content and "alpha = 0 deg" in a.legend_note.content
    assert a.map_flat.image.shape != before.shape or not np.array_equal(a.map_flat.image, before)
    a.field.value = "conditioning"
    assert "ICN" in a.legend_note.content
    a.height.value = True
    assert a.map_height is not None and not a.map_flat.visible
    a.height.value = False
    assert a.map_height is None and a.map_flat.visible


def test_app_cli_errors_are_one_line(tmp_path):
    def run(*args, env=None):
        r = subprocess.run([sys.executable, "app.py", *args], cwd=ROOT, capture_output=True, text=True, timeout=120,
                           env={**os.environ, **(env or {})})
        return r.returncode, r.stderr.strip()

    code, err = run("--headless", "--start", "0.5", "0.5", "pi/6", "--goal", "0.14", "-0.18", "pi/6",
                    "--json", str(tmp_path / "x.json"))
    assert code == 2 and "outside the workspace" in err and len(err.splitlines()) == 1 and "Traceback" not in err
    code, err = run("--port", "70000")
    assert code == 2 and "70000" in err
    code, err = run("--headless", *TASK, "--json", str(tmp_path / "x.json"), env={"RMP_ASSETS": str(tmp_path)})
    assert code == 2 and "map file not found" in err and len(err.splitlines()) == 1
    code, err = run("--headless", *TASK)
    assert code == 2 and "--screenshot" in err


# -- end to end, in headless Chromium ---------------------------------------------------------
def _chromium():
    try:
        return find_chromium()
    except RmpError as exc:
        if os.environ.get("CI"):
            pytest.fail(f"e2e tests need Chromium in CI: {exc}")
        pytest.skip(str(exc))


@pytest.fixture()
def page(running_app):
    _chromium()
    url = f"http://127.0.0.1:{running_app.server.get_port()}/"
    with HeadlessPage(url, width=1280, height=800) as pg:
        wait_connected(pg)
        assert _wait(lambda: len(running_app.server.get_clients()) == 1)
        pg.wait_for_timeout(1000)
        yield pg


def _render(a, page, w=600, h=600):
    return rmp_app.render_view(a.server, page, TOP_VIEW, w, h)


@pytest.mark.e2e
def test_page_connects_and_canvas_renders(running_app, page):
    img = _render(running_app, page)
    assert img.shape == (600, 600, 3)
    drawn = (np.abs(img.astype(int) - 255).sum(-1) > 30).mean()
    assert drawn > 0.15  # the map and the mechanism cover a good part of the view
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 20  # and in many colours, not a flat fill
    assert page.get_by_role("button", name="Plan", exact=True).count() == 1


@pytest.mark.e2e
def test_dragging_the_start_handle_moves_the_task_and_the_mechanism(running_app, page):
    a = running_app
    client = next(iter(a.server.get_clients().values()))
    cam = client.camera
    box = page.locator("canvas").first.bounding_box()
    h = a.handles["start"]
    p0 = np.array(h.position)
    # grab the gizmo's x arrow (it points along +x from the handle) and pull it to the right
    u, v = project(np.array([p0 + [0.045, 0.0, 0.0]]), cam.position, cam.wxyz, cam.fov, box["width"], box["height"])[0]
    page.mouse.move(box["x"] + u, box["y"] + v)
    page.mouse.down()
    for k in range(1, 11):
        page.mouse.move(box["x"] + u + 6 * k, box["y"] + v, steps=2)
        page.wait_for_timeout(30)
    page.mouse.up()
    assert _wait(lambda: a.session.task.start[0] > p0[0] + 0.02, 5)
    x, y = a.session.task.start
    assert y == pytest.approx(p0[1], abs=1e-9)  # restricted to the arrow's axis, in the plane
    assert h.position[2] == pytest.approx(p0[2])
    platform = a.joints.points[6:9, :2].astype(float).mean(0)  # C_1..C_3 surround the platform centre
    assert np.allclose(platform, (x, y), atol=1e-3)
    assert np.allclose(a.start_in.value, (round(x, 4), round(y, 4)))


@pytest.mark.e2e
def test_map_colors_match_the_colormap(running_app, page):
    a = running_app
    for node in [*a.links, a.joints, *a.handles.values()]:
        node.visible = False
    fmap = a.session.fmap
    k = fmap.alpha_index(a.session.task.alpha)
    pf = fmap.p_f()[k]
    xy = fmap.xy
    # cells deep inside a uniform region (every node within 1 cm has the same colour bin)
    near = lambda i: np.hypot(*(xy - xy[i]).T) < 0.01  # noqa: E731
    inside = fmap.in_workspace[k]
    high = next(i for i in np.argsort(-pf) if inside[i] and pf[i] > 0.99 and (pf[near(i)] > 0.99).all()
                and inside[near(i)].all())
    low = next(i for i in np.argsort(np.hypot(*xy.T)) if inside[i] and (pf[near(i)] < 1e-3).all()
               and inside[near(i)].all())
    img = _render(a, page)
    uv = project(np.column_stack([xy[[high, low]], np.zeros(2)]), TOP_VIEW.position, TOP_VIEW.wxyz, TOP_VIEW.fov,
                 600, 600)
    for (u, v), i in zip(uv, (high, low)):
        got = img[int(v) - 1:int(v) + 2, int(u) - 1:int(u) + 2].reshape(-1, 3).mean(0)
        want = colormap([pf[i]], 0.0, 1.0)[0]
        assert np.abs(got - want).max() <= 8, (i, pf[i], got, want)


@pytest.mark.e2e
def test_clicking_plan_grows_the_convergence_plot_and_draws_the_path(running_app, page):
    a = running_app
    a.planner.value = "ga"
    a.g_max.value = 4000
    page.get_by_role("button", name="Plan", exact=True).click()
    assert _wait(lambda: a.session.result is not None, 30)
    assert _wait(lambda: "Done" in a.status.content)
    gens, costs = a.plot.data
    assert len(gens) > 10 and np.all(np.diff(costs) >= 0)
    page.get_by_text("Done:").first.wait_for(timeout=10_000)
    assert page.get_by_text("Done:").count() == 1
    img = _render(a, page)
    for node in (a.path, a.path_under, a.waypoints):
        node.visible = False
    page.wait_for_timeout(500)
    without = _render(a, page)
    changed = np.abs(img.astype(int) - without.astype(int)).max(axis=-1) > 60
    assert changed.sum() > 100  # the path is on screen


@pytest.mark.e2e
def test_stop_in_the_browser_ends_the_run_promptly(running_app, page):
    a = running_app
    _long_run(a)
    page.get_by_role("button", name="Plan", exact=True).click()
    assert _wait(lambda: a.session.snapshot().progress is not None)
    time.sleep(0.5)
    page.get_by_role("button", name="Stop", exact=True).click()
    assert _wait(lambda: a.session._cancel.is_set(), 5)  # the click reached the server
    t = time.monotonic()
    assert _wait(lambda: not a.session.running, 5)
    assert time.monotonic() - t < 0.5
    assert _wait(lambda: a.session.result is not None) and a.session.result.stopped_by == "cancelled"


@pytest.mark.e2e
def test_screenshot_export_renders_through_the_client(running_app, page, tmp_path):
    a = running_app
    client = next(iter(a.server.get_clients().values()))
    page.wait_for_timeout(1500)  # as a user would: the scene has arrived and been drawn
    p1 = a.screenshot(client, width=400, height=300)
    p2 = a.screenshot(client, width=400, height=300)
    from PIL import Image

    img = np.asarray(Image.open(p1).convert("RGB"))
    assert img.shape[1] == 400 and img.shape[0] > 300 and img.std() > 10  # the render, then legend and caption
    band = img[300:].reshape(-1, 3).astype(int)
    mid = colormap(np.array([0.5]), 0.0, 1.0)[0].astype(int)  # the colorbar is drawn in the band below the render
    assert (np.abs(band - mid).max(axis=1) < 12).sum() > 20
    assert p1 != p2 and p1.parent == a.session.out_dir and str(p2.name) in a.export_msg.content


@pytest.mark.e2e
def test_two_tabs_see_the_same_state(running_app, page):
    a = running_app
    second = page.context.new_page()
    second.goto(page.url)
    wait_connected(second)
    assert _wait(lambda: len(a.server.get_clients()) == 2)
    a.g_max.value = 2000
    a.plan()
    assert _wait(lambda: a.session.result is not None)
    for pg in (page, second):
        pg.get_by_text("Done:").wait_for(timeout=10_000)
    second.close()


@pytest.mark.e2e
def test_headless_screenshot_json_and_html(tmp_path):
    _chromium()
    out = tmp_path / "shot.png"
    args = [sys.executable, "app.py", "--headless", *TASK, "--generations", "2000", "--screenshot", str(out),
            "--width", "640", "--height", "480", "--json", str(tmp_path / "plan.json"),
            "--export-html", str(tmp_path / "scene.html"), "--out", str(tmp_path / "o")]
    r = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stderr
    from PIL import Image

    img = np.asarray(Image.open(out).convert("RGB"))
    assert img.shape[1] == 640 and img.shape[0] > 480  # the render, then legend and caption below it
    assert img.std() > 20 and len(np.unique(img.reshape(-1, 3), axis=0)) > 50  # not blank
    render = img[:480]
    for edge in (render[:3], render[-3:], render[:, :3], render[:, -3:]):  # framed: a white margin all round
        assert (edge.min(axis=-1) > 240).mean() > 0.97
    plan = json.loads((tmp_path / "plan.json").read_text())
    for key in ("strategy", "seed", "start", "goal", "waypoints", "icn", "p_f", "estimator", "mean_icn", "mean_p_f",
                "cost", "generations", "stopped_by", "history", "cicn", "reliable_cicn", "elapsed_s"):
        assert key in plan
    assert plan["start"] == pytest.approx([-0.045, 0.215, math.pi / 6])
    assert "<html" in (tmp_path / "scene.html").read_text()[:2000].lower()
    before = out.read_bytes()
    r = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "exists" in r.stderr and out.read_bytes() == before


def test_risk_along_the_path_is_drawn_and_a_changed_task_marks_the_plan_stale(running_app):
    """The paper's method on task 1 (seed 0) crosses a singularity between waypoints: the app shows where."""
    a = running_app
    a.planner.value = "ga"
    a.check.value = "waypoints"
    assert a.session.task.settings.check == "waypoints"
    assert a.plan()
    assert _wait(lambda: not a.session.running and a.session.result is not None, 30)
    assert _wait(lambda: "not reliable along the path" in a.status.content)
    r = a.session.result
    assert a.risk.visible and len(a.risk.points) > 10  # the stretches above EPS
    assert a.worst.visible and "P_F 100 %" in a.worst_label.text
    assert "Segments (whole motion)" in a.table.content and f"{r.path.min_icn:.4f}" in a.table.content
    a.verify()
    assert "P_F(path) by Monte Carlo" in a.table.content and a.session.path_report.mc.p_f_path > 0.5
    a.start_in.value = (-0.04, 0.21)  # the task changes: the old plan is stale
    assert _wait(lambda: a._stale)
    assert "Stale" in a.table.content and tuple(a.path.color) == rmp_app.STALE and not a.risk.visible


@pytest.mark.e2e
def test_stop_is_done_within_a_second_with_five_tabs_open(running_app, page):
    a = running_app
    _long_run(a)
    url = f"http://127.0.0.1:{a.server.get_port()}/?fixedDpr=1"
    tabs = [page.context.new_page() for _ in range(4)]
    for t in tabs:
        t.goto(url)
        wait_connected(t)
    assert _wait(lambda: len(a.server.get_clients()) == 5)
    page.get_by_role("button", name="Plan", exact=True).click()
    assert _wait(lambda: a.session.snapshot().progress is not None)
    time.sleep(2.0)  # a long history has built up and streams to five tabs
    tabs[2].get_by_role("button", name="Stop", exact=True).click()
    assert _wait(lambda: a.session._cancel.is_set(), 5)  # the click reached the server
    t = time.monotonic()
    assert _wait(lambda: "Done" in a.status.content, 5)
    assert time.monotonic() - t < 1.0
    assert len(a.plot.data[0]) <= 2100  # compacted, whatever the generation count


def test_export_errors_show_in_the_panel(tmp_path):
    (tmp_path / "afile").write_text("x")
    server = viser.ViserServer(host="127.0.0.1", port=rmp_app.free_port(), verbose=False)
    try:
        a = rmp_app.App(server, rmp_app.make_session("first-order", str(tmp_path / "afile" / "out")))
        a._export(lambda: a.session.export_png(np.zeros((4, 4, 3), np.uint8)))  # the folder is what fails
        assert "Export failed" in a.export_msg.content and "afile" in a.export_msg.content
    finally:
        server.stop()


def test_endpoint_labels_grow_away_from_the_panel(running_app):
    a = running_app
    a.goal_in.value = (0.15, -0.1)
    a.start_in.value = (-0.05, 0.1)
    assert a.labels["goal"].anchor == "bottom-right" and a.labels["start"].anchor == "bottom-left"


def test_graph_planner_is_the_default_and_plans_a_reliable_motion(running_app):
    a = running_app
    assert a.planner.value == "graph" and a.session.task.planner == "graph"
    assert a.plan()
    assert _wait(lambda: not a.session.running and a.session.result is not None, 30)
    r = a.session.result
    assert r.planner == "graph" and r.feasible and "reliable along the whole path" in a.status.content
    assert "lattice bound" in a.status.content and a.progress.value == 100.0
