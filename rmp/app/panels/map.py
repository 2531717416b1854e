"""The Map tab: which map, visibility, opacity, legend, and the default top view."""

from __future__ import annotations

import numpy as np


class MapPanel:
    """The Map tab: which map, visibility, opacity, the legend, and the default top view."""

    def __init__(self, gui) -> None:
        self.field = gui.add_dropdown("Show", ("failure", "conditioning"), initial_value="failure")
        self.map_visible = gui.add_checkbox("Visible", True)
        self.opacity = gui.add_slider("Opacity", 0.1, 1.0, 0.05, 1.0)
        self.legend = gui.add_image(np.zeros((2, 2, 3), np.uint8), label="Legend")
        self.legend_note = gui.add_markdown("")
        self.top_view_btn = gui.add_button("Top view", hint="back to the default top-down view (all tabs)")
        gui.add_markdown("*Grid: 10 mm cells, 50 mm sections, labels in mm. The camera is near-orthographic "
                         "(15 deg field of view from about 3 m).*")
