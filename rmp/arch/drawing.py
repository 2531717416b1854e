"""What an architecture's drawing of one pose gives a viewer: parts, joints and their colour roles.

An architecture's `mechanism(m, pose)` returns an object with
- ``parts()`` -> list of `Part`: line segments drawn with one width and one colour role each (always the same
  parts, in the same order, at every pose, so that a viewer keeps one node per part and only moves it);
- ``joints()`` (K, 2) [m] and ``joint_roles()`` (K roles): the joints drawn as dots;
- ``ok`` (every chain closes, every actuator is inside its range) and ``problem`` (None, or one line saying why
  the pose cannot be taken, for a status line).

The viewer (``rmp.app.scene_view``) maps the roles to colours and draws whatever the parts are; it knows no
architecture. An architecture decides how a pose it cannot take is shown (collapsed chains, or the whole
mechanism in the ``warning`` role).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

# colour roles: fixed base joints, actuated links or rods, passive links, actuator housings (cylinders), the
# moving platform, and a pose the mechanism cannot take
ROLES = ("base", "actuated", "passive", "housing", "platform", "warning")


@dataclass(frozen=True)
class Part:
    """One drawn part of a mechanism: `segments` (k, 2, 2) [m] as lines `width` [m] wide in colour `role`.

    `name` names the part's scene node (e.g. "proximal"): the same at every pose."""

    name: str
    segments: np.ndarray
    width: float
    role: str

    def __post_init__(self) -> None:
        if self.role not in ROLES:
            raise ValueError(f"unknown colour role {self.role!r} (known: {', '.join(ROLES)})")


def unclosed_chains(reachable: np.ndarray) -> str | None:
    """Why a pose cannot be taken, from which chains (3,) bool can close: "chains 1, 3 cannot close", or None."""
    bad = [str(i + 1) for i in np.flatnonzero(~np.asarray(reachable, bool))]
    return None if not bad else f"chain{'s' if len(bad) > 1 else ''} {', '.join(bad)} cannot close"


class Mechanism(Protocol):
    """An architecture's drawing of one pose (what its `mechanism(m, pose)` returns; see the module's text)."""

    @property
    def ok(self) -> bool: ...
    @property
    def problem(self) -> str | None: ...
    def parts(self) -> list[Part]: ...
    def joints(self) -> np.ndarray: ...
    def joint_roles(self) -> list[str]: ...
    def link_segments(self) -> np.ndarray: ...
