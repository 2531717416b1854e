"""Values of robot files: numbers and per-chain triples, read with messages that name the key, and written back."""

from __future__ import annotations

import json
import math
from typing import cast

from rmp.errors import InvalidParameter

MAX_LENGTH_M = 100.0  # [m] the largest length (or sigma, or coordinate) a robot file takes; beyond it a value is a
# unit mistake, and the workspace's computations overflow (l1 = 1e308 makes every pose NaN)
MIN_LENGTH_M = 1e-6  # [m] the smallest positive length (a micrometre); below it 1/length overflows the ICN
MAX_ANGLE_DEG = 3600.0  # [deg] ten turns: the largest angle a robot file takes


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


def length(where: str, v, positive: bool = False, limit: float = MAX_LENGTH_M) -> float:
    """A length [m] (or a coordinate, or a sigma): a finite number of magnitude at most `limit`; with
    `positive`, one that is > 0 is also at least `MIN_LENGTH_M` (whether it must be > 0 the caller says)."""
    x = number(where, v)
    if abs(x) > limit:
        raise InvalidParameter(
            f"{where} = {x:g} m is too large: at most {limit:g} m in magnitude (lengths are in metres)"
        )
    if positive and 0 < x < MIN_LENGTH_M:
        raise InvalidParameter(f"{where} = {x:g} m is too small: at least {MIN_LENGTH_M:g} m (lengths are in metres)")
    return x


def angle_deg(where: str, v) -> float:
    """An angle [deg]: a finite number of magnitude at most `MAX_ANGLE_DEG`."""
    x = number(where, v)
    if abs(x) > MAX_ANGLE_DEG:
        raise InvalidParameter(f"{where} = {x:g} deg is too large: at most {MAX_ANGLE_DEG:g} deg in magnitude")
    return x


def one_or_three(where: str, v, read=number) -> tuple[float, float, float]:
    """A number (all three chains) or a list of three numbers (chains 1..3), each read by `read(where, x)`."""
    if isinstance(v, list):
        if len(v) != 3:
            raise InvalidParameter(f"{where} must be a number or three numbers (chains 1..3), got {len(v)}")
        return cast(tuple[float, float, float], tuple(read(where, x) for x in v))  # three: checked above
    x = read(where, v)
    return (x, x, x)


def toml_string(text: str) -> str:
    """`text` as a TOML basic string that reads back as `text`: JSON's escapes (``\\"``, ``\\\\``, ``\\n``,
    ``\\u001b``) are TOML's too; characters beyond the BMP are written as they are (JSON's surrogate pairs
    ``\\ud83d\\ude00`` are not TOML), DEL as ``\\u007f`` (TOML takes no raw control character)."""
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def fmt(v) -> str:
    """A float as TOML writes it back exactly."""
    return repr(float(v))


def triple(t) -> str:
    """One number when the three chains agree, else a list."""
    return fmt(t[0]) if len(set(t)) == 1 else "[" + ", ".join(fmt(x) for x in t) + "]"
