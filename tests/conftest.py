import contextlib

import numpy as np
import pytest
import viser

from rmp.app.controller import App
from rmp.app.launch import free_port, make_session
from rmp.arch.rrr3.model import PAPER, in_workspace


@contextlib.contextmanager
def open_app(tmp_path, robot: str | None = None):
    """The app on a free local port for `robot` (default: the paper's), exports under tmp_path/out; stopped after."""
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    session = make_session("first-order", str(tmp_path / "out"), robot)
    a = App(server, session)
    try:
        yield a
    finally:
        session.stop()
        a.wait_idle()
        server.stop()


@pytest.fixture()
def running_app(tmp_path):
    """The paper robot's app (no browser)."""
    with open_app(tmp_path) as a:
        yield a


@pytest.fixture()
def app(running_app):
    """The same app, under the shorter name some test files use."""
    return running_app


@pytest.fixture(scope="session")
def workspace_poses() -> np.ndarray:
    """400 seeded poses inside the paper manipulator's workspace, alpha in [-pi/6, pi/6]."""
    rng = np.random.default_rng(123)
    p = np.column_stack(
        [rng.uniform(-0.3, 0.3, 4000), rng.uniform(-0.3, 0.3, 4000), rng.uniform(-np.pi / 6, np.pi / 6, 4000)]
    )
    return p[in_workspace(PAPER, p)][:400]


@pytest.fixture(scope="session")
def env():
    """(the shipped paper map, the first-order estimator for it)."""
    from rmp.io.assets import load_estimator, load_paper_map

    fmap = load_paper_map()
    return fmap, load_estimator("first-order", PAPER, cicn=fmap.cicn)
