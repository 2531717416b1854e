"""The GA among obstacles: where the graph planner finds a clear route, the GA's plans are clear and reliable too in
most seeds, by the exact path check and by the test's own models (a hand-written capsule clearance, the nominal ICN
and P_bar_F on dense samples), and a GA plan that is not clear never passes for one.

The scenes of outside reports: the paper's robot with link radius 6 mm at alpha = pi/6, one disc of 14.6 mm near the
start of task 1. The GA's first population was drawn without the obstacles, so every individual crossed the disc with
the platform; its penalty ranked collisions against each other only, and every seed returned a colliding plan.
Then the fixture of tests/data/obstacles_task1.toml with 5 mm links: the only clear and reliable detour runs round
the far side of the upper singular region, through a narrow strip where P_bar_F <= EPS binds. A uniform population
holds no path in that class (each one fails at 9 or more samples), so the GA converged on the near corridor, below
the Reliable CICN beside the fixture, in 3 of 3 seeds. The first population now holds route seeds through the whole
workspace (`rmp.planning.ga_routes`)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import rmp
from rmp.arch import nominal_icn
from rmp.collision.obstacles import load_obstacles, obstacles_from_dict
from rmp.errors import InvalidTask
from rmp.io.assets import estimator_for
from rmp.maps.reliable_cicn import reliable_cicn_at
from rmp.planning.ga import GASettings
from rmp.reliability.constants import DEFAULT_MAX_P_F
from rmp.reliability.estimator import p_bar_f
from tests.collision.test_clearance import hand_clearance

FIXTURE = Path(__file__).resolve().parents[1] / "data" / "obstacles_task1.toml"
START, GOAL = (-0.045, 0.215, math.pi / 6), (0.14, -0.18, math.pi / 6)
SCENES = {  # name -> (discs (center [m], radius [m]), link radius [m]); the graph planner detours round each
    "disc by the start, 6 mm links": ([([-0.0977, 0.2215], 0.0146)], 0.006),
    "disc left of the start, 6 mm links": ([([-0.1614, 0.1932], 0.0146)], 0.006),
}
# where the GA failed in 3 of 3 seeds before the route seeds (GA lengths 1.03-1.05 x the graph planner's now):
FAR_SIDE = {
    # the fixture: round the far side of the upper singular region
    "fixture of obstacles_task1.toml, 5 mm links": ([([-0.095, 0.03], 0.01)], 0.005),
    # a disc below left: its links' band blocks the approach to the goal, the detour runs round the goal's right
    "disc below left, 5 mm links": ([([-0.2, -0.2], 0.01)], 0.005),
}
# a near-side block: a disc right of the goal whose band cuts the free plan; the detour stays in the near corridor
NEAR_SIDE = {"disc right of the goal, 5 mm links": ([([0.25, -0.05], 0.01)], 0.005)}
BLOCKED = ([([0.025, 0.08], 0.01)], 0.005)  # no clear motion (the graph planner says so)


def _robot(link_radius: float) -> rmp.Robot:
    from dataclasses import replace

    return replace(rmp.load_robot(), link_radius=link_radius)


def _obstacles(discs):
    return obstacles_from_dict({"circle": [{"center": c, "radius": r} for c, r in discs]})


def _own_check(robot: rmp.Robot, wp: np.ndarray, discs, radius: float) -> tuple[float, float, float]:
    """(smallest clearance [m] by the hand capsule model, smallest ICN, largest P_bar_F) on samples every 0.5 mm of
    each straight segment (in x, y; alpha interpolated), the endpoints left out."""
    pts = []
    for a, b in zip(wp[:-1], wp[1:]):
        t = np.linspace(0.0, 1.0, 2 + int(np.hypot(*(b - a)[:2]) / 5e-4))[1:]
        pts.append(a + t[:, None] * (b - a))
    poses = np.concatenate(pts)[:-1]
    m = robot.manipulator
    icn = nominal_icn(m, poses)
    thr = reliable_cicn_at(rmp.failure_map(robot), float(wp[0, 2]))
    p = p_bar_f(estimator_for(robot), poses, icn, thr)
    return min(hand_clearance(m, q, discs, radius) for q in poses), float(icn.min()), float(p.max())


ALL_SCENES = {**SCENES, **FAR_SIDE, **NEAR_SIDE}


@pytest.mark.slow
@pytest.mark.parametrize("scene", list(ALL_SCENES))
def test_ga_plans_are_clear_and_reliable_where_the_graph_planner_finds_a_route(scene):
    """Seeds 1, 2, 3: at least 2 plans that exit 0, each clear and reliable by the exact check (`rmp.check_path`)
    and by the test's own models; never a plan that passes while it is not."""
    discs, radius = ALL_SCENES[scene]
    robot, obstacles = _robot(radius), _obstacles(discs)
    graph = rmp.plan(robot, START, GOAL, obstacles=obstacles)
    assert graph.feasible  # the graph planner's route exists
    thr = reliable_cicn_at(rmp.failure_map(robot), START[2])
    good = []
    for seed in (1, 2, 3):
        result = rmp.plan(robot, START, GOAL, planner="ga", seed=seed, obstacles=obstacles)
        wp = result.waypoints
        own, low, p_max = _own_check(robot, wp, discs, radius)
        exact = rmp.check_path(robot, wp, threshold="reliable", obstacles=obstacles, samples=None)
        assert exact.feasible == result.feasible == (result.failure() is None)
        if result.feasible:  # what a caller sees as a success is clear and reliable by the test's own models too
            assert own > 0 and low > thr and p_max <= DEFAULT_MAX_P_F, (seed, own, low, p_max)
            assert result.path_length <= 1.25 * graph.path_length, (seed, result.path_length, graph.path_length)
            good.append(seed)
        else:  # and what is not says so (`rmp plan` then exits 3)
            assert result.failure() is not None
    assert len(good) >= 2, f"{scene}: only seeds {good} of 1, 2, 3 clear and reliable"


