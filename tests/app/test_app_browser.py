"""The app in a real browser (Debian chromium, headless): what a person sees and does. The tests without a browser
are in test_app.py, whose fixtures and helpers these share."""

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from rmp.app.headless import render_view
from rmp.app.scene_view import BLUE, GREEN, GREY, ORANGE, Z_HANDLE
from rmp.report.browser import HeadlessPage, wait_connected
from rmp.report.scene import TOP_VIEW, colormap, project
from tests.app.test_app import ROOT, TASK, _chromium, _long_run, _plan_and_wait, _turning_plan, _wait  # noqa: F401
from tests.waiting import BROWSER_WAIT_MS


@pytest.fixture()
def page(running_app):
    _chromium()
    url = f"http://127.0.0.1:{running_app.server.get_port()}/"
    with HeadlessPage(url, width=1280, height=800) as pg:
        pg.context.set_default_timeout(BROWSER_WAIT_MS)
        wait_connected(pg)
        assert _wait(lambda: len(running_app.server.get_clients()) == 1)
        pg.wait_for_timeout(1000)
        yield pg


def _render(a, page, w=600, h=600):
    return render_view(a.server, page, TOP_VIEW, w, h)


@pytest.mark.e2e
@pytest.mark.slow
def test_page_connects_and_canvas_renders(running_app, page):
    img = _render(running_app, page)
    assert img.shape == (600, 600, 3)
    drawn = (np.abs(img.astype(int) - 255).sum(-1) > 30).mean()
    assert drawn > 0.15  # the map and the mechanism cover a good part of the view
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 20  # and in many colours, not a flat fill
    assert page.get_by_role("button", name="Plan", exact=True).count() == 1


def _canvas_pixel(a, page, xyz):
    """(client, canvas box, pixel (u, v) in the page) of a world point in the first tab's current view."""
    client = next(iter(a.server.get_clients().values()))
    cam = client.camera
    box = page.locator("canvas").first.bounding_box()
    u, v = project(np.array([xyz]), cam.position, cam.wxyz, cam.fov, box["width"], box["height"])[0]
    return cam, box, (box["x"] + u, box["y"] + v)


def _uniform_cells(fmap, k):
    """Map nodes deep inside a high-P_F (yellow) and a low-P_F (purple) region at alpha index k."""
    pf, xy, inside = fmap.p_f()[k], fmap.xy, fmap.in_workspace[k]
    near = lambda i: np.hypot(*(xy - xy[i]).T) < 0.01  # noqa: E731
    high = next(
        i
        for i in np.argsort(-pf)
        if inside[i] and pf[i] > 0.99 and (pf[near(i)] > 0.99).all() and inside[near(i)].all()
    )
    low = next(
        i for i in np.argsort(np.hypot(*xy.T)) if inside[i] and (pf[near(i)] < 1e-3).all() and inside[near(i)].all()
    )
    return high, low


