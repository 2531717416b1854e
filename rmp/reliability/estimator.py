"""Estimators of P_F that the planner calls on batches (Sec. 2.2.3).

Every estimator has ``name``, ``alpha_range`` (radians it covers) and ``p_f(poses)`` returning
the raw P_F (N,) for poses (N, 3); `p_bar_f` applies eq. (6) or, with the Reliable CICN, eq. (7).
"""

from __future__ import annotations

from typing import Protocol, TypeGuard

import numpy as np

from rmp.arch import Geometry, KernelConstants
from rmp.arch.poses import as_poses
from rmp.errors import InvalidParameter
from rmp.reliability.monte_carlo import apply_eq6


class Estimator(Protocol):
    name: str
    alpha_range: tuple[float, float]
    cicn: float

    def p_f(self, poses: np.ndarray, icn: np.ndarray | None = None) -> np.ndarray: ...


class InlineEstimator(Estimator, Protocol):
    """An estimator the compiled planners call inside their loops (the first-order one): the constants of
    `rmp.arch.compiled.first_order_p_f` for its geometry `m`."""

    m: Geometry

    def kernel_args(self) -> KernelConstants: ...


def inlines_for(est: object, m: Geometry) -> TypeGuard[InlineEstimator]:
    """Whether the compiled planners can inline `est` for the geometry m: it has `kernel_args`, made for m."""
    return bool(getattr(est, "kernel_args", None) is not None and getattr(est, "m", None) == m)


def check_alpha(est: Estimator, poses: np.ndarray) -> None:
    lo, hi = est.alpha_range
    a = as_poses(poses)[:, 2]
    bad = (a < lo - 1e-9) | (a > hi + 1e-9)
    if bad.any():
        raise InvalidParameter(
            f"alpha {a[bad][0]:.6g} rad ({np.degrees(a[bad][0]):.4g} deg) is outside what the "
            f"{est.name} estimator covers [{np.degrees(lo):.4g}, {np.degrees(hi):.4g}] deg"
        )


def p_bar_f(est: Estimator, poses: np.ndarray, icn: np.ndarray, threshold: float | np.ndarray) -> np.ndarray:
    """P_bar_F (eq. 6 with threshold = CICN, eq. 7 with threshold = Reliable CICN), (N,); threshold a number or
    one per pose (N,) (the Reliable CICN at each pose's alpha).

    The estimator is only called where ICN > threshold (the paper's saving, Sec. 2.2.3).
    """
    out = np.ones(len(icn))
    ok = icn > threshold
    if ok.any():
        out[ok] = est.p_f(poses[ok], icn[ok])
    return apply_eq6(out, icn, threshold)
