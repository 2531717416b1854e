"""The Obstacles tab of the Delta's app (`rmp.app.panels.solids`), without a browser: spheres and boxes added at the
task's middle, dragged in 3-D, resized, refused in one line when out of range, removed; a plan among them keeps the
mechanism's bodies clear (by the numpy clearance model), and the task file carries them."""

import json
from types import SimpleNamespace

import numpy as np
import pytest

from rmp.arch import arch_of
from rmp.collision.solids import solids_packed
from rmp.collision.spatial import body_clearance_np
from tests.app.test_app import _plan_and_wait
from tests.app.test_app_delta import DELTA
from tests.conftest import open_app


@pytest.fixture()
def delta_app(tmp_path):
    with open_app(tmp_path, DELTA) as a:
        yield a


def _middle(a) -> np.ndarray:
    t = a.session.task
    return 0.5 * (np.array([*t.start, t.alpha_start]) + np.array([*t.goal, t.alpha_goal]))


def test_a_sphere_and_a_box_are_added_at_the_task_and_drawn_in_3d(delta_app):
    a, p = delta_app, delta_app.obstacles
    assert a.obstacles.add_btn.label == "Add sphere" and a.obstacle_view.mesh is None
    assert p.add()
    ob = a.session.task.obstacles
    assert len(ob.spheres) == 1 and np.allclose(ob.spheres[0].center, _middle(a))
    assert ob.spheres[0].radius == pytest.approx(p.radius.value / 1000.0)
    assert np.allclose(p.handles[0].position, _middle(a)) and p.pick.value == "sphere 1"
    assert "Added sphere 1" in p.msg.content
    assert p.add_box(size_mm=(300.0, 20.0, 150.0), rotation_deg=30.0)
    b = a.session.task.obstacles.boxes[0]
    assert b.size == pytest.approx((0.3, 0.02, 0.15)) and b.rotation_deg == 30.0
    # the second one steps aside, across the start-goal line (horizontally), not onto the first
    off = np.asarray(b.center) - _middle(a)
    d = np.subtract(a.session.task.goal, a.session.task.start)
    assert np.hypot(*off[:2]) == pytest.approx(0.12) and off[2] == 0 and abs(off[:2] @ d) < 1e-12
    assert p.pick.value == "box 1" and p.size.value == pytest.approx((300.0, 20.0, 150.0))
    v = np.asarray(a.obstacle_view.mesh.vertices)
    for c in b.corners():  # the box drawn at its true size and turn
        assert np.isclose(v, c).all(axis=1).any()


def test_drag_resize_refuse_and_remove(delta_app):
    a, p = delta_app, delta_app.obstacles
    p.add()
    p.add_box()
    h = p.handles[1]
    h.position = (0.05, -0.1, -0.75)
    p._dragged(1, h, 3)(SimpleNamespace(phase="end"))  # as viser calls it when the drag is let go
    assert a.session.task.obstacles.boxes[0].center == pytest.approx((0.05, -0.1, -0.75))
    assert "Moved box 1" in p.msg.content
    before = a.session.task.obstacles
    assert not p.set_box(size_mm=(100.0, -1.0, 100.0))  # out of range: one line, the box as it was
    assert "size along y" in p.msg.content and "stays as it was" in p.msg.content and "\n" not in p.msg.content
    assert a.session.task.obstacles == before
    p.size.value = (50.0, 60.0, 70.0)  # typed: the selected box's
    assert a.session.task.obstacles.boxes[0].size == pytest.approx((0.05, 0.06, 0.07))
    p.pick.value = "sphere 1"
    assert not p.set_radius(0.0) and "radius" in p.msg.content
    p.radius.value = 25.0
    assert a.session.task.obstacles.spheres[0].radius == pytest.approx(0.025)
    h = p.handles[0]
    h.position = (2e3, 0.0, -0.8)  # beyond what an obstacle file may hold: refused, the handle back at the sphere
    p._dragged(0, h, 3)(SimpleNamespace(phase="end"))
    assert "Not moved" in p.msg.content and "\n" not in p.msg.content
    assert np.allclose(p.handles[0].position, a.session.task.obstacles.spheres[0].center)
    assert p.remove() and [s for s in a.session.task.obstacles.spheres] == []
    assert p.pick.options == ("box 1",) and len(p.handles) == 1
    assert p.remove() and not a.session.task.obstacles and p.pick.options == ("(none)",) and p.remove_btn.disabled


def test_a_plan_among_added_solids_keeps_every_body_clear_and_the_task_file_holds_them(delta_app):
    a, p = delta_app, delta_app.obstacles
    straight = _plan_and_wait(a)  # no obstacle yet: the plan the sphere will make stale
    assert p.add(radius_mm=40.0)  # on the straight line between start and goal
    assert a.view.stale and "Stale" in a.run.table.content
    r = _plan_and_wait(a)
    assert r.path_length > straight.path_length + 1e-3
    assert r.feasible and r.path_length > np.linalg.norm(np.subtract(r.waypoints[-1], r.waypoints[0])) + 1e-3
    m, ob = a.session.m, a.session.task.obstacles
    ik = arch_of(m).inverse_kinematics(m, r.path.samples.poses)
    spheres, boxes = solids_packed(ob.spheres, ob.boxes)
    segs = np.concatenate([np.stack([ik.B, ik.E], axis=2), np.stack([ik.E, ik.P], axis=2)], axis=1)  # (N, 6, 2, 3)
    poses = r.path.samples.poses
    d = body_clearance_np(segs, poses, m.platform_radius, spheres, boxes, a.session.robot.link_radius)
    assert d.min() > 0, d.min()  # upper arms, forearms and platform clear at every sample point
    _, task = a.files.payload("task")
    assert json.loads(task)["obstacles"]["sphere"][0]["radius"] == pytest.approx(0.04)


def test_a_typed_rotation_keeps_a_file_box_s_size_to_the_bit(tmp_path):
    """Typing only the rotation leaves the size as it is, even one the typed range (2000 mm) would refuse."""
    from rmp.collision.obstacles import Obstacles

    with open_app(tmp_path, DELTA) as a:
        a.session.update(obstacles=Obstacles().with_box((0.0, 0.3, -1.2), (3.0, 0.1234567891234, 0.07)))
        p = a.obstacles
        p.sync()
        p.pick.value = "box 1"
        before = a.session.task.obstacles.boxes[0].size
        p.rotation.value = 15.0
        b = a.session.task.obstacles.boxes[0]
        assert b.rotation_deg == 15.0 and b.size == before  # bit for bit: the same numbers, not round-tripped
        assert "Box 1: 3000 x" in p.msg.content
        assert not p.set_box(size_mm=(3000.0, 100.0, 70.0)) and "size along x" in p.msg.content  # typed: checked
