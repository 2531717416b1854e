"""The obstacle file (rmp.collision.obstacles): its keys, its one-line errors, its content hash and its round trips; a
box's corners and the polygon edits the app makes."""

import json
import math
import tomllib

import numpy as np
import pytest

from rmp.collision.obstacles import (
    Circle,
    Obstacles,
    Polygon,
    centroid,
    load_obstacles,
    obstacles_from_dict,
    rectangle,
    rectangle_of,
    translated,
)
from rmp.errors import InvalidParameter
from rmp.io.robot import PAPER_ROBOT, robot_from_dict
from rmp.io.taskfile import read_task_file

ISSUE_EXAMPLE = """[[circle]]
center = [0.12, -0.02]
radius = 0.015

[[polygon]]                     # convex or not, listed in either order
points = [[0.20, 0.05], [0.23, 0.05], [0.23, 0.08], [0.20, 0.08]]
"""


def test_the_issue_example_is_read_as_written(tmp_path):
    p = tmp_path / "cell.toml"
    p.write_bytes(b"\xef\xbb\xbf" + ISSUE_EXAMPLE.encode())  # with a BOM, as Windows editors save it
    ob = load_obstacles(p)
    assert ob.circles == (Circle((0.12, -0.02), 0.015),)
    assert ob.polygons == (Polygon(((0.2, 0.05), (0.23, 0.05), (0.23, 0.08), (0.2, 0.08))),)
    assert len(ob) == 2 and ob.source == str(p)
    assert ob.name(0).startswith("circle 1") and ob.name(1).startswith("polygon 1")


def test_round_trips_and_hash(tmp_path):
    ob = load_obstacles(_write(tmp_path, ISSUE_EXAMPLE))
    assert obstacles_from_dict(json.loads(json.dumps(ob.to_dict()))) == ob
    assert load_obstacles(_write(tmp_path, ob.to_toml(), "again.toml")) == ob
    spelled = (
        "[[polygon]]\npoints = [[0.2, 0.05], [0.23, 0.05], [0.23, 0.08], [0.2, 0.08]]\n"
        "[[circle]]\nradius = 1.5e-2 # same values\ncenter = [0.12, -0.020]\n"
    )
    assert load_obstacles(_write(tmp_path, spelled, "b.toml")).hash == ob.hash
    assert ob.with_circle((0.0, 0.0), 0.01).hash != ob.hash
    assert ob.with_circle((0.0, 0.0), 0.01).without(1) == Obstacles(ob.circles, ob.polygons)
    clockwise = Polygon(tuple(reversed(ob.polygons[0].points)))
    assert obstacles_from_dict({"polygon": [{"points": [list(p) for p in clockwise.points]}]}).polygons == (clockwise,)


def _write(d, text, name="o.toml"):
    (d / name).write_text(text)
    return d / name


@pytest.mark.parametrize(
    "doc, msg",
    [
        ({"circle": [{"center": [0, 0], "radius": -0.01}]}, "[[circle]] 1: radius must be > 0 [m], got -0.01"),
        ({"circle": [{"center": [0, 0], "radius": 0.01}, {"center": [0, 0], "radius": 0}]}, "[[circle]] 2: radius"),
        ({"polygon": [{"points": [[0, 0], [1, 0]]}]}, "[[polygon]] 1: points must be at least 3"),
        ({"polygon": [{"points": [[0, 0], [0.1, 0.1], [0.1, 0], [0, 0.1]]}]}, "self-intersecting (edges 1 and 3"),
        ({"polygon": [{"points": [[0, 0], [0.2, 0], [0.2, 0.2], [0.1, -0.1]]}]}, "self-intersecting"),
        ({"polygon": [{"points": [[0, 0], [0.1, 0], [0.2, 0]]}]}, "no area"),
        ({"cylinder": []}, "unknown key 'cylinder'"),  # [[box]] is a spatial robot's (test_delta_obstacles)
        ({"circle": [{"center": [0, 0], "radius": 0.01, "height": 1}]}, "[[circle]] 1: unknown key 'height'"),
        ({"polygon": [{"points": [[0, 0], [0.1, 0], [0, 0.1]], "closed": True}]}, "unknown key 'closed'"),
        ({"circle": [{"center": [0, True], "radius": 0.01}]}, "center must be a number, got True"),
        ({"circle": [{"center": [0, 0], "radius": "1 cm"}]}, "radius must be a number"),
        ({"polygon": [{"points": [[0, 0], [0.1, 0], "x"]}]}, "point 3 must be two numbers"),
        ({"circle": {"center": [0, 0], "radius": 0.01}}, "array of tables [[circle]]"),
    ],
)
def test_bad_entries_are_named_in_one_line(doc, msg):
    with pytest.raises(InvalidParameter) as e:
        obstacles_from_dict(doc, "cell.toml")
    assert msg in str(e.value) and "\n" not in str(e.value) and str(e.value).startswith("cell.toml: ")


