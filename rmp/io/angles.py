"""Angles as a user types them: radians by default, degrees with a ``deg`` suffix (``30deg``, ``-15 deg``, ``30°``).

Files keep radians (their headers and keys say so); messages and the app show degrees and say so.
"""

from __future__ import annotations

import math

from rmp.io.numbers import parse_number

SUFFIXES = ("deg", "°")  # what marks degrees at the end of an angle


def parse_angle(text: str) -> float:
    """An angle [rad] from ``"pi/6"`` (radians) or ``"30deg"`` (degrees); InvalidParameter names bad text."""
    src = str(text).strip()
    for suffix in SUFFIXES:
        if src.lower().endswith(suffix):
            return math.radians(parse_number(src[: -len(suffix)]))
    return parse_number(src)
