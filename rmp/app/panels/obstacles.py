"""The Obstacles tab: add a circular fixture, drag it with a plane handle, set its radius, remove it. Every edit
becomes the session's obstacles (`rmp.obstacles.Obstacles`), redraws them and marks the plan stale."""

from __future__ import annotations

import numpy as np

from rmp.errors import RmpError
from rmp.guard import describe_failure
from rmp.scene import plane_slider_offset

DEFAULT_RADIUS_MM = 15.0
HANDLE_SCALE = 0.08  # the plane square of an obstacle's handle (smaller than the endpoints')
Z_HANDLE = 0.004


class ObstaclesPanel:
    """Obstacle list (circles editable; polygons from a file are shown and removable), Add, Radius, Remove."""

    def __init__(self, gui, app) -> None:
        self.app, self.gui = app, gui
        gui.add_markdown("Fixtures of the work cell: every planner keeps the links and the platform clear of them "
                         "(capsules of the robot's link radius). **Add obstacle** places a circle at the middle of the "
                         "task; drag its square in the scene.")
        self.add_btn = gui.add_button("Add obstacle", hint="a circle between the start and the goal")
        self.pick = gui.add_dropdown("Obstacle", ("(none)",), initial_value="(none)")
        self.radius = gui.add_number("Radius [mm]", DEFAULT_RADIUS_MM, min=0.5, max=200.0, step=0.5)
        self.remove_btn = gui.add_button("Remove", disabled=True, color="red")
        self.msg = gui.add_markdown("")
        self.handles: list = []
        self._frames: list = []
        self._syncing = False
        self.add_btn.on_click(lambda _e: self.add())
        self.remove_btn.on_click(lambda _e: self.remove())
        self.radius.on_update(lambda _e: None if self._syncing else self.set_radius(float(self.radius.value)))
        self.pick.on_update(lambda _e: self._show_pick())
        self.sync()

    @property
    def obstacles(self):
        return self.app.session.task.obstacles

    def _selected(self) -> int | None:
        names = list(self.pick.options)
        if self.pick.value not in names or self.pick.value == "(none)":
            return None
        return names.index(self.pick.value)

    def _apply(self, obstacles, text: str) -> bool:
        """Make `obstacles` the task's, redraw, mark the plan stale; False (and the reason) if refused."""
        if self.app.session.running:
            self.msg.content = "**Not changed:** a plan is running; press Stop first."
            return False
        self.app.session.update(obstacles=obstacles)
        self.app.obstacle_view.draw()
        self.sync()
        self.app.draw_mechanism(self.app._focus_pose())
        self.app.refresh_task()
        self.msg.content = text
        return True

    def add(self, center: tuple[float, float] | None = None, radius_mm: float | None = None) -> bool:
        """One more circle at `center` [m] (default: halfway between start and goal) with `radius_mm`."""
        t = self.app.session.task
        c = center if center is not None else tuple((np.asarray(t.start) + np.asarray(t.goal)) / 2.0)
        r = (radius_mm if radius_mm is not None else float(self.radius.value)) / 1000.0
        try:
            ob = self.obstacles.with_circle(c, r)
        except RmpError as exc:
            self.msg.content = f"**Not added:** {describe_failure(exc)[0]}"
            return False
        ok = self._apply(ob, f"Added circle {len(ob.circles)} at ({1000 * c[0]:.1f}, {1000 * c[1]:.1f}) mm, "
                             f"radius {1000 * r:.1f} mm.")
        if ok:
            self.pick.value = self.pick.options[len(ob.circles) - 1]
        return ok

    def move(self, k: int, center: tuple[float, float]) -> bool:
        """Circle k (0-based) to `center` [m] (a drag)."""
        c = self.obstacles.circles[k]
        return self._apply(self.obstacles.with_circle_at(k, center, c.radius),
                           f"Moved circle {k + 1} to ({1000 * center[0]:.1f}, {1000 * center[1]:.1f}) mm.")

    def set_radius(self, radius_mm: float) -> bool:
        """The selected circle's radius [mm]."""
        k = self._selected()
        if k is None or k >= len(self.obstacles.circles):
            return False
        c = self.obstacles.circles[k]
        try:
            ob = self.obstacles.with_circle_at(k, c.center, radius_mm / 1000.0)
        except RmpError as exc:
            self.msg.content = f"**Not changed:** {describe_failure(exc)[0]}"
            return False
        return self._apply(ob, f"Circle {k + 1}: radius {radius_mm:g} mm.")

    def remove(self) -> bool:
        """Remove the selected obstacle."""
        k = self._selected()
        if k is None:
            return False
        return self._apply(self.obstacles.without(k), f"Removed {self.pick.value}.")

    def _show_pick(self) -> None:
        k = self._selected()
        self.remove_btn.disabled = k is None
        if k is not None and k < len(self.obstacles.circles):
            self._syncing = True
            try:
                self.radius.value = round(1000.0 * self.obstacles.circles[k].radius, 4)
            finally:
                self._syncing = False

    def sync(self) -> None:
        """The dropdown and one plane handle per circle, from the task's obstacles."""
        ob = self.obstacles
        names = [f"circle {i + 1}" for i in range(len(ob.circles))] + \
                [f"polygon {i + 1} ({len(q.points)} points)" for i, q in enumerate(ob.polygons)]
        keep = self.pick.value if self.pick.value in names else (names[-1] if names else "(none)")
        self.pick.options = tuple(names) or ("(none)",)
        self.pick.value = keep
        scene = self.app.server.scene
        for node in self.handles + self._frames:
            node.remove()
        self.handles, self._frames = [], []
        off = plane_slider_offset(HANDLE_SCALE)
        for k, c in enumerate(ob.circles):
            # as the endpoints': the frame shifts the control so that its plane square is centred on the circle
            self._frames.append(scene.add_frame(f"/obstacle_{k}_frame", show_axes=False,
                                                position=(-off[0], -off[1], 0.0)))
            h = scene.add_transform_controls(f"/obstacle_{k}_frame/handle", scale=HANDLE_SCALE,
                                             active_axes=(True, True, False), disable_axes=True,
                                             disable_rotations=True, position=(*c.center, Z_HANDLE))
            h.on_update(self._dragged(k, h))
            self.handles.append(h)
        self._show_pick()

    def _dragged(self, k: int, handle):
        def on_update(event) -> None:
            if getattr(event, "phase", "end") != "end":  # move once per drag, when it is let go
                return
            self.move(k, (float(handle.position[0]), float(handle.position[1])))

        return on_update
