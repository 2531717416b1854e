import csv
import json

import numpy as np
import pytest

from rmp.arch.rrr3.model import PAPER, inverse_kinematics
from rmp.cli import main


@pytest.mark.slow
def test_plan_writes_json_figure_and_trajectory(tmp_path, capsys):
    j, f, t = tmp_path / "p.json", tmp_path / "p.png", tmp_path / "p.csv"
    assert (
        main(
            [
                "plan",
                "--start",
                "-0.045",
                "0.215",
                "pi/6",
                "--goal",
                "0.14",
                "-0.18",
                "pi/6",
                "--planner",
                "ga",
                "--generations",
                "300",
                "--population",
                "30",
                "--seed",
                "2",
                "--verify",
                "--json",
                str(j),
                "--figure",
                str(f),
                "--trajectory",
                str(t),
            ]
        )
        == 0
    )
    obj = json.loads(j.read_text())
    for key in (
        "strategy",
        "seed",
        "start",
        "goal",
        "waypoints",
        "icn",
        "p_f",
        "estimator",
        "mean_icn",
        "mean_p_f",
        "cost",
        "generations",
        "stopped_by",
        "history",
        "cicn",
        "reliable_cicn",
        "elapsed_s",
        "p_f_mc",
        "check",
        "feasible",
        "threshold",
        "eps",
        "path",
    ):
        assert key in obj, key
    assert (
        len(obj["waypoints"]) == 10
        and len(obj["p_f_mc"]) == 10
        and len(obj["history"]) == len(obj["history_generations"]) <= obj["generations"]
    )
    assert obj["stopped_by"] in ("max_generations", "stall", "cancelled")
    assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f.stat().st_size > 20_000
    assert obj["check"] == "path" and obj["path"]["n_samples"] == 40_000
    assert obj["path"]["p_f_path"] >= max(obj["p_f_mc"][1:-1]) - 1e-12
    rows = list(csv.DictReader(t.open()))
    assert list(rows[0])[:5] == ["s_m", "x_m", "y_m", "alpha_rad", "theta_1_rad"]
    assert list(rows[0])[-2:] == ["icn", "p_f"]
    assert min(float(r["icn"]) for r in rows) == pytest.approx(obj["path"]["min_icn"], abs=2e-3)
    pose = np.array([[float(rows[5][k]) for k in ("x_m", "y_m", "alpha_rad")]])
    theta = inverse_kinematics(PAPER, pose).theta[0]
    assert np.allclose(
        np.angle(np.exp(1j * (theta - [float(rows[5][f"theta_{i}_rad"]) for i in (1, 2, 3)]))), 0, atol=1e-7
    )
    steps = np.diff([float(r["s_m"]) for r in rows])
    assert steps.max() <= 0.001 + 1e-9
    # outputs are never overwritten silently
    assert (
        main(["plan", "--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/6", "--json", str(j)]) == 2
    )
    assert "exists" in capsys.readouterr().err


def test_predict_json_shape(capsys):
    assert main(["predict", "--pose", "0.14", "-0.18", "pi/6", "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["reliable_cicn"] > obj["cicn"] == 0.1
    assert set(obj["poses"][0]) == {"x", "y", "alpha", "icn", "p_f", "p_f_reliable"}


def test_reliable_cicn_json(capsys):
    assert main(["reliable-cicn", "--alpha", "pi/6", "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert 0.1 <= obj["reliable_cicn"] < 0.12 and len(obj["c"]) == len(obj["mean_p_f"])


def test_check_path_reads_csv_and_plan_json_alike(tmp_path, capsys):
    wp = [[-0.045, 0.215, 0.5235987755982988], [0.02, 0.05, 0.5235987755982988], [0.14, -0.18, 0.5235987755982988]]
    c, j = tmp_path / "p.csv", tmp_path / "p.json"
    c.write_text("x,y,alpha\n" + "\n".join(",".join(repr(v) for v in w) for w in wp) + "\n")
    j.write_text(json.dumps({"waypoints": wp}))
    outs = []
    for f in (c, j):
        # a straight path through a near-singular stretch: read alike, and not reliable (exit 3, rmp.io.guard)
        assert main(["check-path", "--path", str(f), "--samples", "2000", "--json"]) == 3
        outs.append(json.loads(capsys.readouterr().out))
    assert outs[0] == outs[1]
    d = outs[0]
    assert d["n_samples"] == 2000 and d["step_m"] == 0.0005 and len(d["segments"]) == 2
    assert d["length_m"] == pytest.approx(np.linalg.norm(np.diff(np.array(wp)[:, :2], axis=0), axis=1).sum())
    assert d["min_icn"] == min(s["min_icn"] for s in d["segments"])
    assert main(["check-path", "--path", str(c), "--samples", "2000"]) == 3
    out = capsys.readouterr()
    assert "P_F(path)" in out.out and out.err.startswith("rmp: the path fails its check: ") and not d["feasible"]


@pytest.mark.parametrize(
    "content, args, msg",
    [
        (None, [], "not found"),
        ("a,b,c\n1,2,3\n", [], "header"),
        ("x,y,alpha\n1,zz,3\n", [], "bad pose"),
        ("x,y,alpha\n0,0,0\n", [], "at least 2"),
        ('{"start": [0, 0, 0]}', [], "waypoints"),
        ('{"waypoints": [[0, 0], [1, 1]]}', [], "waypoints"),
        ("{not json", [], "JSON"),
        (b"\xff\xfe\x00binary", [], "text"),
        ("x,y,alpha\n0,0,0\n0.01,0,0\n", ["--step", "0"], "step"),
        ("x,y,alpha\n0,0,0\n0.01,0,0\n", ["--step", "inf"], "'inf'"),
        ("x,y,alpha\n0,0,0\n0.01,0,0\n", ["--samples", "1"], "samples"),
        ("x,y,alpha\n0,0,0\n0.01,0,0\n", ["--cicn", "1.5"], "CICN"),
        ("x,y,alpha\n0,0,0\n0.01,0,0\n", ["--estimator", "ann", "--cicn", "0.2"], "ann estimator is for CICN 0.1"),
    ],
)
def test_check_path_bad_input_is_one_line_and_exit_2(tmp_path, capsys, content, args, msg):
    f = tmp_path / ("p.json" if isinstance(content, str) and content.startswith("{") else "p.csv")
    if content is not None:
        f.write_bytes(content if isinstance(content, bytes) else content.encode())
    before = sorted(tmp_path.iterdir())
    assert main(["check-path", "--path", str(f), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and msg in err[0] and "Traceback" not in err[0]
    assert sorted(tmp_path.iterdir()) == before


def test_plan_defaults_to_the_graph_planner_and_reports_bound_and_length(tmp_path, capsys):
    j = tmp_path / "g.json"
    assert main(["plan", "--start", "0.21", "-0.035", "pi/6", "--goal", "0.14", "-0.18", "pi/6", "--json", str(j)]) == 0
    obj = json.loads(j.read_text())
    assert obj["planner"] == "graph" and obj["eps"] == 0.001 and obj["feasible"] is True
    assert obj["length_m"] <= obj["bound_length_m"] and obj["length_m"] == pytest.approx(
        np.linalg.norm(np.diff(np.array(obj["waypoints"])[:, :2], axis=0), axis=1).sum()
    )
    assert "graph planner" in capsys.readouterr().out
    assert (
        main(["plan", "--start", "0.21", "-0.035", "pi/6", "--goal", "0.14", "-0.18", "pi/6", "--check", "waypoints"])
        == 2
    )
    assert "--planner ga" in capsys.readouterr().err
