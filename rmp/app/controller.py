"""The App: the scene view and the five panels wired to one `rmp.session.planner_session.PlannerSession`.

Every browser tab sees the same state. The panels only build widgets and show values; what a click or a
drag does (update the task, plan, keep, load, refresh the map) is decided here.
"""

from __future__ import annotations

import time

import numpy as np

from rmp.app.animation import Animation
from rmp.app.endpoint_input import moved_to, out_of_range
from rmp.app.loading import load_upload
from rmp.app.mapview import MapView
from rmp.app.obstacle_view import ObstacleView
from rmp.app.panels.compare import ComparePanel
from rmp.app.panels.files import FilesPanel
from rmp.app.panels.map import MapPanel
from rmp.app.panels.obstacles import ObstaclesPanel
from rmp.app.panels.run import RunPanel
from rmp.app.panels.solids import SolidsPanel
from rmp.app.panels.task import TaskPanel, to_mm
from rmp.app.panels.tolerances import TolerancesPanel
from rmp.app.pinned import PinnedControls
from rmp.app.readout import MapProbe
from rmp.app.scene_view import GREEN, ORANGE, RED, SceneView
from rmp.app.settle import Settle
from rmp.app.toasts import UploadToasts
from rmp.app.wording import endpoint_words, on_screen, third_words, verdict
from rmp.arch import arch_of
from rmp.collision.obstacles import NO_OBSTACLES
from rmp.errors import RmpError
from rmp.paths.risk_profile import point_risk
from rmp.planning.timing.limits import actuated
from rmp.report.mapstyle import TINY_TEXT, percent
from rmp.report.tables import result_tables

PUSH_PERIOD = 0.1  # seconds between GUI updates while planning (10 Hz)
PANEL_WIDTH = 460  # [px] the panel, docked right: wide enough for the tables' columns
ERROR_MARK = "**"  # a panel line that starts with it is an error; the next successful action clears it