@pytest.mark.e2e
@pytest.mark.slow
def test_handles_drag_in_the_plane_one_to_one_and_stay_visible_over_every_map_colour(running_app, page):
    """The plane square sits on the endpoint; one drag moves both coordinates, with the cursor, in the top view;
    its black and white rim shows over the yellow and the purple ends of the map."""
    a = running_app
    h = a.view.handles["start"]
    p0 = np.array(h.position)
    cam, box, (u, v) = _canvas_pixel(a, page, p0)  # the square's centre is the endpoint
    from rmp.report.annotate import top_view_scale

    assert top_view_scale(cam.position, cam.look_at, cam.fov, box["height"]) is not None  # the default view: top-down
    m_per_px = 2 * (cam.position[2] - p0[2]) * math.tan(cam.fov / 2) / box["height"]  # at the handle's height
    page.mouse.move(u, v)
    page.mouse.down()
    for k in range(1, 11):
        page.mouse.move(u + 6 * k, v - 4 * k, steps=2)  # right and up on screen: +x and +y in the top view
        page.wait_for_timeout(30)
    page.mouse.up()
    assert _wait(
        lambda: np.allclose(
            a.view.handles["start"].position[:2],
            p0[:2] + m_per_px * np.array([60, 40]),
            rtol=0,
            atol=0.02 * 60 * m_per_px,
        ),
        5,
    )
    assert _wait(lambda: a.session.task.start == tuple(float(c) for c in h.position[:2]), 5)
    x, y = a.session.task.start
    assert x - p0[0] == pytest.approx(60 * m_per_px, rel=0.02)  # one to one: 60 px right is 60 px of metres
    assert y - p0[1] == pytest.approx(40 * m_per_px, rel=0.02)
    assert h.position[2] == pytest.approx(p0[2])  # in the plane
    platform = a.view.joints.points[6:9, :2].astype(float).mean(0)  # C_1..C_3 surround the platform centre
    assert np.allclose(platform, (x, y), atol=1e-3)
    assert np.allclose(a.task_tab.start_in.value, (1000 * x, 1000 * y))  # the typed fields follow
    fmap = a.session.fmap
    high, low = _uniform_cells(fmap, fmap.alpha_index(a.session.task.alpha))
    a.task_tab.start_in.value = tuple(1000 * float(c) for c in fmap.xy[high])  # typed coordinates move the handles
    a.task_tab.goal_in.value = tuple(1000 * float(c) for c in fmap.xy[low])
    page.mouse.move(box["x"] + 5, box["y"] + 5)  # the pointer leaves the square (it is drawn yellow while hovered)
    img = _render(a, page)
    f = 300 / math.tan(TOP_VIEW.fov / 2)  # px per metre at distance 1 (the 600 px render)
    for name, i in (("start", high), ("goal", low)):
        assert np.allclose(a.view.handles[name].position[:2], fmap.xy[i])
        u, v = project(np.array([[*fmap.xy[i], Z_HANDLE]]), TOP_VIEW.position, TOP_VIEW.wxyz, TOP_VIEW.fov, 600, 600)[0]
        half = int(0.6 * 0.0225 * f / (1 - Z_HANDLE)) + 2  # a little more than half the square
        win = img[int(v) - half : int(v) + half + 1, int(u) - half : int(u) + half + 1].reshape(-1, 3).astype(int)
        black, white = (win.max(axis=1) < 50).sum(), (win.min(axis=1) > 200).sum()
        blue = ((win[:, 2] > win[:, 0] + 80) & (win[:, 2] > 150)).sum()
        assert black > 15 and white > 15 and blue > 30, (name, black, white, blue)


@pytest.mark.e2e
@pytest.mark.slow
def test_map_colors_match_the_colormap(running_app, page):
    a = running_app
    for node in [*a.view.links, a.view.joints, *a.view.handles.values()]:
        node.visible = False
    fmap = a.session.fmap
    k = fmap.alpha_index(a.session.task.alpha)
    pf = fmap.p_f()[k]
    xy = fmap.xy
    high, low = _uniform_cells(fmap, k)  # cells deep inside a uniform region (every node within 1 cm alike)
    img = _render(a, page)
    uv = project(
        np.column_stack([xy[[high, low]], np.zeros(2)]), TOP_VIEW.position, TOP_VIEW.wxyz, TOP_VIEW.fov, 600, 600
    )
    for (u, v), i in zip(uv, (high, low)):
        got = img[int(v) - 1 : int(v) + 2, int(u) - 1 : int(u) + 2].reshape(-1, 3).mean(0)
        want = colormap([pf[i]], 0.0, 1.0)[0]
        assert np.abs(got - want).max() <= 8, (i, pf[i], got, want)


@pytest.mark.e2e
@pytest.mark.slow
def test_clicking_plan_grows_the_convergence_plot_and_draws_the_path(running_app, page):
    a = running_app
    a.task_tab.planner.value = "ga"
    a.task_tab.g_max.value = 4000
    page.get_by_role("button", name="Plan", exact=True).click()
    assert _wait(lambda: a.session.result is not None, 30)
    assert _wait(lambda: "Done" in a.run.status.content)
    gens, costs = a.run.plot.data
    assert len(gens) > 10 and np.all(np.diff(costs) >= 0)
    page.get_by_text("Done:").first.wait_for(timeout=60_000)
    assert page.get_by_text("Done:").count() == 1
    img = _render(a, page)
    for node in (a.view.path, a.view.path_under, a.view.waypoints):
        node.visible = False
    page.wait_for_timeout(500)
    without = _render(a, page)
    changed = np.abs(img.astype(int) - without.astype(int)).max(axis=-1) > 60
    assert changed.sum() > 100  # the path is on screen


