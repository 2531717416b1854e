"""Three-fold rotational symmetry of a symmetric 3RRR (Sec. 3).

Rotating the platform centre by 120 degrees about O and keeping alpha maps the set of
platform joints C_i onto itself with the chains relabelled, so ICN and P_F are unchanged.
The fundamental sector is the polar-angle range [-30 deg, 90 deg) of (x, y).
"""

from __future__ import annotations

import math

import numpy as np

from rmp.errors import InvalidParameter
from rmp.arch import Geometry, arch_of
from rmp.poses import as_poses

SECTOR = 2.0 * math.pi / 3.0
SECTOR_START = -math.pi / 6.0  # sector [-30 deg, 90 deg): the fundamental sector holds chain 1's axis


def three_fold(m: Geometry) -> bool:
    """True when m's architecture has three-fold symmetry and this geometry has it."""
    a = arch_of(m)
    return a.symmetry_order == 3 and bool(a.is_symmetric(m))


def rotate(poses: np.ndarray, turns: int | np.ndarray) -> np.ndarray:
    """Rotate (x, y) by turns * 120 degrees about O, alpha unchanged; poses (N, 3)."""
    poses = as_poses(poses)
    ang = SECTOR * np.asarray(turns, dtype=float)
    c, s = np.cos(ang), np.sin(ang)
    x, y = poses[:, 0], poses[:, 1]
    return np.column_stack([c * x - s * y, s * x + c * y, poses[:, 2]])


def sector_turns(poses: np.ndarray) -> np.ndarray:
    """Number of 120-degree turns (0, 1, 2) that bring each pose into the fundamental sector."""
    poses = as_poses(poses)
    phi = np.arctan2(poses[:, 1], poses[:, 0])
    k = np.floor((phi - SECTOR_START) / SECTOR).astype(int) % 3  # sector index of the pose
    return (-k) % 3


def to_fundamental(m: Geometry, poses: np.ndarray) -> np.ndarray:
    """Equivalent poses in the fundamental sector (same alpha), (N, 3).

    Raises:
        InvalidParameter: the manipulator is not three-fold symmetric.
    """
    if not three_fold(m):
        raise InvalidParameter("the manipulator is not three-fold symmetric (chains differ); no sector mapping")
    poses = as_poses(poses)
    out = rotate(poses, sector_turns(poses))
    # the two boundary rays (-30 and 90 deg) are equivalent: send both to -30 deg, whatever the rounding
    phi = np.arctan2(out[:, 1], out[:, 0])
    upper = phi > SECTOR_START + SECTOR - 1e-9
    if upper.any():
        out[upper] = rotate(out[upper], 2)  # 90 deg - 120 deg = -30 deg
    return out
