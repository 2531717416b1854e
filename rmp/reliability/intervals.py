"""Exact binomial (Clopper-Pearson) intervals for Monte Carlo failure probabilities, and how they are shown.

A Monte Carlo P_F is k failures among n drawn robots. Its 95 % interval is the Clopper-Pearson interval
[B(0.025; k, n - k + 1), B(0.975; k + 1, n - k)] (B: the beta distribution's quantile): exact, so it covers
the true P_F in at least 95 % of repetitions. Zero failures give [0, 1 - 0.025^(1/n)] (about 3.7 / n), which
is shown as a bound, "< 9.2e-5 (95 %)", never as "0 %".
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike
from scipy.special import betaincinv  # the beta quantile; scipy.stats (0.7 s to import) is not needed

from rmp.errors import InvalidParameter

LEVEL = 0.95


def clopper_pearson(k: ArrayLike, n: ArrayLike, level: float = LEVEL) -> np.ndarray:
    """Exact two-sided interval of a binomial proportion: k failures (any shape) of n trials -> (..., 2) [lo, hi]."""
    k = np.asarray(k, float)
    n = np.broadcast_to(np.asarray(n, float), k.shape)
    if np.any(n <= 0) or np.any(k < 0) or np.any(k > n):
        raise InvalidParameter(f"a binomial interval needs 0 <= k <= n and n > 0, got k = {k}, n = {n}")
    a = (1.0 - level) / 2.0
    with np.errstate(invalid="ignore"):
        lo = np.where(k > 0, betaincinv(np.maximum(k, 1e-300), n - k + 1, a), 0.0)
        hi = np.where(k < n, betaincinv(k + 1, np.maximum(n - k, 1e-300), 1.0 - a), 1.0)
    return np.stack([lo, hi], axis=-1)


def count_of(p: ArrayLike, n: ArrayLike) -> np.ndarray:
    """The failure count k behind a Monte Carlo fraction p = k / n (rounded: p was computed as k / n)."""
    return np.rint(np.asarray(p, float) * np.asarray(n, float))


def ci95(p: ArrayLike, n: ArrayLike) -> list:
    """`clopper_pearson` of the fraction p of n (a float or an array) as plain lists, what ``p_f_ci95`` holds."""
    return clopper_pearson(count_of(p, n), n).tolist()


def ci95_or_one(p: ArrayLike, n: ArrayLike, forced: ArrayLike) -> list:
    """Per point: the interval of p of n, or [1, 1] where `forced` (eq. 6 set P_F = 1: no estimate)."""
    iv = clopper_pearson(count_of(p, n), n)
    iv[np.asarray(forced, bool)] = 1.0
    return iv.tolist()


def _g(v: float, digits: int, sci: bool) -> str:
    if v == 0:
        return "0"
    if sci:
        return f"{v:.{digits - 1}e}".replace("e-0", "e-")
    return np.format_float_positional(v, precision=digits, unique=False, fractional=False, trim="-")


def fmt_p(p: float, interval: Iterable[float], *, percent: bool = False, digits: int = 2) -> str:
    """A P_F with its interval: "1.3e-4 [4.1e-5, 3.1e-4]"; a zero count as its bound, "< 9.2e-5 (95 %)".

    percent: write values in % ("0.013 % [0.0041, 0.031]", "< 0.0092 % (95 %)").
    """
    lo, hi = (float(v) for v in interval)
    s = 100.0 if percent else 1.0
    unit = " %" if percent else ""
    if not math.isfinite(p):
        return "n/a"
    if p == 0.0 and lo == 0.0:
        return f"< {_g(s * hi, digits, not percent and hi < 1e-2)}{unit} (95 %)"
    sci = not percent and max(p, hi) < 1e-2  # one notation for the value and its ends (never in %)
    return f"{_g(s * p, digits, sci)}{unit} [{_g(s * lo, digits, sci)}, {_g(s * hi, digits, sci)}]"


def fmt_p_exact(p: float, interval: Iterable[float], *, percent: bool = False) -> str:
    """`fmt_p` followed by "(exact 95 % interval)", except for a zero count's bound, which says "(95 %)" already."""
    text = fmt_p(p, interval, percent=percent)
    return text if text.endswith("(95 %)") else f"{text} (exact 95 % interval)"


def upper_bound_zero(n: int, level: float = LEVEL) -> float:
    """The one-sided-as-two-sided upper end of the interval of 0 failures in n: 1 - ((1 - level) / 2)^(1 / n)."""
    return float(1.0 - ((1.0 - level) / 2.0) ** (1.0 / n))
