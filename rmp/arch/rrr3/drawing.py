"""Drawing the 3RRR: joint positions and link segments at a pose (as `rmp.arch.drawing` parts: proximal links
actuated, distal links passive, the platform), the base triangle, the platform outline."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.arch.drawing import Part, unclosed_chains
from rmp.arch.poses import as_poses
from rmp.arch.rrr3.model import Manipulator, inverse_kinematics, platform_joints

LINK_WIDTH = 0.005  # [m] the drawn links


@dataclass(frozen=True)
class Mechanism:
    """Joint positions (3, 2) [m] of each kind and whether each chain closes."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    reachable: np.ndarray  # (3,) bool

    @property
    def ok(self) -> bool:
        return bool(self.reachable.all())

    @property
    def drawn_B(self) -> np.ndarray:
        """B_i where chain i closes; A_i where it cannot (its links then collapse onto the base joint)."""
        return np.where(self.reachable[:, None], self.B, self.A)

    def joints(self) -> np.ndarray:
        """(9, 2): A_1..A_3, B_1..B_3 (as drawn), C_1..C_3."""
        return np.concatenate([self.A, self.drawn_B, self.C])

    def link_segments(self) -> np.ndarray:
        """(9, 2, 2): proximal links A-B, distal links B-C, platform edges C-C. A chain that cannot close is
        drawn as collapsed onto A_i, so it shows as missing."""
        B = self.drawn_B
        prox = np.stack([self.A, B], axis=1)
        dist = np.stack([B, np.where(self.reachable[:, None], self.C, self.A)], axis=1)
        plat = np.stack([self.C, np.roll(self.C, -1, axis=0)], axis=1)
        return np.concatenate([prox, dist, plat])

    def parts(self) -> list[Part]:
        """Proximal links (actuated), distal links (passive), platform edges; 5 mm lines. A chain that cannot
        close is collapsed onto its base joint (`link_segments`)."""
        seg = self.link_segments()
        return [
            Part("proximal", seg[0:3], LINK_WIDTH, "actuated"),
            Part("distal", seg[3:6], LINK_WIDTH, "passive"),
            Part("platform", seg[6:9], LINK_WIDTH, "platform"),
        ]

    def joint_roles(self) -> list[str]:
        """The colour role of each of `joints()`: base joints, the actuated links' ends, the platform joints."""
        return ["base"] * 3 + ["actuated"] * 3 + ["platform"] * 3

    @property
    def problem(self) -> str | None:
        """Why the pose cannot be taken (the chains that cannot close), or None."""
        return unclosed_chains(self.reachable)


def mechanism(m: Manipulator, pose) -> Mechanism:
    """The mechanism at one pose (x, y, alpha)."""
    ik = inverse_kinematics(m, np.asarray(pose, float)[None])
    return Mechanism(A=ik.A[0], B=ik.B[0], C=ik.C[0], reachable=ik.reachable[0])


def base_edges(m: Manipulator) -> np.ndarray:
    """(3, 2, 2) edges of the fixed base triangle A_1 A_2 A_3."""
    return np.stack([m.base, np.roll(m.base, -1, axis=0)], axis=1)


def platform_outline(m: Manipulator, poses) -> np.ndarray:
    """(N, 3, 2): the platform's joints C_1..C_3 at each pose (N, 3), a closed polygon in that order [m]."""
    return platform_joints(m, as_poses(poses))
