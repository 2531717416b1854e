"""Tolerance allocation for a motion (rmp.reliability.tolerances, `rmp tolerances`): the bound, common random numbers,
the factor confirmed by an independent Monte Carlo and tight, the contributions, both architectures, turning motions."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rmp.arch import arch_of
from rmp.errors import InvalidParameter, InvalidTask
from rmp.io.robot import PAPER_ROBOT, Robot, load_robot
from rmp.paths.check import path_monte_carlo
from rmp.paths.sample import sample_path
from rmp.planning.run import run_plan
from rmp.reliability.tolerance_search import RTOL, clopper_pearson, format_p_f, max_failures
from rmp.reliability.tolerances import allocate_tolerances

ROOT = Path(__file__).resolve().parents[2]
RPR = load_robot(ROOT / "assets" / "robots" / "3rpr.toml")
TASK1 = ((-0.045, 0.215, math.pi / 6), (0.14, -0.18, math.pi / 6))


@pytest.fixture(scope="module")
def task1_path() -> np.ndarray:
    """The graph planner's plan of paper task 1 (as `rmp plan --start -0.045 0.215 pi/6 --goal 0.14 -0.18 pi/6`)."""
    return run_plan(*TASK1)[1].waypoints


@pytest.fixture(scope="module")
def task1(task1_path):
    return allocate_tolerances(PAPER_ROBOT, task1_path, 1e-3, n_samples=40_000, seed=0)


def _rmp(*args, cwd=None):
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
    return subprocess.run([sys.executable, "-m", "rmp.cli", *args], capture_output=True, text=True, cwd=cwd, env=env)


# -- the bound -------------------------------------------------------------------------------------
def test_clopper_pearson_zero_failures_is_the_exact_bound_and_never_zero_percent():
    n = 40_000
    lo, hi = clopper_pearson(0, n)
    assert lo == 0 and hi == pytest.approx(1 - 0.025 ** (1 / n), rel=1e-9)  # 9.22e-5
    assert format_p_f(0, n) == "< 9.2e-5 (95 %)"
    lo, hi = clopper_pearson(27, n)
    assert lo < 27 / n < hi


def test_max_failures_is_the_last_count_whose_upper_bound_meets_eps():
    for eps, n in ((1e-3, 40_000), (1e-2, 10_000), (1e-3, 100_000)):
        c = max_failures(eps, n)
        assert clopper_pearson(c, n)[1] <= eps < clopper_pearson(c + 1, n)[1]
    assert max_failures(1e-5, 40_000) == -1
    with pytest.raises(InvalidParameter, match="cannot be shown with 40,000 robots.*--samples >= 368,887"):
        allocate_tolerances(PAPER_ROBOT, [[0, 0.05, 0.3], [0.05, -0.05, 0.0]], 1e-5)


# -- common random numbers -------------------------------------------------------------------------
@pytest.mark.parametrize("robot", [PAPER_ROBOT, RPR], ids=["3RRR", "3RPR"])
def test_scaled_models_draw_the_same_normals_times_k(robot):
    a, m, u = robot.arch, robot.manipulator, robot.uncertainty
    z = a.draw_normals(u, 500, 7)
    base = a.robots_from_normals(m, u, z)
    same = a.sample_robots(m, u, 500, 7)
    twice = a.robots_from_normals(m, u.scaled(2.0), z)
    for name in base.__dataclass_fields__:
        x, y, w = getattr(base, name), getattr(same, name), getattr(twice, name)
        if x is None:
            continue
        np.testing.assert_array_equal(x, y)
        nominal = np.asarray(getattr(m, name)) if name in ("l1", "l2") else 0.0
        np.testing.assert_allclose(w - nominal, 2.0 * (x - nominal), rtol=1e-12, atol=1e-15)
    assert [t.sigma for t in u.scaled(0.5).tolerances()] == [0.5 * t.sigma for t in u.tolerances()]
    f = np.arange(1, len(u.tolerances()) + 1, dtype=float)
    assert [t.sigma for t in u.scaled(f).tolerances()] == [fj * t.sigma for fj, t in zip(f, u.tolerances())]


# -- the Done-when of the issue: paper task 1, EPS = 1e-3 --------------------------------------------
@pytest.mark.slow
def test_task1_factor_is_confirmed_by_an_independent_monte_carlo_and_is_tight(task1, task1_path):
    """k from 40,000 robots (seed 0); an independent Monte Carlo of 100,000 robots (seed 12345) meets EPS at
    sigma * k, and at sigma * 1.15 k exceeds it (its 95 % interval lies above EPS)."""
    r = task1
    assert 0.9 < r.scale < 1.0  # the paper's 0.6 mm is just too loose for this plan at EPS = 1e-3
    assert r.failures <= r.c_max and clopper_pearson(r.failures, r.n_samples)[1] <= 1e-3
    d = r.to_dict()
    assert d["failures_upper"] > r.c_max and d["scale_upper"] / r.scale <= 1 + RTOL  # the bracket, both full counts
    m, u = PAPER_ROBOT.manipulator, PAPER_ROBOT.uncertainty
    sm = sample_path(m, task1_path)
    n = 100_000
    at_k = path_monte_carlo(
        m, sm.poses, sm.icn, uncertainty=u.scaled(r.scale), cicn=PAPER_ROBOT.cicn, n_samples=n, seed=12345
    )
    above = path_monte_carlo(
        m, sm.poses, sm.icn, uncertainty=u.scaled(1.15 * r.scale), cicn=PAPER_ROBOT.cicn, n_samples=n, seed=12345
    )
    assert at_k.p_f_path <= 1e-3
    assert clopper_pearson(round(above.p_f_path * n), n)[0] > 1e-3


