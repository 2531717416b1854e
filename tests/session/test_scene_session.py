"""The app's library side without a browser: scene geometry, map meshes and textures, the session."""

import json
import math
import time

import numpy as np
import pytest

from rmp.arch import path_valid
from rmp.arch.rrr3.model import PAPER, icn, in_workspace
from rmp.io.assets import load_estimator, load_paper_map
from rmp.report.mapstyle import FIELD_CMAP
from rmp.report.scene import (
    TOP_VIEW,
    base_triangle,
    colorbar_image,
    colormap,
    look_at_wxyz,
    map_mesh,
    map_texture,
    mechanism,
    project,
)
from rmp.session.planner_session import PlannerSession, unique_path


@pytest.fixture(scope="module")
def fmap():
    return load_paper_map()


@pytest.fixture()
def session(fmap, tmp_path):
    return PlannerSession(PAPER, fmap, load_estimator("first-order", PAPER, cicn=fmap.cicn), tmp_path / "out")


def test_mechanism_links_have_the_link_lengths():
    mech = mechanism(PAPER, (0.03, -0.02, 0.2))
    assert mech.ok
    np.testing.assert_allclose(np.linalg.norm(mech.B - mech.A, axis=1), PAPER.l1, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(mech.C - mech.B, axis=1), PAPER.l2, atol=1e-12)
    seg = mech.link_segments()
    side = np.linalg.norm(seg[6:, 1] - seg[6:, 0], axis=1)
    np.testing.assert_allclose(side, math.sqrt(3) * PAPER.h, atol=1e-12)  # the platform triangle
    np.testing.assert_allclose(
        np.linalg.norm(base_triangle(PAPER)[:, 1] - base_triangle(PAPER)[:, 0], axis=1),
        math.sqrt(3) * PAPER.a,
        atol=1e-12,
    )
    assert not mechanism(PAPER, (0.5, 0.5, 0.0)).ok


@pytest.mark.parametrize("field", ["failure", "conditioning"])
def test_map_mesh_covers_only_the_workspace_with_colormap_colors(fmap, field):
    k = fmap.alpha_index(math.pi / 6)
    mesh = map_mesh(fmap, k, field)
    centroids = mesh.vertices[mesh.faces].mean(axis=1)
    poses = np.column_stack([centroids[:, :2], np.full(len(centroids), fmap.alphas[k])])
    # faces join workspace nodes; at 5 mm a face centroid may graze an edge, but never a hole's middle
    assert in_workspace(PAPER, poses).mean() > 0.995
    values, vmin, vmax = fmap.display_field(k, field)
    node = np.array([np.argmin(np.abs(fmap.xy - v[:2]).sum(1)) for v in mesh.vertices[:50]])
    np.testing.assert_array_equal(
        mesh.visual.vertex_colors[:50, :3], colormap(values[node], vmin, vmax, FIELD_CMAP[field])
    )  # danger yellow on both
    tall = map_mesh(fmap, k, field, height=0.05)
    np.testing.assert_allclose(
        tall.vertices[:, 2], 0.05 * values[np.unique(fmap.inside_triangles(k))] / vmax, atol=1e-12
    )


def test_map_texture_colors_and_holes(fmap):
    k = fmap.alpha_index(math.pi / 6)
    img = map_texture(fmap, k, "failure")
    x0, x1, y0, y1 = img.extent
    h, w = img.values.shape

    def pixel(x, y):
        return int((y1 - y) / (y1 - y0) * h), int((x - x0) / (x1 - x0) * w)

    # a hole centre and a corner draw nothing; the usable middle is drawn with the colormap's colour
    for x, y in ((0.03, 0.21), (x0 + 0.002, y0 + 0.002)):
        assert img.rgba[pixel(x, y)][3] == 0
    r, c = pixel(0.0, 0.0)
    assert img.rgba[r, c, 3] == 255
    np.testing.assert_array_equal(img.rgba[r, c, :3], colormap([img.values[r, c]], 0, 1)[0])
    assert abs(img.values[r, c] - fmap.p_f()[k][np.argmin(np.hypot(*fmap.xy.T))]) < 0.01
    assert img.with_opacity(0.5)[r, c, 3] == 128


