"""The [geometry] table of a Delta robot file.

```toml
name = "industrial delta"
architecture = "delta"
[geometry]
base_radius = 0.2                  # R [m]: the actuated joints B_i on this circle, base plane z = 0
platform_radius = 0.05             # r [m]: the forearms' platform ends on this circle about the platform centre
upper_arm = 0.35                   # L_A [m]: a number, or three (chains 1..3)
forearm = 0.8                      # L_B [m]: a number or three
chain_angles_deg = [0, 120, 240]   # phi_i [deg], the chains' directions about z
[uncertainty]                      # standard deviations of independent normal errors
sigma_upper_arm = 0.0002           # [m], a number or three
sigma_forearm = 0.0002             # [m], a number or three
sigma_base_joint = 0.0             # [m], isotropic x, y, z error of each actuated joint B_i
sigma_platform_joint = 0.0         # [m], isotropic x, y, z error of each forearm's platform end
[failure]
cicn = 0.2
```
Every key defaults to the values above (`rmp.arch.delta.model.DEFAULT`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, cast

from rmp.arch.delta.model import DEFAULT, Delta, axis_depths
from rmp.errors import InvalidParameter
from rmp.io.tomlvalues import angle_deg, fmt, length, one_or_three, triple

KEYS = frozenset({"base_radius", "platform_radius", "upper_arm", "forearm", "chain_angles_deg"})


def geometry_from_table(g: dict[str, Any], where: Callable[[str], str]) -> Delta:
    """The geometry of a [geometry] table; `where(key)` names a key in messages."""
    radii = {}
    for key in ("base_radius", "platform_radius"):
        v = length(where(key), g.get(key, getattr(DEFAULT, key)), positive=True)
        if v < 0:
            raise InvalidParameter(f"{where(key)} must be >= 0 [m], got {v}")
        radii[key] = v
    pos = lambda w, v: length(w, v, positive=True)  # noqa: E731 - > 0 is checked below, naming the key
    arms = {k: one_or_three(where(k), g.get(k, list(getattr(DEFAULT, k))), pos) for k in ("upper_arm", "forearm")}
    for key, vals in arms.items():
        if not all(v > 0 for v in vals):
            raise InvalidParameter(f"{where(key)} must be > 0 [m], got {vals if len(set(vals)) > 1 else vals[0]}")
    ang = g.get("chain_angles_deg", list(DEFAULT.chain_angles_deg))
    if not isinstance(ang, list) or len(ang) != 3:
        raise InvalidParameter(f"{where('chain_angles_deg')} must be three angles [deg], got {ang!r}")
    phi = cast(tuple[float, float, float], tuple(angle_deg(where("chain_angles_deg"), x) for x in ang))
    wrapped = sorted(p % 360.0 for p in phi)
    gaps = [wrapped[1] - wrapped[0], wrapped[2] - wrapped[1], wrapped[0] + 360.0 - wrapped[2]]
    if min(gaps) < 1e-9:
        raise InvalidParameter(f"{where('chain_angles_deg')} must be three distinct directions, got {list(phi)}")
    return Delta(
        base_radius=radii["base_radius"],
        platform_radius=radii["platform_radius"],
        upper_arm=arms["upper_arm"],
        forearm=arms["forearm"],
        chain_angles_deg=phi,
    )


def geometry_toml(m: Delta) -> list[str]:
    """The [geometry] lines of a robot file for m (round-trips through `geometry_from_table`)."""
    return [
        "[geometry]",
        f"base_radius = {fmt(m.base_radius)}",
        f"platform_radius = {fmt(m.platform_radius)}",
        f"upper_arm = {triple(m.upper_arm)}",
        f"forearm = {triple(m.forearm)}",
        "chain_angles_deg = [" + ", ".join(fmt(p) for p in m.chain_angles_deg) + "]",
    ]


def design_warnings(m: Delta) -> list[str]:
    """Legal but doubtful designs, one line each."""
    out = []
    if any(m.platform_radius >= m.base_radius + la for la in m.upper_arm):
        out.append(
            "[geometry] platform_radius >= base_radius + upper_arm: the forearms' platform ends lie outside the "
            "elbows' reach about the axis and the forearms slant inwards; check platform_radius"
        )
    if any(lb <= la for la, lb in zip(m.upper_arm, m.forearm)):
        out.append(
            "[geometry] a forearm is not longer than its upper arm: unusual for a Delta (the forearms fold back "
            "under the upper arms near the base); check forearm"
        )
    if axis_depths(m) is None:
        out.append(
            "[geometry] no pose below the base on its axis (x = y = 0, z < 0) closes every chain: the forearms "
            "cannot reach below the base there; check forearm and upper_arm"
        )
    if not _spread(m):
        out.append(
            "[geometry] the chains all lie within half a turn of each other: the platform's horizontal stiffness is "
            "poor on one side; check chain_angles_deg"
        )
    return out


def _spread(m: Delta) -> bool:
    """True when no half-plane through the axis holds all three chains (every gap between them < 180 deg)."""
    w = sorted(p % 360.0 for p in m.chain_angles_deg)
    return max(w[1] - w[0], w[2] - w[1], w[0] + 360.0 - w[2]) < 180.0
