"""Clearance between the mechanism and the obstacles: the collision model of every planner and of the path check.

Bodies (`Architecture.bodies`, compiled as `rmp.arch.compiled.bodies`): every link is a capsule, its axis segment
inflated by the robot's link radius r ([collision] link_radius); the platform is its joint polygon inflated by r.
Obstacles (`rmp.collision.obstacles`): discs and simple polygons. The clearance of a pose is the smallest signed
distance between any body and any obstacle [m]:
- separated: the exact Euclidean distance (axis segment or platform polygon to disc or polygon) minus r;
- overlapping: negative. Against a disc it is exact (distance of the disc's center to the body's core, minus
  R + r). Against a polygon whose core crosses the body's core it is -r minus the depth of the deepest corner
  (of either) inside the other (0 when only edges cross): negative exactly when they overlap, a lower bound of
  the depth.
Nominal geometry; no self-collision between links.

A spatial robot (poses (x, y, z), `rmp.arch.poses.SPATIAL`) has spatial obstacles (spheres and boxes) and 3-D bodies:
`rmp.collision.spatial` measures them, and `pose_clearance` dispatches on the packed obstacles' kind (`packed`).
`check_fits` refuses a planar file for a spatial robot, and the reverse, in one line.

Large polygons (a CAD outline of up to `MAX_POINTS` = 10,000 points) are measured exactly, not simplified: each
polygon's edges sit in a tree of bounding boxes over runs of consecutive edges (`edge_tree`, built once per
`Obstacles` by `packed`), and a distance or inside test descends only into the boxes that can change its answer
(O(log n) boxes for a query near the outline instead of n edges). A body that cannot come below the best so
far is not measured, and the planners' yes/no tests (`is_clear`, `collides`, the samples of
`segment_collision`) stop at the first contact: the same answers as measuring every edge, to rounding.

Along a segment or a path (`segment_collision`, `path_clearance`) the clearance is sampled every `step` of
M-length and every local minimum below `REFINE_BELOW` is refined by golden-section search, as the ICN dips are
in `rmp.paths.check`, so a contact between two samples is found.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np
from numba.core import types
from numba.extending import overload

from rmp.arch import Geometry, arch_of, bodies, compiled, kernel_constants, metric_of
from rmp.arch.poses import PLANAR, SPATIAL, PoseCoordinate, fmt_pose
from rmp.collision.distance import _SLACK, _STACK, _chain_vs_polygon, _inside, _pt_seg, _to_boundary, edge_tree
from rmp.collision.obstacles import Obstacles
from rmp.collision.spatial import SpatialPack, spatial_clearance
from rmp.errors import InvalidParameter, InvalidTask
from rmp.reliability.constants import DEFAULT_LINK_RADIUS

compiled.loaded()

_GOLD = 0.6180339887498949
REFINE_BELOW = 0.01  # [m] local minima of the sampled clearance below this are refined


@nb.njit(cache=True)
def bodies_clearance(segs, plat, r, circles, pts, off, boxes, nodes, roots, cap, sign):  # pragma: no cover
    """(clearance [m], obstacle index (circles first), body index (links, then L for the platform)) of the
    bodies segs (L, 2, 2) and plat (k, 2) inflated by r against the obstacles (`packed`: the polygons' edge
    trees boxes, nodes, roots). A clearance >= cap is returned as (cap, -1, -1): what cannot come below the best
    so far (cap at first) is not measured. With `sign`, a clearance <= 0 is returned as soon as one is found
    (some contact, not the deepest): cap > 0 and sign still tell clear (> 0) from not, exactly."""
    best, ob, body = cap, -1, -1
    L, k = segs.shape[0], plat.shape[0]
    nc = circles.shape[0]
    for c in range(nc):
        ox, oy, R = circles[c, 0], circles[c, 1], circles[c, 2]
        for s in range(L):
            v = _pt_seg(ox, oy, segs[s, 0, 0], segs[s, 0, 1], segs[s, 1, 0], segs[s, 1, 1]) - R - r
            if v < best:
                best, ob, body = v, c, s
        d = _to_boundary(ox, oy, plat, 0, k)
        v = (-d if _inside(ox, oy, plat, 0, k) else d) - R - r
        if v < best:
            best, ob, body = v, c, L
        if sign and best <= 0.0:
            return best, ob, body
    stack = np.empty(_STACK if off.shape[0] > 1 else 0, np.int64)  # the trees' traversals, shared
    for q in range(off.shape[0] - 1):
        root = roots[q]
        for s in range(L + 1):  # the links, then the platform
            bound = best + r + _SLACK  # what could beat best, by a margin past rounding (ties as measured)
            if s < L:
                d = _chain_vs_polygon(segs[s], 0, 2, False, pts, boxes, nodes, root, bound, sign, stack)
            else:
                d = _chain_vs_polygon(plat, 0, k, True, pts, boxes, nodes, root, bound, sign, stack)
            if d - r < best:
                best, ob, body = d - r, nc + q, s
                if sign and best <= 0.0:
                    return best, ob, body
    return best, ob, body


def _of_bodies(x, y, al, segs, plat, ob, cap, sign):  # pragma: no cover - replaced by its overload
    """Inside compiled code: the clearance of the filled bodies at the pose against `packed` obstacles of either
    kind (planar: `bodies_clearance`; spatial: `rmp.collision.spatial.spatial_clearance`)."""
    raise TypeError("rmp.collision.clearance._of_bodies runs only inside numba-compiled code")


def _no_obstacles(ob):  # pragma: no cover - replaced by its overload
    raise TypeError("rmp.collision.clearance._no_obstacles runs only inside numba-compiled code")


@overload(_of_bodies, inline="always")
def _of_bodies_ol(x, y, al, segs, plat, ob, cap, sign):
    if getattr(ob, "instance_class", None) is SpatialPack:
        return lambda x, y, al, segs, plat, ob, cap, sign: spatial_clearance(
            x, y, al, segs, plat, ob.spheres, ob.boxes, ob.r, cap, sign
        )
    return lambda x, y, al, segs, plat, ob, cap, sign: bodies_clearance(
        segs, plat, ob[3], ob[0], ob[1], ob[2], ob[4], ob[5], ob[6], cap, sign
    )


@overload(_no_obstacles, inline="always")
def _no_obstacles_ol(ob):
    if getattr(ob, "instance_class", None) is SpatialPack:
        return lambda ob: ob.spheres.shape[0] == 0 and ob.boxes.shape[0] == 0
    return lambda ob: ob[0].shape[0] == 0 and ob[2].shape[0] <= 1


@nb.njit(cache=True)
def pose_clearance(kin, x, y, al, ob, segs, plat, cap=np.inf, sign=False):  # pragma: no cover - compiled
    """`bodies_clearance` (spatial: `spatial_clearance`) of the pose (x, y, al); ob = `packed`; segs, plat:
    scratch."""
    compiled.bodies(kin, x, y, al, segs, plat)
    return _of_bodies(x, y, al, segs, plat, ob, cap, sign)


@nb.njit(cache=True)
def _batch(kin, poses, ob, cap, sign, out, which, body):  # pragma: no cover - compiled
    segs, plat = compiled.new_bodies(kin)
    for n in range(poses.shape[0]):
        out[n], which[n], body[n] = pose_clearance(
            kin, poses[n, 0], poses[n, 1], poses[n, 2], ob, segs, plat, cap, sign
        )


@nb.njit(cache=True)
def _clear_t(a, b, t, kin, ob, segs, plat, cap, sign):  # pragma: no cover - compiled
    return pose_clearance(
        kin, a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2]), ob, segs, plat, cap, sign
    )[0]


@nb.njit(cache=True)
def golden_min_clearance(a, b, lo, hi, kin, ob, segs, plat):  # pragma: no cover - compiled
    """(t, clearance) of the smallest clearance on t in [lo, hi] of a -> b by golden-section search (1e-8)."""
    c = hi - _GOLD * (hi - lo)
    d = lo + _GOLD * (hi - lo)
    fc = _clear_t(a, b, c, kin, ob, segs, plat, np.inf, False)
    fd = _clear_t(a, b, d, kin, ob, segs, plat, np.inf, False)
    for _ in range(40):
        if fc <= fd:
            hi, d, fd = d, c, fc
            c = hi - _GOLD * (hi - lo)
            fc = _clear_t(a, b, c, kin, ob, segs, plat, np.inf, False)
        else:
            lo, c, fc = c, d, fd
            d = lo + _GOLD * (hi - lo)
            fd = _clear_t(a, b, d, kin, ob, segs, plat, np.inf, False)
    return (c, fc) if fc <= fd else (d, fd)


@nb.njit(cache=True)
def segment_collision(a, b, step, m_diag, kin, ob):  # pragma: no cover - compiled
    """t in (0, 1] of the first point of a -> b (a not included) whose clearance is <= 0, or -1.0 if none: samples
    every `step` of M-length, local minima below REFINE_BELOW refined by golden-section search (the samples are
    measured only below REFINE_BELOW and only to their sign when <= 0: the same decisions; the refinement is
    exact)."""
    if _no_obstacles(ob):
        return -1.0
    q = 0.0
    for c in range(3):
        d = (b[c] - a[c]) * m_diag[c]
        q += d * d
    n = max(1, int(math.ceil(math.sqrt(q) / step)))
    segs, plat = compiled.new_bodies(kin)
    prev2 = np.inf
    prev = _clear_t(a, b, 0.0, kin, ob, segs, plat, REFINE_BELOW, True)
    for j in range(1, n + 1):
        t = j / n
        v = _clear_t(a, b, t, kin, ob, segs, plat, REFINE_BELOW, True)
        if v <= 0.0:
            return t
        if prev <= prev2 and prev <= v and prev < REFINE_BELOW:  # a local minimum at sample j - 1 (a: j = 1)
            tm, vm = golden_min_clearance(a, b, max(j - 2, 0) / n, t, kin, ob, segs, plat)
            if vm <= 0.0:
                return tm
        if j == n and v <= prev and v < REFINE_BELOW:  # at the end b
            tm, vm = golden_min_clearance(a, b, (j - 1) / n, 1.0, kin, ob, segs, plat)
            if vm <= 0.0:
                return tm
        prev2 = prev
        prev = v
    return -1.0


def collides(kin, ob, x, y, al):  # pragma: no cover - replaced by its overload inside compiled code
    """Inside compiled code: True if the pose (x, y, al) touches an obstacle (clearance <= 0); ob None: False, and
    the architecture's bodies are never compiled (an architecture without them still plans without obstacles)."""
    raise TypeError("rmp.collision.clearance.collides runs only inside numba-compiled code")


