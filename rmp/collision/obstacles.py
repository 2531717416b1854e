"""A work cell's fixtures: circles and polygons in the base frame [m], from one TOML file.

```toml
[[circle]]
center = [0.12, -0.02]   # [m]
radius = 0.015           # [m], > 0

[[polygon]]              # convex or not, its points in either order, not self-intersecting
points = [[0.20, 0.05], [0.23, 0.05], [0.23, 0.08], [0.20, 0.08]]
```

A spatial robot's file holds `[[sphere]]` and `[[box]]` entries instead (`rmp.collision.solids`); one file holds
one kind or the other (`Obstacles.dim`).

`Obstacles` is the frozen record every planner, the path check and the app receive; `to_dict` / `obstacles_from_dict`
carry it in task files and plan JSONs (the same keys as the file), `hash` names it in caches; `with_circle(_at)` and
`with_polygon(_at)` edit it, checked as a file's entry. `rectangle` / `rectangle_of` turn a box (center, width, height,
angle) into its corners and back, `centroid` / `translated` place a polygon by its area centroid. Entries are named
``circle 1``, ``polygon 2`` (1-based, in file order) in messages and reports.

A polygon may have up to `MAX_POINTS` points (a CAD outline). It is kept exactly as written: its self-intersection
test sweeps the edges along x and tests only the pairs whose boxes overlap (`_first_crossing`, ~0.05 s for 10,000
points), and the clearance indexes its edges (`rmp.collision.distance.edge_tree`).
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rmp.collision.solids import (
    Box,
    Sphere,
    Triple,
    box_of,
    box_text,
    solids_dict,
    solids_packed,
    solids_toml,
    sphere_of,
    sphere_text,
    table_entry,
)
from rmp.errors import InvalidParameter
from rmp.io.tomlvalues import length

MAX_OBSTACLES = 1000  # entries in one file
MAX_POINTS = 10_000  # polygon points in one file
MAX_COORDINATE_M = 1e3  # |x|, |y| and radius [m]: as a pose's (rmp.arch.poses.MAX_COORDINATE); beyond, squares overflow
Points = Sequence[Sequence[float]] | np.ndarray  # a polygon's points (n, 2) [m]


@dataclass(frozen=True)
class Circle:
    """A disc: center (x, y) [m], radius [m] > 0."""

    center: tuple[float, float]
    radius: float


@dataclass(frozen=True)
class Polygon:
    """A simple polygon: points ((x, y), ...) [m], at least 3, either orientation."""

    points: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class Obstacles:
    """The obstacles of a work cell (none by default): planar (circles, polygons) or spatial (spheres, boxes)."""

    circles: tuple[Circle, ...] = ()
    polygons: tuple[Polygon, ...] = ()
    source: str | None = field(default=None, compare=False)  # the file it came from
    spheres: tuple[Sphere, ...] = ()
    boxes: tuple[Box, ...] = ()

    def __len__(self) -> int:
        return len(self.circles) + len(self.polygons) + len(self.spheres) + len(self.boxes)

    @property
    def dim(self) -> int:
        """3 for spheres and boxes, 2 for circles and polygons, 0 for none."""
        return 3 if self.spheres or self.boxes else 2 if self.circles or self.polygons else 0

    def __bool__(self) -> bool:
        return len(self) > 0

    def count_text(self) -> str:
        """ "1 obstacle", "3 obstacles"."""
        return f"{len(self)} obstacle" + ("" if len(self) == 1 else "s")

    def name(self, k: int) -> str:
        """The name of obstacle k (circles first, then polygons, as `packed` orders them; spatial: spheres first,
        then boxes)."""
        if self.dim == 3:
            ns = len(self.spheres)
            return sphere_text(k, self.spheres[k]) if k < ns else box_text(k - ns, self.boxes[k - ns])
        if k < len(self.circles):
            c = self.circles[k]
            return f"circle {k + 1} (center [{c.center[0]:g}, {c.center[1]:g}], radius {c.radius:g} m)"
        return f"polygon {k - len(self.circles) + 1} ({len(self.polygons[k - len(self.circles)].points)} points)"

    def to_dict(self) -> dict:
        """Plain JSON values with the file's keys: {"circle": [{center, radius}], "polygon": [{points}]}."""
        out: dict = {}
        if self.circles:
            out["circle"] = [{"center": list(c.center), "radius": c.radius} for c in self.circles]
        if self.polygons:
            out["polygon"] = [{"points": [list(p) for p in q.points]} for q in self.polygons]
        out.update(solids_dict(self.spheres, self.boxes))
        return out

    def to_toml(self) -> str:
        """The obstacle file (round-trips through `obstacles_from_dict`)."""
        lines = []
        for c in self.circles:
            lines += ["[[circle]]", f"center = [{c.center[0]!r}, {c.center[1]!r}]", f"radius = {c.radius!r}", ""]
        for q in self.polygons:
            lines += ["[[polygon]]", "points = [" + ", ".join(f"[{x!r}, {y!r}]" for x, y in q.points) + "]", ""]
        lines += solids_toml(self.spheres, self.boxes)
        return "\n".join(lines)

    @property
    def hash(self) -> str:
        """Content hash (16 hex digits) of the values (not of the file's text)."""
        blob = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":")).encode()
        return hashlib.sha256(blob).hexdigest()[:16]

    def packed(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """What the compiled clearance reads: circles (C, 3) = (x, y, R), points (P, 2) of all polygons one after
        the other, and offsets (Q + 1,) int64: polygon q is points[off[q]:off[q + 1]]."""
        circles = np.array([[*c.center, c.radius] for c in self.circles], float).reshape(-1, 3)
        pts = np.array([p for q in self.polygons for p in q.points], float).reshape(-1, 2)
        off = np.concatenate([[0], np.cumsum([len(q.points) for q in self.polygons])]).astype(np.int64)
        return circles, pts, off

    def packed_solids(self) -> tuple[np.ndarray, np.ndarray]:
        """The spatial entries as the compiled clearance reads them (`rmp.collision.solids.solids_packed`)."""
        return solids_packed(self.spheres, self.boxes)

    def with_circle(self, center: tuple[float, float], radius: float) -> Obstacles:
        """A copy with one more circle (checked as a file's entry)."""
        c = _circle({"center": list(center), "radius": radius}, f"circle {len(self.circles) + 1}")
        return Obstacles(self.circles + (c,), self.polygons)

    def with_circle_at(self, k: int, center: tuple[float, float], radius: float) -> Obstacles:
        """A copy with circle k (0-based) moved to `center` [m] with `radius` [m] (checked as a file's entry)."""
        c = _circle({"center": [float(center[0]), float(center[1])], "radius": float(radius)}, f"circle {k + 1}")
        return Obstacles(self.circles[:k] + (c,) + self.circles[k + 1 :], self.polygons)

    def with_polygon(self, points: Points) -> Obstacles:
        """A copy with one more polygon of `points` ((x, y), ...) [m] (checked as a file's entry)."""
        q = _polygon({"points": _point_lists(points)}, f"polygon {len(self.polygons) + 1}")
        return Obstacles(self.circles, self.polygons + (q,))

    def with_polygon_at(self, k: int, points: Points) -> Obstacles:
        """A copy with polygon k (0-based, among the polygons) replaced by `points` [m] (checked as a file's
        entry, so it can be written to and read back from a task or obstacle file)."""
        q = _polygon({"points": _point_lists(points)}, f"polygon {k + 1}")
        return Obstacles(self.circles, self.polygons[:k] + (q,) + self.polygons[k + 1 :])

    def _spatial_only(self, what: str) -> None:
        if self.circles or self.polygons:
            raise InvalidParameter(
                f"{what} is a spatial robot's obstacle; these obstacles are planar (circles, polygons)"
            )

    def with_sphere(self, center: Triple, radius: float, k: int | None = None) -> Obstacles:
        """A copy with one more sphere (`k` None) or sphere k (0-based, among the spheres) replaced, centre [m] and
        radius [m] checked as a file's entry."""
        self._spatial_only("a sphere")
        i = len(self.spheres) if k is None else k
        s = sphere_of({"center": [float(v) for v in center], "radius": float(radius)}, f"sphere {i + 1}")
        return Obstacles(spheres=self.spheres[:i] + (s,) + self.spheres[i + 1 :], boxes=self.boxes)

    def with_box(self, center: Triple, size: Triple, rotation_deg: float = 0.0, k: int | None = None) -> Obstacles:
        """A copy with one more box (`k` None) or box k (0-based, among the boxes) replaced: centre [m], edge
        lengths [m] and turn about z [deg], checked as a file's entry."""
        self._spatial_only("a box")
        i = len(self.boxes) if k is None else k
        entry = {"center": [float(v) for v in center], "size": [float(v) for v in size]}
        b = box_of({**entry, "rotation_deg": float(rotation_deg)}, f"box {i + 1}")
        return Obstacles(spheres=self.spheres, boxes=self.boxes[:i] + (b,) + self.boxes[i + 1 :])

    def without(self, k: int) -> Obstacles:
        """A copy without obstacle k (numbered as `name`)."""
        if self.dim == 3:
            ns = len(self.spheres)
            if k < ns:
                return Obstacles(spheres=self.spheres[:k] + self.spheres[k + 1 :], boxes=self.boxes)
            k -= ns
            return Obstacles(spheres=self.spheres, boxes=self.boxes[:k] + self.boxes[k + 1 :])
        nc = len(self.circles)
        if k < nc:
            return Obstacles(self.circles[:k] + self.circles[k + 1 :], self.polygons)
        k -= nc
        return Obstacles(self.circles, self.polygons[:k] + self.polygons[k + 1 :])


NO_OBSTACLES = Obstacles()
RECTANGLE_TOL = 1e-7  # relative to the longer side: how far 4 points may be off a rectangle and still count as one


def rectangle(
    center: tuple[float, float], width: float, height: float, angle: float
) -> tuple[tuple[float, float], ...]:
    """The 4 corners, counter-clockwise, of a `width` x `height` [m] rectangle centred at `center` [m] whose width
    side is turned `angle` [rad] from +x (the first corner is the one at (-width/2, -height/2) before turning)."""
    c, s = np.cos(angle), np.sin(angle)
    out = []
    for u, v in (
        (-width / 2, -height / 2),
        (width / 2, -height / 2),
        (width / 2, height / 2),
        (-width / 2, height / 2),
    ):
        out.append((float(center[0] + c * u - s * v), float(center[1] + s * u + c * v)))
    return tuple(out)


def rectangle_of(points: Points) -> tuple[tuple[float, float], float, float, float] | None:
    """(center [m], width [m], height [m], angle [rad] in (-pi/2, pi/2]) of 4 points that make a rectangle (to
    RECTANGLE_TOL), as `rectangle` takes them (width along the first edge of the counter-clockwise ring); else None."""
    p = np.asarray(points, float)
    if p.shape != (4, 2):
        return None
    if _area(p) < 0:
        p = p[::-1]
    e = np.roll(p, -1, axis=0) - p
    size = float(np.max(np.hypot(*e.T)))
    tol = RECTANGLE_TOL * size
    if (
        size == 0
        or np.hypot(*(e[0] + e[2])) > tol
        or np.hypot(*(e[1] + e[3])) > tol
        or abs(float(e[0] @ e[1])) > tol * size
    ):
        return None
    angle = float(np.arctan2(e[0, 1], e[0, 0]))
    if angle > np.pi / 2:
        angle -= np.pi
    elif angle <= -np.pi / 2:
        angle += np.pi
    center = p.mean(axis=0)
    return (float(center[0]), float(center[1])), float(np.hypot(*e[0])), float(np.hypot(*e[1])), angle


def centroid(points: Points) -> tuple[float, float]:
    """The area centroid (x, y) [m] of a simple polygon's points (n, 2) [m], either orientation."""
    o = np.asarray(points, float)
    p = o - o[0]  # about the first point: no cancellation far from the origin
    q = np.roll(p, -1, axis=0)
    w = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
    a = 3.0 * w.sum()
    return float(o[0, 0] + ((p[:, 0] + q[:, 0]) * w).sum() / a), float(o[0, 1] + ((p[:, 1] + q[:, 1]) * w).sum() / a)


def translated(points: Points, to: tuple[float, float]) -> tuple[tuple[float, float], ...]:
    """The polygon's points [m] moved so that their `centroid` is at `to` [m] (same shape, same order)."""
    c = centroid(points)
    dx, dy = to[0] - c[0], to[1] - c[1]
    return tuple((float(x + dx), float(y + dy)) for x, y in points)


def _area(p: np.ndarray) -> float:
    """Signed area [m^2] of a ring (n, 2): > 0 counter-clockwise."""
    return 0.5 * float(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]))