def test_camera_helpers_project_like_a_pinhole():
    wxyz = TOP_VIEW.wxyz
    uv = project(
        np.array([TOP_VIEW.target, [0.1, 0.03, 0.0], [-0.01, 0.2, 0.0]]),
        TOP_VIEW.position,
        wxyz,
        TOP_VIEW.fov,
        600,
        400,
    )
    np.testing.assert_allclose(uv[0], [300, 200], atol=1e-9)
    assert uv[1, 0] > 300 and abs(uv[1, 1] - 200) < 1e-9  # +x is to the right
    assert uv[2, 1] < 200  # +y is up in the top view
    f = 200 / math.tan(TOP_VIEW.fov / 2)
    assert uv[1, 0] - 300 == pytest.approx(f * 0.11 / 1.0)
    with pytest.raises(ValueError, match="parallel"):
        look_at_wxyz((0, 0, 1), (0, 0, 0), up=(0, 0, 1))
    assert colorbar_image("failure", 0.0, 1.0).shape == (80, 300, 3)


def test_session_plans_in_the_background_once_and_exports(session):
    session.update(planner="ga", settings=dict(max_generations=600))
    assert session.problem() is None
    assert session.start_plan()
    assert not session.start_plan()  # no second run while one is running (or just finished starting)
    r = session.wait(30)
    assert r is not None and r.generations <= 600 and path_valid(PAPER, r.waypoints)
    snap = session.snapshot()
    assert len(snap.generations) >= 2 and np.all(np.diff(snap.generations) > 0)
    assert np.all(np.diff(snap.best_cost) >= 0)
    mc = session.verify(n_samples=4000)
    assert mc.shape == (10,) and np.all((mc >= 0) & (mc <= 1))
    a, b = session.export_json(), session.export_json()
    assert a != b and a.exists() and b.exists()  # never overwritten
    d = json.loads(a.read_text())
    assert d["waypoints"] == r.waypoints.tolist() and len(d["p_f_mc"]) == 10
    csv = session.export_trajectory()
    assert csv.read_text().splitlines()[0].startswith("s_m,x_m,y_m,alpha_rad,theta_1_rad")


def test_session_stop_is_prompt_and_keeps_the_best(session):
    session.update(planner="ga", settings=dict(max_generations=5_000_000, stall_fraction=1.0))
    assert session.start_plan()
    time.sleep(0.4)
    t = time.perf_counter()
    assert session.stop(timeout=2.0)
    assert time.perf_counter() - t < 0.5
    r = session.result
    assert r.stopped_by == "cancelled" and 0 < r.generations < 5_000_000 and path_valid(PAPER, r.waypoints)


def test_session_explains_invalid_tasks(session):
    session.update(start=(0.5, 0.5))
    assert "outside the workspace" in session.problem()
    assert session.endpoint_problem("start") == "outside the workspace"
    assert not session.start_plan()
    # a start with ICN between CICN and the Reliable CICN: accepted with a warning (reliable strategy only)
    rng = np.random.default_rng(0)
    p = np.column_stack([rng.uniform(-0.25, 0.25, (20000, 2)), np.full(20000, math.pi / 6)])
    v = icn(PAPER, p)
    x, y, _ = p[np.argmax((v > 0.1) & (v < session.reliable_cicn()))]
    session.update(start=(x, y))
    assert session.endpoint_problem("start") is None and session.problem() is None
    assert "Reliable CICN" in session.endpoint_warning("start") and "P̄_F" in session.endpoint_warning("start")
    session.update(strategy="unreliable")
    assert session.endpoint_warning("start") is None and session.problem() is None
    x, y, _ = p[np.argmax((v > 0.0) & (v < 0.1))]  # at or below CICN: refused for both strategies
    session.update(start=(x, y))
    assert "CICN" in session.endpoint_problem("start") and not session.start_plan()


