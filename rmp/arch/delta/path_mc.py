"""Monte Carlo over a whole path for the Delta: which drawn robots fail at any of K points.

Screening (a point where no drawn robot can fail is skipped) is exact for the drawn samples: the reach slack
min(L_B - D_min, D_max - L_B) of a chain is 1-Lipschitz in q_i and in each arm length (`uncertainty.reach_slack`),
so a drawn robot's slack is at least the nominal one less |dL_A| + |dL_B| + |dq|; a point is skipped only if that
bound stays positive for every chain and sample and the nominal ICN exceeds CICN by 1.5 max_j |z_j| times the
delta-method spread plus 0.005 (as the 3RRR's, see `rmp.paths.check`).
"""

from __future__ import annotations

import numpy as np

from rmp.arch import loops
from rmp.arch.delta.first_order import constants as first_order_constants
from rmp.arch.delta.first_order import icn_spread
from rmp.arch.delta.kernels import kernel_samples, pose_terms
from rmp.arch.delta.model import Delta
from rmp.arch.delta.uncertainty import ArmUncertainty, Samples, reach_slack


def screen_points(m: Delta, poses: np.ndarray, icn: np.ndarray, smp: Samples, u: ArmUncertainty, cicn: float):
    """(K,) bool: points at which some drawn robot might fail (module docstring)."""
    nominal = Samples(m.la[None], m.lb[None])
    slack = reach_slack(m, poses, nominal)[:, 0]  # (K,) the smallest over the chains
    move = np.abs(smp.la - m.la) + np.abs(smp.lb - m.lb)  # (S, 3)
    dq = smp.dq
    if dq is not None:
        move = move + np.linalg.norm(dq, axis=-1)
    inside = slack > move.max()
    cols = [
        (smp.la - m.la) / np.where(np.asarray(u.sigma_upper_arm) > 0, u.sigma_upper_arm, 1.0),
        (smp.lb - m.lb) / np.where(np.asarray(u.sigma_forearm) > 0, u.sigma_forearm, 1.0),
    ]
    if smp.d_b is not None and smp.d_p is not None:
        cols += [
            smp.d_b.reshape(len(smp), 9) / max(u.sigma_base_joint, 1e-300),
            smp.d_p.reshape(len(smp), 9) / max(u.sigma_platform_joint, 1e-300),
        ]
    z = np.concatenate(cols, axis=1)
    z_norm = float(np.sqrt((z * z).sum(axis=1).max()))
    spread = icn_spread(m, first_order_constants(m, u, float(cicn), True, 2, 0), poses)
    return ~(inside & (icn - cicn > 1.5 * z_norm * spread + 0.005))


def path_failures(
    m: Delta, poses: np.ndarray, icn: np.ndarray, smp: Samples, u: ArmUncertainty, cicn: float, exhaustive: bool
) -> tuple[np.ndarray, np.ndarray, int]:
    """(fail (S,), per_point (K,) failure fraction, number of points evaluated) for poses (K, 3)."""
    n_samples = len(smp)
    todo = np.ones(len(poses), bool) if exhaustive else screen_points(m, poses, icn, smp, u, cicn)
    return loops.screened_path_failures(
        todo, lambda idx: pose_terms(m, poses[idx]), lambda: kernel_samples(m, smp), cicn, n_samples
    )
