"""The 3RRR's bodies for the collision model: six link capsules' axes and the platform triangle.

Links: the proximal links A_i-B_i and the distal links B_i-C_i, the elbows B_i from the working mode (eq. 18,
as `model.inverse_kinematics`); the platform is the triangle C_1 C_2 C_3. A chain that cannot close is drawn
collapsed onto A_i (as `drawing.Mechanism.drawn_B`): such a pose is outside the workspace anyway. Nominal
geometry; `bodies` (numpy) is the reference of the compiled `bodies_one`.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from rmp.arch.rrr3.model import Manipulator, inverse_kinematics

N_LINKS = 6
LINK_NAMES = (
    "proximal link 1",
    "proximal link 2",
    "proximal link 3",
    "distal link 1",
    "distal link 2",
    "distal link 3",
)


def bodies(m: Manipulator, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(links (N, 6, 2, 2) [m]: A_i-B_i then B_i-C_i, platform (N, 3, 2) [m]: C_1..C_3) at poses (N, 3)."""
    ik = inverse_kinematics(m, poses)
    ok = ik.reachable[..., None]
    B = np.where(ok, ik.B, ik.A)
    C_end = np.where(ok, ik.C, ik.A)
    links = np.concatenate([np.stack([ik.A, B], axis=2), np.stack([B, C_end], axis=2)], axis=1)
    return links, ik.C


@nb.njit(cache=True, inline="always")
def bodies_one(x, y, al, base, gamma, h, k, inv2l1, l1, modes, segs, plat):  # pragma: no cover - compiled
    """Fill segs (6, 2, 2) and plat (3, 2) for the pose (x, y, al); k, inv2l1, l1 as `Kin` ((3, 1) each)."""
    for i in range(3):
        cx = x + h * math.cos(al + gamma[i])
        cy = y + h * math.sin(al + gamma[i])
        plat[i, 0] = cx
        plat[i, 1] = cy
        ax, ay = base[i, 0], base[i, 1]
        dx, dy = cx - ax, cy - ay
        d = math.sqrt(dx * dx + dy * dy)
        L1 = l1[i, 0]
        L2sq = L1 * L1 - k[i, 0]
        L2 = math.sqrt(L2sq) if L2sq > 0.0 else 0.0
        segs[i, 0, 0], segs[i, 0, 1] = ax, ay
        segs[3 + i, 1, 0], segs[3 + i, 1, 1] = cx, cy
        if d >= abs(L1 - L2) and d <= L1 + L2 and d > 0.0:
            c = -(d * d + k[i, 0]) * inv2l1[i, 0] / d
            c = min(1.0, max(-1.0, c))
            th = math.atan2(-dy, -dx) - modes[i] * math.acos(c)
            bx, by = ax + L1 * math.cos(th), ay + L1 * math.sin(th)
        else:
            bx, by = ax, ay
            segs[3 + i, 1, 0], segs[3 + i, 1, 1] = ax, ay
        segs[i, 1, 0], segs[i, 1, 1] = bx, by
        segs[3 + i, 0, 0], segs[3 + i, 0, 1] = bx, by
