"""The Tolerances tab: how tight must the robot be for the current plan (`rmp.reliability.tolerances`), off the GUI
thread."""

from __future__ import annotations

import threading

import numpy as np

from rmp.app.panels.typed import Range, first_problem
from rmp.errors import RmpError
from rmp.io.exports import unique_path
from rmp.io.guard import describe_failure
from rmp.reliability.constants import DEFAULT_MAX_P_F, DEFAULT_SAMPLES
from rmp.reliability.intervals import clopper_pearson, fmt_p
from rmp.reliability.tolerances import allocate_tolerances
from rmp.report.mapstyle import percent
from rmp.report.plots import contributions_image

EPS_RANGE = Range("EPS", 0.0, 50.0, "%", lo_open=True)
SAMPLES_RANGE = Range("robots n_s", 1000, 1_000_000, integer=True)


class TolerancesPanel:
    """EPS on P_F(path) and n_s, Allocate (a background thread with a progress bar), the factor k and the sigmas it
    allows, the ranked contributions as a bar chart, and a button that writes the robot file into --out."""

    def __init__(self, gui, app) -> None:
        self.app = app
        gui.add_markdown(
            "How tight must this robot be for the current plan? The largest factor k on every sigma "
            "for which P_F(path) meets EPS (upper end of its 95 % interval, common random numbers)."
        )
        # no min/max: the browser would clamp a typed value; `start` checks them (`rmp.app.panels.typed`)
        self.eps = gui.add_number(
            "Max P_F(path), EPS [%]",
            100.0 * DEFAULT_MAX_P_F,
            step=0.01,
            hint=f"the bound on P_F(path) the allocation holds [%], {EPS_RANGE.text()}",
        )
        self.samples = gui.add_number(
            "Robots n_s", DEFAULT_SAMPLES, step=1000, hint=f"robots of the Monte Carlo, {SAMPLES_RANGE.text()}"
        )
        self.eps.precision, self.samples.precision = 7, 0  # else viser takes them from the value and step
        self.run_btn = gui.add_button("Allocate tolerances", color="green")
        self.progress = gui.add_progress_bar(0.0)
        self.status = gui.add_markdown("")
        self.chart = gui.add_image(np.full((2, 2, 3), 255, np.uint8), label="Contributions")
        self.write_btn = gui.add_button(
            "Write robot file",
            disabled=True,
            hint="the robot with the allocated sigmas, into the output folder (never overwritten)",
        )
        self.write_msg = gui.add_markdown("")
        self.run_btn.on_click(lambda _e: self.start())
        self.write_btn.on_click(lambda _e: self.write())
        self.result = None
        self.last_written = None
        self._thread: threading.Thread | None = None

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> bool:
        """Allocate for the session's current plan on a background thread (not while one runs)."""
        s = self.app.session
        if self.running:
            return False
        if s.result is None or s.running:
            self.status.content = "Plan first: the allocation is for the current plan."
            return False
        why = first_problem([(EPS_RANGE, self.eps.value), (SAMPLES_RANGE, self.samples.value)])
        if why:
            self.status.content = f"**Not started:** {why}"
            return False
        args = (s.robot, np.array(s.result.waypoints), float(self.eps.value) / 100.0, int(self.samples.value))
        self.run_btn.disabled = self.write_btn.disabled = True
        self.progress.value = 0.0
        self.status.content = "Allocating..."
        self._thread = threading.Thread(target=self._run, args=args, daemon=True)
        self._thread.start()
        return True

    def _progress(self, fraction: float, text: str) -> None:
        self.progress.value = 100.0 * fraction
        self.status.content = f"Allocating: {text}"

    def _run(self, robot, waypoints, eps: float, n: int) -> None:
        try:
            res = allocate_tolerances(robot, waypoints, eps, n_samples=n, on_progress=self._progress)
        except Exception as exc:  # noqa: BLE001 - shown in the panel, never raised into the GUI
            self.status.content = f"**Allocation failed:** {describe_failure(exc)[0]}"
            self.progress.value = 0.0
        else:
            self.show(res)
        finally:
            self.run_btn.disabled = False

    def show(self, res) -> None:
        self.result = res
        d = res.to_dict()
        sig = "; ".join(
            f"{k} = " + (", ".join(f"{1000 * x:.4g}" for x in v) if isinstance(v, list) else f"{1000 * v:.4g}") + " mm"
            for k, v in d["sigmas"].items()
        )
        st = d["stretch"]
        where = (
            f" Decided on s = {1000 * st['s_from_m']:.1f}..{1000 * st['s_to_m']:.1f} mm along the plan (min ICN "
            f"{st['min_icn']:.4f}), where {100 * st['share_of_failures']:.0f} % of the failing robots fail."
            if st
            else ""
        )
        p_f = fmt_p(res.failures / res.n_samples, clopper_pearson(res.failures, res.n_samples), percent=True)
        self.status.content = (
            f"**k = {'at least ' if d['scale_is_at_least'] else ''}{res.scale:.4g}**: every σ "
            f"× {res.scale:.4g} keeps P_F(path) {p_f} ≤ {percent(res.eps)} "
            f"(n_s = {res.n_samples:,}, {res.elapsed_s:.1f} s). Allowed sigmas: {sig}.{where}"
        )
        self.chart.image = contributions_image(d["contributions"], "contributions (first-order variance shares)")
        self.progress.value = 100.0
        self.write_btn.disabled = False

    def write(self):
        """The allocated robot file into the session's output folder (a new name, never overwriting)."""
        self.last_written = None
        try:
            if self.result is None:
                raise RmpError("nothing to write: allocate first")
            robot = self.result.allocated_robot()
            p = unique_path(self.app.session.out_dir, "robot_tolerances", ".toml")
            p.write_text(robot.to_toml(), encoding="utf-8")
            self.last_written = p
            self.write_msg.content = f"Wrote `{p}` (robot hash {robot.hash})"
        except Exception as exc:  # noqa: BLE001 - every export error is shown in the panel
            self.write_msg.content = f"**Write failed:** {describe_failure(exc)[0]}"
        return self.last_written

    def wait(self, timeout: float | None = None) -> None:
        if self._thread is not None:
            self._thread.join(timeout)
