"""The Obstacles tab for a spatial robot (a Delta): add a sphere or a box, drag any of them in 3-D by its handle (three
arrows and three plane squares at its centre), set a sphere's radius or a box's edge lengths and turn about z, remove
one. Every edit becomes the session's obstacles (`rmp.collision.obstacles.Obstacles`: spheres and boxes, as an
obstacle file's [[sphere]] and [[box]]), redraws them and marks the plan stale, as the planar tab does
(`rmp.app.panels.obstacles`). Values are typed in mm and degrees; a value out of range is refused in one line and the
obstacle stays as it was."""

from __future__ import annotations

import numpy as np

from rmp.app.panels.editor import NONE, ObstacleEditor, side_step
from rmp.app.panels.obstacles import PRECISION, ROTATION_RANGE
from rmp.app.panels.typed import Range, first_problem
from rmp.collision.solids import Triple
from rmp.errors import RmpError
from rmp.io.guard import describe_failure

DEFAULT_RADIUS_MM = 40.0  # an added sphere's radius [mm]
DEFAULT_SIZE_MM = (100.0, 100.0, 100.0)  # an added box's edge lengths along x, y, z [mm]
ADD_STEP_MM = 120.0  # [mm] added obstacles step away from the start-goal line's middle by this, side by side
RADIUS_RANGE = Range("radius", 0.5, 1000.0, "mm")
SIZE_RANGES = tuple(Range(f"size along {a}", 0.5, 2000.0, "mm") for a in "xyz")
HANDLE_SCALE = 0.12  # the transform control's size (the endpoints' is 0.2)


def size_problem(size_mm, rotation_deg) -> str | None:
    """Why a typed box (edge lengths x, y, z [mm], turn [deg]) cannot be applied (one line), or None."""
    try:
        values = [float(v) for v in size_mm]
    except (TypeError, ValueError):
        return f"size must be three numbers [mm], got {size_mm!r}"
    if len(values) != 3:
        return f"size must be three numbers [mm], got {size_mm!r}"
    return first_problem((*zip(SIZE_RANGES, values, strict=True), (ROTATION_RANGE, rotation_deg)))