@overload(collides)
def _collides(kin, ob, x, y, al):
    if isinstance(ob, types.NoneType):
        return lambda kin, ob, x, y, al: False

    def impl(kin, ob, x, y, al):  # pragma: no cover - compiled
        segs, plat = compiled.new_bodies(kin)
        return pose_clearance(kin, x, y, al, ob, segs, plat, _SLACK, True)[0] <= 0.0

    return impl


def packed(obstacles: Obstacles, link_radius: float) -> tuple:
    """The `ob` tuple the compiled functions read: (circles (C, 3), points (P, 2), offsets (Q + 1,), r, and the
    polygons' `edge_tree`: boxes (N, 4), nodes (N, 5), roots (Q,)); for spatial obstacles a `SpatialPack`. The
    arrays are built once per `Obstacles` (kept on it, which is frozen) and shared by every call."""
    if obstacles.dim == 3:
        return SpatialPack(*obstacles.packed_solids(), float(link_radius))
    arrays = vars(obstacles).get("_packed")
    if arrays is None:
        circles, pts, off = obstacles.packed()
        circles, pts = np.ascontiguousarray(circles), np.ascontiguousarray(pts)
        arrays = (circles, pts, off, *edge_tree(pts, off))
        object.__setattr__(obstacles, "_packed", arrays)
    return (*arrays[:3], float(link_radius), *arrays[3:])


