"""rmp app: plan reliable paths for the 3RRR in the browser (viser), or headless.

    python app.py [--host 127.0.0.1] [--port 8080] [--estimator first-order|ann] [--out out]
    python app.py --headless --start X Y A0 --goal X Y A1 [--strategy reliable|unreliable] [--seed S]
                  [--generations G] [--population P] [--waypoints N] [--verify]
                  --screenshot OUT.png [--json OUT.json] [--export-html OUT.html]

This file only wires widgets to library calls: one class for the scene and one per panel tab. The
session (task, planner thread, exports) is `rmp.session.PlannerSession`, kept plans `rmp.compare`, task
files `rmp.taskfile`, the tables `rmp.tables`, the drawable geometry `rmp.scene`, the browser driver
`rmp.browser`.

Panel: Plan / Stop, status and progress always on top; below them the tabs Plan (convergence plot and
result), Task, Compare, Map and Files.

Each endpoint has its own platform orientation (Task: start alpha, goal alpha; any value in the map's range):
the path turns the platform linearly in (x, y, alpha) between waypoints, and shows the platform's outline at
every waypoint. The map shown is the one at the alpha of the endpoint edited last, or of the point scrubbed
along the plan (Plan tab): the stored map at one of its alphas, the estimator's values in between
(`rmp.map_layer`).
"""

from __future__ import annotations

import argparse
import socket
import sys
import threading
import time
from collections import OrderedDict
from pathlib import Path

import numpy as np

from rmp.cli import OneLineParser, add_task_args, integer, protect_negative
from rmp.errors import InvalidParameter, InvalidTask, RmpError
from rmp.guard import describe_failure
from rmp.scene import over_white

Z_GRID, Z_MAP, Z_KEPT, Z_ROBOT, Z_PATH, Z_HANDLE = -0.002, 0.0, 0.002, 0.003, 0.006, 0.009
GREEN, RED, ORANGE, BLUE, GREY = (40, 180, 60), (220, 30, 30), (240, 140, 20), (40, 70, 160), (110, 110, 120)
WHITE, BLACK, MAGENTA, STALE = (255, 255, 255), (0, 0, 0), (230, 20, 140), (170, 170, 170)
PUSH_PERIOD = 0.1  # seconds between GUI updates while planning (10 Hz)
PANEL_WIDTH = 460  # [px] the panel, docked right: wide enough for the tables' columns
HANDLE_SCALE = 0.1  # transform-control scale: its plane square is 22.5 mm, about 25 px in the default view
ALPHA_STEP = 0.5  # [deg] the alpha sliders' step
TEXTURES_KEPT = 24  # map textures cached (one per alpha and field, ~4 MB each)


def _z(seg_xy: np.ndarray, z: float) -> np.ndarray:
    return np.concatenate([seg_xy, np.full(seg_xy.shape[:-1] + (1,), z)], axis=-1)


def _polyline(xy: np.ndarray, z: float) -> np.ndarray:
    """(n, 2) points -> (n - 1, 2, 3) segments at height z."""
    return _z(np.stack([xy[:-1], xy[1:]], axis=1), z)


def error_line(exc: BaseException) -> str:
    return describe_failure(exc)[0]