def _point_lists(points: Points) -> list[list[float]]:
    return [[float(x), float(y)] for x, y in points]


def _pair(where: str, v: object) -> tuple[float, float]:
    if not isinstance(v, list) or len(v) != 2:
        raise InvalidParameter(f"{where} must be two numbers [x, y] in metres, got {v!r}")
    return length(where, v[0], limit=MAX_COORDINATE_M), length(where, v[1], limit=MAX_COORDINATE_M)


def _circle(entry: object, where: str) -> Circle:
    e = table_entry(entry, {"center", "radius"}, set(), where)
    center = _pair(f"{where}: center", e["center"])
    r = length(f"{where}: radius", e["radius"], limit=MAX_COORDINATE_M)
    if not r > 0:
        raise InvalidParameter(f"{where}: radius must be > 0 [m], got {r:g}")
    return Circle(center=center, radius=r)


_PAIR_CHUNK = 1 << 20  # candidate edge pairs tested at once by `_first_crossing`


def _orient(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a[:, 0] - o[:, 0]) * (b[:, 1] - o[:, 1]) - (a[:, 1] - o[:, 1]) * (b[:, 0] - o[:, 0])


def _on(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """c lies on the segment ab, given d = orient(a, b, c) (exactly 0 when collinear)."""
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    return (d == 0) & (lo[:, 0] <= c[:, 0]) & (c[:, 0] <= hi[:, 0]) & (lo[:, 1] <= c[:, 1]) & (c[:, 1] <= hi[:, 1])


def _segments_meet(p: np.ndarray, q: np.ndarray, r: np.ndarray, s: np.ndarray) -> np.ndarray:
    """(k,) bool: the closed segments p[k]q[k] and r[k]s[k] share a point (exact orientation signs)."""
    d1, d2, d3, d4 = _orient(r, s, p), _orient(r, s, q), _orient(p, q, r), _orient(p, q, s)
    proper = ((d1 > 0) != (d2 > 0)) & ((d3 > 0) != (d4 > 0)) & (d1 != 0) & (d2 != 0) & (d3 != 0) & (d4 != 0)
    return proper | _on(r, s, p, d1) | _on(r, s, q, d2) | _on(p, q, r, d3) | _on(p, q, s, d4)


def _first_crossing(points: Points) -> tuple[int, int] | None:
    """(i, j), i < j, 0-based, the first pair in (i, j) order of non-neighbouring edges of the ring that share a
    point (edge i runs from point i to point i + 1), or None: the polygon is simple. Only pairs whose bounding boxes
    overlap can meet, so the pairs are those of a sweep along x (edges sorted by their smallest x), tested in
    chunks with numpy: about O(n log n) for an outline (a CAD export of 10,000 points: ~0.05 s), never worse than
    the O(n^2) of all pairs."""
    p = np.asarray(points, float)
    n = len(p)
    q = np.roll(p, -1, axis=0)
    lo, hi = np.minimum(p, q), np.maximum(p, q)
    order = np.argsort(lo[:, 0], kind="stable")
    end = np.searchsorted(lo[order, 0], hi[order, 0], side="right")  # sorted edges [a + 1, end[a]) overlap a in x
    count = end - np.arange(n) - 1
    total = np.cumsum(count)
    best: tuple[int, int] | None = None
    a1 = 0
    while a1 < n:
        a0, done = a1, int(total[a1 - 1]) if a1 else 0
        a1 = min(n, max(a0 + 1, int(np.searchsorted(total, done + _PAIR_CHUNK, side="right"))))
        c = count[a0:a1]
        k = int(c.sum())
        if k == 0:
            continue
        a = np.repeat(np.arange(a0, a1), c)
        b = a + 1 + np.arange(k) - np.repeat(np.cumsum(c) - c, c)
        i, j = np.minimum(order[a], order[b]), np.maximum(order[a], order[b])
        keep = (lo[i, 1] <= hi[j, 1]) & (lo[j, 1] <= hi[i, 1]) & (j != i + 1) & ~((i == 0) & (j == n - 1))
        i, j = i[keep], j[keep]
        hit = _segments_meet(p[i], q[i], p[j], q[j])
        if hit.any():
            i, j = i[hit], j[hit]
            f = int(np.lexsort((j, i))[0])
            if best is None or (int(i[f]), int(j[f])) < best:
                best = (int(i[f]), int(j[f]))
    return best


def _polygon(entry: object, where: str) -> Polygon:
    e = table_entry(entry, {"points"}, set(), where)
    pts = e["points"]
    if not isinstance(pts, list):
        raise InvalidParameter(f"{where}: points must be a list of [x, y] pairs in metres, got {pts!r}")
    if len(pts) < 3:
        raise InvalidParameter(f"{where}: points must be at least 3 [x, y] pairs, got {len(pts)}")
    if len(pts) > MAX_POINTS:
        raise InvalidParameter(f"{where}: at most {MAX_POINTS} points, got {len(pts)}")
    pts = [_pair(f"{where}: point {i + 1}", p) for i, p in enumerate(pts)]
    if len(pts) > 3 and pts[0] == pts[-1]:
        pts = pts[:-1]  # a closed ring listed with its first point again
    n = len(pts)
    area = 0.5 * sum(pts[i][0] * pts[(i + 1) % n][1] - pts[(i + 1) % n][0] * pts[i][1] for i in range(n))
    if len(set(pts)) < n:
        raise InvalidParameter(f"{where}: points repeat a point, so the polygon is self-intersecting")
    crossing = _first_crossing(pts)  # neighbouring edges share their corner and are not tested
    if crossing is not None:
        i, j = crossing
        raise InvalidParameter(f"{where}: the polygon is self-intersecting (edges {i + 1} and {j + 1} cross)")
    if abs(area) < 1e-12:
        raise InvalidParameter(f"{where}: the points enclose no area (all on one line)")
    return Polygon(points=tuple(pts))


_KINDS: dict[str, Any] = {"circle": _circle, "polygon": _polygon, "sphere": sphere_of, "box": box_of}


def obstacles_from_dict(doc: object, source: str = "obstacle file") -> Obstacles:
    """Obstacles from parsed TOML (or `Obstacles.to_dict`); InvalidParameter names the bad entry."""
    if not isinstance(doc, dict):
        raise InvalidParameter(f"{source}: obstacles must be a table with [[circle]] and [[polygon]] entries")
    for k in doc:
        if k not in _KINDS:
            raise InvalidParameter(f"{source}: unknown key {k!r} (known: [[circle]], [[polygon]], [[sphere]], [[box]])")
    planar, spatial = [k for k in ("circle", "polygon") if k in doc], [k for k in ("sphere", "box") if k in doc]
    if planar and spatial:
        raise InvalidParameter(
            f"{source}: mixes planar [[{planar[0]}]] and spatial [[{spatial[0]}]] entries (a file holds circles and "
            "polygons for a planar robot, or spheres and boxes for a spatial one)"
        )
    out: dict[str, tuple[Any, ...]] = {}  # kind -> its Circles, Polygons, Spheres or Boxes
    for kind, read in _KINDS.items():
        entries = doc.get(kind, [])
        if not isinstance(entries, list):
            raise InvalidParameter(f"{source}: {kind} must be an array of tables [[{kind}]]")
        if len(entries) > MAX_OBSTACLES:
            raise InvalidParameter(f"{source}: at most {MAX_OBSTACLES} [[{kind}]] entries, got {len(entries)}")
        out[kind] = tuple(read(e, f"{source}: [[{kind}]] {i + 1}") for i, e in enumerate(entries))
    return Obstacles(
        circles=out["circle"], polygons=out["polygon"], source=source, spheres=out["sphere"], boxes=out["box"]
    )


def load_obstacles(path: str | Path | None) -> Obstacles:
    """The obstacles of a TOML file (None: none); InvalidParameter names the file and the bad entry."""
    if path is None:
        return NO_OBSTACLES
    p = Path(path)
    if not p.is_file():
        raise InvalidParameter(f"obstacle file {p} is a folder" if p.is_dir() else f"obstacle file not found: {p}")
    try:
        doc = tomllib.loads(p.read_text(encoding="utf-8-sig"))  # with a BOM, as editors on Windows save it
    except UnicodeDecodeError:
        raise InvalidParameter(f"{p}: not a text TOML file") from None
    except tomllib.TOMLDecodeError as exc:
        raise InvalidParameter(f"{p}: not valid TOML ({exc})") from None
    return obstacles_from_dict(doc, str(p))
