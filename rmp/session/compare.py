"""Plans side by side: the bookkeeping behind the app's Plans table and its Compare strategies button.

A kept plan is a finished `PlanResult`, the task it was planned for, a colour and a label (strategy,
planner, seed). Tasks (start, goal, alpha) are numbered T1, T2, ... in the order their first plan was
kept, so a kept plan stays attached to its task when the task being edited changes. P_F(path), the
Monte Carlo probability that the motion fails anywhere (`rmp.paths.check.check_path`, n_s = 40,000), is
measured once per kept plan, off the GUI thread (`measure_pending`).

No GUI code: the app draws `KeptPlans.plans` and shows `table_html`; tests drive this module directly.
Thread safety: every method takes the instance's lock; `measure` runs the Monte Carlo outside it.
"""

from __future__ import annotations

import csv
import io
import threading
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from rmp.arch.poses import PLANAR, PoseCoordinate
from rmp.errors import RmpError
from rmp.io.columns import column
from rmp.reliability.constants import DEFAULT_SAMPLES
from rmp.reliability.intervals import ci95, fmt_p
from rmp.session.task import Task

if TYPE_CHECKING:
    from rmp.paths.check import PathReport
    from rmp.planning.result import PlanResult

N_SAMPLES = DEFAULT_SAMPLES  # n_s of P_F(path) for a kept plan (about 0.2-1 s each)
# (strategy, planner) of Compare strategies, in drawing order: the paper's comparison for each planner
VARIANTS = (("reliable", "graph"), ("unreliable", "graph"), ("reliable", "ga"), ("unreliable", "ga"))
# colours chosen away from viridis (purple-blue-green-yellow), from the current plan (white, magenta) and from the
# mechanism (dark blue links, grey, orange platform); every kept path also gets a black underlay, so it reads
# over any map colour
PALETTE = (
    ("red", (228, 26, 28)),
    ("sky blue", (86, 180, 233)),
    ("pink", (247, 129, 191)),
    ("brown", (166, 86, 40)),
    ("cyan", (0, 225, 225)),
    ("light grey", (200, 200, 200)),
)


@dataclass
class KeptPlan:
    """One kept plan. `p_f_path` (with its standard error) is None until measured."""

    number: int
    result: PlanResult
    task_no: int
    task_key: Task  # the task's endpoints (`Task.endpoints`)
    colour_name: str
    colour: tuple[int, int, int]
    visible: bool = True
    p_f_path: float | None = None
    p_f_path_se: float | None = None
    n_samples: int | None = None
    measure_error: str | None = None

    @property
    def label(self) -> str:
        r = self.result
        return f"#{self.number} {r.strategy} · {r.planner} · seed {r.seed}{self.stopped}"

    @property
    def stopped(self) -> str:
        """ " · stopped at N gen." for a GA run that Stop ended, else ""."""
        r = self.result
        return f" · stopped at {r.generations:,} gen." if r.stopped_by == "cancelled" else ""

    @property
    def scene_label(self) -> str:
        """The label drawn next to the path: the plan and its task."""
        return f"{self.label} (T{self.task_no})"

    def row(self) -> dict:
        """The Plans table row: numbers along the whole path (P_bar_F by the planning estimator)."""
        r = self.result
        rep = self.report
        return {
            "number": self.number,
            "colour": self.colour_name,
            "strategy": r.strategy,
            "planner": r.planner,
            "seed": int(r.seed),
            "task": f"T{self.task_no}",
            "length_mm": 1000.0 * float(rep.samples.length),
            "min_icn": float(rep.min_icn),
            "max_p_f": float(rep.max_p_f),
            "p_f_path": self.p_f_path,
            "p_f_path_se": self.p_f_path_se,
            "p_f_path_ci95": self.p_f_path_ci95,
            "time_s": float(r.elapsed_s),
            "feasible": bool(r.feasible),
            "visible": self.visible,
        }

    @property
    def report(self) -> PathReport:
        """The planner's check of the whole path (every planner makes one of the plan it returns)."""
        assert self.result.path is not None
        return self.result.path

    @property
    def p_f_path_ci95(self) -> list[float] | None:
        """Exact 95 % interval of P_F(path) (None until measured)."""
        if self.p_f_path is None or not self.n_samples:
            return None
        return ci95(self.p_f_path, self.n_samples)

    @property
    def p_f_path_text(self) -> str | None:
        """P_F(path) in % with its interval, a zero count as its bound ("< 0.0092 % (95 %)")."""
        iv = self.p_f_path_ci95
        if iv is None or self.p_f_path is None:  # (an interval only where p_f_path is known)
            return None if self.p_f_path is None else f"{100 * self.p_f_path:.3g} %"
        return fmt_p(self.p_f_path, iv, percent=True, digits=3)

    def label_point(self) -> np.ndarray:
        """(x, y) [m] where the label sits: along the path at a fraction that differs between plans, so the
        labels of plans that run close together do not overlap."""
        pts = self.report.samples.poses[:, :2]
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        frac = 0.25 + 0.15 * ((self.number - 1) % 4)
        target = frac * s[-1]
        return np.array([np.interp(target, s, pts[:, 0]), np.interp(target, s, pts[:, 1])])


