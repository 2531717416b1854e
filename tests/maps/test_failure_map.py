import json

import numpy as np
import pytest
import torch

from rmp.arch.rrr3.model import PAPER, Manipulator, icn
from rmp.errors import AssetError
from rmp.io.assets import load_estimator, load_paper_map
from rmp.io.robot import PAPER_ROBOT
from rmp.maps.failure_map import MapSpec, build_map, load_map
from rmp.maps.lattice import rotate_ij
from rmp.maps.reliable_cicn import trade_off_of
from rmp.maps.symmetry import rotate
from rmp.reliability.ann import load_ann, train_ann
from rmp.reliability.estimator import p_bar_f
from rmp.reliability.first_order import FirstOrderEstimator
from rmp.reliability.monte_carlo import monte_carlo

SMALL = MapSpec(alphas=(0.0, np.pi / 6), resolution=0.02, n_samples=2000, seed=3, chunk=64)


@pytest.fixture(scope="module")
def small_map():
    return build_map(PAPER, SMALL)


def test_map_is_exactly_three_fold_symmetric(small_map):
    index = {tuple(p): k for k, p in enumerate(small_map.ij.tolist())}
    rot = [index[tuple(p)] for p in rotate_ij(small_map.ij, 1).tolist()]
    for name in ("icn", "p_f_count", "p_f_gaussian", "icn_std", "in_workspace"):
        a = getattr(small_map, name)
        if name == "icn":
            np.testing.assert_allclose(a[:, rot], a, atol=1e-12)
        else:
            np.testing.assert_array_equal(a[:, rot], a)


def test_map_cells_equal_direct_monte_carlo(small_map):
    k = 1
    cells = np.flatnonzero(small_map.in_workspace[k])[::7]
    poses = np.column_stack([small_map.xy[cells], np.full(len(cells), small_map.alphas[k])])
    est = monte_carlo(PAPER_ROBOT, poses, samples=SMALL.n_samples, seed=SMALL.seed)
    # values copied to rotated nodes equal the Monte Carlo of the representative node; with other samples
    # the direct estimate agrees statistically
    err = np.abs(est.p_f_count - small_map.p_f_count[k, cells])
    assert (err <= 5 * np.sqrt(est.p_f_count * (1 - est.p_f_count) / SMALL.n_samples) * np.sqrt(2) + 1e-12).all()


@pytest.mark.slow
def test_dask_local_cluster_equals_in_process(small_map):
    from dask.distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        dmap = build_map(PAPER, SMALL, client=client)
    for name in ("p_f_count", "p_f_gaussian", "icn_mean", "icn_std", "p_ws"):
        np.testing.assert_array_equal(getattr(dmap, name), getattr(small_map, name))


def test_same_seed_same_map_and_resume(tmp_path, small_map):
    partial = tmp_path / "m.partial.npz"
    calls = []

    class Stop(Exception):
        pass

    def progress(done, total):
        calls.append(done)
        if len(calls) == 3:
            raise Stop

    with pytest.raises(Stop):
        build_map(PAPER, SMALL, partial_path=partial, progress=progress)
    assert partial.is_file()
    seen = []
    resumed = build_map(PAPER, SMALL, partial_path=partial, progress=lambda d, t: seen.append(d))
    assert seen[0] > 64  # started from the saved chunks, not from zero
    assert not partial.exists()
    np.testing.assert_array_equal(resumed.p_f_count, small_map.p_f_count)


def test_save_load_round_trip_and_mismatch(tmp_path, small_map):
    p = small_map.save(tmp_path / "m.npz")
    with pytest.raises(AssetError, match="exists"):
        small_map.save(p)
    back = load_map(p, PAPER)
    np.testing.assert_array_equal(back.p_f_count, small_map.p_f_count)
    assert back.meta["n_samples"] == 2000 and back.meta["resolution"] == 0.02
    with np.load(p) as z:  # plain numpy opens it
        assert json.loads(str(z["meta"]))["lattice"] == "hex"
    with pytest.raises(AssetError, match="manipulator"):
        load_map(p, Manipulator(h=0.06))
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(AssetError, match="readable"):
        load_map(bad)


