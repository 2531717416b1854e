"""The map on screen: its texture (cached per alpha and field), the threshold contour on it, and its legend at the
top of the panel (quantity, unit, source, the contour's name). `App.refresh_map` calls `MapView.refresh`."""

from __future__ import annotations

import threading
from collections import OrderedDict

import numpy as np

from rmp.app.wording import third_words
from rmp.planning.task import threshold_for
from rmp.report.mapstyle import contour_segments, legend_image, threshold_contour

SHOWN = {"failure": "P̄_F", "conditioning": "ICN"}  # the map's quantity, in the app's symbols
TEXTURES_KEPT = 24  # map textures cached (one per alpha and field, ~4 MB each)


def map_source(layer, third=None) -> str:
    """Where a layer's values come from, in words (`third`: the pose's third coordinate; a length's layers lie
    between the map's slices, an angle's between its orientations)."""
    between = "slices" if third is not None and not third.angle else "orientations"
    return (
        "the stored map (Monte Carlo)"
        if layer.stored
        else f"the {layer.estimator} estimator (between the map's {between})"
    )


class MapView:
    """The map texture, its contour and the legend widgets (`legend`, an image, and `legend_note`)."""

    def __init__(self, app, gui) -> None:
        self.app = app
        self.legend = gui.add_image(np.zeros((2, 2, 3), np.uint8), label="Map legend")
        self.legend_note = gui.add_markdown("")
        self._textures: OrderedDict[tuple[float, str], object] = OrderedDict()
        self._contours: OrderedDict[tuple[float, float], list] = OrderedDict()
        self._lock = threading.Lock()
        self._shown: tuple = ()
        self.contour_label = ""

    def texture(self, layer, field: str):
        """The layer's texture (`rmp.report.scene.map_texture`), the TEXTURES_KEPT most recent kept."""
        s = self.app.session
        key = (s.layers.key(layer.alpha), field)
        with self._lock:
            if key in self._textures:
                self._textures.move_to_end(key)
                return self._textures[key]
        img = self.app.view.sc.map_texture(s.fmap, layer, field)
        with self._lock:
            self._textures[key] = img
            while len(self._textures) > TEXTURES_KEPT:
                self._textures.popitem(last=False)
        return img

    def threshold_at(self, alpha: float) -> tuple[float, str]:
        """The ICN threshold of the task's strategy at `alpha` [rad] and its name (CICN or Reliable CICN)."""
        s = self.app.session
        thr, label = threshold_for(s.task.strategy, s.fmap.cicn, s.reliable_cicn(alpha))
        return float(thr.at(alpha)), label

    def contour(self, layer, level: float) -> list:
        """The threshold contour's polylines on `layer` (cached)."""
        key = (self.app.session.layers.key(layer.alpha), round(level, 12))
        with self._lock:
            if key in self._contours:
                return self._contours[key]
        lines = threshold_contour(self.app.session.fmap.xy, layer.triangles, layer.icn, level)
        with self._lock:
            self._contours[key] = lines
            while len(self._contours) > TEXTURES_KEPT:
                self._contours.popitem(last=False)
        return lines

    def refresh(self) -> None:
        """Show the selected field at `App.map_alpha` with the threshold contour and its legend. Callbacks may
        overlap: a result whose alpha or field is no longer wanted when it is ready is not shown."""
        a, mt = self.app, self.app.map_tab
        alpha, whose = a.map_alpha()
        field = mt.field.value
        layer = a.session.map_layer(alpha)
        img = self.texture(layer, field)
        _, vmin, vmax = layer.display_field(field)
        level, name = self.threshold_at(alpha)
        lines = self.contour(layer, level)
        third = a.session.fmap.third
        self.contour_label = f"ICN = {name} {level:.4f} at {third_words(alpha, third)} (the threshold in use)"
        source = map_source(layer, a.session.fmap.third)
        bar = legend_image(field, vmin, round(vmax, 4), source, self.contour_label)
        with self._lock:
            if a.map_alpha()[0] != alpha or mt.field.value != field:
                return  # a newer request draws its own
            shown = (a.session.layers.key(layer.alpha), field, mt.opacity.value, mt.map_visible.value, level)
            if shown != self._shown:  # the texture is sent only when it changes (~1 MB)
                if a.view.spatial:  # the slice at its height
                    a.view.show_map(img, mt.opacity.value, mt.map_visible.value, height=alpha)
                else:
                    a.view.show_map(img, mt.opacity.value, mt.map_visible.value)
                a.view.show_contour(contour_segments(lines), mt.map_visible.value)
                self.legend.image = bar
                self._shown = shown
            # what the legend image does not say (its title names the quantity and source, its swatch the line)
            self.legend_note.content = (
                f"*{SHOWN[field]} at {third_words(alpha, third, sep=' = ')} ({whose}), from {source}; danger at the "
                "yellow end; holes and the outside are not drawn.*"
            )