def test_task1_reports_sigmas_stretch_and_contributions(task1):
    d = task1.to_dict()
    assert d["sigmas"]["sigma_l1"] == pytest.approx([0.0006 * task1.scale] * 3)
    st = d["stretch"]
    assert st["s_from_m"] <= st["max_p_f_s_m"] <= st["s_to_m"] and st["min_icn"] > 0.1
    assert 0.5 < st["share_of_failures"] <= 1.0
    shares = [c["share"] for c in d["contributions"]]
    assert sum(shares) == pytest.approx(1.0) and shares == sorted(shares, reverse=True)
    assert "first-order variance shares" in d["contributions_method"]
    assert d["p_f_path_text"].endswith("]") and d["crn_mismatches"] == 0
    # ~10 bisection steps on a few dozen robots each, plus the bracket's full evaluations
    assert sum(s["robots"] < 1000 for s in d["bisection"]) >= 8


def test_one_sigma_ten_times_the_others_ranks_first(task1_path):
    u = PAPER_ROBOT.uncertainty.scaled([0.1, 1.0, 0.1, 0.1, 0.1, 0.1, 0, 0])  # sigma_l1[2] = 10 x every other one
    robot = Robot(name="one loose link", manipulator=PAPER_ROBOT.manipulator, uncertainty=u)
    r = allocate_tolerances(robot, task1_path, 1e-3, n_samples=10_000, seed=1)
    top = r.contributions[0]
    assert top["parameter"] == "sigma_l1[2]" and top["share"] > 0.5
    assert r.failures <= r.c_max


def test_one_sigma_ten_times_the_other_ranks_first_on_the_3rpr():
    u = RPR.uncertainty.scaled([1.0, 0.1])
    robot = Robot(name="3RPR, loose base", manipulator=RPR.manipulator, uncertainty=u, cicn=RPR.cicn)
    r = allocate_tolerances(robot, [[-0.05, -0.1, 0.0], [0.05, -0.1, 0.0]], 1e-2, n_samples=10_000, seed=0)
    assert [c["parameter"] for c in r.contributions] == ["sigma_base_joint", "sigma_platform_joint"]
    assert r.contributions[0]["share"] > 0.5 and r.failures <= r.c_max < r.to_dict()["failures_upper"]


@pytest.mark.slow
def test_turning_motions_on_both_architectures():
    for robot, wp in (
        (PAPER_ROBOT, [[0.0, 0.05, 0.3], [0.05, -0.05, 0.0]]),
        (RPR, [[0.0, -0.05, 0.1], [0.05, -0.1, 0.0]]),
    ):
        r = allocate_tolerances(robot, wp, 1e-2, n_samples=5_000, seed=3)
        d = r.to_dict()
        assert r.failures <= r.c_max < d["failures_upper"] and d["scale_upper"] / r.scale <= 1 + RTOL
        assert d["stretch"] is not None and abs(sum(c["share"] for c in d["contributions"]) - 1) < 1e-9


@pytest.mark.slow
def test_per_parameter_allocation_meets_eps_and_costs_no_more(task1_path):
    r = allocate_tolerances(PAPER_ROBOT, task1_path, 1e-3, n_samples=20_000, seed=0, per_parameter=True)
    pp = r.to_dict()["per_parameter"]
    assert pp["failures"] <= r.c_max
    assert pp["cost"] == pytest.approx(sum(1 / s for s in pp["sigmas"]["sigma_l1"] + pp["sigmas"]["sigma_l2"]))
    assert pp["cost_common"] == pytest.approx(6 / (0.0006 * r.scale))
    assert pp["saving"] > 0.05  # the chains are not equally critical on this path
    assert r.allocated_robot().uncertainty == r.per_parameter["uncertainty"]


def test_a_path_the_nominal_robot_already_fails_is_told_in_one_line():
    with pytest.raises(InvalidTask, match=r"nominal robot already fails on this path \(ICN 0\.08\d+ <= CICN 0\.1"):
        allocate_tolerances(PAPER_ROBOT, [[-0.045, 0.215, math.pi / 6], [0.0, 0.1, 0.0]], 1e-3, n_samples=10_000)
    with pytest.raises(InvalidTask, match="outside the workspace"):
        allocate_tolerances(RPR, [[-0.23, -0.05, 0.0], [-0.06, -0.12, 0.0]], 1e-2, n_samples=1000)


# -- the command -----------------------------------------------------------------------------------
@pytest.mark.slow
def test_cli_writes_a_valid_robot_file_and_never_overwrites_it(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text("x,y,alpha\n-0.05,-0.1,0\n0.05,-0.1,0\n")
    robot = ROOT / "assets" / "robots" / "3rpr.toml"
    out = tmp_path / "tight.toml"
    args = [
        "tolerances",
        "--path",
        str(path),
        "--max-p-f-path",
        "0.01",
        "--robot",
        str(robot),
        "--samples",
        "5000",
        "--write-robot",
        str(out),
    ]
    p = _rmp(*args, "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    written = load_robot(out)
    assert written.uncertainty.values() == d["sigmas"] and written.hash == d["written_robot"]["hash"]
    assert written.manipulator == RPR.manipulator and written.arch is arch_of(RPR.manipulator)
    before = out.read_text()
    p = _rmp(*args)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "exists; pass --force" in p.stderr
    assert out.read_text() == before
    bad = tmp_path / "bad.csv"
    bad.write_text("x,y,alpha\n-0.23,-0.05,0\n-0.06,-0.12,0\n")
    p = _rmp("tolerances", "--path", str(bad), "--max-p-f-path", "0.01", "--robot", str(robot))
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "nominal robot already fails" in p.stderr