@dataclass
class KeptPlans:
    """The kept plans, in the order kept, and the tasks they belong to."""

    plans: list[KeptPlan] = field(default_factory=list)
    tasks: list[Task] = field(default_factory=list)  # endpoints of each task, in the order first kept
    _next: int = 1
    third: PoseCoordinate = PLANAR[2]  # the pose's third coordinate (alpha; a spatial robot's z): tables and CSV
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def keep(self, result, task) -> KeptPlan:
        """Keep `result`, planned for `task` (a `rmp.session.planner_session.Task`); the same result twice is kept
        once."""
        if result is None or getattr(result, "path", None) is None:
            raise RmpError("no finished plan to keep")
        with self._lock:
            for p in self.plans:
                if p.result is result:
                    return p
            key = task.endpoints()
            if key not in self.tasks:
                self.tasks.append(key)
            used = {p.colour_name for p in self.plans}
            free = [c for c in PALETTE if c[0] not in used]  # a removed plan's colour is free again
            name, rgb = free[0] if free else PALETTE[(self._next - 1) % len(PALETTE)]
            plan = KeptPlan(self._next, result, self.tasks.index(key) + 1, key, name, rgb)
            self._next += 1
            self.plans.append(plan)
            return plan

    def get(self, number: int) -> KeptPlan:
        with self._lock:
            for p in self.plans:
                if p.number == number:
                    return p
        raise RmpError(f"no kept plan #{number}")

    def remove(self, number: int) -> KeptPlan:
        plan = self.get(number)
        with self._lock:
            self.plans.remove(plan)
        return plan

    def set_visible(self, number: int, visible: bool) -> KeptPlan:
        plan = self.get(number)
        plan.visible = bool(visible)
        return plan

    def contains(self, result) -> bool:
        with self._lock:
            return any(p.result is result for p in self.plans)

    def task_no(self, task) -> int | None:
        """The number of `task` (a Task) among the kept plans' tasks, or None if no kept plan has it."""
        key = task.endpoints()
        with self._lock:
            return self.tasks.index(key) + 1 if key in self.tasks else None

    # -- P_F(path) ------------------------------------------------------------------------------
    def pending(self) -> list[KeptPlan]:
        with self._lock:
            return [p for p in self.plans if p.p_f_path is None and p.measure_error is None]

    @staticmethod
    def measure(plan: KeptPlan, m, estimator, cicn: float, n_samples: int = N_SAMPLES, *, uncertainty) -> KeptPlan:
        """Monte Carlo P_F(path) of one kept plan (n_s = n_samples, the robot's `uncertainty`), written into it."""
        from rmp.paths.check import check_path_of

        r = plan.result
        try:
            rep = check_path_of(
                m,
                r.waypoints,
                estimator,
                uncertainty=uncertainty,
                cicn=cicn,
                threshold=r.threshold,
                threshold_name=plan.report.threshold_name,
                max_p_f=r.max_p_f,
                n_samples=n_samples,
            )
        except RmpError as exc:
            plan.measure_error = str(exc)
            return plan
        assert rep.mc is not None  # n_samples given: the Monte Carlo ran
        plan.p_f_path, plan.p_f_path_se, plan.n_samples = float(rep.mc.p_f_path), float(rep.mc.se), n_samples
        return plan

    def measure_pending(
        self, m, estimator, cicn: float, n_samples: int = N_SAMPLES, on_each=None, *, uncertainty
    ) -> int:
        """Measure every kept plan without P_F(path) yet, one at a time; `on_each(plan)` after each."""
        done = 0
        while True:
            todo = self.pending()
            if not todo:
                return done
            self.measure(todo[0], m, estimator, cicn, n_samples, uncertainty=uncertainty)
            done += 1
            if on_each is not None:
                on_each(todo[0])

    def adopt_measurement(self, result, path_report) -> None:
        """Reuse a Monte Carlo already run on `result` (the session's verify_path) for its kept plan."""
        if path_report is None or path_report.mc is None:
            return
        with self._lock:
            for p in self.plans:
                if p.result is result and p.p_f_path is None:
                    p.p_f_path, p.p_f_path_se = float(path_report.mc.p_f_path), float(path_report.mc.se)
                    p.n_samples = int(path_report.mc.n_samples)

    # -- tables ---------------------------------------------------------------------------------
    def rows(self) -> list[dict]:
        with self._lock:
            return [p.row() for p in self.plans]

    def table_html(self, current_task=None) -> str:
        """The Plans table (HTML for viser's add_html): one row per kept plan with its colour as a swatch,
        hidden plans faded, then the tasks the plans belong to (the current one marked)."""
        from rmp.report.tables import html_table, note

        with self._lock:
            plans, tasks = list(self.plans), list(self.tasks)
        if not plans:
            return note(
                "No kept plans yet. <b>Keep plan</b> keeps the current plan; <b>Compare strategies</b> "
                "plans this task with each strategy and planner and keeps every result.",
                html=True,
            )
        cur = current_task.endpoints() if current_task is not None else None
        body = []
        for p in plans:
            r, text = p.row(), p.p_f_path_text  # text: None exactly until measured
            swatch = (
                f"<span title='{p.colour_name}' style='display:inline-block;width:0.9em;height:0.9em;"
                f"background:rgb{p.colour};border:1px solid #000;vertical-align:-0.1em'></span>&nbsp;{p.number}"
            )
            pf = (
                "…"
                if text is None and p.measure_error is None
                else "n/a"
                if text is None
                else text.replace(" %", "").replace(" [", "<br>[")
            )  # the interval under it: narrower
            body.append(
                [
                    swatch,
                    f"{r['strategy']}<br>{r['planner']} · seed {r['seed']}{p.stopped}",
                    f"T{p.task_no}" + ("*" if cur == p.task_key else ""),
                    f"{r['length_mm']:.1f}",
                    f"{r['min_icn']:.4f}",
                    f"{100 * r['max_p_f']:.3g}",
                    pf,
                    f"{r['time_s']:.2f}",
                ]
            )
        table = html_table(
            ["", "plan", "task", "length<br>[mm]", "min<br>ICN", "max P̄_F<br>[%]", "P_F(path)<br>[%]", "time<br>[s]"],
            body,
            "lllrrrrr",
            css_class="rmp-plans",
            faded=[not p.visible for p in plans],
        )
        used = sorted({p.task_no for p in plans})
        notes = [
            f"T{t}: {tasks[t - 1].describe(self.third)}" + (" (* the current task)" if tasks[t - 1] == cur else "")
            for t in used
        ]
        return (
            table
            + "\n"
            + note(
                "<br>".join(notes) + "<br>Along the whole path: min ICN and max P̄_F (first-"
                "order estimate, eq. 6); P_F(path): Monte Carlo, n_s = 40,000, with its exact 95 % "
                "interval (no failure among them: its bound, < 0.0092 %). Faded rows are hidden in "
                "the scene.",
                html=True,
            )
        )

    def table_csv(self) -> str:
        """The Plans table as CSV (one row per kept plan, its task spelled out); a column with a unit says it
        (`rmp.io.columns`): SI as every file rmp writes (start and goal in m, alphas in rad, length in m, time in s)."""
        with self._lock:
            plans = list(self.plans)
        buf = io.StringIO()
        w = csv.writer(buf)
        w.writerow(
            [
                "number",
                "colour",
                "strategy",
                "planner",
                "seed",
                "task",
                *(column(f"{end}_{c}", "m") for end in ("start", "goal") for c in "xy"),
                column(self.third.name, self.third.unit),
                column(f"goal_{self.third.name}", self.third.unit),
                column("length", "m"),
                "min_icn",
                "max_p_bar_f",
                "p_f_path",
                "p_f_path_se",
                "n_samples",
                column("time", "s"),
                "feasible",
                "p_f_path_ci95_lo",
                "p_f_path_ci95_hi",
            ]
        )
        for p in plans:
            r, k = p.row(), p.task_key
            w.writerow(
                [
                    p.number,
                    p.colour_name,
                    r["strategy"],
                    r["planner"],
                    r["seed"],
                    r["task"],
                    k.start[0],
                    k.start[1],
                    k.goal[0],
                    k.goal[1],
                    f"{k.alpha_start:.9g}",
                    f"{k.alpha_goal:.9g}",
                    f"{r['length_mm'] / 1000.0:.7f}",
                    f"{r['min_icn']:.6g}",
                    f"{r['max_p_f']:.6g}",
                    "" if r["p_f_path"] is None else f"{r['p_f_path']:.6g}",
                    "" if r["p_f_path_se"] is None else f"{r['p_f_path_se']:.3g}",
                    p.n_samples or "",
                    f"{r['time_s']:.4f}",
                    int(r["feasible"]),
                    *(("", "") if r["p_f_path_ci95"] is None else (f"{v:.6g}" for v in r["p_f_path_ci95"])),
                ]
            )
        return buf.getvalue()

    def bundle(self) -> dict:
        """Every kept plan as its plan JSON (`rmp plan --json`) with label, colour, task and P_F(path)."""
        with self._lock:
            plans, tasks = list(self.plans), list(self.tasks)
        return {
            "tasks": [
                {"task": f"T{i + 1}", "start": [*k.start, k.alpha], "goal": [*k.goal, k.alpha_goal]}
                for i, k in enumerate(tasks)
            ],
            "plans": [
                {
                    **p.result.to_dict(),
                    "label": p.label,
                    "colour": p.colour_name,
                    "task": f"T{p.task_no}",
                    "p_f_path": p.p_f_path,
                    "p_f_path_se": p.p_f_path_se,
                    "p_f_path_n_samples": p.n_samples,
                    "p_f_path_ci95": p.p_f_path_ci95,
                }
                for p in plans
            ],
        }

    def caption_lines(self) -> list[str]:
        """One caption line per shown kept plan, for exported pictures."""
        with self._lock:
            plans = [p for p in self.plans if p.visible]
        lines = []
        for p in plans:
            r = p.row()
            pf = "" if r["p_f_path"] is None else f", P_F(path) {p.p_f_path_text}"
            lines.append(
                f"{p.colour_name}: {p.label}, T{p.task_no}: {r['length_mm']:.1f} mm, min ICN "
                f"{r['min_icn']:.4f}, max P_F {100 * r['max_p_f']:.3g} %{pf}"
            )
        if plans:
            tasks = sorted({p.task_no for p in plans})
            lines += [f"T{t}: {self.tasks[t - 1].describe(self.third)}" for t in tasks]
        return lines


def compare_tasks(task) -> list:
    """The tasks Compare strategies plans: `task` (a `rmp.session.planner_session.Task`) with each (strategy, planner)
    of VARIANTS; every other setting (seed, EPS, GA settings) as in `task`."""
    from dataclasses import replace

    return [replace(task, strategy=s, planner=p) for s, p in VARIANTS]