def check_fits(m: Geometry, obstacles: Obstacles | None) -> None:
    """InvalidParameter (one line) if the obstacles are of the other kind than the robot's poses: planar circles and
    polygons for a robot that moves in space, or spheres and boxes for a planar one."""
    if not obstacles:
        return
    a = arch_of(m)
    spatial = a.pose_coordinates == SPATIAL
    if obstacles.dim == (3 if spatial else 2):
        return
    src = obstacles.source or "the obstacles"
    if spatial:
        raise InvalidParameter(
            f"{src}: planar obstacles ([[circle]], [[polygon]]) for the {a.name} robot, which moves in space "
            "(poses x, y, z): give its obstacles as [[sphere]] and [[box]] entries"
        )
    raise InvalidParameter(
        f"{src}: spatial obstacles ([[sphere]], [[box]]) for the planar {a.name} robot (poses x, y, alpha): give "
        "its obstacles as [[circle]] and [[polygon]] entries"
    )


@dataclass(frozen=True)
class PoseClearance:
    """Clearance [m] (N,), and for each pose the nearest obstacle (index as `Obstacles.name`) and body (index into
    `Architecture.link_names`, or L for the platform)."""

    value: np.ndarray
    obstacle: np.ndarray
    body: np.ndarray


def clearance(m: Geometry, poses, obstacles: Obstacles, link_radius: float = DEFAULT_LINK_RADIUS) -> PoseClearance:
    """The clearance of each pose (N, 3) [m, m, rad] (module docstring); +inf without obstacles."""
    poses = np.ascontiguousarray(np.asarray(poses, float).reshape(-1, 3))
    n = len(poses)
    out, which, body = np.full(n, np.inf), np.full(n, -1, np.int64), np.full(n, -1, np.int64)
    check_fits(m, obstacles)
    if obstacles:
        _batch(kernel_constants(m), poses, packed(obstacles, link_radius), np.inf, False, out, which, body)
    return PoseClearance(out, which, body)


