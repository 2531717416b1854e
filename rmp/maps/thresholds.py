"""ICN thresholds that depend on the orientation alpha: the Reliable CICN along a turning motion.

A `Threshold` is piecewise linear in alpha through its knots (alpha [rad], value) and constant beyond
the first and last knot; one knot is a constant (every constant-alpha task). The Reliable CICN over
alpha (`rmp.maps.reliable_cicn.reliable_curve`) is such a curve through the map's per-alpha values, the
same linear interpolation `reliable_cicn_at` has always used between map alphas. Compiled code reads
`table()` (K, 2) through `threshold_at`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from rmp.errors import InvalidParameter


@dataclass(frozen=True)
class Threshold:
    """ICN threshold as a function of alpha (see module docstring)."""

    alphas: tuple[float, ...]
    values: tuple[float, ...]
    coordinate: str = "alpha"  # the pose coordinate the knots are values of (a Delta's: "z"); names the JSON keys

    def __post_init__(self) -> None:
        a = tuple(float(x) for x in self.alphas)
        v = tuple(float(x) for x in self.values)
        if not a or len(a) != len(v):
            raise InvalidParameter(f"a threshold needs as many values as alphas (>= 1), got {len(a)} and {len(v)}")
        if any(not math.isfinite(x) for x in a + v) or any(b <= c for c, b in zip(a, a[1:])):
            raise InvalidParameter(f"threshold knots must be finite with increasing alphas, got alphas {a}, values {v}")
        object.__setattr__(self, "alphas", a)
        object.__setattr__(self, "values", v)

    @classmethod
    def constant(cls, value: float) -> Threshold:
        return cls((0.0,), (float(value),))

    @property
    def is_constant(self) -> bool:
        return len(set(self.values)) == 1

    def at(self, alpha):
        """Threshold at alpha [rad] (scalar or array)."""
        if len(self.alphas) == 1:
            return np.full(np.shape(alpha), self.values[0]) if np.ndim(alpha) else self.values[0]
        out = np.interp(alpha, self.alphas, self.values)
        return out if np.ndim(alpha) else float(out)

    def span(self, a0: float, a1: float) -> tuple[float, float]:
        """(min, max) of the threshold over alpha in [a0, a1] (knots inside and both ends)."""
        lo, hi = min(a0, a1), max(a0, a1)
        pts = [lo, hi, *[a for a in self.alphas if lo < a < hi]]
        v = [self.at(a) for a in pts]
        return float(min(v)), float(max(v))

    def lowered(self, limit: float, floor: float) -> Threshold:
        """min(threshold, limit) everywhere, never below floor."""
        return Threshold(self.alphas, tuple(max(floor, min(v, limit)) for v in self.values), self.coordinate)

    def table(self) -> np.ndarray:
        """(K, 2) knots (alpha, value) for `threshold_at`."""
        return np.ascontiguousarray(np.column_stack([self.alphas, self.values]), float)

    def to_dict(self) -> dict:
        name = self.coordinate
        return {
            ("alphas" if name == "alpha" else name): list(self.alphas),
            "values": list(self.values),
            "interpolation": f"linear in {name} between knots, constant beyond",
        }


def as_threshold(value: float | Threshold) -> Threshold:
    """A Threshold from a number (constant) or a Threshold."""
    return value if isinstance(value, Threshold) else Threshold.constant(float(value))


@nb.njit(cache=True, inline="always")
def threshold_at(tab, al):  # pragma: no cover - compiled
    """`Threshold.at` in compiled code; tab (K, 2) from `Threshold.table`."""
    k = tab.shape[0]
    if k == 1 or al <= tab[0, 0]:
        return tab[0, 1]
    if al >= tab[k - 1, 0]:
        return tab[k - 1, 1]
    i = 0
    while tab[i + 1, 0] < al:
        i += 1
    if al == tab[i + 1, 0]:
        return tab[i + 1, 1]
    slope = (tab[i + 1, 1] - tab[i, 1]) / (tab[i + 1, 0] - tab[i, 0])
    return slope * (al - tab[i, 0]) + tab[i, 1]  # np.interp's own arithmetic: the same bits as `Threshold.at`


def span_text(lo: float, hi: float, over: str = "") -> str:
    """A range of thresholds as text, 4 decimals: one number when both ends print alike (``0.2005``, never
    ``0.2005..0.2005``), else ``lo..hi`` followed by `over` (e.g. ``" over the turn"``)."""
    a, b = f"{lo:.4f}", f"{hi:.4f}"
    return a if a == b else f"{a}..{b}{over}"


def describe_threshold(thr, alphas: tuple[float, float] | None = None) -> str:
    """An ICN threshold as text: a number, or the range of a threshold over alpha (`rmp.maps.thresholds.Threshold`),
    over the alphas `alphas` (a turn) when given, else over all its knots."""
    if not hasattr(thr, "at"):
        return f"{float(thr):.4f}"
    values = tuple(getattr(thr, "values", ()))
    if alphas is not None:
        lo, hi = thr.span(*alphas)
        return span_text(lo, hi, " over the turn")
    return span_text(min(values), max(values), " over alpha") if values else str(thr)