def test_over_white_composites_alpha():
    from rmp.report.scene import over_white

    px = np.array([[[0, 0, 0, 0], [0, 0, 0, 255], [200, 100, 0, 128]]], np.uint8)
    np.testing.assert_array_equal(over_white(px)[0], [[255, 255, 255], [0, 0, 0], [227, 177, 127]])


def test_unique_path_never_reuses_a_name(tmp_path):
    a = unique_path(tmp_path, "x", ".png")
    a.write_text("1")
    b = unique_path(tmp_path, "x", ".png")
    assert b.name == "x-1.png" and a.read_text() == "1"


def test_framing_view_contains_the_map_and_the_mechanism_along_the_path():
    from rmp.io.assets import load_paper_map
    from rmp.report.scene import framing_view, look_at_wxyz, project, scene_extent

    fmap = load_paper_map()
    poses = np.array([[-0.045, 0.215, math.pi / 6], [0.14, -0.18, math.pi / 6]])
    pts = scene_extent(PAPER, fmap, poses)
    assert pts[:, 1].max() > 0.4  # a proximal link reaches far above the workspace at the start pose
    for w, h in ((640, 480), (480, 800)):
        v = framing_view(pts, w / h)
        uv = project(
            np.column_stack([pts, np.zeros(len(pts))]),
            v.position,
            look_at_wxyz(v.position, v.target, v.up),
            v.fov,
            w,
            h,
        )
        assert (uv[:, 0] > 0).all() and (uv[:, 0] < w).all() and (uv[:, 1] > 0).all() and (uv[:, 1] < h).all()
        spread = uv.max(axis=0) - uv.min(axis=0)
        assert max(spread[0] / w, spread[1] / h) > 0.85  # and fills the picture


def test_annotated_picture_adds_colorbar_scale_and_caption():
    from rmp.report.annotate import annotate, top_view_scale

    img = np.full((300, 400, 3), 255, np.uint8)
    out = annotate(img, field="failure", vmin=0, vmax=1, caption=["line one", "line two " * 20], m_per_px=0.001)
    assert out.shape[1] == 400 and out.shape[0] > 300 + 3 * 14
    assert (out[:300].min(axis=-1) < 50).sum() > 100  # the scale bar, drawn on the render
    assert top_view_scale((0, 0, 1.0), (0, 0, 0), 0.72, 600) == pytest.approx(2 * math.tan(0.36) / 600)
    assert top_view_scale((0, -0.2, 0.5), (0, 0, 0), 0.72, 600) is None  # a tilted view has no single scale


def test_metric_grid_covers_the_scene_on_round_millimetres():
    from rmp.report.scene import metric_grid

    pts = np.array([[-0.255, -0.286], [0.255, 0.426]])
    g = metric_grid(pts)
    lo, hi = g.bounds
    assert np.all(lo <= pts.min(0)) and np.all(hi >= pts.max(0))
    assert np.allclose(np.round(g.bounds / 0.05), g.bounds / 0.05)  # edges on 50 mm sections
    texts = [t for t, _, _ in g.labels]
    assert {"-200", "0", "200", "400", "x [mm]", "y [mm]"} <= set(texts)
    lines = g.lines(g.section)
    assert lines.shape[1:] == (2, 2) and np.isclose(lines[:, :, 0], 0.0).any()  # a line through x = 0
    assert len(g.lines(g.cell)) == round(g.size[0] / g.cell) + round(g.size[1] / g.cell) + 2


def test_default_view_is_top_down_near_orthographic_and_frames_the_scene():
    from rmp.report.annotate import top_view_scale
    from rmp.report.scene import NARROW_FOV, default_view, look_at_wxyz, orbit_position, project

    pts = np.array([[-0.33, -0.33], [0.3, 0.47]])
    v = default_view(pts, 1.0)
    assert v.fov == NARROW_FOV and v.position[2] > 2.5  # far away: a 1 cm height changes the scale by < 0.5 %
    pos = orbit_position(v)
    assert np.linalg.norm(np.subtract(pos, v.target)) == pytest.approx(v.position[2])
    assert top_view_scale(pos, v.target, v.fov, 900) == pytest.approx(
        top_view_scale(v.position, v.target, v.fov, 900), rel=1e-6
    )  # the scale bar still applies
    uv = project(np.column_stack([pts, np.zeros(2)]), pos, look_at_wxyz(pos, v.target, (0, 0, 1)), v.fov, 900, 900)
    assert (uv > 0).all() and (uv < 900).all() and uv[1, 1] < uv[0, 1]  # inside, and +y up on screen


