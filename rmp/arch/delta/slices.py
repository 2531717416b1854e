"""A Delta map's default z slices: spread over the depths below the base where the robot is well conditioned.

The working volume of a Delta is not a cylinder: off its axis the platform reaches far higher than on it, and the
ICN falls off towards the top and the bottom of the reach. The slices are therefore chosen from the geometry
alone (a map belongs to a geometry, whatever CICN is used with it): on a 61 x 61 grid over the reach radius at 60
depths from the base plane down to the reach radius, the largest nominal ICN of each depth; the slices are
`N_SLICES` depths evenly spaced from the shallowest to the deepest depth whose largest ICN is at least
`KEEP_FRACTION` of the largest ICN below the base (rounded to the mm). For the example robot that is -0.26 to
-1.06 m; a pose outside that z range is outside the map, and `rmp plan` says so in one line.
"""

from __future__ import annotations

import numpy as np

from rmp.arch.delta.kernels import nominal_icn
from rmp.arch.delta.model import Delta, reach_radius

N_SLICES = 7
KEEP_FRACTION = 0.5
GRID = 61
DEPTHS = 60


def depth_profile(m: Delta) -> tuple[np.ndarray, np.ndarray]:
    """(z (DEPTHS,) [m] from just below the base to the reach radius, the largest nominal ICN on each z plane)."""
    r = reach_radius(m)
    g = np.linspace(-r, r, GRID)
    x, y = (a.ravel() for a in np.meshgrid(g, g))
    z = -np.linspace(r / DEPTHS, r, DEPTHS)
    best = np.array([nominal_icn(m, np.column_stack([x, y, np.full_like(x, zk)])).max() for zk in z])
    return z, best


def map_slices(m: Delta) -> tuple[float, ...]:
    """A map's default z slices [m], top to bottom (see the module docstring); one slice at the best depth when
    fewer than two depths qualify, and the forearm's depth when no pose below the base closes every chain."""
    z, best = depth_profile(m)
    if best.max() <= 0.0:
        return (-round(float(m.lb.min()), 3),)
    keep = z[best >= KEEP_FRACTION * best.max()]
    top, bottom = float(keep.max()), float(keep.min())
    if top - bottom < 1e-3:
        return (round(float(z[np.argmax(best)]), 3),)
    return tuple(round(float(v), 3) for v in np.linspace(top, bottom, N_SLICES))
