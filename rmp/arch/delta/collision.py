"""The Delta's bodies for the collision model, in 3-D: six link capsules' axes and the platform triangle.

Links: the upper arms B_i-E_i and the forearms E_i-P_i (each forearm one capsule on the axis of its parallelogram),
the elbows E_i elbow out (as `model.inverse_kinematics`); the platform is the triangle P_1 P_2 P_3. A chain that
cannot close is collapsed onto B_i (as the 3RRR's): such a pose is outside the workspace anyway. Nominal geometry;
`bodies` (numpy) is the reference of the compiled `bodies_one`.

Shapes differ from the planar robots': links (N, 6, 2, 3), platform (N, 3, 3) [m] (x, y, z), and the compiled
``new_bodies`` gives ((6, 2, 3), (3, 3)) arrays.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from rmp.arch.delta.model import Delta, inverse_kinematics

N_LINKS = 6
LINK_NAMES = ("upper arm 1", "upper arm 2", "upper arm 3", "forearm 1", "forearm 2", "forearm 3")


def bodies(m: Delta, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(links (N, 6, 2, 3) [m]: B_i-E_i then E_i-P_i, platform (N, 3, 3) [m]: P_1..P_3) at poses (N, 3)."""
    ik = inverse_kinematics(m, poses)
    ok = ik.reachable[..., None]
    E = np.where(ok, ik.E, ik.B)
    P_end = np.where(ok, ik.P, ik.B)
    links = np.concatenate([np.stack([ik.B, E], axis=2), np.stack([E, P_end], axis=2)], axis=1)
    return links, ik.P


@nb.njit(cache=True, inline="always")
def bodies_one(x, y, z, cphi, sphi, rb, rp, k, inv2la, la, segs, plat):  # pragma: no cover - compiled
    """Fill segs (6, 2, 3) and plat (3, 3) for the pose (x, y, z); rb, rp: R, r [m]; k, inv2la, la: (3, 1) as the
    nominal `kernels.LinkSamples`."""
    for i in range(3):
        c, s = cphi[i], sphi[i]
        bx, by = rb * c, rb * s
        px, py = x + rp * c, y + rp * s
        plat[i, 0], plat[i, 1], plat[i, 2] = px, py, z
        a = x * c + y * s + rp - rb
        b = -x * s + y * c
        w = -z
        rho2 = a * a + w * w
        kk = (a * a + b * b + z * z + k[i, 0]) * inv2la[i, 0]
        s2 = rho2 - kk * kk
        segs[i, 0, 0], segs[i, 0, 1], segs[i, 0, 2] = bx, by, 0.0
        if s2 >= 0.0 and rho2 > 0.0:
            sq = math.sqrt(s2)
            sg = 1.0 if w >= 0.0 else -1.0
            ct = (a * kk + sg * w * sq) / rho2
            st = (w * kk - sg * a * sq) / rho2
            ex = bx + la[i, 0] * ct * c
            ey = by + la[i, 0] * ct * s
            ez = -la[i, 0] * st
            qx, qy, qz = px, py, z
        else:
            ex, ey, ez = bx, by, 0.0
            qx, qy, qz = bx, by, 0.0
        segs[i, 1, 0], segs[i, 1, 1], segs[i, 1, 2] = ex, ey, ez
        segs[3 + i, 0, 0], segs[3 + i, 0, 1], segs[3 + i, 0, 2] = ex, ey, ez
        segs[3 + i, 1, 0], segs[3 + i, 1, 1], segs[3 + i, 1, 2] = qx, qy, qz