class SceneView:
    """The 3D scene: metric grid, map, mechanism, the current plan, kept plans, and the start and goal
    handles (one plane square each: a drag moves x and y together)."""

    def __init__(self, server, session, on_handle_moved) -> None:
        from rmp import scene as sc

        self.server, self.session, self.sc = server, session, sc
        s, t, m = server.scene, session.task, session.m
        s.set_up_direction("+z")
        poses = np.array(t.poses())
        extent = sc.scene_extent(m, session.fmap, poses)
        grid = sc.metric_grid(extent)
        s.add_line_segments("/grid/cells", _z(grid.lines(grid.cell), Z_GRID), (222, 222, 222), thickness=1.0,
                            thickness_units="screen")
        s.add_line_segments("/grid/sections", _z(grid.lines(grid.section), Z_GRID + 0.0002), (165, 165, 165),
                            thickness=1.2, thickness_units="screen")
        for i, (text, xy, anchor) in enumerate(grid.labels):
            s.add_label(f"/grid/label_{i}", text, position=(*xy, Z_GRID), anchor=anchor, font_screen_scale=0.8)
        lo, hi = grid.bounds
        self.view = sc.default_view(np.array([lo - [0.03, 0.025], hi + [0.0, 0.02]]), 1.0)  # grid and its labels
        cam = server.initial_camera
        cam.fov, cam.near, cam.far = self.view.fov, 0.05, 50.0
        cam.position, cam.look_at = sc.orbit_position(self.view), self.view.target
        self.base = s.add_line_segments("/robot/base", _z(sc.base_triangle(m), Z_ROBOT), (90, 90, 90),
                                        thickness=0.002)
        seg = _z(sc.mechanism(m, poses[0]).link_segments(), Z_ROBOT)
        # one node per colour: uniform colours render as given, per-vertex line colours come out lighter
        self.links = [s.add_line_segments(f"/robot/{name}", seg[3 * i:3 * i + 3], color, thickness=0.005)
                      for i, (name, color) in enumerate((("proximal", BLUE), ("distal", GREY), ("platform", ORANGE)))]
        self.joints = s.add_point_cloud("/robot/joints", self._joints(sc.mechanism(m, poses[0])),
                                        np.array([(20, 20, 20)] * 3 + [BLUE] * 3 + [ORANGE] * 3, np.uint8),
                                        point_size=0.011, point_shape="circle", point_shading="flat")
        self.map_flat = s.add_image("/map/flat", np.zeros((2, 2, 4), np.uint8), 0.1, 0.1, position=(0, 0, Z_MAP),
                                    cast_shadow=False, receive_shadow=False)
        # the current plan: a white line on a black underlay; stretches with P_bar_F > EPS in magenta on top
        empty = np.zeros((1, 2, 3))
        self.path_under = s.add_line_segments("/plan/under", empty, BLACK, thickness=0.007, visible=False)
        self.path = s.add_line_segments("/plan/path", empty, WHITE, thickness=0.004, visible=False)
        self.risk = s.add_line_segments("/plan/risk", empty, MAGENTA, thickness=0.008, visible=False)
        self.worst = s.add_icosphere("/plan/worst", radius=0.005, color=MAGENTA, visible=False)
        self.worst_label = s.add_label("/plan/worst/label", "", position=(0.008, -0.008, 0.0), anchor="top-left")
        self.waypoints = s.add_point_cloud("/plan/waypoints", np.zeros((1, 3)), GREEN, point_size=0.013,
                                           point_shape="circle", point_shading="flat", visible=False)
        # the platform's outline at every waypoint: a turning plan shows how the platform turns
        self.platforms = s.add_line_segments("/plan/platforms", empty, ORANGE, thickness=0.002, visible=False)
        self.stale = False
        self.kept: dict[int, list] = {}
        self.handles, self.dots, self.labels = {}, {}, {}
        off = sc.plane_slider_offset(HANDLE_SCALE)
        side = sc.PLANE_SLIDER_SIDE * HANDLE_SCALE
        for name, xy in (("start", t.start), ("goal", t.goal)):
            # the frame shifts the control so that its plane square is centred on the endpoint
            s.add_frame(f"/{name}_frame", show_axes=False, position=(-off[0], -off[1], 0.0))
            h = s.add_transform_controls(f"/{name}_frame/{name}", scale=HANDLE_SCALE, active_axes=(True, True, False),
                                         disable_axes=True, disable_rotations=True, depth_test=True,
                                         position=(*xy, Z_HANDLE))
            ring = _z(sc.square_outline(side), 0.0005) + np.array([off[0], off[1], 0.0])
            s.add_line_segments(f"{h.name}/ring_black", ring, BLACK, thickness=0.0035)
            s.add_line_segments(f"{h.name}/ring_white", ring + [0, 0, 0.0003], WHITE, thickness=0.0012)
            self.dots[name] = s.add_icosphere(f"{h.name}/dot", radius=0.006, color=GREEN, position=(*off, 0.002))
            self.labels[name] = s.add_label(f"{h.name}/label", name, position=(off[0] + 0.016, off[1] + 0.016, 0.0),
                                            anchor="bottom-left")
            h.on_update(lambda _e, n=name: on_handle_moved(n))
            self.handles[name] = h

    def _joints(self, mech) -> np.ndarray:
        return _z(mech.joints(), Z_ROBOT + 0.001)

    def reset_camera(self, clients) -> None:
        """Every client back to the default top view."""
        for c in clients:
            c.camera.fov = self.view.fov
            c.camera.look_at = self.view.target
            c.camera.position = self.sc.orbit_position(self.view)

    def draw_mechanism(self, pose) -> None:
        mech = self.sc.mechanism(self.session.m, pose)
        seg = _z(mech.link_segments(), Z_ROBOT)
        with self.server.atomic():
            for i, node in enumerate(self.links):
                node.points = seg[3 * i:3 * i + 3]
            self.joints.points = self._joints(mech)

    def show_map(self, img, opacity: float, visible: bool) -> None:
        """`img` (a `rmp.scene.MapImage`) as an unlit texture: the colours on screen are the colormap's."""
        with self.server.atomic():
            self.map_flat.image = img.with_opacity(opacity)[::-1]  # viser: row 0 at -y
            self.map_flat.render_width, self.map_flat.render_height = img.size_m
            self.map_flat.position = (*img.center, Z_MAP)
            self.map_flat.visible = visible

    def set_endpoint(self, name: str, color, text: str) -> None:
        right = self.handles[name].position[0] > 0.0  # labels grow away from the panel on the right
        off = self.sc.plane_slider_offset(HANDLE_SCALE)
        self.dots[name].color = color
        self.labels[name].text = text
        self.labels[name].anchor = "bottom-right" if right else "bottom-left"
        self.labels[name].position = (off[0] + (-0.016 if right else 0.016), off[1] + 0.016, 0.0)

    def draw_plan(self, wp: np.ndarray, report=None, eps: float = 0.001, *, line: bool = True) -> None:
        """The path (n, 3); with a `rmp.path.PathReport`, the stretches with P_bar_F > eps and the worst point.
        `line=False` leaves out the white line (a kept plan draws it in its own colour)."""
        pts = wp[:, :2] if report is None else report.samples.poses[:, :2]
        seg = _polyline(pts, Z_PATH)
        with self.server.atomic():
            self.stale = False
            self.path.color = WHITE
            self.path_under.points = seg - np.array([0, 0, 0.0005])
            self.path.points = seg
            self.path_under.visible = self.path.visible = line
            self.waypoints.points = _z(wp[1:-1, :2], Z_PATH + 0.001)
            self.waypoints.colors = np.broadcast_to(np.array(GREEN, np.uint8), (len(wp) - 2, 3)).copy()
            self.waypoints.visible = line
            self.platforms.points = _z(self.sc.platform_outlines(self.session.m, wp), Z_PATH - 0.001)
            self.platforms.color = ORANGE
            self.platforms.visible = True
            over = None
            if report is not None:
                p_over = report.p_f > min(eps, 1.0)
                over = p_over[:-1] | p_over[1:]
            self.risk.visible = over is not None and bool(over.any())
            if self.risk.visible:
                self.risk.points = seg[over] + np.array([0, 0, 0.0005])
            if report is not None:
                i = report.max_p_f_index if report.max_p_f > 0 else report.min_icn_index
                self.worst.position = (*report.samples.poses[i, :2], Z_PATH + 0.002)
                right = report.samples.poses[i, 0] > 0.0  # grows away from the panel, like the endpoint labels
                self.worst_label.anchor = "top-right" if right else "top-left"
                self.worst_label.position = (-0.008 if right else 0.008, -0.008, 0.0)
                self.worst.color = MAGENTA if report.max_p_f > eps else GREEN
                self.worst_label.text = f"worst: P_F {100 * report.max_p_f:.3g} %, min ICN {report.min_icn:.3f}"
            self.worst.visible = self.worst_label.visible = report is not None and line

    def mark_stale(self) -> None:
        with self.server.atomic():
            self.stale = True
            self.path.color = self.platforms.color = STALE
            self.risk.visible = self.worst.visible = self.worst_label.visible = False

    def draw_kept(self, plan) -> None:
        n, s = plan.number, self.server.scene
        seg = _polyline(plan.result.waypoints[:, :2], Z_KEPT)
        x, y = plan.label_point()
        self.kept[n] = [s.add_line_segments(f"/kept/{n}/under", seg - [0, 0, 0.0005], BLACK, thickness=0.0065),
                        s.add_line_segments(f"/kept/{n}/line", seg, plan.colour, thickness=0.0035),
                        s.add_label(f"/kept/{n}/label", f"{plan.colour_name}: {plan.scene_label}",
                                    position=(x + 0.006, y, Z_KEPT), anchor="center-left", font_screen_scale=0.85)]

    def show_kept(self, number: int, visible: bool) -> None:
        with self.server.atomic():
            for node in self.kept.get(number, []):
                node.visible = visible

    def remove_kept(self, number: int) -> None:
        for node in self.kept.pop(number, []):
            node.remove()


