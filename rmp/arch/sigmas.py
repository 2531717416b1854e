"""Checks shared by the architectures' uncertainty records: a per-chain standard deviation, a joint's."""

from __future__ import annotations

import math
import numbers
from typing import Any

from rmp.errors import InvalidParameter


def chain_sigmas(name: str, value: Any) -> tuple[float, float, float]:
    """`value` (one number, or three: chains 1..3) as three standard deviations [m]; InvalidParameter naming `name`
    unless they are three finite values >= 0."""
    v = (float(value),) * 3 if isinstance(value, (int, float)) else tuple(float(x) for x in value)
    if len(v) != 3 or not all(math.isfinite(x) and x >= 0 for x in v):
        raise InvalidParameter(f"{name} must be 3 finite values >= 0 [m], got {v}")
    return v[0], v[1], v[2]


def joint_sigma(name: str, value: Any) -> float:
    """`value` as one standard deviation [m] of a joint position; InvalidParameter naming `name` unless it is a
    finite real number >= 0 (a bool is not one)."""
    v = float(value) if isinstance(value, numbers.Real) and not isinstance(value, bool) else math.nan
    if not (math.isfinite(v) and v >= 0):
        raise InvalidParameter(f"{name} must be a finite value >= 0 [m], got {value!r}")
    return v
