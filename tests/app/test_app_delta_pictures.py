"""The Delta's PNG picture (`rmp.app.spatial_picture`): the 3-D scene from a three-quarter camera that frames the
mechanism, the map's slice, the path and the obstacles, with the legend and caption band under it; from the app's
Download picture and from `app.py --headless --screenshot`. Its SVG is refused in one line."""

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from rmp.app.scene_view import BLUE, ORANGE
from rmp.app.spatial import three_quarter_view
from rmp.app.spatial_picture import ASPECT, spatial_points, spatial_view
from rmp.collision.obstacles import load_obstacles
from rmp.report.browser import HeadlessPage, hide_software_webgl_notice, wait_connected
from rmp.report.scene import View, colormap, project
from tests.app.test_app import ROOT, _chromium, _plan_and_wait, _wait
from tests.app.test_app_delta import DELTA
from tests.conftest import open_app

CONVEYOR = """[[box]]
center = [0.1, 0.1, -0.98]
size = [1.2, 0.3, 0.1]
"""  # docs/obstacles_delta.toml's conveyor alone: 1.2 m along x, under the workspace, clear of the default task


def _obstacles(tmp_path) -> str:
    p = tmp_path / "conveyor.toml"
    p.write_text(CONVEYOR)
    return str(p)


TASK = ["--robot", DELTA, "--start", "-0.2", "0", "-0.8", "--goal", "0.2", "0.1", "-0.8"]


def _count(img, rgb, tol) -> int:
    return int((np.abs(img.reshape(-1, 3).astype(int) - np.array(rgb)).max(axis=1) <= tol).sum())


def _band_has_colorbar(band) -> bool:
    mid = colormap(np.array([0.5]), 0.0, 1.0)[0].astype(int)  # the colorbar's middle colour (viridis)
    return (np.abs(band.reshape(-1, 3).astype(int) - mid).max(axis=1) < 12).sum() > 20


@pytest.mark.parametrize("aspect", [1.0, ASPECT, 2.0])
def test_the_three_quarter_camera_frames_every_corner_of_the_box_centred(aspect):
    lo, hi = np.array([-0.6, -0.4, -1.0]), np.array([0.6, 0.5, 0.1])
    v = three_quarter_view(lo, hi, aspect, margin=0.06)
    view = View(v.position, v.target, (0.0, 0.0, 1.0), v.fov)
    h = 600
    w = int(round(h * aspect))
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    uv = project(corners, view.position, view.wxyz, view.fov, w, h)
    assert (uv >= 0).all() and (uv[:, 0] <= w).all() and (uv[:, 1] <= h).all()
    gap = np.concatenate([uv.min(axis=0), [w, h] - uv.max(axis=0)])
    assert gap.min() == pytest.approx(0.06 * h / 2, abs=1.0)  # tight: the margin, no more, on the fuller axis
    assert abs(gap[0] - gap[2]) < 1.0 and abs(gap[1] - gap[3]) < 1.0  # centred
    assert v.position[2] > v.target[2] and v.position[0] > v.target[0] > v.position[0] - 10  # from above, right


def test_the_delta_pictures_box_holds_the_mechanism_the_slice_the_path_and_the_obstacles(tmp_path):
    with open_app(tmp_path, DELTA) as a:
        a.session.update(obstacles=load_obstacles(_obstacles(tmp_path)))
        r = _plan_and_wait(a)
        pts = spatial_points(a)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        joints = np.asarray(a.view.joints.points, float)
        drawn = a.session.fmap.xy[np.unique(a.session.map_layer(a.map_alpha()[0]).triangles)]  # the slice's nodes
        for p in (joints, r.path.samples.poses, drawn):
            q = np.asarray(p, float)
            assert (q[:, :2] >= lo[:2] - 1e-9).all() and (q[:, :2] <= hi[:2] + 1e-9).all()
        assert lo[0] <= 0.1 - 0.6 + 1e-9 and hi[0] >= 0.1 + 0.6 - 1e-9  # the conveyor, 1.2 m along x
        assert lo[2] <= -0.98 - 0.05 + 1e-9 and hi[2] >= 0.0  # from the conveyor's bottom to the base plane
        view = spatial_view(a, 800, 600)
        uv = project(pts, view.position, view.wxyz, view.fov, 800, 600)
        assert (uv > 0).all() and (uv[:, 0] < 800).all() and (uv[:, 1] < 600).all()


