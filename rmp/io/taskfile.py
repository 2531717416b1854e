"""Task files: a small JSON that saves a planning task, and reading a plan JSON back as a task and its path.

A task file (what the app's "Download task" writes)::

    {"format": "rmp-task", "version": 1,
     "start": [x, y, alpha], "goal": [x, y, alpha],       # [m, m, rad]; different alphas: a turning motion
     "strategy": "reliable" | "unreliable", "planner": "graph" | "ga", "seed": 0,
     "max_p_f": 0.001,                                   # EPS of the chance constraint (reliable strategy)
     "check": "path" | "waypoints",                      # GA only; the graph planner always checks the path
     "ga": {...GASettings fields...},                    # optional; missing fields keep their defaults
     "obstacles": {"circle": [...], "polygon": [...]}}   # optional; the obstacle file's keys
                                                         # (`rmp.collision.obstacles`)

Only "start" and "goal" are required. A plan JSON (`rmp plan --json`, the app's "Download plan") is read
as the task it was planned for ("eps" is its EPS, "settings" its planner's settings) plus its
"waypoints"; `plan_result` turns those back into a `PlanResult` with every path metric recomputed by the
estimator at hand (the file's numbers are not trusted). Every problem is an `InvalidTaskFile` with a
one-line message that names the bad field.

Choice: an unreliable plan's "eps" is 1 (no chance constraint); loading it keeps EPS out of the task, so a
later switch to the reliable strategy does not silently plan with EPS = 1.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, fields
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from rmp.collision.obstacles import obstacles_from_dict
from rmp.errors import InvalidParameter, RmpError
from rmp.io.jsonvalues import is_number, load_json, pose_rows
from rmp.io.jsonvalues import number as json_number
from rmp.io.numbers import SEED_MAX
from rmp.planning.run import PLANNERS
from rmp.planning.task import STRATEGIES
from rmp.reliability.constants import DEFAULT_LINK_RADIUS
from rmp.session.task import Task

if TYPE_CHECKING:
    from rmp.maps.thresholds import Threshold
    from rmp.planning.result import StoppedBy

FORMAT = "rmp-task"
VERSION = 1
MAX_BYTES = 5_000_000  # a plan JSON with a long GA history is ~100 kB; anything this big is not ours


class InvalidTaskFile(RmpError):
    """An uploaded task or plan file cannot be read as a task (one line, names the bad field)."""


@dataclass(frozen=True)
class LoadedTask:
    """What a task file or a plan JSON gives: its task (the one record, `rmp.session.task.Task`; a field the file leaves
    out is at its default), the fields of it that the file sets (`given`; `changes` passes only those on), and
    for a plan JSON its waypoints (n, 3) and the whole object. Settings the file gives are complete settings: a
    key it leaves out takes its default, not the session's."""

    kind: str  # "task" or "plan"
    task: Task
    given: frozenset[str]
    waypoints: np.ndarray | None = None
    plan: dict | None = None

    @property
    def turns(self) -> bool:
        return self.task.turns

    def changes(self) -> dict:
        """Keyword arguments for `PlannerSession.update`: the fields the file sets."""
        t = self.task
        alphas = dict(alpha_start=t.alpha_start, alpha_goal=t.alpha_goal) if t.turns else dict(alpha=t.alpha_start)
        out: dict = dict(start=t.start, goal=t.goal, **alphas)
        out.update({f: getattr(t, f) for f in sorted(self.given - {"start", "goal", "alpha_start", "alpha_goal"})})
        return out

    def describe(self) -> str:
        """One line for the panel: what was loaded."""
        t = self.task
        what = f"a {t.strategy} {t.planner} task"
        if self.kind == "plan":
            assert self.waypoints is not None  # a plan file has its waypoints
            what = f"a {t.strategy} {t.planner} plan ({len(self.waypoints)} waypoints)"
        turn = (
            f"α {math.degrees(t.alpha_start):.1f}° → {math.degrees(t.alpha_goal):.1f}°"
            if t.turns
            else f"α {math.degrees(t.alpha_start):.1f}°"
        )
        return (
            f"{what}: start ({1000 * t.start[0]:.1f}, {1000 * t.start[1]:.1f}) mm, goal ({1000 * t.goal[0]:.1f}, "
            f"{1000 * t.goal[1]:.1f}) mm, {turn}, seed {t.seed}"
        )


