"""The Map tab: which map, visibility, opacity, and the default top view (the legend is at the top of the panel,
`rmp.app.mapview`)."""

from __future__ import annotations


class MapPanel:
    """The Map tab: which map, visibility, opacity, and the default top view."""

    def __init__(self, gui, legend, legend_note) -> None:
        self.legend, self.legend_note = legend, legend_note  # shown above the tabs, always in view
        self.field = gui.add_dropdown("Show", ("failure", "conditioning"), initial_value="failure")
        self.map_visible = gui.add_checkbox("Visible", True)
        self.opacity = gui.add_slider("Opacity", 0.1, 1.0, 0.05, 1.0)
        self.top_view_btn = gui.add_button("Top view", hint="back to the default top-down view (all tabs)")
        gui.add_markdown(
            "*Grid: 10 mm cells, 50 mm sections, labels in mm. The camera is near-orthographic "
            "(15° field of view from about 3,000 mm).*"
        )
