"""Values of robot files: numbers and per-chain triples, read with messages that name the key, and written back."""

from __future__ import annotations

import math
from typing import cast

from rmp.errors import InvalidParameter


def number(where: str, v) -> float:
    """A finite number from a TOML value; InvalidParameter names `where`."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InvalidParameter(f"{where} must be a number, got {v!r}")
    try:
        v = float(v)
    except OverflowError:  # an integer of hundreds of digits
        raise InvalidParameter(f"{where} is too large, got an integer of {len(str(abs(v)))} digits") from None
    if not math.isfinite(v):
        raise InvalidParameter(f"{where} must be finite, got {v}")
    return v


def one_or_three(where: str, v) -> tuple[float, float, float]:
    """A number (all three chains) or a list of three numbers (chains 1..3)."""
    if isinstance(v, list):
        if len(v) != 3:
            raise InvalidParameter(f"{where} must be a number or three numbers (chains 1..3), got {len(v)}")
        return cast(tuple[float, float, float], tuple(number(where, x) for x in v))  # three: checked above
    x = number(where, v)
    return (x, x, x)


def fmt(v) -> str:
    """A float as TOML writes it back exactly."""
    return repr(float(v))


def triple(t) -> str:
    """One number when the three chains agree, else a list."""
    return fmt(t[0]) if len(set(t)) == 1 else "[" + ", ".join(fmt(x) for x in t) + "]"
