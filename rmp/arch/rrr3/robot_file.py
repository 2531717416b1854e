"""The [geometry] table of a 3RRR robot file (keys and defaults: `rmp.io.robot`)."""

from __future__ import annotations

import math
from collections.abc import Callable
from fractions import Fraction
from typing import Any, cast

from rmp.arch.rrr3.model import PAPER, Manipulator
from rmp.errors import InvalidParameter
from rmp.io.tomlvalues import angle_deg, fmt, length, one_or_three, triple

KEYS = frozenset({"base_radius", "platform_radius", "l1", "l2", "gamma_deg", "modes"})


def deg_to_rad(deg: float) -> float:
    """Degrees to radians, exactly n*pi/d when deg/180 is a simple fraction."""
    f = Fraction(deg / 180.0).limit_denominator(3600)
    if abs(float(f) - deg / 180.0) < 1e-15:
        return f.numerator * math.pi / f.denominator
    return math.radians(deg)


def geometry_from_table(g: dict[str, Any], where: Callable[[str], str]) -> Manipulator:
    """The geometry of a [geometry] table; `where(key)` names a key in messages."""
    pos = lambda w, v: length(w, v, positive=True)  # noqa: E731 - > 0 is checked below, naming the key
    a = pos(where("base_radius"), g.get("base_radius", PAPER.a))
    h = pos(where("platform_radius"), g.get("platform_radius", PAPER.h))
    l1 = one_or_three(where("l1"), g.get("l1", list(PAPER.l1)), pos)
    l2 = one_or_three(where("l2"), g.get("l2", list(PAPER.l2)), pos)
    for key, vals in (("base_radius", (a,)), ("platform_radius", (h,)), ("l1", l1), ("l2", l2)):
        if not all(v > 0 for v in vals):
            raise InvalidParameter(f"{where(key)} must be > 0 [m], got {vals if len(vals) > 1 else vals[0]}")
    gam = g.get("gamma_deg", [90.0, 330.0, 210.0])
    if not isinstance(gam, list) or len(gam) != 3:
        raise InvalidParameter(f"{where('gamma_deg')} must be three angles [deg], got {gam!r}")
    gamma = cast(tuple[float, float, float], tuple(deg_to_rad(angle_deg(where("gamma_deg"), x)) for x in gam))
    modes = g.get("modes", [-1, -1, -1])
    if not isinstance(modes, list) or len(modes) != 3 or any(isinstance(x, bool) or x not in (-1, 1) for x in modes):
        raise InvalidParameter(f"{where('modes')} must be three of -1 and +1, got {modes!r}")
    three_modes = cast(tuple[int, int, int], tuple(int(x) for x in modes))  # three: checked above
    return Manipulator(a=a, h=h, l1=l1, l2=l2, gamma=gamma, modes=three_modes)


def geometry_toml(m: Manipulator) -> list[str]:
    """The [geometry] lines of a robot file for m (round-trips through `geometry_from_table`)."""
    return [
        "[geometry]",
        f"base_radius = {fmt(m.a)}",
        f"platform_radius = {fmt(m.h)}",
        f"l1 = {triple(m.l1)}",
        f"l2 = {triple(m.l2)}",
        "gamma_deg = [" + ", ".join(fmt(round(math.degrees(g), 12)) for g in m.gamma) + "]",
        "modes = [" + ", ".join(str(x) for x in m.modes) + "]",
    ]
