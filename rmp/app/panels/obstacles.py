"""The Obstacles tab of a planar robot (a spatial one's: `rmp.app.panels.solids`): add a circular fixture or a
rectangular box, drag any obstacle with a plane handle (a polygon by its centroid, its shape kept), set a circle's
radius or a box's width, height and rotation, remove one. Every edit becomes the session's obstacles
(`rmp.collision.obstacles.Obstacles`), redraws them and marks the plan stale."""

from __future__ import annotations

import math

import numpy as np

from rmp.app.panels.editor import ObstacleEditor, side_step
from rmp.app.panels.typed import Range, first_problem
from rmp.collision.obstacles import centroid, rectangle, rectangle_of, translated
from rmp.errors import RmpError
from rmp.io.guard import describe_failure
from rmp.report.scene import plane_slider_offset

DEFAULT_RADIUS_MM = 15.0
ADD_STEP_MM = 35.0  # [mm] added obstacles step away from the start-goal line's middle by this, side by side
RADIUS_RANGE = Range("radius", 0.5, 500.0, "mm")
DEFAULT_BOX_MM = (40.0, 20.0)  # width, height of an added box [mm], axis-aligned
WIDTH_RANGE, HEIGHT_RANGE = Range("width", 0.5, 400.0, "mm"), Range("height", 0.5, 400.0, "mm")
ROTATION_RANGE = Range("rotation", -180.0, 180.0, "deg")
PRECISION = 4  # decimals the browser lets one type in the radius, width, height and rotation
HANDLE_SCALE = 0.08  # the plane square of an obstacle's handle (smaller than the endpoints')
Z_HANDLE = 0.004


def box_problem(width_mm, height_mm, rotation_deg) -> str | None:
    """Why a typed box size (width, height [mm], rotation [deg]) cannot be applied (one line), or None."""
    return first_problem(((WIDTH_RANGE, width_mm), (HEIGHT_RANGE, height_mm), (ROTATION_RANGE, rotation_deg)))


