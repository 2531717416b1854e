"""The Delta's first-order P_F kernel and its constants (the method: `rmp.reliability.first_order`).

The Delta's derivatives:
- Workspace failure: chain i closes iff L_B - D_min >= 0 and D_max - L_B >= 0 (`kernels.p_ws_one`); to first order
  each margin is Gaussian with the variance of its gradient over the arm lengths and the joint errors (the gradient
  of a distance has norm 1, so the isotropic joint errors add sigma_base_joint^2 + sigma_platform_joint^2).
  P_WS = 1 - prod_i P(chain i closes).
- ICN failure: the delta method over the 6 arm lengths (13 ICN evaluations per pose through the Monte Carlo kernel)
  and, with joint errors, the 18 chain-frame coordinates of dB_i and dP_i (49 evaluations); central differences of
  step sigma_q, mean shifted by 1/2 sum H_qq sigma_q^2.
- Near the workspace edge (P_WS in (1e-3, 0.999)) the ICN moments conditional on every chain closing come from
  `edge_samples` seeded drawn robots instead.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from rmp.arch import loops
from rmp.arch.delta.kernels import (
    JointSamples,
    LinkSamples,
    arm_terms,
    joint_terms,
    p_ws_args,
    p_ws_one,
    pose_terms,
)
from rmp.arch.delta.model import Delta
from rmp.arch.delta.uncertainty import ArmUncertainty, sample_robots
from rmp.arch.linalg3 import FM


class FirstOrderConstants(NamedTuple):
    """What `p_f_one` reads (flat: numba's parallel loops take no nested NamedTuple). Arm sets as kernel
    constants (3, S): k = L_A^2 - L_B^2, inv = 1 / (2 L_A), L_A; joint sets dq (3, 3, S)."""

    la: np.ndarray  # (3,) nominal L_A [m]
    lb: np.ndarray  # (3,) nominal L_B [m]
    s_la: np.ndarray  # (3,) sigma of L_A [m]
    s_lb: np.ndarray  # (3,) sigma of L_B [m]
    s_j2: float  # sigma_base_joint^2 + sigma_platform_joint^2 [m^2]
    dk: np.ndarray  # delta-method sets: nominal, then +/- sigma_q for each parameter q
    dinv: np.ndarray
    dla: np.ndarray
    ddq: np.ndarray
    ek: np.ndarray  # edge samples
    einv: np.ndarray
    ela: np.ndarray
    edq: np.ndarray
    n_edge: int
    second: bool
    cicn: float
    joints: bool  # joint errors present (else ddq, edq are unused zeros)


@nb.njit(cache=True, fastmath=FM)
def p_f_one(t, fo):  # pragma: no cover - compiled
    """Raw first-order P_F of one pose (t: (3, 6) pose terms; fo: FirstOrderConstants)."""
    p_ws = p_ws_one(t, fo.la, fo.lb, fo.s_la, fo.s_lb, fo.s_j2)
    if fo.joints:
        return loops.first_order_p_f(
            t,
            p_ws,
            JointSamples(fo.dk, fo.dinv, fo.dla, fo.ddq),
            JointSamples(fo.ek, fo.einv, fo.ela, fo.edq),
            fo.n_edge,
            fo.second,
            fo.cicn,
        )
    return loops.first_order_p_f(
        t,
        p_ws,
        LinkSamples(fo.dk, fo.dinv, fo.dla),
        LinkSamples(fo.ek, fo.einv, fo.ela),
        fo.n_edge,
        fo.second,
        fo.cicn,
    )


def step_sets(m: Delta, u: ArmUncertainty) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The delta method's robots: (la, lb (1 + 2 nq, 3) [m], dq (1 + 2 nq, 3, 3) [m]): nominal, then +/- sigma_q for
    the 6 arm lengths and, with joint errors, the 18 joint coordinates (dq = dP - dB: a base-joint step moves it by
    -sigma_base_joint, which the +/- pair covers alike)."""
    nq = 6 + (18 if u.joints else 0)
    la = np.repeat(m.la[None], 1 + 2 * nq, axis=0)
    lb = np.repeat(m.lb[None], 1 + 2 * nq, axis=0)
    dq = np.zeros((1 + 2 * nq, 3, 3))
    sig = np.concatenate([u.sigma_upper_arm, u.sigma_forearm])
    for q in range(6):
        arr = la if q < 3 else lb
        arr[1 + 2 * q, q % 3] += sig[q]
        arr[2 + 2 * q, q % 3] -= sig[q]
    for q in range(18 if u.joints else 0):  # base joints (chain, u/v/z), then platform joints
        sd = u.sigma_base_joint if q < 9 else u.sigma_platform_joint
        i, c = divmod(q % 9, 3)
        dq[13 + 2 * q, i, c] = sd
        dq[14 + 2 * q, i, c] = -sd
    return la, lb, dq


def constants(
    m: Delta, u: ArmUncertainty, cicn: float, second_order_mean: bool, edge_samples: int, seed: int
) -> FirstOrderConstants:
    """The first-order constants for geometry m and uncertainty u."""
    la, lb, dq = step_sets(m, u)
    edge = sample_robots(m, u, max(int(edge_samples), 2), seed)
    edq = edge.dq
    zero = np.zeros((3, 3, 1))
    return FirstOrderConstants(
        *p_ws_args(m, u),
        *arm_terms(la, lb),
        joint_terms(dq) if u.joints else zero,
        *arm_terms(edge.la, edge.lb),
        joint_terms(edq) if edq is not None else zero,
        int(edge_samples),
        bool(second_order_mean),
        float(cicn),
        bool(u.joints),
    )


def step_samples(fo: FirstOrderConstants) -> LinkSamples | JointSamples:
    """The delta method's step sets as a sample set of `rmp.arch.loops`."""
    return JointSamples(fo.dk, fo.dinv, fo.dla, fo.ddq) if fo.joints else LinkSamples(fo.dk, fo.dinv, fo.dla)


def icn_spread(m: Delta, fo: FirstOrderConstants, poses: np.ndarray) -> np.ndarray:
    """(K,) delta-method standard deviation of ICN_e at the poses (K, 3)."""
    out = np.empty(len(poses))
    loops.spread(pose_terms(m, poses), step_samples(fo), out)
    return out
