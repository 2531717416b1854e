"""Estimators of P_F that the planner calls on batches (Sec. 2.2.3).

Every estimator has ``name``, ``alpha_range`` (the range of the third pose coordinate it covers: radians of alpha, a
Delta's z in metres) and ``p_f(poses)`` returning
the raw P_F (N,) for poses (N, 3); `p_bar_f` applies eq. (6) or, with the Reliable CICN, eq. (7).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, TypeGuard

import numpy as np

from rmp.arch import Geometry, KernelConstants
from rmp.arch.poses import PLANAR, PoseCoordinate, as_poses, fmt_coordinate, fmt_span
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


def check_alpha(est: Estimator, poses: np.ndarray, coords: Sequence[PoseCoordinate] = PLANAR) -> None:
    """InvalidParameter unless every pose's third coordinate (alpha; a Delta's z: `coords`, the architecture's) lies in
    what the estimator covers (`alpha_range`, in that coordinate)."""
    lo, hi = est.alpha_range
    a = as_poses(poses)[:, 2]
    bad = (a < lo - 1e-9) | (a > hi + 1e-9)
    if bad.any():
        raise InvalidParameter(
            f"{fmt_coordinate(float(a[bad][0]), coords[2])} is outside what the {est.name} estimator covers "
            f"{fmt_span(lo, hi, coords[2])}"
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
