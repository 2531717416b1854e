"""The top of the panel (Plan, Stop, status, progress: kept in view, `rmp.app.pinned`) and the Plan tab (convergence
plot, the duration, the risk and joint-velocity plots, the scrubber along the plan, Animate, result tables, Monte
Carlo)."""

from __future__ import annotations

import html

import numpy as np
import viser.uplot as uplot

from rmp.app.riskplot import RiskPlot
from rmp.app.velocityplot import VelocityPlot
from rmp.errors import RmpError
from rmp.session.timing import NO_LIMITS, SPEEDS, UNTIMED_S, PlanTiming

MECHANISM = ("at the scrubbed point", "ghosted", "hidden")


class RunPanel:
    """On top of the panel: Plan, Stop, the status line and the progress bar. The Plan tab: the GA's
    convergence plot, the result tables, Monte Carlo, Animate and the scrubber along the plan."""

    def __init__(self, gui) -> None:
        self.plan_btn = gui.add_button("Plan", color="green")
        self.stop_btn = gui.add_button("Stop", color="red", disabled=True)
        self.status = gui.add_markdown("")
        self.alert = gui.add_html("")  # red: the plan shown fails its own check (`PlanResult.failure`)
        self.progress = gui.add_progress_bar(0.0)

    def show_failure(self, why: str | None) -> None:
        """The red line under the status: what the plan shown fails and where (the words of `rmp plan`'s exit
        code 3), or nothing when it meets its check."""
        if why is None:
            self.alert.content = ""
            return
        text = html.escape(why[0].upper() + why[1:])
        self.alert.content = f'<div style="color:#c62828;font-weight:600;font-size:0.9em">{text}.</div>'

    def build_tab(self, gui, unit: str = "rad") -> None:
        """The Plan tab's widgets; `unit` is the actuated joints' ("rad" or "m": the velocity plot's axis)."""
        self.plot_title = gui.add_markdown("**GA convergence** (best cost per generation)")
        self.plot = gui.add_uplot(
            data=(np.zeros(1), np.zeros(1)),
            series=(uplot.Series(label="generation"), uplot.Series(label="best cost", stroke="red", width=2)),
            scales={"x": uplot.Scale(time=False, auto=True), "y": uplot.Scale(auto=True)},
            axes=(uplot.Axis(label="generation"), uplot.Axis(label="best cost")),
            legend=uplot.Legend(show=False),
            padding=(14, 8, 0, 0),
            aspect=1.9,
        )
        self.plot_note = gui.add_markdown(
            "*The graph planner has stages, not generations: the status line above "
            "follows them. The convergence plot shows for the GA (Task, Planner).*"
        )
        self.duration = gui.add_markdown("")  # the timed plan's duration, or why there is none
        self.risk = RiskPlot(gui)
        self.velocity = VelocityPlot(gui, unit)
        self.scrub = gui.add_slider(
            "Along the plan [%]",
            0.0,
            100.0,
            0.5,
            0.0,
            disabled=True,
            hint="the mechanism at this point of the plan, the marker on the risk plot; the map follows its alpha",
        )
        self.animate_btn = gui.add_button("Animate", disabled=True, hint="moves the scrubber along the plan")
        self.pause_btn = gui.add_button("Pause", disabled=True, hint="stops the animation where it is")
        self.speed = gui.add_dropdown(
            "Speed",
            SPEEDS,
            initial_value="1x",
            hint=f"times real time: 1x moves as the timed trajectory does (no [limits]: the plan in {UNTIMED_S:g} s)",
        )
        self.mechanism = gui.add_dropdown(
            "Mechanism",
            MECHANISM,
            initial_value=MECHANISM[0],
            hint="the mechanism at the scrubbed point (or the endpoint edited last), ghosted, or hidden",
        )
        self.readout = gui.add_markdown("")
        self.table = gui.add_html("")
        self.verify_btn = gui.add_button("Monte Carlo: waypoints and whole path", disabled=True)

    def show_timing(self, timing_of) -> PlanTiming | None:
        """The duration line and the velocity plot of the plan shown; `timing_of()` gives its `PlanTiming` (None
        without [limits]) or raises RmpError (a plan that cannot be timed: the line says why)."""
        try:
            timing = timing_of()
            self.duration.content = timing.summary() if timing is not None else f"*Duration: {NO_LIMITS}.*"
        except RmpError as exc:
            timing, self.duration.content = None, f"*No timing: {html.escape(str(exc))}.*"
        self.velocity.fraction = 0.0
        self.velocity.show(timing)
        return timing

    def show_plot(self, ga: bool) -> None:
        """The convergence plot for GA runs; for the graph planner a note instead."""
        self.plot.visible, self.plot_title.visible, self.plot_note.visible = ga, ga, not ga

    def set_busy(self, busy: bool) -> None:
        self.stop_btn.disabled = not busy
        if busy:
            self.plan_btn.disabled = True
        for b in (self.verify_btn, self.animate_btn, self.pause_btn, self.scrub):
            b.disabled = busy
