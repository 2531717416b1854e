"""The Task tab: planner, strategy, endpoints and their alphas, seed, check, EPS, thresholds, load and
download of task files, the GA's settings."""

from __future__ import annotations

import math

import numpy as np

from rmp.app.panels.typed import Range
from rmp.app.spatial import is_spatial
from rmp.planning.ga import MAX_GENERATIONS, POPULATION_RANGE, WAYPOINTS_RANGE

ALPHA_STEP = 0.5  # [deg] the alpha sliders' step
MM = 1000.0  # the panel shows lengths in mm; the task keeps metres
BROWSER_INT_MAX = 2**53 - 1  # the largest integer a browser's number field holds exactly (a double)
RANGES = {  # the Task tab's typed numbers in the panel's units: the library's bounds (the seed: what a browser holds)
    "eps": Range("EPS", 0.0, 100.0, "%", lo_open=True),
    "eps_path": Range("max P_F(path)", 0.0, 100.0, "%", hi_open=True),
    "seed": Range("seed", 0, BROWSER_INT_MAX, integer=True),
    "population": Range("population p_ga", *POPULATION_RANGE, integer=True),
    "n_wp": Range("waypoints n_wp", *WAYPOINTS_RANGE, integer=True),
    "g_max": Range("max generations g_max", 1, MAX_GENERATIONS, integer=True),
    "p_mut": Range("mutation probability", 0.0, 1.0),
    "var_xy": Range("mutation variance", 0.0, math.inf, "mm²", lo_open=True),
    "stall": Range("stall fraction", 0.0, 1.0, lo_open=True),
}
TYPED_DIGITS = 6  # decimals kept of a typed coordinate [mm] (1 nm): what is typed is what is planned


def to_mm(xy) -> tuple[float, ...]:
    """Metres -> millimetres for display, without float noise (12 significant digits)."""
    return tuple(float(f"{MM * float(v):.12g}") + 0.0 for v in xy)