class RunPanel:
    """On top of the panel: Plan, Stop, the status line and the progress bar. The Plan tab: the GA's
    convergence plot, the result tables, Monte Carlo, Animate and the scrubber along the plan."""

    def __init__(self, gui) -> None:
        self.plan_btn = gui.add_button("Plan", color="green")
        self.stop_btn = gui.add_button("Stop", color="red", disabled=True)
        self.status = gui.add_markdown("")
        self.progress = gui.add_progress_bar(0.0)

    def build_tab(self, gui) -> None:
        import viser.uplot as uplot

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


def alpha_from_slider(deg: float, current: float, alphas) -> float:
    """A slider's alpha [deg] as radians: the task's own value while the slider shows it, a map alpha exactly
    when the slider is on it (within 1e-6 deg), else radians(deg). Keeps alphas bit-identical through the panel."""
    if abs(deg - np.degrees(current)) < 1e-6:
        return float(current)
    for a in alphas:
        if abs(deg - np.degrees(a)) < 1e-6:
            return float(a)
    return float(np.radians(deg))


class TaskPanel:
    """The Task tab: planner, strategy, the start's and the goal's alpha, typed start and goal, seed, check, EPS,
    the thresholds; Load task (upload) and Download task; the GA's settings folded below."""

    def __init__(self, gui, session) -> None:
        t, s, fmap = session.task, session.task.settings, session.fmap
        self.planner = gui.add_dropdown("Planner", ("graph", "ga"), initial_value=t.planner,
                                        hint="graph: the shortest reliable motion (optimal up to a 2.5 mm lattice); "
                                             "ga: the paper's genetic planner")
        self.strategy = gui.add_dropdown("Strategy", ("reliable", "unreliable"), initial_value=t.strategy)
        self.fmap_alphas = tuple(float(a) for a in fmap.alphas)
        degs = sorted({round(float(np.degrees(a)), 6) for a in fmap.alphas})
        lo, hi = degs[0], max(degs[-1], degs[0] + ALPHA_STEP)  # a one-alpha map: a slider that cannot move off it
        marks = tuple((d, f"{d:g}") for d in degs)
        self.alpha_start = gui.add_slider("Start alpha [deg]", lo, hi, ALPHA_STEP, self._deg(t.alpha_start),
                                          marks=marks, disabled=len(degs) == 1,
                                          hint="platform orientation at the start: any value in the map's range")
        self.alpha_goal = gui.add_slider("Goal alpha [deg]", lo, hi, ALPHA_STEP, self._deg(t.alpha_goal),
                                         marks=marks, disabled=len(degs) == 1,
                                         hint="platform orientation at the goal: the path turns the platform "
                                              "linearly in between")
        self.start_in = gui.add_vector2("Start x, y [m]", t.start, step=0.001)
        self.goal_in = gui.add_vector2("Goal x, y [m]", t.goal, step=0.001)
        self.seed = gui.add_number("Seed", t.seed, min=0, step=1)
        self.check = gui.add_dropdown("Check along", ("path", "waypoints"), initial_value=s.check,
                                      hint="path: the whole motion (default); waypoints: the paper's method (GA)")
        self.eps = gui.add_number("Max P_F along the path", t.max_p_f, min=1e-9, max=1.0, step=0.0001,
                                  hint="chance constraint EPS of the reliable strategy")
        self.thresholds = gui.add_markdown("")
        self.load_btn = gui.add_upload_button("Load task or plan (JSON)", mime_type="application/json,.json",
                                              hint="a task file, or a plan JSON from the app or `rmp plan --json`")
        self.save_btn = gui.add_button("Download task (JSON)")
        self.load_msg = gui.add_markdown("")
        with gui.add_folder("GA settings (paper defaults)", expand_by_default=False):
            self.population = gui.add_number("Population p_ga", s.population, min=4, step=1)
            self.n_wp = gui.add_number("Waypoints n_wp", s.waypoints, min=2, step=1)
            self.g_max = gui.add_number("Max generations g_max", s.max_generations, min=1, step=1000)
            self.p_mut = gui.add_number("Mutation probability", s.p_mutation, min=0.0, max=1.0, step=0.01)
            self.var_xy = gui.add_number("Mutation variance x, y [m^2]", s.var_x, min=1e-6, step=0.01)
            self.stall = gui.add_number("Stall fraction of g_max", s.stall_fraction, min=0.01, max=1.0, step=0.05)

    @staticmethod
    def _deg(alpha: float) -> float:
        return round(float(np.degrees(alpha)), 6) + 0.0

    @property
    def inputs(self) -> tuple:
        """The widgets whose change is a task change (start, goal and their alphas have their own callbacks)."""
        return (self.planner, self.strategy, self.seed, self.check, self.eps, self.population, self.n_wp,
                self.g_max, self.p_mut, self.var_xy, self.stall)

    def values(self, task) -> dict:
        """The task fields as `PlannerSession.update` takes them (`task`: the current one, for exact alphas)."""
        return dict(planner=self.planner.value, strategy=self.strategy.value,
                    alpha_start=alpha_from_slider(float(self.alpha_start.value), task.alpha_start, self.fmap_alphas),
                    alpha_goal=alpha_from_slider(float(self.alpha_goal.value), task.alpha_goal, self.fmap_alphas),
                    seed=int(self.seed.value), max_p_f=float(self.eps.value),
                    settings=dict(population=int(self.population.value), waypoints=int(self.n_wp.value),
                                  max_generations=int(self.g_max.value), p_mutation=float(self.p_mut.value),
                                  var_x=float(self.var_xy.value), var_y=float(self.var_xy.value),
                                  stall_fraction=float(self.stall.value), check=self.check.value))

    def show(self, task) -> None:
        """Set every widget from `task` (the caller suppresses the change callbacks meanwhile)."""
        s = task.settings
        self.planner.value, self.strategy.value = task.planner, task.strategy
        self.alpha_start.value, self.alpha_goal.value = self._deg(task.alpha_start), self._deg(task.alpha_goal)
        self.start_in.value = tuple(round(v, 4) for v in task.start)
        self.goal_in.value = tuple(round(v, 4) for v in task.goal)
        self.seed.value, self.check.value, self.eps.value = task.seed, s.check, task.max_p_f
        self.population.value, self.n_wp.value, self.g_max.value = s.population, s.waypoints, s.max_generations
        self.p_mut.value, self.var_xy.value, self.stall.value = s.p_mutation, s.var_x, s.stall_fraction


