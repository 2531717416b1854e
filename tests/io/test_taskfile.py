"""Task files and plan JSONs read back as tasks (rmp.io.taskfile): round trips, and one line for every bad file."""

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from rmp.arch.rrr3.model import PAPER
from rmp.io.taskfile import InvalidTaskFile, plan_result, read_task_file, task_dict, task_json
from rmp.planning.run import plan_task
from rmp.session.planner_session import PlannerSession, Task


@pytest.fixture(scope="module")
def graph_plan(env):
    fmap, est = env
    return plan_task(PAPER, est, fmap, *Task().poses(), planner="graph")


def test_a_task_file_round_trips_every_setting(env):
    fmap, est = env
    task = replace(Task(), strategy="unreliable", planner="ga", seed=11, max_p_f=0.002, alpha=0.0)
    task = replace(task, settings=replace(task.settings, population=60, check="waypoints", max_generations=4000))
    loaded = read_task_file(task_json(task).encode())
    assert loaded.kind == "task" and loaded.waypoints is None
    s = PlannerSession(PAPER, fmap, est)
    s.update(**loaded.changes())
    assert s.task == task
    assert task_dict(task)["start"] == [-0.045, 0.215, 0.0]


def test_a_minimal_task_file_needs_only_start_and_goal():
    t = read_task_file('{"start": [-0.045, 0.215, 0.5235987755982988], "goal": [0.14, -0.18, 0.5235987755982988]}')
    assert (t.task.strategy, t.task.planner, t.task.seed) == ("reliable", "graph", 0)
    assert t.given == {"start", "goal", "alpha_start", "alpha_goal", "strategy", "planner", "seed"}
    assert t.changes() == dict(
        start=(-0.045, 0.215), goal=(0.14, -0.18), alpha=math.pi / 6, strategy="reliable", planner="graph", seed=0
    )


def test_a_plan_json_reads_as_its_task_and_path(graph_plan):
    d = graph_plan.to_dict()
    t = read_task_file(json.dumps(d))
    assert t.kind == "plan" and t.task.planner == "graph" and t.task.max_p_f == pytest.approx(0.001)
    assert np.array_equal(t.waypoints, graph_plan.waypoints) and t.task.graph_settings.spacing == 0.0025
    u = read_task_file(json.dumps({**d, "strategy": "unreliable", "eps": 1.0}))
    assert (
        "max_p_f" not in u.given and "max_p_f" not in u.changes()
    )  # EPS = 1 of an unreliable plan is not carried over
    assert "a reliable graph plan" in t.describe() and "α 30.0°" in t.describe()


def test_a_loaded_plan_has_its_metrics_recomputed_here(graph_plan, env):
    fmap, est = env
    d = graph_plan.to_dict()
    d["p_f"] = [0.5] * len(d["p_f"])  # the file's numbers are not trusted
    r = plan_result(PAPER, est, fmap, read_task_file(json.dumps(d)))
    assert np.allclose(r.p_f, graph_plan.p_f) and r.path.min_icn == pytest.approx(graph_plan.path.min_icn)
    assert r.path.max_p_f == pytest.approx(graph_plan.path.max_p_f) and r.feasible and r.planner == "graph"
    assert r.elapsed_s == pytest.approx(graph_plan.elapsed_s) and r.threshold == pytest.approx(graph_plan.threshold)
    with pytest.raises(InvalidTaskFile, match="no path"):
        plan_result(PAPER, est, fmap, read_task_file(task_json(Task())))


BAD = [
    (b"", "is empty"),
    (b"\xff\xfe", "not a JSON file"),
    (b"not json", "not a JSON file"),
    (b"42", "JSON int, not a task"),
    (b'{"format": "other"}', "not an rmp-task file"),
    (b'{"goal": [0, 0, 0]}', 'no "start"'),
    (b'{"start": [0, 0, "x"], "goal": [0, 0, 0]}', '"start" must be [x, y, alpha]'),
    (b'{"start": [0, 0, NaN], "goal": [0, 0, 0]}', '"start" must be [x, y, alpha]'),
    (
        b'{"start": [0, 0, 0], "goal": [0, 0, 0], "waypoints": [[0, 0, 0], [0.1, 0, 0.2], [0, 0, 0]]}',
        "must all be at the start's alpha",
    ),
    (b'{"start": [0, 0, 0], "goal": [0, 0, 0], "planner": "rrt"}', '"planner" must be one of graph, ga'),
    (b'{"start": [0, 0, 0], "goal": [0, 0, 0], "seed": -1}', '"seed" must be an integer'),
    (b'{"start": [0, 0, 0], "goal": [0, 0, 0], "seed": 1.5}', '"seed" must be an integer'),
    (b'{"start": [0, 0, 0], "goal": [0, 0, 0], "max_p_f": 2}', '"max_p_f" must be a number in (0, 1]'),
    (b'{"start": [0, 0, 0], "goal": [0, 0, 0], "check": "waypoints"}', "the graph planner checks the path"),
    (b'{"start": [0, 0, 0], "goal": [0, 0, 0], "planner": "ga", "ga": {"population": 2}}', '"ga": population'),
    (b'{"start": [0, 0, 0], "goal": [0, 0, 0], "ga": [1]}', '"ga" must be an object'),
    (b'{"start": [0, 0, 0], "goal": [1, 0, 0], "waypoints": [[0, 0, 0]]}', "at least 2 waypoints"),
    (b'{"start": [0, 0, 0], "goal": [1, 0, 0], "waypoints": [[0, 0, 0], [0.5, 0, 0]]}', 'end at "goal"'),
    (
        b'{"start": [0, 0, 0], "goal": [1, 0, 0], "waypoints": [[0, 0, 0], [0.5, 0, 0.1], [1, 0, 0]]}',
        "all be at the start's alpha",
    ),
    (b'{"start": [0, 0, 0], "goal": [1, 0, 0], "waypoints": "abc"}', '"waypoints"'),
    (b'{"tasks": [], "plans": [{}, {}]}', "holds 2 kept plans"),
]


@pytest.mark.parametrize("content, why", BAD)
def test_a_bad_file_is_one_line_that_names_the_problem(content, why):
    with pytest.raises(InvalidTaskFile) as info:
        read_task_file(content, "up.json")
    msg = str(info.value)
    assert why in msg and "\n" not in msg


def test_a_huge_file_is_refused_before_parsing():
    with pytest.raises(InvalidTaskFile, match="at most 5,000,000"):
        read_task_file(b" " * 5_000_001)


def test_a_task_file_keeps_the_whole_motion_chance_constraint(env):
    fmap, est = env
    task = replace(Task(), max_p_f_path=3e-4)
    loaded = read_task_file(task_json(task).encode())
    assert loaded.task.max_p_f_path == 3e-4 and loaded.changes()["max_p_f_path"] == 3e-4
    s = PlannerSession(PAPER, fmap, est)
    s.update(**loaded.changes())
    assert s.task == task
    for bad in (0, 1, True, "x"):
        with pytest.raises(InvalidTaskFile, match="max_p_f_path"):
            read_task_file(json.dumps({**task_dict(task), "max_p_f_path": bad}))