def task_dict(task) -> dict:
    """The task file object of a `rmp.session.planner_session.Task`."""
    a0 = float(getattr(task, "alpha_start", task.alpha))
    a1 = float(getattr(task, "alpha_goal", task.alpha))
    d = {
        "format": FORMAT,
        "version": VERSION,
        "start": [*map(float, task.start), a0],
        "goal": [*map(float, task.goal), a1],
        "strategy": task.strategy,
        "planner": task.planner,
        "seed": int(task.seed),
        "max_p_f": float(task.max_p_f),
        "check": task.settings.check,
    }
    d["ga"] = {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(task.settings).items() if k != "check"}
    d["graph"] = {k: v for k, v in asdict(task.graph_settings).items() if k != "check"}
    if getattr(task, "obstacles", None):
        d["obstacles"] = task.obstacles.to_dict()
    if getattr(task, "max_p_f_path", None) is not None:
        d["max_p_f_path"] = float(task.max_p_f_path)
    return d


def task_json(task) -> str:
    return json.dumps(task_dict(task), indent=2)


def _pose(obj: dict, key: str) -> np.ndarray:
    v = obj.get(key)
    if v is None:
        raise InvalidTaskFile(f'no "{key}": a task needs "start" and "goal" as [x, y, alpha]')
    if (
        not isinstance(v, list)
        or len(v) != 3
        or not all(is_number(x) and (isinstance(x, int) or math.isfinite(x)) for x in v)
    ):
        raise InvalidTaskFile(
            f'"{key}" must be [x, y, alpha] (three finite numbers, metres and radians), got {json.dumps(v)[:60]}'
        )
    return np.array([json_number(x, f'"{key}"', InvalidTaskFile) for x in v])


def _choice(obj: dict, key: str, options: tuple[str, ...], default: str) -> str:
    v = obj.get(key, default)
    if v not in options:
        raise InvalidTaskFile(f'"{key}" must be one of {", ".join(options)}, got {json.dumps(v)[:40]}')
    return v


def _settings(obj: dict, key: str, cls, drop: tuple[str, ...] = ("check",)) -> dict | None:
    """Known fields of a settings dataclass from obj[key], validated by constructing it."""
    v = obj.get(key)
    if v is None:
        return None
    if not isinstance(v, dict):
        raise InvalidTaskFile(f'"{key}" must be an object of settings, got {type(v).__name__}')
    known = {f.name: f.default for f in fields(cls) if f.name not in drop}
    out = {k: (tuple(x) if isinstance(x, list) else x) for k, x in v.items() if k in known}
    for k, x in out.items():  # a bool is an int in Python: only a bool setting takes true / false
        d = known[k]
        if isinstance(x, bool) != isinstance(d, bool) or (is_number(d) and x is not None and not is_number(x)):
            raise InvalidTaskFile(
                f'"{key}": {k} must be {"true or false" if isinstance(d, bool) else "a number"}, '
                f"got {json.dumps(x)[:30]}"
            )
        if is_number(x):
            json_number(x, f'"{key}": {k}', InvalidTaskFile)  # finite, and not an integer too large for a float
    try:
        cls(**out)
    except (RmpError, TypeError, ValueError, OverflowError) as exc:
        raise InvalidTaskFile(f'"{key}": {exc}') from None
    return out


def read_task_file(content: bytes | str, name: str = "the file") -> LoadedTask:
    """A task from a task file or a plan JSON (see the module docstring); InvalidTaskFile (one line naming the file)
    if it is neither."""
    try:
        return _read_task_file(content, name)
    except InvalidTaskFile as exc:
        raise exc if str(exc).startswith(name) else InvalidTaskFile(f"{name}: {exc}") from None


