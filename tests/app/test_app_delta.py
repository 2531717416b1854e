"""The app on the example Delta (poses (x, y, z)), without a browser: the mechanism in 3-D at the IK's joints, the
map's z-slice at its height, 3-D handles and typed x, y, z, planning, scrubbing, Keep/Compare, downloads and
uploads. In a browser: test_app_delta_browser.py."""

import json

import numpy as np
import pytest

from rmp.app.scene_view import SLICE_BELOW
from rmp.app.spatial import lift, solids_mesh
from rmp.arch import arch_of
from rmp.collision.obstacles import load_obstacles
from tests.app.test_app import ROOT, _plan_and_wait
from tests.conftest import open_app

DELTA = str(ROOT / "assets" / "robots" / "delta.toml")


@pytest.fixture()
def delta_app(tmp_path):
    with open_app(tmp_path, DELTA) as a:
        yield a


def _ik_joints(a, pose) -> np.ndarray:
    """The joints (9, 3) of the Delta at `pose` as the architecture's IK gives them (B, E, P)."""
    ik = arch_of(a.session.m).inverse_kinematics(a.session.m, np.asarray(pose, float).reshape(1, 3))
    return np.concatenate([ik.B[0], ik.E[0], ik.P[0]])


def test_the_delta_app_starts_in_3d_with_a_plannable_task_and_its_mechanism_at_the_ik_joints(delta_app):
    a = delta_app
    t = a.session.task
    assert a.view.spatial and a.task_tab.spatial and not a.task_tab.alpha_start.visible
    assert t.alpha_start == t.alpha_goal and t.alpha_start in a.session.fmap.alphas  # a stored slice of the map
    assert a.session.problem() is None and not a.run.plan_btn.disabled
    start = np.array([*t.start, t.alpha_start])
    assert np.allclose(a.view.joints.points, _ik_joints(a, start), atol=1e-6)  # drawn where the IK puts them
    assert np.asarray(a.view.joints.points)[:, 2].min() == pytest.approx(t.alpha_start, abs=1e-6)  # in 3-D
    assert np.allclose(a.view.handles["start"].position, start)  # the handle at the pose, z included
    assert a.view.handles["start"].active_axes == (True, True, True)
    assert np.allclose(a.task_tab.start_in.value, 1000 * start)  # typed x, y, z [mm]
    assert a.view.map_flat.position[2] == pytest.approx(t.alpha_start - SLICE_BELOW)  # the slice at its height
    assert "z = " in a.maps.legend_note.content and "α" not in a.maps.legend_note.content


def test_the_slice_slider_moves_the_map_mesh_to_its_height(delta_app):
    a = delta_app
    zs = sorted(float(z) for z in a.session.fmap.alphas)
    for z in (zs[0], zs[-1], 0.5 * (zs[1] + zs[2])):
        a.map_tab.slice.value = 1000 * z
        assert a.map_alpha() == (pytest.approx(z), "the slice slider")
        assert a.view.map_flat.position[2] == pytest.approx(z - SLICE_BELOW)
        assert a.view.grid_frame.position[2] == pytest.approx(z - SLICE_BELOW)  # the grid under it
        assert f"z = {1000 * z:.1f} mm" in a.maps.legend_note.content
    assert "estimator" in a.maps.legend_note.content  # between slices: the estimator's values
    a.task_tab.goal_in.value = (100.0, 50.0, 1000 * zs[1])  # editing an endpoint: the map follows it again
    a.settle.flush()
    assert a.map_alpha()[0] == pytest.approx(zs[1]) and a.map_tab.slice.value == pytest.approx(1000 * zs[1])


def test_handles_and_typed_fields_move_the_endpoints_in_3d(delta_app):
    a = delta_app
    h = a.view.handles["goal"]
    h.position = (0.12, -0.05, -0.75)
    a._handle_moved("goal")
    assert a.session.task.goal == (0.12, -0.05) and a.session.task.alpha_goal == pytest.approx(-0.75)
    assert np.allclose(a.task_tab.goal_in.value, (120.0, -50.0, -750.0))
    assert np.allclose(a.view.joints.points, _ik_joints(a, (0.12, -0.05, -0.75)), atol=1e-6)
    a.task_tab.start_in.value = (-100.0, 20.0, -800.0)
    a.settle.flush()
    assert a.session.task.start == (-0.1, 0.02) and a.session.task.alpha_start == pytest.approx(-0.8)
    assert np.allclose(a.view.handles["start"].position, (-0.1, 0.02, -0.8))
    a.task_tab.start_in.value = (-100.0, 20.0, -100.0)  # above the map's slices: refused in one line
    a.settle.flush()
    assert "start z = -100 mm is outside the map's range" in a.task_tab.typed_msg.content
    assert a.session.task.alpha_start == pytest.approx(-0.8)


def test_a_pose_outside_the_workspace_is_never_drawn_as_a_broken_mechanism(delta_app):
    a = delta_app
    h = a.view.handles["goal"]
    h.position = (0.9, 0.0, -0.6)  # beyond the arms' reach
    a._handle_moved("goal")
    assert a.view.mechanism_problem is not None and "cannot close" in a.view.mechanism_problem
    assert not any(node.visible for node in a.view.links) and not a.view.joints.visible
    assert a.view.mech_label.visible and "mechanism not drawn" in a.view.mech_label.text
    assert "cannot take this pose" in a.run.status.content and a.run.plan_btn.disabled