def test_plane_handle_square_is_centred_on_the_endpoint():
    from rmp.report.scene import PLANE_SLIDER_SIDE, plane_slider_offset, square_outline

    dx, dy = plane_slider_offset(0.1)
    assert dx == dy == pytest.approx(0.1 * 1.7 / 7)  # drei PivotControls' PlaneSlider geometry
    sq = square_outline(PLANE_SLIDER_SIDE * 0.1)
    assert (
        sq.shape == (4, 2, 2) and np.allclose(sq.reshape(-1, 2).mean(0), 0) and np.isclose(np.ptp(sq[..., 0]), 0.0225)
    )


def test_session_batch_plans_each_task_and_keeps_the_edited_ones_result(session):
    from dataclasses import replace

    tasks = [replace(session.task, strategy="unreliable"), session.task]
    seen = []
    assert session.start_batch(tasks, on_result=lambda t, r, e: seen.append((t.strategy, r is not None, e)))
    r = session.wait(60)
    assert seen == [("unreliable", True, None), ("reliable", True, None)]
    assert r.strategy == "reliable" and session.result_task == session.task  # the plan of the task being edited
    assert session.snapshot().batch == (2, 2)


def test_session_load_restores_task_and_path_and_trajectory_text_matches_the_file(session):
    from rmp.io.taskfile import read_task_file

    assert session.start_plan()
    r = session.wait(30)
    text = session.plan_json()
    session.update(start=(-0.04, 0.21), strategy="unreliable")
    loaded = session.load(read_task_file(text))
    assert session.task.start == (-0.045, 0.215) and session.task.strategy == "reliable"
    assert np.array_equal(loaded.waypoints, r.waypoints) and session.result is loaded and loaded.feasible
    assert session.export_trajectory().read_bytes() == session.trajectory_csv().encode()
    from rmp.session.planner_session import png_bytes

    assert png_bytes(np.zeros((4, 5, 3), np.uint8))[:8] == b"\x89PNG\r\n\x1a\n"


# -- turning tasks: each endpoint with its own alpha -----------------------------------------------
TURN = dict(alpha_start=math.pi / 6, alpha_goal=math.radians(20.0))  # task 1 turning 30 -> 20 deg (both valid)


def test_task_keeps_one_alpha_tasks_as_they_were_and_gives_each_endpoint_its_own():
    from dataclasses import replace

    from rmp.session.planner_session import Task

    t = Task()
    assert t.alpha_start == t.alpha_goal == t.alpha == math.pi / 6 and not t.turns
    c = replace(t, alpha=0.0)  # the old single alpha sets both
    assert (c.alpha_start, c.alpha_goal) == (0.0, 0.0) and c == Task(alpha=0.0) == Task(alpha_start=0.0)
    turn = replace(t, alpha_goal=0.2)
    assert turn.turns and turn.alpha == math.pi / 6 and replace(turn, seed=3).alpha_goal == 0.2
    start, goal = turn.poses()
    assert start.tolist() == [-0.045, 0.215, math.pi / 6] and goal.tolist() == [0.14, -0.18, 0.2]
    assert turn.endpoint_alpha("goal") == 0.2 and turn.endpoint_alpha("start") == math.pi / 6


