"""The 3RPR's first-order P_F kernel and its constants (the method: `rmp.reliability.first_order`).

The 3RPR's derivatives:
- Workspace failure: to first order a leg length moves by the projection of its two joint errors on u_i,
  rho_i ~ N(|d_i|, sqrt(sigma_A^2 + sigma_c^2)) (isotropic errors), so
  P(leg i inside) = Phi((stroke_max - rho_i) / s) - Phi((stroke_min - rho_i) / s), P_WS = 1 - prod_i.
- ICN failure: the delta method over the 12 joint coordinates (x, y of each A_i and c_i): central differences of
  step sigma_q, 25 ICN evaluations per pose through the Monte Carlo kernel, mean shifted by 1/2 sum H_qq sigma_q^2.
- Near the stroke limits (P_WS in (1e-3, 0.999)) the ICN moments conditional on every leg inside come from
  `edge_samples` seeded robot samples instead.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from rmp.arch import loops
from rmp.arch.linalg3 import FM
from rmp.arch.rpr3.kernels import JointSamples, limits, p_ws_one, pose_terms
from rmp.arch.rpr3.model import Planar3RPR
from rmp.arch.rpr3.uncertainty import JointUncertainty, sample_robots


class FirstOrderConstants(NamedTuple):
    """What `p_f_one` reads."""

    lo: float  # stroke_min [m]
    hi: float  # stroke_max [m]
    s_leg: float  # standard deviation of a leg length [m]
    lo2: float
    hi2: float
    inv_lc: float
    dda: np.ndarray  # (3, 2, 25) delta-method base-joint offsets (nominal, then +/- sigma_q)
    ddc: np.ndarray  # (3, 2, 25) platform-joint offsets
    eda: np.ndarray  # (3, 2, n_edge) edge samples
    edc: np.ndarray
    n_edge: int
    second: bool
    cicn: float


@nb.njit(cache=True, fastmath=FM)
def p_f_one(t, fo):  # pragma: no cover - compiled
    """Raw first-order P_F of one pose (t: (3, 6) pose terms; fo: FirstOrderConstants)."""
    return loops.first_order_p_f(
        t,
        p_ws_one(t, fo.lo, fo.hi, fo.s_leg),
        JointSamples(fo.dda, fo.ddc, fo.lo2, fo.hi2, fo.inv_lc),
        JointSamples(fo.eda, fo.edc, fo.lo2, fo.hi2, fo.inv_lc),
        fo.n_edge,
        fo.second,
        fo.cicn,
    )


def constants(
    m: Planar3RPR, u: JointUncertainty, cicn: float, second_order_mean: bool, edge_samples: int, seed: int
) -> FirstOrderConstants:
    """The first-order constants for geometry m and uncertainty u."""
    dda, ddc = np.zeros((3, 2, 25)), np.zeros((3, 2, 25))
    for q in range(12):  # base joints x, y (legs 1..3), then platform joints x, y
        arr, sd = (dda, u.sigma_base_joint) if q < 6 else (ddc, u.sigma_platform_joint)
        i, c = divmod(q % 6, 2)
        arr[i, c, 1 + 2 * q] = sd
        arr[i, c, 2 + 2 * q] = -sd
    edge = sample_robots(m, u, max(int(edge_samples), 2), seed)
    lo2, hi2, inv_lc = limits(m)
    return FirstOrderConstants(
        m.stroke[0],
        m.stroke[1],
        max(u.leg_sigma, 1e-300),
        lo2,
        hi2,
        inv_lc,
        dda,
        ddc,
        edge.da,
        edge.dc,
        int(edge_samples),
        bool(second_order_mean),
        float(cicn),
    )


def icn_spread(m: Planar3RPR, fo: FirstOrderConstants, poses: np.ndarray) -> np.ndarray:
    """(K,) delta-method standard deviation of ICN_e at the poses (K, 3)."""
    out = np.empty(len(poses))
    loops.spread(pose_terms(m, poses), JointSamples(fo.dda, fo.ddc, fo.lo2, fo.hi2, fo.inv_lc), out)
    return out
