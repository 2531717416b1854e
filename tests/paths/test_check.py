"""Whole-path reliability (rmp.paths.check): the resolution of the ICN search, P_F(path) by Monte Carlo."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize

from rmp.arch.rrr3.kernels import nominal_icn
from rmp.arch.rrr3.model import PAPER, icn
from rmp.arch.rrr3.uncertainty import PAPER_UNCERTAINTY, sample_links
from rmp.io.assets import load_estimator
from rmp.io.robot import PAPER_ROBOT
from rmp.paths.check import _length_above, check_path, path_monte_carlo
from rmp.paths.sample import sample_path
from rmp.reliability.monte_carlo import monte_carlo

ALPHA = math.pi / 6


@pytest.fixture(scope="module")
def est():
    return load_estimator("first-order")


@pytest.fixture(scope="module")
def singular_point():
    """A point of the type-II singularity locus inside the workspace at alpha = 30 deg (nominal ICN ~ 0)."""
    f = lambda p: nominal_icn(PAPER, np.array([[p[0], p[1], ALPHA]]))[0]
    res = minimize(f, x0=[0.139, -0.078], method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-12})
    x = np.array([*res.x, ALPHA])
    assert f(res.x) < 1e-6
    return x


def test_narrow_dip_between_samples_is_not_missed(singular_point):
    """A segment that crosses the singularity (at right angles) exactly half-way between two 0.5 mm samples."""
    phi = np.linspace(0, np.pi, 361)
    ring = singular_point + 2e-4 * np.column_stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)])
    k = int(np.argmax(nominal_icn(PAPER, ring)))  # steepest direction: across the singularity curve
    u = np.array([np.cos(phi[k]), np.sin(phi[k]), 0.0])
    half = 20.5 * 0.0005 - 5e-10
    a, b = singular_point - half * u, singular_point + half * u
    uniform = nominal_icn(PAPER, a + np.linspace(0, 1, 42)[:, None] * (b - a))
    dense = nominal_icn(PAPER, a + np.linspace(0, 1, 20_501)[:, None] * (b - a))  # every 1 um
    sm = sample_path(PAPER, np.array([a, b]))
    assert uniform.min() > 4e-4  # what fixed 0.5 mm sampling sees
    assert dense.min() < 1e-5 and sm.icn.min() < uniform.min() / 50
    assert sm.icn.min() <= dense.min() + 1e-7  # the refined search finds the dip
    assert np.linalg.norm(sm.poses[np.argmin(sm.icn)] - singular_point) < 1e-5


def test_samples_respect_the_stated_step(est):
    wp = np.array([[-0.045, 0.215, ALPHA], [0.0, 0.1, ALPHA], [0.14, -0.18, ALPHA]])
    sm = sample_path(PAPER, wp, step=0.0005)
    assert np.diff(sm.s).max() <= 0.0005 + 1e-12
    assert np.all(np.diff(sm.s) >= 0)
    expected = np.linalg.norm(np.diff(wp[:, :2], axis=0), axis=1).sum()
    assert sm.length == pytest.approx(expected, rel=1e-12)
    np.testing.assert_allclose(sm.icn, icn(PAPER, sm.poses), atol=1e-10)  # against the SVD reference
    for w in wp:  # every waypoint is a sample
        assert np.min(np.linalg.norm(sm.poses - w, axis=1)) < 1e-12


def test_length_above_level_is_exact_for_linear_profiles():
    s = np.array([0.0, 1.0, 2.0, 3.0])
    p = np.array([0.0, 0.02, 0.02, 0.0])  # above 1 % on (0.5, 2.5)
    assert _length_above(s, p, 0.01) == pytest.approx(2.0)


def test_path_p_f_is_at_least_every_point_p_f():
    """With common random numbers, a sample that fails at one point fails the path."""
    wp = np.array([[0.2, -0.095, ALPHA], [0.227, -0.075, ALPHA]])  # low ICN and the workspace edge
    sm = sample_path(PAPER, wp)
    mc = path_monte_carlo(
        PAPER, sm.poses, sm.icn, uncertainty=PAPER_ROBOT.uncertainty, cicn=0.1, n_samples=4000, seed=3
    )
    point = monte_carlo(PAPER_ROBOT, sm.poses, samples=4000, seed=3)
    assert mc.p_f_path >= point.p_f_count.max() - 1e-15
    np.testing.assert_allclose(mc.p_f_points, point.p_f_count, atol=0)
    assert point.p_f_count.max() + 0.1 < mc.p_f_path < 1  # robots fail at different places along it


def test_path_p_f_matches_a_brute_force_per_sample_loop():
    """The reference model (numpy SVD) per drawn robot, one robot at a time."""
    wp = np.array([[0.2, -0.095, ALPHA], [0.227, -0.075, ALPHA]])
    poses = wp[0] + np.linspace(0, 1, 15)[:, None] * (wp[1] - wp[0])
    n = 300
    l1, l2 = sample_links(PAPER, PAPER_UNCERTAINTY, n, 11)
    fails = np.array([(icn(PAPER.with_links(tuple(l1[j]), tuple(l2[j])), poses) <= 0.1).any() for j in range(n)])
    mc = path_monte_carlo(
        PAPER,
        poses,
        nominal_icn(PAPER, poses),
        uncertainty=PAPER_ROBOT.uncertainty,
        cicn=0.1,
        n_samples=n,
        seed=11,
        exhaustive=True,
    )
    assert 0 < fails.mean() < 1
    assert mc.p_f_path == pytest.approx(fails.mean(), abs=0)


@pytest.mark.parametrize("which", [0, 25, 47])
def test_screening_agrees_with_exhaustive_monte_carlo(which):
    import json
    from pathlib import Path

    plans = json.loads((Path(__file__).resolve().parents[1] / "data" / "paper_mode_plans.json").read_text())["plans"]
    wp = np.array(plans[[0, 1, 2][[0, 25, 47].index(which)]]["waypoints"])
    sm = sample_path(PAPER, wp)
    a = path_monte_carlo(PAPER, sm.poses, sm.icn, uncertainty=PAPER_ROBOT.uncertainty, cicn=0.1, n_samples=5000)
    b = path_monte_carlo(
        PAPER, sm.poses, sm.icn, uncertainty=PAPER_ROBOT.uncertainty, cicn=0.1, n_samples=5000, exhaustive=True
    )
    assert a.n_evaluated < b.n_evaluated
    assert a.p_f_path == b.p_f_path
    np.testing.assert_array_equal(a.p_f_points, b.p_f_points)


def test_readme_example_plan_of_the_paper_method_crosses_the_threshold(est):
    """The paper's check (waypoints only) passed a plan whose last segment runs into a singularity."""
    import json
    from pathlib import Path

    plans = json.loads((Path(__file__).resolve().parents[1] / "data" / "paper_mode_plans.json").read_text())["plans"]
    wp = np.array(plans[0]["waypoints"])
    assert (nominal_icn(PAPER, wp) > 0.1).all()  # every waypoint is fine
    rep = check_path(PAPER_ROBOT, wp, estimator=est, samples=10_000)
    assert rep.min_icn < 0.02 and not rep.feasible
    assert rep.segments[-1]["min_icn"] == pytest.approx(rep.min_icn)
    assert rep.mc.p_f_path > 0.5 and rep.length_above > 0.05
    d = rep.to_dict()
    for key in (
        "cicn",
        "n_samples",
        "step_m",
        "length_m",
        "min_icn",
        "min_icn_at",
        "max_p_f",
        "max_p_f_at",
        "mean_p_f",
        "length_above_1pct_m",
        "p_f_path",
        "p_f_path_se",
        "segments",
    ):
        assert key in d
    assert [s["k"] for s in d["segments"]] == list(range(len(wp) - 1))
