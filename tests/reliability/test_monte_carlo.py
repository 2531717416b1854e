import numpy as np
import pytest

from rmp.arch.rrr3.model import PAPER, icn
from rmp.arch.rrr3.uncertainty import LinkUncertainty, sample_links
from rmp.errors import InvalidParameter
from rmp.io.robot import PAPER_ROBOT
from rmp.maps.symmetry import rotate, sector_turns, to_fundamental
from rmp.reliability.monte_carlo import icn_samples, monte_carlo


def _pose_with_icn_near(target: float, alpha: float = np.pi / 6) -> np.ndarray:
    """A pose whose nominal ICN is just above `target` on a continuous ICN contour (not the workspace edge).

    Scans a ray from the centre for the first sign change of ICN - target with ICN > 0 on both
    sides, then bisects.
    """
    direction = np.array([np.cos(np.pi / 3), np.sin(np.pi / 3)])
    f = lambda r: icn(PAPER, np.column_stack([np.outer(np.atleast_1d(r), direction), np.full(np.size(r), alpha)]))  # noqa: E731
    r = np.linspace(0.0, 0.3, 601)
    v = f(r)
    k = np.flatnonzero((v[:-1] > target) & (v[1:] <= target) & (v[1:] > 0))[0]
    lo, hi = r[k], r[k + 1]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid)[0] > target else (lo, mid)
    return np.array([*(lo * direction), alpha])


def test_icn_and_pf_invariant_under_120_degree_rotation(workspace_poses):
    X = workspace_poses[:50]
    for k in (1, 2):
        np.testing.assert_allclose(icn(PAPER, rotate(X, k)), icn(PAPER, X), atol=1e-12)
    np.testing.assert_allclose(icn(PAPER, to_fundamental(PAPER, X)), icn(PAPER, X), atol=1e-12)
    assert (sector_turns(to_fundamental(PAPER, X)) == 0).all()
    edge = _pose_with_icn_near(0.101)
    a = monte_carlo(PAPER_ROBOT, edge, samples=40_000, seed=1)
    for k in (1, 2):
        b = monte_carlo(PAPER_ROBOT, rotate(edge, k), samples=40_000, seed=1)
        se = np.hypot(a.se_count, b.se_count)
        assert abs(a.p_f_count - b.p_f_count)[0] < 4 * se[0]


def test_rotation_with_relabelled_samples_is_exact():
    """Rotating the pose and permuting the per-chain samples the same way gives identical ICN_e."""
    edge = _pose_with_icn_near(0.101)
    l1, l2 = sample_links(PAPER, LinkUncertainty(), 2000, seed=3)
    from rmp.arch.rrr3.kernels import icn_samples_numba

    base = icn_samples_numba(PAPER, edge[None], l1, l2)
    # chain i at R X plays the role of chain i+1 at X (gamma_i - 120 deg = gamma_{i+1})
    perm = [1, 2, 0]
    rot = icn_samples_numba(PAPER, rotate(edge, 1), l1[:, perm], l2[:, perm])
    np.testing.assert_allclose(rot, base, atol=1e-12)


def test_deep_inside_has_zero_failure_probability():
    est = monte_carlo(PAPER_ROBOT, [0.0, 0.0, 0.0], samples=40_000)
    assert est.icn[0] > 0.7
    assert est.p_f[0] == 0.0 and est.p_f_gaussian[0] < 1e-12


def test_pose_just_above_cicn_has_intermediate_pf():
    est = monte_carlo(PAPER_ROBOT, _pose_with_icn_near(0.1005), samples=40_000)
    assert 0.05 < est.p_f[0] < 0.95
    assert est.p_ws[0] == 0.0  # the failure here is an ICN failure, not a workspace one


def test_count_and_gaussian_agree_where_the_gaussian_fits():
    poses = np.array([_pose_with_icn_near(t) for t in (0.1003, 0.101, 0.102, 0.104)])
    est = monte_carlo(PAPER_ROBOT, poses, samples=40_000, seed=2)
    # the ICN samples are close to normal here, so both estimates agree to within MC error + a fit allowance
    np.testing.assert_allclose(est.p_f_gaussian, est.p_f_count, atol=4 * est.se_count.max() + 0.01)
    assert (est.p_f_count > 0.001).all()


