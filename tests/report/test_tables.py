"""The panel's HTML tables (rmp.report.tables)."""

import re

from rmp.arch.rrr3.model import PAPER
from rmp.io.assets import load_estimator, load_paper_map
from rmp.report.tables import html_table, result_tables
from rmp.session.planner_session import PlannerSession


def test_html_table_right_aligns_numbers_and_fades_rows():
    html = html_table(["k", "ICN"], [["0", "0.1345"], ["1", "0.1072"]], "lr", faded=[False, True])
    assert html.count("<tr") == 3 and html.count("opacity:0.45") == 1
    assert re.search(r"text-align:right;white-space:nowrap'>0.1345<", html)
    assert "tabular-nums" in html  # digits of equal width: columns line up


def test_result_tables_have_waypoints_segments_path_and_monte_carlo_once_run(tmp_path):
    fmap = load_paper_map()
    s = PlannerSession(PAPER, fmap, load_estimator("first-order", PAPER, cicn=fmap.cicn), tmp_path)
    assert "No plan yet" in result_tables(s.rows(), s.result)
    assert s.start_plan() and s.wait(30) is not None
    html = result_tables(s.rows(), s.result, s.path_report)
    r = s.result
    assert html.count("class='rmp-waypoints'") == 1 and html.count("class='rmp-segments'") == 1
    assert "Segments (whole motion)" in html and f"{r.path.min_icn:.4f}" in html and "press <i>Monte Carlo</i>" in html
    assert html.split("rmp-segments")[1].count("<tr") == len(r.waypoints)  # header + one row per segment
    s.verify(n_samples=2000)
    s.verify_path(n_samples=2000)
    html = result_tables(s.rows(), s.result, s.path_report)
    assert "MC P_F [%]" in html and "P_F(path) by Monte Carlo (n_s = 2,000)" in html
