"""``rmp retime`` and ``rmp plan --timing``: the timed CSV and its JSON, for the 3RRR and the 3RPR, and one-line
errors (no [limits], a bad --dt, a file that is not there)."""

import csv
import json

import numpy as np
import pytest

from rmp.cli import main

LIMITS = "[limits]\njoint_speed = 3.0\njoint_acceleration = 30.0\n"
PLAN = {  # the graph planner's plan of the paper's task 1, as rmp plan --json writes its keys
    "robot": {"name": "paper 3RRR", "hash": "7f3c879136e1f231"},
    "waypoints": [
        [-0.045, 0.215, np.pi / 6],
        [-0.065, 0.1625, np.pi / 6],
        [-0.0675, 0.1275, np.pi / 6],
        [0.055, -0.1325, np.pi / 6],
        [0.075, -0.1525, np.pi / 6],
        [0.14, -0.18, np.pi / 6],
    ],
    "estimator": "first-order",
    "cicn": 0.1,
    "threshold": 0.1052,
    "eps": 0.001,
}


@pytest.fixture()
def files(tmp_path):
    robot = tmp_path / "paper_timed.toml"
    robot.write_text('name = "paper 3RRR"\n' + LIMITS)
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(PLAN))
    return robot, plan


def _rows(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], float)


def test_retime_writes_the_timed_csv_and_json(files, tmp_path, capsys):
    robot, plan = files
    out, js = tmp_path / "t.csv", tmp_path / "t.json"
    assert main(["retime", str(plan), "--robot", str(robot), "--trajectory", str(out), "--json", str(js)]) == 0
    head, rows = _rows(out)
    assert head[:5] == ["t_s", "s_m", "x_m", "y_m", "alpha_rad"] and head[5:8] == [f"theta_{j}_rad" for j in (1, 2, 3)]
    assert head[-6:] == [f"dtheta_{j}_rad_s" for j in (1, 2, 3)] + [f"ddtheta_{j}_rad_s2" for j in (1, 2, 3)]
    assert "icn" in head and "p_f" in head
    d = json.loads(js.read_text())
    assert d["duration_s"] == pytest.approx(rows[-1, 0]) and d["dt_s"] == 0.001 and d["rows"] == len(rows)
    assert d["limits"]["joint_speed"] == [3.0] * 3 and d["corners"] == "stop at each corner"
    assert all("binding" in p for p in d["pieces"])
    q = rows[:, 5:8]  # the written positions (9 significant digits) meet the limits by finite differences
    assert (np.abs(np.diff(q, axis=0)) / 0.001 <= 3.0 * 1.01).all()
    assert (np.abs(np.diff(q, 2, axis=0)) / 0.001**2 <= 30.0 * 1.01).all()
    assert "timed 0.4775 m" in capsys.readouterr().out


def test_retime_blends_where_the_plans_check_allows(files, tmp_path):
    robot, plan = files
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    ja, jb = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["retime", str(plan), "--robot", str(robot), "--trajectory", str(a), "--json", str(ja)]) == 0
    args = ["retime", str(plan), "--robot", str(robot), "--trajectory", str(b), "--json", str(jb), "--blend", "0.03"]
    assert main(args) == 0
    da, db = json.loads(ja.read_text()), json.loads(jb.read_text())
    assert db["blended_corners"] >= 1 and db["duration_s"] < da["duration_s"] and db["path"]["feasible"]
    assert {c["how"] for c in db["corner_details"]} <= {"blend", "stop"}


def test_retime_of_a_3rpr_path(tmp_path):
    robot = tmp_path / "rpr.toml"
    robot.write_text(open("rmp/data/robots/3rpr.toml").read() + "[limits]\njoint_speed = 0.2\njoint_acceleration = 2\n")
    path = tmp_path / "path.csv"
    path.write_text("x_m,y_m,alpha_rad\n-0.077,-0.088,-0.4\n0.074,-0.076,-0.4\n0.004,-0.03,-0.4\n")
    out = tmp_path / "t.csv"
    assert main(["retime", str(path), "--robot", str(robot), "--trajectory", str(out), "--dt", "0.002"]) == 0
    head, rows = _rows(out)
    assert head[5:8] == [f"rho_{j}_m" for j in (1, 2, 3)]
    assert head[-6:] == [f"drho_{j}_m_s" for j in (1, 2, 3)] + [f"ddrho_{j}_m_s2" for j in (1, 2, 3)]
    assert np.allclose(np.diff(rows[:, 0]), 0.002)
    assert (np.abs(np.diff(rows[:, 5:8], axis=0)) / 0.002 <= 0.2 * 1.01).all()


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        (["--dt", "0"], "--dt must lie in [1e-05, 0.1] s, got 0"),
        (["--dt", "-1"], "--dt must lie"),
        (["--dt", "nan"], "--dt"),
        (["--blend", "-0.1"], "--blend must lie in (0, 1] m"),
    ],
)
def test_bad_flags_are_one_line(files, tmp_path, capsys, extra, words):
    robot, plan = files
    assert main(["retime", str(plan), "--robot", str(robot), "--trajectory", str(tmp_path / "t.csv"), *extra]) == 2
    err = capsys.readouterr().err
    assert words in err and err.count("\n") == 1 and "Traceback" not in err