def test_the_fixture_scene_is_the_one_of_the_data_file():
    assert _obstacles(FAR_SIDE["fixture of obstacles_task1.toml, 5 mm links"][0]) == load_obstacles(FIXTURE)


def test_the_first_population_holds_the_far_route_round_the_fixture():
    """Route seeds: the first population holds paths round the far side that pass the exact check (a uniform
    population holds none: each fails at 9 or more of the GA's samples)."""
    discs, radius = FAR_SIDE["fixture of obstacles_task1.toml, 5 mm links"]
    robot, obstacles = _robot(radius), _obstacles(discs)
    result = rmp.plan(
        robot, START, GOAL, planner="ga", seed=1, obstacles=obstacles, ga_settings=GASettings(max_generations=1)
    )
    check = dict(threshold=result.icn_threshold, obstacles=obstacles, samples=None, step=0.002)
    ok = [path for path in result.population if rmp.check_path(robot, path, **check).feasible]
    assert len(ok) >= 10
    assert all(path[:, 0].max() > 0.05 for path in ok)  # round the right of the upper singular region


def test_a_ga_plan_on_a_blocked_task_is_flagged_never_passed_off():
    discs, radius = BLOCKED
    robot, obstacles = _robot(radius), _obstacles(discs)
    with pytest.raises(InvalidTask, match="not connected"):
        rmp.plan(robot, START, GOAL, obstacles=obstacles)
    result = rmp.plan(
        robot, START, GOAL, planner="ga", seed=1, obstacles=obstacles, ga_settings=GASettings(max_generations=500)
    )
    assert not result.feasible and result.failure() is not None and result.path.violations()


def test_the_ga_starts_from_a_population_clear_of_the_obstacles():
    from rmp.planning.ga import GA_CLEARANCE_MARGIN
    from rmp.planning.ga_population import _clear_segments, initial_population

    discs, radius = SCENES["disc by the start, 6 mm links"]
    robot = _robot(radius)
    obstacles = obstacles_from_dict({"circle": [{"center": c, "radius": r} for c, r in discs]})
    clear = _clear_segments(robot.manipulator, obstacles, radius + GA_CLEARANCE_MARGIN, 0.005)
    wp = initial_population(robot.manipulator, np.array(START), np.array(GOAL), 8, 40, np.random.default_rng(0), clear)
    drawn_clear = np.array([bool(clear(path[:-1], path[1:]).all()) for path in wp])
    assert drawn_clear.sum() >= 4  # enough for selection to work on (the rest fall back to valid, and are penalised)
    for path in wp[drawn_clear]:
        for a, b in zip(path[:-1], path[1:]):
            for t in np.linspace(0.0, 1.0, 25):
                p = a + t * (b - a)
                assert hand_clearance(robot.manipulator, p, discs, radius) > 0, (path.tolist(), t)
