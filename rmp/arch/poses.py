"""Poses (x, y, alpha) [m, m, rad]: validation and formatting shared by every architecture."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rmp.errors import InvalidPose

# The pose metric M of eq. (11): lengths in (x, y, alpha) weigh a turn of 1 rad as 1.8/pi m
M_DIAG = (1.0, 1.0, 1.8 / math.pi)


@dataclass(frozen=True)
class PoseCoordinate:
    """One coordinate of a pose, as the architecture declares it.

    Attributes:
        name: its name in flags, CSV columns and JSON keys ("x", "y", "alpha", "z").
        unit: "m" or "rad" (a "rad" coordinate also takes degrees with a ``deg`` suffix).
        symbol: how pictures and the app write it ("x", "α", "z").
    """

    name: str
    unit: str
    symbol: str

    def __post_init__(self) -> None:
        if self.unit not in ("m", "rad"):
            raise ValueError(f"pose coordinate unit must be m or rad, got {self.unit!r}")

    @property
    def angle(self) -> bool:
        """Whether the coordinate is an angle [rad]."""
        return self.unit == "rad"


X = PoseCoordinate("x", "m", "x")
Y = PoseCoordinate("y", "m", "y")
# the planar robots: (x, y, alpha) [m, m, rad]
PLANAR = (X, Y, PoseCoordinate("alpha", "rad", "α"))
# a translational spatial robot (the Delta): (x, y, z) [m, m, m]
SPATIAL = (X, Y, PoseCoordinate("z", "m", "z"))


def fmt_coordinate(value: float, coord: PoseCoordinate) -> str:
    """One value of a pose coordinate for messages: "alpha 0.5236 rad (30 deg)", "z -0.7000 m"."""
    if coord.angle:
        return f"{coord.name} {value:.6g} rad ({math.degrees(value):.4g} deg)"
    return f"{coord.name} {value:.6g} m"


def fmt_span(lo: float, hi: float, coord: PoseCoordinate) -> str:
    """A range of a pose coordinate for messages: "[-30, 30] deg", "[-0.9, -0.5] m"."""
    if coord.angle:
        return f"[{math.degrees(lo):.4g}, {math.degrees(hi):.4g}] deg"
    return f"[{lo:.4g}, {hi:.4g}] m"


TURN_TOLERANCE = 1e-12  # [rad] alphas closer than this are one orientation


def turns(alpha_start: float, alpha_goal: float) -> bool:
    """Whether a motion from alpha_start to alpha_goal [rad] turns the platform (beyond 1e-12 rad)."""
    return abs(float(alpha_goal) - float(alpha_start)) > TURN_TOLERANCE


MAX_COORDINATE = 1e3  # |x|, |y| [m] and |alpha| [rad]: far beyond any manipulator, and far below float overflow


def as_poses(poses: ArrayLike, *, name: str = "pose") -> np.ndarray:
    """Validate and return poses as a float64 array of shape (N, 3).

    Raises:
        InvalidPose: wrong shape, NaN or infinite values, or a value beyond `MAX_COORDINATE`.
    """
    arr = np.asarray(poses, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InvalidPose(f"{name} must have 3 values (x, y, alpha), got shape {np.shape(poses)}")
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        raise InvalidPose(f"{name} {arr[bad][0].tolist()} has a NaN or infinite value")
    far = (np.abs(arr) > MAX_COORDINATE).any(axis=1)
    if far.any():  # squares of 1e300 overflow inside the kinematics
        raise InvalidPose(f"{name} {arr[far][0].tolist()} is beyond {MAX_COORDINATE:g} (m for x and y, rad for alpha)")
    return arr


def fmt_pose(pose, coords: tuple[PoseCoordinate, PoseCoordinate, PoseCoordinate] = PLANAR) -> str:
    """A pose for messages: "(x, y) m, alpha A deg" (angles shown to users are in degrees); "(x, y, z) m" where the
    third coordinate (`coords`, the architecture's) is a length."""
    x, y, a = (float(v) for v in np.asarray(pose, float).reshape(3))
    if not coords[2].angle:
        return f"({x:.4f}, {y:.4f}, {a:.4f}) m"
    return f"({x:.4f}, {y:.4f}) m, alpha {math.degrees(a):.2f} deg"