def _read_task_file(content: bytes | str, name: str) -> LoadedTask:
    from rmp.planning.ga import GASettings
    from rmp.planning.graph import GraphSettings

    if len(content) > MAX_BYTES:
        raise InvalidTaskFile(f"{name} is {len(content):,} bytes; a task or plan file is at most {MAX_BYTES:,}")
    if not content:
        raise InvalidTaskFile(f"{name} is empty")
    obj = load_json(content, name, InvalidTaskFile)
    if not isinstance(obj, dict):
        raise InvalidTaskFile(f"{name} holds a JSON {type(obj).__name__}, not a task or plan object")
    if isinstance(obj.get("plans"), list) and "start" not in obj:
        raise InvalidTaskFile(
            f"{name} holds {len(obj['plans'])} kept plans (Download kept plans); load one plan or task JSON"
        )
    if "format" in obj and obj["format"] != FORMAT:
        raise InvalidTaskFile(f"{name} is a {json.dumps(obj['format'])[:30]} file, not an {FORMAT} file")
    is_plan = "waypoints" in obj
    start, goal = _pose(obj, "start"), _pose(obj, "goal")
    strategy = _choice(obj, "strategy", STRATEGIES, "reliable")
    planner = _choice(obj, "planner", PLANNERS, "ga" if is_plan else "graph")  # old plan files are the GA's
    seed = obj.get("seed", 0)
    if (
        not (isinstance(seed, int) or isinstance(seed, float) and seed.is_integer() and abs(seed) <= 2**53)
        or isinstance(seed, bool)
        or not 0 <= seed <= SEED_MAX
    ):
        raise InvalidTaskFile(f'"seed" must be an integer in [0, 2**64 - 1], got {json.dumps(seed)[:30]}')
    eps_key = "eps" if is_plan else "max_p_f"
    eps = obj.get(eps_key)
    if eps is not None and (not is_number(eps) or not (0.0 < eps <= 1.0)):
        raise InvalidTaskFile(f'"{eps_key}" must be a number in (0, 1], got {json.dumps(eps)[:30]}')
    if is_plan and strategy == "unreliable":
        eps = None  # its EPS is 1 (no constraint): not a setting to carry into the task
    check = obj.get("check")
    if check is not None and check not in ("path", "waypoints"):
        raise InvalidTaskFile(f'"check" must be path or waypoints, got {json.dumps(check)[:30]}')
    if planner == "graph" and check == "waypoints":
        raise InvalidTaskFile('"check": waypoints is the GA\'s paper mode; the graph planner checks the path')
    if is_plan:
        ga = _settings(obj, "settings", GASettings) if planner == "ga" else None
        graph = _settings(obj, "settings", GraphSettings) if planner == "graph" else None
    else:
        ga, graph = _settings(obj, "ga", GASettings), _settings(obj, "graph", GraphSettings)
    waypoints = None
    if is_plan:
        waypoints = _waypoints(obj["waypoints"], start, goal)
    obstacles = None
    if "obstacles" in obj:
        try:
            obstacles = obstacles_from_dict(obj["obstacles"], f'{name}: "obstacles"')
        except InvalidParameter as exc:
            raise InvalidTaskFile(str(exc)) from None
    eps_path = obj.get("max_p_f_path")
    if eps_path is not None and (not is_number(eps_path) or not (0.0 < eps_path < 1.0)):
        raise InvalidTaskFile(f'"max_p_f_path" must be a number in (0, 1), got {json.dumps(eps_path)[:30]}')
    fields_: dict[str, Any] = dict(
        start=(float(start[0]), float(start[1])),
        goal=(float(goal[0]), float(goal[1])),
        alpha_start=float(start[2]),
        alpha_goal=float(goal[2]) if abs(goal[2] - start[2]) > 1e-9 else float(start[2]),
        strategy=strategy,
        planner=planner,
        seed=int(seed),
    )
    if eps is not None:
        fields_["max_p_f"] = float(eps)
    ga = {**(ga or {}), **({"check": check} if check is not None and planner == "ga" else {})} or None
    if ga is not None:
        fields_["settings"] = GASettings(**ga)
    if graph is not None:
        fields_["graph_settings"] = GraphSettings(**graph)
    if obstacles is not None:
        fields_["obstacles"] = obstacles
    if eps_path is not None:
        fields_["max_p_f_path"] = float(eps_path)
    return LoadedTask(
        kind="plan" if is_plan else "task",
        task=Task(**fields_),
        given=frozenset(fields_),
        waypoints=waypoints,
        plan=obj if is_plan else None,
    )


