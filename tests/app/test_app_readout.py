"""The map readout (issue 23, point 3): the values at a clicked point are those the map draws there, the ray from
the camera meets the map where the user pointed, and a refused upload's toast says so (one message)."""

import time

import numpy as np
import pytest
from matplotlib.tri import LinearTriInterpolator, Triangulation
from PIL import Image

from rmp.app.hover import parse_report, pixel_ray, quat_matrix
from rmp.app.readout import on_plane, reading_text
from rmp.maps.layer import MapReading, read_layer, stored_layer
from rmp.reliability.intervals import clopper_pearson
from rmp.report.browser import wait_connected
from tests.waiting import app_page, wait_until


def _wait(cond, timeout=30.0):
    return wait_until(cond, timeout)


@pytest.fixture(scope="module")
def paper_map():
    from rmp.io.assets import load_paper_map

    return load_paper_map()


@pytest.mark.slow
def test_read_layer_is_the_linear_interpolation_the_texture_draws(paper_map):
    f = paper_map
    layer = stored_layer(f, 1)
    tri = layer.triangles
    rng = np.random.default_rng(5)
    pts = rng.uniform(f.xy.min(0), f.xy.max(0), size=(300, 2))
    icn_ref = LinearTriInterpolator(Triangulation(f.xy[:, 0], f.xy[:, 1], tri), layer.icn)(pts[:, 0], pts[:, 1])
    pf_ref = LinearTriInterpolator(Triangulation(f.xy[:, 0], f.xy[:, 1], tri), layer.p_f)(pts[:, 0], pts[:, 1])
    n_in = 0
    for (x, y), ci, cp in zip(pts, icn_ref, pf_ref):
        r = read_layer(f, layer, x, y)
        if np.ma.is_masked(ci):
            assert r is None  # the map draws nothing there
            continue
        n_in += 1
        assert r.icn == pytest.approx(float(ci), abs=1e-9) and r.p_f == pytest.approx(float(cp), abs=1e-9)
        assert r.source == "map" and r.alpha == f.alphas[1] and r.n_samples == 40_000
    assert 100 < n_in < 300  # both inside and outside were tried


