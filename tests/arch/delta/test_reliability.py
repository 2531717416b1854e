"""The Delta's Monte Carlo, first-order estimator, torch backend, path check, robot file, drawing and bodies, and the
library's front doors (rmp.load_robot, rmp.monte_carlo, rmp.check_path) on the shipped example."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numba as nb
import numpy as np
import pytest

import rmp
from rmp import arch
from rmp.arch import compiled
from rmp.arch.delta.model import DEFAULT, Delta
from rmp.arch.delta.uncertainty import ArmUncertainty, Samples, reach_slack
from rmp.errors import InvalidParameter
from rmp.io.robot import Robot, load_robot
from rmp.reliability.first_order import FirstOrderEstimator
from rmp.reliability.monte_carlo import monte_carlo

from .test_model import poses, ref_icn, rot

ROOT = Path(__file__).resolve().parents[3]
EXAMPLE = ROOT / "assets" / "robots" / "delta.toml"
M = DEFAULT
A = arch.architecture("delta")
JOINTS = ArmUncertainty(0.001, 0.001, 0.0005, 0.0005)  # large errors: P_F in (0, 1) over a wide band


def band(m, lo, hi, n, seed=1):
    p = poses(40000, seed)
    v = arch.icn(m, p)
    return p[(v > lo) & (v < hi)][:n]


# -- the example and the front doors -------------------------------------------------------------------------
def test_the_example_loads_and_its_cicn_splits_the_workspace():
    """`rmp.load_robot` reads the shipped file; over the workspace below the base (a 3-D grid) most poses have an ICN
    above its CICN 0.2 and a sizable part below (the outer rim, the poses near full stretch or folded)."""
    r = rmp.load_robot(EXAMPLE)
    assert r.name == "industrial delta" and r.arch is A and r.manipulator == M and r.cicn == 0.2
    assert r.uncertainty == ArmUncertainty() and r.design_warnings == [] and arch.symmetry(M, r.uncertainty) == 3
    ax = np.linspace(-1.0, 1.0, 41)
    X, Y, Z = np.meshgrid(ax, ax, np.linspace(-1.15, -0.3, 35))
    v = arch.nominal_icn(M, np.column_stack([X.ravel(), Y.ravel(), Z.ravel()]))
    share = (v[v > 0] > r.cicn).mean()
    assert 0.6 < share < 0.85 and 0.5 < v.max() < 0.6


def test_monte_carlo_end_to_end_and_the_torch_backend(monkeypatch):
    r = load_robot(EXAMPLE)
    p = band(M, 0.2, 0.21, 6)
    est = rmp.monte_carlo(r, p, samples=20000, seed=2)
    assert est.to_dict()["poses"][0].keys() >= {"x", "y", "z", "p_f"} and (est.p_f_count > 0).any()
    tor = rmp.monte_carlo(r, p, samples=20000, seed=2, backend="torch")
    np.testing.assert_array_equal(tor.p_f_count, est.p_f_count)
    np.testing.assert_allclose(tor.icn_mean, est.icn_mean, rtol=0, atol=1e-9)
    smp = A.sample_robots(M, JOINTS, 3000, 5)
    q = poses(300, 6)
    got = A.icn_samples_torch(M, q, *A.torch_samples(smp, "cpu"), device="cpu").numpy()
    ref = A.icn_samples(M, q, smp)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9)
    assert (ref > 0).mean() > 0.3 and (ref == 0).mean() > 0.1


def test_path_check_and_first_order_end_to_end():
    r = Robot(name="d", manipulator=M, uncertainty=JOINTS, cicn=0.2)
    ok = rmp.check_path(r, [[0.0, 0.0, -0.7], [0.2, 0.1, -0.8]], samples=4000)
    assert ok.feasible and ok.min_icn > 0.3
    bad = rmp.check_path(r, [[0.0, 0.0, -0.7], [0.0, 0.0, -1.3]], samples=4000)  # below the deepest pose
    assert not bad.feasible
    p = band(M, 0.19, 0.23, 40, seed=3)
    mc = monte_carlo(r, p, samples=20000, seed=1)
    fo = FirstOrderEstimator(M, JOINTS, 0.2).p_f(p)
    assert np.abs(fo - mc.p_f_count).max() < 0.08 and np.abs(fo - mc.p_f_count).mean() < 0.02


def test_first_order_workspace_failure_matches_the_monte_carlo_near_the_edge():
    """P_WS in closed form (first order in the margins L_B - D_min, D_max - L_B) against the count of robots that
    cannot close, at poses near the outer edge."""
    p = poses(40000, 7)
    s = reach_slack(M, p, Samples(M.la[None], M.lb[None]))[:, 0]  # the nominal robot's slack [m]
    p = p[(s > -0.002) & (s < 0.002)][:200]
    mc = monte_carlo(Robot(name="d", manipulator=M, uncertainty=JOINTS, cicn=0.2), p, samples=20000, seed=3)
    pws = A.p_ws(M, JOINTS, p)
    mid = (mc.p_ws > 0.05) & (mc.p_ws < 0.95)
    assert mid.sum() > 30 and np.abs(pws - mc.p_ws).max() < 0.03


@pytest.mark.slow
def test_monte_carlo_p_f_matches_an_independent_monte_carlo_at_band_poses():
    """At poses just above CICN both draw their own robots (the test's in the base frame, the package's in the
    chain frames: the same isotropic distribution); the count P_F agrees within 4.5 binomial standard errors."""
    p = band(M, 0.2, 0.215, 4, seed=8)
    assert len(p) == 4
    n = 3000
    got = monte_carlo(Robot(name="d", manipulator=M, uncertainty=JOINTS, cicn=0.2), p, samples=n, seed=4).p_f_count
    rng = np.random.default_rng(12)
    u = JOINTS
    for pose, pf in zip(p, got):
        fails = 0
        for _ in range(n):
            la = M.la + np.asarray(u.sigma_upper_arm) * rng.standard_normal(3)
            lb = M.lb + np.asarray(u.sigma_forearm) * rng.standard_normal(3)
            dB = u.sigma_base_joint * rng.standard_normal((3, 3))
            dP = u.sigma_platform_joint * rng.standard_normal((3, 3))
            fails += ref_icn(M, pose, dB, dP, la, lb) <= 0.2
        q = fails / n
        se = math.sqrt((pf * (1 - pf) + q * (1 - q)) / n) + 1e-12
        assert abs(pf - q) <= 4.5 * se + 1.0 / n, (pose, pf, q)
    assert got.max() > 0.05


def test_a_120_degree_turn_keeps_p_f_within_its_standard_error():
    p = band(M, 0.2, 0.215, 5, seed=9)
    r = Robot(name="d", manipulator=M, uncertainty=JOINTS, cicn=0.2)
    a = monte_carlo(r, p, samples=20000, seed=1).p_f_count
    b = monte_carlo(r, rot(p), samples=20000, seed=1).p_f_count
    se = np.sqrt((a * (1 - a) + b * (1 - b)) / 20000) + 1e-12
    assert (np.abs(a - b) <= 4.5 * se + 1e-4).all() and a.max() > 0.05


def test_reach_slack_is_negative_exactly_where_a_drawn_robot_cannot_close():
    smp = A.sample_robots(M, JOINTS, 400, 2)
    p = poses(400, 10)
    s = reach_slack(M, p, smp)
    v = A.icn_samples(M, p, smp)
    assert ((s < 0) == (v == 0)).mean() > 0.9999 and (s < 0).mean() > 0.1
    z = A.draw_normals(JOINTS, 400, 2)
    assert z.shape == (400, A.normal_dim(JOINTS)) == (400, 24)
    assert A.draw_normals(ArmUncertainty(), 400, 2).shape == (400, 6)
    np.testing.assert_array_equal(A.draw_normals(ArmUncertainty(), 400, 2), z[:, :6])  # the arms drawn first


def test_tolerances_and_scaling():
    u = JOINTS
    tols = u.tolerances()
    assert [t.name for t in tols][:4] == [
        "sigma_upper_arm[1]",
        "sigma_upper_arm[2]",
        "sigma_upper_arm[3]",
        "sigma_forearm[1]",
    ]
    assert sorted(c for t in tols for c in t.columns) == list(range(24))
    s = u.scaled([1, 2, 3, 4, 5, 6, 7, 8])
    assert s.sigma_upper_arm == (0.001, 0.002, 0.003) and s.sigma_forearm == (0.004, 0.005, 0.006)
    assert s.sigma_base_joint == 0.0035 and s.sigma_platform_joint == 0.004
    assert u.scaled(2.0).sigma_forearm == (0.002,) * 3


# -- the robot file ----------------------------------------------------------------------------------------------
def test_robot_file_round_trips(tmp_path):
    r = load_robot(EXAMPLE)
    f = tmp_path / "again.toml"
    f.write_text(r.to_toml())
    assert load_robot(f) == r and load_robot(f).hash == r.hash
    m = Delta(0.21, 0.04, (0.3, 0.31, 0.32), 0.7, (10.0, 130.0, 250.5))
    table = tomllib.loads("\n".join(A.geometry_toml(m)))["geometry"]
    assert A.geometry_from_table(table, lambda k: k) == m
    assert A.geometry_from_dict(m.to_dict()) == m
    u = ArmUncertainty((0.0001, 0.0002, 0.0003), 0.0004, 0.0005, 0.0)
    assert A.uncertainty_from_table(tomllib.loads("\n".join(A.uncertainty_toml(u)))["uncertainty"], str) == u
    g = tmp_path / "defaults.toml"
    g.write_text('architecture = "delta"\n')
    d = load_robot(g)
    assert d.manipulator == M and d.uncertainty == ArmUncertainty() and d.name == "defaults"


@pytest.mark.parametrize(
    "text, match",
    [
        ("[geometry]\nupper_arm = [0.3, 0.3]", r"\[geometry\] upper_arm must be a number or three numbers"),
        ("[geometry]\nforearm = -0.8", r"\[geometry\] forearm must be > 0"),
        ('[geometry]\nbase_radius = "a"', r"\[geometry\] base_radius must be a number"),
        ("[geometry]\nplatform_radius = -0.1", r"\[geometry\] platform_radius must be >= 0"),
        ("[geometry]\nchain_angles_deg = [0, 120]", r"\[geometry\] chain_angles_deg must be three angles"),
        ("[geometry]\nchain_angles_deg = [0, 360, 240]", r"\[geometry\] chain_angles_deg must be three distinct"),
        ("[geometry]\nupper_arm = 0.01\nforearm = 0.02", r"empty workspace.*base_radius, platform_radius, upper_arm"),
        ("[uncertainty]\nsigma_forearm = -1", r"\[uncertainty\] sigma_forearm must be >= 0"),
        ("[uncertainty]\nsigma_base_joint = [1, 2, 3]", r"\[uncertainty\] sigma_base_joint must be a number"),
        ("[uncertainty]\nsigma_upper_arm = 0\nsigma_forearm = 0", r"at least one standard deviation must be > 0"),
        ("[uncertainty]\nsigma_l1 = 0.001", r"unknown key 'sigma_l1' in \[uncertainty\]"),
        ("[geometry]\nl1 = 0.2", r"unknown key 'l1' in \[geometry\]"),
    ],
)
def test_bad_robot_files_name_the_key(tmp_path, text, match):
    f = tmp_path / "r.toml"
    f.write_text('architecture = "delta"\n' + text + "\n")
    with pytest.raises(InvalidParameter, match=match) as exc:
        load_robot(f)
    assert "\n" not in str(exc.value)


def test_design_warnings():
    assert A.design_warnings(M) == []
    w = A.design_warnings(Delta(base_radius=0.1, platform_radius=0.5))
    assert any("platform_radius >= base_radius + upper_arm" in x for x in w)
    assert any("not longer than its upper arm" in x for x in A.design_warnings(Delta(forearm=0.3)))
    assert any("below the base on its axis" in x for x in A.design_warnings(Delta(0.9, 0.0, 0.3, 0.3)))
    assert any("half a turn" in x for x in A.design_warnings(Delta(chain_angles_deg=(0.0, 60.0, 120.0))))


# -- drawing and bodies ------------------------------------------------------------------------------------------
@nb.njit(cache=False)
def _bodies_through_interface(kin, p):  # pragma: no cover - compiled
    segs, plat = compiled.new_bodies(kin)
    out_s = np.empty((p.shape[0], segs.shape[0], 2, 3))
    out_p = np.empty((p.shape[0], 3, 3))
    for n in range(p.shape[0]):
        compiled.bodies(kin, p[n, 0], p[n, 1], p[n, 2], segs, plat)
        out_s[n] = segs
        out_p[n] = plat
    return out_s, out_p


def test_drawing_and_bodies_are_3d_and_agree_with_the_kinematics():
    p = poses(300, 11)
    links, plat = A.bodies(M, p)
    assert links.shape == (300, 6, 2, 3) and plat.shape == (300, 3, 3) and A.link_names[3] == "forearm 1"
    s, q = _bodies_through_interface(arch.kernel_constants(M), p)
    np.testing.assert_allclose(s, links, rtol=0, atol=1e-12)
    np.testing.assert_allclose(q, plat, rtol=0, atol=1e-12)
    ok = arch.in_workspace(M, p)
    lengths = np.linalg.norm(links[ok, :, 1] - links[ok, :, 0], axis=-1)
    np.testing.assert_allclose(lengths, np.broadcast_to(np.r_[M.la, M.lb], lengths.shape), atol=1e-12)
    mech = A.mechanism(M, p[ok][0])
    assert mech.ok and mech.problem is None and mech.joints().shape == (9, 3) and mech.dim == 3
    assert mech.link_segments().shape == (9, 2, 3) and [x.segments.shape for x in mech.parts()] == [(3, 2, 3)] * 3
    off = A.mechanism(M, [0.0, 0.0, -1.3])
    assert not off.ok and off.problem == "chains 1, 2, 3 cannot close" and off.parts()[0].role == "actuated"
    assert A.base_edges(M).shape == (3, 2, 3) and A.platform_outline(M, p[:4]).shape == (4, 3, 3)
    np.testing.assert_allclose(A.platform_outline(M, p[:4]).mean(axis=1), p[:4], atol=1e-12)
