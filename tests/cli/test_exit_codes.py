"""No result that fails its own check exits 0: a delivered plan that fails its final check, or a subset-simulation
estimate that stopped above its target CoV, exits 3 with one line saying what fails and where (`rmp.io.guard`), and
its JSON is still written, saying so. The unreliable strategy is judged by its own constraint."""

from __future__ import annotations

import contextlib
import io
import json

import pytest

import app as app_py
from rmp.cli import main
from rmp.io.guard import EXIT_FAILS_CHECK
from tests.app.test_app import _plan_and_wait

TASK1 = ["--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/6"]
PAPER_MODE = ["--planner", "ga", "--check", "waypoints", "--seed", "0"]  # the paper's method: 10 points checked


def _run(fn, argv, capsys) -> tuple[int, list[str]]:
    with contextlib.redirect_stdout(io.StringIO()):
        code = fn(argv)
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip() and "gen/s" not in ln]
    return code, err


def test_a_plan_that_fails_its_whole_path_check_exits_3_and_says_where(tmp_path, capsys):
    out = tmp_path / "p.json"
    code, err = _run(main, ["plan", *TASK1, *PAPER_MODE, "--json", str(out)], capsys)
    assert code == EXIT_FAILS_CHECK == 3
    assert len(err) == 1 and err[0].startswith("rmp: the reliable plan fails its check: ICN "), err
    assert "<= Reliable CICN 0.1052 at (" in err[0] and "(s = " in err[0]  # what and where
    doc = json.loads(out.read_text())
    assert doc["feasible"] is False and doc["violations"] and doc["violations"][0] in err[0]


@pytest.mark.parametrize("planner", ["graph", "ga"])
def test_the_unreliable_strategy_meets_its_own_constraint_and_exits_0(planner, tmp_path, capsys):
    out = tmp_path / "u.json"
    code, err = _run(
        main, ["plan", *TASK1, "--strategy", "unreliable", "--planner", planner, "--json", str(out)], capsys
    )
    doc = json.loads(out.read_text())
    assert code == 0 and err == [] and doc["feasible"] is True and doc["threshold"] == doc["cicn"]


def test_a_feasible_plan_exits_0_and_every_exit_0_plan_is_feasible(tmp_path, capsys):
    for args in ([], ["--planner", "ga", "--seed", "2", "--generations", "3000"]):
        out = tmp_path / "f.json"
        code, _ = _run(main, ["plan", *TASK1, *args, "--json", str(out), "--force"], capsys)
        assert (code == 0) == json.loads(out.read_text())["feasible"], args


@pytest.mark.slow
def test_the_headless_app_exits_3_with_the_same_words(tmp_path, capsys):
    out = tmp_path / "h.json"
    code, err = _run(
        app_py.main, ["--headless", *TASK1, *PAPER_MODE, "--json", str(out), "--out", str(tmp_path)], capsys
    )
    assert code == 3 and len(err) == 1 and err[0].startswith("app.py: the reliable plan fails its check: ICN ")
    assert json.loads(out.read_text())["feasible"] is False


@pytest.mark.slow
def test_the_app_shows_a_failing_plan_in_red_with_the_same_words(running_app):
    a = running_app
    a.task_tab.planner.value = "ga"
    a.task_tab.check.value = "waypoints"
    r = _plan_and_wait(a, timeout=120)
    assert not r.feasible
    alert = a.run.alert.content
    assert "color:#c62828" in alert and "fails its check: ICN" in alert and "Reliable CICN" in alert
    a.task_tab.check.value = "path"
    a.task_tab.planner.value = "graph"
    r = _plan_and_wait(a)
    assert r.feasible and a.run.alert.content == ""


def test_subset_simulation_above_its_target_cov_exits_3_and_says_so(tmp_path, capsys):
    pose = ["--pose", "-0.0375", "0.105", "30deg"]
    out = tmp_path / "s.json"
    code, err = _run(
        main, ["evaluate", "--method", "subset", "--target-cov", "0.001", *pose, "--json", str(out)], capsys
    )
    row = json.loads(out.read_text())["poses"][0]
    assert code == 3 and row["target_reached"] is False and row["cov"] > 0.001
    assert len(err) == 1 and "stopped at its budget" in err[0] and "--target-cov 0.001" in err[0]
    code, err = _run(
        main, ["evaluate", "--method", "subset", "--target-cov", "0.3", *pose, "--json", str(out), "--force"], capsys
    )
    row = json.loads(out.read_text())["poses"][0]
    assert code == 0 and err == [] and row["target_reached"] is True and row["cov"] <= 0.3