class App:
    """The viser scene and panel for one `PlannerSession`; every browser tab sees the same state."""

    def __init__(self, server, session) -> None:
        self.server, self.session = server, session
        self.fmap = session.fmap
        self._syncing = False
        self._scrub_sync = False  # the app moves the scrubber itself
        self._last_push = 0.0
        self._focus = "start"  # the endpoint edited last
        self._scrub_pose: np.ndarray | None = None  # the pose scrubbed along the plan, while the map follows it
        self._slice: float | None = None  # a spatial robot's map slice [m] set by its slider (None: the endpoint's)
        self.third = session.fmap.third  # the pose's third coordinate: alpha, or a spatial robot's z
        self.animation = Animation(self)  # Play and Pause
        self.settle = Settle()
        g = server.gui
        g.configure_theme(control_width="large", show_share_button=False)
        g.main_panel.dock_right()  # the canvas is what is left of the window: nothing drawn under the panel
        g.main_panel.set_width(PANEL_WIDTH)
        self.view = SceneView(server, session, self._handle_moved)
        self.obstacle_view = ObstacleView(server, session)
        how = (
            "Drag the **start** and **goal** handles in 3-D or type their x, y, z (Task), set a strategy, press "
            "**Plan**. Lengths in mm."
            if self.view.spatial
            else "Drag the **start** and **goal** squares, set their alphas and a strategy (Task), press "
            "**Plan**. Lengths in mm, angles in degrees."
        )
        g.add_markdown(
            f"**rmp**: reliable motion planning for the {arch_of(session.m).name} (Mech. Mach. Theory 2019). {how}"
        )
        self.run = RunPanel(g)
        self.pinned = PinnedControls(server)  # Plan, Stop and the status line stay in view when the panel scrolls
        self.maps = MapView(self, g)  # the legend, always in view above the tabs
        self.probe = MapProbe(self, g)  # the readout at a clicked point, under the legend
        self.toasts = UploadToasts(server)
        tabs = g.add_tab_group()
        with tabs.add_tab("Plan"):
            self.run.build_tab(g, actuated(session.robot.arch).unit)
        with tabs.add_tab("Task"):
            self.task_tab = TaskPanel(g, session)
        with tabs.add_tab("Compare"):
            self.compare = ComparePanel(g, self)
        with tabs.add_tab("Map"):
            slices = session.fmap.alphas if self.view.spatial else None
            self.map_tab = MapPanel(g, self.maps.legend, self.maps.legend_note, slices, session.task.alpha_start)
        with tabs.add_tab("Files"):
            self.files = FilesPanel(g, self)
        with tabs.add_tab("Tolerances"):
            self.tolerances = TolerancesPanel(g, self)
        with tabs.add_tab("Obstacles"):
            self.obstacles = (SolidsPanel if self.view.spatial else ObstaclesPanel)(g, self)
        self._wire()
        self.run.show_plot(session.task.planner == "ga")
        self.refresh_map()
        self.refresh_task()
        self.compare.refresh()

    @property
    def book(self):
        """The kept plans (`rmp.session.compare.KeptPlans`)."""
        return self.compare.book

    def _wire(self) -> None:
        tt, r, mt = self.task_tab, self.run, self.map_tab
        for w in tt.inputs:  # typed numbers settle first (`rmp.app.settle`); a dropdown applies at once
            w.on_update(
                lambda e, key=w.label: (
                    self.settle(key, self._task_changed, e) if e.target in tt.typed_numbers else self._task_changed()
                )
            )
        tt.start_in.on_update(lambda e: self.settle("start", lambda: self._typed("start"), e))
        tt.goal_in.on_update(lambda e: self.settle("goal", lambda: self._typed("goal"), e))
        tt.load_btn.on_upload(lambda e: self.load_task(e.target.value.name, e.target.value.content, e.client))
        tt.save_btn.on_click(lambda e: self.files.download(e.client, "task", msg=tt.load_msg))
        for w in (mt.field, mt.map_visible, mt.opacity):
            w.on_update(lambda _e: self.refresh_map())
        if mt.slice is not None:
            mt.slice.on_update(lambda _e: self._slice_moved())
        mt.top_view_btn.on_click(lambda _e: self.view.reset_camera(self.server.get_clients().values()))
        r.plan_btn.on_click(lambda _e: self.plan())
        r.stop_btn.on_click(lambda _e: self.stop())
        r.verify_btn.on_click(lambda _e: self.verify())
        r.animate_btn.on_click(lambda _e: self.animation.play())
        r.pause_btn.on_click(lambda _e: self.animation.paused.set())
        r.scrub.on_update(lambda _e: self.scrub())
        r.mechanism.on_update(
            lambda _e: self.draw_mechanism(self._scrub_pose if self._scrub_pose is not None else self._focus_pose())
        )
        tt.alpha_start.on_update(lambda _e: self._alpha_moved("start"))
        tt.alpha_goal.on_update(lambda _e: self._alpha_moved("goal"))

    # -- map ------------------------------------------------------------------------------------
    def map_alpha(self) -> tuple[float, str]:
        """The alpha [rad] the map shows and whose it is: the point scrubbed along the plan, else the endpoint
        edited last (handle, typed coordinates or its alpha slider)."""
        if self._scrub_pose is not None:
            return float(self._scrub_pose[2]), "the point scrubbed along the plan"
        if self._slice is not None:
            return self._slice, "the slice slider"
        return self.session.task.endpoint_alpha(self._focus), self._focus

    def _slice_moved(self) -> None:
        """A spatial robot's slice slider [mm]: the map at that z (until an endpoint is edited or a plan scrubbed)."""
        sl = self.map_tab.slice
        if self._syncing or sl is None:
            return
        self._slice, self._scrub_pose = float(sl.value) / 1000.0, None
        self.refresh_map()

    def _show_slice(self, z: float) -> None:
        """Set a spatial robot's slice slider to z [m] (within its range), without its callback."""
        sl = self.map_tab.slice
        if sl is None:
            return
        self._syncing = True
        try:
            sl.value = min(max(round(1000.0 * float(z), 6), sl.min), sl.max)
        finally:
            self._syncing = False

    @property
    def scrubbing(self) -> bool:
        """Whether the map follows a point scrubbed along the plan (not an endpoint)."""
        return self._scrub_pose is not None

    def refresh_map(self) -> None:
        """The map at `map_alpha`, its threshold contour and legend (`rmp.app.mapview.MapView.refresh`)."""
        self.maps.refresh()
        self.probe.refresh()

    def draw_mechanism(self, pose) -> str | None:
        """The mechanism at `pose` as the Mechanism dropdown says, red where it touches an obstacle, and the readout
        of that pose; returns why the mechanism cannot take the pose, or None."""
        why = self.view.show_mechanism(pose, self.run.mechanism.value)
        self.obstacle_view.show_contact(pose)
        icn, pf = point_risk(self.session.m, self.session.estimator, pose, self.fmap.cicn)
        where = "scrubbed point" if self._scrub_pose is not None else self._focus
        self.run.readout.content = (
            f"*At the {where}:* x {1000 * pose[0]:.1f} mm, y {1000 * pose[1]:.1f} mm, "
            f"{third_words(pose[2], self.third, '.2f')}, ICN {icn:.4f}, P̄_F "
            f"{percent(pf) if pf > 0 else TINY_TEXT}" + (f"; {why}" if why else "")
        )
        return why

    def _follow(self, name: str) -> None:
        """Endpoint `name` is being edited: the map follows its alpha (no more the scrubbed point's)."""
        before = self.map_alpha()
        self._focus, self._scrub_pose, self._slice = name, None, None
        self._show_slice(self.session.task.endpoint_alpha(name))
        if self.map_alpha() != before:
            self.refresh_map()

    def scrub(self) -> None:
        """The scrubber moved: the mechanism at that point of the plan, the map at its alpha."""
        if self._scrub_sync or self.session.result is None or self.session.running:
            return
        fraction = float(self.run.scrub.value) / 100.0
        pose = self.session.pose_along(fraction)
        self._scrub_pose, self._slice = pose, None
        self._show_slice(pose[2])
        self.run.risk.move(fraction)
        self.run.velocity.move(fraction)
        self.draw_mechanism(pose)
        if self.animation.map_due():  # animating: the map at 4 Hz
            self.refresh_map()

    # -- task editing ---------------------------------------------------------------------------
    def _task_changed(self) -> None:
        if self._syncing:
            return
        why = self.task_tab.number_problem()
        self.task_tab.number_msg.content = (
            f"**Not applied:** {why}; that field keeps its last valid value, and Plan waits until it is fixed"
            if why
            else ""
        )
        if self.session.running:
            self.run.status.content = "Planning: settings apply to the next plan."
        values = self.task_tab.values(self.session.task)
        try:
            self.session.update(**values)
        except RmpError as exc:
            self.run.plan_btn.disabled = True
            self.run.status.content = f"**Plan is disabled:** {on_screen(str(exc))}"
            return
        if not self.session.running:
            self.run.show_plot(self.session.task.planner == "ga")
        self.refresh_task()
        self.refresh_map()  # the strategy picks the threshold contour

    def _alpha_moved(self, name: str) -> None:
        """The start's or the goal's alpha slider: the task, then the map and the mechanism at that endpoint."""
        if self._syncing:
            return
        self._focus, self._scrub_pose = name, None
        self._task_changed()
        self.refresh_map()
        before = self.view.mechanism_problem
        if self.draw_mechanism(self._focus_pose()) != before and not self.session.running:
            self.refresh_task()  # the status says why the mechanism shown cannot take its pose

    def _set_typed(self, name: str, xy) -> None:
        self._syncing = True
        try:
            widget = self.task_tab.start_in if name == "start" else self.task_tab.goal_in
            widget.value = to_mm(xy)
        finally:
            self._syncing = False

    def _handle_moved(self, name: str) -> None:
        k = 3 if self.view.spatial else 2
        p = tuple(float(v) for v in self.view.handles[name].position[:k])
        self.session.update(**moved_to(name, p))
        self._follow(name)
        self.draw_mechanism((*p[:2], self.session.task.endpoint_alpha(name)))
        self._set_typed(name, p)
        self.refresh_task()

    def _typed(self, name: str) -> None:
        if self._syncing:
            return
        xy = self.task_tab.typed_m(name)
        out = out_of_range(self.view.grid_bounds, self.fmap, name, xy)
        self.task_tab.typed_msg.content = f"**Not applied:** {out}" if out else ""
        if out:
            return
        self.session.update(**moved_to(name, xy))
        self._follow(name)
        h = self.view.handles[name]
        h.position = tuple(xy) if len(xy) == 3 else (*xy, h.position[2])
        self.draw_mechanism((*xy[:2], self.session.task.endpoint_alpha(name)))
        self.refresh_task()

    def _focus_pose(self) -> tuple[float, float, float]:
        """The pose of the endpoint edited last (x, y, alpha)."""
        t = self.session.task
        return (*(t.start if self._focus == "start" else t.goal), t.endpoint_alpha(self._focus))

    def mark_stale(self) -> None:
        """Grey the drawn plan and its table once the task differs from the one it was planned for."""
        r = self.session.result
        if r is None or self.view.stale or self.session.running:
            return
        t = self.session.task
        start, goal = t.poses()
        if (
            np.allclose(r.waypoints[0], start)
            and np.allclose(r.waypoints[-1], goal)
            and r.strategy == t.strategy
            and (r.obstacles or NO_OBSTACLES) == t.obstacles
        ):
            return
        self.view.mark_stale()
        self.view.mark_stale_drawn()
        self.run.table.content = (
            "<p style='margin:0.3em 0.6em'><i>Stale: the task changed after this plan; press "
            "Plan for the current task.</i></p>\n" + self.run.table.content
        )

    def refresh_task(self) -> None:
        """Endpoint colours, thresholds text, and whether Plan is enabled (and why not)."""
        self.mark_stale()
        s, t = self.session, self.session.task
        _, label = s.threshold()
        c = self.third
        if t.turns:
            rc = (
                f"{s.reliable_cicn(t.alpha_start):.4f} at the start ({third_words(t.alpha_start, c, sep=' = ')}) "
                f"→ {s.reliable_cicn(t.alpha_goal):.4f} at the goal ({third_words(t.alpha_goal, c, sep=' = ')}), "
                f"linear in {c.name} between the map's values"
            )
        else:
            rc = f"{s.reliable_cicn():.4f} (from the map, {third_words(t.alpha_start, c, sep=' = ')})"
        self.task_tab.thresholds.content = f"CICN = {s.fmap.cicn:g}; Reliable CICN = {rc}. Threshold in use: {label}."
        for name in ("start", "goal"):
            why = s.endpoint_problem(name)
            warn = None if why else s.endpoint_warning(name)
            self.view.set_endpoint(
                name,
                RED if why else ORANGE if warn else GREEN,
                on_screen(f"{name}: {why}" if why else f"{name} (accepted): {warn}" if warn else name),
            )
        if self.book.plans:
            self.compare.refresh()  # the current task's mark
        if s.running:
            return
        problem = self.task_tab.number_problem() or s.problem()
        self.run.plan_btn.disabled = problem is not None
        self.compare.compare_btn.disabled = problem is not None
        warn = [endpoint_words(s, n) for n in ("start", "goal") if not s.endpoint_problem(n)]
        warn = [w for w in warn if w]
        self.run.status.content = (
            f"**Plan is disabled:** {on_screen(problem).rstrip('.')}."
            if problem
            else "Ready; " + "; ".join(warn) + "."
            if warn
            else "Ready."
        ) + self._mechanism_note()
        if problem is None:
            self.clear_errors()

    def _mechanism_note(self) -> str:
        """Why the mechanism drawn cannot take its pose (then it is not drawn), or ''."""
        why = self.view.mechanism_problem
        return f" The mechanism shown cannot take this pose: {why}." if why else ""  # after a full stop

    def clear_errors(self) -> None:
        """A successful action: error lines left in the panel by an earlier one go."""
        for w in (self.task_tab.load_msg, self.files.download_msg, self.files.export_msg, self.task_tab.typed_msg):
            if w.content.startswith(ERROR_MARK) and not w.content.startswith("**Exports will fail"):
                w.content = ""

    def load_task(self, name: str, content: bytes, client=None) -> bool:
        """Load an uploaded task file or plan JSON (`rmp.app.loading`); a bad file says why in one line."""
        return load_upload(self, name, content, client)

    # -- planning -------------------------------------------------------------------------------
    def plan(self) -> bool:
        """Start a plan in the background (no second one while one runs), with what was just typed."""
        return self.start_planning([self.session.task])

    def start_planning(self, tasks: list, *, on_result=None, text: str = "Planning...") -> bool:
        """Plan `tasks` one after another on the session's worker thread (one task: Plan; several: Compare); what was
        just typed is applied first."""
        self.settle.flush()
        if self.session.running:
            self.run.status.content = "A plan is already running; press Stop first."
            return False
        problem = self.session.problem(tasks[0])
        if problem is not None:
            self.run.status.content = f"**Plan is disabled:** {on_screen(problem)}"
            return False
        self._last_push = 0.0
        # the panel says "busy" before the worker starts: a 20 ms graph plan may finish before this returns
        self.run.set_busy(True)
        self.run.plot.data = (np.zeros(1), np.zeros(1))  # a GA run fills it
        self.run.show_plot(any(t.planner == "ga" for t in tasks))
        self.compare.keep_btn.disabled = self.compare.compare_btn.disabled = True
        self.files.enable_plan(False)
        self.run.table.content = f"<p style='margin:0.3em 0.6em'>{text}</p>"
        self.run.status.content = text
        self.run.show_failure(None)
        if not self.session.start_batch(
            tasks, on_progress=self._on_progress, on_result=on_result, on_done=self._on_done
        ):  # a race with another tab: back as it was
            self.run.set_busy(False)
            self.refresh_task()
            if self.session.result is not None:
                self._show_result(self.session.result)
            return False
        return True

    def stop(self) -> None:
        self.session.stop(timeout=1.0)

    def _on_progress(self, _p) -> None:
        now = time.monotonic()
        if now - self._last_push >= PUSH_PERIOD:
            self._last_push = now
            self.push()

    def push(self) -> None:
        """Send the planner's live state (convergence, progress, best path so far) to every tab."""
        snap = self.session.snapshot()
        r = self.run
        which = f" {snap.batch[0]} of {snap.batch[1]}" if snap.batch[1] > 1 else ""
        with self.server.atomic():
            if len(snap.generations) and snap.planner == "ga":  # the graph planner has stages, not generations
                r.plot.data = (snap.generations, snap.best_cost)
            p = snap.progress
            if p is None:
                return
            if snap.planner == "graph":
                r.progress.value = min(100.0, 25.0 * p.generation)
                if snap.running:
                    r.status.content = (
                        f"Planning{which} (graph): stage {p.generation} of 4, length so far "
                        f"{-1000 * p.best_cost:.1f} mm"
                    )
            else:
                r.progress.value = 100.0 * p.generation / max(snap.max_generations, 1)
                if snap.running:
                    r.status.content = (
                        f"Planning{which} (ga): generation {p.generation:,} / "
                        f"{snap.max_generations:,}, best cost {p.best_cost:.4g}, mean ICN "
                        f"{p.mean_icn:.4f}, mean P̄_F {percent(p.mean_p_f)}"
                    )
            self.view.draw_live(p.best_waypoints)

    def _on_done(self, result, error) -> None:
        self.push()
        compared = self.compare.finished()
        self.run.stop_btn.disabled = True
        if error or result is None:
            self.run.status.content = f"**Planning failed:** {on_screen(error)}"
            self.run.set_busy(False)
            self.run.verify_btn.disabled = self.run.animate_btn.disabled = self.run.scrub.disabled = True
            self.run.pause_btn.disabled = True
            self.refresh_task()
            return
        if result.planner == "ga":
            self.run.plot.data = (result.history_generations.astype(float), result.history)  # every improvement
        self.run.progress.value = 100.0  # finished (by max_generations, stall or Stop: the status says which)
        self._show_result(result)
        self.run.status.content = "Done: " + (compared or "") + verdict(result)
        self.run.show_failure(on_screen(why) if (why := result.failure()) else None)

    def _show_result(self, result) -> None:
        """Draw the session's result, fill its tables and enable what needs a plan."""
        self.view.draw_plan(result.waypoints, result.path, result.max_p_f, line=not self.book.contains(result))
        self._scrub_sync = True
        try:
            self.run.scrub.value = 0.0  # a new plan: the scrubber at its start, the map back at the endpoint's alpha
        finally:
            self._scrub_sync = False
        if self._scrub_pose is not None:
            self._follow(self._focus)
            self.draw_mechanism(self._focus_pose())  # not left at the old plan's scrubbed pose
        self.show_table()
        self.run.risk.fraction = 0.0
        self.run.risk.show(result.path)
        self.run.show_timing(self.session.timing)  # the duration and the velocity plot ([limits] only)
        self.run.set_busy(False)
        self.run.plan_btn.disabled = self.compare.compare_btn.disabled = self.session.problem() is not None
        self.compare.keep_btn.disabled = self.book.contains(result)
        self.files.enable_plan(True)

    def show_table(self) -> None:
        s = self.session
        self.run.table.content = result_tables(s.rows(), s.result, s.path_report, self.third)

    def verify(self) -> None:
        self.run.verify_btn.disabled = True
        self.run.table.content += (
            "<p style='margin:0.3em 0.6em'><i>Monte Carlo running (n_s = 40,000 per waypoint "
            "and for the whole path)...</i></p>"
        )
        try:
            self.session.verify()
            self.session.verify_path()
        finally:
            self.run.verify_btn.disabled = False
        self.book.adopt_measurement(self.session.result, self.session.path_report)
        self.show_table()
        self.compare.refresh()

    def wait_idle(self, timeout: float = 10.0) -> None:
        """Wait for the planner and the kept plans' Monte Carlo (tests, before the server stops)."""
        self.session.wait(timeout)
        self.compare.wait_idle(timeout)
        self.tolerances.wait(timeout)
