"""The obstacles in the app's scene: grey discs and polygons at their true size, and the mechanism's bodies drawn red
over it where they touch an obstacle (while an endpoint is dragged or the plan is scrubbed)."""

from __future__ import annotations

import numpy as np

from rmp.app.scene_view import RED, Z_ROBOT, at_z
from rmp.app.spatial import lift, solids_mesh
from rmp.arch import bodies
from rmp.collision.clearance import clearance
from rmp.collision.obstacles import Obstacles

OBSTACLE_GREY = (128, 128, 128)
Z_OBSTACLE = Z_ROBOT - 0.0005  # just under the mechanism


def _triangles(ring: np.ndarray) -> np.ndarray:
    """(n - 2, 3) vertex indices of a simple polygon (n, 2) by ear clipping (either orientation)."""
    n = len(ring)
    area = 0.5 * np.sum(ring[:, 0] * np.roll(ring[:, 1], -1) - np.roll(ring[:, 0], -1) * ring[:, 1])
    left = list(range(n)) if area > 0 else list(range(n))[::-1]
    out: list[tuple[int, ...]] = []  # triangles
    while len(left) > 3:
        for k in range(len(left)):
            i, j, m = left[k - 1], left[k], left[(k + 1) % len(left)]
            a, b, c = ring[i], ring[j], ring[m]
            if (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) <= 0:
                continue  # reflex corner
            tri = np.array([a, b, c])
            if any(_inside(ring[q], tri) for q in left if q not in (i, j, m)):
                continue
            out.append((i, j, m))
            left.pop(k)
            break
        else:  # numerically degenerate: fan the rest
            out += [(left[0], left[q], left[q + 1]) for q in range(1, len(left) - 1)]
            left = left[:3]
    out.append(tuple(left))
    return np.array(out, np.int32)


def _inside(p: np.ndarray, tri: np.ndarray) -> bool:
    s = [
        (tri[(i + 1) % 3, 0] - tri[i, 0]) * (p[1] - tri[i, 1]) - (tri[(i + 1) % 3, 1] - tri[i, 1]) * (p[0] - tri[i, 0])
        for i in range(3)
    ]
    return all(v >= 0 for v in s)


def obstacle_mesh(obstacles: Obstacles, segments: int = 48) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3), faces (F, 3)) of all obstacles at true size, flat at Z_OBSTACLE (spheres and boxes: solid,
    in 3-D, `rmp.app.spatial.solids_mesh`)."""
    if obstacles.dim == 3:
        return solids_mesh(obstacles)
    verts, faces = [], []
    at = 0
    for c in obstacles.circles:
        t = np.linspace(0, 2 * np.pi, segments, endpoint=False)
        ring = np.column_stack([c.center[0] + c.radius * np.cos(t), c.center[1] + c.radius * np.sin(t)])
        verts += [np.array([[*c.center, Z_OBSTACLE]]), at_z(ring, Z_OBSTACLE)]
        faces.append(
            np.column_stack(
                [np.zeros(segments, int), 1 + np.arange(segments), 1 + (np.arange(segments) + 1) % segments]
            )
            + at
        )
        at += segments + 1
    for q in obstacles.polygons:
        ring = np.array(q.points, float)
        verts.append(at_z(ring, Z_OBSTACLE))
        faces.append(_triangles(ring) + at)
        at += len(ring)
    if not verts:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int32)
    return np.concatenate(verts), np.concatenate(faces).astype(np.int32)


class ObstacleView:
    """Draws the session's obstacles (`draw`) and the mechanism red where it touches one (`show_contact`)."""

    def __init__(self, server, session) -> None:
        self.server, self.session = server, session
        self.mesh = None
        self.contact = server.scene.add_line_segments(
            "/robot/contact", np.zeros((1, 2, 3)), RED, thickness=0.007, visible=False
        )
        self.draw()

    def draw(self) -> None:
        """(Re)draw the obstacles of the session's task."""
        if self.mesh is not None:
            self.mesh.remove()
            self.mesh = None
        v, f = obstacle_mesh(self.session.task.obstacles)
        if len(f):
            self.mesh = self.server.scene.add_mesh_simple("/obstacles", v, f, color=OBSTACLE_GREY, flat_shading=True)

    def show_contact(self, pose) -> None:
        """The bodies of the mechanism at `pose` in red if it touches an obstacle (clearance <= 0), else nothing."""
        ob, m = self.session.task.obstacles, self.session.m
        if not ob:
            self.contact.visible = False
            return
        p = np.asarray(pose, float)[None]
        if clearance(m, p, ob, self.session.robot.link_radius).value[0] > 0:
            self.contact.visible = False
            return
        links, plat = bodies(m, p)
        ring = np.stack([plat[0], np.roll(plat[0], -1, axis=0)], axis=1)
        self.contact.points = lift(np.concatenate([links[0], ring]), Z_ROBOT + 0.0005)
        self.contact.visible = True
