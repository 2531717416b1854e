"""A Delta among spatial obstacles (issue 28, section 4): the [[sphere]] / [[box]] file and its one-line errors, a
planar file refused for a Delta (and the reverse), and a Delta of another geometry than the example with a
conveyor and a bin: the graph planner rises over the bin's wall and its path is clear at every point by an
independent model (own elbow positions, dense points on the links and the platform disk, exact point-box
distances), with or without a z margin; colliding endpoints told in one line."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rmp.cli import main
from rmp.collision.clearance import clearance
from rmp.collision.obstacles import Obstacles, load_obstacles, obstacles_from_dict
from rmp.collision.solids import Box, Sphere
from rmp.errors import InvalidParameter, InvalidTask
from rmp.io.robot import PAPER_ROBOT, load_robot
from rmp.planning.graph import GraphSettings
from rmp.planning.run import plan

DOCS = Path(__file__).resolve().parents[2] / "docs"
HIDDEN = """name = "hidden delta"
architecture = "delta"

[geometry]
base_radius = 0.15
platform_radius = 0.04
upper_arm = 0.3
forearm = 0.7

[uncertainty]
sigma_upper_arm = 0.0002
sigma_forearm = 0.0002

[failure]
cicn = 0.2

[collision]
link_radius = 0.01
"""
SCENE = """[[box]]                       # the conveyor, its belt at z = -0.82
center = [0.05, 0.08, -0.86]
size = [1.0, 0.25, 0.08]

[[box]]                       # the bin's floor
center = [0.0, -0.27, -0.87]
size = [0.4, 0.16, 0.02]

[[box]]                       # the bin's wall between bin and belt, the workspace's width, its top at z = -0.75
center = [0.0, -0.18, -0.81]
size = [1.0, 0.02, 0.12]
rotation_deg = 3

