"""The graph planner's lattice fields, kept in memory and on disk (as the maps are, under `rmp.io.cache.cache_dir`).

- `field_for`: nominal ICN and P_bar_F (eq. 6) on a square lattice of one alpha, per robot, estimator, alpha
  and spacing. Building one costs ~0.3 s for the paper robot at 2.5 mm; a repeated ``rmp plan`` process reads
  it from ``<cache>/fields/`` instead (first-order estimator only: its constants are known by value; other
  estimators are kept in memory only).
- `clear_field`: which lattice nodes keep a clearance > 0 to the obstacles (`rmp.collision.clearance`), per robot
  geometry, link radius, obstacle set (its content hash), alpha and spacing.

A cached file holds exactly the arrays that were computed (float64, bool), so a plan from the cache is the same
bit for bit. An unwritable cache only costs the rebuild. The folder is held under its size cap, least recently used
out first (`rmp.io.cache`).
"""

from __future__ import annotations

import hashlib
import json
import math
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rmp.arch import Geometry, arch_of, nominal_icn, reach_radius
from rmp.collision.clearance import is_clear
from rmp.collision.obstacles import Obstacles
from rmp.io.cache import FIELDS
from rmp.reliability.estimator import p_bar_f

FIELD_CACHE_VERSION = 1  # bump when what a field holds, or how it is computed, changes


@dataclass(frozen=True)
class Field:
    """Nominal ICN and P_bar_F (eq. 6) on a square lattice: x (nx,), y (ny,), icn and p_f (ny, nx)."""

    x: np.ndarray
    y: np.ndarray
    icn: np.ndarray
    p_f: np.ndarray
    alpha: float

    @property
    def spacing(self) -> float:
        return float(self.x[1] - self.x[0])


_FIELDS: dict[tuple, Field] = {}
_CLEAR: dict[tuple, np.ndarray] = {}


def _estimator_key(estimator) -> tuple:
    u = getattr(estimator, "u", None)
    return (estimator.name, float(estimator.cicn), getattr(estimator, "m", None), u, id(estimator) if u is None else 0)


def _disk_key(kind: str, values: dict) -> Path | None:
    """The cache file of one field: <cache>/fields/<kind>-<sha256 of the values>.npz, or None without a cache
    (InvalidParameter if $RMP_CACHE_MAX_MB is bad)."""
    try:
        blob = json.dumps({"version": FIELD_CACHE_VERSION, **values}, sort_keys=True, default=repr).encode()
        return FIELDS.file(f"{kind}-{hashlib.sha256(blob).hexdigest()[:24]}.npz")
    except (OSError, RuntimeError):
        return None


def _load(path: Path | None, names: tuple[str, ...]) -> dict | None:
    """The arrays of a cached file (its use recorded for the size cap), or None: no file, a link, or one that is
    broken, foreign or deleted under this reader (then rebuilt and overwritten)."""
    if path is None or not FIELDS.hit(path):
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            got = {k: z[k] for k in names}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return None
    FIELDS.touch(path)
    return got


def _save(path: Path | None, **arrays) -> None:
    """Store the arrays (atomically, within the cache's size cap); an unwritable cache only costs a rebuild."""
    if path is not None:
        FIELDS.store(path, lambda tmp: np.savez(tmp, **arrays))


def _lattice_axis(m: Geometry, spacing: float) -> np.ndarray:
    n = int(math.ceil(reach_radius(m) / spacing))
    return np.arange(-n, n + 1) * spacing


def _lattice_poses(axis: np.ndarray, alpha: float) -> np.ndarray:
    X, Y = np.meshgrid(axis, axis)
    return np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, float(alpha))])


def _first_order_values(estimator) -> dict | None:
    """The first-order estimator's settings by value (what its P_bar_F depends on), or None for another one."""
    if estimator.name != "first-order" or getattr(estimator, "u", None) is None:
        return None
    return {
        "estimator": estimator.name,
        "cicn": float(estimator.cicn),
        "uncertainty": estimator.u.values(),
        "second_order_mean": bool(getattr(estimator, "second_order_mean", True)),
        "edge_samples": int(getattr(estimator, "edge_samples", 256)),
    }


def field_for(m: Geometry, estimator, alpha: float, spacing: float) -> Field:
    """The lattice field of one alpha (computed once per robot, estimator, alpha and spacing; cached on disk)."""
    key = (m, _estimator_key(estimator), round(float(alpha), 12), round(float(spacing), 12))
    f = _FIELDS.get(key)
    if f is None:
        axis = _lattice_axis(m, spacing)
        est = _first_order_values(estimator)
        path = (
            None
            if est is None
            else _disk_key(
                "icn",
                {
                    "architecture": arch_of(m).name,
                    "geometry": m.to_dict(),
                    **est,
                    "alpha": float(alpha).hex(),
                    "spacing": float(spacing).hex(),
                },
            )
        )
        got = _load(path, ("icn", "p_f"))
        if got is not None and got["icn"].shape == (len(axis), len(axis)):
            icn, p = got["icn"], got["p_f"]
        else:
            poses = _lattice_poses(axis, alpha)
            v = nominal_icn(m, poses)
            icn = v.reshape(len(axis), len(axis))
            p = p_bar_f(estimator, poses, v, estimator.cicn).reshape(icn.shape)
            _save(path, icn=icn, p_f=p)
        f = Field(x=axis, y=axis.copy(), icn=icn, p_f=p, alpha=float(alpha))
        if len(_FIELDS) > 32:
            _FIELDS.clear()
        _FIELDS[key] = f
    return f


def clear_field(m: Geometry, f: Field, obstacles: Obstacles, link_radius: float) -> np.ndarray:
    """(ny, nx) bool: the lattice nodes of f whose clearance to the obstacles is > 0 (cached on disk)."""
    key = (m, obstacles, float(link_radius), round(f.alpha, 12), round(f.spacing, 12), len(f.x))
    c = _CLEAR.get(key)
    if c is None:
        path = _disk_key(
            "clear",
            {
                "architecture": arch_of(m).name,
                "geometry": m.to_dict(),
                "link_radius": float(link_radius).hex(),
                "obstacles": obstacles.hash,
                "alpha": float(f.alpha).hex(),
                "spacing": f.spacing.hex(),
                "n": len(f.x),
            },
        )
        got = _load(path, ("clear",))
        if got is not None and got["clear"].shape == f.icn.shape:
            c = got["clear"]
        else:
            c = is_clear(m, _lattice_poses(f.x, f.alpha), obstacles, link_radius).reshape(f.icn.shape)
            _save(path, clear=c)
        if len(_CLEAR) > 32:
            _CLEAR.clear()
        _CLEAR[key] = c
    return c
