"""The 3D scene of the app: metric grid, map texture, mechanism, the current and the kept plans, and the
start and goal handles. Also the scene's heights (z [m], so that layers never fight) and colours (RGB)."""

from __future__ import annotations

import numpy as np

from rmp.app.spatial import is_spatial, lift, path_points, platform_edges, robot_view, segments
from rmp.report import scene as sc
from rmp.report.mapstyle import CONTOUR_RGB, percent

Z_GRID, Z_MAP, Z_KEPT, Z_ROBOT, Z_PATH, Z_HANDLE = -0.002, 0.0, 0.002, 0.003, 0.006, 0.009
GREEN, RED, ORANGE, BLUE, GREY = (40, 180, 60), (220, 30, 30), (240, 140, 20), (40, 70, 160), (110, 110, 120)
WHITE, BLACK, MAGENTA, STALE = (255, 255, 255), (0, 0, 0), (230, 20, 140), (110, 110, 110)  # stale: < half of white
HOUSING = (70, 74, 84)
# colours of the drawing roles (`rmp.arch.drawing.ROLES`): base joints, actuated links or rods, passive links,
# actuator cylinders, the platform, a pose the mechanism cannot take
ROLE_COLOURS = {
    "base": (20, 20, 20),
    "actuated": BLUE,
    "passive": GREY,
    "housing": HOUSING,
    "platform": ORANGE,
    "warning": RED,
}
HANDLE_SCALE = 0.1  # transform-control scale: its plane square is 22.5 mm, about 25 px in the default view
# drawn sizes [m]: a point cloud's `point_size` is the radius of its dots on screen (viser's point shader draws
# 2 * point_size / (2 tan(fov / 2) z) of the image's height), a line's thickness its full width
JOINT_SIZE, WAYPOINT_SIZE = 0.011, 0.013  # dots of the mechanism's joints and of the plan's waypoints
BASE_WIDTH, PLATFORMS_WIDTH = 0.002, 0.002  # the base's edges, the platform outlines along the plan
PATH_UNDER_WIDTH, PATH_WIDTH, RISK_WIDTH, WORST_RADIUS = 0.007, 0.004, 0.008, 0.005  # the current plan
KEPT_UNDER_WIDTH, KEPT_WIDTH = 0.0065, 0.0035  # a kept plan
UNDER_3D = 0.002  # [m] a spatial robot's path underlay under its line: 0.5 mm fights for depth seen from the side
SLICE_BELOW = 0.004  # [m] a spatial robot's map slice is drawn this far under its z: under the path's underlay
RING_WIDTH, DOT_RADIUS = 0.0035, 0.006  # an endpoint handle's black ring and green dot


def at_z(seg_xy: np.ndarray, z: float) -> np.ndarray:
    """(..., 2) points -> (..., 3) at height z [m]."""
    return np.concatenate([seg_xy, np.full(seg_xy.shape[:-1] + (1,), z)], axis=-1)


def polyline(xy: np.ndarray, z: float) -> np.ndarray:
    """(n, 2) points -> (n - 1, 2, 3) segments at height z."""
    return at_z(np.stack([xy[:-1], xy[1:]], axis=1), z)


def paint(segments, rgb) -> None:
    """One colour for a whole line-segments node: its `colors` as one RGB (3,), which viser draws as given (a
    per-segment (N, 2, 3) array comes out lighter)."""
    segments.colors = np.asarray(rgb, np.uint8)


def colour_of(segments) -> tuple[int, int, int]:
    """The colour of a line-segments node painted by `paint` (its first segment's)."""
    r, g, b = (int(v) for v in np.asarray(segments.colors).reshape(-1, 3)[0])
    return r, g, b


def _joint_colours(roles) -> np.ndarray:
    """(K, 3) uint8 colours of joints with these roles."""
    return np.array([ROLE_COLOURS[r] for r in roles], np.uint8)