[[sphere]]
center = [0.15, 0.22, -0.7]
radius = 0.03
"""
START, GOAL = (0.0, -0.32, -0.80), (0.05, 0.05, -0.76)  # in the bin, low; over the belt


@pytest.fixture(scope="module")
def cell(tmp_path_factory):
    d = tmp_path_factory.mktemp("delta")
    (d / "robot.toml").write_text(HIDDEN)
    (d / "scene.toml").write_text(SCENE)
    return load_robot(d / "robot.toml"), load_obstacles(d / "scene.toml"), d


def test_the_file_reads_spheres_and_boxes_and_round_trips(tmp_path):
    ob = load_obstacles(DOCS / "obstacles_delta.toml")
    assert ob.dim == 3 and len(ob.boxes) == 4 and len(ob.spheres) == 1
    assert ob.boxes[3].rotation_deg == 10 and ob.name(0).startswith("sphere 1") and ob.name(1).startswith("box 1")
    assert obstacles_from_dict(json.loads(json.dumps(ob.to_dict()))) == ob
    (tmp_path / "o.toml").write_text(ob.to_toml())
    assert load_obstacles(tmp_path / "o.toml") == ob and load_obstacles(tmp_path / "o.toml").hash == ob.hash
    assert ob.without(0) == Obstacles(boxes=ob.boxes)


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ({"box": [{"center": [0, 0, 0], "size": [0.1, 0.0, 0.1]}]}, r"\[\[box\]\] 1: size along y must be > 0"),
        ({"box": [{"center": [0, 0], "size": [0.1, 0.1, 0.1]}]}, r"\[\[box\]\] 1: center must be three numbers"),
        ({"box": [{"center": [0, 0, 0], "size": [1, 1, 1], "turn": 3}]}, r"unknown key 'turn'"),
        ({"box": [{"center": [0, 0, 0], "size": [1, 1, 1], "rotation_deg": True}]}, r"rotation_deg must be a number"),
        ({"sphere": [{"center": [0, 0, 0], "radius": -1}]}, r"\[\[sphere\]\] 1: radius must be > 0"),
        ({"sphere": [{"center": [0, 0, 2e3], "radius": 1}]}, r"too large"),
        ({"sphere": [{"center": [0, 0, 0]}]}, r"missing key 'radius'"),
        ({"circle": [{"center": [0, 0], "radius": 1}], "box": []}, r"mixes planar \[\[circle\]\] and spatial"),
    ],
)
def test_bad_entries_are_one_line_naming_the_value(entry, message):
    with pytest.raises(InvalidParameter, match=message) as e:
        obstacles_from_dict(entry, "cell.toml")
    assert "\n" not in str(e.value)


_num = st.floats(-5, 5, allow_nan=False)
_pos = st.floats(1e-3, 5, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.tuples(_num, _num, _num), _pos), max_size=3),
    st.lists(st.tuples(st.tuples(_num, _num, _num), st.tuples(_pos, _pos, _pos), _num), max_size=3),
)
def test_any_valid_file_round_trips_through_toml_and_json(spheres, boxes):
    ob = Obstacles(spheres=tuple(Sphere(c, r) for c, r in spheres), boxes=tuple(Box(c, s, t) for c, s, t in boxes))
    import tomllib

    assert obstacles_from_dict(tomllib.loads(ob.to_toml())) == ob
    assert obstacles_from_dict(json.loads(json.dumps(ob.to_dict()))) == ob


@settings(max_examples=60, deadline=None)
@given(st.dictionaries(st.sampled_from(["center", "size", "rotation_deg", "radius", "x"]), st.from_type(object)))
def test_any_garbage_entry_is_a_clean_error_or_a_box(entry):
    try:
        ob = obstacles_from_dict({"box": [entry]})
    except InvalidParameter as e:
        assert "\n" not in str(e)
    else:
        assert ob.boxes[0].size[0] > 0


def test_with_sphere_and_with_box_append_replace_and_check_as_a_file_entry():
    ob = Obstacles().with_sphere((0.0, 0.1, -0.8), 0.05).with_box((0.1, 0.0, -0.9), (0.2, 0.1, 0.05), 30.0)
    assert ob.spheres == (Sphere((0.0, 0.1, -0.8), 0.05),) and ob.boxes == (
        Box((0.1, 0.0, -0.9), (0.2, 0.1, 0.05), 30.0),
    )
    moved = ob.with_sphere((0.2, 0.2, -0.7), 0.01, 0).with_box((0.0, 0.0, -1.0), (0.1, 0.1, 0.1), k=0)
    assert moved.spheres == (Sphere((0.2, 0.2, -0.7), 0.01),) and moved.boxes == (
        Box((0.0, 0.0, -1.0), (0.1, 0.1, 0.1)),
    )
    assert obstacles_from_dict(moved.to_dict()) == moved  # what the app edits writes and reads back as it was
    with pytest.raises(InvalidParameter, match=r"^sphere 2: radius must be > 0 \[m\], got -0.01$"):
        ob.with_sphere((0.0, 0.0, -0.8), -0.01)
    with pytest.raises(InvalidParameter, match="box 1: size along z must be > 0"):
        ob.with_box((0.0, 0.0, -0.8), (0.1, 0.1, 0.0), k=0)
    with pytest.raises(InvalidParameter, match="sphere 2: center"):
        ob.with_sphere((0.0, math.nan, -0.8), 0.01)
    planar = obstacles_from_dict({"circle": [{"center": [0.0, 0.0], "radius": 0.01}]})
    with pytest.raises(InvalidParameter, match="a box is a spatial robot's obstacle; these obstacles are planar"):
        planar.with_box((0.0, 0.0, -0.8), (0.1, 0.1, 0.1))  # never a silent drop of the circles


def test_a_planar_file_for_a_delta_and_the_reverse_are_refused_in_one_line(cell, capsys):
    robot, ob, d = cell
    planar = DOCS / "obstacles_example.toml"
    start, goal = [str(v) for v in START], [str(v) for v in GOAL]
    args = ["plan", "--robot", str(d / "robot.toml"), "--start", *start, "--goal", *goal, "--obstacles", str(planar)]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "planar obstacles ([[circle]], [[polygon]])" in err and "[[sphere]]" in err
    with pytest.raises(InvalidParameter, match="spatial obstacles .* for the planar 3RRR"):
        clearance(PAPER_ROBOT.manipulator, [[0.0, 0.2, 0.5]], ob)
    assert (
        main(
            ["plan", "--start", "-0.045", "0.215", "30deg", "--goal", "0.14", "-0.18", "30deg"]
            + ["--obstacles", str(d / "scene.toml")]
        )
        == 2
    )
    assert "spatial obstacles" in capsys.readouterr().err


def test_colliding_endpoints_are_told_in_one_line_and_the_wall_needs_no_margin(cell):
    robot, ob, _ = cell
    inside_wall = (0.0, -0.18, -0.80)
    with pytest.raises(
        InvalidTask, match=r"the goal is in collision: (platform|forearm \d|upper arm \d) touches box 3"
    ) as e:
        plan(robot, START, inside_wall, obstacles=ob)
    assert "\n" not in str(e.value)
    # z between the endpoints' only is below the wall's top: the graph planner widens its z layers by itself
    res = plan(robot, START, GOAL, obstacles=ob)
    assert res.feasible and np.asarray(res.waypoints)[:, 2].max() > -0.75 + 0.01


def _elbows(m, p):
    """Independent elbow-out IK: E_i (3, 3) of pose p by dense sampling of the elbow circle and bisection."""
    out = []
    for i, phi in enumerate(np.radians(m.chain_angles_deg)):
        u = np.array([math.cos(phi), math.sin(phi), 0.0])
        b, pi = m.base_radius * u, p + m.platform_radius * u
        la, lb = m.upper_arm[i], m.forearm[i]

        def f(t, b=b, pi=pi, u=u, la=la, lb=lb):
            e = b + la * (np.cos(t)[..., None] * u - np.sin(t)[..., None] * np.array([0, 0, 1.0]))
            return np.linalg.norm(pi - e, axis=-1) - lb

        t = np.linspace(-math.pi, math.pi, 4001)
        v = f(t)
        k = np.flatnonzero(np.sign(v[:-1]) != np.sign(v[1:]))
        roots = []
        for j in k:
            lo, hi = t[j], t[j + 1]
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if np.sign(f(np.array(mid))) == np.sign(f(np.array(lo))) else (lo, mid)
            roots.append(0.5 * (lo + hi))
        th = max(roots, key=math.cos)  # elbow out: the larger cos theta
        out.append((b, b + la * (math.cos(th) * u - math.sin(th) * np.array([0, 0, 1.0])), pi))
    return out


def _own_clearance(m, p, ob, r, step=2e-4):
    """Dense points on the six link axes (every `step`) and on the platform disk, exact distances to the boxes and
    spheres, minus r: an upper bound of the clearance within `step`."""
    pts = []
    for b, e, pi in _elbows(m, np.asarray(p, float)):
        for a, c in ((b, e), (e, pi)):
            n = int(np.linalg.norm(c - a) / step) + 2
            pts.append(a + np.linspace(0, 1, n)[:, None] * (c - a))
    rr, th = np.meshgrid(np.linspace(0, m.platform_radius, 41), np.linspace(0, 2 * math.pi, 361))
    pts.append(np.stack([p[0] + rr * np.cos(th), p[1] + rr * np.sin(th), np.full_like(rr, p[2])], -1).reshape(-1, 3))
    q = np.concatenate(pts)
    best = np.inf
    for s in ob.spheres:
        best = min(best, np.linalg.norm(q - s.center, axis=1).min() - s.radius)
    for bx in ob.boxes:
        t = math.radians(bx.rotation_deg)
        d = q - np.array(bx.center)
        u = np.stack([math.cos(t) * d[:, 0] + math.sin(t) * d[:, 1], -math.sin(t) * d[:, 0] + math.cos(t) * d[:, 1]])
        e = np.maximum(np.abs(np.vstack([u, d[:, 2]])) - np.array(bx.size)[:, None] / 2, 0)
        best = min(best, np.sqrt((e**2).sum(0)).min())
    return best - r


def _dense(wp, step):
    out = [wp[:1]]
    for a, b in zip(wp[:-1], wp[1:], strict=True):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        out.append(a + np.linspace(0, 1, n + 1)[1:, None] * (b - a))
    return np.concatenate(out)


def test_the_graph_planner_rises_over_the_bin_wall_clear_at_every_point(cell):
    robot, ob, _ = cell
    m = robot.manipulator
    assert (clearance(m, [START, GOAL], ob, robot.link_radius).value > 0).all()
    res = plan(robot, START, GOAL, obstacles=ob, graph_settings=GraphSettings(turn_margin=0.08))
    wp = np.asarray(res.waypoints)
    assert res.feasible and wp[:, 2].max() > -0.75 + 0.01  # over the wall's top plus the link radius
    pts = _dense(wp, 0.002)
    mine = np.array([_own_clearance(m, p, ob, robot.link_radius) for p in pts])
    theirs = clearance(m, pts, ob, robot.link_radius).value
    assert mine.min() > -2e-4  # clear by the independent model, to its sampling step
    assert np.abs(mine - theirs).max() < 5e-4  # the two models agree everywhere along the path