def test_the_robot_file_collision_table():
    r = robot_from_dict({"collision": {"link_radius": 0.008}})
    assert r.link_radius == 0.008 and PAPER_ROBOT.link_radius == 0.005
    assert r.hash == PAPER_ROBOT.hash == robot_from_dict({}).hash  # the maps and estimators do not depend on it
    assert (
        robot_from_dict(
            {
                "collision": {"link_radius": 0.008},
            }
        )
        .to_toml()
        .endswith("[collision]\nlink_radius = 0.008\n")
    )
    assert "[collision]" not in PAPER_ROBOT.to_toml()
    with pytest.raises(InvalidParameter, match=r"\[collision\] link_radius must lie in \[0, 0.1\] m"):
        robot_from_dict({"collision": {"link_radius": 0.5}})


def test_a_task_file_carries_its_obstacles():
    ob = obstacles_from_dict({"circle": [{"center": [-0.095, 0.03], "radius": 0.01}]})
    text = json.dumps({"start": [-0.045, 0.215, 0.5], "goal": [0.14, -0.18, 0.5], "obstacles": ob.to_dict()})
    loaded = read_task_file(text)
    assert loaded.task.obstacles == ob and loaded.changes()["obstacles"] == ob
    assert "obstacles" not in read_task_file(json.dumps({"start": [0, 0, 0], "goal": [0.01, 0, 0]})).given
    bad = json.dumps({"start": [0, 0, 0], "goal": [0.01, 0, 0], "obstacles": {"circle": [{"center": [0, 0]}]}})
    with pytest.raises(Exception, match="missing key 'radius'"):
        read_task_file(bad, "t.json")


def test_a_rectangles_corners_are_its_center_plus_the_turned_half_sides():
    # 40 x 20 mm at (0.1, -0.05) turned 90 deg: the width side runs along +y, so the corners are the center
    # +-(10 mm, 20 mm) swapped -- worked by hand, counter-clockwise from (-w/2, -h/2) turned
    got = np.array(rectangle((0.1, -0.05), 0.04, 0.02, math.pi / 2))
    want = np.array([[0.11, -0.07], [0.11, -0.03], [0.09, -0.03], [0.09, -0.07]])
    assert np.allclose(got, want, atol=1e-15)
    a = math.radians(30.0)  # 30 deg: corner 2 is the center + R(a) (w/2, h/2)
    x, y = 0.02 * math.cos(a) - 0.01 * math.sin(a), 0.02 * math.sin(a) + 0.01 * math.cos(a)
    assert np.allclose(rectangle((0.0, 0.0), 0.04, 0.02, a)[2], (x, y), atol=1e-15)
    for angle in (0.0, 0.3, -1.2, math.pi / 2):
        c, w, h, t = rectangle_of(rectangle((0.1, -0.05), 0.04, 0.02, angle))
        assert np.allclose(c, (0.1, -0.05)) and w == pytest.approx(0.04) and h == pytest.approx(0.02)
        assert t == pytest.approx(angle)
    c, w, h, t = rectangle_of(rectangle((0.0, 0.0), 0.04, 0.02, math.radians(120.0)))  # the same box as -60 deg
    assert t == pytest.approx(math.radians(-60.0)) and w == pytest.approx(0.04)
    clockwise = [(0.2, 0.05), (0.2, 0.08), (0.23, 0.08), (0.23, 0.05)]
    c, w, h, t = rectangle_of(clockwise)  # read counter-clockwise: its first edge runs along +y
    assert np.allclose(c, (0.215, 0.065)) and (w, h, t) == pytest.approx((0.03, 0.03, math.pi / 2))
    assert rectangle_of([(0, 0), (0.03, 0), (0.03, 0.011), (0, 0.01)]) is None  # a trapezoid
    assert rectangle_of([(0, 0), (0.03, 0), (0.03, 0.01)]) is None
    assert rectangle_of([(0, 0), (0.03, 0), (0.04, 0.01), (0.01, 0.01)]) is None  # a parallelogram


def test_polygon_edits_are_checked_as_file_entries_and_round_trip():
    ell = [(0.0, 0.0), (0.03, 0.0), (0.03, 0.01), (0.01, 0.01), (0.01, 0.03), (0.0, 0.03)]
    assert centroid(ell) == pytest.approx((0.011, 0.011))  # the 3 x 1 and 1 x 2 cm parts' centroids, area-weighted
    moved = translated(ell, (0.111, -0.089))
    assert np.allclose(np.array(moved) - np.array(ell), (0.1, -0.1)) and centroid(moved) == pytest.approx(
        (0.111, -0.089)
    )
    ob = Obstacles().with_circle((0.0, 0.0), 0.01).with_polygon(ell)
    assert ob.polygons == (Polygon(tuple(ell)),) and len(ob) == 2
    box = rectangle((0.1, 0.1), 0.04, 0.02, 0.4)
    ob2 = ob.with_polygon(box).with_polygon_at(0, moved)
    assert ob2.polygons == (Polygon(moved), Polygon(box)) and ob2.circles == ob.circles
    assert obstacles_from_dict(json.loads(json.dumps(ob2.to_dict()))) == ob2
    assert obstacles_from_dict(tomllib.loads(ob2.to_toml())) == ob2
    with pytest.raises(InvalidParameter, match="polygon 1: the polygon is self-intersecting"):
        ob.with_polygon_at(0, [(0, 0), (0.1, 0.1), (0.1, 0), (0, 0.1)])
    with pytest.raises(InvalidParameter, match="polygon 2: the points enclose no area"):
        ob.with_polygon([(0, 0), (0.1, 0), (0.2, 0)])
