"""The 3RPR's bodies for the collision model: the three legs A_i-B_i and the platform triangle B_1 B_2 B_3.

A leg is one capsule from A_i to B_i, whatever its extension (cylinder and rod together). Nominal geometry;
`bodies` (numpy) is the reference of the compiled `bodies_one`.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from rmp.arch.poses import as_poses
from rmp.arch.rpr3.model import Planar3RPR, platform_joints

N_LINKS = 3
LINK_NAMES = ("leg 1", "leg 2", "leg 3")


def bodies(m: Planar3RPR, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(legs (N, 3, 2, 2) [m]: A_i-B_i, platform (N, 3, 2) [m]: B_1..B_3) at poses (N, 3)."""
    B = platform_joints(m, as_poses(poses))
    A = np.broadcast_to(np.asarray(m.base, float)[None], B.shape)
    return np.stack([A, B], axis=2), B


@nb.njit(cache=True, inline="always")
def bodies_one(x, y, al, base, plat_frame, segs, plat):  # pragma: no cover - compiled
    """Fill segs (3, 2, 2) and plat (3, 2) for the pose (x, y, al); plat_frame (3, 2): c_i in the platform frame."""
    ca, sa = math.cos(al), math.sin(al)
    for i in range(3):
        bx = x + ca * plat_frame[i, 0] - sa * plat_frame[i, 1]
        by = y + sa * plat_frame[i, 0] + ca * plat_frame[i, 1]
        plat[i, 0], plat[i, 1] = bx, by
        segs[i, 0, 0], segs[i, 0, 1] = base[i, 0], base[i, 1]
        segs[i, 1, 0], segs[i, 1, 1] = bx, by
