"""The Plan tab's joint-velocity plot, under the risk plot: each actuated joint's velocity against time [s] along the
timed trajectory, its limits +-joint_speed as dashed lines, and a marker at the time of the "Along the plan"
scrubber. Shown only when the robot file has [limits] (`rmp.session.timing`)."""

from __future__ import annotations

import numpy as np
import viser.uplot as uplot

from rmp.planning.timing.limits import speed_unit
from rmp.session.timing import PlanTiming

JOINTS = 3  # every registered architecture has three actuated joints
COLOURS = ("#2846a0", "#e6148c", "#1a9850")
PLOT_POINTS = 600  # rows sent to the browser (the CSV keeps every 1 ms)


def plot_rows(n: int, points: int = PLOT_POINTS) -> np.ndarray:
    """Indices of at most `points` of n rows, evenly spread, the first and the last included."""
    return np.unique(np.linspace(0, n - 1, min(n, points)).round().astype(int))


def plot_data(timing: PlanTiming, t_here: float, points: int = PLOT_POINTS) -> tuple[np.ndarray, ...]:
    """The plot's columns: time [s], each joint's velocity, +v_j and -v_j, and each joint's marker (NaN but at the
    row nearest `t_here` [s])."""
    idx = plot_rows(len(timing.t), points)
    t = timing.t[idx]
    vel = [v[idx] for v in timing.velocities().values()]
    lim = timing.timed.limits.joint_speed
    here = int(np.argmin(np.abs(t - t_here)))
    markers = []
    for v in vel:
        m = np.full(len(t), np.nan)
        m[here] = v[here]
        markers.append(m)
    return (t, *vel, *(np.full(len(t), vj) for vj in lim), *(np.full(len(t), -vj) for vj in lim), *markers)


def _series(unit: str) -> tuple:
    joint = [uplot.Series(label=f"joint {j + 1}", stroke=c, width=2, scale="v") for j, c in enumerate(COLOURS)]
    limit = [
        uplot.Series(label=f"{sign}limit {j + 1}", stroke=c, width=1, dash=(6, 4), scale="v")
        for sign in "+-"
        for j, c in enumerate(COLOURS)
    ]
    here = [
        uplot.Series(
            label=f"here: joint {j + 1}",
            stroke="#000000",
            width=0,
            scale="v_here",
            points=uplot.Series_Points(show=True, size=9, fill="#ffd000", stroke=c, width=2),
        )
        for j, c in enumerate(COLOURS)
    ]
    return (uplot.Series(label="t [s]"), *joint, *limit, *here)


class VelocityPlot:
    """The joint-velocity plot (widgets only; `App` fills it through `show` and `move`)."""

    def __init__(self, gui, unit: str = "rad") -> None:
        self.heading = gui.add_markdown(
            f"**Joint velocities** [{speed_unit(unit)}] against time [s] (dashed: ±joint_speed of [limits]; the "
            "markers follow *Along the plan*)",
            visible=False,
        )
        self.plot = gui.add_uplot(
            data=tuple(np.zeros(1) for _ in range(1 + 4 * JOINTS)),
            series=_series(unit),
            scales={  # the markers on a scale derived from the curves' (as the risk plot's: NaN is not scanned)
                "x": uplot.Scale(time=False, auto=True),
                "v": uplot.Scale(auto=True),
                "v_here": uplot.Scale(**{"from": "v"}),
            },
            axes=(uplot.Axis(label="t [s]"), uplot.Axis(scale="v", label=f"dq/dt [{speed_unit(unit)}]", size=56)),
            legend=uplot.Legend(show=False),
            aspect=1.9,
            padding=(14, 8, 0, 0),
            visible=False,
        )
        self.timing: PlanTiming | None = None
        self.fraction = 0.0

    def show(self, timing: PlanTiming | None) -> None:
        """Plot `timing`'s joint velocities (None: hide the plot)."""
        self.timing = timing
        self.heading.visible = self.plot.visible = timing is not None
        if timing is not None:
            self.move(self.fraction)

    def move(self, fraction: float) -> None:
        """The markers at the time the motion reaches `fraction` in [0, 1] of the plan's arc length."""
        self.fraction = float(fraction)
        if self.timing is not None:
            self.plot.data = plot_data(self.timing, self.timing.time_at(self.fraction))
