"""Monte Carlo over a whole path for the 3RPR: which drawn robots fail at any of K points.

Screening (a point where no drawn robot can fail is skipped) is exact for the drawn samples: a point is
skipped only if every leg stays within its stroke for every sample (|rho_i| moves by at most |dA_i| + |dc_i|,
the triangle inequality) and the nominal ICN exceeds CICN by 1.5 max_j |z_j| times the delta-method spread
plus 0.005 (as the 3RRR's, see `rmp.paths.check`).
"""

from __future__ import annotations

import numpy as np

from rmp.arch import loops
from rmp.arch.rpr3.first_order import constants as first_order_constants
from rmp.arch.rpr3.first_order import icn_spread
from rmp.arch.rpr3.kernels import joint_samples, pose_terms
from rmp.arch.rpr3.model import Planar3RPR, inverse_kinematics


def screen_points(m: Planar3RPR, poses: np.ndarray, icn: np.ndarray, smp, u, cicn: float) -> np.ndarray:
    """(K,) bool: points at which some drawn robot might fail (module docstring)."""
    rho = inverse_kinematics(m, poses).theta  # (K, 3)
    slack = (np.linalg.norm(smp.da, axis=1) + np.linalg.norm(smp.dc, axis=1)).max(axis=1)  # (3,)
    inside = (rho - slack >= m.stroke[0]) & (rho + slack <= m.stroke[1])
    n = smp.da.shape[2]
    z = np.concatenate(
        [
            smp.da.reshape(6, n) / max(u.sigma_base_joint, 1e-300),
            smp.dc.reshape(6, n) / max(u.sigma_platform_joint, 1e-300),
        ],
        axis=0,
    )
    z_norm = float(np.sqrt((z * z).sum(axis=0).max()))
    spread = icn_spread(m, first_order_constants(m, u, float(cicn), True, 2, 0), poses)
    safe = inside.all(axis=1) & (icn - cicn > 1.5 * z_norm * spread + 0.005)
    return ~safe


def path_failures(
    m: Planar3RPR, poses: np.ndarray, icn: np.ndarray, smp, u, cicn: float, exhaustive: bool
) -> tuple[np.ndarray, np.ndarray, int]:
    """(fail (S,), per_point (K,) failure fraction, number of points evaluated) for poses (K, 3)."""
    n_samples = smp.da.shape[2]
    todo = np.ones(len(poses), bool) if exhaustive else screen_points(m, poses, icn, smp, u, cicn)
    return loops.screened_path_failures(
        todo, lambda idx: pose_terms(m, poses[idx]), lambda: joint_samples(m, smp.da, smp.dc), cicn, n_samples
    )
