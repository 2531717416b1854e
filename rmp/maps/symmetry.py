"""Rotational symmetry of a robot, as its architecture reports it (`Architecture.symmetry`).

A robot of rotation order n (the paper's 3RRR: n = 3, Sec. 3) has the same ICN and P_F at poses whose
(x, y) are rotated by 2 pi / n about O with alpha kept: the rotation maps its joints onto themselves with the
chains relabelled. n = 1 means no symmetry (a generic 3RPR); nothing here assumes one.
The fundamental sector is the polar-angle range [90 deg - 360/n deg, 90 deg) of (x, y) (for n = 3:
[-30 deg, 90 deg), which holds chain 1's axis).
"""

from __future__ import annotations

import math

import numpy as np

from rmp.arch import Geometry, symmetry
from rmp.arch.poses import as_poses
from rmp.errors import InvalidParameter


def rotation_order(m: Geometry, u=None) -> int:
    """The rotation order n of robot m with errors u (None: its architecture's default); 1: none."""
    return symmetry(m, u)


def sector(order: int) -> tuple[float, float]:
    """(start, width) [rad] of the fundamental sector of rotation order n."""
    width = 2.0 * math.pi / order
    return math.pi * (order - 4) / (2 * order), width  # 90 deg - width, written so that n = 3 gives -pi / 6 exactly


def rotate(poses: np.ndarray, turns: int | np.ndarray, order: int = 3) -> np.ndarray:
    """Rotate (x, y) by turns * 360/order degrees about O, alpha unchanged; poses (N, 3)."""
    poses = as_poses(poses)
    ang = sector(order)[1] * np.asarray(turns, dtype=float)
    c, s = np.cos(ang), np.sin(ang)
    x, y = poses[:, 0], poses[:, 1]
    return np.column_stack([c * x - s * y, s * x + c * y, poses[:, 2]])


def sector_turns(poses: np.ndarray, order: int = 3) -> np.ndarray:
    """Number of turns of 360/order degrees (0 .. order - 1) that bring each pose into the fundamental sector."""
    poses = as_poses(poses)
    start, width = sector(order)
    phi = np.arctan2(poses[:, 1], poses[:, 0])
    k = np.floor((phi - start) / width).astype(int) % order  # sector index of the pose
    return (-k) % order


def to_fundamental(m: Geometry, poses: np.ndarray) -> np.ndarray:
    """Equivalent poses in the fundamental sector of m's rotation order (same alpha), (N, 3).

    Raises:
        InvalidParameter: the robot has no rotational symmetry.
    """
    order = rotation_order(m)
    if order <= 1:
        raise InvalidParameter("the manipulator has no rotational symmetry (chains differ); no sector mapping")
    poses = as_poses(poses)
    start, width = sector(order)
    out = rotate(poses, sector_turns(poses, order), order)
    # the two boundary rays are equivalent: send both to the start ray, whatever the rounding
    phi = np.arctan2(out[:, 1], out[:, 0])
    upper = phi > start + width - 1e-9
    if upper.any():
        out[upper] = rotate(out[upper], order - 1, order)
    return out
