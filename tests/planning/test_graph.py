"""The graph planner: optimal up to its lattice, then any-angle; exact constraint checks throughout."""

import math
import threading

import numpy as np
import pytest

from rmp.arch.rrr3.model import PAPER
from rmp.errors import InvalidTask
from rmp.io.assets import load_estimator, load_paper_map
from rmp.io.robot import PAPER_ROBOT
from rmp.maps.reliable_cicn import reliable_cicn_at
from rmp.paths.check import check_path
from rmp.planning.graph import Field, GraphSettings, plan_graph, solve_on_field
from rmp.planning.layers import _lattice_graph

TASK1 = ((-0.045, 0.215, math.pi / 6), (0.14, -0.18, math.pi / 6))
TASK2 = ((0.21, -0.035, math.pi / 6), (0.14, -0.18, math.pi / 6))


@pytest.fixture(scope="module")
def est():
    return load_estimator("first-order")


@pytest.fixture(scope="module")
def rc():
    return reliable_cicn_at(load_paper_map(), math.pi / 6)


def _synthetic(center=(0.0, 0.0), radius=0.0):
    """A field whose 'ICN' is the distance to a disk (threshold 0): free space, or one circular obstacle."""
    axis = np.arange(-0.2, 0.2 + 1e-9, 0.0025)
    X, Y = np.meshgrid(axis, axis)
    icn = np.hypot(X - center[0], Y - center[1]) - radius
    f = Field(x=axis, y=axis.copy(), icn=icn, p_f=np.zeros_like(icn), alpha=0.0)

    def ok(a, b, last=False):  # the exact test: the segment misses the disk
        if radius == 0:
            return True
        c, d = np.asarray(center), b[:2] - a[:2]
        t = np.clip(np.dot(c - a[:2], d) / max(np.dot(d, d), 1e-30), 0, 1)
        return bool(np.linalg.norm(a[:2] + t * d - c) > radius)

    valid, adj = _lattice_graph(f, 0.0, 1.0, 0.0)
    return f, valid, adj, ok


def test_free_space_gives_the_straight_line():
    f, valid, adj, ok = _synthetic()
    a, b = np.array([-0.15, -0.1, 0.0]), np.array([0.13, 0.12, 0.0])
    pts, lattice = solve_on_field(f, valid, adj, a, b, ok, GraphSettings())
    assert len(pts) == 2 and np.allclose(pts, [a, b])
    assert np.linalg.norm(np.diff(lattice[:, :2], axis=0), axis=1).sum() >= np.linalg.norm(b - a) - 1e-12


def test_circular_obstacle_matches_the_analytic_tangent_path():
    r = 0.06
    f, valid, adj, ok = _synthetic(radius=r)
    a, b = np.array([-0.15, 0.01, 0.0]), np.array([0.15, -0.02, 0.0])
    pts, lattice = solve_on_field(f, valid, adj, a, b, ok, GraphSettings(smoothing_rounds=30))
    da, db = np.linalg.norm(a[:2]), np.linalg.norm(b[:2])
    angle = math.acos(np.dot(a[:2], b[:2]) / (da * db)) - math.acos(r / da) - math.acos(r / db)
    exact = math.sqrt(da**2 - r**2) + math.sqrt(db**2 - r**2) + r * angle  # tangent, arc, tangent
    length = np.linalg.norm(np.diff(pts[:, :2], axis=0), axis=1).sum()
    bound = np.linalg.norm(np.diff(lattice[:, :2], axis=0), axis=1).sum()
    assert exact <= length <= exact * 1.01  # a polygon outside the disk is a little longer than the arc
    assert length <= bound
    assert all(ok(p, q) for p, q in zip(pts[:-1], pts[1:]))


