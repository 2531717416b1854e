"""Hit-or-miss (Alg. 1) for the 3RRR: chain i closes iff |l_i1 - l_i2| <= |C_i - A_i| <= l_i1 + l_i2, with C_i at
radius h and angle alpha + gamma_i about the platform centre: the shared test `rmp.arch.hit_or_miss` (exact at
constant alpha, conservative by at most SAGITTA = 1 um when alpha changes).
"""

from __future__ import annotations

import numpy as np

from rmp.arch import hit_or_miss as shared
from rmp.arch.hit_or_miss import SAGITTA, Reach
from rmp.arch.rrr3.model import Manipulator

__all__ = ["SAGITTA", "constants", "reach", "segments_valid"]


def segments_valid(m: Manipulator, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """(K,) bool: the segment p0[k] -> p1[k] (both (K, 3); alpha linear between them) lies inside the workspace."""
    return shared.segments_valid(reach(m), p0, p1)


_CACHE: dict[Manipulator, tuple] = {}
_REACH: dict[Manipulator, Reach] = {}


def constants(m: Manipulator) -> tuple:
    """(base (3, 2), gamma (3,), (l1 - l2)^2, (l1 + l2)^2) for the compiled tests."""
    c = _CACHE.get(m)
    if c is None:
        l1, l2 = np.asarray(m.l1), np.asarray(m.l2)
        c = _CACHE[m] = (
            np.ascontiguousarray(m.base, float),
            np.asarray(m.gamma, float),
            (l1 - l2) ** 2,
            (l1 + l2) ** 2,
        )
    return c


def reach(m: Manipulator) -> Reach:
    """The chains' annuli as a `rmp.arch.hit_or_miss.Reach` (cached per geometry)."""
    r = _REACH.get(m)
    if r is None:
        base, gamma, r_in2, r_out2 = constants(m)
        r = _REACH[m] = shared.reach(base, float(m.h), gamma, np.sqrt(r_in2), np.sqrt(r_out2), r_in2, r_out2)
    return r
