"""First-order (delta-method) estimator of P_F: no training, any alpha, CICN or geometry.

The method, as the 3RRR implements it (`rmp/arch/rrr3/first_order.py`; another architecture supplies its own
constants and kernel through `Architecture.first_order` and `rmp.arch.compiled.first_order_p_f`):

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

import math

import numba as nb
import numpy as np

from rmp.arch import arch_of, compiled
from rmp.constants import PAPER_CICN
from rmp.reliability import PAPER_UNCERTAINTY, Uncertainty, check_cicn

compiled.loaded()


@nb.njit(parallel=True, cache=True)
def _p_f_batch(terms, fo, out):  # pragma: no cover - compiled
    for n in nb.prange(terms.shape[0]):
        out[n] = compiled.first_order_p_f(fo, terms[n])


@nb.njit(cache=True)
def _p_f_serial(terms, fo, out):  # pragma: no cover - compiled
    for n in range(terms.shape[0]):
        out[n] = compiled.first_order_p_f(fo, terms[n])


class FirstOrderEstimator:
    """Delta-method P_F for a manipulator and uncertainty model (see module docstring)."""

    name = "first-order"
    alpha_range = (-math.inf, math.inf)

    def __init__(self, m, uncertainty: Uncertainty = PAPER_UNCERTAINTY, cicn: float = PAPER_CICN,
                 *, second_order_mean: bool = True, edge_samples: int = 256, seed: int = 0) -> None:
        self.m, self.u, self.cicn = m, uncertainty, check_cicn(cicn)
        self.second_order_mean = second_order_mean
        self.edge_samples = int(edge_samples)
        self.arch = arch_of(m)
        self._args = self.arch.first_order(m, uncertainty, float(self.cicn), bool(second_order_mean),
                                           self.edge_samples, seed)

    def kernel_args(self) -> tuple:
        """The constants `rmp.arch.compiled.first_order_p_f` reads (the architecture's NamedTuple)."""
        return self._args

    def p_f(self, poses: np.ndarray, icn: np.ndarray | None = None) -> np.ndarray:
        """Raw P_F (N,) for poses (N, 3); eq. (6) is applied by `rmp.estimators.p_bar_f`."""
        poses = np.asarray(poses, float).reshape(-1, 3)
        out = np.empty(len(poses))
        (_p_f_serial if len(poses) < 200 else _p_f_batch)(self.arch.pose_terms(self.m, poses), self._args, out)
        return out
