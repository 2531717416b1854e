"""The Reliable CICN (eq. 7; the paper's ref. [42]), computed from a failure map.

For a threshold c >= CICN the usable workspace is U(c) = {cells with ICN > c}. Two objectives:
- W(c) = |U(c)| / |U(CICN)|, the usable-workspace fraction (to keep large);
- F(c) = mean P_F over U(c), with P_F the map's count estimate for the task's CICN (to keep small).
Raising c drops the thin high-P_F band along the CICN contour first, so F falls fast while W
falls slowly, then F flattens. Criterion (compromise programming): the Reliable CICN minimizes
the distance to the utopia point (W = 1, F = 0) with F normalized by F(CICN):

    J(c) = sqrt((1 - W(c))^2 + (F(c) / F(CICN))^2).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from rmp.io.assets import check_map_for, map_for
from rmp.io.robot import Robot
from rmp.maps.failure_map import FailureMap, check_usable
from rmp.maps.thresholds import Threshold

CRITERION = "argmin_c sqrt((1 - W(c))^2 + (F(c) / F(CICN))^2), c >= CICN on a 1e-4 grid"


@dataclass(frozen=True)
class TradeOff:
    """The trade-off curve and its optimum for one alpha (or all pooled)."""

    c: np.ndarray
    usable_fraction: np.ndarray
    mean_p_f: np.ndarray
    objective: np.ndarray
    reliable_cicn: float

    def to_dict(self) -> dict:
        return {
            "reliable_cicn": self.reliable_cicn,
            "criterion": CRITERION,
            "c": self.c.tolist(),
            "usable_fraction": self.usable_fraction.tolist(),
            "mean_p_f": self.mean_p_f.tolist(),
            "objective": self.objective.tolist(),
        }


def trade_off(
    icn: np.ndarray, p_f: np.ndarray, cicn: float, step: float = 1e-4, c_max: float | None = None
) -> TradeOff:
    """Trade-off curve for cells with nominal ICN `icn` and count P_F `p_f` (flattened arrays)."""
    icn, p_f = np.ravel(icn), np.ravel(p_f)
    keep = icn > cicn
    icn, p_f = icn[keep], p_f[keep]
    order = np.argsort(icn)
    icn, p_f = icn[order], p_f[order]
    top = float(icn.max()) if c_max is None else c_max
    c = np.round(np.arange(cicn, top, step), 10)
    first = np.searchsorted(icn, c, side="right")  # cells with ICN > c start here
    tail_sum = np.concatenate([np.cumsum(p_f[::-1])[::-1], [0.0]])
    count = len(icn) - first
    w = count / len(icn)
    f = np.where(count > 0, tail_sum[first] / np.maximum(count, 1), 0.0)
    j = np.sqrt((1 - w) ** 2 + (f / f[0]) ** 2) if f[0] > 0 else 1 - w
    return TradeOff(c=c, usable_fraction=w, mean_p_f=f, objective=j, reliable_cicn=float(c[int(np.argmin(j))]))


def reliable_cicn(robot: Robot, *, alpha: float = 0.0, fmap: FailureMap | None = None) -> float:
    """The Reliable CICN (eq. 7) of a robot at platform orientation `alpha` [rad], from its failure map.

    Args:
        robot: the robot (`rmp.load_robot`).
        alpha: the orientation [rad]: the map's value at a map alpha, linear between map alphas, the value
            pooled over all map alphas outside their range (`reliable_cicn_at`).
        fmap: the robot's map, if already at hand (default `rmp.failure_map(robot)`, built once and cached).
    """
    if isinstance(robot, FailureMap):  # the old form trade_off_of(fmap, alpha): the trade-off curve
        warnings.warn(
            "trade_off_of(fmap, alpha) is deprecated and goes in the next release; use "
            "reliable_cicn(robot, alpha=...) for the value, trade_off_of(fmap, alpha) for the curve",
            DeprecationWarning,
            stacklevel=2,
        )
        return trade_off_of(robot, alpha if isinstance(alpha, (int, float)) else None)  # type: ignore[return-value]
    fmap = map_for(robot) if fmap is None else fmap
    check_map_for(fmap, robot, "the map given")
    return reliable_cicn_at(fmap, float(alpha))


def trade_off_of(fmap: FailureMap, alpha: float | None = None) -> TradeOff:
    """The Reliable CICN's trade-off for one alpha of the map, or pooled over all its alphas (alpha=None)."""
    if alpha is None:
        check_usable(fmap.icn.reshape(1, -1), [math.nan], fmap.cicn)
        return trade_off(fmap.icn, fmap.p_f_count, fmap.cicn)
    k = fmap.alpha_index(alpha)
    check_usable(fmap.icn[k][None], [fmap.alphas[k]], fmap.cicn)
    return trade_off(fmap.icn[k], fmap.p_f_count[k], fmap.cicn)


def reliable_cicn_at(fmap: FailureMap, alpha: float) -> float:
    """Reliable CICN for any alpha: the map's value at a map alpha, linear interpolation between
    map alphas (`reliable_curve`), and the value pooled over all map alphas outside their range."""
    a = np.asarray(fmap.alphas)
    if alpha < a.min() - 1e-9 or alpha > a.max() + 1e-9:
        return trade_off_of(fmap).reliable_cicn
    return float(reliable_curve(fmap).at(float(alpha)))


def reliable_curve(fmap: FailureMap) -> Threshold:
    """The Reliable CICN over alpha: the map's per-alpha values, linear in between (as `reliable_cicn_at`),
    constant beyond the map's alpha range (where no plan is made: planners keep alpha inside it)."""
    a = np.asarray(fmap.alphas, float)
    order = np.argsort(a)
    values = tuple(trade_off_of(fmap, float(x)).reliable_cicn for x in a[order])
    return Threshold(tuple(a[order]), values, fmap.third.name)
