import math

import numpy as np
import pytest

from rmp.arch.rrr3.kernels import icn_samples_numba, icn_samples_torch
from rmp.arch.rrr3.model import PAPER, Manipulator, chain_vectors, icn, in_workspace, inverse_kinematics, jacobians
from rmp.errors import InvalidParameter, InvalidPose


def test_jacobian_matches_finite_differences(workspace_poses):
    """A Xdot = B Thetadot (eqs. 23-24) against central differences of the IK."""
    rng = np.random.default_rng(0)
    X = workspace_poses[:100]
    Xdot = rng.normal(size=X.shape) * np.array([1.0, 1.0, 5.0])
    eps = 1e-7
    th_p = inverse_kinematics(PAPER, X + eps * Xdot).theta
    th_m = inverse_kinematics(PAPER, X - eps * Xdot).theta
    ok = np.isfinite(th_p).all(1) & np.isfinite(th_m).all(1)
    theta_dot = np.angle(np.exp(1j * (th_p - th_m))) / (2 * eps)
    A, B = jacobians(PAPER, X)
    lhs = np.einsum("nij,nj->ni", A, Xdot)
    rhs = B * theta_dot
    assert ok.sum() > 90
    np.testing.assert_allclose(lhs[ok], rhs[ok], atol=1e-6 * np.abs(rhs[ok]).max())


def test_ik_satisfies_eq18_and_loop_closure(workspace_poses):
    m = PAPER
    ik = inverse_kinematics(m, workspace_poses)
    assert ik.in_workspace.all()
    np.testing.assert_allclose(np.linalg.norm(ik.C - ik.B, axis=-1), np.broadcast_to(m.l2, ik.theta.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(ik.B - ik.A, axis=-1), np.broadcast_to(m.l1, ik.theta.shape), atol=1e-12)
    # eq. (18) with the paper's "-" sign gives the same angle where its division is well defined
    d = chain_vectors(m, workspace_poses)
    l1, l2 = np.asarray(m.l1), np.asarray(m.l2)
    e1 = (d**2).sum(-1) + l1**2 - l2**2
    e2, e3 = -2 * l1 * d[..., 0], -2 * l1 * d[..., 1]
    theta18 = 2 * np.arctan((-e3 - np.sqrt(e2**2 + e3**2 - e1**2)) / (e1 - e2))
    np.testing.assert_allclose(np.angle(np.exp(1j * (theta18 - ik.theta))), 0, atol=1e-9)
    # working mode "-": sin(beta - theta) > 0
    assert (np.sin(ik.beta - ik.theta) > 0).all()


def test_ik_has_no_blowup_where_e1_equals_e2():
    """Eq. (18) divides by e_i1 - e_i2; pick a pose where that vanishes for chain 0."""
    m = PAPER
    # e1 = e2 <=> |d|^2 + l1^2 - l2^2 = -2 l1 dx; solve along dy for dx fixed
    dx = -0.05
    dy = math.sqrt(-2 * m.l1[0] * dx - dx**2 - m.l1[0] ** 2 + m.l2[0] ** 2)
    A0 = m.base[0]
    C0 = A0 + np.array([dx, dy])
    pose = np.array([[*(C0 - m.h * np.array([math.cos(m.gamma[0]), math.sin(m.gamma[0])])), 0.0]])
    ik = inverse_kinematics(m, pose)
    assert np.isfinite(ik.theta[0, 0])
    np.testing.assert_allclose(np.linalg.norm(ik.C[0, 0] - ik.B[0, 0]), m.l2[0], atol=1e-12)


@pytest.mark.parametrize("chain", [0, 1, 2])
@pytest.mark.parametrize("radius", ["outer", "inner"])
def test_workspace_boundary_is_the_closed_form_annulus(chain, radius):
    """Chain i reaches iff |C_i - A_i| in [|l1 - l2|, l1 + l2]; probe both sides of the boundary."""
    m = Manipulator(l1=(0.191, 0.18, 0.2), l2=(0.232, 0.24, 0.22))
    r = (m.l1[chain] + m.l2[chain]) if radius == "outer" else abs(m.l1[chain] - m.l2[chain])
    for phi in np.linspace(0, 2 * np.pi, 7, endpoint=False):
        for delta, expect in ((-1e-9, radius == "outer"), (1e-9, radius == "inner")):
            C = m.base[chain] + (r + delta) * np.array([math.cos(phi), math.sin(phi)])
            alpha = 0.1
            g = m.gamma[chain] + alpha
            pose = np.array([[C[0] - m.h * math.cos(g), C[1] - m.h * math.sin(g), alpha]])
            reach = inverse_kinematics(m, pose).reachable[0, chain]
            assert reach == expect, (phi, delta)


def test_icn_in_unit_interval_and_zero_outside(workspace_poses):
    v = icn(PAPER, workspace_poses)
    assert ((v > 0) & (v <= 1)).all()
    far = np.array([[0.4, 0.0, 0.0], [0.0, -0.35, 0.2]])
    assert not in_workspace(PAPER, far).any()
    np.testing.assert_array_equal(icn(PAPER, far), 0.0)


def test_isotropic_pose_at_centre():
    """At O with alpha = -pi/6 the symmetric 3RRR is (nearly) isotropic: ICN close to 1."""
    assert icn(PAPER, [0.0, 0.0, -math.pi / 6])[0] > 0.999


def test_fast_kernels_match_svd_reference(workspace_poses):
    rng = np.random.default_rng(5)
    l1 = 0.191 + 0.003 * rng.standard_normal((50, 3))
    l2 = 0.232 + 0.003 * rng.standard_normal((50, 3))
    X = workspace_poses[:60]
    ref = np.stack([icn(PAPER.with_links(tuple(a), tuple(b)), X) for a, b in zip(l1, l2)], axis=1)
    np.testing.assert_allclose(icn_samples_numba(PAPER, X, l1, l2), ref, atol=1e-10)
    np.testing.assert_allclose(icn_samples_torch(PAPER, X, l1, l2).numpy(), ref, atol=1e-10)


def test_per_chain_modes_change_the_solution(workspace_poses):
    m = Manipulator(modes=(1, -1, -1))
    ik = inverse_kinematics(m, workspace_poses[:20])
    assert (np.sin(ik.beta[:, 0] - ik.theta[:, 0]) < 0).all()
    assert (np.sin(ik.beta[:, 1] - ik.theta[:, 1]) > 0).all()
    rng = np.random.default_rng(2)
    l1 = 0.191 + 0.001 * rng.standard_normal((5, 3))
    l2 = 0.232 + 0.001 * rng.standard_normal((5, 3))
    ref = np.stack([icn(m.with_links(tuple(a), tuple(b)), workspace_poses[:20]) for a, b in zip(l1, l2)], 1)
    np.testing.assert_allclose(icn_samples_numba(m, workspace_poses[:20], l1, l2), ref, atol=1e-10)


@pytest.mark.parametrize("bad", [[np.nan, 0, 0], [0, np.inf, 0], [0, 0]])
def test_bad_pose_is_a_named_error(bad):
    with pytest.raises(InvalidPose):
        icn(PAPER, bad)


def test_bad_geometry_is_a_named_error():
    with pytest.raises(InvalidParameter, match="lengths"):
        Manipulator(h=-1.0)
    with pytest.raises(InvalidParameter, match="modes"):
        Manipulator(modes=(0, 1, 1))
