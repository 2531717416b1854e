"""The Delta (rmp.arch.delta): kinematics, ICN, workspace and hit-or-miss against an independent numpy model written
here from the spec (one pose and chain at a time, the loop equation solved by the half-angle substitution)."""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import pytest

from rmp import arch
from rmp.arch import compiled
from rmp.arch.delta.hit_or_miss import segments_valid
from rmp.arch.delta.model import DEFAULT, Delta, axis_depths, inverse_kinematics, jacobians
from rmp.arch.delta.slices import depth_profile, map_slices
from rmp.arch.delta.uncertainty import ArmUncertainty

M = DEFAULT
EZ = np.array([0.0, 0.0, 1.0])


# -- the independent model -----------------------------------------------------------------------------------
def ref_chain(B, u, P, la, lb):
    """Elbow-out (theta, E) of one chain with actuated joint B, direction u (3,), platform end P; None if it cannot
    close. a cos t + w sin t = K with t = tan(theta / 2): (-a - K) t^2 + 2 w t + (a - K) = 0."""
    q = P - B
    a, w = q @ u, -(q @ EZ)
    K = (q @ q + la * la - lb * lb) / (2 * la)
    if a * a + w * w < K * K:
        return None
    roots = np.roots([-a - K, 2 * w, a - K])
    thetas = [2 * math.atan(float(t.real)) for t in roots if abs(t.imag) < 1e-9]
    th = max(thetas, key=math.cos)  # elbow out: the larger cos theta
    return th, B + la * (math.cos(th) * u - math.sin(th) * EZ), thetas


def ref_icn(m, pose, dB=None, dP=None, la=None, lb=None):
    """1 / cond(A^-1 B) of the robot m at pose (3,), with joint errors dB, dP (3, 3) (world frame) and arm lengths
    la, lb (3,) when given; 0 if a chain cannot close."""
    dB = np.zeros((3, 3)) if dB is None else dB
    dP = np.zeros((3, 3)) if dP is None else dP
    la = m.la if la is None else la
    lb = m.lb if lb is None else lb
    rows, bd = [], []
    for i, phi in enumerate(np.radians(m.chain_angles_deg)):
        u = np.array([math.cos(phi), math.sin(phi), 0.0])
        B = m.base_radius * u + dB[i]
        P = np.asarray(pose) + m.platform_radius * u + dP[i]
        sol = ref_chain(B, u, P, la[i], lb[i])
        if sol is None:
            return 0.0
        th, E, _ = sol
        s = (P - E) / lb[i]
        rows.append(s)
        bd.append(s @ (la[i] * (-math.sin(th) * u - math.cos(th) * EZ)))
    return 1.0 / np.linalg.cond(np.linalg.solve(np.array(rows), np.diag(bd)))


def poses(n, seed, box=((-0.6, 0.6), (-0.6, 0.6), (-1.2, -0.3))):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(*b, n) for b in box])


def inside(n, seed):
    p = poses(20 * n, seed)
    return p[arch.in_workspace(M, p)][:n]


def rot(p, k=1):
    c, s = math.cos(2 * math.pi * k / 3), math.sin(2 * math.pi * k / 3)
    return p @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]).T