def is_clear(m: Geometry, poses, obstacles: Obstacles, link_radius: float = DEFAULT_LINK_RADIUS) -> np.ndarray:
    """(N,) bool: the clearance of each pose (N, 3) is > 0, exactly as `clearance` tells it, only faster (the
    bodies that cannot come within _SLACK of an obstacle are not measured, a contact's depth is not either)."""
    poses = np.ascontiguousarray(np.asarray(poses, float).reshape(-1, 3))
    n = len(poses)
    out, which, body = np.full(n, np.inf), np.full(n, -1, np.int64), np.full(n, -1, np.int64)
    check_fits(m, obstacles)
    if obstacles:
        _batch(kernel_constants(m), poses, packed(obstacles, link_radius), _SLACK, True, out, which, body)
    return out > 0.0


def body_name(m: Geometry, k: int) -> str:
    """The name of body k of `clearance` (a link, or the platform)."""
    names = arch_of(m).link_names
    return names[k] if 0 <= k < len(names) else "platform"


def collision_text(m: Geometry, pose, obstacles: Obstacles, c: PoseClearance, i: int = 0) -> str:
    """One line: which body touches which obstacle at the pose, by how much."""
    return (
        f"{body_name(m, int(c.body[i]))} touches {obstacles.name(int(c.obstacle[i]))} at "
        f"{fmt_pose(pose, arch_of(m).pose_coordinates)} "
        f"(clearance {1000 * float(c.value[i]):.2f} mm)"
    )


@dataclass(frozen=True)
class PathClearance:
    """The clearance along a path: at the given samples plus the refined minima, sorted by arc length.

    Attributes: s (K,) [m]; poses (K, 3); value (K,) [m]; obstacle, body (K,) as `PoseClearance`; names of the
    obstacles (`Obstacles.name`) and bodies at the minimum."""

    s: np.ndarray
    poses: np.ndarray
    value: np.ndarray
    obstacle: np.ndarray
    body: np.ndarray
    obstacle_name: str
    body_name: str
    link_radius: float
    coords: tuple[PoseCoordinate, PoseCoordinate, PoseCoordinate] = PLANAR  # the architecture's pose coordinates

    @property
    def index(self) -> int:
        return int(np.argmin(self.value))

    @property
    def min(self) -> float:
        return float(self.value[self.index])

    def violation(self) -> str | None:
        """One line when the path touches an obstacle somewhere (clearance <= 0), else None."""
        if self.min > 0:
            return None
        i = self.index
        return (
            f"clearance {1000 * self.min:.2f} mm <= 0: {self.body_name} touches {self.obstacle_name} at "
            f"{fmt_pose(self.poses[i], self.coords)} (s = {self.s[i]:.4f} m)"
        )

    def to_dict(self) -> dict:
        i = self.index
        return {
            "min_clearance_m": self.min,
            "min_clearance_at": [float(v) for v in self.poses[i]],
            "min_clearance_s_m": float(self.s[i]),
            "min_clearance_obstacle": self.obstacle_name,
            "min_clearance_body": self.body_name,
            "link_radius_m": self.link_radius,
        }


