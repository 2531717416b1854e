"""OMPL baselines (RRT*, BIT*) on exactly the constraint the project's own planners use.

The task is the GA's (`rmp.planning.ga.plan`): constant alpha, so OMPL plans in R^2 (x, y) inside
[-reach_radius, reach_radius]^2 and alpha is the task's. Validated the same way (`validate_task`), with
the same threshold (`threshold_for`, lowered for endpoints by `task_threshold`) and the same chance
constraint EPS (`max_p_f` for the reliable strategy, 1 -- none -- for the unreliable one).

How the constraint reaches OMPL:
- Motions: a Python subclass of `ompl.base.MotionValidator` whose `checkMotion(a, b)` is
  `SegmentChecker.ok(a, b, is_last=<b is the goal>)`, the exact segment check of the GA (0.5 mm samples,
  golden-section refinement of ICN dips). OMPL 2.0's nanobind bindings accept it through
  `SpaceInformation.setMotionValidator`, and RRT* and BIT* call it for every edge they add (its calls
  are counted: `stats["motion_checks"]`). No discrete state-resolution check is involved.
- States: nominal ICN > threshold and P_bar_F (eq. 6) <= EPS; the start and goal are the task's and
  always valid. With a compiled estimator (first-order) the test is the same kernel on a zero-length
  segment (`SegmentChecker.ok(p, p)`: only p is checked; ~5 us against ~0.5 ms for `nominal_icn` +
  `p_bar_f` on one pose, and equal to them: `tests/test_baselines.py`); otherwise it is `nominal_icn` +
  `p_bar_f` literally. RRT* calls it only on the start (with a custom motion validator it checks new states
  only through their motions); BIT* calls it on its samples.
- Objective: path length (`PathLengthOptimizationObjective`), anytime for `time_limit` seconds of solving
  (`elapsed_s` adds the validation and the whole-path report). Planner settings are OMPL's defaults. The path
  is OMPL's tree path as is (no simplification); every segment is re-checked with `SegmentChecker`
  in the path's direction before it is returned, and the plan carries the whole-path report
  (`rmp.paths.check.check_path`) like every GA plan.
- Only an exact solution is a plan: with none in `time_limit`, `InvalidTask` (one line).
- Seeding: `ompl.util.RNG.setSeed(seed + 1)` (OMPL's seeds must be > 0) before the planner is built.
  That re-seeds the generator of per-instance seeds, so the same seed gives the same sample sequence;
  a time limit still makes the number of iterations -- hence the path -- depend on the machine.
  `max_motion_checks` stops after that many motion checks instead, which is reproducible.
- OMPL's console logging is silenced while planning (and restored after).
- Obstacles (`rmp.collision.obstacles`): the same `SegmentChecker` with the obstacles, so motions and states keep
  a clearance > 0 (`rmp.collision.clearance`) exactly as the graph planner's segments do, and the final report
  includes it.
"""

from __future__ import annotations

import math
import time
from typing import Any, Literal

import numpy as np

from rmp.arch import Geometry, nominal_icn
from rmp.collision.clearance import clearance, refuse_colliding_endpoints
from rmp.errors import InvalidParameter, InvalidTask, RmpError
from rmp.maps.failure_map import reach_radius
from rmp.maps.thresholds import as_threshold
from rmp.planning.ga import GASettings, PlanResult, Strategy, validate_task
from rmp.planning.segment_check import SegmentChecker
from rmp.planning.task import check_max_p_f, task_thresholds, turning
from rmp.reliability.constants import DEFAULT_LINK_RADIUS, PAPER_CICN
from rmp.reliability.estimator import p_bar_f

Algorithm = Literal["rrtstar", "bitstar"]
ALGORITHMS = ("rrtstar", "bitstar")
INSTALL_HINT = "pip install -e .[baselines]"


def _probe_ompl() -> tuple[tuple[Any, Any, Any] | None, str]:
    """((ompl.base, ompl.geometric, ompl.util) or None, why not: "" when ompl imports)."""
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError as e:  # not installed, or its shared libraries are missing
        return None, f"ompl is not installed ({e}): {INSTALL_HINT}"
    return (ob, og, ou), ""