def test_read_layer_at_a_node_and_far_away(paper_map):
    f = paper_map
    layer = stored_layer(f, 2)
    node = int(layer.triangles[len(layer.triangles) // 3, 0])
    r = read_layer(f, layer, *f.xy[node])
    assert r.icn == pytest.approx(layer.icn[node], abs=1e-12) and r.p_f == pytest.approx(layer.p_f[node], abs=1e-12)
    assert read_layer(f, layer, 5.0, 5.0) is None and read_layer(f, layer, float("nan"), 0.0) is None


def test_on_plane_meets_the_map_where_the_ray_points():
    assert on_plane((0.1, -0.2, 1.0), (0.0, 0.0, -1.0)) == pytest.approx((0.1, -0.2))
    assert on_plane((0.0, 0.0, 2.0), (0.5, 0.25, -1.0)) == pytest.approx((1.0, 0.5))
    assert on_plane((0.0, 0.0, 1.0), (1.0, 0.0, 0.0)) is None  # parallel
    assert on_plane((0.0, 0.0, 1.0), (0.0, 0.0, 1.0)) is None  # away from the map


def test_pixel_ray_of_a_camera_looking_down_and_of_a_turned_one():
    down = (0.0, 1.0, 0.0, 0.0)  # 180 deg about x: camera +z (forward) is world -z, camera +y (down) is world -y
    assert np.allclose(quat_matrix(down) @ [0, 0, 1], [0, 0, -1]) and np.allclose(
        quat_matrix(down) @ [0, 1, 0], [0, -1, 0]
    )
    o, d = pixel_ray((0.1, 0.2, 3.0), down, np.radians(15), 1.5, 0.5, 0.5)
    assert np.allclose(o, (0.1, 0.2, 3.0)) and np.allclose(d, (0, 0, -1))
    # the right edge of the image at mid height: tan(fov / 2) * aspect to the right per unit forward
    _, d = pixel_ray((0, 0, 3.0), down, np.radians(15), 1.5, 1.0, 0.5)
    assert d[0] / -d[2] == pytest.approx(np.tan(np.radians(7.5)) * 1.5) and d[1] == pytest.approx(0.0)
    _, d = pixel_ray((0, 0, 3.0), down, np.radians(15), 1.5, 0.5, 0.0)  # top edge: +y in the world
    assert d[1] / -d[2] == pytest.approx(np.tan(np.radians(7.5))) and d[0] == pytest.approx(0.0)
    rng = np.random.default_rng(2)
    q = rng.normal(size=4)
    R = quat_matrix(q)
    assert np.allclose(R @ R.T, np.eye(3)) and np.linalg.det(R) == pytest.approx(1.0)
    _, d = pixel_ray((0, 0, 0), q, 0.5, 1.0, 0.5, 0.5)
    assert np.allclose(d, R[:, 2])  # the image centre looks along the camera's +z


def test_parse_report_takes_only_a_point_of_the_canvas():
    assert parse_report("0.25000,0.75000") == (0.25, 0.75)
    for bad in ("out", "", "1.5,0.5", "a,b", "0.1,0.2,0.3", "nan,0.5", "rmp"):
        assert parse_report(bad) is None


def test_reading_text_states_a_zero_count_as_its_bound():
    r = MapReading(x=0.01, y=-0.02, alpha=np.radians(15), icn=0.5, p_f=0.0, source="map", n_samples=40_000)
    line = reading_text(r, 0.01, -0.02, r.alpha, "the stored map (Monte Carlo)")
    bound = 100 * clopper_pearson(0, 40_000)[1]
    assert "x 10.0 mm, y -20.0 mm, α 15°" in line and "ICN 0.5000" in line
    assert f"< {bound:.2g}" in line and "(0 of 40,000 robots)" in line and "0 %" not in line.replace("(95 %", "")
    est = MapReading(x=0, y=0, alpha=0.1, icn=0.6, p_f=0.0, source="estimator", n_samples=None)
    assert "P̄_F < 1e-9 %" in reading_text(est, 0, 0, 0.1, "the first-order estimator")
    some = MapReading(x=0, y=0, alpha=0.0, icn=0.2, p_f=0.0123, source="map", n_samples=40_000)
    assert "P̄_F 1.23 %" in reading_text(some, 0, 0, 0.0, "x")
    assert "nothing drawn there" in reading_text(None, 0.3, 0.3, 0.0, "x")


@pytest.mark.slow
def test_the_probe_reads_the_shown_map_and_follows_its_alpha(app):
    a = app
    x, y = 0.0, 0.0
    line = a.probe.read(x, y)
    alpha, _ = a.map_alpha()
    r = read_layer(a.fmap, a.session.map_layer(alpha), x, y)
    assert f"ICN {r.icn:.4f}" in line and a.probe.text.content == line and a.probe.dot.visible
    assert tuple(a.probe.dot.position[:2]) == (x, y)
    a.task_tab.alpha_start.value = 0.0  # the start's alpha: the map (and the readout) follow it
    a._follow("start")
    r0 = read_layer(a.fmap, a.session.map_layer(0.0), x, y)
    assert "α 0°" in a.probe.text.content and f"ICN {r0.icn:.4f}" in a.probe.text.content
    assert r0.icn != pytest.approx(r.icn, abs=1e-4)


def _settled(read, timeout: float = 10.0):
    """The value of read() once it has stayed the same for 0.5 s (polled every 0.1 s)."""
    t, last, since = time.monotonic(), read(), time.monotonic()
    while time.monotonic() - t < timeout:
        time.sleep(0.1)
        now = read()
        if now != last:
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= 0.5:
            return now
    raise AssertionError(f"{read} did not settle in {timeout} s")


def _readout_xy(text: str) -> tuple[float, float]:
    part = text.split("Map at x ")[1]
    x = float(part.split(" mm")[0])
    y = float(part.split("y ")[1].split(" mm")[0])
    return x, y


@pytest.mark.e2e
@pytest.mark.slow
def test_hover_and_click_read_the_map_and_a_refused_upload_has_one_toast(app, tmp_path):
    a = app
    with app_page(a) as page:
        canvas = page.locator("canvas").first
        box = canvas.bounding_box()
        cx, cy = box["x"] + 0.5 * box["width"], box["y"] + 0.55 * box["height"]
        page.mouse.click(cx, cy)
        assert _wait(lambda: "Map at x" in a.probe.text.content, 10)
        _settled(lambda: a.probe.point)  # the hover reports on the way there, then the click
        x0, y0 = _readout_xy(a.probe.text.content)
        page.mouse.click(cx + 60, cy + 40)  # right and down on the screen: +x and -y in the top view
        _settled(lambda: a.probe.point)  # the hover reports on the way there, then the click
        x1, y1 = _readout_xy(a.probe.text.content)
        assert x1 > x0 + 10 and y1 < y0 - 5  # mm
        assert abs((x1 - x0) / 60 - (y0 - y1) / 40) < 0.1 * (x1 - x0) / 60  # one scale both ways (top view)
        alpha, _ = a.map_alpha()
        r = read_layer(a.fmap, a.session.map_layer(alpha), *a.probe.point)
        assert (
            r is not None
            and f"ICN {r.icn:.4f}" in a.probe.text.content
            and np.allclose(a.probe.point, (x1 / 1000, y1 / 1000), atol=6e-5)
        )
        # hover: the readout follows the pointer with no button held, to the point a click there reads
        mm_px = (x1 - x0) / 60
        page.mouse.move(cx - 100, cy - 60, steps=4)
        assert _wait(
            lambda: (
                abs(1000 * a.probe.point[0] - (x0 - 100 * mm_px)) < 3.0
                and abs(1000 * a.probe.point[1] - (y0 + 60 * mm_px)) < 3.0
            ),
            10,
        ), a.probe.point
        hovered = a.probe.point
        assert a.probe.hover.input.value != ""  # the script reported
        page.mouse.click(cx - 100, cy - 60)
        _settled(lambda: a.probe.point)  # the hover reports on the way there, then the click
        assert np.allclose(
            a.probe.point, hovered, atol=1.5e-3
        )  # [m]: the click there reads the same point (1 px ~ 1 mm)
        bridge = page.get_by_text("Map pointer")
        assert bridge.count() == 0 or not bridge.first.is_visible()  # the script's input is hidden
        page.screenshot(path=str(tmp_path / "hover.png"))
        shot = np.asarray(Image.open(tmp_path / "hover.png").convert("RGB")).astype(int)
        pale_yellow = (shot[..., 0] > 215) & (shot[..., 1] > 215) & (shot[..., 2] > 110) & (shot[..., 2] < 160)
        assert pale_yellow.sum() < 1000  # no hover highlight (234, 232, 135) drawn across a clickable map node
        # a refused upload: viser's "uploaded successfully" toast becomes ours
        page.get_by_role("tab", name="Task").click()  # the pointer leaves the 3D view for the panel
        assert _wait(lambda: not a.probe.dot.visible and "the last reading" in a.probe.text.content, 10)
        page.locator("input[type=file]").set_input_files(
            files=[{"name": "bad.json", "mimeType": "application/json", "buffer": b"{oops"}]
        )
        page.get_by_text("bad.json not loaded").wait_for(timeout=60_000)
        page.wait_for_timeout(1200)
        assert page.get_by_text("bad.json not loaded").count() == 1
        assert page.get_by_text("File uploaded successfully").count() == 0
        assert a.task_tab.load_msg.content.startswith("**Not loaded:**")
        # a tab opened later finds the script's input by its label (its value is a report by then) and hovers too
        other = page.context.new_page()
        other.goto(page.url)
        wait_connected(other)
        other.wait_for_timeout(1500)
        before = a.probe.point
        other.mouse.move(cx + 120, cy - 150, steps=3)
        assert _wait(lambda: a.probe.point != before and a.probe.point[1] > before[1] + 0.05, 10), a.probe.point
        assert all(not e.is_visible() for e in other.get_by_text("Map pointer").all())
