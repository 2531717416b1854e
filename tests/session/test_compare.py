"""Kept plans side by side (rmp.session.compare): colours, labels, tasks, the Plans table and P_F(path)."""

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from rmp.arch.rrr3.model import PAPER
from rmp.errors import RmpError
from rmp.io.robot import PAPER_ROBOT
from rmp.planning.run import plan_task
from rmp.session.compare import N_SAMPLES, PALETTE, VARIANTS, KeptPlans, compare_tasks
from rmp.session.planner_session import Task

TASK1 = Task()  # the paper's task 1 (the session's default)


@pytest.fixture(scope="module")
def plans(env):
    """Task 1 planned by the graph planner with each strategy: (reliable, unreliable)."""
    fmap, est = env
    start, goal = TASK1.poses()
    return tuple(
        plan_task(PAPER, est, fmap, start, goal, planner="graph", strategy=s) for s in ("reliable", "unreliable")
    )


def test_kept_plans_get_their_own_colour_label_and_task_number(plans):
    book = KeptPlans()
    a = book.keep(plans[0], TASK1)
    b = book.keep(plans[1], replace(TASK1, strategy="unreliable"))
    c = book.keep(plans[0].__class__(**{**plans[0].__dict__}), replace(TASK1, start=(-0.04, 0.21)))
    assert (a.number, b.number, c.number) == (1, 2, 3)
    assert len({a.colour, b.colour, c.colour}) == 3 and a.colour_name == PALETTE[0][0]
    assert a.label == "#1 reliable · graph · seed 0" and b.label == "#2 unreliable · graph · seed 0"
    assert (a.task_no, b.task_no, c.task_no) == (1, 1, 2)  # same start, goal and alpha: the same task
    assert (
        c.scene_label.endswith("(T2)")
        and book.task_no(TASK1) == 1
        and book.task_no(replace(TASK1, goal=(0, 0))) is None
    )


def test_the_same_result_is_kept_once_and_a_removed_plans_colour_is_reused(plans):
    book = KeptPlans()
    a = book.keep(plans[0], TASK1)
    assert book.keep(plans[0], TASK1) is a and len(book.plans) == 1 and book.contains(plans[0])
    b = book.keep(plans[1], TASK1)
    book.remove(a.number)
    c = book.keep(plans[0], TASK1)
    assert c.number == 3 and c.colour_name == a.colour_name != b.colour_name
    with pytest.raises(RmpError, match="no kept plan #1"):
        book.get(1)
    with pytest.raises(RmpError, match="no finished plan"):
        book.keep(None, TASK1)


def test_task_key_rounds_to_what_the_panel_shows():
    assert replace(TASK1, start=(-0.04500001, 0.215)).endpoints() == TASK1.endpoints()
    assert replace(TASK1, start=(-0.0451, 0.215)).endpoints() != TASK1.endpoints()
    assert replace(TASK1, strategy="unreliable", planner="ga", seed=4).endpoints() == TASK1.endpoints()
    assert hash(replace(TASK1, seed=4).endpoints()) == hash(TASK1.endpoints())
    assert TASK1.endpoints().describe() == "start (-45.0, 215.0) mm → goal (140.0, -180.0) mm, α 30°"


def test_reliable_and_unreliable_plans_look_alike_but_p_f_path_differs_by_orders_of_magnitude(plans, env):
    """The paper's message, on task 1: lengths within 2 %, P_F(path) apart by more than 100 times."""
    fmap, est = env
    book = KeptPlans()
    for r in plans:
        book.keep(r, TASK1)
    seen = []
    assert book.measure_pending(PAPER, est, fmap.cicn, on_each=seen.append, uncertainty=PAPER_ROBOT.uncertainty) == 2
    assert len(seen) == 2
    rel, unrel = book.rows()
    assert abs(rel["length_mm"] - unrel["length_mm"]) < 0.02 * rel["length_mm"]
    assert unrel["p_f_path"] > 100 * max(rel["p_f_path"], 1 / N_SAMPLES)
    assert rel["max_p_f"] <= 0.001 < 0.1 < unrel["max_p_f"] and rel["min_icn"] > unrel["min_icn"]
    assert book.plans[0].n_samples == N_SAMPLES and not book.pending()
    assert rel["p_f_path_se"] == pytest.approx(math.sqrt(rel["p_f_path"] * (1 - rel["p_f_path"]) / N_SAMPLES), rel=0.05)


def test_plans_table_has_one_row_per_plan_marks_the_current_task_and_fades_hidden_plans(plans):
    book = KeptPlans()
    assert "No kept plans yet" in book.table_html(TASK1)
    book.keep(plans[0], TASK1)
    book.keep(plans[1], TASK1)
    book.set_visible(2, False)
    html = book.table_html(TASK1)
    assert html.count("<tr") == 3 and html.count("opacity:0.45") == 1 and "T1*" in html
    assert f"{plans[1].path.samples.length * 1000:.1f}" in html and "…" in html  # P_F(path) not measured yet
    other = book.table_html(replace(TASK1, goal=(0.1, -0.1)))
    assert "T1*" not in other and "T1: start (-45.0, 215.0) mm" in other


def test_plans_csv_and_bundle_hold_every_kept_plan(plans):
    from rmp.io.taskfile import read_task_file

    book = KeptPlans()
    book.keep(plans[0], TASK1)
    book.keep(plans[1], TASK1)
    lines = book.table_csv().splitlines()
    assert (
        lines[0].startswith(
            "number,colour,strategy,planner,seed,task,start_x_m,start_y_m,goal_x_m,goal_y_m,"
            "alpha_rad,goal_alpha_rad,length_m,min_icn"
        )
        and len(lines) == 3
    )
    row = lines[2].split(",")
    assert row[:10] == "2,sky blue,unreliable,graph,0,T1,-0.045,0.215,0.14,-0.18".split(",")
    assert float(row[10]) == pytest.approx(math.pi / 6, abs=1e-6) and float(row[12]) == pytest.approx(
        plans[1].path.samples.length, abs=1e-6
    )  # SI: rad and m
    bundle = json.loads(json.dumps(book.bundle()))
    assert [p["label"] for p in bundle["plans"]] == ["#1 reliable · graph · seed 0", "#2 unreliable · graph · seed 0"]
    back = read_task_file(json.dumps(bundle["plans"][1]))  # each entry is a plan JSON the app can load
    assert (
        back.kind == "plan" and back.task.strategy == "unreliable" and np.allclose(back.waypoints, plans[1].waypoints)
    )
    assert book.caption_lines()[0].startswith("red: #1 reliable · graph · seed 0, T1: ")


def test_compare_tasks_vary_only_strategy_and_planner():
    tasks = compare_tasks(replace(TASK1, seed=7, max_p_f=0.002))
    assert [(t.strategy, t.planner) for t in tasks] == list(VARIANTS)
    assert {(t.start, t.goal, t.alpha, t.seed, t.max_p_f) for t in tasks} == {
        (TASK1.start, TASK1.goal, TASK1.alpha, 7, 0.002)
    }


def test_labels_of_plans_that_run_together_sit_apart(plans):
    book = KeptPlans()
    a, b = book.keep(plans[0], TASK1), book.keep(plans[1], TASK1)
    pa, pb = a.label_point(), b.label_point()
    assert np.linalg.norm(pa - pb) > 0.03
    poses = plans[0].path.samples.poses
    assert np.min(np.linalg.norm(poses[:, :2] - pa, axis=1)) < 0.003  # on the path
