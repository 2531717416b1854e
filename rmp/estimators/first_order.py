"""First-order (delta-method) estimator of P_F: no training, any alpha, CICN or geometry.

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
"""

from __future__ import annotations

import math

import numpy as np

from rmp.kernels import delta_moments_numba, icn_samples_numba, p_ws_closed_form, pose_terms
from rmp.manipulator import Manipulator
from rmp.reliability import PAPER_UNCERTAINTY, LinkUncertainty, check_cicn, gaussian_p_icn


class FirstOrderEstimator:
    """Delta-method P_F for a manipulator and uncertainty model (see module docstring)."""

    name = "first-order"
    alpha_range = (-math.inf, math.inf)

    def __init__(self, m: Manipulator, uncertainty: LinkUncertainty = PAPER_UNCERTAINTY, cicn: float = 0.1,
                 *, second_order_mean: bool = True, edge_samples: int = 256, seed: int = 0) -> None:
        from rmp.reliability import sample_links

        self.m, self.u, self.cicn = m, uncertainty, check_cicn(cicn)
        self.second_order_mean = second_order_mean
        self.edge_samples = int(edge_samples)
        self._edge = sample_links(m, uncertainty, max(self.edge_samples, 2), seed) if edge_samples else None
        sig = np.concatenate([uncertainty.sigma_l1, uncertainty.sigma_l2])
        l1, l2 = np.asarray(m.l1), np.asarray(m.l2)
        steps = np.zeros((13, 6))
        for k in range(6):
            steps[1 + 2 * k, k] = sig[k]
            steps[2 + 2 * k, k] = -sig[k]
        self._l1 = l1 + steps[:, :3]
        self._l2 = l2 + steps[:, 3:]
        self._sigma = sig

    def p_ws(self, poses: np.ndarray, terms: np.ndarray | None = None) -> np.ndarray:
        """Closed-form workspace-failure probability, (N,)."""
        return p_ws_closed_form(self.m, self.u.sigma_l1, self.u.sigma_l2, poses, terms)

    def icn_moments(self, poses: np.ndarray, terms: np.ndarray | None = None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(nominal ICN, mean, std) of ICN_e by the delta method, each (N,)."""
        f0, mean, std = delta_moments_numba(self.m, poses, self._l1, self._l2, self.second_order_mean, terms).T
        return f0, mean.copy(), std.copy()

    def p_f(self, poses: np.ndarray, icn: np.ndarray | None = None) -> np.ndarray:
        """Raw P_F (N,) for poses (N, 3); eq. (6) is applied by `rmp.estimators.p_bar_f`."""
        poses = np.asarray(poses, float).reshape(-1, 3)
        terms = pose_terms(self.m, poses)
        p_ws = self.p_ws(poses, terms)
        f0, mean, std = self.icn_moments(poses, terms)
        if self._edge is not None:
            edge = (p_ws > 1e-3) & (p_ws < 0.999) & (f0 > 0)
            if edge.any():
                v = icn_samples_numba(self.m, poses[edge], *self._edge)
                ok = v > 0
                n = np.maximum(ok.sum(1), 1)
                mu = np.where(ok, v, 0).sum(1) / n
                var = np.where(ok, (v - mu[:, None]) ** 2, 0).sum(1) / np.maximum(n - 1, 1)
                enough = ok.sum(1) >= 8
                mean[edge] = np.where(enough, mu, mean[edge])
                std[edge] = np.where(enough, np.sqrt(var), std[edge])
        p_icn = gaussian_p_icn(mean, np.maximum(std, 1e-300), self.cicn)
        return np.where(f0 > 0, p_ws + (1 - p_ws) * p_icn, 1.0)
