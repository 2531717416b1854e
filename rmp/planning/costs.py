"""Cost functions of the GA planners (eqs. 8-14). Higher is better.

All functions take a batch of individuals: waypoints (P, n_wp + 2, 3) including start and goal,
their nominal ICN (P, n_wp + 2) and, for the reliable cost, P_bar_F (P, n_wp + 2).
"""

from __future__ import annotations

import numpy as np

from rmp.arch.poses import M_DIAG


def spread(waypoints: np.ndarray, m_diag=M_DIAG) -> np.ndarray:
    """D_j (eq. 11): (sum of |M dX|) * (sum of |M dX|^2), (P,)."""
    step = np.linalg.norm(np.diff(waypoints, axis=1) * np.asarray(m_diag), axis=-1)
    return step.sum(1) * (step**2).sum(1)


def failure_counts(icn: np.ndarray, threshold: float) -> tuple[np.ndarray, np.ndarray]:
    """(n_low, n_zero): points with 0 < ICN <= threshold, and points with ICN = 0, each (P,)."""
    zero = icn <= 0
    return ((~zero) & (icn <= threshold)).sum(1), zero.sum(1)


def cost_unreliable(
    waypoints: np.ndarray,
    icn: np.ndarray,
    *,
    cicn: float,
    lambda_u: float = 0.1,
    nu1: float = 10.0,
    nu2: float = 5.0,
    m_diag=M_DIAG,
) -> np.ndarray:
    """C_unreliable = lambda_u mu_ICN / (nu_unr D) (eqs. 8-11)."""
    n_f1, n_f2 = failure_counts(icn, cicn)
    nu = nu1 ** (n_f1 + nu2 * n_f2)  # eq. (9)
    return lambda_u * icn.mean(1) / (nu * spread(waypoints, m_diag))  # eqs. (8), (10)


def cost_reliable(
    waypoints: np.ndarray,
    icn: np.ndarray,
    p_bar_f: np.ndarray,
    *,
    reliable_cicn: float,
    lambda_r: float = 0.002,
    nu1: float = 10.0,
    nu2: float = 5.0,
    m_diag=M_DIAG,
) -> np.ndarray:
    """C_reliable = lambda_r (2 - mu_PF) / (nu_rel D) (eqs. 12-14)."""
    n_f3, n_f2 = failure_counts(icn, reliable_cicn)
    nu = nu1 ** (n_f3 + nu2 * n_f2)  # eq. (13)
    return lambda_r * (2.0 - p_bar_f.mean(1)) / (nu * spread(waypoints, m_diag))  # eqs. (12), (14)
