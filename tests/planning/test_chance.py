"""The chance constraint on the whole motion (`rmp plan --max-p-f-path`, `rmp.planning.chance`)."""

import json
import time

import pytest

from rmp.cli import main
from rmp.errors import InvalidParameter
from rmp.io.assets import estimator_for, map_for
from rmp.io.robot import PAPER_ROBOT
from rmp.paths.check import check_path
from rmp.planning.chance import (
    MAX_PATH_SAMPLES,
    PathBoundNotMet,
    check_max_p_f_path,
    path_samples,
    plan_with_path_bound,
    smallest_shown,
)
from rmp.planning.run import run_plan
from rmp.report.reproduce import TASKS

T1 = ["--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/6"]


def test_path_samples_allow_the_bound_to_hold():
    assert path_samples(3e-4) == 66_667 and path_samples(0.1) == 40_000 and path_samples(1e-9) == 2_000_000


@pytest.mark.parametrize("task", ["task1", "task2"])
@pytest.mark.slow
def test_graph_plan_meets_the_path_bound_by_an_independent_monte_carlo(task):
    """Per-point EPS = 1e-3 gives P_F(path) above 3e-4 on both tasks; the bound tightens EPS until its upper
    95 % bound holds, and an independent Monte Carlo of 200,000 robots (another seed) agrees."""
    fmap, est = map_for(PAPER_ROBOT), estimator_for(PAPER_ROBOT, "first-order")
    start, goal = TASKS[task]
    b = plan_with_path_bound(
        lambda eps: run_plan(start, goal, max_p_f=eps, fmap=fmap)[1],
        PAPER_ROBOT.manipulator,
        est,
        uncertainty=PAPER_ROBOT.uncertainty,
        cicn=fmap.cicn,
        max_p_f_path=3e-4,
        eps0=1e-3,
    )
    assert b.met and b.ci95[1] <= 3e-4 and b.eps < 1e-3 and b.tries[0]["p_f_path_ci95"][1] > 3e-4
    rep = check_path(
        PAPER_ROBOT,
        b.result.waypoints,
        estimator=est,
        cicn=fmap.cicn,
        threshold=b.result.icn_threshold,
        samples=200_000,
        seed=12345,
    )
    assert rep.mc.p_f_path <= 3e-4


@pytest.mark.slow
def test_cli_plan_json_states_the_bound(capsys):
    assert main(["plan", *T1, "--max-p-f-path", "3e-4", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["max_p_f_path"] == 3e-4 and d["p_f_path_met"] and d["p_f_path_ci95"][1] <= 3e-4
    assert d["p_f_path_samples"] == 66_667 and d["eps"] == d["p_f_path_eps"] < 1e-3
    assert d["p_f_path_ci95"][0] <= d["p_f_path"] <= d["p_f_path_ci95"][1]


@pytest.mark.slow
def test_no_plan_meets_an_impossible_bound_one_line(capsys):
    fmap, est = map_for(PAPER_ROBOT), estimator_for(PAPER_ROBOT, "first-order")
    start, goal = TASKS["task1"]
    with pytest.raises(PathBoundNotMet, match="best found is"):
        plan_with_path_bound(
            lambda eps: run_plan(start, goal, max_p_f=eps, fmap=fmap)[1],
            PAPER_ROBOT.manipulator,
            est,
            uncertainty=PAPER_ROBOT.uncertainty,
            cicn=fmap.cicn,
            max_p_f_path=1e-4,  # showable with 40,000 robots (zero failures: < 9.2e-5), not met at EPS 1e-3
            eps0=1e-3,
            max_replans=1,
            n_samples=40_000,
        )


@pytest.mark.parametrize("target, n", [(1e-9, None), (1e-7, None), (5e-5, 40_000)])
def test_a_bound_the_samples_cannot_show_is_refused_at_once_with_the_smallest_that_can(target, n):
    """Zero failures among n robots give an upper 95 % bound of 1 - 0.025^(1/n) (3.69 / n): a smaller target
    never holds, so it is refused before any plan, naming the smallest target that can be shown."""
    calls = []
    with pytest.raises(InvalidParameter, match=r"cannot be shown.*smallest target that can be shown is"):
        plan_with_path_bound(
            lambda eps: calls.append(eps),
            PAPER_ROBOT.manipulator,
            None,
            uncertainty=PAPER_ROBOT.uncertainty,
            cicn=0.1,
            max_p_f_path=target,
            eps0=1e-3,
            n_samples=n,
        )
    assert calls == []
    low = smallest_shown(n or MAX_PATH_SAMPLES)
    assert low == pytest.approx(1 - 0.025 ** (1 / (n or MAX_PATH_SAMPLES)), rel=1e-9) and low > target
    assert check_max_p_f_path(low * 1.01, n or MAX_PATH_SAMPLES) == pytest.approx(low * 1.01)


def test_the_cli_refuses_an_unshowable_target_before_planning(capsys):
    t = time.monotonic()
    assert main(["plan", *T1, "--max-p-f-path", "1e-9"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--max-p-f-path 1e-09 cannot be shown" in err[0] and "1.84e-06" in err[0]
    assert time.monotonic() - t < 5  # at once: no plan was made