@pytest.mark.e2e
@pytest.mark.slow
def test_the_delta_png_after_a_plan_shows_the_mechanism_and_the_path_over_a_caption_band(tmp_path):
    _chromium()
    with open_app(tmp_path, DELTA) as a:
        r = _plan_and_wait(a)
        assert r.feasible
        url = f"http://127.0.0.1:{a.server.get_port()}/?fixedDpr=1"
        with HeadlessPage(url, width=1280, height=800) as page:
            wait_connected(page)
            assert _wait(lambda: len(a.server.get_clients()) == 1)
            page.wait_for_timeout(2500)  # the scene, the slice's texture and the meshes arrive and draw
            hide_software_webgl_notice(page)
            client = next(iter(a.server.get_clients().values()))
            a.files.pic_format.value = "PNG 2x"
            name, data = a.files.payload("picture", client)
        assert name.endswith("@2x.png")
        out = tmp_path / name
        out.write_bytes(data)
        img = np.asarray(Image.open(out).convert("RGB"))
        w, h = 1600, 1200  # BASE_PX 600 high at 2x, 4:3
        assert img.shape[1] == w and img.shape[0] > h + 100  # the render, then the band
        render, band = img[:h], img[h:]
        assert _band_has_colorbar(band) and (band < 80).all(axis=-1).sum() > 200  # colorbar and caption text
        assert _count(render, BLUE, 40) > 50  # the upper arms
        assert _count(render, ORANGE, 40) > 50  # the platform
        assert _count(render, (0, 0, 0), 40) > 30  # the path's black underlay (and the grid's labels)
        assert len(np.unique(render.reshape(-1, 3), axis=0)) > 50  # the map's slice in many colours
        # the path where the camera puts it: most sample points show its white line and black underlay nearby
        view = spatial_view(a, w, h)
        pts = r.path.samples.poses[:: max(1, len(r.path.samples.poses) // 20)]
        uv = project(np.asarray(pts, float), view.position, view.wxyz, view.fov, w, h)
        seen = []
        for u, v in np.round(uv).astype(int):
            win = render[max(v - 6, 0) : v + 7, max(u - 6, 0) : u + 7]
            seen.append(_count(win, (255, 255, 255), 30) > 0 and _count(win, (0, 0, 0), 40) > 0)
        assert np.mean(seen) > 0.7, seen


@pytest.mark.e2e
@pytest.mark.slow
def test_the_headless_delta_screenshot_writes_a_png_and_refuses_an_svg(tmp_path):
    _chromium()
    out = tmp_path / "delta.png"
    args = [sys.executable, "app.py", "--headless", *TASK, "--obstacles", _obstacles(tmp_path)]
    args += ["--out", str(tmp_path / "o")]
    shot = [*args, "--screenshot", str(out), "--width", "640", "--height", "480", "--browser", "/usr/bin/chromium"]
    r = subprocess.run(shot, cwd=ROOT, capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stderr
    img = np.asarray(Image.open(out).convert("RGB"))
    assert img.shape[1] == 640 and img.shape[0] > 480 + 50
    render, band = img[:480], img[480:]
    assert _band_has_colorbar(band)
    assert _count(render, BLUE, 40) > 20 and _count(render, ORANGE, 40) > 20
    assert _count(render, (0, 0, 0), 40) > 50  # the path's black underlay
    svg = tmp_path / "delta.svg"
    r = subprocess.run([*args, "--screenshot", str(svg)], cwd=ROOT, capture_output=True, text=True, timeout=120)
    err = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(err) == 1 and "spatial robot" in err[0] and "planar map" in err[0], r.stderr
    assert not svg.exists()
