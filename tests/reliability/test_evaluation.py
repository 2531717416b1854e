"""Alpha options of `stratified_poses`: grid alphas only, off-grid alphas only, default unchanged."""

import numpy as np
import pytest

from rmp.arch import arch_of, icn
from rmp.arch.rrr3.model import PAPER
from rmp.arch.rrr3.uncertainty import PAPER_UNCERTAINTY
from rmp.errors import InvalidParameter
from rmp.reliability.constants import PAPER_CICN
from rmp.reliability.evaluation import stratified_poses

MAP_ALPHAS = np.radians([-30.0, -15.0, 0.0, 15.0, 30.0])  # those of assets/paper_map.npz
MARGIN = np.radians(3.75)  # a quarter of the 15 deg spacing
COUNTS = (30, 15, 10)


def _old_stratified_poses(
    m,
    *,
    cicn=PAPER_CICN,
    counts=(300, 150, 100),
    alpha_range=(-np.pi / 6, np.pi / 6),
    seed=1,
    uncertainty=PAPER_UNCERTAINTY,
):
    """The sampler before the alpha options were added (verbatim), the reference for the default path."""
    rng = np.random.default_rng(seed)
    want = list(counts)
    got = [[], [], []]
    while any(sum(len(g) for g in got[s]) < want[s] for s in range(3)):
        p = np.column_stack(
            [rng.uniform(-0.3, 0.3, 20000), rng.uniform(-0.3, 0.3, 20000), rng.uniform(*alpha_range, 20000)]
        )
        v = icn(m, p)
        pws = arch_of(m).p_ws(m, uncertainty, p)
        masks = [(v > cicn) & (v <= cicn + 0.01), (v > cicn) & (pws > 1e-4) & (pws < 0.9999), v > cicn]
        for s in range(3):
            have = sum(len(g) for g in got[s])
            got[s].append(p[masks[s]][: max(want[s] - have, 0)])
    poses = np.concatenate([np.concatenate(g) for g in got])
    strata = np.concatenate([np.full(want[s], s) for s in range(3)])
    return poses, strata


def _rad_to_nearest(alpha: np.ndarray) -> np.ndarray:
    return np.abs(alpha[:, None] - MAP_ALPHAS[None, :]).min(axis=1)


@pytest.mark.parametrize("seed", [1, 4])
def test_off_grid_sampler_keeps_the_margin(seed):
    poses, strata = stratified_poses(PAPER, counts=COUNTS, seed=seed, alphas=MAP_ALPHAS, alpha_margin=MARGIN)
    assert poses.shape == (sum(COUNTS), 3)
    assert np.bincount(strata).tolist() == list(COUNTS)
    assert _rad_to_nearest(poses[:, 2]).min() >= MARGIN
    assert poses[:, 2].min() >= -np.pi / 6 and poses[:, 2].max() <= np.pi / 6
    # every off-grid band is reached: (-26.25, -18.75), (-11.25, -3.75), (3.75, 11.25), (18.75, 26.25) deg
    band = np.floor((np.degrees(poses[:, 2]) + 30.0) / 15.0).astype(int)
    assert sorted(set(band.tolist())) == [0, 1, 2, 3]
    assert np.all(icn(PAPER, poses) > PAPER_CICN)


def test_grid_sampler_returns_only_map_alphas():
    poses, strata = stratified_poses(PAPER, counts=COUNTS, seed=2, alphas=MAP_ALPHAS)
    assert np.bincount(strata).tolist() == list(COUNTS)
    hit = np.isin(poses[:, 2], MAP_ALPHAS)  # exact: drawn from the set, not rounded
    assert hit.all()
    assert len(np.unique(poses[:, 2])) == 5
    v = icn(PAPER, poses)
    band = v[strata == 0]
    assert np.all((band > PAPER_CICN) & (band <= PAPER_CICN + 0.01))


@pytest.mark.parametrize("seed", [1, 5])
def test_default_path_is_unchanged(seed):
    old_p, old_s = _old_stratified_poses(PAPER, counts=COUNTS, seed=seed)
    new_p, new_s = stratified_poses(PAPER, counts=COUNTS, seed=seed)
    explicit_p, _ = stratified_poses(
        PAPER, counts=COUNTS, seed=seed, alpha_range=(-np.pi / 6, np.pi / 6), alphas=None, alpha_margin=None
    )
    assert np.array_equal(old_p, new_p) and np.array_equal(old_s, new_s)
    assert np.array_equal(old_p, explicit_p)
    # uniform alpha: none of them is a map alpha
    assert not np.isin(new_p[:, 2], MAP_ALPHAS).any()


def test_bad_alpha_options_are_refused():
    with pytest.raises(InvalidParameter):
        stratified_poses(PAPER, counts=COUNTS, alpha_margin=MARGIN)  # a margin needs a set
    with pytest.raises(InvalidParameter):
        stratified_poses(PAPER, counts=COUNTS, alphas=MAP_ALPHAS, alpha_margin=-1.0)
    with pytest.raises(InvalidParameter):
        stratified_poses(PAPER, counts=COUNTS, alphas=[])
    with pytest.raises(InvalidParameter):  # 8 deg from every map alpha leaves nothing in [-30, 30] deg
        stratified_poses(PAPER, counts=COUNTS, alphas=MAP_ALPHAS, alpha_margin=np.radians(8.0))
