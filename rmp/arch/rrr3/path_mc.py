"""Monte Carlo over a whole path for the 3RRR: which drawn robots fail at any of K points.

`path_failures` is what `rmp.paths.check.path_monte_carlo` asks of an architecture. Screening (a point where no
drawn robot can fail is skipped) is exact for the drawn samples: a point is skipped only if every
chain closes for every sample (reach bounds with the joint slack) and the nominal ICN exceeds CICN by
1.5 max_j |z_j| times the delta-method spread plus 0.005 (see `rmp.paths.check`'s docstring).
"""

from __future__ import annotations

import numpy as np

from rmp.arch import loops
from rmp.arch.rrr3.first_order import constants as first_order_constants
from rmp.arch.rrr3.first_order import icn_spread
from rmp.arch.rrr3.kernels import kernel_samples, pose_terms
from rmp.arch.rrr3.model import Manipulator, chain_vectors


def screen_points(m: Manipulator, poses: np.ndarray, icn: np.ndarray, smp, uncertainty, cicn: float) -> np.ndarray:
    """(K,) bool: points at which some drawn robot might fail (see the module docstring)."""
    l1, l2 = smp.l1, smp.l2
    d = np.linalg.norm(chain_vectors(m, poses), axis=-1)  # (K, 3)
    slack = np.zeros(3)
    if smp.d_a is not None:  # |d_i| moves by at most |error of A_i| + |error of C_i| (triangle inequality)
        slack = (np.linalg.norm(smp.d_a, axis=-1) + np.linalg.norm(smp.d_c, axis=-1)).max(axis=0)
    closes = (d + slack <= (l1 + l2).min(axis=0)) & (d - slack >= np.abs(l1 - l2).max(axis=0))
    u = uncertainty
    cols = [
        (l1 - np.asarray(m.l1)) / np.where(np.asarray(u.sigma_l1) > 0, u.sigma_l1, 1.0),
        (l2 - np.asarray(m.l2)) / np.where(np.asarray(u.sigma_l2) > 0, u.sigma_l2, 1.0),
    ]
    if smp.d_a is not None:
        cols += [
            smp.d_a.reshape(len(l1), 6) / max(u.sigma_base_joint, 1e-300),
            smp.d_c.reshape(len(l1), 6) / max(u.sigma_platform_joint, 1e-300),
        ]
    z = np.concatenate(cols, axis=1)
    z_norm = float(np.sqrt((z * z).sum(axis=1).max()))  # max_j |z_j|
    # the delta-method spread |grad ICN| (sigma-scaled) from the first-order estimator's step sets
    spread = icn_spread(m, first_order_constants(m, u, float(cicn), True, 2, 0), poses)
    safe = closes.all(axis=1) & (icn - cicn > 1.5 * z_norm * spread + 0.005)
    return ~safe


def path_failures(
    m: Manipulator, poses: np.ndarray, icn: np.ndarray, smp, uncertainty, cicn: float, exhaustive: bool
) -> tuple[np.ndarray, np.ndarray, int]:
    """(fail (S,) bool: sample j fails at some point, per_point (K,): failure fraction at each point,
    number of points evaluated) for poses (K, 3) with nominal ICN (K,) and samples `smp`."""
    n_samples = smp.l1.shape[0]
    todo = np.ones(len(poses), bool) if exhaustive else screen_points(m, poses, icn, smp, uncertainty, cicn)
    return loops.screened_path_failures(
        todo, lambda idx: pose_terms(m, poses[idx]), lambda: kernel_samples(m, smp), cicn, n_samples
    )