def test_session_checks_each_alpha_and_writes_it_to_the_task_file(session):
    session.update(alpha_goal=math.radians(31.0))
    why = session.problem()
    assert why.startswith("goal alpha") and "outside the map's range" in why and "\n" not in why
    session.update(**TURN)
    d = json.loads(session.task_json())
    assert d["start"][2] == math.pi / 6 and d["goal"][2] == math.radians(20.0)
    assert "alpha 30.0 -> 20.0 deg" in session.caption()[0]
    assert session.threshold("goal")[0] == pytest.approx(session.reliable_cicn(math.radians(20.0)))
    assert session.map_layer(math.radians(20.0)).source == "estimator" and session.map_layer(math.pi / 6).stored


def test_animation_and_scrubbing_turn_the_platform_linearly_in_alpha(session):
    from dataclasses import replace

    from rmp.paths.trajectory import densify
    from rmp.report.scene import platform_outlines
    from rmp.session.planner_session import pose_at_fraction, poses_along

    assert session.start_plan()
    r = session.wait(30)
    flat = session.animation_poses()
    assert np.array_equal(flat, densify(r.waypoints, 0.004)[0])  # constant alpha: the poses as before
    wp = np.array([[0.0, 0.0, 0.0], [0.04, 0.0, math.radians(20.0)], [0.04, 0.0, math.radians(-10.0)]])
    session.result = replace(r, waypoints=wp)  # a turn on the way, then one on the spot
    poses = session.animation_poses(0.004)
    first = poses[poses[:, 0] < 0.04 - 1e-12]
    np.testing.assert_allclose(first[:, 2], first[:, 0] / 0.04 * math.radians(20.0), atol=1e-12)  # linear
    k = int(np.argmin(np.abs(poses[:, 0] - 0.02)))
    on_spot = poses[np.isclose(poses[:, 0], 0.04)]
    assert len(on_spot) > 20 and np.all(np.diff(on_spot[:, 2]) < 0)  # the platform turns on the spot, smoothly
    assert np.abs(np.diff(poses[:, 2])).max() < math.radians(0.5)
    s1 = float(np.hypot(0.04, math.radians(20.0) * 1.8 / math.pi))  # arc length in the metric of eq. (11)
    s2 = math.radians(30.0) * 1.8 / math.pi
    np.testing.assert_allclose(session.pose_along(0.5 * s1 / (s1 + s2)), [0.02, 0.0, math.radians(10.0)], atol=1e-12)
    assert np.array_equal(session.pose_along(0.0), wp[0]) and np.array_equal(session.pose_along(1.0), wp[-1])
    assert np.array_equal(pose_at_fraction(wp, 2.0), wp[-1]) and len(poses_along(wp, 0.01)) < len(poses)
    edges = platform_outlines(PAPER, poses[[0, k]]).reshape(2, 3, 2, 2)  # C_1 C_2 C_3 at each pose
    c = edges[:, :, 0].mean(axis=1)
    turn = [math.atan2(*(e[0, 0] - cc)[::-1]) for e, cc in zip(edges, c)]
    assert turn[1] - turn[0] == pytest.approx(poses[k, 2], abs=1e-9)  # the outline turns with alpha
    np.testing.assert_allclose(np.linalg.norm(edges[:, :, 1] - edges[:, :, 0], axis=-1), math.sqrt(3) * PAPER.h)


def test_session_plans_a_turning_task_reliably_with_each_planner(session):
    session.update(**TURN, settings=dict(max_generations=1500))
    assert session.problem() is None
    for planner in ("graph", "ga"):
        session.update(planner=planner)
        assert session.start_plan()
        r = session.wait(120)
        assert r is not None, session.snapshot().error
        ends = [[-0.045, 0.215, math.pi / 6], [0.14, -0.18, math.radians(20)]]
        np.testing.assert_allclose(r.waypoints[[0, -1]], ends, atol=1e-12)
        assert r.planner == planner and r.feasible and r.path.min_icn > session.fmap.cicn
        poses = session.animation_poses()
        assert poses[0, 2] == math.pi / 6 and poses[-1, 2] == math.radians(20.0)
        lo, hi = r.waypoints[:, 2].min(), r.waypoints[:, 2].max()
        assert lo - 1e-12 <= poses[:, 2].min() and poses[:, 2].max() <= hi + 1e-12  # alpha only between waypoints