_MODULES, OMPL_MISSING_REASON = _probe_ompl()
OMPL_AVAILABLE: bool = _MODULES is not None

if _MODULES is not None:  # OMPL_AVAILABLE
    ob: Any  # ompl.base (untyped): declared Any so that its classes can be subclassed
    ob, og, ou = _MODULES

    class _SegmentMotionValidator(ob.MotionValidator):
        """OMPL motion validator calling `SegmentChecker.ok`; exceptions are kept (OMPL cannot take them)
        and the motion is then invalid (the termination condition stops the solve)."""

        def __init__(self, si, checker: SegmentChecker, alpha: float, goal_xy: tuple[float, float]) -> None:
            super().__init__(si)
            self.checker, self.alpha, self.goal_xy = checker, float(alpha), goal_xy
            self.calls = 0
            self.error: BaseException | None = None

        def checkMotion(self, s1, s2) -> bool:  # noqa: N802 - OMPL's name
            self.calls += 1
            if self.error is not None:
                return False
            try:
                a = np.array([s1[0], s1[1], self.alpha])
                b = np.array([s2[0], s2[1], self.alpha])
                return bool(self.checker.ok(a, b, is_last=(b[0], b[1]) == self.goal_xy))
            except BaseException as e:  # noqa: BLE001 - re-raised after the solve
                self.error = e
                return False


def _state_checker(
    m: Geometry,
    estimator,
    *,
    cicn: float,
    threshold: float,
    eps: float,
    start: np.ndarray,
    goal: np.ndarray,
    obstacles=None,
    link_radius: float = DEFAULT_LINK_RADIUS,
):
    """f(x, y) -> bool: the planning constraint at one pose of the task's alpha (start and goal: True)."""
    alpha = float(start[2])
    ends = {(float(start[0]), float(start[1])), (float(goal[0]), float(goal[1]))}
    point = SegmentChecker(
        m, estimator, cicn=cicn, threshold=threshold, eps=eps, obstacles=obstacles, link_radius=link_radius
    )
    if point.compiled:

        def valid(x: float, y: float) -> bool:
            if (x, y) in ends:
                return True
            p = np.array([x, y, alpha])
            return point.ok(p, p)  # a zero-length segment: the kernel checks exactly the point p
    else:

        def valid(x: float, y: float) -> bool:
            if (x, y) in ends:
                return True
            p = np.array([[x, y, alpha]])
            v = nominal_icn(m, p)
            return bool(
                v[0] > threshold
                and p_bar_f(estimator, p, v, cicn)[0] <= eps
                and (not obstacles or clearance(m, p, obstacles, link_radius).value[0] > 0)
            )

    return valid


def point_valid(m: Geometry, estimator, poses, *, cicn: float, threshold: float, eps: float) -> np.ndarray:
    """The state constraint by its definition, (N,) bool: nominal ICN > threshold and P_bar_F (eq. 6) <= eps."""
    p = np.asarray(poses, float).reshape(-1, 3)
    v = nominal_icn(m, p)
    return (v > threshold) & (p_bar_f(estimator, p, v, cicn) <= eps)


def _constraint_text(label: str, threshold: float, eps: float) -> str:
    text = f"ICN > {label} {threshold:.4f}"
    return text + (f" and P_F <= {eps:g}" if eps < 1.0 else "")


