"""Monte Carlo over a whole path for the 3RRR: which drawn robots fail at any of K points.

`path_failures` is what `rmp.path.path_monte_carlo` asks of an architecture. Screening (a point where no
drawn robot can fail is skipped) is exact for the drawn samples: a point is skipped only if every
chain closes for every sample (reach bounds with the joint slack) and the nominal ICN exceeds CICN by
1.5 max_j |z_j| times the delta-method spread plus 0.005 (see `rmp.path`'s docstring).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from rmp.arch.rrr3.first_order import constants as first_order_constants
from rmp.arch.rrr3.first_order import icn_spread
from rmp.arch.rrr3.kernels import _FM, icn_one, icn_one_joints, joint_terms, pose_terms, sample_terms
from rmp.arch.rrr3.model import Manipulator, chain_vectors

_BLOCK = 1024


@nb.njit(parallel=True, cache=True, fastmath=_FM)
def _path_fail(terms, k, inv2l1, l1, modes, h_lc, cicn, fail, counts):  # pragma: no cover - compiled
    """fail[j]: sample j fails (ICN_e <= CICN, 0 included) at some point; counts[b, p]: failures of
    point p among the samples of block b (blocks of _BLOCK samples, one thread each)."""
    s = l1.shape[1]
    n_blocks = (s + _BLOCK - 1) // _BLOCK
    for b in nb.prange(n_blocks):
        j0 = b * _BLOCK
        n = min(_BLOCK, s - j0)
        buf = np.empty(_BLOCK)
        hit = np.zeros(_BLOCK, np.bool_)
        for p in range(terms.shape[0]):
            t = terms[p]
            for jj in range(n):
                buf[jj] = icn_one(t, k, inv2l1, l1, j0 + jj, modes, h_lc)
            c = 0
            for jj in range(n):
                if buf[jj] <= cicn:
                    c += 1
                    hit[jj] = True
            counts[b, p] = c
        for jj in range(n):
            fail[j0 + jj] = hit[jj]


@nb.njit(parallel=True, cache=True)
def _path_fail_joints(terms, k, inv2l1, l1, da, dc, modes, h, inv_lc, cicn, fail, counts):  # pragma: no cover
    """`_path_fail` with joint-position errors."""
    s = l1.shape[1]
    n_blocks = (s + _BLOCK - 1) // _BLOCK
    for b in nb.prange(n_blocks):
        j0 = b * _BLOCK
        n = min(_BLOCK, s - j0)
        hit = np.zeros(_BLOCK, np.bool_)
        for p in range(terms.shape[0]):
            t = terms[p]
            c = 0
            for jj in range(n):
                if icn_one_joints(t, k, inv2l1, l1, da, dc, j0 + jj, modes, h, inv_lc) <= cicn:
                    c += 1
                    hit[jj] = True
            counts[b, p] = c
        for jj in range(n):
            fail[j0 + jj] = hit[jj]


def screen_points(m: Manipulator, poses: np.ndarray, icn: np.ndarray, smp, uncertainty,
                  cicn: float) -> np.ndarray:
    """(K,) bool: points at which some drawn robot might fail (see the module docstring)."""
    l1, l2 = smp.l1, smp.l2
    d = np.linalg.norm(chain_vectors(m, poses), axis=-1)  # (K, 3)
    slack = np.zeros(3)
    if smp.d_a is not None:  # |d_i| moves by at most |error of A_i| + |error of C_i| (triangle inequality)
        slack = (np.linalg.norm(smp.d_a, axis=-1) + np.linalg.norm(smp.d_c, axis=-1)).max(axis=0)
    closes = (d + slack <= (l1 + l2).min(axis=0)) & (d - slack >= np.abs(l1 - l2).max(axis=0))
    u = uncertainty
    cols = [(l1 - np.asarray(m.l1)) / np.where(np.asarray(u.sigma_l1) > 0, u.sigma_l1, 1.0),
            (l2 - np.asarray(m.l2)) / np.where(np.asarray(u.sigma_l2) > 0, u.sigma_l2, 1.0)]
    if smp.d_a is not None:
        cols += [smp.d_a.reshape(len(l1), 6) / max(u.sigma_base_joint, 1e-300),
                 smp.d_c.reshape(len(l1), 6) / max(u.sigma_platform_joint, 1e-300)]
    z = np.concatenate(cols, axis=1)
    z_norm = float(np.sqrt((z * z).sum(axis=1).max()))  # max_j |z_j|
    # the delta-method spread |grad ICN| (sigma-scaled) from the first-order estimator's step sets
    spread = icn_spread(m, first_order_constants(m, u, float(cicn), True, 2, 0), poses)
    safe = closes.all(axis=1) & (icn - cicn > 1.5 * z_norm * spread + 0.005)
    return ~safe


def path_failures(m: Manipulator, poses: np.ndarray, icn: np.ndarray, smp, uncertainty, cicn: float,
                  exhaustive: bool) -> tuple[np.ndarray, np.ndarray, int]:
    """(fail (S,) bool: sample j fails at some point, per_point (K,): failure fraction at each point,
    number of points evaluated) for poses (K, 3) with nominal ICN (K,) and samples `smp`."""
    n_samples = smp.l1.shape[0]
    todo = np.ones(len(poses), bool) if exhaustive else screen_points(m, poses, icn, smp, uncertainty, cicn)
    idx = np.nonzero(todo)[0]
    fail = np.zeros(n_samples, np.bool_)
    per_point = np.zeros(len(poses))
    if len(idx):
        counts = np.zeros(((n_samples + _BLOCK - 1) // _BLOCK, len(idx)), np.int64)
        if smp.d_a is None:
            _path_fail(pose_terms(m, poses[idx]), *sample_terms(smp.l1, smp.l2), np.asarray(m.modes, float),
                       m.h / m.lc, float(cicn), fail, counts)
        else:
            _path_fail_joints(pose_terms(m, poses[idx]), *sample_terms(smp.l1, smp.l2),
                              *joint_terms(smp.d_a, smp.d_c), np.asarray(m.modes, float), float(m.h), 1.0 / m.lc,
                              float(cicn), fail, counts)
        per_point[idx] = counts.sum(axis=0) / n_samples
    return fail, per_point, len(idx)
