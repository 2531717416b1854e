"""The Plan tab's risk plot: ICN and P̄_F [%] against arc length [mm] along the current plan, the threshold and EPS
as dashed lines, and a marker at the point of the "Along the plan" scrubber (`rmp.app.animation` moves it)."""

from __future__ import annotations

import numpy as np
import viser.uplot as uplot

from rmp.paths.risk_profile import RiskProfile, risk_profile


def _series() -> tuple:
    return (
        uplot.Series(label="arc length [mm]"),
        uplot.Series(label="ICN", stroke="#2846a0", width=2, scale="icn"),
        uplot.Series(label="threshold", stroke="#2846a0", width=1, dash=(6, 4), scale="icn"),
        uplot.Series(label="P̄_F [%]", stroke="#e6148c", width=2, scale="pf"),
        uplot.Series(label="EPS [%]", stroke="#e6148c", width=1, dash=(6, 4), scale="pf"),
        uplot.Series(
            label="here: ICN",
            stroke="#000000",
            width=0,
            scale="icn_here",
            points=uplot.Series_Points(show=True, size=11, fill="#ffd000", stroke="#000000", width=2),
        ),
        uplot.Series(
            label="here: P̄_F",
            stroke="#000000",
            width=0,
            scale="pf_here",
            points=uplot.Series_Points(show=True, size=11, fill="#ffffff", stroke="#e6148c", width=2),
        ),
    )


# the markers are NaN but at one point; uPlot's range scan takes a NaN for a value and leaves a scale (and every
# curve on it) undrawn, so they sit on scales derived from the curves' ("from"), which are not scanned
SCALES = {
    "x": uplot.Scale(time=False, auto=True),
    "icn": uplot.Scale(auto=True),
    "pf": uplot.Scale(auto=True),
    "icn_here": uplot.Scale(**{"from": "icn"}),
    "pf_here": uplot.Scale(**{"from": "pf"}),
}


class RiskPlot:
    """The risk plot (widgets only; `App` fills it)."""

    def __init__(self, gui) -> None:
        self.heading = gui.add_markdown(
            "**Risk along the plan** (ICN left axis, P̄_F [%] right axis; dashed: "
            "threshold and EPS; the marker follows *Along the plan*)",
            visible=False,
        )
        self.plot = gui.add_uplot(
            data=tuple(np.zeros(1) for _ in range(7)),
            series=_series(),
            scales=SCALES,
            axes=(
                uplot.Axis(label="arc length [mm]"),
                uplot.Axis(scale="icn", label="ICN", side=3),
                uplot.Axis(scale="pf", label="P̄_F [%]", side=1, grid={"show": False}, size=66),
            ),
            legend=uplot.Legend(show=False),
            aspect=1.9,
            padding=(14, 8, 0, 0),
            visible=False,
        )
        self.profile: RiskProfile | None = None
        self.fraction = 0.0

    def show(self, report) -> None:
        """Plot the profile of a `rmp.paths.check.PathReport` (None: hide the plot)."""
        self.profile = None if report is None else risk_profile(report)
        self.heading.visible = self.plot.visible = self.profile is not None
        if self.profile is not None:
            self.move(self.fraction)

    def move(self, fraction: float) -> None:
        """The marker at `fraction` in [0, 1] of the plan's length."""
        self.fraction = float(fraction)
        p = self.profile
        if p is None:
            return
        icn_m, pf_m = p.marker(self.fraction)
        self.plot.data = (p.s_mm, p.icn, p.threshold, p.p_f_pct, np.full(len(p.s_mm), p.eps_pct), icn_m, pf_m)

    @property
    def marker_index(self) -> int | None:
        return None if self.profile is None else self.profile.index_at(self.fraction)
