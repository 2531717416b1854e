"""rmp app: plan reliable paths for the 3RRR in the browser (viser), or headless.

    python app.py [--host 127.0.0.1] [--port 8080] [--estimator first-order|ann] [--out out]
    python app.py --headless --start X Y A --goal X Y A [--strategy reliable|unreliable] [--seed S]
                  [--generations G] [--population P] [--waypoints N] [--verify]
                  --screenshot OUT.png [--json OUT.json] [--export-html OUT.html]

This file only wires widgets to library calls: the session (task, planner thread, exports) is
`rmp.session.PlannerSession`, the drawable geometry is `rmp.scene`, the browser driver `rmp.browser`.
"""

from __future__ import annotations

import argparse
import socket
import sys
import threading
import time
from pathlib import Path

import numpy as np

from rmp.cli import OneLineParser, add_task_args, integer, protect_negative
from rmp.errors import InvalidParameter, InvalidTask, RmpError
from rmp.scene import over_white

Z_MAP, Z_ROBOT, Z_PATH, Z_HANDLE = 0.0, 0.003, 0.006, 0.009
GREEN, RED, ORANGE, BLUE, GREY = (40, 180, 60), (220, 30, 30), (240, 140, 20), (40, 70, 160), (110, 110, 120)
WHITE, BLACK, MAGENTA, STALE = (255, 255, 255), (0, 0, 0), (230, 20, 140), (170, 170, 170)
HEIGHT = 0.06  # [m] height of the height field's maximum
PUSH_PERIOD = 0.1  # seconds between GUI updates while planning (10 Hz)


