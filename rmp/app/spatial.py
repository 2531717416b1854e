"""The scene of a spatial robot (a pose's third coordinate a length, `rmp.arch.poses.SPATIAL`): points in 3-D as
they are, a perspective view of the whole robot, the obstacles' solids as meshes.

The planar scene draws every layer flat at its own small height (`rmp.app.scene_view`); a spatial robot's drawing
already has its heights (`Mechanism.joints()` (K, 3), `Part.segments` (k, 2, 3)), its path is a 3-D polyline and its
map a horizontal slice at the slice's height. Nothing here names an architecture: what is spatial is read from the
architecture's pose coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmp.arch import Geometry, arch_of
from rmp.collision.obstacles import Obstacles

VIEW_FOV = float(np.radians(35.0))  # the perspective view's field of view
VIEW_DIRECTION = np.array([0.55, -1.0, 0.45])  # from the target towards the camera: front right, from above


def is_spatial(m: Geometry) -> bool:
    """Whether m's poses are (x, y, z): the third coordinate is a length, not an angle."""
    return not arch_of(m).third.angle


def lift(points: np.ndarray, z: float) -> np.ndarray:
    """(..., 2) points at height z [m], or (..., 3) points as they are."""
    p = np.asarray(points, float)
    if p.shape[-1] == 3:
        return p
    return np.concatenate([p, np.full(p.shape[:-1] + (1,), z)], axis=-1)


def path_points(poses: np.ndarray, spatial: bool, z: float) -> np.ndarray:
    """The points (n, 3) a path of poses (n, 3) is drawn through: the poses themselves for a spatial robot, else
    their (x, y) at height z."""
    p = np.asarray(poses, float).reshape(-1, 3)
    return p.copy() if spatial else lift(p[:, :2], z)


def segments(points: np.ndarray) -> np.ndarray:
    """(n, 3) points -> (n - 1, 2, 3) segments of the polyline through them."""
    return np.stack([points[:-1], points[1:]], axis=1)


def platform_edges(m: Geometry, poses) -> np.ndarray:
    """(N * k, 2, 3) edges of the platform polygon at each pose (N, 3) [m], in 3-D."""
    poly = lift(arch_of(m).platform_outline(m, np.asarray(poses, float).reshape(-1, 3)), 0.0)  # (N, k, 3)
    return np.stack([poly, np.roll(poly, -1, axis=1)], axis=2).reshape(-1, 2, 3)


@dataclass(frozen=True)
class View3:
    """A perspective camera: position, look-at target [m] and vertical field of view [rad]."""

    position: tuple[float, float, float]
    target: tuple[float, float, float]
    fov: float


def robot_view(m: Geometry, xy: np.ndarray, heights) -> View3:
    """A view from the front right and above of the base (z = 0) and the workspace: `xy` (K, 2) [m] the map's
    points, `heights` the slices' values of z [m]."""
    base = lift(arch_of(m).base_edges(m), 0.0).reshape(-1, 3)
    zs = np.asarray(heights, float)
    pts = np.concatenate([base, lift(xy, float(zs.min())), lift(xy, float(zs.max()))])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    target = 0.5 * (lo + hi)
    radius = 0.5 * float(np.linalg.norm(hi - lo))
    d = VIEW_DIRECTION / np.linalg.norm(VIEW_DIRECTION)
    position = target + d * radius / np.sin(VIEW_FOV / 2) * 0.7  # the workspace fills most of the view
    return View3(tuple(float(v) for v in position), tuple(float(v) for v in target), VIEW_FOV)  # type: ignore[arg-type]


def _sphere_mesh(center, radius: float, n: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """A UV sphere: vertices (V, 3), faces (F, 3)."""
    th = np.linspace(0, np.pi, n + 1)
    ph = np.linspace(0, 2 * np.pi, 2 * n, endpoint=False)
    t, p = np.meshgrid(th, ph, indexing="ij")
    unit = np.column_stack([(np.sin(t) * np.cos(p)).ravel(), (np.sin(t) * np.sin(p)).ravel(), np.cos(t).ravel()])
    v = np.asarray(center, float) + radius * unit
    k = 2 * n
    faces = []
    for i in range(n):
        for j in range(k):
            a, b = i * k + j, i * k + (j + 1) % k
            c, d = a + k, b + k
            faces += [(a, c, b), (b, c, d)]
    return v, np.array(faces, np.int32)


BOX_FACES = np.array(  # corners bottom (0-3, counter-clockwise from above) then top (4-7): outward normals
    [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6),
     (3, 0, 4), (3, 4, 7)],
    np.int32,
)  # fmt: skip


def solids_mesh(obstacles: Obstacles) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3), faces (F, 3)) of the spheres and boxes (turned about z) at true size [m]."""
    verts, faces, at = [], [], 0
    for s in obstacles.spheres:
        v, f = _sphere_mesh(s.center, s.radius)
        verts.append(v)
        faces.append(f + at)
        at += len(v)
    for b in obstacles.boxes:
        verts.append(b.corners())
        faces.append(BOX_FACES + at)
        at += 8
    if not verts:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int32)
    return np.concatenate(verts), np.concatenate(faces).astype(np.int32)


def three_quarter_view(
    lo, hi, aspect: float, *, fov: float = VIEW_FOV, direction=VIEW_DIRECTION, margin: float = 0.06
) -> View3:
    """A fixed three-quarter camera (from `direction`, +z up on screen, vertical field of view `fov`) that frames the
    3-D box [lo, hi] (3,) [m] in an image of width / height = `aspect`: every corner of the box projects inside the
    frame, `margin` (a fraction of the half frame) to spare, the box's picture centred (closed form per corner:
    depth D + z >= |x| / tan, then the target moved sideways to centre the projection; three rounds)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    ends = np.stack([lo, hi])  # (2, 3)
    corners = np.array([[ends[i, 0], ends[j, 1], ends[k, 2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    back = np.asarray(direction, float) / np.linalg.norm(direction)  # from the target towards the camera
    f = -back  # the camera's forward axis; right and down as `rmp.report.scene.look_at_wxyz` makes them
    r = np.cross(f, (0.0, 0.0, 1.0))
    r /= np.linalg.norm(r)
    d = np.cross(f, r)
    ty = np.tan(fov / 2) * (1.0 - margin)
    tx = ty * aspect
    target = 0.5 * (lo + hi)
    dist = 0.0
    for _ in range(3):
        rel = corners - target
        x, y, z = rel @ r, rel @ d, rel @ f
        dist = float(max((np.abs(x) / tx - z).max(), (np.abs(y) / ty - z).max(), 1e-3))
        u, v = x / (dist + z), y / (dist + z)  # tan of each corner's angle off the axis
        target = target + dist * (0.5 * (u.max() + u.min()) * r + 0.5 * (v.max() + v.min()) * d)
    rel = corners - target
    x, y, z = rel @ r, rel @ d, rel @ f
    dist = float(max((np.abs(x) / tx - z).max(), (np.abs(y) / ty - z).max(), 1e-3))
    position = target + back * dist
    return View3(tuple(float(v) for v in position), tuple(float(v) for v in target), float(fov))  # type: ignore[arg-type]
