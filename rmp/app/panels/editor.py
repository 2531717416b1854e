"""What the two Obstacles tabs share (`rmp.app.panels.obstacles` for a planar robot, `rmp.app.panels.solids` for a
spatial one): applying an edit, the dropdown of obstacles, Remove, and the handles that move an obstacle once a
drag is let go."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

from rmp.app.panels.typed import Range
from rmp.collision.obstacles import Obstacles

NONE = "(none)"  # the dropdown's entry when there is no obstacle


def side_step(k: int) -> float:
    """How many steps aside (signed: alternate sides of the start-goal line) the obstacle added after k others
    goes: 0, +1, -1, +2, -2, ..."""
    return (k + 1) // 2 * (1.0 if k % 2 else -1.0)


def apply_obstacles(panel, obstacles: Obstacles, text: str) -> bool:
    """Make `obstacles` the task's, redraw them and the panel's handles (`panel.sync`), mark the plan stale, say
    `text` in `panel.msg`; False (and the reason) while a plan runs."""
    app = panel.app
    if app.session.running:
        panel.msg.content = "**Not changed:** a plan is running; press Stop first."
        return False
    app.session.update(obstacles=obstacles)
    app.obstacle_view.draw()
    panel.sync()
    app.draw_mechanism(app._focus_pose())
    app.refresh_task()
    panel.msg.content = text
    return True


class ObstacleEditor(ABC):
    """The shared part of an Obstacles tab: a subclass makes the widgets named below (`pick` a dropdown, `msg` a
    markdown, `handles` the scene's transform controls) and defines the abstract methods."""

    app: Any
    pick: Any
    msg: Any
    radius: Any  # the Radius [mm] field
    add_btn: Any  # adds a round obstacle (a circle, a sphere)
    add_box_btn: Any
    remove_btn: Any
    handles: list
    radius_range: Range
    _syncing: bool

    @abstractmethod
    def _round(self) -> int:
        """How many round obstacles (circles, spheres) come first in the numbering."""

    @abstractmethod
    def add(self) -> bool:
        """One more round obstacle, where the panel puts it."""

    @abstractmethod
    def add_box(self) -> bool:
        """One more box, where the panel puts it."""

    @abstractmethod
    def set_radius(self, radius_mm: float) -> bool:
        """The picked round obstacle's radius [mm]."""

    @abstractmethod
    def _show_pick(self) -> None:
        """The fields and Remove for the picked obstacle."""

    def _wire(self) -> None:
        """The buttons, the Radius field and the dropdown to their methods."""
        self.add_btn.on_click(lambda _e: self.add())
        self.add_box_btn.on_click(lambda _e: self.add_box())
        self.remove_btn.on_click(lambda _e: self.remove())
        self.radius.on_update(lambda _e: self._typed_radius())
        self.pick.on_update(lambda _e: self._show_pick())

    def _typed_radius(self) -> None:
        """A typed radius: the picked round obstacle's, else checked as the next one added."""
        if self._syncing:
            return
        k = self._selected()
        if k is not None and k < self._round():
            self.set_radius(self.radius.value)
            return
        why = self.radius_range.problem(self.radius.value)
        self.msg.content = f"**Not applied:** {why}" if why else ""

    @abstractmethod
    def sync(self) -> None:
        """The dropdown and the handles from the task's obstacles."""

    @abstractmethod
    def move(self, k: int, to: tuple) -> bool:
        """Obstacle k to `to` [m] (a drag let go)."""

    @property
    def obstacles(self) -> Obstacles:
        return self.app.session.task.obstacles

    def _selected(self) -> int | None:
        """The picked obstacle's index (as `Obstacles.name` numbers them), or None."""
        names = list(self.pick.options)
        value = self.pick.value
        return None if value not in names or value == NONE else names.index(value)

    def _apply(self, obstacles: Obstacles, text: str) -> bool:
        """Make `obstacles` the task's (`apply_obstacles`)."""
        return apply_obstacles(self, obstacles, text)

    def _list(self, names: list[str]) -> None:
        """The dropdown's entries: `names`, the picked one kept if it is still there, else the last."""
        keep = self.pick.value if self.pick.value in names else (names[-1] if names else NONE)
        self.pick.options = tuple(names) or (NONE,)
        self.pick.value = keep

    def remove(self) -> bool:
        """Remove the picked obstacle."""
        k = self._selected()
        if k is None:
            return False
        return self._apply(self.obstacles.without(k), f"Removed {self.pick.value}.")

    def _dragged(self, k: int, handle, dims: int):
        """The handle's update callback: obstacle k moves to where the handle is let go (its first `dims`
        coordinates, `move`), not on every step of the drag."""

        def on_update(event) -> None:
            if getattr(event, "phase", "end") != "end":
                return
            if not self.move(k, tuple(float(v) for v in handle.position[:dims])):
                self.sync()  # refused (a plan runs, a bad place): the handle goes back to its obstacle

        return on_update