def test_paper_tasks_give_short_reliable_motions_that_pass_check_path(est, rc):
    for task in (TASK1, TASK2):
        r = plan_graph(PAPER, est, *task, reliable_cicn=rc)
        assert r.planner == "graph" and r.feasible and r.bound_length_m >= r.path_length
        fine = check_path(
            PAPER_ROBOT,
            r.waypoints,
            estimator=est,
            threshold=r.threshold,
            max_p_f=r.max_p_f,
            step=0.000125,
            samples=None,
        )  # independent, at four times the resolution
        assert fine.samples.icn[1:-1].min() > r.threshold and fine.max_p_f <= r.max_p_f
        assert len(r.waypoints) <= 12
    r2 = plan_graph(PAPER, est, *TASK2, reliable_cicn=rc)
    assert r2.path_length < 0.25  # the GA's plans of task 2 are about 0.4 m


def test_unreliable_strategy_only_keeps_icn_above_cicn(est, rc):
    r = plan_graph(PAPER, est, *TASK1, strategy="unreliable", reliable_cicn=rc)
    rel = plan_graph(PAPER, est, *TASK1, reliable_cicn=rc)
    assert r.feasible and r.max_p_f == 1.0 and r.path.min_icn > 0.1
    assert r.path_length <= rel.path_length + 1e-9 and r.path.max_p_f > rel.path.max_p_f


def test_deterministic_and_cancellable(est, rc):
    a = plan_graph(PAPER, est, *TASK1, reliable_cicn=rc)
    b = plan_graph(PAPER, est, *TASK1, reliable_cicn=rc)
    np.testing.assert_array_equal(a.waypoints, b.waypoints)
    stop = threading.Event()
    stop.set()
    with pytest.raises(InvalidTask, match="cancelled"):
        plan_graph(PAPER, est, *TASK1, reliable_cicn=rc, cancel=stop)


def test_infeasible_task_names_the_constraint(est):
    """At ICN > 0.3 the workspace at 30 deg falls apart into three islands near its edges (measured on a
    2.5 mm grid); a task from one island to another cannot be planned."""
    a, b = (0.049, -0.207, math.pi / 6), (-0.202, 0.065, math.pi / 6)
    from rmp.arch.rrr3.kernels import nominal_icn

    assert (nominal_icn(PAPER, np.array([a, b])) > 0.305).all()
    with pytest.raises(InvalidTask, match=r"not connected .* ICN > Reliable CICN 0.3000 and P_F <= 0.001"):
        plan_graph(PAPER, est, a, b, reliable_cicn=0.3)


def test_risk_weight_trades_length_for_lower_risk(est, rc):
    plain = plan_graph(PAPER, est, *TASK1, strategy="unreliable", reliable_cicn=rc)
    safe = plan_graph(
        PAPER, est, *TASK1, strategy="unreliable", reliable_cicn=rc, settings=GraphSettings(risk_weight=50.0)
    )
    assert safe.path_length > plain.path_length and safe.path.mean_p_f < plain.path.mean_p_f


@pytest.mark.slow
def test_lazy_validation_routes_around_a_wall_the_lattice_cannot_see():
    """A thin wall between two lattice columns: the lattice path crosses it, the exact check removes those
    edges, and the search goes round the wall's end."""
    f, valid, adj, _ = _synthetic()
    wall_x, wall_top = 0.00125, 0.01

    def ok(a, b, last=False):
        if (a[0] - wall_x) * (b[0] - wall_x) > 0:
            return True
        t = (wall_x - a[0]) / (b[0] - a[0])
        return bool(abs(a[1] + t * (b[1] - a[1])) > wall_top)  # the wall is |y| <= wall_top at x = wall_x

    a, b = np.array([-0.05, 0.0, 0.0]), np.array([0.05, 0.0, 0.0])
    pts, lattice = solve_on_field(f, valid, adj, a, b, ok, GraphSettings())
    assert all(ok(p, q) for p, q in zip(lattice[:-1], lattice[1:]))
    assert all(ok(p, q) for p, q in zip(pts[:-1], pts[1:]))
    assert np.abs(lattice[:, 1]).max() > wall_top  # it went round an end of the wall
    exact = 2 * math.hypot(0.05, wall_top)  # to the wall's tip and on to the goal
    length = np.linalg.norm(np.diff(pts[:, :2], axis=0), axis=1).sum()
    assert exact <= length <= exact * 1.02
