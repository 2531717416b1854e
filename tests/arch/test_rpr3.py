"""The planar 3RPR (rmp.arch.rpr3) against an independent numpy model written here, its robot file, its
hit-or-miss test, and the planners end to end on the shipped example."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from rmp import arch
from rmp.arch.rpr3.hit_or_miss import segments_valid
from rmp.arch.rpr3.model import DEFAULT, jacobians
from rmp.arch.rpr3.uncertainty import JointUncertainty
from rmp.errors import InvalidParameter, InvalidTask
from rmp.io.robot import Robot, load_robot
from rmp.reliability.monte_carlo import monte_carlo

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "assets" / "robots" / "3rpr.toml"
M = DEFAULT


# -- an independent model: the definitions, plain numpy, one pose at a time ---------------------------
def _ref_rows(A, c, pose):
    x, y, a = pose
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    rows, rho = [], []
    for Ai, ci in zip(A, c):
        rc = R @ ci
        d = np.array([x, y]) + rc - Ai
        u = d / np.linalg.norm(d)
        rows.append([u[0], u[1], rc[0] * u[1] - rc[1] * u[0]])
        rho.append(np.linalg.norm(d))
    return np.array(rows), np.array(rho)


def _ref_icn(A, c, stroke, lc, pose):
    J, rho = _ref_rows(np.asarray(A), np.asarray(c), pose)
    if ((rho < stroke[0]) | (rho > stroke[1])).any():
        return 0.0
    s = np.linalg.svd(J / np.array([1.0, 1.0, lc]), compute_uv=False)
    return s[-1] / s[0]


def _poses(n, seed, alpha=0.6):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-0.25, 0.25, n), rng.uniform(-0.2, 0.25, n), rng.uniform(-alpha, alpha, n)])


def test_icn_matches_an_independent_svd_model_at_200_poses():
    inside = _poses(4000, 1)
    inside = inside[arch.in_workspace(M, inside)][:200]
    assert len(inside) == 200
    ref = np.array([_ref_icn(M.base, M.platform, M.stroke, M.lc, p) for p in inside])
    np.testing.assert_allclose(arch.icn(M, inside), ref, rtol=0, atol=1e-9)
    np.testing.assert_allclose(arch.nominal_icn(M, inside), ref, rtol=0, atol=1e-9)
    outside = _poses(400, 2)
    outside = outside[~arch.in_workspace(M, outside)]
    assert len(outside) > 50 and (arch.icn(M, outside) == 0).all() and (arch.nominal_icn(M, outside) == 0).all()


def test_jacobian_matches_finite_differences_of_the_inverse_kinematics():
    poses = _poses(50, 3)
    J, B = jacobians(M, poses)
    h = 1e-6
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        fd = (arch.inverse_kinematics(M, poses + e).theta - arch.inverse_kinematics(M, poses - e).theta) / (2 * h)
        np.testing.assert_allclose(J[:, :, k], fd, atol=1e-7)
    assert (B == 1).all()


def _concurrency(A, c, pose):
    """Distance-like measure of how far the three leg lines are from one point (or from being parallel): the
    smallest singular value of the line coordinates [n_i, -n_i . A_i] normalized per line (lines through one point
    or all parallel are linearly dependent as projective lines). Geometric: no Jacobian."""
    x, y, a = pose
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    L = []
    for Ai, ci in zip(A, c):
        B = np.array([x, y]) + R @ ci
        t = (B - Ai) / np.linalg.norm(B - Ai)
        n = np.array([-t[1], t[0]])
        L.append([n[0], n[1], -n @ Ai])
    return np.linalg.svd(np.array(L), compute_uv=False)[-1] * np.sign(np.linalg.det(np.array(L)))


@pytest.mark.slow
def test_icn_zero_sits_where_the_three_leg_lines_are_concurrent():
    """On random lines across the singular locus the ICN (SVD of J) reaches 0 exactly where the leg lines' signed
    concurrency measure (a 3x3 determinant of line coordinates, no J) changes sign."""
    rng = np.random.default_rng(4)
    found = 0
    for _ in range(400):
        p0, p1 = _poses(2, int(rng.integers(1 << 30)), alpha=0.5)
        p1[2] = p0[2]
        t = np.linspace(0, 1, 801)
        line = p0 + t[:, None] * (p1 - p0)
        if not arch.in_workspace(M, line).all():
            continue
        g = np.array([_concurrency(M.base, M.platform, p) for p in line])
        k = np.nonzero(np.sign(g[:-1]) != np.sign(g[1:]))[0]
        if len(k) != 1:
            continue
        k = int(k[0])
        lo, hi = t[k], t[k + 1]  # bisect the geometric zero
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            gm = _concurrency(M.base, M.platform, p0 + mid * (p1 - p0))
            lo, hi = (mid, hi) if np.sign(gm) == np.sign(g[k]) else (lo, mid)
        t_geo = 0.5 * (lo + hi)
        v = arch.icn(M, line)
        fine = np.linspace(t[max(k - 2, 0)], t[min(k + 3, 800)], 4001)
        vf = arch.icn(M, p0 + fine[:, None] * (p1 - p0))
        t_icn = fine[np.argmin(vf)]
        assert vf.min() < 1e-3 and v.max() > 0.01
        assert abs(t_icn - t_geo) * np.linalg.norm((p1 - p0)[:2]) < 1e-6
        found += 1
        if found == 10:
            break
    assert found == 10


@pytest.mark.slow
def test_monte_carlo_p_f_matches_the_test_models_own_monte_carlo_at_band_poses():
    """At poses just above CICN both draw their own robots; the package's count P_F and the test model's agree
    within 4.5 binomial standard errors of their difference."""
    u = JointUncertainty(0.0005, 0.0005)
    cand = _poses(20000, 5, alpha=0.5)
    v = arch.icn(M, cand)
    band = cand[(v > 0.1) & (v < 0.13)][:4]
    assert len(band) == 4
    n = 4000
    got = monte_carlo(Robot(manipulator=M, uncertainty=u, cicn=0.1), band, samples=n, seed=3).p_f_count
    rng = np.random.default_rng(11)
    for pose, p in zip(band, got):
        fails = 0
        for _ in range(n):
            A = M.base + u.sigma_base_joint * rng.standard_normal((3, 2))
            c = M.platform + u.sigma_platform_joint * rng.standard_normal((3, 2))
            fails += _ref_icn(A, c, M.stroke, M.lc, pose) <= 0.1
        q = fails / n
        se = math.sqrt((p * (1 - p) + q * (1 - q)) / n) + 1e-12
        assert abs(p - q) <= 4.5 * se + 1.0 / n, (pose, p, q)
    assert got.max() > 0.05  # the band poses are at risk: the test can fail


@pytest.mark.slow
def test_hit_or_miss_is_conservative_against_dense_sampling():
    rng = np.random.default_rng(6)
    p0, p1 = _poses(3000, 7), _poses(3000, 8)
    for turning in (False, True):
        if not turning:
            p1[:, 2] = p0[:, 2]
        ok = segments_valid(M, p0, p1)
        t = np.linspace(0, 1, 2001)
        dense = np.array([arch.in_workspace(M, a + t[:, None] * (b - a)).all() for a, b in zip(p0, p1)])
        assert not (ok & ~dense).any()  # never accepts a segment that leaves the workspace
        assert ok.sum() > 50 and (~ok).sum() > 50
        if not turning:
            assert (ok == dense).mean() > 0.995  # exact up to the sampling's own misses
        else:
            assert (ok == dense).mean() > 0.98
    del rng


@pytest.mark.parametrize(
    "text, match",
    [
        ("[geometry]\nbase_joints = [[0, 0], [1, 0]]", r"\[geometry\] base_joints must be three \[x, y\] points"),
        ('[geometry]\nplatform_joints = [[0, 0], [1, 0], [0, "a"]]', r"\[geometry\] platform_joints must be a number"),
        ("[geometry]\nstroke = [0.4, 0.1]", r"\[geometry\] stroke must be \[min, max\] with 0 < min < max"),
        ("[geometry]\nstroke = [0.1]", r"\[geometry\] stroke must be \[min, max\]"),
        ("[geometry]\ncharacteristic_length = -1", r"\[geometry\] characteristic_length must be > 0"),
        ("[geometry]\nstroke = [0.01, 0.02]", r"empty workspace.*base_joints, platform_joints and stroke"),
        ("[uncertainty]\nsigma_base_joint = -1", r"\[uncertainty\] sigma_base_joint must be >= 0"),
        ("[uncertainty]\nsigma_l1 = 0.001", r"unknown key 'sigma_l1' in \[uncertainty\]"),
        ("[geometry]\nl1 = 0.2", r"unknown key 'l1' in \[geometry\]"),
    ],
)
def test_bad_robot_files_name_the_key(tmp_path, text, match):
    f = tmp_path / "r.toml"
    f.write_text('architecture = "3RPR"\n' + text + "\n")
    with pytest.raises(InvalidParameter, match=match) as exc:
        load_robot(f)
    assert "\n" not in str(exc.value)


def test_similar_triangles_warn_and_the_example_round_trips(tmp_path):
    r = load_robot(EXAMPLE)
    assert r.arch.name == "3RPR" and r.design_warnings == [] and r.manipulator.lc == 0.08
    g = tmp_path / "again.toml"
    g.write_text(r.to_toml())
    assert load_robot(g) == r and load_robot(g).hash == r.hash
    f = tmp_path / "similar.toml"  # the platform is the base scaled by 0.2 and turned by 180 deg
    f.write_text(
        'architecture = "3RPR"\n[geometry]\nplatform_joints = [[0.05, 0.029], [-0.05, 0.029], [0.0, -0.058]]\n'
    )
    seen = []
    assert load_robot(f, on_warning=seen.append).design_warnings
    assert len(seen) == 1 and "similar to the base triangle" in seen[0]


@pytest.mark.slow
def test_shipped_example_has_a_workspace_a_singular_band_and_a_detour(example_plans):
    """At alpha = 0 a band of ICN < CICN crosses the workspace; both planners detour around the stroke notch
    and the whole-path check passes; endpoints on two sides of the band are infeasible, in one line."""
    ax = np.linspace(-0.3, 0.3, 121)
    X, Y = np.meshgrid(ax, ax)
    v = arch.nominal_icn(M, np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)]))
    assert (v > 0).mean() > 0.1 and ((v > 0) & (v < 0.1)).sum() > 100
    straight = np.hypot(0.17, 0.07)
    for name, most in (("graph", 1.5), ("ga", 3.0)):  # the straight line leaves the workspace: both detour
        res, rep = example_plans[name]
        assert res.feasible and rep.feasible and rep.mc.p_f_path < 0.01
        assert straight < rep.samples.length < most * straight, (name, rep.samples.length)
    with pytest.raises(InvalidTask, match="not connected") as exc:
        example_plans["wall"]()
    assert "\n" not in str(exc.value)


@pytest.fixture(scope="module")
def example_plans():
    from rmp.io.assets import estimator_for
    from rmp.paths.check import check_path
    from rmp.planning.ga import GASettings, plan
    from rmp.planning.graph import GraphSettings, plan_graph

    r = load_robot(EXAMPLE)
    m, est = r.manipulator, estimator_for(r)
    start, goal = (-0.23, -0.05, 0.0), (-0.06, -0.12, 0.0)
    out = {}
    gr = plan_graph(m, est, start, goal, reliable_cicn=0.105, settings=GraphSettings(spacing=0.005))
    ga = plan(m, est, start, goal, reliable_cicn=0.105, settings=GASettings(max_generations=3000), seed=1)
    for name, res in (("graph", gr), ("ga", ga)):
        out[name] = (res, check_path(r, res.waypoints, estimator=est, threshold=0.105, samples=4000))
    out["wall"] = lambda: plan_graph(
        m, est, (-0.1, 0.1, 0.0), (0.2, 0.0, 0.0), reliable_cicn=0.105, settings=GraphSettings(spacing=0.005)
    )
    return out
