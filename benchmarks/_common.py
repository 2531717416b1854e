"""Shared helpers for the benchmarks: seeded workspace poses and a timer."""

from __future__ import annotations

import time
from contextlib import contextmanager

import numpy as np

from rmp.arch.rrr3.model import PAPER, in_workspace


def workspace_poses(n: int, seed: int = 0, alpha: tuple[float, float] = (-np.pi / 6, np.pi / 6)) -> np.ndarray:
    rng = np.random.default_rng(seed)
    p = np.column_stack([rng.uniform(-0.3, 0.3, 20 * n), rng.uniform(-0.3, 0.3, 20 * n), rng.uniform(*alpha, 20 * n)])
    return p[in_workspace(PAPER, p)][:n]


@contextmanager
def timer(out: dict, key: str):
    t = time.perf_counter()
    yield
    out[key] = time.perf_counter() - t
