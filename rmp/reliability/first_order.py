"""First-order (delta-method) estimator of P_F: no training, any alpha, CICN or geometry.

The method (each architecture supplies its constants and kernel through `Architecture.first_order` and
`rmp.arch.compiled.first_order_p_f`; `rmp/arch/rrr3/first_order.py` and `rmp/arch/rpr3/first_order.py` give
their derivatives):

- Workspace failure in closed form from the architecture's workspace condition (reach of each chain, the
  stroke of each leg), with the manufacturing errors Gaussian: P_WS = 1 - prod_i P(chain i stays inside).
- ICN failure: ICN_e ~ N(mu, s) with s^2 = grad ICN^T Sigma grad ICN and mu = ICN + 1/2 sum_k H_kk sigma_k^2,
  both from central differences of step sigma_k in each uncertain parameter (through the Monte Carlo kernel).
- Near the workspace edge ICN is not smooth in the parameters; there the ICN moments conditional on the robot
  staying inside come from `edge_samples` seeded robot samples instead (the same for every pose).
- P_F = P_WS + (1 - P_WS) P(0 < ICN_e <= CICN), as eq. (5).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from rmp.arch import KernelConstants, arch_of, compiled, uncertainty_of
from rmp.reliability.constants import PAPER_CICN, check_cicn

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

    def __init__(
        self,
        m,
        uncertainty=None,
        cicn: float = PAPER_CICN,
        *,
        second_order_mean: bool = True,
        edge_samples: int = 256,
        seed: int = 0,
    ) -> None:
        self.m, self.u, self.cicn = m, uncertainty_of(m, uncertainty), check_cicn(cicn)
        self.second_order_mean = second_order_mean
        self.edge_samples = int(edge_samples)
        self.arch = arch_of(m)
        self._args = self.arch.first_order(
            m, self.u, float(self.cicn), bool(second_order_mean), self.edge_samples, seed
        )

    def kernel_args(self) -> KernelConstants:
        """The constants `rmp.arch.compiled.first_order_p_f` reads (the architecture's NamedTuple)."""
        return self._args

    def p_f(self, poses: np.ndarray, icn: np.ndarray | None = None) -> np.ndarray:
        """Raw P_F (N,) for poses (N, 3); eq. (6) is applied by `rmp.reliability.estimator.p_bar_f`."""
        poses = np.asarray(poses, float).reshape(-1, 3)
        out = np.empty(len(poses))
        (_p_f_serial if len(poses) < 200 else _p_f_batch)(self.arch.pose_terms(self.m, poses), self._args, out)
        return out
