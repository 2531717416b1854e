"""The Map tab: which map, visibility, opacity, and the default top view (the legend is at the top of the panel,
`rmp.app.mapview`); for a spatial robot also the slider of the z-slice shown, and its default view is from the
front right."""

from __future__ import annotations

SLICE_STEP = 1.0  # [mm] the slice slider's step


class MapPanel:
    """The Map tab: which map, visibility, opacity, and the default top view; `slices` (a spatial robot's map: the
    slices' z [m]) adds the slider `slice` [mm] of the z shown between them (None: no slider)."""

    def __init__(self, gui, legend, legend_note, slices=None, start: float = 0.0) -> None:
        self.legend, self.legend_note = legend, legend_note  # shown above the tabs, always in view
        self.field = gui.add_dropdown("Show", ("failure", "conditioning"), initial_value="failure")
        self.slice = None
        if slices is not None:
            mm = sorted(round(1000.0 * float(z), 6) for z in slices)
            self.slice = gui.add_slider(
                "Map slice z [mm]",
                mm[0],
                max(mm[-1], mm[0] + SLICE_STEP),
                SLICE_STEP,
                min(max(round(1000.0 * start, 6), mm[0]), mm[-1]),
                marks=tuple((v, f"{v:g}") for v in mm),
                hint="the height of the map's slice shown: the map's own slices (marks), the estimator's in between",
            )
        self.map_visible = gui.add_checkbox("Visible", True)
        self.opacity = gui.add_slider("Opacity", 0.1, 1.0, 0.05, 1.0)
        if slices is None:
            self.top_view_btn = gui.add_button("Top view", hint="back to the default top-down view (all tabs)")
            gui.add_markdown(
                "*Grid: 10 mm cells, 50 mm sections, labels in mm. The camera is near-orthographic "
                "(15° field of view from about 3,000 mm).*"
            )
        else:
            self.top_view_btn = gui.add_button("Default view", hint="back to the default view of the robot (all tabs)")
            gui.add_markdown("*Grid under the slice: 10 mm cells, 50 mm sections, labels in mm.*")