class App:
    """The viser scene and panel for one `PlannerSession`; every browser tab sees the same state."""

    def __init__(self, server, session) -> None:
        from rmp import scene

        self.server, self.session, self.scene = server, session, scene
        self.m, self.fmap = session.m, session.fmap
        self._textures: dict[tuple[int, str], object] = {}
        self._syncing = False
        self._last_push = 0.0
        self._focus = "start"
        self._animating = threading.Event()
        server.scene.set_up_direction("+z")
        server.initial_camera.position = (0.0, -0.22, 0.58)
        server.initial_camera.look_at = (0.0, 0.02, 0.0)
        server.gui.configure_theme(control_width="large", show_share_button=False)
        self._build_scene()
        self._build_panel()
        self.refresh_map()
        self.refresh_task()

    # -- scene --------------------------------------------------------------------------------
    def _build_scene(self) -> None:
        s, sc, t = self.server.scene, self.scene, self.session.task
        base = sc.base_triangle(self.m)
        self.base = s.add_line_segments("/robot/base", self._z(base, Z_ROBOT), (90, 90, 90), thickness=0.002)
        mech = sc.mechanism(self.m, (*t.start, t.alpha))
        seg = self._z(mech.link_segments(), Z_ROBOT)
        # one node per colour: uniform colours render as given, per-vertex line colours come out lighter
        self.links = [s.add_line_segments(f"/robot/{name}", seg[3 * i:3 * i + 3], color, thickness=0.005)
                      for i, (name, color) in enumerate((("proximal", BLUE), ("distal", GREY), ("platform", ORANGE)))]
        self.joints = s.add_point_cloud("/robot/joints", self._joints(mech), self._joint_colors(), point_size=0.011,
                                        point_shape="circle", point_shading="flat")
        self.map_flat = s.add_image("/map/flat", np.zeros((2, 2, 4), np.uint8), 0.1, 0.1, position=(0, 0, Z_MAP),
                                    cast_shadow=False, receive_shadow=False)
        self.map_height, self._height_key = None, None
        # the path: a white line on a black underlay; stretches with P_bar_F > EPS in magenta on top
        self.path_under = s.add_line_segments("/plan/under", np.zeros((1, 2, 3)), BLACK, thickness=0.007,
                                              visible=False)
        self.path = s.add_line_segments("/plan/path", np.zeros((1, 2, 3)), WHITE, thickness=0.004, visible=False)
        self.risk = s.add_line_segments("/plan/risk", np.zeros((1, 2, 3)), MAGENTA, thickness=0.008, visible=False)
        self.worst = s.add_icosphere("/plan/worst", radius=0.005, color=MAGENTA, visible=False)
        self.worst_label = s.add_label("/plan/worst/label", "", position=(0.008, -0.008, 0.0), anchor="top-left")
        self._stale = False
        self.waypoints = s.add_point_cloud("/plan/waypoints", np.zeros((1, 3)), GREEN, point_size=0.013,
                                           point_shape="circle", point_shading="flat", visible=False)
        self.handles = {}
        self.dots = {}
        self.labels = {}
        for name, xy in (("start", t.start), ("goal", t.goal)):
            h = s.add_transform_controls(f"/{name}", scale=0.07, active_axes=(True, True, False),
                                         disable_rotations=True, disable_sliders=True, depth_test=False,
                                         position=(*xy, Z_HANDLE))
            self.dots[name] = s.add_icosphere(f"/{name}/dot", radius=0.007, color=GREEN, position=(0, 0, 0))
            self.labels[name] = s.add_label(f"/{name}/label", name, position=(0.012, 0.012, 0.0),
                                            anchor="bottom-left")
            h.on_update(self._handle_moved(name))
            self.handles[name] = h

    @staticmethod
    def _z(seg_xy: np.ndarray, z: float) -> np.ndarray:
        return np.concatenate([seg_xy, np.full(seg_xy.shape[:-1] + (1,), z)], axis=-1)

    @staticmethod
    def _joint_colors() -> np.ndarray:
        return np.array([(20, 20, 20)] * 3 + [BLUE] * 3 + [ORANGE] * 3, np.uint8)

    def _joints(self, mech) -> np.ndarray:
        return self._z(mech.joints(), Z_ROBOT + 0.001)

    def draw_mechanism(self, pose) -> None:
        mech = self.scene.mechanism(self.m, pose)
        seg = self._z(mech.link_segments(), Z_ROBOT)
        with self.server.atomic():
            for i, node in enumerate(self.links):
                node.points = seg[3 * i:3 * i + 3]
            self.joints.points = self._joints(mech)

    def _texture(self, k: int, field: str):
        key = (k, field)
        if key not in self._textures:
            self._textures[key] = self.scene.map_texture(self.fmap, k, field)
        return self._textures[key]

    def refresh_map(self) -> None:
        """Show the selected field at the task's alpha (exact colours: an unlit texture), or the height field."""
        k = self.fmap.alpha_index(self.session.task.alpha)
        field = self.field.value
        _, vmin, vmax = self.fmap.display_field(k, field)
        show = self.map_visible.value
        with self.server.atomic():
            if self.height.value:
                if self._height_key != (k, field):  # a new mesh only when alpha or the field changed
                    if self.map_height is not None:
                        self.map_height.remove()
                    mesh = self.scene.map_mesh(self.fmap, k, field, height=HEIGHT)
                    self.map_height = self.server.scene.add_mesh_trimesh(
                        "/map/height", mesh, position=(0, 0, Z_MAP), cast_shadow=False, receive_shadow=False)
                    self._height_key = (k, field)
                self.map_height.visible = show
                self.map_flat.visible = False
            else:
                if self.map_height is not None:
                    self.map_height.remove()
                    self.map_height, self._height_key = None, None
                img = self._texture(k, field)
                self.map_flat.image = img.with_opacity(self.opacity.value)[::-1]  # viser: row 0 at -y
                self.map_flat.render_width, self.map_flat.render_height = img.size_m
                self.map_flat.position = (*img.center, Z_MAP)
                self.map_flat.visible = show
            # above the height field, the mechanism, path and handles stay visible
            lift = HEIGHT + 0.005 if self.height.value else 0.0
            for node in (self.base, *self.links, self.joints, self.path_under, self.path, self.risk, self.waypoints):
                node.position = (0.0, 0.0, lift)
            for h in self.handles.values():
                h.position = (*h.position[:2], Z_HANDLE + lift)
        self.opacity.disabled = self.height.value  # opacity applies to the flat map
        self.legend.image = self.scene.colorbar_image(field, vmin, round(vmax, 4))
        self.legend_note.content = (
            f"*{self.scene.FIELDS[field]} at alpha = {np.degrees(self.fmap.alphas[k]):.0f} deg; holes and the "
            "outside are not drawn.* " + ("*The height field is shaded: its colours only approximate the legend; "
                                           "the flat map shows them exactly.*" if self.height.value else ""))

    # -- panel ----------------------------------------------------------------------------------
    def _build_panel(self) -> None:
        import viser.uplot as uplot

        g, t, s = self.server.gui, self.session.task, self.session.task.settings
        g.add_markdown("**rmp** — reliable motion planning for the 3RRR (Mech. Mach. Theory 2019). Drag the "
                       "**start** and **goal** handles, pick a strategy, press **Plan**.")
        with g.add_folder("Task"):
            self.planner = g.add_dropdown("Planner", ("graph", "ga"), initial_value=t.planner,
                                          hint="graph: the shortest reliable motion (optimal up to a 2.5 mm lattice); "
                                               "ga: the paper's genetic planner")
            self.strategy = g.add_dropdown("Strategy", ("reliable", "unreliable"), initial_value=t.strategy)
            alphas = [int(round(np.degrees(a))) for a in self.fmap.alphas]
            self.alpha = g.add_slider("alpha [deg]", min(alphas), max(alphas), 15, int(round(np.degrees(t.alpha))),
                                      marks=tuple(alphas), hint="constant platform orientation (the map's values)")
            self.start_in = g.add_vector2("Start x, y [m]", t.start, step=0.001)
            self.goal_in = g.add_vector2("Goal x, y [m]", t.goal, step=0.001)
            self.seed = g.add_number("Seed", t.seed, min=0, step=1)
            self.check = g.add_dropdown("Check along", ("path", "waypoints"), initial_value=s.check,
                                        hint="path: the whole motion (default); waypoints: the paper's method")
            self.eps = g.add_number("Max P_F along the path", t.max_p_f, min=1e-9, max=1.0, step=0.0001,
                                    hint="chance constraint EPS of the reliable strategy")
            self.thresholds = g.add_markdown("")
        with g.add_folder("Map"):
            self.field = g.add_dropdown("Show", ("failure", "conditioning"), initial_value="failure")
            self.map_visible = g.add_checkbox("Visible", True)
            self.height = g.add_checkbox("Height field (3D, shaded)", False)
            self.opacity = g.add_slider("Opacity", 0.1, 1.0, 0.05, 1.0)
            self.legend = g.add_image(np.zeros((2, 2, 3), np.uint8), label="Legend")
            self.legend_note = g.add_markdown("")
        with g.add_folder("Plan"):
            self.plan_btn = g.add_button("Plan", color="green", icon=None)
            self.stop_btn = g.add_button("Stop", color="red", disabled=True)
            self.status = g.add_markdown("")
            self.progress = g.add_progress_bar(0.0)
            self.plot = g.add_uplot(data=(np.zeros(1), np.zeros(1)),
                                    series=(uplot.Series(label="generation"),
                                            uplot.Series(label="best cost", stroke="red", width=2)),
                                    scales={"x": uplot.Scale(time=False, auto=True), "y": uplot.Scale(auto=True)},
                                    title="GA convergence (best cost per generation)", aspect=1.6)
        with g.add_folder("Result"):
            self.table = g.add_markdown("No plan yet.")
            self.verify_btn = g.add_button("Monte Carlo: waypoints and whole path", disabled=True)
            self.animate_btn = g.add_button("Animate", disabled=True)
        with g.add_folder("Export"):
            g.add_markdown(f"Output folder: `{self.session.out_dir.resolve()}` (files are never overwritten)")
            self.shot_btn = g.add_button("Screenshot (PNG)")
            self.json_btn = g.add_button("Plan JSON", disabled=True)
            self.csv_btn = g.add_button("Trajectory CSV", disabled=True)
            self.export_msg = g.add_markdown("")

        with g.add_folder("GA settings (paper defaults)", expand_by_default=False):
            self.population = g.add_number("Population p_ga", s.population, min=4, step=1)
            self.n_wp = g.add_number("Waypoints n_wp", s.waypoints, min=2, step=1)
            self.g_max = g.add_number("Max generations g_max", s.max_generations, min=1, step=1000)
            self.p_mut = g.add_number("Mutation probability", s.p_mutation, min=0.0, max=1.0, step=0.01)
            self.var_xy = g.add_number("Mutation variance x, y [m^2]", s.var_x, min=1e-6, step=0.01)
            self.stall = g.add_number("Stall fraction of g_max", s.stall_fraction, min=0.01, max=1.0, step=0.05)
        for w in (self.planner, self.strategy, self.alpha, self.seed, self.check, self.eps, self.population, self.n_wp, self.g_max,
                  self.p_mut, self.var_xy, self.stall):
            w.on_update(lambda _e: self._task_changed())
        self.start_in.on_update(lambda _e: self._typed("start"))
        self.goal_in.on_update(lambda _e: self._typed("goal"))
        for w in (self.field, self.map_visible, self.height, self.opacity):
            w.on_update(lambda _e: self.refresh_map())
        self.plan_btn.on_click(lambda _e: self.plan())
        self.stop_btn.on_click(lambda _e: self.stop())
        self.verify_btn.on_click(lambda _e: self.verify())
        self.animate_btn.on_click(lambda _e: threading.Thread(target=self.animate, daemon=True).start())
        self.shot_btn.on_click(lambda e: self.screenshot(e.client))
        self.json_btn.on_click(lambda _e: self._export(self.session.export_json))
        self.csv_btn.on_click(lambda _e: self._export(self.session.export_trajectory))

    # -- task editing ---------------------------------------------------------------------------
    def _task_changed(self) -> None:
        if self.session.running:
            self.status.content = "Planning: settings apply to the next plan."
        alpha_changed = abs(np.radians(self.alpha.value) - self.session.task.alpha) > 1e-12
        try:
            self.session.update(planner=self.planner.value, strategy=self.strategy.value,
                                alpha=float(np.radians(self.alpha.value)),
                                seed=int(self.seed.value), max_p_f=float(self.eps.value),
                                settings=dict(population=int(self.population.value), waypoints=int(self.n_wp.value),
                                              max_generations=int(self.g_max.value),
                                              p_mutation=float(self.p_mut.value), var_x=float(self.var_xy.value),
                                              var_y=float(self.var_xy.value), stall_fraction=float(self.stall.value),
                                              check=self.check.value))
        except RmpError as exc:
            self.plan_btn.disabled = True
            self.status.content = f"**Plan is disabled:** {exc}"
            return
        if alpha_changed:
            self.refresh_map()
            self.draw_mechanism(self._focus_pose())
        self.refresh_task()

    def _handle_moved(self, name: str):
        def moved(_event) -> None:
            x, y = (float(v) for v in self.handles[name].position[:2])
            self._focus = name
            self.session.update(**{name: (x, y)})
            self.draw_mechanism((x, y, self.session.task.alpha))
            self._syncing = True
            try:
                (self.start_in if name == "start" else self.goal_in).value = (round(x, 4), round(y, 4))
            finally:
                self._syncing = False
            self.refresh_task()

        return moved

    def _typed(self, name: str) -> None:
        if self._syncing:
            return
        xy = tuple(float(v) for v in (self.start_in if name == "start" else self.goal_in).value)
        self._focus = name
        self.session.update(**{name: xy})
        self.handles[name].position = (*xy, self.handles[name].position[2])
        self.draw_mechanism((*xy, self.session.task.alpha))
        self.refresh_task()

    def _focus_pose(self) -> tuple[float, float, float]:
        t = self.session.task
        return (*(t.start if self._focus == "start" else t.goal), t.alpha)

    def mark_stale(self) -> None:
        """Grey the drawn plan and its table once the task differs from the one it was planned for."""
        r = self.session.result
        if r is None or self._stale or self.session.running:
            return
        t = self.session.task
        same = (np.allclose(r.waypoints[0], [*t.start, t.alpha]) and np.allclose(r.waypoints[-1], [*t.goal, t.alpha])
                and r.strategy == t.strategy)
        if same:
            return
        self._stale = True
        with self.server.atomic():
            self.path.color = STALE
            self.risk.visible = False
            self.worst.visible = False
            self.worst_label.visible = False
        self.table.content = ("*Stale: the task changed after this plan; press Plan for the current task.*\n\n"
                              + self.table.content)

    def refresh_task(self) -> None:
        """Endpoint colours, thresholds text, and whether Plan is enabled (and why not)."""
        self.mark_stale()
        s = self.session
        _, label = s.threshold()
        self.thresholds.content = (f"CICN = {s.fmap.cicn:g}; Reliable CICN = {s.reliable_cicn():.4f} (from the map, "
                                   f"alpha = {np.degrees(s.task.alpha):.0f} deg). Threshold in use: {label}.")
        for name in ("start", "goal"):
            why = s.endpoint_problem(name)
            warn = None if why else s.endpoint_warning(name)
            self.dots[name].color = RED if why else ORANGE if warn else GREEN
            self.labels[name].text = f"{name}: {why}" if why else f"{name} (accepted): {warn}" if warn else name
            x = (s.task.start if name == "start" else s.task.goal)[0]
            right = x > 0.0  # labels grow away from the panel on the right, so they stay inside the canvas
            self.labels[name].anchor = "bottom-right" if right else "bottom-left"
            self.labels[name].position = (-0.012 if right else 0.012, 0.012, 0.0)
        if s.running:
            return
        problem = s.problem()
        self.plan_btn.disabled = problem is not None
        self.status.content = f"**Plan is disabled:** {problem}" if problem else "Ready."

    # -- planning -------------------------------------------------------------------------------
    def plan(self) -> bool:
        """Start a plan in the background (no second one while one runs)."""
        if self.session.running:
            self.status.content = "A plan is already running; press Stop first."
            return False
        self._last_push = 0.0
        if not self.session.start_plan(on_progress=self._on_progress, on_done=self._on_done):
            self.status.content = f"**Plan is disabled:** {self.session.problem() or 'a plan is running'}"
            return False
        self.plan_btn.disabled = True
        self.stop_btn.disabled = False
        for b in (self.verify_btn, self.animate_btn, self.json_btn, self.csv_btn):
            b.disabled = True
        self.table.content = "Planning..."
        self.status.content = "Planning..."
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
        with self.server.atomic():
            if len(snap.generations):
                self.plot.data = (snap.generations, snap.best_cost)
            p = snap.progress
            if p is not None and self.session.task.planner == "graph":
                self.progress.value = min(100.0, 25.0 * p.generation)
                if snap.running:
                    self.status.content = (f"Planning (graph): stage {p.generation} of 4, length so far "
                                           f"{-p.best_cost:.4f} m")
                self.draw_path(p.best_waypoints)
            elif p is not None:
                self.progress.value = 100.0 * p.generation / max(snap.max_generations, 1)
                if snap.running:
                    self.status.content = (f"Planning: generation {p.generation:,} / {snap.max_generations:,}, "
                                           f"best cost {p.best_cost:.4g}, mean ICN {p.mean_icn:.4f}, "
                                           f"mean P_F {100 * p.mean_p_f:.3f} %")
                self.draw_path(p.best_waypoints)

    def _on_done(self, result, error) -> None:
        self.push()
        self.stop_btn.disabled = True
        if error or result is None:
            self.status.content = f"**Planning failed:** {error}"
            self.refresh_task()
            return
        self.draw_path(result.waypoints, result.path, result.max_p_f)
        if result.planner == "ga":
            self.plot.data = (result.history_generations.astype(float), result.history)  # every improvement
        self.progress.value = 100.0  # finished (by max_generations, stall or Stop: the status says which)
        rep = result.path
        verdict = ("**reliable along the whole path**" if result.feasible else
                   "**not reliable along the path**: " + "; ".join(rep.violations()))
        how = (f"graph planner, length {result.path_length:.4f} m (lattice bound {result.bound_length_m:.4f} m)"
               if result.planner == "graph" else
               f"{result.generations:,} generations ({result.stopped_by.replace('_', ' ')}), "
               f"{result.settings.check} check, length {result.path_length:.4f} m")
        self.status.content = (f"Done: {how}, {result.elapsed_s:.2f} s. Along the path: min ICN "
                               f"{rep.min_icn:.4f}, max P_F {100 * rep.max_p_f:.3g} % ({result.estimator}); "
                               f"{verdict}.")
        self.show_table()
        for b in (self.verify_btn, self.animate_btn, self.json_btn, self.csv_btn):
            b.disabled = False
        self.plan_btn.disabled = self.session.problem() is not None

    def draw_path(self, wp: np.ndarray, report=None, eps: float = 0.001) -> None:
        """The path (n, 3); with a `rmp.path.PathReport`, the stretches with P_bar_F > eps and the worst point."""
        pts = wp[:, :2] if report is None else report.samples.poses[:, :2]
        seg = self._z(np.stack([pts[:-1], pts[1:]], axis=1), Z_PATH)
        with self.server.atomic():
            self._stale = False
            self.path.color = WHITE
            self.path_under.points = seg - np.array([0, 0, 0.0005])
            self.path.points = seg
            self.path_under.visible = self.path.visible = True
            self.waypoints.points = self._z(wp[1:-1, :2], Z_PATH + 0.001)
            self.waypoints.colors = np.broadcast_to(np.array(GREEN, np.uint8), (len(wp) - 2, 3)).copy()
            self.waypoints.visible = True
            bad = None
            if report is not None:
                eps = min(eps, 1.0)
                over = report.p_f > eps
                bad = over[:-1] | over[1:]
            if bad is not None and bad.any():
                self.risk.points = seg[bad] + np.array([0, 0, 0.0005])
                self.risk.visible = True
            else:
                self.risk.visible = False
            if report is not None:
                i = report.max_p_f_index if report.max_p_f > 0 else report.min_icn_index
                self.worst.position = (*report.samples.poses[i, :2], Z_PATH + 0.002)
                self.worst.color = MAGENTA if report.max_p_f > eps else GREEN
                self.worst_label.text = (f"worst: P_F {100 * report.max_p_f:.3g} %, min ICN {report.min_icn:.3f}")
                self.worst.visible = self.worst_label.visible = True
            else:
                self.worst.visible = self.worst_label.visible = False

    def show_table(self) -> None:
        rows = self.session.rows()
        mc = rows and "p_f_mc" in rows[0]
        head = "| k | x [m] | y [m] | ICN | P̄_F [%] |" + (" MC P_F [%] |" if mc else "")
        lines = ["**Waypoints**", "", head, "|---" * (6 if mc else 5) + "|"]
        for r in rows:
            line = f"| {r['k']} | {r['x']:.4f} | {r['y']:.4f} | {r['icn']:.4f} | {100 * r['p_f']:.3f} |"
            lines.append(line + (f" {100 * r['p_f_mc']:.3f} |" if mc else ""))
        res = self.session.result
        if res is not None and res.path is not None:
            lines += ["", "**Segments (whole motion)**", "", "| seg | length [mm] | min ICN | max P̄_F [%] |",
                      "|---|---|---|---|"]
            for sg in res.path.segments:
                lines.append(f"| {sg['k']}→{sg['k'] + 1} | {1000 * sg['length_m']:.1f} | {sg['min_icn']:.4f} | "
                             f"{100 * sg['max_p_f']:.3g} |")
            pr = self.session.path_report
            mc_line = (f"P_F(path) by Monte Carlo (n_s = {pr.mc.n_samples:,}): **{100 * pr.mc.p_f_path:.3g} %** "
                       f"(SE {100 * pr.mc.se:.2g} %)" if pr is not None else
                       "P_F(path): press *Monte Carlo* below")
            lines += ["", f"**Path:** {res.path.samples.length:.3f} m, min ICN {res.path.min_icn:.4f}, max P̄_F "
                      f"{100 * res.path.max_p_f:.3g} %, {1000 * res.path.length_above:.1f} mm above 1 %. {mc_line}"]
        self.table.content = "\n".join(lines)

    def verify(self) -> None:
        self.verify_btn.disabled = True
        self.table.content += "\n\n*Monte Carlo running (n_s = 40,000 per waypoint and for the whole path)...*"
        try:
            self.session.verify()
            self.session.verify_path()
        finally:
            self.verify_btn.disabled = False
        self.show_table()

    def animate(self, fps: float = 30.0) -> None:
        if self._animating.is_set():
            return
        self._animating.set()
        try:
            for pose in self.session.animation_poses():
                self.draw_mechanism(pose)
                time.sleep(1.0 / fps)
        finally:
            self._animating.clear()

    # -- exports --------------------------------------------------------------------------------
    def _export(self, fn) -> None:
        from rmp.cli import describe_failure

        self._last_export = None
        try:
            self._last_export = fn()
            self.export_msg.content = f"Wrote `{self._last_export}`"
        except Exception as exc:  # noqa: BLE001 - every export error is shown in the panel, none escapes
            self.export_msg.content = f"**Export failed:** {describe_failure(exc)[0]}"

    def picture(self, render: np.ndarray, m_per_px: float | None) -> np.ndarray:
        """The render with the legend, a scale bar (top-down views) and the caption."""
        from rmp.annotate import annotate

        k = self.fmap.alpha_index(self.session.task.alpha)
        _, vmin, vmax = self.fmap.display_field(k, self.field.value)
        return annotate(over_white(render), field=self.field.value, vmin=vmin, vmax=vmax,
                        caption=self.session.caption(), m_per_px=m_per_px)

    def screenshot(self, client, width: int = 1200, height: int = 800) -> Path | None:
        from rmp.annotate import top_view_scale

        def shot() -> Path:
            img = client.get_render(height=height, width=width, transport_format="png")
            cam = client.camera
            scale = top_view_scale(cam.position, cam.look_at, cam.fov, height)
            return self.session.export_png(self.picture(img, scale))

        self._export(shot)
        return getattr(self, "_last_export", None)


