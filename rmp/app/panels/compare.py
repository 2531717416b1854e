"""The Compare tab: kept plans side by side, Compare strategies, and their Monte Carlo P_F(path) measured
in the background."""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING

from rmp.errors import RmpError
from rmp.session.compare import KeptPlans, compare_tasks

if TYPE_CHECKING:
    import viser


class ComparePanel:
    """The Compare tab: Keep plan, Compare strategies, the Plans table (`rmp.session.compare.KeptPlans`), and per
    kept plan a Hide/Show and a Remove button. P_F(path) of each kept plan is measured on one background thread."""

    def __init__(self, gui, app) -> None:
        self.gui, self.app, self.book = gui, app, KeptPlans(third=app.session.fmap.third)
        self.keep_btn = gui.add_button("Keep plan", disabled=True, hint="keep the current plan in the scene and table")
        self.compare_btn = gui.add_button(
            "Compare strategies",
            color="violet",
            hint="plan this task with the reliable and the unreliable strategy, with "
            "each planner (graph, ga), and keep every result",
        )
        self.msg = gui.add_markdown("")
        self.table = gui.add_html("")
        self.rows = gui.add_folder("Show, hide, remove", expand_by_default=True)
        self.controls: dict[int, viser.GuiButtonGroupHandle] = {}
        with self.rows:
            self.clear_btn = gui.add_button("Remove all kept plans", disabled=True)
        self.keep_btn.on_click(lambda _e: self.keep())
        self.compare_btn.on_click(lambda _e: self.compare_strategies())

        def remove_all(_e: object) -> None:
            for p in list(self.book.plans):
                self.action(p.number, "Remove")

        self.clear_btn.on_click(remove_all)
        self._mc_lock = threading.Lock()
        self._mc_thread: threading.Thread | None = None
        self._mc_running = False
        self.comparing = False

    def compare_strategies(self) -> bool:
        """Plan the current task with each strategy and planner (rmp.session.compare.VARIANTS); keep every result."""
        a = self.app
        a.settle.flush()  # what was just typed belongs to the task compared
        tasks = compare_tasks(a.session.task)
        self.comparing = True
        if not a.start_planning(tasks, on_result=self._on_result, text="Comparing strategies..."):
            self.comparing = False
            return False
        self.msg.content = f"Comparing: {len(tasks)} plans (strategy x planner) of this task..."
        return True

    def _on_result(self, task, result, error) -> None:
        if result is None:
            self.msg.content += f"\n\n{task.strategy} {task.planner}: **failed**: {error}"
            return
        self.keep_result(result, task)

    def finished(self) -> str | None:
        """After a run: a line for the status if it was a comparison, else None."""
        if not self.comparing:
            return None
        self.comparing = False
        self.msg.content = "Compared: every result is kept below; P_F(path) fills in as it is measured."
        n = sum(p.task_key == self._current_key() for p in self.book.plans)
        return f"compared strategies, {n} plans of this task kept (Compare tab). The current plan: "

    def _current_key(self):
        return self.app.session.task.endpoints()

    def keep(self) -> bool:
        """Keep the current plan (its own colour and label, a row in the Plans table)."""
        s = self.app.session
        r = s.result
        if r is None or s.running:
            self.msg.content = "Nothing to keep: plan first (or wait for the plan to finish)."
            return False
        self.keep_result(r, s.result_task or s.task)
        self.book.adopt_measurement(r, s.path_report)
        self.app.view.draw_plan(r.waypoints, r.path, r.max_p_f, line=False)  # the kept copy draws it in colour
        self.keep_btn.disabled = True
        return True

    def keep_result(self, result, task) -> None:
        new = not self.book.contains(result)
        plan = self.book.keep(result, task)
        if new:
            self.app.view.draw_kept(plan)
            with self.rows:
                group = self.gui.add_button_group(
                    f"#{plan.number} {plan.colour_name}", ("Hide", "Remove"), hint=plan.label
                )
            group.on_click(lambda e, n=plan.number: self.action(n, e.target.value))
            self.controls[plan.number] = group
            self.msg.content = f"Kept {plan.colour_name}: {plan.label} (T{plan.task_no})."
        self.refresh()
        self._measure()

    def action(self, number: int, action: str) -> None:
        """A kept plan's button: Hide, Show or Remove."""
        try:
            plan = self.book.get(number)
        except RmpError:
            return
        view, s = self.app.view, self.app.session
        if action == "Remove":
            self.book.remove(number)
            view.remove_kept(number)
            ctl = self.controls.pop(number, None)
            if ctl is not None:
                ctl.remove()
            r = s.result
            if r is not None and r is plan.result and not s.running:  # the current plan is drawn in white again
                view.draw_plan(r.waypoints, r.path, r.max_p_f)
                self.keep_btn.disabled = False
        else:
            shown = action == "Show"
            self.book.set_visible(number, shown)
            view.show_kept(number, shown)
            self.controls[number].options = ("Hide" if shown else "Show", "Remove")
        self.refresh()

    def refresh(self) -> None:
        self.table.content = self.book.table_html(self.app.session.task)
        has = bool(self.book.plans)
        self.clear_btn.disabled = not has
        self.app.files.dl_plans.disabled = self.app.files.dl_bundle.disabled = not has

    def _measure(self) -> None:
        """Monte Carlo P_F(path) of every kept plan that lacks it, on one background thread."""
        with self._mc_lock:
            if self._mc_running:
                return
            self._mc_running = True
        s = self.app.session

        def work() -> None:
            while True:
                self.book.measure_pending(
                    s.m, s.estimator, s.fmap.cicn, on_each=lambda _p: self.refresh(), uncertainty=s.robot.uncertainty
                )
                with self._mc_lock:
                    if not self.book.pending():
                        self._mc_running = False
                        return

        self._mc_thread = threading.Thread(target=work, daemon=True, name="rmp-kept-mc")
        self._mc_thread.start()

    @property
    def measuring(self) -> bool:
        return self._mc_running

    def wait_idle(self, timeout: float = 10.0) -> None:
        if self._mc_thread is not None:
            self._mc_thread.join(timeout)
