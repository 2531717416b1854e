"""Planning around obstacles (issue 19): detours that are clear at every point by a hand-written capsule model,
the graph planner against a grid search, blocked tasks, colliding endpoints, and check-path on the free plan."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from rmp.arch import nominal_icn
from rmp.cli import main
from rmp.collision.clearance import clearance
from rmp.collision.obstacles import Circle, Obstacles, load_obstacles
from rmp.errors import InvalidTask
from rmp.io.assets import estimator_for
from rmp.io.robot import PAPER_ROBOT
from rmp.io.taskfile import plan_result, read_task_file
from rmp.maps.reliable_cicn import reliable_cicn_at
from rmp.paths.sample import sample_path
from rmp.planning.run import run_plan
from rmp.reliability.estimator import p_bar_f
from tests.collision.test_clearance import hand_clearance

DATA = Path(__file__).resolve().parents[1] / "data"
FIXTURE = DATA / "obstacles_task1.toml"
A = math.pi / 6
START, GOAL = (-0.045, 0.215, A), (0.14, -0.18, A)
M = PAPER_ROBOT.manipulator
R = PAPER_ROBOT.link_radius


@pytest.fixture(scope="module")
def planned():
    fmap, free = run_plan(START, GOAL)
    ob = load_obstacles(FIXTURE)
    _, graph = run_plan(START, GOAL, obstacles=ob, fmap=fmap)
    return fmap, free, ob, graph


def _hand_clear_everywhere(wp, ob, step=0.00025):
    """The smallest clearance along the path every `step` [m], by the hand-written capsule model."""
    sm = sample_path(M, wp, step=step, max_dicn=1.0)
    circles = [(c.center, c.radius) for c in ob.circles]
    return min(hand_clearance(M, p, circles, R) for p in sm.poses)


def test_the_fixture_lies_on_the_obstacle_free_plan(planned):
    fmap, free, ob, _ = planned
    assert free.feasible
    assert _hand_clear_everywhere(free.waypoints, ob, 0.001) < -0.003  # the free plan drives a link through it


@pytest.mark.slow
def test_the_graph_planner_detours_and_is_clear_at_every_point(planned):
    fmap, free, ob, graph = planned
    assert graph.feasible and graph.path.clearance.min > 0
    assert graph.path_length > 1.1 * free.path_length  # a detour, not a nudge
    assert _hand_clear_everywhere(graph.waypoints, ob) > 0
    d = graph.to_dict()
    assert d["obstacles"] == ob.to_dict() and d["link_radius_m"] == R and d["min_clearance_m"] > 0


@pytest.mark.slow
def test_ompl_detours_with_the_same_motion_validator(planned):
    pytest.importorskip("ompl")
    from rmp.planning.ompl import plan_ompl

    fmap, free, ob, graph = planned
    est = estimator_for(PAPER_ROBOT)
    r = plan_ompl(
        M,
        est,
        START,
        GOAL,
        cicn=fmap.cicn,
        reliable_cicn=reliable_cicn_at(fmap, A),
        algorithm="rrtstar",
        time_limit=10.0,
        max_motion_checks=4000,
        seed=0,
        obstacles=ob,
    )
    assert r.feasible and r.path_length > 1.1 * free.path_length
    assert _hand_clear_everywhere(r.waypoints, ob) > 0


@pytest.mark.slow
def test_the_ga_penalises_collisions_and_its_final_check_holds_the_clearance(planned):
    """The GA's samples in collision are penalised (its plan moves off the fixture); whatever it returns carries the
    exact clearance check: feasible only when clear at every point by the hand model."""
    fmap, free, ob, graph = planned
    _, ga_free = run_plan(START, GOAL, planner="ga", seed=0, fmap=fmap)
    _, ga = run_plan(START, GOAL, planner="ga", seed=0, fmap=fmap, obstacles=ob)
    assert not np.array_equal(ga.waypoints, ga_free.waypoints)
    hand = _hand_clear_everywhere(ga.waypoints, ob, 0.0005)
    assert hand > _hand_clear_everywhere(ga_free.waypoints, ob, 0.0005)  # it moved off the fixture
    assert ga.path.clearance.min == pytest.approx(hand, abs=2e-4)
    assert ga.feasible == (not ga.path.violations())
    assert hand > 0  # the GA detours and is clear everywhere by the hand model; whether its plan is also reliable
    # (the far route, `tests/planning/test_ga_obstacles.py`) its flag says, never hidden
    assert not any("touches" in v for v in ga.path.violations())


def _grid_search_length(fmap, ob, h=0.00125):
    """Shortest 16-connected lattice path (spacing h) over the nodes that meet the constraint and are clear:
    the free space sampled, written here independently of the planner (no exact edge check)."""
    est = estimator_for(PAPER_ROBOT)
    rc = reliable_cicn_at(fmap, A)
    n = int(math.ceil(0.26 / h))
    ax = np.arange(-n, n + 1) * h
    X, Y = np.meshgrid(ax, ax)
    P = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, A)])
    v = nominal_icn(M, P)
    ok = (v > rc) & (p_bar_f(est, P, v, fmap.cicn) <= 0.001) & (clearance(M, P, ob, R).value > 0)
    ok = ok.reshape(X.shape)
    idx = np.arange(X.size).reshape(X.shape)
    rows, cols, w = [], [], []
    for dx, dy in [(1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 2), (2, -1), (1, -2)]:
        ys, ye, xs, xe = max(0, -dy), len(ax) - max(0, dy), max(0, -dx), len(ax) - max(0, dx)
        both = ok[ys:ye, xs:xe] & ok[ys + dy : ye + dy, xs + dx : xe + dx]
        rows.append(idx[ys:ye, xs:xe][both])
        cols.append(idx[ys + dy : ye + dy, xs + dx : xe + dx][both])
        w.append(np.full(both.sum(), h * math.hypot(dx, dy)))
    g = csr_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))), shape=(X.size, X.size))
    near = lambda p: int(idx[int(round((p[1] + n * h) / h)), int(round((p[0] + n * h) / h))])
    s, t = near(START), near(GOAL)
    assert ok.ravel()[s] and ok.ravel()[t]
    return float(dijkstra(g, directed=False, indices=s)[t])


def test_the_graph_planner_is_within_10_percent_of_a_grid_search(planned):
    fmap, free, ob, graph = planned
    grid = _grid_search_length(fmap, ob)
    assert abs(graph.path_length - grid) <= 0.10 * grid, (graph.path_length, grid)


def test_a_blocked_task_is_told_infeasible_in_one_line(planned):
    fmap = planned[0]
    wall = Obstacles((Circle((0.025, 0.08), 0.01),))
    assert (clearance(M, np.array([START, GOAL]), wall, R).value > 0).all()  # the endpoints are clear
    for planner in ("graph",):
        with pytest.raises(InvalidTask, match="not connected by any motion .* clear of the 1 obstacle everywhere"):
            run_plan(START, GOAL, obstacles=wall, fmap=fmap, planner=planner)


def test_an_endpoint_in_collision_is_refused_naming_the_obstacle(planned):
    fmap = planned[0]
    post = Obstacles((Circle((0.3, 0.3), 0.01), Circle((0.14, -0.18), 0.01)))
    for planner in ("graph", "ga"):
        with pytest.raises(InvalidTask, match=r"the goal is in collision: platform touches circle 2 \(center"):
            run_plan(START, GOAL, obstacles=post, fmap=fmap, planner=planner)


def test_check_path_on_the_obstacle_free_plan_finds_the_collision(tmp_path, capsys, planned):
    plan = tmp_path / "free.json"
    assert (
        main(["plan", "--start", "-0.045", "0.215", "30deg", "--goal", "0.14", "-0.18", "30deg", "--json", str(plan)])
        == 0
    )
    capsys.readouterr()
    assert main(["check-path", "--path", str(plan), "--obstacles", str(FIXTURE), "--samples", "100", "--json"]) == 3
    out = capsys.readouterr()
    d = json.loads(out.out)
    assert out.err.startswith("rmp: the path fails its check: clearance ")  # exit 3: not reliable, and says where
    assert d["feasible"] is False and d["min_clearance_m"] < -0.003
    assert d["min_clearance_obstacle"].startswith("circle 1") and len(d["min_clearance_at"]) == 3
    assert any("touches circle 1" in v for v in d["violations"])
    # the same plan without obstacles is feasible, and has no clearance keys
    assert main(["check-path", "--path", str(plan), "--samples", "100", "--json"]) == 0
    d0 = json.loads(capsys.readouterr().out)
    assert d0["feasible"] is True and "min_clearance_m" not in d0


def test_a_plan_json_restores_its_obstacles(tmp_path, capsys, planned):
    fmap, free, ob, graph = planned
    out = tmp_path / "p.json"
    assert (
        main(
            [
                "plan",
                "--start",
                "-0.045",
                "0.215",
                "30deg",
                "--goal",
                "0.14",
                "-0.18",
                "30deg",
                "--obstacles",
                str(FIXTURE),
                "--json",
                str(out),
            ]
        )
        == 0
    )
    capsys.readouterr()
    loaded = read_task_file(out.read_text())
    assert loaded.task.obstacles == ob
    r = plan_result(M, estimator_for(PAPER_ROBOT), fmap, loaded)
    assert r.obstacles == ob and r.path.clearance.min == pytest.approx(graph.path.clearance.min, abs=1e-12)
    # the free plan loaded with the fixture's obstacles is judged against them
    d = json.loads(out.read_text())
    d["waypoints"] = free.waypoints.tolist()
    assert not plan_result(M, estimator_for(PAPER_ROBOT), fmap, read_task_file(json.dumps(d))).feasible


def test_the_field_is_cached_on_disk(tmp_path, monkeypatch):
    from rmp.planning import field

    monkeypatch.setenv("RMP_CACHE", str(tmp_path))
    monkeypatch.setattr(field, "_FIELDS", {})
    monkeypatch.setattr(field, "_CLEAR", {})
    est = estimator_for(PAPER_ROBOT)
    f = field.field_for(M, est, A, 0.005)
    c = field.clear_field(M, f, load_obstacles(FIXTURE), R)
    files = sorted(p.name.split("-")[0] for p in (tmp_path / "fields").iterdir())
    assert files == ["clear", "icn"]
    monkeypatch.setattr(field, "_FIELDS", {})
    monkeypatch.setattr(field, "_CLEAR", {})
    monkeypatch.setattr(field, "nominal_icn", None)  # a rebuild would fail: the files are read
    monkeypatch.setattr(field, "is_clear", None)
    f2 = field.field_for(M, est, A, 0.005)
    assert np.array_equal(f2.icn, f.icn) and np.array_equal(f2.p_f, f.p_f)
    assert np.array_equal(field.clear_field(M, f2, load_obstacles(FIXTURE), R), c) and (~c).any()
