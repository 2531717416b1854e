import json
import subprocess
import sys

import pytest

from rmp.cli import main


def test_evaluate_json_has_exactly_the_documented_keys(capsys):
    assert (
        main(
            [
                "evaluate",
                "--pose",
                "-0.045",
                "0.215",
                "pi/6",
                "--pose",
                "0",
                "0",
                "-pi/6",
                "--samples",
                "2000",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"robot", "cicn", "n_samples", "seed", "method", "poses"}
    assert out["robot"] == {"name": "paper 3RRR", "hash": "7f3c879136e1f231"}
    assert out["n_samples"] == 2000 and out["cicn"] == 0.1 and out["method"] == "count"
    keys = {
        "x",
        "y",
        "alpha",
        "in_workspace",
        "icn",
        "p_ws",
        "p_icn",
        "p_f",
        "p_f_count",
        "p_f_gaussian",
        "icn_mean",
        "icn_std",
        "p_f_ci95",
        "p_f_count_ci95",
    }
    assert [set(p) for p in out["poses"]] == [keys, keys]
    assert out["poses"][0]["p_f"] == 0 and out["poses"][0]["p_f_ci95"] == pytest.approx([0, 1 - 0.025 ** (1 / 2000)])
    assert out["poses"][0]["alpha"] == pytest.approx(0.5235987756)
    assert out["poses"][1]["alpha"] == pytest.approx(-0.5235987756)
    assert out["poses"][0]["icn"] == pytest.approx(0.1345, abs=1e-4)


def test_evaluate_poses_file_and_table(tmp_path, capsys):
    f = tmp_path / "p.csv"
    f.write_text("x,y,alpha\n0,0,0\n0.05,0.02,pi/12\n")
    assert main(["evaluate", "--poses-file", str(f), "--samples", "500", "--method", "gaussian"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert "p_f by gaussian" in out[0] and len(out) == 4


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--pose", "nan", "0", "0"], "nan"),
        (["--pose", "inf", "0", "0"], "inf"),
        (["--pose", "0", "0"], "expected 3"),
        (["--pose", "0", "zero", "0"], "zero"),
        (["--pose", "0", "0", "0", "--samples", "1"], "samples"),
        (["--pose", "0", "0", "0", "--cicn", "1.2"], "1.2"),
        (["--pose", "0", "0", "0", "--cicn", "0"], "CICN"),
        (["--poses-file", "/nonexistent.csv"], "nonexistent"),
        ([], "at least one"),
    ],
)
@pytest.mark.slow
def test_bad_input_is_one_line_and_exit_2(args, needle):
    proc = subprocess.run([sys.executable, "-m", "rmp.cli", "evaluate", *args], capture_output=True, text=True)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert needle in lines[0]


def test_bad_csv_header(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("a,b,c\n0,0,0\n")
    assert main(["evaluate", "--poses-file", str(f)]) == 2
