"""Drawing the Delta, in 3-D: joints, upper arms (actuated), forearms (passive; each the axis of its
parallelogram), the platform triangle, the base triangle.

`rmp.arch.drawing.Part` and `Mechanism` are written for the planar robots ((k, 2, 2) segments, (K, 2) joints); the
Delta's are the same objects with a third coordinate: `Part.segments` (k, 2, 3), ``joints()`` (9, 3),
``link_segments()`` (9, 2, 3), `base_edges` (3, 2, 3) and `platform_outline` (N, 3, 3) [m] (x, y, z; the base plane
z = 0). A viewer has to draw them in 3-D (``dim`` says 3). A chain that cannot close is collapsed onto its actuated
joint B_i (the 3RRR's convention) and `problem` names it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.arch.delta.model import Delta, inverse_kinematics, platform_points
from rmp.arch.drawing import Part, unclosed_chains
from rmp.arch.poses import as_poses

LINK_WIDTH = 0.008  # [m] as drawn


@dataclass(frozen=True)
class Mechanism3:
    """The Delta at one pose: B, E, P (3, 3) [m] (E NaN where chain i cannot close), reachable (3,) bool."""

    B: np.ndarray
    E: np.ndarray
    P: np.ndarray
    reachable: np.ndarray
    dim = 3  # the joints' and segments' coordinates: x, y, z

    @property
    def ok(self) -> bool:
        return bool(self.reachable.all())

    @property
    def drawn_E(self) -> np.ndarray:
        """E_i where chain i closes; B_i where it cannot (its arms collapse onto the actuated joint)."""
        return np.where(self.reachable[:, None], self.E, self.B)

    def joints(self) -> np.ndarray:
        """(9, 3): B_1..B_3, E_1..E_3 (as drawn), P_1..P_3."""
        return np.concatenate([self.B, self.drawn_E, self.P])

    def link_segments(self) -> np.ndarray:
        """(9, 2, 3): upper arms B-E, forearms E-P, platform edges P-P."""
        E = self.drawn_E
        upper = np.stack([self.B, E], axis=1)
        fore = np.stack([E, np.where(self.reachable[:, None], self.P, self.B)], axis=1)
        plat = np.stack([self.P, np.roll(self.P, -1, axis=0)], axis=1)
        return np.concatenate([upper, fore, plat])

    def parts(self) -> list[Part]:
        """Upper arms (actuated), forearms (passive), platform edges (segments (3, 2, 3) each)."""
        seg = self.link_segments()
        return [
            Part("upper arm", seg[0:3], LINK_WIDTH, "actuated"),
            Part("forearm", seg[3:6], LINK_WIDTH, "passive"),
            Part("platform", seg[6:9], LINK_WIDTH, "platform"),
        ]

    def joint_roles(self) -> list[str]:
        """The colour role of each of `joints()`: actuated joints, elbows, platform ends."""
        return ["base"] * 3 + ["actuated"] * 3 + ["platform"] * 3

    @property
    def problem(self) -> str | None:
        """Why the pose cannot be taken (the chains that cannot close), or None."""
        return unclosed_chains(self.reachable)


def mechanism(m: Delta, pose) -> Mechanism3:
    """The mechanism at one pose (x, y, z) [m]."""
    ik = inverse_kinematics(m, np.asarray(pose, float).reshape(1, 3))
    return Mechanism3(B=ik.B[0], E=ik.E[0], P=ik.P[0], reachable=ik.reachable[0])


def base_edges(m: Delta) -> np.ndarray:
    """(3, 2, 3) edges of the base triangle B_1 B_2 B_3 (z = 0) [m]."""
    return np.stack([m.base, np.roll(m.base, -1, axis=0)], axis=1)


def platform_outline(m: Delta, poses) -> np.ndarray:
    """(N, 3, 3): the forearms' platform ends P_1..P_3 at each pose (N, 3), a closed polygon in that order [m]."""
    return platform_points(m, as_poses(poses))
