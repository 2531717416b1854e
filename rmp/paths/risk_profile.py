"""The risk along a plan against arc length, for the app's risk plot: ICN and P_bar_F per sample of the whole-path
check, the threshold and EPS, and where a scrubbed fraction of the plan lies. No GUI code.

Arc length is that of `rmp.paths.check.sample_path` (the metric of eq. (11); at constant alpha the length in the
plane), in millimetres, as the app shows lengths.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.arch import Geometry, nominal_icn
from rmp.reliability.estimator import p_bar_f


@dataclass(frozen=True)
class RiskProfile:
    """Per sample (K,) along a path: s_mm [mm], icn, p_f_pct [%] (P_bar_F, eq. 6), threshold (ICN, at each sample's
    alpha); eps_pct [%] the chance constraint EPS."""

    s_mm: np.ndarray
    icn: np.ndarray
    p_f_pct: np.ndarray
    threshold: np.ndarray
    eps_pct: float

    def index_at(self, fraction: float) -> int:
        """The sample nearest to `fraction` in [0, 1] of the path's arc length."""
        target = float(np.clip(fraction, 0.0, 1.0)) * float(self.s_mm[-1])
        return int(np.argmin(np.abs(self.s_mm - target)))

    def marker(self, fraction: float) -> tuple[np.ndarray, np.ndarray]:
        """(ICN, P_bar_F [%]) series (K,) that are NaN except at the sample `index_at(fraction)`: a plot's marker."""
        i = self.index_at(fraction)
        icn, pf = np.full(len(self.s_mm), np.nan), np.full(len(self.s_mm), np.nan)
        icn[i], pf[i] = self.icn[i], self.p_f_pct[i]
        return icn, pf


def risk_profile(report, max_points: int = 600) -> RiskProfile:
    """The profile of a `rmp.paths.check.PathReport`, thinned to at most `max_points` samples (the maximum P_bar_F and
    the minimum ICN are always kept)."""
    n = len(report.samples.s)
    keep = np.unique(
        np.concatenate(
            [
                np.linspace(0, n - 1, min(n, max_points)).round().astype(int),
                [report.max_p_f_index, report.min_icn_index],
            ]
        )
    )
    return RiskProfile(
        s_mm=1000.0 * report.samples.s[keep],
        icn=report.samples.icn[keep].astype(float),
        p_f_pct=100.0 * report.p_f[keep].astype(float),
        threshold=report.thresholds()[keep],
        eps_pct=100.0 * float(report.max_p_f_allowed),
    )


def point_risk(m: Geometry, estimator, pose, cicn: float) -> tuple[float, float]:
    """(ICN, P_bar_F) at one pose (3,) [m, m, rad]: eq. (26) and eq. (6); (0, 1) outside the workspace."""
    p = np.asarray(pose, float)[None]
    v = nominal_icn(m, p)
    if not v[0] > 0.0:
        return 0.0, 1.0
    return float(v[0]), float(p_bar_f(estimator, p, v, cicn)[0])