def kept_or(shown: float, current: float, scale: float) -> float:
    """A widget's value in the task's unit: `current` itself while the widget shows it (scale * current), else
    shown / scale. Keeps the task's values bit-identical through a panel in other units."""
    return float(current) if abs(shown - scale * current) <= 1e-9 * max(1.0, abs(shown)) else float(shown) / scale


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
        # a spatial robot's endpoints are typed as x, y, z (its third coordinate a length): no orientation sliders
        self.spatial = is_spatial(session.m)
        self.planner = gui.add_dropdown(
            "Planner",
            ("graph", "ga"),
            initial_value=t.planner,
            hint="graph: the shortest reliable motion (optimal up to a 2.5 mm lattice); "
            "ga: the paper's genetic planner",
        )
        self.strategy = gui.add_dropdown("Strategy", ("reliable", "unreliable"), initial_value=t.strategy)
        self.fmap_alphas = tuple(float(a) for a in fmap.alphas)
        degs = sorted({round(float(np.degrees(a)), 6) for a in fmap.alphas})
        lo, hi = degs[0], max(degs[-1], degs[0] + ALPHA_STEP)  # a one-alpha map: a slider that cannot move off it
        marks = tuple((d, f"{d:g}") for d in degs)
        self.alpha_start = gui.add_slider(
            "Start alpha [deg]",
            lo,
            hi,
            ALPHA_STEP,
            self._deg(t.alpha_start),
            marks=marks,
            disabled=len(degs) == 1,
            hint="platform orientation at the start: any value in the map's range",
            visible=not self.spatial,
        )
        self.alpha_goal = gui.add_slider(
            "Goal alpha [deg]",
            lo,
            hi,
            ALPHA_STEP,
            self._deg(t.alpha_goal),
            marks=marks,
            disabled=len(degs) == 1,
            hint="platform orientation at the goal: the path turns the platform linearly in between",
            visible=not self.spatial,
        )
        if self.spatial:
            self.start_in = gui.add_vector3(
                "Start x, y, z [mm]",
                to_mm((*t.start, t.alpha_start)),
                step=0.1,
                hint="the start's position [mm]; kept as typed (to 0.1 um)",
            )
            self.goal_in = gui.add_vector3(
                "Goal x, y, z [mm]",
                to_mm((*t.goal, t.alpha_goal)),
                step=0.1,
                hint="the goal's position [mm]; kept as typed (to 0.1 um)",
            )
        else:
            self.start_in = gui.add_vector2(
                "Start x, y [mm]", to_mm(t.start), step=0.1, hint="the start's position [mm]; kept as typed (to 0.1 um)"
            )
            self.goal_in = gui.add_vector2(
                "Goal x, y [mm]", to_mm(t.goal), step=0.1, hint="the goal's position [mm]; kept as typed (to 0.1 um)"
            )
        for w in (self.start_in, self.goal_in):
            w.precision = TYPED_DIGITS  # the step's own precision (1 decimal) would round what is typed
        self.typed_msg = gui.add_markdown("")
        self.seed = gui.add_number("Seed", t.seed, step=1)
        self.check = gui.add_dropdown(
            "Check along",
            ("path", "waypoints"),
            initial_value=s.check,
            hint="path: the whole motion (default); waypoints: the paper's method (GA)",
        )
        self.eps = gui.add_number(
            "EPS: max P̄_F along the path [%]",
            100.0 * t.max_p_f,
            step=0.01,
            hint="chance constraint EPS of the reliable strategy [%] (default 0.1)",
        )
        self.eps.precision = 7
        self.eps_path = gui.add_number(
            "Max P_F(path), whole motion [%] (0: off)",
            100.0 * (t.max_p_f_path or 0.0),
            step=0.01,
            hint="reliable strategy: hold P_F(path), the fraction of robots failing "
            "anywhere on the motion, by its upper 95 % bound [%]; tightens the EPS above",
        )
        self.eps_path.precision = 7
        self.number_msg = gui.add_markdown("")  # a refused typed number (`number_problems`), until it is fixed
        self.thresholds = gui.add_markdown("")
        self.load_btn = gui.add_upload_button(
            "Load task or plan (JSON)",
            mime_type="application/json,.json",
            hint="a task file, or a plan JSON from the app or `rmp plan --json`",
        )
        self.save_btn = gui.add_button("Download task (JSON)")
        self.load_msg = gui.add_markdown("")
        with gui.add_folder("GA settings (paper defaults)", expand_by_default=False):
            self.population = gui.add_number("Population p_ga", s.population, step=1)
            self.n_wp = gui.add_number("Waypoints n_wp", s.waypoints, step=1)
            self.g_max = gui.add_number("Max generations g_max", s.max_generations, step=1000)
            self.p_mut = gui.add_number("Mutation probability", s.p_mutation, step=0.01)
            self.var_xy = gui.add_number("Mutation variance x, y [mm²]", MM * MM * s.var_x, step=100.0)
            self.stall = gui.add_number("Stall fraction of g_max", s.stall_fraction, step=0.05)
        for w in (self.seed, self.population, self.n_wp, self.g_max):
            w.precision = 0
        for w in (self.p_mut, self.var_xy, self.stall):
            w.precision = 6  # the step's own precision would round what is typed

    @staticmethod
    def _deg(alpha: float) -> float:
        return round(float(np.degrees(alpha)), 6) + 0.0

    @property
    def inputs(self) -> tuple:
        """The widgets whose change is a task change (start, goal and their alphas have their own callbacks)."""
        return (
            self.planner,
            self.strategy,
            self.seed,
            self.check,
            self.eps,
            self.eps_path,
            self.population,
            self.n_wp,
            self.g_max,
            self.p_mut,
            self.var_xy,
            self.stall,
        )

    @property
    def typed_numbers(self) -> tuple:
        """The number fields (typed key by key in a browser)."""
        return tuple(getattr(self, attr) for attr in RANGES)

    def number_problems(self) -> dict[str, str]:
        """Why typed numbers of the panel cannot be applied, per field (`rmp.app.panels.typed`: one line each, in
        the panel's units). The fields have no min or max: the browser would clamp a typed value."""
        out = {}
        for attr, r in RANGES.items():
            why = r.problem(getattr(self, attr).value)
            if why:
                out[attr] = why
        return out

    def number_problem(self) -> str | None:
        """The first of `number_problems`, or None."""
        return next(iter(self.number_problems().values()), None)

    def values(self, task) -> dict:
        """The task fields as `PlannerSession.update` takes them (`task`: the current one, for exact alphas); a
        field whose typed number is refused (`number_problems`) keeps the task's value."""
        bad, st = self.number_problems(), task.settings

        def typed(attr: str, now, read):
            return now if attr in bad else read(getattr(self, attr).value)

        if self.spatial:  # z comes with the typed or dragged endpoint, not from a slider
            third = dict(alpha_start=task.alpha_start, alpha_goal=task.alpha_goal)
        else:
            third = dict(
                alpha_start=alpha_from_slider(float(self.alpha_start.value), task.alpha_start, self.fmap_alphas),
                alpha_goal=alpha_from_slider(float(self.alpha_goal.value), task.alpha_goal, self.fmap_alphas),
            )
        return dict(
            planner=self.planner.value,
            strategy=self.strategy.value,
            **third,
            seed=typed("seed", task.seed, int),
            max_p_f=typed("eps", task.max_p_f, lambda v: kept_or(float(v), task.max_p_f, 100.0)),
            max_p_f_path=typed(
                "eps_path", task.max_p_f_path, lambda v: kept_or(float(v), task.max_p_f_path or 0.0, 100.0) or None
            ),
            settings=dict(
                population=typed("population", st.population, int),
                waypoints=typed("n_wp", st.waypoints, int),
                max_generations=typed("g_max", st.max_generations, int),
                p_mutation=typed("p_mut", st.p_mutation, float),
                var_x=typed("var_xy", st.var_x, lambda v: kept_or(float(v), st.var_x, MM * MM)),
                var_y=typed("var_xy", st.var_y, lambda v: kept_or(float(v), st.var_y, MM * MM)),
                stall_fraction=typed("stall", st.stall_fraction, float),
                check=self.check.value,
            ),
        )

    def show(self, task) -> None:
        """Set every widget from `task` (the caller suppresses the change callbacks meanwhile)."""
        s = task.settings
        self.planner.value, self.strategy.value = task.planner, task.strategy
        self.alpha_start.value, self.alpha_goal.value = self._deg(task.alpha_start), self._deg(task.alpha_goal)
        self.start_in.value, self.goal_in.value = self.shown(task, "start"), self.shown(task, "goal")
        self.seed.value, self.check.value, self.eps.value = task.seed, s.check, 100.0 * task.max_p_f
        self.eps_path.value = 100.0 * (task.max_p_f_path or 0.0)
        self.population.value, self.n_wp.value, self.g_max.value = s.population, s.waypoints, s.max_generations
        self.p_mut.value, self.var_xy.value, self.stall.value = s.p_mutation, MM * MM * s.var_x, s.stall_fraction

    def shown(self, task, name: str) -> tuple[float, ...]:
        """What the typed field of endpoint `name` shows for `task` [mm]: x, y (and z for a spatial robot)."""
        xy = task.start if name == "start" else task.goal
        return to_mm((*xy, task.endpoint_alpha(name)) if self.spatial else xy)

    def typed_m(self, name: str) -> tuple[float, ...]:
        """The typed start or goal [m] (the field shows mm): (x, y), or (x, y, z) for a spatial robot."""
        w = self.start_in if name == "start" else self.goal_in
        return tuple(float(v) / MM for v in w.value)