def plan_ompl(
    m: Geometry,
    estimator,
    start,
    goal,
    *,
    strategy: Strategy = "reliable",
    cicn: float = PAPER_CICN,
    reliable_cicn: float,
    max_p_f: float = 0.001,
    algorithm: Algorithm = "rrtstar",
    time_limit: float = 1.0,
    seed: int = 0,
    max_motion_checks: int | None = None,
    stats: dict | None = None,
    obstacles=None,
    link_radius: float = DEFAULT_LINK_RADIUS,
) -> PlanResult:
    """Plan a constant-alpha path from `start` to `goal` (each (x, y, alpha)) with OMPL's RRT* or BIT*.

    Args:
        estimator: P_F estimator (see `rmp.reliability.estimator`); its CICN must be `cicn`.
        reliable_cicn: the Reliable CICN for this alpha (`rmp.maps.reliable_cicn.reliable_cicn_at`).
        max_p_f: EPS of the chance constraint P_bar_F <= EPS (reliable strategy only; unreliable: none).
        algorithm: "rrtstar" or "bitstar".
        time_limit: seconds of (anytime) solving; the best exact solution found by then is returned.
        seed: seeds OMPL's random numbers (see module docstring for what that makes reproducible).
        max_motion_checks: also stop after this many motion checks (reproducible for a seed).
        stats: if given, filled with "motion_checks", "state_checks", "status", "solve_s".
        obstacles: `rmp.collision.obstacles.Obstacles` to keep clear of (capsules of `link_radius` [m]).

    Raises:
        InvalidTask: bad task (as the GA), or no exact solution within the limits (never an approximate one).
        InvalidParameter: bad settings.
        RmpError: ompl is not installed.
    """
    t0 = time.perf_counter()
    if not OMPL_AVAILABLE:
        raise RmpError(OMPL_MISSING_REASON)
    if algorithm not in ALGORITHMS:
        raise InvalidParameter(f"algorithm must be rrtstar or bitstar, got {algorithm!r}")
    check_max_p_f(max_p_f)
    if not (math.isfinite(time_limit) and 0.0 < time_limit <= 86_400):
        raise InvalidParameter(f"time_limit must lie in (0, 86400] s, got {time_limit}")
    if isinstance(seed, bool) or int(seed) != seed or not 0 <= seed < 2**32 - 1:
        raise InvalidParameter(f"seed must be an integer in [0, 2^32 - 2], got {seed!r}")
    if max_motion_checks is not None and (int(max_motion_checks) != max_motion_checks or max_motion_checks < 1):
        raise InvalidParameter(f"max_motion_checks must be a positive integer, got {max_motion_checks!r}")
    if abs(float(getattr(estimator, "cicn", cicn)) - cicn) > 1e-12:
        raise InvalidParameter(f"the {estimator.name} estimator is for CICN {estimator.cicn}, not {cicn}")
    start, goal, warnings = validate_task(m, estimator, start, goal, strategy, cicn, reliable_cicn)
    refuse_colliding_endpoints(m, start, goal, obstacles, link_radius)
    obstacles = obstacles or None
    if turning(start, goal):
        raise InvalidTask(
            "the OMPL baselines plan at constant alpha, in (x, y); plan a turning motion with the "
            "graph planner or the GA"
        )
    rc, thr, label = task_thresholds(m, start, goal, strategy, cicn, reliable_cicn)  # constants (no turning)
    reliable_cicn, threshold = float(rc.at(float(start[2]))), float(thr.at(float(start[2])))
    eps = float(max_p_f) if strategy == "reliable" else 1.0
    alpha = float(start[2])
    checker = SegmentChecker(
        m, estimator, cicn=cicn, threshold=threshold, eps=eps, obstacles=obstacles, link_radius=link_radius
    )
    state_ok = _state_checker(
        m,
        estimator,
        cicn=cicn,
        threshold=threshold,
        eps=eps,
        start=start,
        goal=goal,
        obstacles=obstacles,
        link_radius=link_radius,
    )

    old_level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        ou.RNG.setSeed(int(seed) + 1)  # OMPL refuses seed 0
        space = ob.RealVectorStateSpace(2)
        radius = reach_radius(m)
        bounds = ob.RealVectorBounds(2)
        bounds.setLow(-radius)
        bounds.setHigh(radius)
        space.setBounds(bounds)
        si = ob.SpaceInformation(space)
        validator = _SegmentMotionValidator(si, checker, alpha, (float(goal[0]), float(goal[1])))
        n_states = [0]

        def is_valid(s) -> bool:
            n_states[0] += 1
            if validator.error is not None:
                return False
            try:
                return state_ok(s[0], s[1])
            except BaseException as e:  # noqa: BLE001 - re-raised after the solve
                validator.error = e
                return False

        si.setStateValidityChecker(is_valid)
        si.setMotionValidator(validator)
        si.setup()
        s_state, g_state = si.allocState(), si.allocState()
        s_state[0], s_state[1] = float(start[0]), float(start[1])
        g_state[0], g_state[1] = float(goal[0]), float(goal[1])
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(s_state, g_state)  # goal tolerance 2.2e-16: the path ends at the goal
        pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
        planner = og.RRTstar(si) if algorithm == "rrtstar" else og.BITstar(si)
        planner.setProblemDefinition(pdef)
        planner.setup()
        limit = max_motion_checks if max_motion_checks is not None else math.inf
        t_solve = time.perf_counter()
        deadline = t_solve + time_limit
        ptc = ob.PlannerTerminationCondition(
            lambda: validator.error is not None or validator.calls >= limit or time.perf_counter() >= deadline
        )
        status = planner.solve(ptc)
        solve_s = time.perf_counter() - t_solve
        if validator.error is not None:
            err, validator.error = validator.error, None  # no cycle exception -> validator -> exception
            raise err
        exact = pdef.hasExactSolution()
        xy = None
        if exact:
            xy = np.array([[s[0], s[1]] for s in pdef.getSolutionPath().getStates()], float)
        planner.clear()
    finally:
        ou.setLogLevel(old_level)

    if stats is not None:
        stats.update(motion_checks=validator.calls, state_checks=n_states[0], status=str(status), solve_s=solve_s)
    limits = f"{time_limit:g} s" + (f" / {max_motion_checks} motion checks" if max_motion_checks is not None else "")
    fail = f"OMPL {algorithm} found no motion within {limits} that keeps {_constraint_text(label, threshold, eps)}"
    fail += f" clear of the {obstacles.count_text()}" if obstacles else ""
    if xy is None or len(xy) < 2 or not (np.array_equal(xy[0], start[:2]) and np.array_equal(xy[-1], goal[:2])):
        raise InvalidTask(fail)
    keep = np.ones(len(xy), bool)
    keep[1:] = np.any(xy[1:] != xy[:-1], axis=1)  # drop repeated states
    xy = xy[keep]
    waypoints = np.column_stack([xy, np.full(len(xy), alpha)])
    waypoints[0], waypoints[-1] = start, goal
    for i in range(len(waypoints) - 1):  # the path as returned, in its own direction
        if not checker.ok(waypoints[i], waypoints[i + 1], is_last=i == len(waypoints) - 2):
            raise InvalidTask(f"{fail} (its path failed the re-check of segment {i + 1})")

    from rmp.paths.check import check_path_of

    icn = nominal_icn(m, waypoints)
    report = check_path_of(
        m,
        waypoints,
        estimator,
        cicn=cicn,
        threshold=threshold,
        threshold_name=label,
        max_p_f=eps,
        n_samples=None,
        obstacles=obstacles,
        link_radius=link_radius,
    )
    return PlanResult(
        strategy=strategy,
        seed=int(seed),
        waypoints=waypoints,
        icn=icn,
        p_f=p_bar_f(estimator, waypoints, icn, cicn),
        p_f_reliable=p_bar_f(estimator, waypoints, icn, reliable_cicn),
        cost=float(np.linalg.norm(np.diff(waypoints[:, :2], axis=0), axis=1).sum()),
        generations=0,
        stopped_by="max_generations",
        history=np.zeros(0),
        history_generations=np.zeros(0),
        cicn=cicn,
        reliable_cicns=as_threshold(reliable_cicn),
        estimator=estimator.name,
        elapsed_s=time.perf_counter() - t0,
        settings=GASettings(),
        icn_threshold=as_threshold(threshold),
        max_p_f=eps,
        path=report,
        warnings=warnings,
        planner=f"ompl-{algorithm}",
        obstacles=obstacles,
        link_radius=link_radius if obstacles else None,
    )
