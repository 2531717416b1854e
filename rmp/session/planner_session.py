"""A planning session: the task being edited, one background planner run at a time, its live
convergence, the result, Monte Carlo verification and exports. No GUI code: the app binds
widgets to this object, and tests drive it directly.

Thread safety: `start_plan` runs `rmp.planner.plan` on a worker thread; the convergence history
and the latest progress are guarded by a lock and read with `snapshot`.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from rmp.arch import Geometry
from rmp.collision.clearance import refuse_colliding_endpoints
from rmp.errors import RmpError
from rmp.io.exports import png_bytes, unique_path
from rmp.io.guard import describe_failure
from rmp.maps.failure_map import FailureMap
from rmp.maps.layer import MapLayers
from rmp.maps.reliable_cicn import reliable_cicn_at, reliable_curve
from rmp.paths.along import pose_at_fraction, poses_along
from rmp.paths.trajectory import csv_text, joint_trajectory
from rmp.planning.chance import plan_with_path_bound
from rmp.planning.ga import PlanResult, Progress, validate_task
from rmp.planning.run import plan_task
from rmp.planning.task import endpoint_problem, endpoint_warning, threshold_for
from rmp.reliability.constants import DEFAULT_SAMPLES
from rmp.reliability.intervals import ci95_or_one
from rmp.session.caption import caption_lines
from rmp.session.task import Task, default_task
from rmp.session.timing import PlanTiming, plan_timing

if TYPE_CHECKING:
    from rmp.paths.check import PathReport


@dataclass
class Snapshot:
    running: bool
    generations: np.ndarray  # (G,) generation numbers reported so far
    best_cost: np.ndarray  # (G,)
    progress: Progress | None
    result: PlanResult | None
    error: str | None
    max_generations: int
    planner: str = "graph"  # of the plan running (or last run)
    batch: tuple[int, int] = (1, 1)  # (which, of how many) for a batch (Compare strategies)


class PlannerSession:
    """One manipulator, map and estimator; a task; at most one planner thread."""

    def __init__(self, m: Geometry, fmap: FailureMap, estimator, out_dir: str | Path = "out", *, robot=None) -> None:
        from rmp.io.robot import PAPER_ROBOT, Robot

        self.m, self.fmap, self.estimator = m, fmap, estimator
        self.robot = robot or (
            PAPER_ROBOT if m == PAPER_ROBOT.manipulator else Robot(name="unnamed", manipulator=m, cicn=fmap.cicn)
        )
        self.out_dir = Path(out_dir)
        self.task = default_task(m, fmap)  # the paper's task 1, or a spatial robot's across its workspace
        self._lock = threading.Lock()
        self._cancel = threading.Event()
        self._thread: threading.Thread | None = None
        self._gens: list[int] = []
        self._costs: list[float] = []
        self._progress: Progress | None = None
        self.result: PlanResult | None = None
        self.result_task: Task | None = None  # the task `result` was planned for (or loaded with)
        self.p_f_mc: np.ndarray | None = None
        self.p_f_mc_ci95: list | None = None  # exact 95 % intervals of p_f_mc ([1, 1] where eq. 6 set 1)
        self._path_bounds: dict[int, tuple] = {}  # id(result) -> (result, chance keys) of --max-p-f-path plans
        self.path_report: PathReport | None = None  # with Monte Carlo, after verify_path
        self._error: str | None = None
        self._rc_cache: dict[float, float] = {}
        self._rc_curve = None  # the Reliable CICN over alpha (`reliable_threshold`), made on first use
        self.layers = MapLayers(fmap, m, estimator)  # the map at any alpha (`map_layer`)
        self._running_task: Task = self.task
        self._batch: tuple[int, int] = (1, 1)
        self._timing: tuple[PlanResult | None, PlanTiming | None] = (None, None)  # (result, its timing)

    # -- the task ---------------------------------------------------------------------------
    def reliable_cicn(self, alpha: float | None = None) -> float:
        """The Reliable CICN at one alpha [rad] (default: the start's): the map's value at a map alpha, linear in
        between (`rmp.maps.reliable_cicn.reliable_cicn_at`)."""
        a = self.task.alpha_start if alpha is None else float(alpha)
        if a not in self._rc_cache:
            self._rc_cache[a] = reliable_cicn_at(self.fmap, a)
        return self._rc_cache[a]

    def reliable_threshold(self):
        """What the planner's task check takes as the Reliable CICN: the curve over alpha
        (`rmp.maps.reliable_cicn.reliable_curve`)."""
        if self._rc_curve is None:
            self._rc_curve = reliable_curve(self.fmap)
        return self._rc_curve

    def threshold(self, name: str = "start") -> tuple[float, str]:
        """The ICN threshold of the task's strategy at the alpha of endpoint `name`, and its name ("CICN" or
        "Reliable CICN")."""
        a = self.task.endpoint_alpha(name)
        thr, label = threshold_for(self.task.strategy, self.fmap.cicn, self.reliable_cicn(a))
        return float(thr.at(a)), label

    def map_layer(self, alpha: float):
        """The failure and conditioning map at `alpha` [rad] (`rmp.maps.layer.MapLayer`, cached): the stored map at a
        map alpha, the estimator's values in between."""
        return self.layers.at(alpha)

    def update(self, **changes) -> None:
        """Change task fields (start, goal, alpha_start, alpha_goal or alpha for both, strategy, seed, settings);
        a running plan keeps its own copy."""
        if "settings" in changes and isinstance(changes["settings"], dict):
            changes["settings"] = replace(self.task.settings, **changes["settings"])
        if "graph_settings" in changes and isinstance(changes["graph_settings"], dict):
            changes["graph_settings"] = replace(self.task.graph_settings, **changes["graph_settings"])
        if "planner" in changes and changes["planner"] not in ("graph", "ga"):
            raise RmpError(f"planner must be graph or ga, got {changes['planner']!r}")
        self.task = replace(self.task, **changes)

    def endpoint_problem(self, name: str) -> str | None:
        """Why the start or the goal alone cannot be planned from ("outside the workspace", ICN <= CICN)."""
        return endpoint_problem(self.m, self.task.poses()[0 if name == "start" else 1], self.fmap.cicn)

    def endpoint_warning(self, name: str) -> str | None:
        """A warning for an accepted endpoint with CICN < ICN <= the strategy's threshold (with its P_F)."""
        return endpoint_warning(
            self.m,
            self.estimator,
            self.task.poses()[0 if name == "start" else 1],
            self.fmap.cicn,
            *self.threshold(name),
        )

    def validate(self, task: Task | None = None) -> list[str]:
        """Check the current task (or `task`) as the planner will: both alphas in the map's range, then
        `rmp.planner.validate_task`, then that neither endpoint touches an obstacle; returns the warnings. Raises
        RmpError (one line)."""
        t = self.task if task is None else task
        for name in ("start", "goal"):
            try:
                self.fmap.check_alpha_range(t.endpoint_alpha(name))
            except RmpError as exc:
                raise type(exc)(f"{name} {exc}") from None
        start, goal = t.poses()
        warnings = validate_task(
            self.m,
            self.estimator,
            start,
            goal,
            t.strategy,
            self.fmap.cicn,
            self.reliable_threshold() if t.turns else self.reliable_cicn(t.alpha_start),
        )[2]
        refuse_colliding_endpoints(self.m, start, goal, t.obstacles, self.robot.link_radius)  # as every planner
        return warnings

    def problem(self, task: Task | None = None) -> str | None:
        """Why the current task (or `task`) cannot be planned (one line), or None."""
        try:
            self.validate(task)
        except RmpError as exc:
            return str(exc)
        return None

    # -- planning ---------------------------------------------------------------------------
    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def start_plan(
        self,
        on_progress: Callable[[Progress], None] | None = None,
        on_done: Callable[[PlanResult | None, str | None], None] | None = None,
    ) -> bool:
        """Start planning the current task on a worker thread; False (and nothing started) if one
        is running or the task is invalid (see `problem`)."""
        return self.start_batch([self.task], on_progress=on_progress, on_done=on_done)

    def start_batch(
        self,
        tasks: list[Task],
        on_progress: Callable[[Progress], None] | None = None,
        on_result: Callable[[Task, PlanResult | None, str | None], None] | None = None,
        on_done: Callable[[PlanResult | None, str | None], None] | None = None,
    ) -> bool:
        """Plan several tasks one after another on the worker thread (Compare strategies); `on_result` after
        each, `on_done` at the end with `result`: the plan of the task being edited if the batch has it, else the
        last one. Stop ends the batch. False (nothing started) if a plan runs or the first task is invalid."""
        with self._lock:
            if self.running or not tasks or self.problem(tasks[0]) is not None:
                return False
            self._cancel.clear()
            self._gens, self._costs, self._progress, self._error = [], [], None, None
            self.result, self.result_task, self.p_f_mc, self.path_report = None, None, None, None
            self._running_task, self._batch = tasks[0], (1, len(tasks))
            self._thread = threading.Thread(
                target=self._run, args=(list(tasks), on_progress, on_result, on_done), daemon=True, name="rmp-planner"
            )
            self._thread.start()
        return True

    def _plan_one(self, task: Task, on_progress) -> tuple[PlanResult | None, str | None]:
        start, goal = task.poses()

        def progress(p: Progress) -> None:
            with self._lock:
                if not self._gens or p.generation > self._gens[-1]:
                    self._gens.append(p.generation)
                    self._costs.append(p.best_cost)
                self._progress = p
            if on_progress is not None:
                on_progress(p)

        problem = self.problem(task)
        if problem is not None:
            return None, problem

        def plan_at(eps: float) -> PlanResult:
            return plan_task(
                self.m,
                self.estimator,
                self.fmap,
                start,
                goal,
                planner=task.planner,
                strategy=task.strategy,
                seed=task.seed,
                max_p_f=eps,
                ga_settings=task.settings,
                graph_settings=task.graph_settings,
                on_progress=progress,
                report_every=250,
                cancel=self._cancel,
                obstacles=task.obstacles or None,
                link_radius=self.robot.link_radius,
            )

        try:
            if task.max_p_f_path is None or task.strategy != "reliable":
                return plan_at(task.max_p_f), None
            bound = plan_with_path_bound(
                plan_at,
                self.m,
                self.estimator,
                uncertainty=self.robot.uncertainty,
                cicn=self.fmap.cicn,
                max_p_f_path=task.max_p_f_path,
                eps0=task.max_p_f,
                seed=task.seed,
            )
            with self._lock:
                self._path_bounds[id(bound.result)] = (bound.result, bound.to_dict())
            return bound.result, None
        except RmpError as exc:
            return None, str(exc)
        except Exception as exc:  # noqa: BLE001 - a worker thread must report, never die silently
            return None, describe_failure(exc)[0]

    def _run(self, tasks: list[Task], on_progress, on_result, on_done) -> None:
        edited = self.task
        done: list[tuple[Task, PlanResult]] = []
        result, error, task = None, None, tasks[0]
        for i, task in enumerate(tasks):
            if i and self._cancel.is_set():
                break
            with self._lock:
                self._gens, self._costs, self._progress = [], [], None
                self._running_task, self._batch = task, (i + 1, len(tasks))
            result, error = self._plan_one(task, on_progress)
            if result is not None:
                done.append((task, result))
            if on_result is not None:
                on_result(task, result, error)
        if len(tasks) > 1 and done:
            mine = [d for d in done if d[1].strategy == edited.strategy and d[1].planner == edited.planner]
            (task, result), error = (mine or done)[-1], None
        with self._lock:
            self.result, self._error = result, error
            self.result_task = task if result is not None else None
        if on_done is not None:
            on_done(result, error)

    def stop(self, timeout: float = 2.0) -> bool:
        """Cancel a running plan and wait for it; True if no plan is running afterwards."""
        self._cancel.set()
        t = self._thread
        if t is not None:
            t.join(timeout)
        return not self.running

    def wait(self, timeout: float | None = None) -> PlanResult | None:
        t = self._thread
        if t is not None:
            t.join(timeout)
        return self.result

    def snapshot(self) -> Snapshot:
        """The live state; the convergence history is compacted (every improvement, at most ~2000 points)."""
        from rmp.planning.ga import compact_history

        with self._lock:
            gens, costs = compact_history(np.array(self._gens, float), np.array(self._costs, float))
            t = self._running_task
            return Snapshot(
                self.running,
                gens,
                costs,
                self._progress,
                self.result,
                self._error,
                t.settings.max_generations,
                t.planner,
                self._batch,
            )

    # -- results ----------------------------------------------------------------------------
    def verify(self, n_samples: int = DEFAULT_SAMPLES) -> np.ndarray:
        """Monte Carlo P_F at every point of the result (n_s = n_samples)."""
        from rmp.reliability.monte_carlo import monte_carlo_of

        if self.result is None:
            raise RmpError("no plan to verify yet")
        mc = monte_carlo_of(
            self.m, self.result.waypoints, uncertainty=self.robot.uncertainty, n_samples=n_samples, cicn=self.fmap.cicn
        )
        self.p_f_mc_ci95 = ci95_or_one(mc.p_f_count, mc.n_samples, ~(mc.icn > mc.cicn))
        self.p_f_mc = mc.p_f
        return self.p_f_mc

    def verify_path(self, n_samples: int = DEFAULT_SAMPLES):
        """Whole-path check of the result with Monte Carlo P_F(path) (n_s = n_samples); kept as `path_report`."""
        from rmp.paths.check import check_path_of

        r = self.result
        if r is None:
            raise RmpError("no plan to verify yet")
        assert r.path is not None  # every planner checks the path it returns
        self.path_report = check_path_of(
            self.m,
            r.waypoints,
            self.estimator,
            uncertainty=self.robot.uncertainty,
            cicn=self.fmap.cicn,
            threshold=r.icn_threshold,
            threshold_name=r.path.threshold_name,
            max_p_f=r.max_p_f,
            n_samples=n_samples,
            obstacles=r.obstacles,
            link_radius=self.robot.link_radius,
        )
        return self.path_report

    def path_bound(self) -> dict:
        """The `rmp.planning.chance` keys of the result (max_p_f_path, p_f_path, p_f_path_ci95, ...); {} when planned
        without."""
        with self._lock:
            kept = self._path_bounds.get(id(self.result))
        return kept[1] if kept is not None and kept[0] is self.result else {}

    def rows(self) -> list[dict]:
        """Per point of the result: k, x, y, ICN, P_bar_F (eq. 6), and Monte Carlo P_F once verified."""
        r = self.result
        if r is None:
            return []
        out = []
        for k, (w, c, p) in enumerate(zip(r.waypoints, r.icn, r.p_f)):
            row = {"k": k, "x": float(w[0]), "y": float(w[1]), "alpha": float(w[2]), "icn": float(c), "p_f": float(p)}
            if self.p_f_mc is not None and self.p_f_mc_ci95 is not None:  # (set together by verify)
                row["p_f_mc"] = float(self.p_f_mc[k])
                row["p_f_mc_ci95"] = self.p_f_mc_ci95[k]
            out.append(row)
        return out

    def plan_dict(self) -> dict:
        """The plan as `rmp plan --json` writes it (with p_f_mc once verified)."""
        if self.result is None:
            raise RmpError("no plan to export yet")
        d = {
            "robot": self.robot.to_dict(),
            **self.result.to_dict(),
            **self.path_bound(),
            "units": {"length": "m", "angle": "rad"} if self.fmap.third.angle else {"length": "m"},
        }
        if self.p_f_mc is not None:
            d["p_f_mc"] = self.p_f_mc.tolist()
            d["p_f_mc_ci95"] = self.p_f_mc_ci95
        if self.path_report is not None:
            d["path"] = self.path_report.to_dict()
        return d

    def caption(self, map_alpha: float | None = None) -> list[str]:
        """What a picture of this session shows, in words (`rmp.session.caption.caption_lines`)."""
        return caption_lines(self, map_alpha)

    def stem(self) -> str:
        """File name stem of the current plan's downloads and exports."""
        r = self.result
        return f"plan_{r.strategy}_{r.planner}_seed{r.seed}" if r is not None else "scene"

    def plan_json(self) -> str:
        """The plan JSON (as `rmp plan --json` writes it) as text, for a download."""
        return json.dumps(self.plan_dict(), indent=2)

    def timing(self) -> PlanTiming | None:
        """The result's timed trajectory under the robot's [limits] (`rmp.session.timing`, made once per result), or
        None: no result, or no [limits] in the robot file."""
        r = self.result
        if r is None or self.robot.limits is None:
            return None
        if self._timing[0] is not r:
            self._timing = (r, plan_timing(self.robot, r.waypoints, self.estimator))
        return self._timing[1]

    def trajectory_csv(self, step: float = 0.001) -> str:
        """The trajectory CSV as text: with [limits] the timed one (as `rmp plan --timing --trajectory` writes it,
        rows every 1 ms), else the joint-space one along the path (as `rmp plan --trajectory`), with icn and p_f."""
        if self.result is None:
            raise RmpError("no plan to export yet")
        if (timed := self.timing()) is not None:
            return csv_text(timed.timed.columns)
        return csv_text(
            joint_trajectory(self.m, self.result.waypoints, step, estimator=self.estimator, cicn=self.fmap.cicn)
        )

    def task_json(self) -> str:
        """The task being edited as a task file (`rmp.io.taskfile`), each endpoint with its own alpha."""
        from rmp.io.taskfile import task_dict

        d = task_dict(self.task)
        d["start"] = [*map(float, self.task.start), float(self.task.alpha_start)]
        d["goal"] = [*map(float, self.task.goal), float(self.task.alpha_goal)]
        return json.dumps(d, indent=2)

    def load(self, loaded) -> PlanResult | None:
        """Make a `rmp.io.taskfile.LoadedTask` the task being edited; for a plan, also the result (its path
        metrics recomputed here). Refused while a plan runs; RmpError (one line) if the task does not fit
        this map."""
        from rmp.io.taskfile import InvalidTaskFile, plan_result

        if self.running:
            raise RmpError("a plan is running; press Stop before loading a task")
        a0, a1 = loaded.task.alpha_start, loaded.task.alpha_goal
        for name, a in (("start", a0), ("goal", a1)):
            try:
                self.fmap.check_alpha_range(a)
            except RmpError as exc:
                raise InvalidTaskFile(f"{name} {exc}") from None
        before = self.task
        try:
            self.update(**loaded.changes())
            rc = self.reliable_threshold() if abs(a1 - a0) > 1e-12 else self.reliable_cicn(a0)
            result = (
                plan_result(self.m, self.estimator, self.fmap, loaded, reliable_cicn=rc)
                if loaded.kind == "plan"
                else None
            )
        except RmpError as exc:
            self.task = before
            raise InvalidTaskFile(str(exc)) from None
        if result is not None:  # a task file leaves the current plan as it is (the app marks it stale)
            with self._lock:
                self._gens, self._costs, self._progress, self._error = [], [], None, None
                self.result, self.p_f_mc, self.path_report = result, None, None
                self.result_task = self.task
        return result

    def export_json(self) -> Path:
        p = unique_path(self.out_dir, self.stem(), ".json")
        p.write_text(self.plan_json())
        return p

    def export_trajectory(self, step: float = 0.001) -> Path:
        text = self.trajectory_csv(step)
        p = unique_path(self.out_dir, self.stem() + "_trajectory", ".csv")
        p.write_text(text, newline="")
        return p

    def export_png(self, image: np.ndarray, stem: str | None = None) -> Path:
        p = unique_path(self.out_dir, stem or f"screenshot_{time.strftime('%Y%m%d-%H%M%S')}", ".png")
        p.write_bytes(png_bytes(image))
        return p

    def animation_poses(self, step: float = 0.004) -> np.ndarray:
        """Poses (K, 3) along the result's path, for animating the mechanism: on every segment, linear in
        (x, y, alpha) every `step` [m] of arc length in the metric of eq. (11) (`rmp.paths.check.segment_lengths`; at
        constant alpha that is the length in the plane), waypoints included, so a turning plan turns the
        platform smoothly, also where it turns on the spot."""
        if self.result is None:
            return np.zeros((0, 3))
        return poses_along(self.result.waypoints, step)

    def pose_along(self, fraction: float) -> np.ndarray:
        """The pose (3,) at `fraction` in [0, 1] of the result's path (arc length in the metric of eq. (11)),
        linear in (x, y, alpha) on its segment; for scrubbing along a plan."""
        if self.result is None:
            raise RmpError("no plan to scrub along yet")
        return pose_at_fraction(self.result.waypoints, fraction)