class SceneView:
    """The 3D scene: metric grid, map, mechanism, the current plan, kept plans, and the start and goal
    handles (one plane square each: a drag moves x and y together)."""

    def __init__(self, server, session, on_handle_moved) -> None:
        self.server, self.session, self.sc = server, session, sc
        self._live: np.ndarray | None = None  # the path `draw_live` last sent
        s, t, m = server.scene, session.task, session.m
        s.set_up_direction("+z")
        poses = np.array(t.poses())
        self.spatial = is_spatial(m)  # poses (x, y, z): drawn in 3-D as they are, the map a slice at its height
        fmap = session.fmap
        if self.spatial:  # the grid lies under the map's slice and moves with it
            self.grid_frame = s.add_frame("/grid", show_axes=False)
        base_xy = lift(sc.base_triangle(m), 0.0)[..., :2].reshape(-1, 2)
        extent = (
            np.concatenate([fmap.xy[fmap.in_workspace.any(axis=0)], base_xy])
            if self.spatial
            else sc.scene_extent(m, fmap, poses)
        )
        grid = sc.metric_grid(extent)
        s.add_line_segments(
            "/grid/cells", at_z(grid.lines(grid.cell), Z_GRID), (222, 222, 222), thickness=1.0, thickness_units="screen"
        )
        s.add_line_segments(
            "/grid/sections",
            at_z(grid.lines(grid.section), Z_GRID + 0.0002),
            (165, 165, 165),
            thickness=1.2,
            thickness_units="screen",
        )
        for i, (text, xy, anchor) in enumerate(grid.labels):
            s.add_label(f"/grid/label_{i}", text, position=(*xy, Z_GRID), anchor=anchor, font_screen_scale=0.8)
        lo, hi = grid.bounds
        self.grid_bounds = grid.bounds
        self.view = sc.default_view(np.array([lo - [0.03, 0.025], hi + [0.0, 0.02]]), 1.0)  # grid and its labels
        self.view3 = robot_view(m, extent, fmap.alphas) if self.spatial else None
        cam = server.initial_camera
        cam.fov, cam.near, cam.far = self.view.fov, 0.05, 50.0
        cam.position, cam.look_at = sc.orbit_position(self.view), self.view.target
        if self.view3 is not None:
            cam.fov, cam.position, cam.look_at = self.view3.fov, self.view3.position, self.view3.target
        self.base = s.add_line_segments(
            "/robot/base", lift(sc.base_triangle(m), Z_ROBOT), (90, 90, 90), thickness=BASE_WIDTH
        )
        mech = sc.mechanism(m, poses[0])
        # one node per part of the architecture's drawing: uniform colours render as given, per-vertex line
        # colours come out lighter
        self.links = [
            s.add_line_segments(f"/robot/{p.name}", lift(p.segments, Z_ROBOT), ROLE_COLOURS[p.role], thickness=p.width)
            for p in mech.parts()
        ]
        self._roles = [p.role for p in mech.parts()]
        self._joint_roles = list(mech.joint_roles())
        self.joints = s.add_point_cloud(
            "/robot/joints",
            self._joints(mech),
            _joint_colours(self._joint_roles),
            point_size=JOINT_SIZE,
            point_shape="circle",
            point_shading="flat",
            **({"precision": "float32"} if self.spatial else {}),  # heights near 1 m: float16 is 0.5 mm off
        )
        self.mechanism_problem: str | None = mech.problem  # why the drawn pose cannot be taken, or None
        self.mechanism_pose = np.array(poses[0], float)  # the pose the mechanism is drawn at (x, y, alpha)
        self.map_flat = s.add_image(
            "/map/flat",
            np.zeros((2, 2, 4), np.uint8),
            0.1,
            0.1,
            position=(0, 0, Z_MAP),
            cast_shadow=False,
            receive_shadow=False,
        )
        # the current plan: a white line on a black underlay; stretches with P_bar_F > EPS in magenta on top
        empty = np.zeros((1, 2, 3))
        self.path_under = s.add_line_segments("/plan/under", empty, BLACK, thickness=PATH_UNDER_WIDTH, visible=False)
        self.path = s.add_line_segments("/plan/path", empty, WHITE, thickness=PATH_WIDTH, visible=False)
        self.risk = s.add_line_segments("/plan/risk", empty, MAGENTA, thickness=RISK_WIDTH, visible=False)
        self.worst = s.add_icosphere("/plan/worst", radius=WORST_RADIUS, color=MAGENTA, visible=False)
        self.worst_label = s.add_label("/plan/worst/label", "", position=(0.004, -0.003, 0.0), anchor="top-left")
        self.waypoints = s.add_point_cloud(
            "/plan/waypoints",
            np.zeros((1, 3)),
            GREEN,
            point_size=WAYPOINT_SIZE,
            point_shape="circle",
            point_shading="flat",
            visible=False,
            **({"precision": "float32"} if self.spatial else {}),
        )
        # the platform's outline at every waypoint: a turning plan shows how the platform turns
        self.platforms = s.add_line_segments("/plan/platforms", empty, ORANGE, thickness=PLATFORMS_WIDTH, visible=False)
        self.stale = False
        self.kept: dict[int, list] = {}
        self.handles, self.dots, self.labels = {}, {}, {}
        off = self.handle_offset()
        side = sc.PLANE_SLIDER_SIDE * HANDLE_SCALE
        for name, pose in (("start", poses[0]), ("goal", poses[1])):
            # the frame shifts the control so that its plane square is centred on the endpoint
            s.add_frame(f"/{name}_frame", show_axes=False, position=(-off[0], -off[1], 0.0))
            h = s.add_transform_controls(  # a spatial robot's: three arrows and three plane squares, at the pose
                f"/{name}_frame/{name}",
                scale=HANDLE_SCALE * (2.0 if self.spatial else 1.0),
                active_axes=(True, True, self.spatial),
                disable_axes=not self.spatial,
                disable_rotations=True,
                depth_test=not self.spatial,
                position=tuple(pose) if self.spatial else (*pose[:2], Z_HANDLE),
            )
            if not self.spatial:
                ring = at_z(sc.square_outline(side), 0.0005) + np.array([off[0], off[1], 0.0])
                s.add_line_segments(f"{h.name}/ring_black", ring, BLACK, thickness=RING_WIDTH)
                s.add_line_segments(f"{h.name}/ring_white", ring + [0, 0, 0.0003], WHITE, thickness=0.0012)
            self.dots[name] = s.add_icosphere(f"{h.name}/dot", radius=DOT_RADIUS, color=GREEN, position=(*off, 0.002))
            self.labels[name] = s.add_label(
                f"{h.name}/label", name, position=(off[0] + 0.012, off[1] + 0.012, 0.0), anchor="bottom-left"
            )
            h.on_update(lambda _e, n=name: on_handle_moved(n))
            self.handles[name] = h

    def _joints(self, mech) -> np.ndarray:
        return lift(mech.joints(), Z_ROBOT + 0.001)

    def handle_offset(self) -> tuple[float, float]:
        """Where a handle's plane square is off its origin (a planar handle's frame shifts it back); 0 in 3-D."""
        return (0.0, 0.0) if self.spatial else self.sc.plane_slider_offset(HANDLE_SCALE)

    def pts(self, poses, z: float) -> np.ndarray:
        """Poses (n, 3) as drawn points (n, 3): in 3-D as they are, else flat at height z."""
        return path_points(poses, self.spatial, z)

    def reset_camera(self, clients) -> None:
        """Every client back to the default view (the top view; a spatial robot's from the front right)."""
        for c in clients:
            if self.view3 is not None:
                v = self.view3
                c.camera.fov, c.camera.look_at, c.camera.position = v.fov, v.target, v.position
                continue
            c.camera.fov = self.view.fov
            c.camera.look_at = self.view.target
            c.camera.position = self.sc.orbit_position(self.view)

    def draw_mechanism(self, pose) -> str | None:
        """The mechanism at `pose` (x, y, alpha), as the architecture's drawing gives it (a pose it cannot take in
        its warning colour, or as it decides); returns why the pose cannot be taken, or None."""
        mech = self.sc.mechanism(self.session.m, pose)
        parts = mech.parts()
        self.mechanism_pose = np.array(pose, float)
        with self.server.atomic():
            for i, (node, p) in enumerate(zip(self.links, parts)):
                node.points = lift(p.segments, Z_ROBOT)
                if p.role != self._roles[i]:
                    node.colors, self._roles[i] = np.array(ROLE_COLOURS[p.role], np.uint8), p.role
            self.joints.points = self._joints(mech)
            roles = list(mech.joint_roles())
            if roles != self._joint_roles:
                self.joints.colors, self._joint_roles = _joint_colours(roles), roles
        self.mechanism_problem = mech.problem
        return mech.problem

    def show_map(self, img, opacity: float, visible: bool, height: float = Z_MAP) -> None:
        """`img` (a `rmp.report.scene.MapImage`) as an unlit texture: the colours on screen are the colormap's; a
        spatial robot's slice at its `height` [m], the grid just under it."""
        with self.server.atomic():
            self.map_flat.image = img.with_opacity(opacity)[::-1]  # viser: row 0 at -y
            self.map_flat.render_width, self.map_flat.render_height = img.size_m
            # a spatial robot's slice just under its height: the path and the platform at that z lie on it, not in it
            self.map_flat.position = (*img.center, height - SLICE_BELOW if self.spatial else height)
            self.map_flat.visible = visible
            if self.spatial:
                self.grid_frame.position = (0.0, 0.0, height - SLICE_BELOW)
        self.map_height = height

    def set_endpoint(self, name: str, color, text: str) -> None:
        right = self.handles[name].position[0] > 0.0  # labels grow away from the panel on the right
        off = self.handle_offset()
        self.dots[name].color = color
        self.labels[name].text = text
        self.labels[name].anchor = "bottom-right" if right else "bottom-left"
        self.labels[name].position = (off[0] + (-0.012 if right else 0.012), off[1] + 0.012, 0.0)

    def draw_live(self, wp: np.ndarray) -> None:
        """The best path so far while planning (n, 3): sent again only when it changed, so that the tabs' browsers
        are not kept busy redrawing the same path ten times a second (a late GA improves rarely)."""
        if self._live is not None and self._live.shape == wp.shape and np.array_equal(self._live, wp):
            return
        self.draw_plan(wp)
        self._live = np.array(wp, copy=True)

    def draw_plan(self, wp: np.ndarray, report=None, eps: float = 0.001, *, line: bool = True) -> None:
        """The path (n, 3); with a `rmp.paths.check.PathReport`, the stretches with P_bar_F > eps and the worst point.
        `line=False` leaves out the white line (a kept plan draws it in its own colour)."""
        self._live = None
        seg = segments(self.pts(wp if report is None else report.samples.poses, Z_PATH))
        with self.server.atomic():
            self.stale = False
            self.clear_stale_label()
            self.path_under.points = seg - np.array([0, 0, UNDER_3D if self.spatial else 0.0005])
            self.path.points = seg
            paint(self.path, WHITE)
            self.path_under.visible = self.path.visible = line
            self.waypoints.points = self.pts(wp[1:-1], Z_PATH + 0.001)
            self.waypoints.colors = np.broadcast_to(np.array(GREEN, np.uint8), (len(wp) - 2, 3)).copy()
            self.waypoints.visible = line
            self.platforms.points = (
                platform_edges(self.session.m, wp)
                if self.spatial
                else at_z(self.sc.platform_outlines(self.session.m, wp), Z_PATH - 0.001)
            )
            paint(self.platforms, ORANGE)
            self.platforms.visible = True
            over = None
            if report is not None:
                p_over = report.p_f > min(eps, 1.0)
                over = p_over[:-1] | p_over[1:]
            self.risk.visible = over is not None and bool(over.any())
            if self.risk.visible:
                self.risk.points = seg[over] + np.array([0, 0, 0.0005])
            if report is not None:
                i = report.max_p_f_index if report.max_p_f > 0 else report.min_icn_index
                self.worst.position = tuple(self.pts(report.samples.poses[i : i + 1], Z_PATH + 0.002)[0])
                right = report.samples.poses[i, 0] > 0.0  # grows away from the panel, like the endpoint labels
                self.worst_label.anchor = "top-right" if right else "top-left"
                self.worst_label.position = (-0.004 if right else 0.004, -0.003, 0.0)
                self.worst.color = MAGENTA if report.max_p_f > eps else GREEN
                self.worst_label.text = f"worst: P̄_F {percent(report.max_p_f)}, min ICN {report.min_icn:.3f}"
            self.worst.visible = self.worst_label.visible = report is not None and line

    def mark_stale(self) -> None:
        self._live = None
        with self.server.atomic():
            self.stale = True
            paint(self.path, STALE)
            paint(self.platforms, STALE)
            n = len(np.asarray(self.waypoints.points))
            self.waypoints.colors = np.broadcast_to(np.array(STALE, np.uint8), (n, 3)).copy()
            self.risk.visible = self.worst.visible = self.worst_label.visible = False

    def draw_kept(self, plan) -> None:
        n, s = plan.number, self.server.scene
        seg = segments(self.pts(plan.result.waypoints, Z_KEPT))
        x, y = plan.label_point()
        lx, ly = self.kept_slot(n)
        z_kept = float(plan.result.waypoints[0, 2]) if self.spatial else Z_KEPT
        self.kept[n] = [
            s.add_line_segments(f"/kept/{n}/under", seg - [0, 0, 0.0005], BLACK, thickness=KEPT_UNDER_WIDTH),
            s.add_line_segments(f"/kept/{n}/line", seg, plan.colour, thickness=KEPT_WIDTH),
            s.add_line_segments(
                f"/kept/{n}/leader",
                np.array([[[lx, ly, z_kept], [x, y, z_kept]]]),
                plan.colour,
                thickness=1.5,
                thickness_units="screen",
            ),
            s.add_label(
                f"/kept/{n}/label",
                f"{plan.colour_name}: {plan.scene_label}",
                position=(lx, ly, z_kept),
                anchor="center-left",
                font_screen_scale=0.85,
            ),
        ]

    def show_kept(self, number: int, visible: bool) -> None:
        with self.server.atomic():
            for node in self.kept.get(number, []):
                node.visible = visible

    def remove_kept(self, number: int) -> None:
        for node in self.kept.pop(number, []):
            node.remove()

    # -- added for "the app explains itself": contour, mechanism modes, stale label, kept-plan slots ------------
    def kept_slot(self, number: int) -> tuple[float, float]:
        """Where kept plan `number`'s label sits: a column in the grid's top left corner, inside the canvas, one row
        per plan (leader lines join each label to its path), so labels of plans that run close together never
        overlap; the labels grow to the right from there."""
        lo, hi = self.grid_bounds
        return float(lo[0] + 0.008), float(hi[1] - 0.012 - 0.014 * ((number - 1) % 12))

    def show_contour(self, segments: np.ndarray, visible: bool) -> None:
        """The threshold contour (N, 2, 2) [m] over the map (magenta, thin)."""
        z = getattr(self, "map_height", Z_MAP) if self.spatial else Z_MAP
        pts = at_z(segments, z + 0.0008) if len(segments) else np.zeros((1, 2, 3))
        if getattr(self, "contour", None) is None:
            self.contour = self.server.scene.add_line_segments(
                "/map/contour", pts, CONTOUR_RGB, thickness=2.0, thickness_units="screen"
            )
        self.contour.points = pts
        self.contour.visible = visible and len(segments) > 0

    def show_mechanism(self, pose, mode: str = "at the scrubbed point") -> str | None:
        """The mechanism at `pose` drawn as `mode` says ("at the scrubbed point", "ghosted" or "hidden"); never
        with broken links: at a pose it cannot take it is hidden and a label says why. Returns that reason."""
        if getattr(self, "mech_label", None) is None:
            self.mech_label = self.server.scene.add_label(
                "/robot/why", "", position=(0, 0, Z_ROBOT), anchor="bottom-center", visible=False
            )
        why = self.draw_mechanism(pose)
        shown = mode != "hidden" and why is None
        ghost = mode == "ghosted"
        with self.server.atomic():
            for node, role in zip(self.links, self._roles):
                node.visible = shown
                if ghost != getattr(self, "_ghost", False) or ghost:
                    c = ROLE_COLOURS[role]
                    node.colors = np.array(tuple(int(v + 0.65 * (255 - v)) for v in c) if ghost else c, np.uint8)
            self._ghost = ghost
            self.joints.visible = shown and not ghost
            self.base.visible = mode != "hidden"
            self.mech_label.visible = why is not None and mode != "hidden"
            if why is not None:
                self.mech_label.text = f"mechanism not drawn: {why}"
                z = float(pose[2]) if self.spatial else Z_ROBOT
                self.mech_label.position = (float(pose[0]), float(pose[1]) + 0.01, z)
        return why

    def mark_stale_drawn(self) -> None:
        """The stale plan dashed and faded, with a "stale" label at its middle."""
        pts = np.asarray(self.path.points, float)
        if len(pts) == 0:
            return
        if self.spatial:  # in 3-D: the stale colour (set by `mark_stale`) and the label, no dashes
            self._stale_label_at(pts[len(pts) // 2, 0])
            return
        xy = np.concatenate([pts[:, 0, :2], pts[-1:, 1, :2]])
        dashes = self.sc.dashed_segments(xy)
        if getattr(self, "stale_label", None) is None:
            self.stale_label = self.server.scene.add_label(
                "/plan/stale", "", position=(0, 0, Z_PATH), anchor="bottom-left", visible=False
            )
        with self.server.atomic():
            if len(dashes):
                self.path.points = at_z(dashes, Z_PATH)
                self.path_under.points = at_z(dashes, Z_PATH - 0.0005)
                paint(self.path, STALE)
            mid = xy[len(xy) // 2]
            self.stale_label.text = "stale plan: the task changed (press Plan)"
            self.stale_label.position = (float(mid[0]) + 0.004, float(mid[1]) + 0.004, Z_PATH)
            self.stale_label.visible = bool(self.path.visible)

    def _stale_label_at(self, p) -> None:
        if getattr(self, "stale_label", None) is None:
            self.stale_label = self.server.scene.add_label(
                "/plan/stale", "", position=(0, 0, Z_PATH), anchor="bottom-left", visible=False
            )
        self.stale_label.text = "stale plan: the task changed (press Plan)"
        self.stale_label.position = (float(p[0]) + 0.004, float(p[1]) + 0.004, float(p[2]))
        self.stale_label.visible = bool(self.path.visible)

    def clear_stale_label(self) -> None:
        if getattr(self, "stale_label", None) is not None:
            self.stale_label.visible = False
