"""The top of the panel (Plan, Stop, status, progress) and the Plan tab (convergence plot, result tables,
Monte Carlo, Animate, the scrubber along the plan)."""

from __future__ import annotations

import numpy as np
import viser.uplot as uplot


class RunPanel:
    """On top of the panel: Plan, Stop, the status line and the progress bar. The Plan tab: the GA's
    convergence plot, the result tables, Monte Carlo, Animate and the scrubber along the plan."""

    def __init__(self, gui) -> None:
        self.plan_btn = gui.add_button("Plan", color="green")
        self.stop_btn = gui.add_button("Stop", color="red", disabled=True)
        self.status = gui.add_markdown("")
        self.progress = gui.add_progress_bar(0.0)

    def build_tab(self, gui) -> None:
        self.plot = gui.add_uplot(data=(np.zeros(1), np.zeros(1)),
                                  series=(uplot.Series(label="generation"),
                                          uplot.Series(label="best cost", stroke="red", width=2)),
                                  scales={"x": uplot.Scale(time=False, auto=True), "y": uplot.Scale(auto=True)},
                                  title="GA convergence (best cost per generation)", aspect=1.9)
        self.plot_note = gui.add_markdown("*The graph planner has stages, not generations: the status line above "
                                          "follows them. The convergence plot shows for the GA (Task, Planner).*")
        self.table = gui.add_html("")
        self.verify_btn = gui.add_button("Monte Carlo: waypoints and whole path", disabled=True)
        self.animate_btn = gui.add_button("Animate", disabled=True)
        self.scrub = gui.add_slider("Along the plan [%]", 0.0, 100.0, 0.5, 0.0, disabled=True,
                                    hint="the mechanism at this point of the plan; the map follows its alpha")

    def show_plot(self, ga: bool) -> None:
        """The convergence plot for GA runs; for the graph planner a note instead."""
        self.plot.visible, self.plot_note.visible = ga, not ga

    def set_busy(self, busy: bool) -> None:
        self.stop_btn.disabled = not busy
        if busy:
            self.plan_btn.disabled = True
        for b in (self.verify_btn, self.animate_btn, self.scrub):
            b.disabled = busy