def test_plan_scrub_keep_download_and_upload_a_delta_plan(delta_app, tmp_path):
    a = delta_app
    a.task_tab.goal_in.value = (150.0, 100.0, -700.0)  # a goal higher than the start: the path climbs
    a.settle.flush()
    r = _plan_and_wait(a)
    assert r.feasible and "reliable along the whole path" in a.run.status.content
    assert "z [mm]" in a.run.table.content and "α" not in a.run.table.content  # the waypoints' z in mm
    pts = np.asarray(a.view.path.points)  # the 3-D polyline through the checked path's samples
    assert np.allclose(pts[:, 0], r.path.samples.poses[:-1]) and np.ptp(pts[:, :, 2]) > 0.1
    assert np.allclose(a.view.waypoints.points, r.waypoints[1:-1])
    a.run.scrub.value = 50.0
    pose = a.session.pose_along(0.5)
    assert np.allclose(a.view.joints.points, _ik_joints(a, pose), atol=1e-6)
    assert a.map_alpha()[0] == pytest.approx(pose[2])
    assert a.view.map_flat.position[2] == pytest.approx(pose[2] - SLICE_BELOW)
    assert f"z {1000 * pose[2]:.1f} mm" in a.run.readout.content
    assert a.compare.keep()  # Keep draws the plan in 3-D too
    kept = np.asarray(a.view.kept[1][1].points)
    assert np.allclose(kept[:, 0], r.waypoints[:-1])
    assert "z" in a.book.table_csv().splitlines()[0] and "alpha" not in a.book.table_csv().splitlines()[0]
    name, payload = a.files.payload("plan")
    plan = json.loads(payload)
    assert np.array(plan["waypoints"]).shape[1] == 3 and plan["units"] == {"length": "m"}
    a.task_tab.goal_in.value = (0.0, 0.0, -900.0)  # another task, then the plan uploaded restores it
    a.settle.flush()
    assert a.view.stale
    assert a.load_task(name, payload)
    assert np.allclose(a.session.result.waypoints, r.waypoints)
    assert np.allclose(a.view.handles["goal"].position, (0.15, 0.1, -0.7))
    assert "Loaded" in a.task_tab.load_msg.content and "-700.0) mm" in a.task_tab.load_msg.content
    assert not a.view.stale and np.allclose(np.asarray(a.view.path.points)[:, 0], r.path.samples.poses[:-1])
    _, traj = a.files.payload("trajectory")
    assert traj.splitlines()[0].startswith(b"s_m,x_m,y_m,z_m,theta_1_rad")  # the Delta's columns


def test_obstacles_are_drawn_as_solids_and_the_mechanism_red_where_it_touches_one(tmp_path):
    ob = load_obstacles(str(ROOT / "docs" / "obstacles_delta.toml"))
    v, f = solids_mesh(ob)
    assert len(f) == 12 * len(ob.boxes) + 2 * 16 * 32 * len(ob.spheres)
    for b in ob.boxes:  # every corner of every box is a vertex
        assert all(np.isclose(v, c).all(axis=1).any() for c in b.corners())
    with open_app(tmp_path, DELTA) as a:
        a.session.update(obstacles=ob)
        a.obstacle_view.draw()
        assert a.obstacle_view.mesh is not None and np.ptp(np.asarray(a.obstacle_view.mesh.vertices)[:, 2]) > 0.3
        a.task_tab.goal_in.value = (300.0, 100.0, -630.0)  # the platform inside the camera sphere
        a.settle.flush()
        assert a.obstacle_view.contact.visible and np.asarray(a.obstacle_view.contact.points).shape[-1] == 3
        assert "collision" in a.run.status.content
        a.obstacles.sync()  # the Delta's editor (test_app_solids.py): a 3-D handle at each solid's centre
        centres = [s.center for s in ob.spheres] + [b.center for b in ob.boxes]
        assert np.allclose([h.position for h in a.obstacles.handles], centres)
        assert a.obstacles.pick.options == ("sphere 1", "box 1", "box 2", "box 3", "box 4")


def test_an_svg_picture_of_the_delta_scene_is_refused_in_one_line(delta_app):
    delta_app.files.pic_format.value = "SVG"
    name_ok = delta_app.files.download(None, "picture")
    msg = delta_app.files.download_msg.content
    assert not name_ok and "spatial robot" in msg and "top view of a planar map" in msg


def test_lift_keeps_3d_points_and_lifts_planar_ones():
    assert lift(np.zeros((4, 2)), 0.5)[:, 2].tolist() == [0.5] * 4
    p = np.arange(12.0).reshape(4, 3)
    assert np.array_equal(lift(p, 0.5), p)


def test_a_headless_delta_plan_json_uploads_into_the_app_and_an_svg_screenshot_is_refused_in_one_line(
    delta_app, tmp_path, capsys
):
    from rmp.app.main import main

    task = ["--robot", DELTA, "--start", "-0.2", "0", "-0.8", "--goal", "0.2", "0.1", "-0.8"]
    out = tmp_path / "plan.json"
    assert main(["--headless", *task, "--json", str(out)]) == 0
    assert delta_app.load_task("plan.json", out.read_bytes())
    assert np.allclose(delta_app.view.handles["goal"].position, (0.2, 0.1, -0.8))
    assert delta_app.session.result is not None and delta_app.session.result.feasible
    capsys.readouterr()
    assert main(["--headless", *task, "--screenshot", str(tmp_path / "p.svg")]) == 2
    err = capsys.readouterr().err.strip().splitlines()  # refused before planning: no progress bar
    assert len(err) == 1 and "spatial robot" in err[0] and not (tmp_path / "p.svg").exists()