def test_gaussian_fit_matches_sample_moments():
    X = _pose_with_icn_near(0.11)
    est = monte_carlo(PAPER_ROBOT, X, samples=20_000, seed=4)
    s = icn_samples(PAPER_ROBOT, X[None], samples=20_000, seed=4)[0]
    s = s[s > 0]
    assert est.icn_mean[0] == pytest.approx(s.mean(), abs=1e-12)
    assert est.icn_std[0] == pytest.approx(s.std(ddof=1), rel=1e-9)


def test_standard_error_shrinks_as_one_over_sqrt_n():
    X = _pose_with_icn_near(0.1005)
    ests = {
        n: [monte_carlo(PAPER_ROBOT, X, samples=n, seed=s).p_f_count[0] for s in range(12)] for n in (2_000, 32_000)
    }
    spread = {n: np.std(v, ddof=1) for n, v in ests.items()}
    ratio = spread[2_000] / spread[32_000]  # expect sqrt(16) = 4
    assert 2.4 < ratio < 6.5
    se = monte_carlo(PAPER_ROBOT, X, samples=32_000, seed=0).se_count[0]
    assert 0.5 * spread[32_000] < se < 2.0 * spread[32_000]


def test_same_seed_same_answer_and_batch_independence(workspace_poses):
    X = workspace_poses[:30]
    a = monte_carlo(PAPER_ROBOT, X, samples=5000, seed=9)
    b = monte_carlo(PAPER_ROBOT, X, samples=5000, seed=9)
    c = monte_carlo(PAPER_ROBOT, X[7:8], samples=5000, seed=9)
    np.testing.assert_array_equal(a.p_f_count, b.p_f_count)
    np.testing.assert_array_equal(a.icn_std, b.icn_std)
    assert c.p_f_count[0] == a.p_f_count[7] and c.icn_mean[0] == a.icn_mean[7]
    d = monte_carlo(PAPER_ROBOT, X, samples=5000, seed=10)
    assert not np.array_equal(a.icn_mean, d.icn_mean)


def test_torch_backend_equals_numba_backend(workspace_poses):
    X = np.vstack([workspace_poses[:20], _pose_with_icn_near(0.1005)])
    a = monte_carlo(PAPER_ROBOT, X, samples=3000, seed=1, backend="numba")
    b = monte_carlo(PAPER_ROBOT, X, samples=3000, seed=1, backend="torch")
    np.testing.assert_array_equal(a.p_f_count, b.p_f_count)
    np.testing.assert_allclose(a.icn_std, b.icn_std, rtol=1e-6)


def test_nominal_below_cicn_gives_pf_one_by_eq6():
    X = _pose_with_icn_near(0.08)
    est = monte_carlo(PAPER_ROBOT, X, samples=2000)
    assert est.icn[0] <= 0.1 and est.p_f[0] == 1.0


def test_outside_workspace_counts_as_workspace_failure():
    est = monte_carlo(PAPER_ROBOT, [0.4, 0.0, 0.0], samples=1000)
    assert not est.in_workspace[0] and est.p_ws[0] == 1.0 and est.p_f[0] == 1.0


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"n_samples": 1}, "samples"),
        ({"cicn": 0.0}, "CICN"),
        ({"cicn": 1.0}, "CICN"),
        ({"method": "x"}, "method"),
    ],
)
def test_bad_settings_are_named_errors(kwargs, match):
    with pytest.raises(InvalidParameter, match=match):
        monte_carlo(PAPER_ROBOT, [0, 0, 0], **kwargs)


@pytest.mark.parametrize("sigma", [-0.001, float("nan")])
def test_bad_sigma_is_a_named_error(sigma):
    with pytest.raises(InvalidParameter, match="sigma"):
        LinkUncertainty(sigma_l1=sigma)
    with pytest.raises(InvalidParameter, match="sigma_base_joint"):
        LinkUncertainty(sigma_base_joint=sigma)


def test_zero_sigma_is_allowed_but_not_all_zero():
    assert LinkUncertainty(sigma_l1=0.0).sigma_l1 == (0.0, 0.0, 0.0)
    with pytest.raises(InvalidParameter, match="nothing is uncertain"):
        LinkUncertainty(sigma_l1=0.0, sigma_l2=0.0)