def test_missing_limits_unknown_file_and_blend_without_a_plan_are_one_line(files, tmp_path, capsys):
    robot, plan = files
    out = str(tmp_path / "t.csv")
    assert main(["retime", str(plan), "--trajectory", out]) == 2  # the paper's robot: no [limits]
    err = capsys.readouterr().err
    assert "has no [limits] table" in err and "--robot" in err and err.count("\n") == 1
    bare = tmp_path / "bare.toml"
    bare.write_text('name = "paper 3RRR"\n')
    assert main(["retime", str(plan), "--robot", str(bare), "--trajectory", out]) == 2
    err = capsys.readouterr().err
    assert f"add one to {bare}" in err and err.count("\n") == 1
    assert main(["retime", str(tmp_path / "nope.json"), "--robot", str(robot), "--trajectory", out]) == 2
    err = capsys.readouterr().err
    assert "not found" in err and err.count("\n") == 1
    path = tmp_path / "p.csv"
    path.write_text("x_m,y_m,alpha_rad\n-0.045,0.215,0.5236\n-0.065,0.1625,0.5236\n")
    assert main(["retime", str(path), "--robot", str(robot), "--trajectory", out, "--blend", "0.01"]) == 2
    err = capsys.readouterr().err
    assert "--blend needs a plan JSON" in err and err.count("\n") == 1


def test_plan_timing_flags_are_refused_where_they_do_not_apply(files, tmp_path, capsys):
    robot, _ = files
    task = ["plan", "--start", "-0.045", "0.215", "30deg", "--goal", "0.14", "-0.18", "30deg"]
    for extra, words in [
        (["--dt", "0.01"], "--dt does not apply without --timing"),
        (["--timing"], "--timing writes the timed trajectory: give --trajectory"),
        (["--timing", "--trajectory", str(tmp_path / "t.csv")], "has no [limits] table"),
        (["--objective", "time", "--planner", "ga"], "--objective does not apply to the GA"),
        (["--objective", "time"], "has no [limits] table"),
    ]:
        assert main([*task, *extra]) == 2, extra
        err = capsys.readouterr().err
        assert words in err and err.count("\n") == 1, (extra, err)


@pytest.mark.slow
def test_plan_timing_and_time_objective(files, tmp_path):
    robot, _ = files
    task = ["plan", "--start", "-0.045", "0.215", "30deg", "--goal", "0.14", "-0.18", "30deg", "--robot", str(robot)]
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert main([*task, "--timing", "--trajectory", str(tmp_path / "a.csv"), "--json", str(a)]) == 0
    args = ["--objective", "time", "--timing", "--trajectory", str(tmp_path / "b.csv"), "--json", str(b)]
    assert main([*task, *args]) == 0
    da, db = json.loads(a.read_text()), json.loads(b.read_text())
    assert "objective" not in da and db["objective"]["name"] == "time"
    assert db["timing"]["duration_s"] <= da["timing"]["duration_s"]
    assert db["objective"]["durations_s"]["shortest"] == pytest.approx(da["timing"]["duration_s"])
    head, rows = _rows(tmp_path / "b.csv")
    assert head[0] == "t_s" and rows[-1, 0] == pytest.approx(db["timing"]["duration_s"])


def test_retime_takes_the_ann_a_plan_was_made_with(files, tmp_path, capsys):
    from rmp.io.assets import ANN_PATH

    robot, plan = files
    base = ["retime", str(plan), "--robot", str(robot), "--blend", "0.03"]
    code = main([*base, "--trajectory", str(tmp_path / "a.csv"), "--ann", str(ANN_PATH)])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.endswith(f"--ann {ANN_PATH}: the plan's estimator is first-order, not ann")
    ann_plan = tmp_path / "ann_plan.json"
    ann_plan.write_text(json.dumps({**PLAN, "estimator": "ann"}))
    copy = tmp_path / "elsewhere.pt"
    copy.write_bytes(ANN_PATH.read_bytes())
    missing = ["--trajectory", str(tmp_path / "m.csv"), "--ann", str(tmp_path / "none.pt")]
    assert main(["retime", str(ann_plan), "--robot", str(robot), "--blend", "0.03", *missing]) == 2
    assert "metamodel file not found" in capsys.readouterr().err  # --ann is the file read
    for name, extra in (("b", []), ("c", ["--ann", str(copy)])):  # the shipped ANN, by default or by its copy
        args = ["retime", str(ann_plan), "--robot", str(robot), "--blend", "0.03", "--trajectory"]
        assert main([*args, str(tmp_path / f"{name}.csv"), *extra, "--json", str(tmp_path / f"{name}.json")]) == 0
    b, c = (json.loads((tmp_path / f"{n}.json").read_text()) for n in "bc")
    # the blends are judged by the ANN (the paper's network puts P_F of 4-8 % at these corners, where the first-order
    # estimator lets test_retime_blends_where_the_plans_check_allows blend): every corner stops, and says so
    assert b["blended_corners"] == 0 and all("P_F 0.0" in d["why"] for d in b["corner_details"])
    assert b["corner_details"] == c["corner_details"] and b["duration_s"] == pytest.approx(c["duration_s"], rel=1e-12)
    assert (tmp_path / "b.csv").read_bytes() == (tmp_path / "c.csv").read_bytes()
