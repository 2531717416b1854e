"""The map readout: x, y [mm], alpha [deg], ICN and P_bar_F of the shown map at the point under the cursor.

Two ways to point: **hover** (`rmp.app.hover`: a script in the browser reports the pointer, as viser 1.1
sends no pointer moves itself) and a **click** on the map (viser's own scene click: what still works where the
hover script cannot run). The readout sits under the legend, above the tabs; a
small cyan dot marks the point. The values are those the map draws there (`rmp.maps.layer.read_layer`: linear on
the lattice triangle), at the alpha the map shows.
"""

from __future__ import annotations

import threading

import numpy as np

from rmp.app.hover import HoverBridge
from rmp.app.mapview import map_source
from rmp.app.scene_view import Z_MAP, Z_PATH
from rmp.app.wording import third_words
from rmp.arch.poses import PLANAR
from rmp.maps.layer import MapReading, read_layer
from rmp.reliability.intervals import clopper_pearson, fmt_p
from rmp.report.mapstyle import TINY_TEXT, percent

PROBE_RGB = (0, 200, 230)  # the dot at the point read: cyan, not a map, path or mechanism colour
LEFT = " *(the last reading: the pointer has left the map)*"
HINT = (
    "*Map readout: point at the map (or click it) for x, y [mm], α [°], ICN and P̄_F under the cursor, "
    "read from the map shown.*"
)


def on_plane(origin, direction, z: float = Z_MAP) -> tuple[float, float] | None:
    """Where the ray origin + t * direction (t >= 0, world coordinates [m]) meets the plane at height z, or None
    when it runs parallel to it or away from it."""
    o, d = np.asarray(origin, float), np.asarray(direction, float)
    if abs(d[2]) < 1e-12:
        return None
    t = (z - o[2]) / d[2]
    if not t >= 0.0:
        return None
    p = o + t * d
    return float(p[0]), float(p[1])


def reading_text(r: MapReading | None, x: float, y: float, alpha: float, source: str, coord=PLANAR[2]) -> str:
    """The readout line: the point [mm], the map's alpha [deg], ICN and P_bar_F, where the values come from.
    A zero Monte Carlo fraction is shown as its 95 % bound, an estimator's zero as < 1e-9 %."""
    where = f"x {1000 * x:.1f} mm, y {1000 * y:.1f} mm, {third_words(alpha, coord)}"
    if r is None:
        return f"*Map at {where}:* nothing drawn there (outside the workspace or in a hole at this {coord.symbol})."
    if r.n_samples is not None and r.p_f == 0.0:
        pf = fmt_p(0.0, clopper_pearson(0, r.n_samples), percent=True) + f" (0 of {r.n_samples:,} robots)"
    elif r.p_f == 0.0:
        pf = TINY_TEXT
    else:
        pf = percent(r.p_f)
    return f"*Map at {where}:* ICN {r.icn:.4f}, P̄_F {pf}, from {source}."


class MapProbe:
    """The readout widget under the legend, the dot in the scene, and the scene's click callback and the hover
    bridge."""

    def __init__(self, app, gui) -> None:
        self.app = app
        third = app.session.fmap.third  # a spatial robot's z in mm, not an angle
        self.text = gui.add_markdown(HINT if third.angle else HINT.replace("α [°]", f"{third.symbol} [mm]"))
        self.dot = app.server.scene.add_icosphere(
            "/map/probe", radius=0.004, color=PROBE_RGB, position=(0.0, 0.0, Z_PATH + 0.001), visible=False
        )
        self.point: tuple[float, float] | None = None
        self.suppressed = False  # a picture is being rendered: the dot stays hidden
        self._lock = threading.Lock()
        # a scene-wide click, not the map node's: a clickable node gets viser's hover highlight, which draws a
        # yellow bar across the map
        app.server.scene.on_click()(self._clicked)
        self.hover = HoverBridge(app.server, gui, self._ray, self.leave)

    def _plane(self) -> float:
        """The height [m] of the map's plane: a spatial robot's slice, else the flat map's."""
        v = self.app.view
        return float(getattr(v, "map_height", Z_MAP)) if v.spatial else Z_MAP

    def _ray(self, origin, direction) -> None:
        p = on_plane(origin, direction, self._plane())
        if p is not None:
            self.read(*p)

    def _clicked(self, event) -> None:
        p = on_plane(event.ray_origin, event.ray_direction, self._plane())
        if p is not None:
            self.read(*p)

    def read(self, x: float, y: float) -> str:
        """Show the shown map's values at (x, y) [m]; returns the line."""
        a = self.app
        with self._lock:  # hover (thread pool), click and map refreshes: the last one written is the newest
            alpha, _ = a.map_alpha()
            layer = a.session.map_layer(alpha)
            line = reading_text(
                read_layer(a.fmap, layer, x, y), x, y, alpha, map_source(layer, a.fmap.third), a.fmap.third
            )
            self.text.content = line
            self.point = (x, y)
            self.dot.position = (x, y, self._plane() + Z_PATH + 0.001)
            self.dot.visible = not self.suppressed
        return line

    def leave(self) -> None:
        """The pointer left the 3D view: the dot goes, the line says it is the last reading."""
        with self._lock:
            self.dot.visible = False
            if self.point is not None and LEFT not in self.text.content:
                self.text.content += LEFT

    def refresh(self) -> None:
        """The map changed (alpha, field, a new map): the point read is read again (the dot stays as it was)."""
        if self.point is not None:
            shown, left = self.dot.visible, LEFT in self.text.content
            self.read(*self.point)
            if left:
                self.leave()
            self.dot.visible = shown and not self.suppressed
