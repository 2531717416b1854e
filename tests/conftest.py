import numpy as np
import pytest

from rmp.arch.rrr3.model import PAPER, in_workspace


@pytest.fixture(scope="session")
def workspace_poses() -> np.ndarray:
    """400 seeded poses inside the paper manipulator's workspace, alpha in [-pi/6, pi/6]."""
    rng = np.random.default_rng(123)
    p = np.column_stack([rng.uniform(-0.3, 0.3, 4000), rng.uniform(-0.3, 0.3, 4000),
                         rng.uniform(-np.pi / 6, np.pi / 6, 4000)])
    return p[in_workspace(PAPER, p)][:400]


@pytest.fixture(scope="session")
def env():
    """(the shipped paper map, the first-order estimator for it)."""
    from rmp.assets import load_estimator, load_paper_map

    fmap = load_paper_map()
    return fmap, load_estimator("first-order", PAPER, cicn=fmap.cicn)
