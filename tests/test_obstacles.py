"""The obstacle file (rmp.obstacles): its keys, its one-line errors, its content hash and its round trips."""

import json

import pytest

from rmp.errors import InvalidParameter
from rmp.obstacles import (
    Circle,
    Obstacles,
    Polygon,
    load_obstacles,
    obstacles_from_dict,
)
from rmp.robot import PAPER_ROBOT, robot_from_dict
from rmp.taskfile import read_task_file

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
    spelled = "[[polygon]]\npoints = [[0.2, 0.05], [0.23, 0.05], [0.23, 0.08], [0.2, 0.08]]\n" \
              "[[circle]]\nradius = 1.5e-2 # same values\ncenter = [0.12, -0.020]\n"
    assert load_obstacles(_write(tmp_path, spelled, "b.toml")).hash == ob.hash
    assert ob.with_circle((0.0, 0.0), 0.01).hash != ob.hash
    assert ob.with_circle((0.0, 0.0), 0.01).without(1) == Obstacles(ob.circles, ob.polygons)
    clockwise = Polygon(tuple(reversed(ob.polygons[0].points)))
    assert obstacles_from_dict({"polygon": [{"points": [list(p) for p in clockwise.points]}]}).polygons == (clockwise,)


def _write(d, text, name="o.toml"):
    (d / name).write_text(text)
    return d / name


@pytest.mark.parametrize("doc, msg", [
    ({"circle": [{"center": [0, 0], "radius": -0.01}]}, "[[circle]] 1: radius must be > 0 [m], got -0.01"),
    ({"circle": [{"center": [0, 0], "radius": 0.01}, {"center": [0, 0], "radius": 0}]}, "[[circle]] 2: radius"),
    ({"polygon": [{"points": [[0, 0], [1, 0]]}]}, "[[polygon]] 1: points must be at least 3"),
    ({"polygon": [{"points": [[0, 0], [0.1, 0.1], [0.1, 0], [0, 0.1]]}]}, "self-intersecting (edges 1 and 3"),
    ({"polygon": [{"points": [[0, 0], [0.2, 0], [0.2, 0.2], [0.1, -0.1]]}]}, "self-intersecting"),
    ({"polygon": [{"points": [[0, 0], [0.1, 0], [0.2, 0]]}]}, "no area"),
    ({"box": []}, "unknown key 'box'"),
    ({"circle": [{"center": [0, 0], "radius": 0.01, "height": 1}]}, "[[circle]] 1: unknown key 'height'"),
    ({"polygon": [{"points": [[0, 0], [0.1, 0], [0, 0.1]], "closed": True}]}, "unknown key 'closed'"),
    ({"circle": [{"center": [0, True], "radius": 0.01}]}, "center must be a number, got True"),
    ({"circle": [{"center": [0, 0], "radius": "1 cm"}]}, "radius must be a number"),
    ({"polygon": [{"points": [[0, 0], [0.1, 0], "x"]}]}, "point 3 must be two numbers"),
    ({"circle": {"center": [0, 0], "radius": 0.01}}, "array of tables [[circle]]"),
])
def test_bad_entries_are_named_in_one_line(doc, msg):
    with pytest.raises(InvalidParameter) as e:
        obstacles_from_dict(doc, "cell.toml")
    assert msg in str(e.value) and "\n" not in str(e.value) and str(e.value).startswith("cell.toml: ")


def test_the_robot_file_collision_table():
    r = robot_from_dict({"collision": {"link_radius": 0.008}})
    assert r.link_radius == 0.008 and PAPER_ROBOT.link_radius == 0.005
    assert r.hash == PAPER_ROBOT.hash == robot_from_dict({}).hash  # the maps and estimators do not depend on it
    assert robot_from_dict({"collision": {"link_radius": 0.008}, }).to_toml().endswith(
        "[collision]\nlink_radius = 0.008\n")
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