class ObstaclesPanel(ObstacleEditor):
    """Obstacle list (circles and rectangles editable; any polygon draggable), Add, Radius, box size, Remove."""

    radius_range = RADIUS_RANGE

    def _round(self) -> int:
        return len(self.obstacles.circles)

    def __init__(self, gui, app) -> None:
        self.app, self.gui = app, gui
        gui.add_markdown(
            "Fixtures of the work cell: every planner keeps the links and the platform clear of them "
            "(capsules of the robot's link radius). **Add obstacle** places a circle, **Add box** a "
            "rectangle at the middle of the task; drag any obstacle's square in the scene."
        )
        self.add_btn = gui.add_button("Add obstacle", hint="a circle between the start and the goal")
        self.add_box_btn = gui.add_button(
            "Add box", hint="a rectangle (width x height below) between the start and the goal"
        )
        self.pick = gui.add_dropdown("Obstacle", ("(none)",), initial_value="(none)")
        # no min/max on the number fields: the browser would clamp a typed value; it is checked here and refused
        self.radius = gui.add_number(
            "Radius [mm]",
            DEFAULT_RADIUS_MM,
            step=0.5,
            hint=f"the circle's radius [mm], {RADIUS_RANGE.text()} (default {DEFAULT_RADIUS_MM:g})",
        )
        self.width = gui.add_number(
            "Width [mm]",
            DEFAULT_BOX_MM[0],
            step=0.5,
            hint=f"the box's side along its rotation [mm], {WIDTH_RANGE.text()} (default {DEFAULT_BOX_MM[0]:g})",
        )
        self.height = gui.add_number(
            "Height [mm]",
            DEFAULT_BOX_MM[1],
            step=0.5,
            hint=f"the box's other side [mm], {HEIGHT_RANGE.text()} (default {DEFAULT_BOX_MM[1]:g})",
        )
        self.rotation = gui.add_number(
            "Rotation [deg]",
            0.0,
            step=1.0,
            hint=f"the box's width side from +x, counter-clockwise [deg], {ROTATION_RANGE.text()} (default 0)",
        )
        for w in (self.radius, self.width, self.height, self.rotation):
            w.precision = PRECISION  # else viser takes it from the value and step, and the browser cuts decimals
        self.shape_note = gui.add_markdown("")
        self.remove_btn = gui.add_button("Remove", disabled=True, color="red")
        self.msg = gui.add_markdown("")
        self.handles: list = []
        self._frames: list = []
        self._syncing = False
        self._wire()
        self.width.on_update(lambda _e: self._typed_box(width_mm=self.width.value))
        self.height.on_update(lambda _e: self._typed_box(height_mm=self.height.value))
        self.rotation.on_update(lambda _e: self._typed_box(rotation_deg=self.rotation.value))
        self.sync()

    def _selected_box(self) -> tuple[int, tuple] | None:
        """(polygon index, `rectangle_of` it) of the selected obstacle if it is a rectangle, else None."""
        k, nc = self._selected(), len(self.obstacles.circles)
        if k is None or k < nc:
            return None
        box = rectangle_of(self.obstacles.polygons[k - nc].points)
        return None if box is None else (k - nc, box)

    def _middle(self) -> tuple[float, float]:
        """Where the next added obstacle goes: halfway between start and goal, the k-th one after the first
        ADD_STEP_MM * ceil(k / 2) to alternate sides of the start-goal line, so that added obstacles do not pile up."""
        t = self.app.session.task
        a, b = np.asarray(t.start, float), np.asarray(t.goal, float)
        d = b - a
        perp = np.array([-d[1], d[0]]) / max(float(np.linalg.norm(d)), 1e-12)
        k = len(self.obstacles)
        side = side_step(k)
        x, y = (a + b) / 2.0 + ADD_STEP_MM / 1000.0 * side * perp
        return float(x), float(y)

    def add(self, center: tuple[float, float] | None = None, radius_mm: float | None = None) -> bool:
        """One more circle at `center` [m] (default: halfway between start and goal) with `radius_mm` (default: the
        Radius field), refused in one line outside `RADIUS_RANGE`."""
        c = center if center is not None else self._middle()
        r_mm = radius_mm if radius_mm is not None else self.radius.value
        why = RADIUS_RANGE.problem(r_mm)
        if why:
            self.msg.content = f"**Not added:** {why}"
            return False
        r = float(r_mm) / 1000.0
        try:
            ob = self.obstacles.with_circle(c, r)
        except RmpError as exc:
            self.msg.content = f"**Not added:** {describe_failure(exc)[0]}"
            return False
        ok = self._apply(
            ob,
            f"Added circle {len(ob.circles)} at ({1000 * c[0]:.1f}, {1000 * c[1]:.1f}) mm, radius {1000 * r:.1f} mm.",
        )
        if ok:
            self.pick.value = self.pick.options[len(ob.circles) - 1]
        return ok

    def add_box(
        self,
        center: tuple[float, float] | None = None,
        width_mm: float | None = None,
        height_mm: float | None = None,
        rotation_deg: float | None = None,
    ) -> bool:
        """One more rectangle centred at `center` [m] (default: halfway between start and goal), `width_mm` x
        `height_mm` turned `rotation_deg` (defaults: the panel's fields)."""
        c = center if center is not None else self._middle()
        w, h, a = (
            v if v is not None else f.value
            for v, f in ((width_mm, self.width), (height_mm, self.height), (rotation_deg, self.rotation))
        )
        why = box_problem(w, h, a)
        if why:
            self.msg.content = f"**Not added:** {why}"
            return False
        try:
            ob = self.obstacles.with_polygon(rectangle(c, float(w) / 1000.0, float(h) / 1000.0, math.radians(float(a))))
        except RmpError as exc:
            self.msg.content = f"**Not added:** {describe_failure(exc)[0]}"
            return False
        ok = self._apply(
            ob,
            f"Added box (polygon {len(ob.polygons)}) at ({1000 * c[0]:.1f}, {1000 * c[1]:.1f}) mm, "
            f"{float(w):g} x {float(h):g} mm, rotation {float(a):g} deg.",
        )
        if ok:
            self.pick.value = self.pick.options[len(ob) - 1]
        return ok

    def move(self, k: int, to: tuple[float, float]) -> bool:
        """Obstacle k (0-based, circles first as `Obstacles.name` numbers them) to `to` [m] (a drag): a circle's
        center, a polygon's centroid (the whole polygon translates, its shape kept)."""
        ob, nc = self.obstacles, len(self.obstacles.circles)
        if k < nc:
            return self._apply(
                ob.with_circle_at(k, to, ob.circles[k].radius),
                f"Moved circle {k + 1} to ({1000 * to[0]:.1f}, {1000 * to[1]:.1f}) mm.",
            )
        q = k - nc
        try:
            moved = ob.with_polygon_at(q, translated(ob.polygons[q].points, to))
        except RmpError as exc:  # rounding made it degenerate: it stays, and so does its handle
            self.msg.content = f"**Not moved:** {describe_failure(exc)[0]}"
            self.sync()
            return False
        return self._apply(moved, f"Moved polygon {q + 1} to centroid ({1000 * to[0]:.1f}, {1000 * to[1]:.1f}) mm.")

    def set_radius(self, radius_mm: float) -> bool:
        """The selected circle's radius [mm]."""
        k = self._selected()
        if k is None or k >= len(self.obstacles.circles):
            return False
        c = self.obstacles.circles[k]
        why = RADIUS_RANGE.problem(radius_mm)
        if why:
            self.msg.content = f"**Not changed:** {why}; circle {k + 1} stays as it was"
            return False
        radius_mm = float(radius_mm)
        try:
            ob = self.obstacles.with_circle_at(k, c.center, radius_mm / 1000.0)
        except RmpError as exc:
            self.msg.content = f"**Not changed:** {describe_failure(exc)[0]}"
            return False
        return self._apply(ob, f"Circle {k + 1}: radius {radius_mm:g} mm.")

    def set_box(
        self, width_mm: float | None = None, height_mm: float | None = None, rotation_deg: float | None = None
    ) -> bool:
        """The selected rectangle's width, height [mm] and rotation [deg] about its center (None: as it is); a value
        out of range is refused in one line and the box stays as it was."""
        sel = self._selected_box()
        if sel is None:
            return False
        q, (c, w, h, a) = sel
        w_mm = 1000.0 * w if width_mm is None else width_mm
        h_mm = 1000.0 * h if height_mm is None else height_mm
        a_deg = math.degrees(a) if rotation_deg is None else rotation_deg
        why = box_problem(w_mm, h_mm, a_deg)
        if why:
            self.msg.content = f"**Not applied:** {why}; polygon {q + 1} stays as it was"
            return False
        w_mm, h_mm, a_deg = float(w_mm), float(h_mm), float(a_deg)
        try:
            ob = self.obstacles.with_polygon_at(q, rectangle(c, w_mm / 1000.0, h_mm / 1000.0, math.radians(a_deg)))
        except RmpError as exc:
            self.msg.content = f"**Not applied:** {describe_failure(exc)[0]}"
            return False
        return self._apply(ob, f"Polygon {q + 1}: {w_mm:g} x {h_mm:g} mm, rotation {a_deg:g} deg.")

    def _typed_box(self, **value) -> None:
        """A typed width, height or rotation: the selected box's, else checked as the next Add box's."""
        if self._syncing:
            return
        if self._selected_box() is not None:
            self.set_box(**value)
            return
        why = box_problem(self.width.value, self.height.value, self.rotation.value)
        self.msg.content = f"**Not applied:** {why}" if why else ""

    def _show_pick(self) -> None:
        k, ob = self._selected(), self.obstacles
        self.remove_btn.disabled = k is None
        nc = len(ob.circles)
        sel = self._selected_box()
        fixed = k is not None and k >= nc and sel is None  # a polygon that is not a rectangle
        for w in (self.width, self.height, self.rotation):
            w.disabled = fixed
        self.shape_note.content = (
            f"Polygon {k - nc + 1} is not a rectangle ({len(ob.polygons[k - nc].points)} "
            "points): drag its square to move it; its shape stays as it is."
            if fixed and k is not None  # (fixed: k is a polygon's)
            else ""
        )
        self._syncing = True
        try:
            if k is not None and k < nc:
                self.radius.value = round(1000.0 * ob.circles[k].radius, 4)
            if sel is not None:
                _, (_, w, h, a) = sel
                self.width.value, self.height.value = round(1000.0 * w, 4), round(1000.0 * h, 4)
                shown, deg = float(self.rotation.value), math.degrees(a)
                if abs((shown - deg + 90.0) % 180.0 - 90.0) > 1e-6:  # the field's turn is another box (not +-180)
                    self.rotation.value = round(deg, 4)
        finally:
            self._syncing = False

    def _name(self, q: int) -> str:
        p = self.obstacles.polygons[q].points
        return f"polygon {q + 1} (box)" if rectangle_of(p) is not None else f"polygon {q + 1} ({len(p)} points)"

    def sync(self) -> None:
        """The dropdown and one plane handle per obstacle (a circle's at its center, a polygon's at its centroid),
        from the task's obstacles."""
        ob = self.obstacles
        names = [f"circle {i + 1}" for i in range(len(ob.circles))] + [self._name(q) for q in range(len(ob.polygons))]
        self._list(names)
        scene = self.app.server.scene
        for node in self.handles + self._frames:
            node.remove()
        self.handles, self._frames = [], []
        off = plane_slider_offset(HANDLE_SCALE)
        at = [c.center for c in ob.circles] + [centroid(q.points) for q in ob.polygons]
        for k, xy in enumerate(at):
            # as the endpoints': the frame shifts the control so that its plane square is centred on the obstacle
            self._frames.append(
                scene.add_frame(f"/obstacle_{k}_frame", show_axes=False, position=(-off[0], -off[1], 0.0))
            )
            h = scene.add_transform_controls(
                f"/obstacle_{k}_frame/handle",
                scale=HANDLE_SCALE,
                active_axes=(True, True, False),
                disable_axes=True,
                disable_rotations=True,
                position=(*xy, Z_HANDLE),
            )
            h.on_update(self._dragged(k, h, 2))
            self.handles.append(h)
        self._show_pick()
