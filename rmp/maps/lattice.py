"""A hexagonal lattice that 60-degree rotations (hence 120 and 180) map onto itself, exactly, in integer indices.

Node (i, j) sits at r_s (i e1 + j e2) with e1 = (1, 0), e2 = (1/2, sqrt(3)/2): every node's six
neighbours are r_s away (the paper's "minimum distance between grid cells"). A rotation by
+60 degrees about O maps node (i, j) to node (-j, i + j), and by +120 degrees to (-i - j, i), so
symmetric equivalents of a node are nodes too and their values can be copied, not interpolated.
"""

from __future__ import annotations

import math

import numpy as np

from rmp.errors import InvalidParameter


def hex_lattice(resolution: float, radius: float) -> np.ndarray:
    """Integer indices (M, 2) of the lattice nodes within `radius` [m] of O, spacing `resolution` [m]."""
    if not (math.isfinite(resolution) and resolution > 0):
        raise InvalidParameter(f"resolution must be > 0 [m], got {resolution}")
    n = int(math.ceil(2 * radius / resolution)) + 2
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    ij = np.column_stack([i.ravel(), j.ravel()])
    xy = lattice_xy(ij, resolution)
    return ij[np.hypot(xy[:, 0], xy[:, 1]) <= radius]


def lattice_xy(ij: np.ndarray, resolution: float) -> np.ndarray:
    """Positions (M, 2) [m] of lattice nodes (M, 2)."""
    i, j = ij[:, 0].astype(float), ij[:, 1].astype(float)
    return resolution * np.column_stack([i + 0.5 * j, (math.sqrt(3) / 2) * j])


def rotate_ij(ij: np.ndarray, turns: int = 1) -> np.ndarray:
    """Indices of the nodes rotated by turns * 120 degrees."""
    out = np.asarray(ij)
    for _ in range(turns % 3):
        out = np.column_stack([-out[:, 0] - out[:, 1], out[:, 0]])
    return out


def rotate_ij_60(ij: np.ndarray, turns: int = 1) -> np.ndarray:
    """Indices of the nodes rotated by turns * 60 degrees."""
    out = np.asarray(ij)
    for _ in range(turns % 6):
        out = np.column_stack([-out[:, 1], out[:, 0] + out[:, 1]])
    return out


def orbit_representatives(ij: np.ndarray, order: int = 3) -> np.ndarray:
    """For each node, the row index of its orbit's representative under rotations by 360/order degrees (order
    2, 3 or 6): the lexicographically smallest of the rotated indices, which is itself in the lattice; (M,)."""
    if order not in (2, 3, 6):
        raise InvalidParameter(f"the hexagonal lattice has no {order}-fold rotation; use 2, 3 or 6")
    index = {tuple(p): k for k, p in enumerate(ij.tolist())}
    rot = np.stack([rotate_ij_60(ij, k * (6 // order)) for k in range(order)], axis=0)  # (order, M, 2)
    key = rot[..., 0] * 10_000_000 + rot[..., 1]
    best = rot[np.argmin(key, axis=0), np.arange(ij.shape[0])]
    return np.array([index[tuple(p)] for p in best.tolist()])


def triangles(ij: np.ndarray) -> np.ndarray:
    """Triangles (T, 3) of row indices tiling the lattice (both orientations)."""
    index = {tuple(p): k for k, p in enumerate(ij.tolist())}
    tri = []
    for (i, j), k in index.items():
        a, b, c = index.get((i + 1, j)), index.get((i, j + 1)), index.get((i + 1, j + 1))
        if a is not None and b is not None:
            tri.append((k, a, b))
            if c is not None:
                tri.append((a, c, b))
    return np.asarray(tri, dtype=np.int64).reshape(-1, 3)