def _waypoints(v, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    from rmp.paths.sample import as_path

    try:
        wp = as_path(pose_rows(v, '"waypoints"', InvalidTaskFile), name='plan\'s "waypoints"')
    except InvalidTaskFile:
        raise
    except (RmpError, TypeError, ValueError) as exc:
        msg = str(exc) if isinstance(exc, RmpError) else "must be a list of [x, y, alpha]"
        raise InvalidTaskFile(f'"waypoints": {msg}') from None
    if len(wp) > 10_000:
        raise InvalidTaskFile(f'"waypoints": {len(wp):,} points; a plan has at most 10,000')
    if not (np.allclose(wp[0], start, atol=1e-9) and np.allclose(wp[-1], goal, atol=1e-9)):
        raise InvalidTaskFile('"waypoints" must begin at "start" and end at "goal"')
    if abs(goal[2] - start[2]) <= 1e-9 and np.abs(wp[:, 2] - start[2]).max() > 1e-9:
        raise InvalidTaskFile('"waypoints" must all be at the start\'s alpha (start and goal share it)')
    return wp


def plan_result(m, estimator, fmap, loaded: LoadedTask, *, reliable_cicn: float | None = None):
    """The loaded plan as a `PlanResult` on this map and estimator: ICN, P_bar_F and the whole-path report
    recomputed; the file's record (cost, generations, history, time) kept as written. `reliable_cicn`: a number
    or a `Threshold` (default: the map's); a turning plan needs the curve over alpha, so a number is not enough
    for it and the map's `reliable_curve` is used."""
    from rmp.arch import nominal_icn
    from rmp.maps.reliable_cicn import reliable_cicn_at, reliable_curve
    from rmp.maps.thresholds import as_threshold
    from rmp.paths.check import check_path_of
    from rmp.planning.ga import PlanResult
    from rmp.planning.task import task_thresholds, threshold_for
    from rmp.reliability.estimator import p_bar_f

    if loaded.waypoints is None or loaded.plan is None:
        raise InvalidTaskFile("a task file has no path to restore")
    d, wp, t = loaded.plan, loaded.waypoints, loaded.task
    curve = None
    threshold: float | Threshold
    if loaded.turns:  # a turning plan: the Reliable CICN over alpha, lowered for accepted endpoints as planned
        curve = (
            reliable_curve(fmap) if reliable_cicn is None or isinstance(reliable_cicn, (int, float)) else reliable_cicn
        )
        curve, threshold, label = task_thresholds(m, wp[0], wp[-1], t.strategy, fmap.cicn, curve)
        rc = float(curve.at(t.alpha_start))
    else:
        rc = (
            reliable_cicn_at(fmap, t.alpha_start)
            if reliable_cicn is None
            else float(as_threshold(reliable_cicn).at(t.alpha_start))
        )
        thr_obj, label = threshold_for(t.strategy, fmap.cicn, rc)
        threshold = float(thr_obj.at(t.alpha_start))
        thr = d.get("threshold")
        if is_number(thr) and 0 < thr <= threshold:
            threshold = float(thr)  # lowered for an accepted endpoint (an endpoint warning), as planned
    eps = 1.0 if t.strategy == "unreliable" else float(t.max_p_f)
    settings = t.settings if t.planner == "ga" else t.graph_settings
    icn = nominal_icn(m, wp)
    radius = d.get("link_radius_m")
    radius = float(radius) if is_number(radius) and 0 <= radius <= 0.1 else DEFAULT_LINK_RADIUS
    ob = t.obstacles or None
    rep = check_path_of(
        m,
        wp,
        estimator,
        cicn=fmap.cicn,
        threshold=threshold,
        threshold_name=label,
        max_p_f=eps,
        n_samples=None,
        obstacles=ob,
        link_radius=radius,
    )

    def number(key: str, default: float) -> float:
        v = d.get(key, default)
        return float(v) if is_number(v) and abs(v) < 1e300 else default  # NaN, inf, 10**400: the default

    def array(key: str) -> np.ndarray:
        try:
            a = np.asarray(d.get(key, []), dtype=float).reshape(-1)
        except (TypeError, ValueError, OverflowError):
            return np.zeros(0)
        return a if np.isfinite(a).all() else np.zeros(0)

    hist, hist_gen = array("history"), array("history_generations")
    if len(hist) != len(hist_gen):
        hist, hist_gen = np.zeros(0), np.zeros(0)
    stopped = cast(  # one of them: checked
        "StoppedBy",
        d.get("stopped_by") if d.get("stopped_by") in ("max_generations", "stall", "cancelled", "done") else "done",
    )
    bound = d.get("bound_length_m")
    return PlanResult(
        strategy=t.strategy,
        seed=t.seed,
        waypoints=wp,
        icn=icn,
        p_f=p_bar_f(estimator, wp, icn, fmap.cicn),
        p_f_reliable=p_bar_f(estimator, wp, icn, rc if curve is None else curve.at(wp[:, 2])),
        cost=number("cost", math.nan),
        generations=int(number("generations", 0)),
        stopped_by=stopped,
        history=hist,
        cicn=fmap.cicn,
        reliable_cicns=as_threshold(rc) if curve is None else curve,
        estimator=estimator.name,
        elapsed_s=number("elapsed_s", 0.0),
        settings=settings,
        icn_threshold=as_threshold(threshold),
        max_p_f=eps,
        path=rep,
        warnings=[str(w) for w in d.get("warnings", []) if isinstance(w, str)][:20],
        planner=t.planner,
        bound_length_m=float(bound) if is_number(bound) and abs(bound) < 1e300 else None,
        history_generations=hist_gen,
        obstacles=ob,
        link_radius=radius if ob else None,
    )