class ComparePanel:
    """The Compare tab: Keep plan, Compare strategies, the Plans table (`rmp.compare.KeptPlans`), and per
    kept plan a Hide/Show and a Remove button. P_F(path) of each kept plan is measured on one background thread."""

    def __init__(self, gui, app) -> None:
        from rmp.compare import KeptPlans

        self.gui, self.app, self.book = gui, app, KeptPlans()
        self.keep_btn = gui.add_button("Keep plan", disabled=True, hint="keep the current plan in the scene and table")
        self.compare_btn = gui.add_button("Compare strategies", color="violet",
                                          hint="plan this task with the reliable and the unreliable strategy, with "
                                               "each planner (graph, ga), and keep every result")
        self.msg = gui.add_markdown("")
        self.table = gui.add_html("")
        self.rows = gui.add_folder("Show, hide, remove", expand_by_default=True)
        self.controls: dict[int, object] = {}
        with self.rows:
            self.clear_btn = gui.add_button("Remove all kept plans", disabled=True)
        self.keep_btn.on_click(lambda _e: self.keep())
        self.compare_btn.on_click(lambda _e: self.compare_strategies())
        self.clear_btn.on_click(lambda _e: [self.action(p.number, "Remove") for p in list(self.book.plans)])
        self._mc_lock = threading.Lock()
        self._mc_thread: threading.Thread | None = None
        self._mc_running = False
        self.comparing = False

    def compare_strategies(self) -> bool:
        """Plan the current task with each strategy and planner (rmp.compare.VARIANTS); keep every result."""
        from rmp.compare import compare_tasks

        a = self.app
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
        from rmp.compare import TaskKey

        return TaskKey.of(self.app.session.task)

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
                group = self.gui.add_button_group(f"#{plan.number} {plan.colour_name}", ("Hide", "Remove"),
                                                  hint=plan.label)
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
            if s.result is plan.result and not s.running:  # the current plan is drawn in white again
                view.draw_plan(s.result.waypoints, s.result.path, s.result.max_p_f)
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
                self.book.measure_pending(s.m, s.estimator, s.fmap.cicn, on_each=lambda _p: self.refresh(),
                                          uncertainty=s.robot.uncertainty)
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


class FilesPanel:
    """The Files tab: downloads to this browser (plan, trajectory, picture, the Plans table, every kept plan),
    and server-side exports into --out (for headless use). Every error is one line in the panel."""

    def __init__(self, gui, app) -> None:
        self.app = app
        self.dl_json = gui.add_button("Download plan (JSON)", disabled=True)
        self.dl_csv = gui.add_button("Download trajectory (CSV)", disabled=True)
        self.dl_png = gui.add_button("Download picture (PNG)", hint="this view, with legend, scale bar and caption")
        self.dl_plans = gui.add_button("Download Plans table (CSV)", disabled=True)
        self.dl_bundle = gui.add_button("Download kept plans (JSON)", disabled=True)
        self.download_msg = gui.add_markdown("")
        with gui.add_folder("On the server", expand_by_default=False):
            gui.add_markdown(f"Output folder: `{app.session.out_dir.resolve()}` (files are never overwritten)")
            self.shot_btn = gui.add_button("Screenshot (PNG)")
            self.json_btn = gui.add_button("Plan JSON", disabled=True)
            self.csv_btn = gui.add_button("Trajectory CSV", disabled=True)
            self.export_msg = gui.add_markdown("")
        for btn, kind in ((self.dl_json, "plan"), (self.dl_csv, "trajectory"), (self.dl_png, "picture"),
                          (self.dl_plans, "plans"), (self.dl_bundle, "kept")):
            btn.on_click(lambda e, k=kind: self.download(e.client, k))
        self.shot_btn.on_click(lambda e: self.screenshot(e.client))
        self.json_btn.on_click(lambda _e: self.export(app.session.export_json))
        self.csv_btn.on_click(lambda _e: self.export(app.session.export_trajectory))
        self.last_export: Path | None = None

    def enable_plan(self, enabled: bool) -> None:
        for b in (self.dl_json, self.dl_csv, self.json_btn, self.csv_btn):
            b.disabled = not enabled

    def payload(self, kind: str, client=None) -> tuple[str, bytes]:
        """(file name, content) of a download: plan, trajectory, task, plans (the table, CSV), kept (every kept
        plan, JSON) or picture (this client's view, annotated)."""
        import json

        s, book = self.app.session, self.app.book
        if kind == "plan":
            return f"{s.stem()}.json", s.plan_json().encode()
        if kind == "trajectory":
            return f"{s.stem()}_trajectory.csv", s.trajectory_csv().encode()
        if kind == "task":
            return "task.json", s.task_json().encode()
        if kind == "plans":
            return "plans.csv", book.table_csv().encode()
        if kind == "kept":
            return "kept_plans.json", json.dumps(book.bundle(), indent=2).encode()
        if kind == "picture":
            from rmp.session import png_bytes

            return f"picture_{time.strftime('%Y%m%d-%H%M%S')}.png", png_bytes(self.render_picture(client))
        raise InvalidParameter(f"unknown download {kind!r}")

    def download(self, client, kind: str, msg=None) -> bool:
        """Send a file to the browser that asked (its own downloads)."""
        msg = msg or self.download_msg
        try:
            name, content = self.payload(kind, client)
            if client is None:
                raise RmpError("no browser to send the file to")
            client.send_file_download(name, content, save_immediately=True)
        except Exception as exc:  # noqa: BLE001 - every download error is shown in the panel, none escapes
            msg.content = f"**Download failed:** {error_line(exc)}"
            return False
        msg.content = f"Sent `{name}` ({len(content):,} bytes) to this browser's downloads."
        return True

    def export(self, fn) -> Path | None:
        self.last_export = None
        try:
            self.last_export = fn()
            self.export_msg.content = f"Wrote `{self.last_export}`"
        except Exception as exc:  # noqa: BLE001 - every export error is shown in the panel, none escapes
            self.export_msg.content = f"**Export failed:** {error_line(exc)}"
        return self.last_export

    def caption(self) -> list[str]:
        return self.app.session.caption(self.app.map_alpha()[0]) + self.app.book.caption_lines()

    def picture(self, render: np.ndarray, m_per_px: float | None) -> np.ndarray:
        """The render with the legend, a scale bar (top-down views) and the caption (with the kept plans)."""
        from rmp.annotate import annotate

        field = self.app.map_tab.field.value
        _, vmin, vmax = self.app.session.map_layer(self.app.map_alpha()[0]).display_field(field)
        return annotate(over_white(render), field=field, vmin=vmin, vmax=vmax, caption=self.caption(),
                        m_per_px=m_per_px)

    def render_picture(self, client, width: int | None = None, height: int | None = None) -> np.ndarray:
        """What `client` shows (its camera; its canvas size unless given), annotated."""
        from rmp.annotate import top_view_scale

        if client is None:
            raise RmpError("a picture needs a connected browser (it renders the scene)")
        cam = client.camera
        width = width or int(min(max(cam.image_width, 200), 2400))
        height = height or int(min(max(cam.image_height, 200), 2400))
        img = client.get_render(height=height, width=width, transport_format="png")
        return self.picture(img, top_view_scale(cam.position, cam.look_at, cam.fov, height))

    def screenshot(self, client, width: int = 1200, height: int = 800) -> Path | None:
        """A picture of `client`'s view into the output folder on the server."""
        return self.export(lambda: self.app.session.export_png(self.render_picture(client, width, height)))