class SolidsPanel(ObstacleEditor):
    """Obstacle list (spheres, then boxes), Add sphere, Add box, Radius, Size, Rotation, Remove; a 3-D handle each."""

    radius_range = RADIUS_RANGE

    def _round(self) -> int:
        return len(self.obstacles.spheres)

    def __init__(self, gui, app) -> None:
        self.app, self.gui = app, gui
        gui.add_markdown(
            "Fixtures of the work cell, in 3-D: every planner keeps the upper arms, the forearms (capsules of the "
            "robot's link radius) and the platform clear of them. **Add sphere** and **Add box** place one at the "
            "middle of the task; drag any obstacle's arrows or squares in the scene."
        )
        self.add_btn = gui.add_button("Add sphere", hint="a ball (radius below) between the start and the goal")
        self.add_box_btn = gui.add_button("Add box", hint="a box (size below) between the start and the goal")
        self.pick = gui.add_dropdown("Obstacle", (NONE,), initial_value=NONE)
        # no min/max on the fields: the browser would clamp a typed value; it is checked here and refused
        self.radius = gui.add_number(
            "Radius [mm]",
            DEFAULT_RADIUS_MM,
            step=0.5,
            hint=f"the sphere's radius [mm], {RADIUS_RANGE.text()} (default {DEFAULT_RADIUS_MM:g})",
        )
        self.size = gui.add_vector3(
            "Size x, y, z [mm]",
            DEFAULT_SIZE_MM,
            step=0.5,
            hint=f"the box's edge lengths along its own axes [mm], each {SIZE_RANGES[0].text()}",
        )
        self.rotation = gui.add_number(
            "Rotation [deg]",
            0.0,
            step=1.0,
            hint=f"the box's turn about the vertical through its centre [deg], {ROTATION_RANGE.text()} (default 0)",
        )
        for w in (self.radius, self.size, self.rotation):
            w.precision = PRECISION
        self.remove_btn = gui.add_button("Remove", disabled=True, color="red")
        self.msg = gui.add_markdown("")
        self.handles: list = []
        self._syncing = False
        self._wire()
        self.size.on_update(lambda _e: self._typed_box(size_mm=self.size.value))
        self.rotation.on_update(lambda _e: self._typed_box(rotation_deg=self.rotation.value))
        self.sync()

    def _middle(self) -> Triple:
        """Where the next added obstacle goes: halfway between start and goal, the k-th one after the first
        ADD_STEP_MM * ceil(k / 2) to alternate sides of the start-goal line (across it, horizontally)."""
        t = self.app.session.task
        a, b = np.array([*t.start, t.alpha_start], float), np.array([*t.goal, t.alpha_goal], float)
        d = (b - a)[:2]
        n = float(np.linalg.norm(d))
        across = np.array([-d[1], d[0], 0.0]) / n if n > 1e-9 else np.array([0.0, 1.0, 0.0])
        k = len(self.obstacles)
        side = side_step(k)
        x, y, z = (a + b) / 2.0 + ADD_STEP_MM / 1000.0 * side * across
        return float(x), float(y), float(z)

    def _new(self, build, what: str, sphere: bool) -> bool:
        """Make `build()` (the obstacles with one more sphere, or box) the task's and select the new one; refused in
        one line if it raises."""
        try:
            ob = build()
        except RmpError as exc:
            self.msg.content = f"**Not added:** {describe_failure(exc)[0]}"
            return False
        ok = self._apply(ob, what)
        if ok:
            self.pick.value = self.pick.options[len(ob.spheres) - 1 if sphere else len(ob) - 1]
        return ok

    def add(self, center: Triple | None = None, radius_mm: float | None = None) -> bool:
        """One more sphere at `center` [m] (default: halfway between start and goal) with `radius_mm` (default: the
        Radius field), refused in one line outside `RADIUS_RANGE`."""
        c = center if center is not None else self._middle()
        r_mm = radius_mm if radius_mm is not None else self.radius.value
        why = RADIUS_RANGE.problem(r_mm)
        if why:
            self.msg.content = f"**Not added:** {why}"
            return False
        k = len(self.obstacles.spheres) + 1
        text = f"Added sphere {k} at {_mm(c)} mm, radius {float(r_mm):g} mm."
        return self._new(lambda: self.obstacles.with_sphere(c, float(r_mm) / 1000.0), text, True)

    def add_box(
        self, center: Triple | None = None, size_mm: Triple | None = None, rotation_deg: float | None = None
    ) -> bool:
        """One more box centred at `center` [m] (default: halfway between start and goal), edge lengths `size_mm`
        [mm] turned `rotation_deg` [deg] about z (defaults: the panel's fields)."""
        c = center if center is not None else self._middle()
        s = size_mm if size_mm is not None else self.size.value
        a = rotation_deg if rotation_deg is not None else self.rotation.value
        why = size_problem(s, a)
        if why:
            self.msg.content = f"**Not added:** {why}"
            return False
        size = _metres(s)
        k = len(self.obstacles.boxes) + 1
        text = f"Added box {k} at {_mm(c)} mm, {' x '.join(f'{float(v):g}' for v in s)} mm, rotation {float(a):g} deg."
        return self._new(lambda: self.obstacles.with_box(c, size, float(a)), text, False)

    def move(self, k: int, to: Triple) -> bool:
        """Obstacle k (0-based, spheres first as `Obstacles.name` numbers them) to centre `to` [m] (a drag); its size
        stays."""
        ob, ns = self.obstacles, len(self.obstacles.spheres)
        try:
            if k < ns:
                moved, what = ob.with_sphere(to, ob.spheres[k].radius, k), f"sphere {k + 1}"
            else:
                b = ob.boxes[k - ns]
                moved, what = ob.with_box(to, b.size, b.rotation_deg, k - ns), f"box {k - ns + 1}"
        except RmpError as exc:  # dragged beyond what a file may hold: it stays, and so does its handle
            self.msg.content = f"**Not moved:** {describe_failure(exc)[0]}"
            self.sync()
            return False
        return self._apply(moved, f"Moved {what} to {_mm(to)} mm.")

    def set_radius(self, radius_mm: float) -> bool:
        """The selected sphere's radius [mm]."""
        k = self._selected()
        if k is None or k >= len(self.obstacles.spheres):
            return False
        why = RADIUS_RANGE.problem(radius_mm)
        if why:
            self.msg.content = f"**Not changed:** {why}; sphere {k + 1} stays as it was"
            return False
        s = self.obstacles.spheres[k]
        ob = self.obstacles.with_sphere(s.center, float(radius_mm) / 1000.0, k)
        return self._apply(ob, f"Sphere {k + 1}: radius {float(radius_mm):g} mm.")

    def set_box(self, size_mm: Triple | None = None, rotation_deg: float | None = None) -> bool:
        """The selected box's edge lengths [mm] and turn about z [deg] (None: as it is); a value out of range is
        refused in one line and the box stays as it was."""
        k, ns = self._selected(), len(self.obstacles.spheres)
        if k is None or k < ns:
            return False
        b = self.obstacles.boxes[k - ns]
        a = b.rotation_deg if rotation_deg is None else rotation_deg
        # the size as it is (a box from a file may exceed the typed range), else the typed one, checked
        why = ROTATION_RANGE.problem(a) if size_mm is None else size_problem(size_mm, a)
        if why:
            self.msg.content = f"**Not applied:** {why}; box {k - ns + 1} stays as it was"
            return False
        size = b.size if size_mm is None else _metres(size_mm)
        ob = self.obstacles.with_box(b.center, size, float(a), k - ns)
        text = f"Box {k - ns + 1}: {' x '.join(f'{1000 * v:g}' for v in size)} mm, rotation {float(a):g} deg."
        return self._apply(ob, text)

    def _typed_box(self, **value) -> None:
        """A typed size or rotation: the selected box's, else checked as the next Add box's."""
        if self._syncing:
            return
        k = self._selected()
        if k is not None and k >= len(self.obstacles.spheres):
            self.set_box(**value)
            return
        why = size_problem(self.size.value, self.rotation.value)
        self.msg.content = f"**Not applied:** {why}" if why else ""

    def _show_pick(self) -> None:
        k, ob = self._selected(), self.obstacles
        self.remove_btn.disabled = k is None
        self._syncing = True
        try:
            if k is not None and k < len(ob.spheres):
                self.radius.value = round(1000.0 * ob.spheres[k].radius, 4)
            elif k is not None:
                b = ob.boxes[k - len(ob.spheres)]
                self.size.value = tuple(round(1000.0 * v, 4) for v in b.size)
                self.rotation.value = round(b.rotation_deg, 4)
        finally:
            self._syncing = False

    def sync(self) -> None:
        """The dropdown and one 3-D handle per obstacle at its centre, from the task's obstacles."""
        ob = self.obstacles
        names = [f"sphere {i + 1}" for i in range(len(ob.spheres))] + [f"box {i + 1}" for i in range(len(ob.boxes))]
        self._list(names)
        for node in self.handles:
            node.remove()
        self.handles = []
        scene = self.app.server.scene
        for k, c in enumerate([s.center for s in ob.spheres] + [b.center for b in ob.boxes]):
            h = scene.add_transform_controls(
                f"/obstacle_{k}",
                scale=HANDLE_SCALE,
                disable_rotations=True,
                depth_test=False,  # seen through the obstacle it moves
                position=tuple(c),
            )
            h.on_update(self._dragged(k, h, 3))
            self.handles.append(h)
        self._show_pick()


def _mm(p) -> str:
    """A point [m] as "(x, y, z)" in mm, 0.1 mm."""
    return "(" + ", ".join(f"{1000 * float(v):.1f}" for v in p) + ")"


def _metres(size_mm) -> Triple:
    """Three lengths [mm] (checked by `size_problem`) in metres."""
    x, y, z = (float(v) / 1000.0 for v in size_mm)
    return x, y, z
