"""The GA among obstacles: where the graph planner finds a clear route, the GA's plans are clear too in most seeds,
by the exact path check and by the test's own clearance model, and a GA plan that is not clear never passes for one.

The scene of an outside report: the paper's robot with link radius 6 mm at alpha = pi/6, one disc of 14.6 mm near
the start of task 1. The GA's first population was drawn without the obstacles, so every individual crossed the disc
with the platform; its penalty ranked collisions against each other only, and every seed returned a colliding plan."""

from __future__ import annotations

import math

import numpy as np
import pytest

import rmp
from rmp.collision.obstacles import obstacles_from_dict
from tests.collision.test_clearance import hand_clearance

START, GOAL = (-0.045, 0.215, math.pi / 6), (0.14, -0.18, math.pi / 6)
SCENES = {  # name -> (discs (center [m], radius [m]), link radius [m]); the graph planner detours round each
    "disc by the start, 6 mm links": ([([-0.0977, 0.2215], 0.0146)], 0.006),
    "disc left of the start, 6 mm links": ([([-0.1614, 0.1932], 0.0146)], 0.006),
}
# Where the detour runs through the narrow corridor by the fixture of tests/data/obstacles_task1.toml, the GA's plans
# dip below the Reliable CICN beside it (the GA is weak in narrow corridors): they are flagged, never passed off.
HARD = ([([-0.095, 0.03], 0.01)], 0.005)


def _robot(link_radius: float) -> rmp.Robot:
    from dataclasses import replace

    return replace(rmp.load_robot(), link_radius=link_radius)


@pytest.mark.slow
@pytest.mark.parametrize("scene", list(SCENES))
def test_ga_plans_are_clear_where_the_graph_planner_finds_a_clear_route(scene):
    discs, radius = SCENES[scene]
    robot = _robot(radius)
    obstacles = obstacles_from_dict({"circle": [{"center": c, "radius": r} for c, r in discs]})
    assert rmp.plan(robot, START, GOAL, obstacles=obstacles).feasible  # the graph planner's route exists
    clear = 0
    for seed in (1, 2, 3):
        result = rmp.plan(robot, START, GOAL, planner="ga", seed=seed, obstacles=obstacles)
        poses = result.path.samples.poses
        own = min(hand_clearance(robot.manipulator, p, discs, radius) for p in poses[:: max(1, len(poses) // 400)])
        if result.feasible:  # what a caller sees as a success is clear by the test's own model too
            assert own > 0 and result.failure() is None, (seed, own)
            clear += 1
        else:  # and what is not clear says so (`rmp plan` then exits 3)
            assert result.failure() is not None
    assert clear >= 2, f"{scene}: only {clear} of 3 seeds clear"


@pytest.mark.slow
def test_a_ga_plan_that_is_not_clear_or_not_reliable_is_flagged_never_passed_off():
    discs, radius = HARD
    robot = _robot(radius)
    obstacles = obstacles_from_dict({"circle": [{"center": c, "radius": r} for c, r in discs]})
    for seed in (1, 2):
        result = rmp.plan(robot, START, GOAL, planner="ga", seed=seed, obstacles=obstacles)
        own = min(hand_clearance(robot.manipulator, p, discs, radius) for p in result.path.samples.poses[::5])
        assert result.feasible == (result.failure() is None) == (not result.path.violations())
        if own <= 0:
            assert not result.feasible and "touches" in (result.failure() or "")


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
