"""A Delta must rise over a wall whose top is above its endpoints, at equal start and goal z (issue 28, section 4):
the graph planner widens its z layers beyond the endpoints' by itself, the GA's route seeds come from a roadmap over
several z layers and its mutation moves waypoints in z. Each plan is judged by an independent model: dense points
along the path, own elbow-out IK and exact distances to the boxes and spheres (clear), own Jacobians and numpy
singular values (ICN > CICN everywhere)."""

import math

import numpy as np
import pytest

from rmp.collision.obstacles import obstacles_from_dict
from rmp.io.robot import load_robot
from rmp.planning.ga_routes import ROUTE_Z_MARGIN
from rmp.planning.layers import WIDEN_MARGINS, wider_margins
from rmp.planning.run import plan
from tests.collision.test_delta_obstacles import HIDDEN, SCENE, _dense, _elbows, _own_clearance

START, GOAL = (0.0, -0.32, -0.78), (0.05, 0.05, -0.78)  # in the bin and over the belt, both below the wall's top
WALL_TOP = -0.75


@pytest.fixture(scope="module")
def cell(tmp_path_factory):
    import tomllib

    d = tmp_path_factory.mktemp("walls")
    (d / "robot.toml").write_text(HIDDEN)
    return load_robot(d / "robot.toml"), obstacles_from_dict(tomllib.loads(SCENE))


def _own_icn(m, p):
    """ICN = 1 / cond(A^-1 B) from the independent elbows: rows s_i = (P_i - E_i) / L_B,i of A, B_ii = s_i . dE_i /
    dtheta_i, numpy singular values."""
    rows, b = [], []
    for i, (base, e, pi) in enumerate(_elbows(m, np.asarray(p, float))):
        v = (e - base) / m.upper_arm[i]  # cos(theta) u - sin(theta) e_z
        u = np.array([v[0], v[1], 0.0]) / max(math.hypot(v[0], v[1]), 1e-300)
        c, s = float(v @ u), -float(v[2])
        de = m.upper_arm[i] * (-s * u - c * np.array([0.0, 0.0, 1.0]))
        si = (pi - e) / m.forearm[i]
        rows.append(si)
        b.append(float(si @ de))
    sv = np.linalg.svd(np.array(rows) / np.array(b)[:, None], compute_uv=False)
    return float(sv.min() / sv.max())


def _judge(robot, ob, res):
    """The plan's top z, its length, and its least clearance and ICN by the independent model (2 mm apart)."""
    m = robot.manipulator
    wp = np.asarray(res.waypoints)
    assert np.allclose(wp[0], START) and np.allclose(wp[-1], GOAL)
    pts = _dense(wp, 0.002)
    clear = min(_own_clearance(m, p, ob, robot.link_radius) for p in pts)
    icn = min(_own_icn(m, p) for p in pts)
    return float(wp[:, 2].max()), float(np.linalg.norm(np.diff(wp, axis=0), axis=1).sum()), clear, icn


def test_the_independent_icn_matches_the_planner_s(cell):
    from rmp.arch import nominal_icn

    m = cell[0].manipulator
    poses = np.array([START, GOAL, (0.03, -0.15, -0.7), (-0.2, 0.1, -0.85)])
    assert np.allclose([_own_icn(m, p) for p in poses], nominal_icn(m, poses), atol=1e-6)


def test_the_graph_planner_rises_over_the_wall_at_equal_start_and_goal_z(cell):
    robot, ob = cell
    res = plan(robot, START, GOAL, obstacles=ob)
    top, length, clear, icn = _judge(robot, ob, res)
    assert res.feasible and top > WALL_TOP + robot.link_radius
    assert clear > 0 and icn > robot.cicn
    assert length < 0.45  # straight over the wall (0.38 m as the crow flies), not round it


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_ga_rises_over_the_wall_at_equal_start_and_goal_z(cell, seed):
    robot, ob = cell
    res = plan(robot, START, GOAL, obstacles=ob, planner="ga", seed=seed)
    top, length, clear, icn = _judge(robot, ob, res)
    assert res.feasible and top > WALL_TOP + robot.link_radius
    assert clear > 0 and icn > robot.cicn
    assert length < 0.5


def test_the_widening_is_bounded_by_the_map_s_z_range():
    assert wider_margins(-0.78, -0.78, 0.0, (-0.93, -0.48)) == [0.05, 0.1, 0.2, pytest.approx(0.3)]
    assert wider_margins(-0.8, -0.7, 0.1, (-0.83, -0.68)) == []  # the range already searched reaches both ends
    assert wider_margins(0.0, 0.0, 0.0, (-math.inf, math.inf)) == list(WIDEN_MARGINS[:-1]) + [WIDEN_MARGINS[-1]]
    assert ROUTE_Z_MARGIN > 0