def path_clearance(
    m: Geometry,
    waypoints: np.ndarray,
    seg: np.ndarray,
    t: np.ndarray,
    s: np.ndarray,
    obstacles: Obstacles,
    link_radius: float = DEFAULT_LINK_RADIUS,
) -> PathClearance:
    """Clearance at the samples (seg, t, s: segment index, position on it, arc length [m], as
    `rmp.paths.check.PathSamples`) of the path `waypoints` (n, 3), with each local minimum below REFINE_BELOW refined
    by golden-section search on its two neighbouring intervals."""
    wp = np.asarray(waypoints, float)
    poses = wp[seg] + t[:, None] * (wp[seg + 1] - wp[seg])
    c = clearance(m, poses, obstacles, link_radius)
    v = c.value
    is_min = np.zeros(len(v), bool)
    if len(v) > 1:
        is_min[1:-1] = (v[1:-1] <= v[:-2]) & (v[1:-1] <= v[2:])
        is_min[0], is_min[-1] = v[0] <= v[1], v[-1] <= v[-2]
    is_min &= v < REFINE_BELOW
    seg_len = np.linalg.norm(np.diff(wp, axis=0) * metric_of(m), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg_len)])
    kin, ob = kernel_constants(m), packed(obstacles, link_radius)
    extra = []
    if obstacles:
        segs, plat = bodies(m, poses[:1])
        segs, plat = np.ascontiguousarray(segs[0]), np.ascontiguousarray(plat[0])
        for i in np.flatnonzero(is_min):
            for j in (i - 1, i + 1):  # the intervals on both sides, within one segment
                if not 0 <= j < len(v):
                    continue
                lo, hi = sorted((i, j))
                k = int(seg[hi])
                t_lo = float(t[lo]) if seg[lo] == k else 0.0
                if float(t[hi]) <= t_lo:
                    continue
                tm, _ = golden_min_clearance(wp[k], wp[k + 1], t_lo, float(t[hi]), kin, ob, segs, plat)
                extra.append((k, tm))
    if extra:
        ks = np.array([e[0] for e in extra], np.int64)
        tt = np.array([e[1] for e in extra])
        p2 = wp[ks] + tt[:, None] * (wp[ks + 1] - wp[ks])
        c2 = clearance(m, p2, obstacles, link_radius)
        s2 = cum[ks] + tt * seg_len[ks]
        order = np.argsort(np.concatenate([s, s2]), kind="stable")
        poses = np.concatenate([poses, p2])[order]
        s = np.concatenate([s, s2])[order]
        c = PoseClearance(
            *(
                np.concatenate([a, b])[order]
                for a, b in ((c.value, c2.value), (c.obstacle, c2.obstacle), (c.body, c2.body))
            )
        )
    at = int(np.argmin(c.value))
    return PathClearance(
        s=s,
        poses=poses,
        value=c.value,
        obstacle=c.obstacle,
        body=c.body,
        obstacle_name=obstacles.name(int(c.obstacle[at])) if obstacles else "none",
        body_name=body_name(m, int(c.body[at])),
        link_radius=float(link_radius),
        coords=arch_of(m).pose_coordinates,
    )


def refuse_colliding_endpoints(
    m: Geometry, start, goal, obstacles: Obstacles | None, link_radius: float = DEFAULT_LINK_RADIUS
) -> None:
    """InvalidTask (one line naming the obstacle) if the start or the goal touches an obstacle; InvalidParameter if
    the obstacles do not fit the robot (`check_fits`)."""
    check_fits(m, obstacles)
    if not obstacles:
        return
    ends = np.array([start, goal], float)
    c = clearance(m, ends, obstacles, link_radius)
    for i, name in enumerate(("start", "goal")):
        if c.value[i] <= 0:
            raise InvalidTask(f"the {name} is in collision: {collision_text(m, ends[i], obstacles, c, i)}")