def test_reliable_cicn_lies_between_cicn_and_max_icn(small_map):
    for a in small_map.alphas:
        t = trade_off_of(small_map, a)
        assert small_map.cicn <= t.reliable_cicn <= small_map.icn.max()
        assert np.all(np.diff(t.usable_fraction) <= 0)


def test_shipped_reliable_cicn_at_paper_alpha():
    """The paper reports 0.1050 for its tasks' alpha = pi/6; computed here from the shipped map."""
    t = trade_off_of(load_paper_map(), np.pi / 6)
    assert abs(t.reliable_cicn - 0.105) < 0.003


@pytest.mark.slow
def test_small_build_train_predict_end_to_end(tmp_path, small_map):
    est, report = train_ann(small_map, seed=0, max_epochs=300, patience=100)
    assert report.test["n"] > 0 and np.isfinite(report.test["mse"])
    p = est.save(tmp_path / "ann.pt", {"test": report.test})
    back = load_ann(p, PAPER)
    poses = np.array([[0.0, 0.05, 0.3], [0.1, -0.05, 0.0]])
    np.testing.assert_array_equal(back.p_f(poses), est.p_f(poses))
    # the symmetry fold at the input makes rotated poses agree exactly
    np.testing.assert_allclose(est.p_f(rotate(poses, 1)), est.p_f(poses), atol=1e-6)
    with pytest.raises(AssetError):
        load_ann(p, Manipulator(a=0.25))
    corrupt = tmp_path / "c.pt"
    corrupt.write_bytes(b"garbage")
    with pytest.raises(AssetError, match="readable"):
        load_ann(corrupt)
    # weights_only loading refuses arbitrary pickled objects
    evil = tmp_path / "evil.pt"
    torch.save({"state_dict": {}, "meta": "{}", "obj": object()}, evil)
    with pytest.raises(AssetError):
        load_ann(evil)


@pytest.mark.slow
def test_first_order_tracks_monte_carlo_in_the_cicn_band():
    from rmp.reliability.evaluation import compare, stratified_poses

    poses, strata = stratified_poses(PAPER, counts=(40, 20, 10), seed=5)
    table = compare(
        {"first-order": FirstOrderEstimator(PAPER)},
        PAPER,
        poses,
        strata,
        uncertainty=PAPER_ROBOT.uncertainty,
        cicn=PAPER_ROBOT.cicn,
        n_samples=20_000,
    )
    assert table["first-order"]["mae"] < 0.01
    assert table["first-order"]["max_abs"] < 0.15


def test_p_bar_f_eq6_and_eq7():
    est = load_estimator("first-order")
    poses = np.array([[0.0, 0.0, 0.0], [0.02, 0.1, np.pi / 6]])
    v = icn(PAPER, poses)
    out6 = p_bar_f(est, poses, v, 0.1)
    out7 = p_bar_f(est, poses, v, float(v[1]) + 1e-6)  # a threshold above the second pose's ICN
    assert out6[0] < 1e-6 and out7[1] == 1.0


def test_shipped_ann_loads_and_covers_paper_alphas():
    ann = load_estimator("ann")
    assert ann.alpha_range == pytest.approx((-np.pi / 6, np.pi / 6))
    from rmp.errors import InvalidParameter
    from rmp.reliability.estimator import check_alpha

    with pytest.raises(InvalidParameter, match="outside"):
        check_alpha(ann, np.array([[0.0, 0.0, 1.0]]))


def test_fused_ann_forward_matches_torch():
    from rmp.reliability.mlp_kernel import TANH_MAX_ABS_ERROR, FusedMLP, tanh_approx

    x = np.linspace(-15, 15, 200_001).astype(np.float32)
    err = np.abs(tanh_approx(x).astype(float) - np.tanh(x.astype(float)))
    assert err.max() <= TANH_MAX_ABS_ERROR
    ann = load_estimator("ann")
    f = np.random.default_rng(4).normal(0, 2, (1031, 4)).astype(np.float32)  # not a multiple of the block
    fast, ref = ann.predict_features(f), ann.predict_features_torch(f)
    assert np.abs(fast - ref).max() < 1e-5
    assert np.ptp(ref) > 0.1  # the comparison covers a range of outputs
    with pytest.raises(ValueError, match="single output"):
        FusedMLP([(np.ones((3, 4)), np.ones(3)), (np.ones((2, 3)), np.ones(2))])
