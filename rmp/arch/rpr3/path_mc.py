"""Monte Carlo over a whole path for the 3RPR: which drawn robots fail at any of K points.

Screening (a point where no drawn robot can fail is skipped) is exact for the drawn samples: a point is
skipped only if every leg stays within its stroke for every sample (|rho_i| moves by at most |dA_i| + |dc_i|,
the triangle inequality) and the nominal ICN exceeds CICN by 1.5 max_j |z_j| times the delta-method spread
plus 0.005 (as the 3RRR's, see `rmp.path`).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from rmp.arch.linalg3 import FM
from rmp.arch.rpr3.first_order import constants as first_order_constants
from rmp.arch.rpr3.first_order import icn_spread
from rmp.arch.rpr3.kernels import icn_one, limits, pose_terms
from rmp.arch.rpr3.model import Planar3RPR, inverse_kinematics

_BLOCK = 1024


@nb.njit(parallel=True, cache=True, fastmath=FM)
def _path_fail(terms, da, dc, lo2, hi2, inv_lc, cicn, fail, counts):  # pragma: no cover - compiled
    """fail[j]: sample j fails (ICN_e <= CICN, 0 included) at some point; counts[b, p]: failures of point p among
    the samples of block b."""
    s = da.shape[2]
    n_blocks = (s + _BLOCK - 1) // _BLOCK
    for b in nb.prange(n_blocks):
        j0 = b * _BLOCK
        n = min(_BLOCK, s - j0)
        hit = np.zeros(_BLOCK, np.bool_)
        for p in range(terms.shape[0]):
            t = terms[p]
            c = 0
            for jj in range(n):
                if icn_one(t, da, dc, j0 + jj, lo2, hi2, inv_lc) <= cicn:
                    c += 1
                    hit[jj] = True
            counts[b, p] = c
        for jj in range(n):
            fail[j0 + jj] = hit[jj]


def screen_points(m: Planar3RPR, poses: np.ndarray, icn: np.ndarray, smp, u, cicn: float) -> np.ndarray:
    """(K,) bool: points at which some drawn robot might fail (module docstring)."""
    rho = inverse_kinematics(m, poses).theta  # (K, 3)
    slack = (np.linalg.norm(smp.da, axis=1) + np.linalg.norm(smp.dc, axis=1)).max(axis=1)  # (3,)
    inside = (rho - slack >= m.stroke[0]) & (rho + slack <= m.stroke[1])
    n = smp.da.shape[2]
    z = np.concatenate([smp.da.reshape(6, n) / max(u.sigma_base_joint, 1e-300),
                        smp.dc.reshape(6, n) / max(u.sigma_platform_joint, 1e-300)], axis=0)
    z_norm = float(np.sqrt((z * z).sum(axis=0).max()))
    spread = icn_spread(m, first_order_constants(m, u, float(cicn), True, 2, 0), poses)
    safe = inside.all(axis=1) & (icn - cicn > 1.5 * z_norm * spread + 0.005)
    return ~safe


def path_failures(m: Planar3RPR, poses: np.ndarray, icn: np.ndarray, smp, u, cicn: float,
                  exhaustive: bool) -> tuple[np.ndarray, np.ndarray, int]:
    """(fail (S,), per_point (K,) failure fraction, number of points evaluated) for poses (K, 3)."""
    n_samples = smp.da.shape[2]
    todo = np.ones(len(poses), bool) if exhaustive else screen_points(m, poses, icn, smp, u, cicn)
    idx = np.nonzero(todo)[0]
    fail = np.zeros(n_samples, np.bool_)
    per_point = np.zeros(len(poses))
    if len(idx):
        counts = np.zeros(((n_samples + _BLOCK - 1) // _BLOCK, len(idx)), np.int64)
        _path_fail(pose_terms(m, poses[idx]), smp.da, smp.dc, *limits(m), float(cicn), fail, counts)
        per_point[idx] = counts.sum(axis=0) / n_samples
    return fail, per_point, len(idx)