@pytest.mark.e2e
@pytest.mark.slow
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
@pytest.mark.slow
def test_screenshot_export_renders_through_the_client(running_app, page, tmp_path):
    a = running_app
    client = next(iter(a.server.get_clients().values()))
    page.wait_for_timeout(1500)  # as a user would: the scene has arrived and been drawn
    p1 = a.files.screenshot(client, width=400, height=300)
    p2 = a.files.screenshot(client, width=400, height=300)
    from PIL import Image

    img = np.asarray(Image.open(p1).convert("RGB"))
    assert img.shape[1] == 400 and img.shape[0] > 300 and img.std() > 10  # the render, then legend and caption
    band = img[300:].reshape(-1, 3).astype(int)
    mid = colormap(np.array([0.5]), 0.0, 1.0)[0].astype(int)  # the colorbar is drawn in the band below the render
    assert (np.abs(band - mid).max(axis=1) < 12).sum() > 20
    assert p1 != p2 and p1.parent == a.session.out_dir and str(p2.name) in a.files.export_msg.content


@pytest.mark.e2e
@pytest.mark.slow
def test_two_tabs_see_the_same_state(running_app, page):
    a = running_app
    second = page.context.new_page()
    second.goto(page.url)
    wait_connected(second)
    assert _wait(lambda: len(a.server.get_clients()) == 2)
    a.task_tab.g_max.value = 2000
    a.plan()
    assert _wait(lambda: a.session.result is not None)
    for pg in (page, second):
        pg.get_by_text("Done:").wait_for(timeout=60_000)
    second.close()


@pytest.mark.e2e
@pytest.mark.slow
def test_headless_screenshot_json_and_html(tmp_path):
    _chromium()
    out = tmp_path / "shot.png"
    args = [
        sys.executable,
        "app.py",
        "--headless",
        *TASK,
        "--screenshot",
        str(out),
        "--width",
        "640",
        "--height",
        "480",
        "--json",
        str(tmp_path / "plan.json"),
        "--export-html",
        str(tmp_path / "scene.html"),
        "--out",
        str(tmp_path / "o"),
    ]
    r = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stderr
    from PIL import Image

    img = np.asarray(Image.open(out).convert("RGB"))
    assert img.shape[1] == 640 and img.shape[0] > 480  # the render, then legend and caption below it
    assert img.std() > 20 and len(np.unique(img.reshape(-1, 3), axis=0)) > 50  # not blank
    render = img[:480]
    for edge in (render[:, :3], render[:, -3:]):  # cropped with a white margin (the aspect is wider than the box)
        assert (edge.min(axis=-1) > 240).mean() > 0.97
    # nothing drawn is cut: no joint, link, platform outline or handle colour touches the render's border (task 1's
    # top joint sits 426 mm up, far above the map; its outlines run below the map's bottom right)
    border = np.concatenate(
        [
            render[:2].reshape(-1, 3),
            render[-2:].reshape(-1, 3),
            render[:, :2].reshape(-1, 3),
            render[:, -2:].reshape(-1, 3),
        ]
    ).astype(int)
    for rgb in (BLUE, ORANGE, GREEN, GREY):
        assert not (np.abs(border - rgb).sum(-1) < 60).any(), rgb
    assert (np.abs(render.astype(int) - BLUE).sum(-1) < 60).any()  # the mechanism is in the picture
    plan = json.loads((tmp_path / "plan.json").read_text())
    for key in (
        "strategy",
        "seed",
        "start",
        "goal",
        "waypoints",
        "icn",
        "p_f",
        "estimator",
        "mean_icn",
        "mean_p_f",
        "cost",
        "generations",
        "stopped_by",
        "history",
        "cicn",
        "reliable_cicn",
        "elapsed_s",
    ):
        assert key in plan
    assert plan["start"] == pytest.approx([-0.045, 0.215, math.pi / 6])
    assert "<html" in (tmp_path / "scene.html").read_text()[:2000].lower()
    before = out.read_bytes()
    r = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "exists" in r.stderr and out.read_bytes() == before


