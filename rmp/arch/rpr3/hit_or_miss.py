"""Hit-or-miss (Alg. 1) for the 3RPR: a segment is inside if every leg length |B_i - A_i| stays within the stroke
along it, B_i at radius |c_i| and angle alpha + gamma_i (gamma_i the polar angle of c_i) about the platform
centre: the shared test `rmp.arch.hit_or_miss` (exact at constant alpha, conservative by at most 1 um when
alpha turns).
"""

from __future__ import annotations

import numpy as np

from rmp.arch import hit_or_miss as shared
from rmp.arch.hit_or_miss import Reach
from rmp.arch.rpr3.model import Planar3RPR

_REACH: dict[Planar3RPR, Reach] = {}


def polar_platform(m: Planar3RPR) -> tuple[np.ndarray, np.ndarray]:
    """(|c_i| (3,) [m], gamma_i (3,) [rad]): the platform joints in polar form."""
    c = m.platform
    return np.hypot(c[:, 0], c[:, 1]), np.arctan2(c[:, 1], c[:, 0])


def reach(m: Planar3RPR) -> Reach:
    """The legs' strokes as a `rmp.arch.hit_or_miss.Reach` (cached per geometry)."""
    r = _REACH.get(m)
    if r is None:
        rad, g = polar_platform(m)
        lo, hi = float(m.stroke[0]), float(m.stroke[1])
        r = _REACH[m] = shared.reach(m.base, rad, g, lo, hi, lo * lo, hi * hi)
    return r


def segments_valid(m: Planar3RPR, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """(K,) bool: the segment p0[k] -> p1[k] (both (K, 3); alpha linear between them) lies inside the workspace."""
    return shared.segments_valid(reach(m), p0, p1)