class App:
    """The viser scene and panel for one `PlannerSession`; every browser tab sees the same state."""

    def __init__(self, server, session) -> None:
        self.server, self.session = server, session
        self.fmap = session.fmap
        self._textures: OrderedDict[tuple[float, str], object] = OrderedDict()
        self._map_lock = threading.Lock()
        self._shown_map: tuple = ()  # (alpha key, field, opacity, visible) of the map on screen
        self._syncing = False
        self._scrub_sync = False  # the app moves the scrubber itself
        self._last_push = 0.0
        self._focus = "start"  # the endpoint edited last
        self._scrub_pose: np.ndarray | None = None  # the pose scrubbed along the plan, while the map follows it
        self._animating = threading.Event()
        g = server.gui
        g.configure_theme(control_width="large", show_share_button=False)
        g.main_panel.dock_right()  # the canvas is what is left of the window: nothing drawn under the panel
        g.main_panel.set_width(PANEL_WIDTH)
        self.view = SceneView(server, session, self._handle_moved)
        g.add_markdown("**rmp**: reliable motion planning for the 3RRR (Mech. Mach. Theory 2019). Drag the "
                       "**start** and **goal** squares, set their alphas and a strategy (Task), press **Plan**.")
        self.run = RunPanel(g)
        tabs = g.add_tab_group()
        with tabs.add_tab("Plan"):
            self.run.build_tab(g)
        with tabs.add_tab("Task"):
            self.task_tab = TaskPanel(g, session)
        with tabs.add_tab("Compare"):
            self.compare = ComparePanel(g, self)
        with tabs.add_tab("Map"):
            self.map_tab = MapPanel(g)
        with tabs.add_tab("Files"):
            self.files = FilesPanel(g, self)
        self._wire()
        self.run.show_plot(session.task.planner == "ga")
        self.refresh_map()
        self.refresh_task()
        self.compare.refresh()

    @property
    def book(self):
        """The kept plans (`rmp.compare.KeptPlans`)."""
        return self.compare.book

    def _wire(self) -> None:
        tt, r, mt = self.task_tab, self.run, self.map_tab
        for w in tt.inputs:
            w.on_update(lambda _e: self._task_changed())
        tt.start_in.on_update(lambda _e: self._typed("start"))
        tt.goal_in.on_update(lambda _e: self._typed("goal"))
        tt.load_btn.on_upload(lambda e: self.load_task(e.target.value.name, e.target.value.content))
        tt.save_btn.on_click(lambda e: self.files.download(e.client, "task", msg=tt.load_msg))
        for w in (mt.field, mt.map_visible, mt.opacity):
            w.on_update(lambda _e: self.refresh_map())
        mt.top_view_btn.on_click(lambda _e: self.view.reset_camera(self.server.get_clients().values()))
        r.plan_btn.on_click(lambda _e: self.plan())
        r.stop_btn.on_click(lambda _e: self.stop())
        r.verify_btn.on_click(lambda _e: self.verify())
        r.animate_btn.on_click(lambda _e: threading.Thread(target=self.animate, daemon=True).start())
        r.scrub.on_update(lambda _e: self.scrub())
        tt.alpha_start.on_update(lambda _e: self._alpha_moved("start"))
        tt.alpha_goal.on_update(lambda _e: self._alpha_moved("goal"))

    # -- map ------------------------------------------------------------------------------------
    def _texture(self, layer, field: str):
        """The layer's texture (`rmp.scene.map_texture`), the TEXTURES_KEPT most recent kept."""
        key = (self.session.layers.key(layer.alpha), field)
        with self._map_lock:
            if key in self._textures:
                self._textures.move_to_end(key)
                return self._textures[key]
        img = self.view.sc.map_texture(self.fmap, layer, field)
        with self._map_lock:
            self._textures[key] = img
            while len(self._textures) > TEXTURES_KEPT:
                self._textures.popitem(last=False)
        return img

    def map_alpha(self) -> tuple[float, str]:
        """The alpha [rad] the map shows and whose it is: the point scrubbed along the plan, else the endpoint
        edited last (handle, typed coordinates or its alpha slider)."""
        if self._scrub_pose is not None:
            return float(self._scrub_pose[2]), "the point scrubbed along the plan"
        return self.session.task.endpoint_alpha(self._focus), self._focus

    def refresh_map(self) -> None:
        """Show the selected field at `map_alpha` (exact colours: an unlit texture) and its legend. Callbacks may
        overlap: a result whose alpha or field is no longer wanted when it is ready is not shown."""
        mt = self.map_tab
        alpha, whose = self.map_alpha()
        field = mt.field.value
        layer = self.session.map_layer(alpha)
        img = self._texture(layer, field)
        _, vmin, vmax = layer.display_field(field)
        bar = self.view.sc.colorbar_image(field, vmin, round(vmax, 4))
        with self._map_lock:
            if self.map_alpha()[0] != alpha or mt.field.value != field:
                return  # a newer request draws its own
            shown = (self.session.layers.key(layer.alpha), field, mt.opacity.value, mt.map_visible.value)
            if shown != self._shown_map:  # the texture is sent only when it changes (~1 MB)
                self.view.show_map(img, mt.opacity.value, mt.map_visible.value)
                mt.legend.image = bar
                self._shown_map = shown
            source = ("the stored map (Monte Carlo)" if layer.stored else
                      f"the {layer.estimator} estimator (between the map's orientations)")
            mt.legend_note.content = (f"*{self.view.sc.FIELDS[field]} at alpha = {np.degrees(alpha):.4g} deg "
                                      f"({whose}), from {source}; holes and the outside are not drawn.*")

    def _follow(self, name: str) -> None:
        """Endpoint `name` is being edited: the map follows its alpha (no more the scrubbed point's)."""
        before = self.map_alpha()
        self._focus, self._scrub_pose = name, None
        if self.map_alpha() != before:
            self.refresh_map()

    def scrub(self) -> None:
        """The scrubber moved: the mechanism at that point of the plan, the map at its alpha."""
        if self._scrub_sync or self.session.result is None or self.session.running:
            return
        pose = self.session.pose_along(float(self.run.scrub.value) / 100.0)
        self._scrub_pose = pose
        self.view.draw_mechanism(pose)
        self.refresh_map()

    # -- task editing ---------------------------------------------------------------------------
    def _task_changed(self) -> None:
        if self._syncing:
            return
        if self.session.running:
            self.run.status.content = "Planning: settings apply to the next plan."
        values = self.task_tab.values(self.session.task)
        try:
            self.session.update(**values)
        except RmpError as exc:
            self.run.plan_btn.disabled = True
            self.run.status.content = f"**Plan is disabled:** {exc}"
            return
        if not self.session.running:
            self.run.show_plot(self.session.task.planner == "ga")
        self.refresh_task()

    def _alpha_moved(self, name: str) -> None:
        """The start's or the goal's alpha slider: the task, then the map and the mechanism at that endpoint."""
        if self._syncing:
            return
        self._focus, self._scrub_pose = name, None
        self._task_changed()
        self.refresh_map()
        self.view.draw_mechanism(self._focus_pose())

    def _set_typed(self, name: str, xy) -> None:
        self._syncing = True
        try:
            (self.task_tab.start_in if name == "start" else self.task_tab.goal_in).value = tuple(round(v, 4) for v in xy)
        finally:
            self._syncing = False

    def _handle_moved(self, name: str) -> None:
        x, y = (float(v) for v in self.view.handles[name].position[:2])
        self._follow(name)
        self.session.update(**{name: (x, y)})
        self.view.draw_mechanism((x, y, self.session.task.endpoint_alpha(name)))
        self._set_typed(name, (x, y))
        self.refresh_task()

    def _typed(self, name: str) -> None:
        if self._syncing:
            return
        xy = tuple(float(v) for v in (self.task_tab.start_in if name == "start" else self.task_tab.goal_in).value)
        self._follow(name)
        self.session.update(**{name: xy})
        h = self.view.handles[name]
        h.position = (*xy, h.position[2])
        self.view.draw_mechanism((*xy, self.session.task.endpoint_alpha(name)))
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
        if np.allclose(r.waypoints[0], start) and np.allclose(r.waypoints[-1], goal) and r.strategy == t.strategy:
            return
        self.view.mark_stale()
        self.run.table.content = ("<p style='margin:0.3em 0.6em'><i>Stale: the task changed after this plan; press "
                                  "Plan for the current task.</i></p>\n" + self.run.table.content)

    def refresh_task(self) -> None:
        """Endpoint colours, thresholds text, and whether Plan is enabled (and why not)."""
        self.mark_stale()
        s, t = self.session, self.session.task
        _, label = s.threshold()
        if t.turns:
            rc = (f"{s.reliable_cicn(t.alpha_start):.4f} at the start (alpha = {np.degrees(t.alpha_start):.4g} deg) "
                  f"-> {s.reliable_cicn(t.alpha_goal):.4f} at the goal (alpha = {np.degrees(t.alpha_goal):.4g} deg), "
                  "linear in alpha between the map's values")
        else:
            rc = f"{s.reliable_cicn():.4f} (from the map, alpha = {np.degrees(t.alpha_start):.4g} deg)"
        self.task_tab.thresholds.content = f"CICN = {s.fmap.cicn:g}; Reliable CICN = {rc}. Threshold in use: {label}."
        for name in ("start", "goal"):
            why = s.endpoint_problem(name)
            warn = None if why else s.endpoint_warning(name)
            self.view.set_endpoint(name, RED if why else ORANGE if warn else GREEN,
                                   f"{name}: {why}" if why else f"{name} (accepted): {warn}" if warn else name)
        if self.book.plans:
            self.compare.refresh()  # the current task's mark
        if s.running:
            return
        problem = s.problem()
        self.run.plan_btn.disabled = problem is not None
        self.compare.compare_btn.disabled = problem is not None
        self.run.status.content = f"**Plan is disabled:** {problem}" if problem else "Ready."

    def load_task(self, name: str, content: bytes) -> bool:
        """Load an uploaded task file or plan JSON; a bad file says why in one line, the task stays as it was."""
        from rmp.taskfile import read_task_file

        msg = self.task_tab.load_msg
        try:
            loaded = read_task_file(content, name or "the file")
            result = self.session.load(loaded)
        except Exception as exc:  # noqa: BLE001 - an upload never raises into the GUI
            msg.content = f"**Not loaded:** {error_line(exc)}"
            return False
        self._syncing = True
        try:
            self.task_tab.show(self.session.task)
            for n in ("start", "goal"):
                h = self.view.handles[n]
                h.position = (*getattr(self.session.task, n), h.position[2])
        finally:
            self._syncing = False
        self._focus, self._scrub_pose = "start", None
        self.refresh_map()
        self.view.draw_mechanism(self._focus_pose())
        self.refresh_task()  # a task file: the current plan (if any) is now stale
        self.run.show_plot(self.session.task.planner == "ga")
        if result is not None and len(result.history):
            self.run.plot.data = (result.history_generations.astype(float), result.history)
        if result is not None:
            self._show_result(result)
            self.run.status.content = "Loaded plan (metrics recomputed here): " + self._verdict(result)
        msg.content = f"Loaded `{name}`: {loaded.describe()}."
        return True

    # -- planning -------------------------------------------------------------------------------
    def plan(self) -> bool:
        """Start a plan in the background (no second one while one runs)."""
        return self.start_planning([self.session.task])

    def start_planning(self, tasks: list, *, on_result=None, text: str = "Planning...") -> bool:
        """Plan `tasks` one after another on the session's worker thread (one task: Plan; several: Compare)."""
        if self.session.running:
            self.run.status.content = "A plan is already running; press Stop first."
            return False
        problem = self.session.problem(tasks[0])
        if problem is not None:
            self.run.status.content = f"**Plan is disabled:** {problem}"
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
        if not self.session.start_batch(tasks, on_progress=self._on_progress, on_result=on_result,
                                        on_done=self._on_done):  # a race with another tab: back as it was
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
                    r.status.content = (f"Planning{which} (graph): stage {p.generation} of 4, length so far "
                                        f"{-p.best_cost:.4f} m")
            else:
                r.progress.value = 100.0 * p.generation / max(snap.max_generations, 1)
                if snap.running:
                    r.status.content = (f"Planning{which} (ga): generation {p.generation:,} / "
                                        f"{snap.max_generations:,}, best cost {p.best_cost:.4g}, mean ICN "
                                        f"{p.mean_icn:.4f}, mean P_F {100 * p.mean_p_f:.3f} %")
            self.view.draw_plan(p.best_waypoints)

    @staticmethod
    def _verdict(result) -> str:
        rep = result.path
        verdict = ("**reliable along the whole path**" if result.feasible else
                   "**not reliable along the path**: " + "; ".join(rep.violations()))
        how = (f"graph planner, length {result.path_length:.4f} m"
               + (f" (lattice bound {result.bound_length_m:.4f} m)" if result.bound_length_m else "")
               if result.planner == "graph" else
               f"{result.generations:,} generations ({result.stopped_by.replace('_', ' ')}), "
               f"{result.settings.check} check, length {result.path_length:.4f} m")
        return (f"{how}, {result.elapsed_s:.2f} s. Along the path: min ICN {rep.min_icn:.4f}, max P_F "
                f"{100 * rep.max_p_f:.3g} % ({result.estimator}); {verdict}.")

    def _on_done(self, result, error) -> None:
        self.push()
        compared = self.compare.finished()
        self.run.stop_btn.disabled = True
        if error or result is None:
            self.run.status.content = f"**Planning failed:** {error}"
            self.run.set_busy(False)
            self.run.verify_btn.disabled = self.run.animate_btn.disabled = self.run.scrub.disabled = True
            self.refresh_task()
            return
        if result.planner == "ga":
            self.run.plot.data = (result.history_generations.astype(float), result.history)  # every improvement
        self.run.progress.value = 100.0  # finished (by max_generations, stall or Stop: the status says which)
        self._show_result(result)
        self.run.status.content = "Done: " + (compared or "") + self._verdict(result)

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
        self.show_table()
        self.run.set_busy(False)
        self.run.plan_btn.disabled = self.compare.compare_btn.disabled = self.session.problem() is not None
        self.compare.keep_btn.disabled = self.book.contains(result)
        self.files.enable_plan(True)

    def show_table(self) -> None:
        from rmp.tables import result_tables

        s = self.session
        self.run.table.content = result_tables(s.rows(), s.result, s.path_report)

    def verify(self) -> None:
        self.run.verify_btn.disabled = True
        self.run.table.content += ("<p style='margin:0.3em 0.6em'><i>Monte Carlo running (n_s = 40,000 per waypoint "
                                   "and for the whole path)...</i></p>")
        try:
            self.session.verify()
            self.session.verify_path()
        finally:
            self.run.verify_btn.disabled = False
        self.book.adopt_measurement(self.session.result, self.session.path_report)
        self.show_table()
        self.compare.refresh()

    def animate(self, fps: float = 30.0) -> None:
        if self._animating.is_set():
            return
        self._animating.set()
        try:
            for pose in self.session.animation_poses():
                self.view.draw_mechanism(pose)
                time.sleep(1.0 / fps)
        finally:
            self._animating.clear()

    def wait_idle(self, timeout: float = 10.0) -> None:
        """Wait for the planner and the kept plans' Monte Carlo (tests, before the server stops)."""
        self.session.wait(timeout)
        self.compare.wait_idle(timeout)


