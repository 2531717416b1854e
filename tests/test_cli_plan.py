import csv
import json

import numpy as np

from rmp.cli import main
from rmp.manipulator import PAPER, inverse_kinematics


def test_plan_writes_json_figure_and_trajectory(tmp_path, capsys):
    j, f, t = tmp_path / "p.json", tmp_path / "p.png", tmp_path / "p.csv"
    assert main(["plan", "--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/6",
                 "--generations", "300", "--population", "30", "--seed", "2", "--verify",
                 "--json", str(j), "--figure", str(f), "--trajectory", str(t)]) == 0
    obj = json.loads(j.read_text())
    for key in ("strategy", "seed", "start", "goal", "waypoints", "icn", "p_f", "estimator", "mean_icn", "mean_p_f",
                "cost", "generations", "stopped_by", "history", "cicn", "reliable_cicn", "elapsed_s", "p_f_mc"):
        assert key in obj, key
    assert len(obj["waypoints"]) == 10 and len(obj["p_f_mc"]) == 10 and len(obj["history"]) == obj["generations"]
    assert obj["stopped_by"] in ("max_generations", "stall", "cancelled")
    assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f.stat().st_size > 20_000
    rows = list(csv.DictReader(t.open()))
    assert list(rows[0])[:5] == ["s", "x", "y", "alpha", "theta_1"]
    pose = np.array([[float(rows[5][k]) for k in ("x", "y", "alpha")]])
    theta = inverse_kinematics(PAPER, pose).theta[0]
    assert np.allclose(np.angle(np.exp(1j * (theta - [float(rows[5][f"theta_{i}"]) for i in (1, 2, 3)]))), 0,
                       atol=1e-7)
    steps = np.diff([float(r["s"]) for r in rows])
    assert steps.max() <= 0.001 + 1e-9
    # outputs are never overwritten silently
    assert main(["plan", "--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/6",
                 "--json", str(j)]) == 2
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