def make_session(estimator: str, out_dir: str):
    from rmp.assets import load_estimator, load_paper_map
    from rmp.manipulator import PAPER
    from rmp.session import PlannerSession

    fmap = load_paper_map()
    return PlannerSession(PAPER, fmap, load_estimator(estimator, PAPER, cicn=fmap.cicn), out_dir)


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
    from rmp.planner import validate_task

    from rmp.outputs import Outputs
    from rmp.scene import framing_view, scene_extent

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
    session = make_session(args.estimator, args.out)
    session.update(start=tuple(args.start[:2]), goal=tuple(args.goal[:2]), alpha=float(args.start[2]),
                   strategy=args.strategy, seed=args.seed, max_p_f=args.max_p_f, planner=args.planner,
                   graph_settings=dict(spacing=args.spacing, risk_weight=args.risk_weight),
                   settings=dict(max_generations=args.generations, population=args.population, waypoints=args.waypoints,
                                 check=args.check or "path"))
    if args.planner == "graph" and args.check == "waypoints":
        raise InvalidParameter("--check waypoints is the GA's paper mode; add --planner ga")
    session.fmap.alpha_index(args.start[2])  # the scene needs a map at this alpha
    validate_task(session.m, session.estimator, args.start, args.goal, args.strategy, session.fmap.cicn,
                  session.reliable_cicn(args.start[2]))  # the planner's own check, on both poses as given
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        app = App(server, session)
        app.field.value = args.map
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
        app.draw_mechanism(result.waypoints[0])
        if args.verify:
            session.verify()
            session.verify_path()
        for w in result.warnings:
            print(f"app.py: warning: {w}", file=sys.stderr)
        with outs:
            if args.json:
                import json

                outs.temp("--json").write_text(json.dumps(session.plan_dict(), indent=2))
            if args.screenshot:
                from rmp.annotate import top_view_scale

                view = framing_view(scene_extent(session.m, session.fmap, session.animation_poses(0.01)),
                                    args.width / args.height)
                url = f"http://127.0.0.1:{server.get_port()}/"
                with HeadlessPage(url, width=args.width, height=args.height, executable=args.browser) as page:
                    img = render_view(server, page, view, args.width, args.height)
                img = app.picture(img, top_view_scale(view.position, view.target, view.fov, args.height))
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
    session = make_session(args.estimator, args.out)
    server = viser.ViserServer(host=args.host, port=args.port, verbose=False)
    if not loopback:
        print(f"app.py: warning: --host {args.host} is not a loopback address: anyone who can reach port "
              f"{server.get_port()} can drive this app and write files into {Path(args.out).resolve()}",
              file=sys.stderr, flush=True)
    app = App(server, session)
    if out_problem:
        app.export_msg.content = f"**Exports will fail:** {out_problem}"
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
    p.add_argument("--out", default="out", help="folder for exports (default out/)")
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
                raise InvalidParameter("--headless needs --start X Y A and --goal X Y A")
            return run_headless(args)
        if not 0 < args.port < 65536:
            raise InvalidParameter(f"--port must be in 1..65535, got {args.port}")
        return serve(args)

    return run_guarded("app.py", list(sys.argv[1:] if argv is None else argv), body)


if __name__ == "__main__":
    sys.exit(main())
