"""A spatial work cell's fixtures: spheres and boxes in the base frame [m] (x, y, z, z up), for a spatial robot.

```toml
[[sphere]]
center = [0.3, 0.0, -0.9]      # [m]
radius = 0.05                  # [m], > 0

[[box]]                        # a conveyor
center = [0.0, 0.0, -1.15]     # [m] the box's centre
size = [1.2, 0.3, 0.1]         # [m] edge lengths along its own x, y, z, each > 0
rotation_deg = 30              # optional [deg], about the z axis through the centre (0: edges along x, y, z)
```

The entries are read here (`sphere_of`, `box_of`, named ``sphere 1``, ``box 2`` in messages, as the planar
``circle 1``); `rmp.collision.obstacles.Obstacles` holds them beside the planar circles and polygons, and one file
holds one kind or the other (a planar file for a spatial robot, or the reverse, is refused in one line by
`rmp.collision.clearance.check_fits`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from rmp.errors import InvalidParameter
from rmp.io.tomlvalues import angle_deg, length

MAX_COORDINATE_M = 1e3  # as the planar entries' (rmp.collision.obstacles.MAX_COORDINATE_M)

Triple = tuple[float, float, float]


@dataclass(frozen=True)
class Sphere:
    """A ball: center (x, y, z) [m], radius [m] > 0."""

    center: Triple
    radius: float


@dataclass(frozen=True)
class Box:
    """A box: center (x, y, z) [m], size (edge lengths along its own axes) [m] > 0, turned rotation_deg [deg]
    about the vertical axis through its centre."""

    center: Triple
    size: Triple
    rotation_deg: float = 0.0

    def corners(self) -> np.ndarray:
        """(8, 3) [m] the corners, bottom face first (counter-clockwise seen from above), then the top face."""
        c, s = math.cos(math.radians(self.rotation_deg)), math.sin(math.radians(self.rotation_deg))
        hx, hy, hz = (0.5 * v for v in self.size)
        out = []
        for w in (-hz, hz):
            for u, v in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)):
                out.append((self.center[0] + c * u - s * v, self.center[1] + s * u + c * v, self.center[2] + w))
        return np.array(out)


def _triple(where: str, v: object, what: str = "[x, y, z]") -> Triple:
    if not isinstance(v, list) or len(v) != 3:
        raise InvalidParameter(f"{where} must be three numbers {what} in metres, got {v!r}")
    x, y, z = (length(where, w, limit=MAX_COORDINATE_M) for w in v)
    return (x, y, z)


def table_entry(entry: object, required: set[str], optional: set[str], where: str) -> dict[str, Any]:
    """An obstacle file's [[...]] entry as a dict with every `required` key and no key outside `required` and
    `optional`; InvalidParameter naming `where` and the bad key otherwise."""
    if not isinstance(entry, dict):
        raise InvalidParameter(f"{where} must be a table, got {entry!r}")
    known = required | optional
    for k in entry:
        if k not in known:
            raise InvalidParameter(f"{where}: unknown key {k!r} (known: {', '.join(sorted(known))})")
    for k in sorted(required):
        if k not in entry:
            raise InvalidParameter(f"{where}: missing key {k!r}")
    return entry


def sphere_of(entry: object, where: str) -> Sphere:
    """A `Sphere` from a file's [[sphere]] table; InvalidParameter names `where` and the bad value."""
    e = table_entry(entry, {"center", "radius"}, set(), where)
    center = _triple(f"{where}: center", e["center"])
    r = length(f"{where}: radius", e["radius"], limit=MAX_COORDINATE_M)
    if not r > 0:
        raise InvalidParameter(f"{where}: radius must be > 0 [m], got {r:g}")
    return Sphere(center=center, radius=r)


def box_of(entry: object, where: str) -> Box:
    """A `Box` from a file's [[box]] table; InvalidParameter names `where` and the bad value."""
    e = table_entry(entry, {"center", "size"}, {"rotation_deg"}, where)
    center = _triple(f"{where}: center", e["center"])
    size = _triple(f"{where}: size", e["size"], "[length x, length y, length z]")
    for axis, v in zip("xyz", size, strict=True):
        if not v > 0:
            raise InvalidParameter(f"{where}: size along {axis} must be > 0 [m], got {v:g}")
    rot = angle_deg(f"{where}: rotation_deg", e.get("rotation_deg", 0.0))
    return Box(center=center, size=size, rotation_deg=rot)


def sphere_text(k: int, s: Sphere) -> str:
    """The name of sphere k (0-based) in messages."""
    c = s.center
    return f"sphere {k + 1} (center [{c[0]:g}, {c[1]:g}, {c[2]:g}], radius {s.radius:g} m)"


def box_text(k: int, b: Box) -> str:
    """The name of box k (0-based) in messages."""
    c, z = b.center, b.size
    turn = f", turned {b.rotation_deg:g} deg" if b.rotation_deg else ""
    return f"box {k + 1} (center [{c[0]:g}, {c[1]:g}, {c[2]:g}], size {z[0]:g} x {z[1]:g} x {z[2]:g} m{turn})"


def solids_toml(spheres: tuple[Sphere, ...], boxes: tuple[Box, ...]) -> list[str]:
    """The file's lines for the spheres and boxes (round-trip through `sphere_of` / `box_of`)."""
    lines = []
    for s in spheres:
        c = s.center
        lines += ["[[sphere]]", f"center = [{c[0]!r}, {c[1]!r}, {c[2]!r}]", f"radius = {s.radius!r}", ""]
    for b in boxes:
        c, z = b.center, b.size
        lines += ["[[box]]", f"center = [{c[0]!r}, {c[1]!r}, {c[2]!r}]", f"size = [{z[0]!r}, {z[1]!r}, {z[2]!r}]"]
        lines += [f"rotation_deg = {b.rotation_deg!r}", ""] if b.rotation_deg else [""]
    return lines


def solids_dict(spheres: tuple[Sphere, ...], boxes: tuple[Box, ...]) -> dict:
    """Plain JSON values with the file's keys (no key for a kind without entries)."""
    out: dict = {}
    if spheres:
        out["sphere"] = [{"center": list(s.center), "radius": s.radius} for s in spheres]
    if boxes:
        out["box"] = [
            {
                "center": list(b.center),
                "size": list(b.size),
                **({"rotation_deg": b.rotation_deg} if b.rotation_deg else {}),
            }
            for b in boxes
        ]
    return out


def solids_packed(spheres: tuple[Sphere, ...], boxes: tuple[Box, ...]) -> tuple[np.ndarray, np.ndarray]:
    """What the compiled clearance reads: spheres (S, 4) = (x, y, z, R) and boxes (B, 9) = (x, y, z, half sizes
    hx, hy, hz, cos, sin of the turn, half diagonal) [m]."""
    sp = np.array([[*s.center, s.radius] for s in spheres], float).reshape(-1, 4)
    rows = []
    for b in boxes:
        h = [0.5 * v for v in b.size]
        t = math.radians(b.rotation_deg)
        rows.append([*b.center, *h, math.cos(t), math.sin(t), math.sqrt(h[0] ** 2 + h[1] ** 2 + h[2] ** 2)])
    bx = np.array(rows, float).reshape(-1, 9)
    return np.ascontiguousarray(sp), np.ascontiguousarray(bx)