def make_session(estimator: str, out_dir: str, robot_file: str | None = None):
    """A session for the robot of `robot_file` (default: the paper's); a new robot's map is built on first use."""
    from rmp.assets import estimator_for
    from rmp.cli import robot_map
    from rmp.robot import load_robot
    from rmp.session import PlannerSession

    robot = load_robot(robot_file)
    est = estimator_for(robot, estimator)
    fmap = robot_map(robot)
    return PlannerSession(robot.manipulator, fmap, est, out_dir, robot=robot)


def free_port(host: str = "127.0.0.1") -> int:
    with socket.socket() as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def wait_for_client(server, timeout: float = 30.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        clients = server.get_clients()
        if clients:
            return next(iter(clients.values()))
        time.sleep(0.05)
    raise RmpError(f"no browser connected to the app within {timeout:.0f} s")


def render_view(server, page, view, width: int, height: int) -> np.ndarray:
    """A PNG render (RGB, over white) of the scene from `view` by the browser behind `page`."""
    from rmp.browser import wait_connected

    wait_connected(page)
    client = wait_for_client(server)
    page.wait_for_timeout(1500)  # let textures and meshes arrive and draw
    img = client.get_render(height=height, width=width, wxyz=view.wxyz, position=view.position, fov=view.fov,
                            transport_format="png", timeout=60)
    return over_white(img)


def run_headless(args: argparse.Namespace) -> int:
    import viser
    from PIL import Image
    from tqdm import tqdm

    from rmp.browser import HeadlessPage, find_chromium

    from rmp.outputs import Outputs
    from rmp.scene import default_view, scene_extent

    outs = Outputs(force=args.force)
    outs.add("--screenshot", args.screenshot, (".png",))
    outs.add("--json", args.json, (".json",))
    outs.add("--export-html", args.export_html, (".html",))
    if not outs.files:
        raise InvalidParameter("--headless needs at least one of --screenshot, --json, --export-html")
    outs.check()
    for name, v in (("--width", args.width), ("--height", args.height)):
        if not 200 <= v <= 4096:
            raise InvalidParameter(f"{name} must be an integer in [200, 4096] pixels, got {v}")
    if args.browser is not None and not Path(args.browser).is_file():
        raise InvalidParameter(f"--browser {args.browser} is not a file")
    if args.screenshot:
        find_chromium(args.browser)  # fail before planning if there is no browser
    session = make_session(args.estimator, args.out, args.robot)
    session.update(start=tuple(args.start[:2]), goal=tuple(args.goal[:2]), alpha_start=float(args.start[2]),
                   alpha_goal=float(args.goal[2]),
                   strategy=args.strategy, seed=args.seed, max_p_f=args.max_p_f, planner=args.planner,
                   graph_settings=dict(spacing=args.spacing, risk_weight=args.risk_weight,
                                       turn_spacing=args.turn_spacing, turn_margin=args.turn_margin),
                   settings=dict(max_generations=args.generations, population=args.population, waypoints=args.waypoints,
                                 check=args.check or "path"))
    if args.planner == "graph" and args.check == "waypoints":
        raise InvalidParameter("--check waypoints is the GA's paper mode; add --planner ga")
    session.validate()  # both alphas in the map's range (the map is shown at any of them), then the planner's check
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        app = App(server, session)
        app.map_tab.field.value = args.map
        ga = args.planner == "ga"
        bar = tqdm(total=args.generations if ga else 4, desc=f"{args.strategy} {args.planner}",
                   unit="gen" if ga else "stage", file=sys.stderr, mininterval=0.3)

        def progress(p):
            bar.n = min(p.generation, bar.total)
            bar.refresh()
            app._on_progress(p)

        session.start_plan(on_progress=progress, on_done=app._on_done)
        result = session.wait()
        bar.close()
        if result is None:
            raise InvalidTask(session.snapshot().error or "planning failed")
        app.view.draw_mechanism(result.waypoints[0])
        if args.verify:
            session.verify()
            session.verify_path()
        for w in result.warnings:
            print(f"app.py: warning: {w}", file=sys.stderr)
        with outs:
            if args.json:
                outs.temp("--json").write_text(session.plan_json())
            if args.screenshot:
                from rmp.annotate import top_view_scale

                view = default_view(scene_extent(session.m, session.fmap, session.animation_poses(0.01)),
                                    args.width / args.height)
                url = f"http://127.0.0.1:{server.get_port()}/"
                with HeadlessPage(url, width=args.width, height=args.height, executable=args.browser) as page:
                    img = render_view(server, page, view, args.width, args.height)
                img = app.files.picture(img, top_view_scale(view.position, view.target, view.fov, args.height))
                Image.fromarray(img).save(outs.temp("--screenshot"), format="PNG")
            if args.export_html:
                outs.temp("--export-html").write_text(server.get_scene_serializer().as_html())
        written = [p for p in (args.json, args.screenshot, args.export_html) if p]
    finally:
        server.stop()
    rep = result.path
    print(f"{result.strategy} plan by the {result.planner} planner ({result.settings.check} check), "
          f"{result.elapsed_s:.2f} s, length {result.path_length:.4f} m; along the path: min ICN {rep.min_icn:.4f}, max P_F {100 * rep.max_p_f:.3g} % "
          f"({result.estimator}), reliable: {'yes' if result.feasible else 'no'}")
    for p in written:
        print(f"wrote {p}")
    return 0


def check_host(host: str, timeout: float = 3.0) -> bool:
    """Resolve and test-bind `host` within `timeout` s; returns whether it is a loopback address.

    Raises InvalidParameter (one line) for a name that does not resolve or an address not on this machine.
    """
    import ipaddress

    found: dict = {}

    def resolve() -> None:
        try:
            found["info"] = socket.getaddrinfo(host, None, type=socket.SOCK_STREAM)
        except OSError as exc:
            found["error"] = exc

    t = threading.Thread(target=resolve, daemon=True)
    t.start()
    t.join(timeout)
    if t.is_alive():
        raise InvalidParameter(f"--host {host!r}: the name did not resolve within {timeout:.0f} s")
    if "error" in found:
        raise InvalidParameter(f"--host {host!r} cannot be resolved ({found['error'].strerror or found['error']})")
    family, _, _, _, addr = found["info"][0]
    try:
        with socket.socket(family, socket.SOCK_STREAM) as sock:
            sock.bind((addr[0], 0))
    except OSError as exc:
        raise InvalidParameter(f"--host {host!r} ({addr[0]}) cannot be bound on this machine: "
                               f"{exc.strerror or exc}") from None
    return ipaddress.ip_address(addr[0].split("%")[0]).is_loopback


def serve(args: argparse.Namespace) -> int:
    import viser

    from rmp.outputs import check_folder

    loopback = check_host(args.host)
    out_problem = None
    try:
        check_folder(Path(args.out), "--out")
    except RmpError as exc:
        out_problem = str(exc)
        print(f"app.py: warning: {out_problem}; exports will fail until it is fixed", file=sys.stderr, flush=True)
    session = make_session(args.estimator, args.out, args.robot)
    server = viser.ViserServer(host=args.host, port=args.port, verbose=False)
    if not loopback:
        print(f"app.py: warning: --host {args.host} is not a loopback address: anyone who can reach port "
              f"{server.get_port()} can drive this app and write files into {Path(args.out).resolve()}",
              file=sys.stderr, flush=True)
    app = App(server, session)
    if out_problem:
        app.files.export_msg.content = f"**Exports will fail:** {out_problem}"
    if server.get_port() != args.port:
        print(f"rmp app: port {args.port} is busy; using {server.get_port()}", flush=True)
    print(f"rmp app: open http://{args.host}:{server.get_port()}/ in a browser (Ctrl+C to quit)", flush=True)
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        session.stop()
        server.stop()
    return 0


def build_parser() -> OneLineParser:
    p = OneLineParser(prog="app.py", description="rmp planner app (viser GUI, or --headless).")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=integer, default=8080, help="port (default 8080)")
    p.add_argument("--estimator", default="first-order", help="first-order (default) or ann")
    p.add_argument("--robot", metavar="FILE.toml", help="the robot (default: the paper's, assets/robots/paper.toml)")
    p.add_argument("--out", default="out", help="folder for server-side exports (default out/)")
    h = p.add_argument_group("headless scripted mode")
    h.add_argument("--headless", action="store_true", help="plan without a GUI and write the outputs below")
    add_task_args(h, required=False)  # the same task arguments as `rmp plan`
    h.add_argument("--verify", action="store_true", help="Monte Carlo P_F at every point (into --json)")
    h.add_argument("--map", choices=("failure", "conditioning"), default="failure", help="map in the screenshot")
    h.add_argument("--screenshot", metavar="OUT.png", help="PNG of the 3D scene rendered by headless Chromium")
    h.add_argument("--width", type=integer, default=1200)
    h.add_argument("--height", type=integer, default=900)
    h.add_argument("--json", metavar="OUT.json", help="the plan, as `rmp plan --json` writes it")
    h.add_argument("--export-html", metavar="OUT.html", help="the scene as a standalone HTML file")
    h.add_argument("--browser", metavar="PATH", help="Chromium executable (default /usr/bin/chromium)")
    h.add_argument("--force", action="store_true", help="replace existing output files")
    return p


def main(argv: list[str] | None = None) -> int:
    from rmp.cli import run_guarded

    def body(argv_list: list[str]) -> int:
        args = build_parser().parse_args(protect_negative(argv_list))
        if args.headless:
            if args.start is None or args.goal is None:
                raise InvalidParameter("--headless needs --start X Y A0 and --goal X Y A1")
            return run_headless(args)
        if not 0 < args.port < 65536:
            raise InvalidParameter(f"--port must be in 1..65535, got {args.port}")
        return serve(args)

    return run_guarded("app.py", list(sys.argv[1:] if argv is None else argv), body)


if __name__ == "__main__":
    sys.exit(main())