# -- kinematics ------------------------------------------------------------------------------------------------
def test_inverse_kinematics_closes_every_chain_in_the_elbow_out_mode():
    p = inside(300, 1)
    ik = inverse_kinematics(M, p)
    assert ik.in_workspace.all()
    np.testing.assert_allclose(
        np.linalg.norm(ik.P - ik.E, axis=-1), np.broadcast_to(M.lb, (300, 3)), rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(
        np.linalg.norm(ik.E - ik.B, axis=-1), np.broadcast_to(M.la, (300, 3)), rtol=0, atol=1e-12
    )
    u = M.frames[:, 0]
    for n in range(0, 300, 10):  # the other elbow reaching P_i lies farther in (smaller E . u)
        for i in range(3):
            th, E, thetas = ref_chain(ik.B[n, i], u[i], ik.P[n, i], M.la[i], M.lb[i])
            assert abs(math.cos(ik.theta[n, i]) - math.cos(th)) < 1e-9 and np.allclose(ik.E[n, i], E, atol=1e-9)
            assert len(thetas) == 2 and all(math.cos(t) <= math.cos(th) + 1e-12 for t in thetas)
    assert np.isnan(inverse_kinematics(M, np.array([[0.0, 0.0, -1.2]])).theta).all()  # below the deepest pose


def test_jacobian_relation_matches_finite_differences_of_the_inverse_kinematics():
    """A p_dot = B theta_dot: dtheta_i / dp_k = A_ik / B_i, checked by central differences of the IK."""
    p = inside(200, 2)
    p = p[arch.icn(M, p) > 0.05][:60]
    a_mat, b_diag = jacobians(M, p)
    h = 1e-6
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        fd = (inverse_kinematics(M, p + e).theta - inverse_kinematics(M, p - e).theta) / (2 * h)
        np.testing.assert_allclose(b_diag * fd, a_mat[:, :, k], rtol=0, atol=2e-7)
    np.testing.assert_allclose(np.linalg.norm(a_mat, axis=-1), 1.0, atol=1e-12)  # s_i are unit vectors


def test_icn_matches_the_independent_model_and_the_compiled_kernel():
    p = inside(200, 3)
    ref = np.array([ref_icn(M, x) for x in p])
    np.testing.assert_allclose(arch.icn(M, p), ref, rtol=0, atol=1e-10)
    np.testing.assert_allclose(arch.nominal_icn(M, p), ref, rtol=0, atol=1e-10)
    many = poses(20000, 4, box=((-1.0, 1.0), (-1.0, 1.0), (-1.3, 0.3)))
    v, w = arch.icn(M, many), arch.nominal_icn(M, many)
    np.testing.assert_allclose(w, v, rtol=0, atol=1e-12)
    assert (v > 0).sum() > 3000 and (v == 0).sum() > 3000 and ((v == 0) == ~arch.in_workspace(M, many)).all()
    assert 0.5 < v.max() < 0.6  # dimensionless, in [0, 1]


def test_an_unequal_robot_matches_the_independent_model_too():
    m = Delta(0.18, 0.06, (0.33, 0.36, 0.35), (0.78, 0.82, 0.8), (5.0, 118.0, 243.0))
    p = poses(3000, 5)
    p = p[arch.in_workspace(m, p)][:100]
    ref = np.array([ref_icn(m, x) for x in p])
    np.testing.assert_allclose(arch.nominal_icn(m, p), ref, rtol=0, atol=1e-10)
    assert arch.symmetry(m) == 1


def test_workspace_on_the_axis_in_closed_form():
    """On x = y = 0 every chain sees rho^2 = (R - r)^2 + z^2 and b = 0: it closes iff
    L_B - L_A <= rho <= L_A + L_B, so the axis below the base is reachable from
    -sqrt((L_B - L_A)^2 - (R - r)^2) down to -sqrt((L_A + L_B)^2 - (R - r)^2), there with both arms in line."""
    d = M.base_radius - M.platform_radius
    deep = math.sqrt((0.35 + 0.8) ** 2 - d * d)
    top = math.sqrt((0.8 - 0.35) ** 2 - d * d)
    z = np.array([-deep * (1 - 1e-9), -deep * (1 + 1e-9), -top * (1 + 1e-9), -top * (1 - 1e-9)])
    assert arch.in_workspace(M, np.column_stack([0 * z, 0 * z, z])).tolist() == [True, False, True, False]
    ik = inverse_kinematics(M, np.array([[0.0, 0.0, -deep * (1 - 1e-12)]]))
    line = ik.B[0] + 0.35 / 1.15 * (ik.P[0] - ik.B[0])  # the elbow on the straight line B_i -> P_i
    np.testing.assert_allclose(ik.E[0], line, atol=1e-5)
    np.testing.assert_allclose(ik.theta[0], math.atan2(deep, -d), atol=1e-5)
    lo, hi = axis_depths(M)
    assert abs(lo - top) < 1e-3 and abs(hi - deep) < 1e-3
    r = arch.reach_radius(M)
    far = poses(200000, 6, box=((-1.3, 1.3), (-1.3, 1.3), (-1.3, 1.3)))
    assert deep < r < deep + 0.02 and np.linalg.norm(far[arch.in_workspace(M, far)], axis=1).max() < r


def test_icn_goes_to_zero_where_one_chain_reaches_the_boundary():
    """B_ii = s_i . dE_i/dtheta_i vanishes as chain i straightens: towards the outer edge along x at z = -0.8 m
    (chains 2 and 3 straighten) the ICN goes to 0. Where all three B_ii vanish together (the deepest pose on the
    axis) it does not: B^-1 A -> A / b and the ICN tends to 1 / cond(A) (the spec's ICN has no homogenization)."""
    lo, hi = 0.0, 1.2
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if arch.in_workspace(M, np.array([[mid, 0.0, -0.8]]))[0] else (lo, mid)
    x = lo * (1 - np.array([1e-2, 1e-4, 1e-6, 1e-8]))
    edge = np.column_stack([x, 0 * x, np.full(4, -0.8)])
    v = arch.icn(M, edge)
    assert (np.diff(v) < 0).all() and v[-1] < 1e-3 and v[0] > 0.01
    _, b = jacobians(M, edge[-1:])
    assert np.abs(b).min() < 1e-4 and np.abs(b).max() > 0.05  # (chains 2 and 3 straighten, chain 1 does not)
    d = M.base_radius - M.platform_radius
    deep = math.sqrt(1.15**2 - d * d) * (1 - 1e-10)
    a_mat, b = jacobians(M, np.array([[0.0, 0.0, -deep]]))
    assert np.abs(b).max() < 1e-3
    np.testing.assert_allclose(arch.icn(M, np.array([[0.0, 0.0, -deep]])), 1 / np.linalg.cond(a_mat[0]), atol=1e-6)


# -- symmetry --------------------------------------------------------------------------------------------------
def test_a_120_degree_turn_about_z_keeps_the_icn():
    p = poses(3000, 7, box=((-1.0, 1.0), (-1.0, 1.0), (-1.2, -0.2)))
    for k in (1, 2):
        np.testing.assert_allclose(arch.icn(M, rot(p, k)), arch.icn(M, p), rtol=0, atol=1e-12)
        np.testing.assert_allclose(arch.nominal_icn(M, rot(p, k)), arch.nominal_icn(M, p), rtol=0, atol=1e-12)
    assert not np.allclose(arch.icn(M, rot(p, 0.5)), arch.icn(M, p), atol=1e-3)  # 60 deg is no symmetry
    assert arch.symmetry(M) == 3
    assert arch.symmetry(Delta(chain_angles_deg=(90.0, 210.0, 330.0))) == 3
    assert arch.symmetry(Delta(chain_angles_deg=(0.0, 240.0, 120.0))) == 3
    assert arch.symmetry(Delta(upper_arm=(0.35, 0.35, 0.36))) == 1
    assert arch.symmetry(Delta(chain_angles_deg=(0.0, 90.0, 240.0))) == 1
    assert arch.symmetry(M, ArmUncertainty(sigma_forearm=(0.0002, 0.0003, 0.0002))) == 1
    assert arch.symmetry(M, ArmUncertainty(sigma_base_joint=0.001, sigma_platform_joint=0.002)) == 3


# -- hit-or-miss -----------------------------------------------------------------------------------------------
def _dense_inside(m, a, b, n=4001):
    t = np.linspace(0, 1, n)[:, None]
    return bool(arch.in_workspace(m, a + t * (b - a)).all())


@pytest.mark.slow
def test_hit_or_miss_never_accepts_a_segment_that_leaves_the_workspace():
    """Random segments between workspace poses (many cross the void under the base or the outer edge): every
    accepted one stays inside at 4001 points, and the test agrees with that sampling almost always (exact)."""
    box = ((-0.9, 0.9), (-0.9, 0.9), (-1.15, 0.0))
    p = poses(40000, 8, box=box)
    p = p[arch.in_workspace(M, p)]
    a, b = p[:1500], p[1500:3000]
    ok = segments_valid(M, a, b)
    dense = np.array([_dense_inside(M, x, y) for x, y in zip(a, b)])
    assert not (ok & ~dense).any()
    assert ok.sum() > 200 and (~ok).sum() > 200
    assert (ok == dense).mean() > 0.998
    out = poses(3000, 9, box=box)
    out = out[~arch.in_workspace(M, out)][:300]
    assert not segments_valid(M, out, p[:300]).any() and not segments_valid(M, p[:300], out).any()


def _slack(m, p):
    from rmp.arch.delta.uncertainty import Samples, reach_slack

    return reach_slack(m, np.atleast_2d(p), Samples(m.la[None], m.lb[None]))[:, 0]


def test_hit_or_miss_is_exact_for_segments_grazing_the_boundary():
    """Tangent segments (2 mm long) through boundary points, moved by +-1 um along the normal: moved inwards they are
    accepted wherever they stay inside by more than 1 nm, moved outwards rejected, as dense sampling says."""
    rng = np.random.default_rng(10)
    found = 0
    for _ in range(200):
        c = inside(1, int(rng.integers(1 << 30)))[0]
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        lo, hi = 0.0, 3.0  # bisect the boundary along the ray c + s d
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if arch.in_workspace(M, (c + mid * d)[None])[0] else (lo, mid)
        q = c + lo * d
        g = np.array([(_slack(M, q + 1e-7 * e) - _slack(M, q - 1e-7 * e))[0] / 2e-7 for e in np.eye(3)])
        if np.linalg.norm(g) < 0.5:
            continue
        n = g / np.linalg.norm(g)  # inward normal (the slack grows inwards)
        t = np.cross(n, rng.normal(size=3))
        t *= 0.001 / np.linalg.norm(t)
        for off, want in ((1e-6, None), (-1e-6, False)):
            a, b = q + off * n - t, q + off * n + t
            dense = _dense_inside(M, a, b, 20001)
            got = bool(segments_valid(M, a[None], b[None])[0])
            assert not (got and not dense)
            if want is False:
                assert not got
            elif dense and _slack(M, np.linspace(a, b, 2001)).min() > 1e-9:
                assert got  # inside by more than 1 nm everywhere: accepted (exact up to tol ~ 1e-12 m)
                found += 1
    assert found > 50


@nb.njit(cache=False)
def _through_interface(kin, a, b):  # pragma: no cover - compiled
    out = np.empty(a.shape[0], np.bool_)
    icn = np.empty(a.shape[0])
    t = compiled.new_scratch(kin)
    for k in range(a.shape[0]):
        out[k] = compiled.segment_inside(kin, a[k], b[k])
        compiled.pose_terms(kin, a[k, 0], a[k, 1], a[k, 2], t)
        icn[k] = compiled.nominal_icn(kin, t)
    return out, icn


def test_the_compiled_interface_gives_the_same_segments_and_icn():
    p = inside(400, 11)
    kin = arch.kernel_constants(M)
    ok, v = _through_interface(kin, p[:200], p[200:])
    assert (ok == segments_valid(M, p[:200], p[200:])).all() and 20 < ok.sum() < 200
    np.testing.assert_allclose(v, arch.icn(M, p[:200]), rtol=0, atol=1e-12)


def test_the_default_slices_span_the_well_conditioned_depths_below_the_base():
    """Seven z slices evenly from the shallowest to the deepest depth whose best ICN is at least half the best
    below the base; for the example they reach far above the axis's own top (the off-axis volume)."""
    z, best = depth_profile(M)
    s = map_slices(M)
    assert len(s) == 7 and all(a > b for a, b in zip(s, s[1:])) and max(s) < 0
    np.testing.assert_allclose(np.diff(s), np.diff(s)[0], atol=1.5e-3)
    keep = z[best >= 0.5 * best.max()]
    assert abs(s[0] - keep.max()) <= 5e-4 and abs(s[-1] - keep.min()) <= 5e-4
    lo, _ = axis_depths(M)
    assert s[0] > -lo + 0.1  # the first slice is well above the axis's reach: off the axis the platform rises higher
    # every slice holds poses above the example's CICN 0.2; a slice just outside the range does not reach half
    step = z[0] - z[1]
    for zk in (keep.max() + step, keep.min() - step):
        if zk < 0:
            assert best[np.argmin(np.abs(z - zk))] < 0.5 * best.max()