@pytest.mark.e2e
@pytest.mark.slow
def test_stop_is_done_within_a_second_with_five_tabs_open(running_app, page):
    a = running_app
    _long_run(a)
    url = f"http://127.0.0.1:{a.server.get_port()}/?fixedDpr=1"
    tabs = [page.context.new_page() for _ in range(4)]
    for t in tabs:
        # the other tabs smaller than the first: five software-rendered (SwiftShader) canvases at 1280x800 on a busy
        # 2-core machine can starve a tab's page for minutes, which measures the test machine, not the app
        t.set_viewport_size({"width": 960, "height": 540})
        t.goto(url)
        wait_connected(t)
    assert _wait(lambda: len(a.server.get_clients()) == 5)
    page.get_by_role("button", name="Plan", exact=True).click()
    assert _wait(lambda: a.session.snapshot().progress is not None)
    time.sleep(2.0)  # a long history has built up and streams to five tabs
    tabs[2].bring_to_front()  # as a user does: the tab they click Stop in is the one in front
    # a background tab of five on a busy 2-core machine may take long to repaint: the click waits for the button (the
    # second that matters is measured below, from the click reaching the server to Done)
    tabs[2].get_by_role("button", name="Stop", exact=True).click(timeout=120_000)
    assert _wait(lambda: a.session._cancel.is_set(), 5)  # the click reached the server
    t = time.monotonic()
    assert _wait(lambda: "Done" in a.run.status.content, 5)
    assert time.monotonic() - t < 1.0
    assert len(a.run.plot.data[0]) <= 2100  # compacted, whatever the generation count


@pytest.mark.e2e
@pytest.mark.slow
def test_keep_two_plans_and_see_two_rows(running_app, page):
    a = running_app
    page.get_by_role("button", name="Plan", exact=True).click()
    assert _wait(lambda: not a.session.running and a.session.result is not None and not a.compare.keep_btn.disabled, 30)
    page.get_by_role("tab", name="Compare").click()
    page.get_by_role("button", name="Keep plan").click()
    assert _wait(lambda: len(a.book.plans) == 1, 10)
    a.task_tab.strategy.value = "unreliable"
    page.get_by_role("button", name="Plan", exact=True).click()
    assert _wait(
        lambda: (
            not a.session.running
            and a.session.result is not None
            and a.session.result.strategy == "unreliable"
            and not a.compare.keep_btn.disabled
        ),
        30,
    )
    page.get_by_role("button", name="Keep plan").click()
    assert _wait(lambda: len(a.book.plans) == 2, 10)
    rows = page.locator("table.rmp-plans tr")
    rows.nth(2).wait_for(timeout=60_000)
    assert rows.count() == 3  # the header and two plans, side by side
    assert "reliable" in rows.nth(1).inner_text() and "unreliable" in rows.nth(2).inner_text()
    page.get_by_role("button", name="Hide").first.click()  # #1's row of buttons
    assert _wait(lambda: not a.book.get(1).visible, 5)
    page.get_by_role("button", name="Remove", exact=True).nth(1).click()  # #2's
    assert _wait(lambda: [p.number for p in a.book.plans] == [1], 5)
    assert _wait(lambda: page.locator("table.rmp-plans tr").count() == 2, 5)


@pytest.mark.e2e
@pytest.mark.slow
def test_download_arrives_in_the_browser_and_its_upload_restores_the_task_and_path(running_app, page, tmp_path):
    a = running_app
    r = _plan_and_wait(a)
    page.get_by_role("tab", name="Files").click()
    with page.expect_download(timeout=60_000) as info:
        page.get_by_role("button", name="Download plan (JSON)").click()
    dl = info.value
    saved = tmp_path / dl.suggested_filename
    dl.save_as(saved)
    plan = json.loads(saved.read_text())
    assert dl.suggested_filename == "plan_reliable_graph_seed0.json"
    assert np.allclose(plan["waypoints"], r.waypoints) and plan["planner"] == "graph"
    with page.expect_download(timeout=60_000) as info:
        page.get_by_role("button", name="Download trajectory (CSV)").click()
    assert Path(info.value.path()).read_text().startswith("s_m,x_m,y_m,alpha_rad,theta_1_rad")
    a.files.pic_format.value = "PNG 2x"
    with page.expect_download(timeout=60_000) as info:
        page.get_by_role("button", name="Download picture").click()
    from PIL import Image

    pic = np.asarray(Image.open(info.value.path()).convert("RGB"))
    assert info.value.suggested_filename.endswith("@2x.png")
    assert pic.shape[0] > 1200 + 80 and pic.std() > 20  # the 2x render (600 px at 1x), then legend and caption
    a.task_tab.start_in.value = (-40.0, 210.0)  # another task, another strategy
    a.task_tab.strategy.value = "unreliable"
    assert a.session.task.start == (-0.04, 0.21)
    page.get_by_role("tab", name="Task").click()
    upload = page.locator("input[type=file]")
    upload.set_input_files(files=[{"name": "bad.json", "mimeType": "application/json", "buffer": b"{oops"}])
    page.get_by_text("Not loaded:").wait_for(timeout=60_000)  # one line in the panel, nothing else changed
    assert a.session.task.start == (-0.04, 0.21)
    upload.set_input_files(str(saved))
    assert _wait(lambda: a.session.task.start == (-0.045, 0.215) and a.session.task.strategy == "reliable", 10)
    page.get_by_text(f"Loaded {saved.name}").wait_for(timeout=60_000)  # the panel says what was loaded
    assert np.allclose(a.session.result.waypoints, r.waypoints) and a.session.result.feasible
    assert tuple(a.task_tab.start_in.value) == (-45.0, 215.0) and a.task_tab.strategy.value == "reliable"
    assert np.allclose(a.view.handles["start"].position[:2], (-0.045, 0.215)) and a.view.path.visible


