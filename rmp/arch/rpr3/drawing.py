"""Drawing the 3RPR: joints, each leg as its fixed part (the cylinder on A_i) and its sliding part (the rod to
B_i), the base outline and the platform outline.

A leg is drawn as an actuator whose cylinder has the retracted length stroke_min: the fixed part runs from A_i
along u_i for stroke_min, the sliding part from there to B_i (its length rho_i - stroke_min is the extension,
in [0, stroke_max - stroke_min] inside the workspace). `parts()` gives the app the cylinders (housing,
12 mm wide), the rods (actuated, 5 mm) and the platform. At a pose where a leg is outside its stroke the legs
are not drawn as actuators (a cylinder cannot shrink, a rod cannot leave it): each leg is a plain line
A_i -> B_i and the whole mechanism is in the warning role, and `problem` says which leg and why.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.arch.drawing import Part
from rmp.arch.poses import as_poses
from rmp.arch.rpr3.model import Planar3RPR, inverse_kinematics, platform_joints

CYLINDER_WIDTH, ROD_WIDTH, PLATFORM_WIDTH = 0.012, 0.005, 0.005  # [m] as drawn


@dataclass(frozen=True)
class Mechanism:
    """The 3RPR at one pose: A, B (3, 2) [m], leg lengths rho (3,) [m], stroke (min, max) [m], reachable (3,)."""

    A: np.ndarray
    B: np.ndarray
    rho: np.ndarray
    stroke: tuple[float, float]
    reachable: np.ndarray

    @property
    def ok(self) -> bool:
        return bool(self.reachable.all())

    @property
    def directions(self) -> np.ndarray:
        """u_i, (3, 2): unit vectors A_i -> B_i (x axis for a zero-length leg)."""
        d = self.B - self.A
        n = np.linalg.norm(d, axis=1, keepdims=True)
        return np.where(n > 0, d / np.where(n > 0, n, 1.0), np.array([1.0, 0.0]))

    @property
    def extension(self) -> np.ndarray:
        """rho_i - stroke_min, (3,) [m]: how far each rod is out of its cylinder (negative: below the stroke)."""
        return self.rho - self.stroke[0]

    def joints(self) -> np.ndarray:
        """(6, 2): A_1..A_3, B_1..B_3."""
        return np.concatenate([self.A, self.B])

    def fixed_parts(self) -> np.ndarray:
        """(3, 2, 2): each leg's cylinder, A_i -> A_i + stroke_min u_i (shorter when the leg is shorter)."""
        end = self.A + np.minimum(self.rho, self.stroke[0])[:, None] * self.directions
        return np.stack([self.A, end], axis=1)

    def sliding_parts(self) -> np.ndarray:
        """(3, 2, 2): each leg's rod out of its cylinder, from the cylinder's end to B_i."""
        return np.stack([self.fixed_parts()[:, 1], self.B], axis=1)

    def link_segments(self) -> np.ndarray:
        """(9, 2, 2): fixed parts, sliding parts, platform edges B-B."""
        plat = np.stack([self.B, np.roll(self.B, -1, axis=0)], axis=1)
        return np.concatenate([self.fixed_parts(), self.sliding_parts(), plat])

    def parts(self) -> list[Part]:
        """Cylinders (housing), rods (actuated), platform edges; outside the stroke, each leg as one line
        A_i -> B_i, the cylinders collapsed onto A_i, everything in the warning role."""
        plat = np.stack([self.B, np.roll(self.B, -1, axis=0)], axis=1)
        if self.ok:
            return [
                Part("cylinder", self.fixed_parts(), CYLINDER_WIDTH, "housing"),
                Part("rod", self.sliding_parts(), ROD_WIDTH, "actuated"),
                Part("platform", plat, PLATFORM_WIDTH, "platform"),
            ]
        return [
            Part("cylinder", np.stack([self.A, self.A], axis=1), CYLINDER_WIDTH, "warning"),
            Part("rod", np.stack([self.A, self.B], axis=1), ROD_WIDTH, "warning"),
            Part("platform", plat, PLATFORM_WIDTH, "warning"),
        ]

    def joint_roles(self) -> list[str]:
        """The colour role of each of `joints()`: base joints, platform joints (warning outside the stroke)."""
        return ["base"] * 3 + ["platform" if self.ok else "warning"] * 3

    @property
    def problem(self) -> str | None:
        """Which legs are outside the stroke and by how much, or None."""
        lo, hi = self.stroke
        bad = [
            f"leg {i + 1} is {r:.4f} m long, {'below' if r < lo else 'above'} its stroke [{lo:g}, {hi:g}] m"
            for i, r in enumerate(self.rho)
            if not self.reachable[i]
        ]
        return "; ".join(bad) or None


def mechanism(m: Planar3RPR, pose) -> Mechanism:
    """The mechanism at one pose (x, y, alpha)."""
    ik = inverse_kinematics(m, np.asarray(pose, float)[None])
    return Mechanism(A=ik.A[0], B=ik.B[0], rho=ik.theta[0], stroke=m.stroke, reachable=ik.reachable[0])


def base_edges(m: Planar3RPR) -> np.ndarray:
    """(3, 2, 2) edges of the fixed base triangle A_1 A_2 A_3."""
    return np.stack([m.base, np.roll(m.base, -1, axis=0)], axis=1)


def platform_outline(m: Planar3RPR, poses) -> np.ndarray:
    """(N, 3, 2): the platform joints B_1..B_3 at each pose (N, 3), a closed polygon in that order [m]."""
    return platform_joints(m, as_poses(poses))
