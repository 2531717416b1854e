"""The 3RRR's first-order P_F kernel and its constants (the method: `rmp.reliability.first_order`).

`constants` builds the delta method's parameter sets (nominal, then +/- sigma_q for the six links and,
with joint errors, the twelve joint coordinates), the edge samples and the closed-form reach terms;
`p_f_one` is the compiled P_F of one pose from its pose terms.

The 3RRR's derivatives (the method: `rmp.reliability.first_order`):

- Workspace failure, closed form: chain i closes iff |l_i1 - l_i2| <= |d_i| <= l_i1 + l_i2, and
  |d_i| = |C_i - A_i| does not depend on the link lengths. With independent Gaussian links,
  l1 + l2 and l2 - l1 are Gaussian (and independent when sigma_1 = sigma_2, as in the paper;
  otherwise their product is an approximation), so
  P(chain i closes) = P(l1 + l2 >= |d|) P(|l2 - l1| <= |d|), P_WS = 1 - prod_i P(chain i closes).
- ICN failure: ICN_e ~ N(mu, s) with s^2 = grad ICN^T Sigma grad ICN and
  mu = ICN + 1/2 sum_k H_kk sigma_k^2, both from central differences of step sigma_k in each of
  the six link lengths (13 ICN evaluations per pose through the Monte Carlo kernel).
- Near the workspace edge (closed-form P_WS in (1e-3, 0.999)) ICN is not smooth in the link
  lengths (a chain straightens) and the delta method is poor; there the ICN moments conditional
  on every chain closing come from `edge_samples` seeded link samples instead (the same samples
  for every pose). Such poses are a few per cent of the workspace.
- P_F = P_WS + (1 - P_WS) P(0 < ICN_e <= CICN), as eq. (5).
- Joint-position errors (`Uncertainty.sigma_base_joint`, `sigma_platform_joint`): the delta method runs
  over 18 parameters (6 links, 12 joint coordinates: 37 ICN evaluations), the edge samples include them,
  and the closed-form P_WS adds their variance along d_i to both reach conditions (first order: |d_i|
  moves by the projection of the two joint errors on d_i). Without them every number is as before.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from rmp.arch import loops
from rmp.arch.rrr3.kernels import _FM, JointSamples, LinkSamples, joint_terms, p_ws_one, pose_terms, sample_terms
from rmp.arch.rrr3.model import Manipulator
from rmp.arch.rrr3.uncertainty import sample_robots


class FirstOrderConstants(NamedTuple):
    """What `p_f_one` reads. Link sets as kernel constants (3, S): k = L1^2 - L2^2, inv = 1 / (2 L1), L1.

    Flat (no nested NamedTuple: numba's parallel loops cannot take one); `p_f_one` makes the sample sets of
    `rmp.arch.loops` from it."""

    mu_s: np.ndarray  # (3,) nominal l1 + l2 [m]
    mu_d: np.ndarray  # (3,) nominal l2 - l1 [m]
    s: np.ndarray  # (3,) standard deviation of the reach condition [m]
    dk: np.ndarray  # delta-method link sets
    dinv: np.ndarray
    dl1: np.ndarray
    ek: np.ndarray  # edge samples' links
    einv: np.ndarray
    el1: np.ndarray
    n_edge: int
    modes: np.ndarray  # (3,) working modes as floats
    h_lc: float  # h / L_c
    second: bool  # second-order mean correction
    cicn: float
    joints: bool  # joint-position errors present
    dda: np.ndarray  # delta-method joint offsets (3, 2, S)
    ddc: np.ndarray
    eda: np.ndarray  # edge samples' joint offsets (3, 2, S)
    edc: np.ndarray
    h: float
    inv_lc: float


@nb.njit(cache=True, fastmath=_FM)
def p_f_one(t, fo):  # pragma: no cover - compiled
    """Raw first-order P_F of one pose (t: (3, 6) pose terms; fo: FirstOrderConstants)."""
    p_ws = p_ws_one(t, fo.mu_s, fo.mu_d, fo.s)
    if fo.joints:
        return loops.first_order_p_f(
            t,
            p_ws,
            JointSamples(fo.dk, fo.dinv, fo.dl1, fo.dda, fo.ddc, fo.modes, fo.h, fo.inv_lc),
            JointSamples(fo.ek, fo.einv, fo.el1, fo.eda, fo.edc, fo.modes, fo.h, fo.inv_lc),
            fo.n_edge,
            fo.second,
            fo.cicn,
        )
    return loops.first_order_p_f(
        t,
        p_ws,
        LinkSamples(fo.dk, fo.dinv, fo.dl1, fo.modes, fo.h_lc),
        LinkSamples(fo.ek, fo.einv, fo.el1, fo.modes, fo.h_lc),
        fo.n_edge,
        fo.second,
        fo.cicn,
    )


def constants(
    m: Manipulator, u, cicn: float, second_order_mean: bool, edge_samples: int, seed: int
) -> FirstOrderConstants:
    """The first-order constants for geometry m and uncertainty u (`rmp.arch.rrr3.uncertainty.Uncertainty`)."""
    sig = np.concatenate([u.sigma_l1, u.sigma_l2])
    l1, l2 = np.asarray(m.l1), np.asarray(m.l2)
    nq = 18 if u.joints else 6
    steps = np.zeros((1 + 2 * nq, 6))
    dda, ddc = np.zeros((1 + 2 * nq, 3, 2)), np.zeros((1 + 2 * nq, 3, 2))
    for k in range(6):
        steps[1 + 2 * k, k] = sig[k]
        steps[2 + 2 * k, k] = -sig[k]
    for q in range(12 if u.joints else 0):  # base joints x, y, then platform joints radial, tangential
        arr, sd = (dda, u.sigma_base_joint) if q < 6 else (ddc, u.sigma_platform_joint)
        i, c = divmod(q % 6, 2)
        arr[13 + 2 * q, i, c] = sd
        arr[14 + 2 * q, i, c] = -sd
    edge = sample_robots(m, u, max(int(edge_samples), 2), seed)
    s_reach = np.hypot(u.sigma_l1, u.sigma_l2)
    if u.joints:
        s_reach = np.sqrt(s_reach**2 + u.sigma_base_joint**2 + u.sigma_platform_joint**2)
        assert edge.d_a is not None and edge.d_c is not None  # drawn with the joint errors of u
        jt = (True, *joint_terms(dda, ddc), *joint_terms(edge.d_a, edge.d_c), float(m.h), 1.0 / m.lc)
    else:
        z = np.zeros((3, 2, 1))
        jt = (False, z, z, z, z, float(m.h), 1.0 / m.lc)
    s_reach = np.maximum(s_reach, 1e-300)  # all link sigmas 0 and exact joints: deterministic reach
    dk, dinv, dl1 = sample_terms(l1 + steps[:, :3], l2 + steps[:, 3:])
    ek, einv, el1 = sample_terms(edge.l1, edge.l2)
    return FirstOrderConstants(
        l1 + l2,
        l2 - l1,
        s_reach,
        dk,
        dinv,
        dl1,
        ek,
        einv,
        el1,
        int(edge_samples),
        np.asarray(m.modes, float),
        m.h / m.lc,
        bool(second_order_mean),
        float(cicn),
        *jt,
    )


def icn_spread(m: Manipulator, fo: FirstOrderConstants, poses: np.ndarray) -> np.ndarray:
    """(K,) delta-method standard deviation of ICN_e at the poses (K, 3) (sigma-scaled |grad ICN|)."""
    out = np.empty(len(poses))
    steps = (
        JointSamples(fo.dk, fo.dinv, fo.dl1, fo.dda, fo.ddc, fo.modes, fo.h, fo.inv_lc)
        if fo.joints
        else LinkSamples(fo.dk, fo.dinv, fo.dl1, fo.modes, fo.h_lc)
    )
    loops.spread(pose_terms(m, poses), steps, out)
    return out