@pytest.mark.e2e
@pytest.mark.slow
def test_plan_stop_progress_and_plot_are_visible_together_at_1400x900(running_app, page):
    a = running_app
    page.set_viewport_size({"width": 1400, "height": 900})
    _long_run(a)
    page.get_by_role("button", name="Plan", exact=True).click()
    assert _wait(lambda: a.session.snapshot().progress is not None)
    assert _wait(lambda: len(a.run.plot.data[0]) > 3)
    page.wait_for_timeout(500)
    boxes = {
        "plan": page.get_by_role("button", name="Plan", exact=True).bounding_box(),
        "stop": page.get_by_role("button", name="Stop", exact=True).bounding_box(),
        "progress": page.locator(".mantine-Progress-root").first.bounding_box(),
        "plot": page.locator(".uplot").first.bounding_box(),
    }
    a.stop()
    for name, b in boxes.items():
        assert b is not None and b["width"] > 20 and b["height"] > 3, name
        assert 0 <= b["x"] and b["x"] + b["width"] <= 1400 and 0 <= b["y"] and b["y"] + b["height"] <= 900, (name, b)
    assert boxes["plot"]["height"] > 150  # a plot, not a sliver


@pytest.mark.e2e
@pytest.mark.slow
def test_turning_plan_on_screen_shows_the_platforms_and_the_map_at_the_scrubbed_alpha(running_app, page):
    a = running_app
    _turning_plan(a)
    img = _render(a, page)
    a.view.platforms.visible = False
    page.wait_for_timeout(500)
    without = _render(a, page)
    assert (np.abs(img.astype(int) - without.astype(int)).max(axis=-1) > 60).sum() > 100  # the outlines show
    for node in [*a.view.links, a.view.joints, a.view.path, a.view.path_under, a.view.waypoints, a.view.worst]:
        node.visible = False  # the map alone
    page.wait_for_timeout(500)
    at_goal = _render(a, page)
    a.run.scrub.value = 25.0  # between 30 and 20 deg: the estimator's map at the scrubbed alpha
    alpha = a.map_alpha()[0]
    assert math.radians(20.0) < alpha < math.pi / 6 and "scrubbed" in a.map_tab.legend_note.content
    page.wait_for_timeout(500)
    scrubbed = _render(a, page)
    assert (np.abs(scrubbed.astype(int) - at_goal.astype(int)).max(axis=-1) > 30).sum() > 200  # another map
    layer = a.session.map_layer(alpha)
    xy, pf = a.session.fmap.xy, layer.p_f
    near = lambda i: np.hypot(*(xy - xy[i]).T) < 0.01  # noqa: E731
    low = next(
        i for i in np.argsort(np.hypot(*xy.T)) if layer.in_workspace[near(i)].all() and (pf[near(i)] < 1e-3).all()
    )
    u, v = project(np.array([[*xy[low], 0.0]]), TOP_VIEW.position, TOP_VIEW.wxyz, TOP_VIEW.fov, 600, 600)[0]
    got = scrubbed[int(v) - 1 : int(v) + 2, int(u) - 1 : int(u) + 2].reshape(-1, 3).mean(0)
    assert np.abs(got - colormap([pf[low]], 0.0, 1.0)[0]).max() <= 8  # the colormap's colour, unlit
