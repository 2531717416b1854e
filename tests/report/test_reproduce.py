import json
import math

import numpy as np
import pytest

from rmp.arch.rrr3.model import PAPER
from rmp.cli import main
from rmp.io.assets import load_estimator, load_paper_map
from rmp.planning.ga import GASettings
from rmp.report.reproduce import PAPER as PAPER_TABLES
from rmp.report.reproduce import median_run, paper_metrics, run_all, summarize


@pytest.fixture(scope="module")
def runs():
    fmap = load_paper_map()
    est = load_estimator("first-order", PAPER, cicn=fmap.cicn)
    return run_all(PAPER, est, fmap, seeds=3, settings=GASettings(max_generations=300), mc_samples=4000)


@pytest.mark.slow
def test_both_checks_run_and_the_path_check_is_honest(runs):
    """Every run carries the whole-path report; path-check runs that are reliable really are, along the path."""
    assert {r.check for r in runs} == {"waypoints", "path"}
    for r in runs:
        assert r.path is not None and r.path["n_samples"] == 4000
        raw = r.p_f_mc[1:-1][r.result.icn[1:-1] > 0.1]  # eq. (6) sets 1 at ICN <= CICN; elsewhere it is the count
        assert r.path["p_f_path"] >= max(raw, default=0.0) - 1e-12  # same samples: a waypoint failure fails the path
        if r.path["feasible"]:
            assert r.path["min_icn"] > 0.1 and r.path["max_p_f"] <= r.result.max_p_f


def test_paper_values_match_the_papers_quoted_averages():
    # Sec. 4.2-4.3 quote these averages of Tables 1-4
    quoted = {
        ("task1", "reliable"): (0.1389, 0.0006),
        ("task2", "reliable"): (0.1103, 0.0018),
        ("task1", "unreliable"): (0.1497, 0.0812),
        ("task2", "unreliable"): (0.1198, 0.0909),
    }
    for key, (icn, pf) in quoted.items():
        p = paper_metrics(*key)
        assert p["mean_icn"] == pytest.approx(icn, abs=1e-4)
        assert p["mean_p_f_est"] == pytest.approx(pf, abs=1e-4)
    assert len(PAPER_TABLES) == 4


def test_summary_statistics_come_from_the_runs(runs):
    s = summarize(runs)
    assert set(s) == {
        f"{t}/{st}/{c}" for t in ("task1", "task2") for st in ("reliable", "unreliable") for c in ("waypoints", "path")
    }
    for key, row in s.items():
        task, strategy, check = key.split("/")
        vals = np.array([r.metrics()["mean_p_f_mc"] for r in runs if r.group == key])
        assert row["n"] == 3
        assert row["mean_p_f_mc"]["median"] == pytest.approx(np.median(vals))
        assert row["mean_p_f_mc"]["min"] <= row["mean_p_f_mc"]["median"] <= row["mean_p_f_mc"]["max"]
        assert sum(row["stopped_by"].values()) == 3
        path_vals = np.array([r.metrics()["path_p_f_mc"] for r in runs if r.group == key])
        assert row["path_p_f_mc"]["median"] == pytest.approx(np.median(path_vals))
        m = median_run(runs, task, strategy, check).metrics()["path_p_f_mc"]
        assert m == pytest.approx(np.sort(path_vals)[1])
    r = runs[0]
    # metrics exclude start and goal, and the Monte Carlo column is a real estimate at those waypoints
    assert r.metrics()["mean_icn"] == pytest.approx(r.result.icn[1:-1].mean())
    assert np.all((r.p_f_mc >= 0) & (r.p_f_mc <= 1))


@pytest.mark.slow
def test_cli_reproduce_writes_report_and_refuses_overwrite(tmp_path, capsys):
    out = tmp_path / "rep"
    assert main(["reproduce", "--seeds", "2", "--generations", "200", "--out", str(out)]) == 0
    doc = json.loads((out / "report.json").read_text())
    assert len(doc["runs"]) == 16 and doc["meta"]["seeds"] == 2
    assert "Table 1" in (out / "report.md").read_text() and "P_F(path)" in (out / "report.md").read_text()
    for name in ("summary.png", "task1_reliable_waypoints.png", "task2_unreliable_path.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    before = (out / "report.json").read_bytes()
    assert main(["reproduce", "--seeds", "2", "--generations", "200", "--out", str(out)]) == 2
    assert "exists" in capsys.readouterr().err
    assert (out / "report.json").read_bytes() == before
    assert main(["reproduce", "--seeds", "0", "--out", str(tmp_path / "x")]) == 2
    assert math.isfinite(doc["summary"]["task1/reliable/path"]["path_min_icn"]["median"])
