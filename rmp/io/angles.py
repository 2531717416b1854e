"""Angles as a user types them: radians by default, degrees with a ``deg`` suffix (``30deg``, ``-15 deg``, ``30°``).

Files keep radians (their headers and keys say so); messages and the app show degrees and say so.
"""

from __future__ import annotations

import math

from rmp.errors import InvalidParameter
from rmp.io.numbers import parse_number
from rmp.io.quoting import quote

SUFFIXES = ("deg", "°")  # what marks degrees at the end of an angle


def parse_angle(text: str) -> float:
    """An angle [rad] from ``"pi/6"`` (radians) or ``"30deg"`` (degrees); InvalidParameter names bad text."""
    src = str(text).strip()
    for suffix in SUFFIXES:
        if src.lower().endswith(suffix):
            inner = src[: -len(suffix)].strip()
            try:
                return math.radians(parse_number(inner))
            except InvalidParameter as exc:  # the message quotes what the user typed, suffix included
                msg, q = str(exc), quote(inner)
                msg = msg.replace(q, quote(src), 1) if q in msg else f"{msg} (in {quote(src)})"
                hint = f" (degrees are a number, then {suffix}: 30{suffix})" if msg.startswith("not a number") else ""
                raise InvalidParameter(msg + hint) from None
    return parse_number(src)
