"""The genetic-operator planner (Sec. 2.3, Figs. 2-3, Algorithms 1-3), reliable and unreliable.

Readings of the paper where it is ambiguous (the other reading is an option):
- Mutation draws a fresh p_m for every waypoint (the prose: "substitutes waypoints randomly
  with a probability p_mutation"); ``mutation_draw="individual"`` follows Alg. 3's line 3 (one
  draw per individual, all waypoints then mutated together).
- var_x = var_y = 0.06 are variances (m^2) as eq. (17) names them; ``variance_is_std=True``
  reads 0.06 as a standard deviation (m).
- n_f3 counts waypoints with 0 < ICN <= Reliable CICN (eq. 7's boundary), n_f1 with 0 < ICN <= CICN.
- The per-point P_bar_F reported for both strategies is eq. (6) (CICN), so they compare; the
  reliable cost uses eq. (7) (Reliable CICN), as the paper does.
- Alg. 3's "until both adjacent segments are valid" redraws until both are valid (at most 10,000
  draws; then the waypoint stays as it was).
- The generation loop is compiled (`rmp.planning.ga_kernel`); the initial population is built here.

Beyond the paper (defaults; ``check="waypoints"`` restores the paper's method bit for bit):
- ``check="path"``: the penalty counts and the means of ICN and P_bar_F run over samples every
  ``path_step`` along the whole path, not only the waypoints (see `rmp.planning.ga_kernel`).
- Chance constraint ``max_p_f`` (EPS) for the reliable strategy: in path mode a sample with
  P_bar_F > EPS counts as a failure like one with ICN <= Reliable CICN. Every result carries the
  exact whole-path check (`rmp.paths.check.check_path`): ``feasible`` and, if not, where it fails. In path
  mode the returned plan is the best individual of the final population that passes that check
  (the best overall, flagged infeasible, if none does).
- Among obstacles a quarter of the first population are route seeds (`rmp.planning.ga_routes`): shortest routes
  through random via points of a coarse roadmap of clear and reliable poses, so that every homotopy class (far
  detours included) is in the population; the rest are drawn uniform and clear (`rmp.planning.ga_population`).
- A spatial robot among obstacles (`rmp.planning.task.free_third`: a Delta, which may have to rise over a wall at
  equal start and goal z too): its route seeds' roadmap spans several z layers, a mutation moves a waypoint's z as
  a turning task's alpha (VAR_ALPHA_TURNING read in m^2, or var_alpha), and z may take any value of the map's z
  range (`_third_range`), every point held to the Reliable CICN at its own z.
- Endpoints are the task's: they must be in the workspace with ICN > CICN. One with CICN < ICN <=
  the strategy's threshold is accepted with a warning (its P_bar_F), and the threshold for this
  task is lowered to 0.005 below that endpoint's ICN (never below CICN), so a path may leave it.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Literal

import numpy as np

from rmp.arch import Geometry, KernelConstants, arch_of, kernel_constants, metric_of, nominal_icn, reach_radius
from rmp.arch.poses import M_DIAG
from rmp.collision.clearance import packed, refuse_colliding_endpoints
from rmp.collision.obstacles import Obstacles
from rmp.errors import InvalidParameter
from rmp.maps.thresholds import Threshold
from rmp.planning.ga_kernel import BEST, EST_CALLBACK, EST_INLINE, NEED_P_F, NEED_SEG_P_F, STALLED, G, costs, evolve
from rmp.planning.ga_population import _clear_segments, initial_population
from rmp.planning.ga_routes import ROUTE_SHARE, ROUTE_Z_MARGIN, route_seeds
from rmp.planning.result import PlanResult, Progress, StoppedBy, compact_history
from rmp.planning.task import (
    Strategy,
    check_max_p_f,
    free_third,
    task_thresholds,
    turning,
    validate_task,
)
from rmp.reliability.constants import DEFAULT_LINK_RADIUS, PAPER_CICN
from rmp.reliability.estimator import Estimator, inlines_for, p_bar_f
from rmp.reliability.first_order import FirstOrderEstimator

GA_CLEARANCE_MARGIN = 0.002  # [m] the GA's penalty counts a sample within this of an obstacle as a collision: its
# samples are path_step (5 mm) apart, so a path clear at every sample can still touch between them; the exact final
# check holds the true clearance > 0
MAX_GENERATIONS = 20_000_000  # the per-generation history of one run: 160 MB
POPULATION_RANGE = (4, 5000)  # p_ga
WAYPOINTS_RANGE = (2, 100)  # n_wp


@dataclass(frozen=True)
class GASettings:
    """GA parameters; defaults are the paper's (Sec. 3)."""

    population: int = 120  # p_ga
    waypoints: int = 8  # n_wp
    p_mutation: float = 0.05
    max_generations: int = 15_000  # g_max
    stall_fraction: float = 0.1  # stop when the best is unchanged for stall_fraction * g_max generations
    var_x: float = 0.06
    var_y: float = 0.06
    var_alpha: float | None = None  # [rad^2], turning tasks only (None: VAR_ALPHA_TURNING); alpha is fixed otherwise
    nu1: float = 10.0
    nu2: float = 5.0
    lambda_u: float = 0.1
    lambda_r: float = 0.002
    m_diag: tuple[float, float, float] = M_DIAG
    mutation_draw: Literal["waypoint", "individual"] = "waypoint"
    variance_is_std: bool = False
    check: Literal["path", "waypoints"] = "path"  # where the penalties and means are evaluated
    path_step: float = 0.005  # [m] sample step along segments in path mode (the map's r_s)

    def __post_init__(self) -> None:
        checks = [
            (
                POPULATION_RANGE[0] <= self.population <= POPULATION_RANGE[1]
                and int(self.population) == self.population,
                "population must be an integer in [{}, {}]".format(*POPULATION_RANGE),
                self.population,
            ),
            (
                WAYPOINTS_RANGE[0] <= self.waypoints <= WAYPOINTS_RANGE[1] and int(self.waypoints) == self.waypoints,
                "waypoints must be an integer in [{}, {}]".format(*WAYPOINTS_RANGE),
                self.waypoints,
            ),
            (0.0 <= self.p_mutation <= 1.0, "p_mutation must lie in [0, 1]", self.p_mutation),
            (
                1 <= self.max_generations <= MAX_GENERATIONS and int(self.max_generations) == self.max_generations,
                f"max_generations must be an integer in [1, {MAX_GENERATIONS:,}]",
                self.max_generations,
            ),
            (0.0 < self.stall_fraction <= 1.0, "stall_fraction must lie in (0, 1]", self.stall_fraction),
            (
                self.var_x > 0 and self.var_y > 0 and (self.var_alpha is None or self.var_alpha >= 0),
                "mutation variances must be > 0 (alpha: >= 0)",
                (self.var_x, self.var_y, self.var_alpha),
            ),
            (self.nu1 > 1 and self.nu2 >= 0, "penalties need nu1 > 1 and nu2 >= 0", (self.nu1, self.nu2)),
            (
                self.lambda_u > 0 and self.lambda_r > 0,
                "lambda_u and lambda_r must be > 0",
                (self.lambda_u, self.lambda_r),
            ),
            (
                self.mutation_draw in ("waypoint", "individual"),
                "mutation_draw must be waypoint or individual",
                self.mutation_draw,
            ),
            (self.check in ("path", "waypoints"), "check must be path or waypoints", self.check),
            (
                math.isfinite(self.path_step) and 1e-4 <= self.path_step <= 0.05,
                "path_step must lie in [1e-4, 0.05] m",
                self.path_step,
            ),
        ]
        for ok, msg, value in checks:
            if not ok:
                raise InvalidParameter(f"{msg}, got {value!r}")

    @property
    def mutation_std(self) -> np.ndarray:
        """Standard deviations (x [m], y [m], alpha [rad]) of a mutation for a constant-alpha task."""
        return self.mutation_std_for(False)

    def mutation_std_for(self, turning: bool) -> np.ndarray:
        """Standard deviations (x [m], y [m], alpha [rad]) of a mutation. At constant alpha the orientation is the
        task's and never mutates (alpha 0 whatever var_alpha says); for a turning task alpha's is var_alpha, or
        VAR_ALPHA_TURNING when var_alpha is None (with `variance_is_std`: its square root)."""
        if not turning:
            a = 0.0
        elif self.var_alpha is None:
            a = VAR_ALPHA_TURNING if not self.variance_is_std else math.sqrt(VAR_ALPHA_TURNING)
        else:
            a = float(self.var_alpha)
        v = np.array([self.var_x, self.var_y, a])
        return v if self.variance_is_std else np.sqrt(v)


# mutation variance of alpha for turning tasks [rad^2] (std 0.1 rad = 5.7 deg): in the metric M a 0.1 rad turn
# weighs as 57 mm, a quarter of the paper's x, y mutation std (0.245 m), so mutations stay mostly in range
VAR_ALPHA_TURNING = 0.01


@lru_cache(maxsize=8)
def _placeholder_args(m: Geometry) -> KernelConstants:
    """First-order kernel args of the right types, for runs that call their estimator from Python."""
    return FirstOrderEstimator(m).kernel_args()


def _inline_args(m: Geometry, estimator: Estimator) -> tuple[int, KernelConstants]:
    """(estimator mode, first-order kernel args): inline when the estimator has a compiled kernel for m."""
    if inlines_for(estimator, m):
        return EST_INLINE, estimator.kernel_args()
    return EST_CALLBACK, _placeholder_args(m)


def segment_capacity(m: Geometry, start: np.ndarray, goal: np.ndarray, step: float, span: float | None = None) -> int:
    """Samples of the longest segment a waypoint pair can form: across the reach disk while turning over the
    whole task (or over `span` of the third coordinate; M-length), at `step` [m]."""
    span = abs(float(goal[2] - start[2])) if span is None else span
    longest = math.hypot(2 * (reach_radius(m) + 0.01), float(metric_of(m)[2]) * span)
    return int(math.ceil(longest / step)) + 2


def _alpha_range(estimator, start: np.ndarray, goal: np.ndarray) -> tuple[float, float]:
    """The alphas a waypoint may take: those between the endpoints' (as the graph planner's layers; a motion
    that turns beyond them and back is longer in M), inside the estimator's range."""
    lo, hi = getattr(estimator, "alpha_range", (-math.inf, math.inf))
    a0, a1 = sorted((float(start[2]), float(goal[2])))
    return max(a0, lo), min(a1, hi)


def _third_range(estimator, rc_curve: Threshold, start: np.ndarray, goal: np.ndarray) -> tuple[float, float]:
    """The values a waypoint's third coordinate may take when it is free (`free_third`): the estimator's range,
    within the map's where the Reliable CICN is a curve over them (as the graph planner's layers); without either,
    ROUTE_Z_MARGIN beyond the endpoints'."""
    lo, hi = getattr(estimator, "alpha_range", (-math.inf, math.inf))
    if len(rc_curve.alphas) > 1:
        lo, hi = max(lo, rc_curve.alphas[0]), min(hi, rc_curve.alphas[-1])
    a0, a1 = sorted((float(start[2]), float(goal[2])))
    lo = lo if math.isfinite(lo) else a0 - ROUTE_Z_MARGIN
    hi = hi if math.isfinite(hi) else a1 + ROUTE_Z_MARGIN
    return float(lo), float(hi)


def _fill_pre(
    m: Geometry, estimator, a: np.ndarray, b: np.ndarray, threshold: Threshold, pc: tuple, out: np.ndarray
) -> None:
    """P_bar_F (eq. 7 with `threshold`) at the path-mode samples of each segment a[i] -> b[i] into out[i, :n_i]
    (for estimators without a compiled kernel)."""
    from rmp.planning.ga_kernel import seg_samples

    ns = [seg_samples(x, y, pc[1], pc[3])[0] for x, y in zip(a, b)]
    poses = np.concatenate([x + (np.arange(1, n + 1) / n)[:, None] * (y - x) for x, y, n in zip(a, b, ns)])
    v = nominal_icn(m, poses)
    p = p_bar_f(estimator, poses, v, threshold.at(poses[:, 2]))
    at = 0
    for i, n in enumerate(ns):
        out[i, :n] = p[at : at + n]
        at += n


def plan(
    m: Geometry,
    estimator,
    start,
    goal,
    *,
    strategy: Strategy = "reliable",
    cicn: float = PAPER_CICN,
    reliable_cicn: float | Threshold,
    settings: GASettings = GASettings(),
    seed: int = 0,
    max_p_f: float = 0.001,
    on_progress: Callable[[Progress], None] | None = None,
    report_every: int = 50,
    cancel: threading.Event | None = None,
    obstacles: Obstacles | None = None,
    link_radius: float = DEFAULT_LINK_RADIUS,
) -> PlanResult:
    """Plan a path from `start` to `goal` (each (x, y, alpha)) with the GA of Sec. 2.3; different alphas plan a
    turning motion (check="path" only; `GASettings.mutation_std_for`).

    Args:
        estimator: P_F estimator (see `rmp.reliability.estimator`).
        reliable_cicn: the Reliable CICN (eq. 7): a number for a constant-alpha task (`reliable_cicn_at`), or a
            `rmp.maps.thresholds.Threshold` over alpha (`reliable_curve`), which a turning task needs.
        max_p_f: EPS, the chance constraint P_bar_F <= EPS along the path (reliable strategy only).
        on_progress: called every `report_every` generations and at the end.
        cancel: set it from another thread to stop; the best individual so far is returned.
        obstacles: `rmp.collision.obstacles.Obstacles` to keep clear of (capsules of `link_radius` [m],
            `rmp.collision.clearance`): a sample in collision is penalised as a failure (path mode only), and the exact
            final check includes the clearance.
    """
    from rmp.paths.check import check_path_of
    from rmp.planning.ga_kernel import N_SEG, all_segments, cost_path

    t0 = time.perf_counter()
    s = settings
    check_max_p_f(max_p_f)
    start, goal, warnings = validate_task(m, estimator, start, goal, strategy, cicn, reliable_cicn)
    refuse_colliding_endpoints(m, start, goal, obstacles, link_radius)
    obstacles = obstacles or None
    if obstacles is not None and s.check == "waypoints":
        raise InvalidParameter(
            "obstacles are avoided along the whole path: plan with check=path, not the paper's waypoint check"
        )
    turns, free = turning(start, goal), free_third(m, obstacles)
    if turns and s.var_alpha == 0:
        warnings.append(
            "var_alpha is 0 on a turning task: every waypoint keeps its alpha on the initial linear "
            "schedule (leave var_alpha unset for the default)"
        )
    if turns and s.check == "waypoints":
        raise InvalidParameter(
            "check=waypoints is the paper's constant-alpha method; a turning task (start alpha "
            "!= goal alpha) is planned with check=path"
        )
    path_mode = s.check == "path"
    rc_curve, thr, label = task_thresholds(m, start, goal, strategy, cicn, reliable_cicn, lower=path_mode, curve=free)
    a_lo, a_hi = _third_range(estimator, rc_curve, start, goal) if free else _alpha_range(estimator, start, goal)
    reliable_cicn = float(rc_curve.at(float(start[2])))  # the scalar the paper's waypoint mode uses
    rng = np.random.default_rng(seed)
    n, P = s.waypoints, s.population
    reliable = strategy == "reliable"
    threshold = float(thr.at(float(start[2])))  # constant-alpha tasks: the threshold
    eps = float(max_p_f) if reliable else 1.0
    lam = s.lambda_r if reliable else s.lambda_u
    # the settings' metric is the paper's planar one (eq. 11); an architecture with another metric (the Delta's
    # Euclidean) uses its own
    m_diag = np.asarray(s.m_diag if arch_of(m).metric == M_DIAG else arch_of(m).metric, float)
    kin = kernel_constants(m)
    est_mode, fo = _inline_args(m, estimator)
    pc = (
        path_mode,
        float(s.path_step),
        eps,
        m_diag,
        thr.table(),
        packed(obstacles, link_radius + GA_CLEARANCE_MARGIN) if obstacles else None,
    )
    if obstacles:  # among obstacles: route seeds through the whole workspace (`rmp.planning.ga_routes`), then uniform
        inflated = link_radius + GA_CLEARANCE_MARGIN
        kw: dict[str, Any] = dict(
            threshold=thr, eps=eps, obstacles=obstacles, link_radius=inflated, reliable=reliable, est_mode=est_mode
        )
        kw["fill_pre"] = lambda a, b, out: _fill_pre(m, estimator, a, b, thr, pc, out)
        if free:
            kw["z_range"] = (a_lo, a_hi)
        seeds = route_seeds(
            m, estimator, start, goal, n, max(1, int(ROUTE_SHARE * P)), rng, kin=kin, pc=pc, fo=fo, **kw
        )
        clear = _clear_segments(m, obstacles, inflated, s.path_step)
        wp = np.concatenate([initial_population(m, start, goal, n, P - len(seeds), rng, clear), seeds])
    else:
        wp = initial_population(m, start, goal, n, P, rng)
    icn = nominal_icn(m, wp.reshape(-1, 3)).reshape(P, n + 2)
    if reliable and not path_mode:
        pb = p_bar_f(estimator, wp.reshape(-1, 3), icn.ravel(), reliable_cicn).reshape(P, n + 2)
    else:
        pb = np.zeros((P, n + 2))  # C_unreliable does not use P_bar_F; path mode keeps it per segment
    # path-mode buffers: per-segment sums, and P_bar_F of segment samples for estimators called from Python
    cap = segment_capacity(m, start, goal, s.path_step, a_hi - a_lo if free else None) if path_mode else 1
    n_seg = n + 1 if path_mode else 1
    seg = np.zeros((P, n_seg, N_SEG))
    child_seg, dirty = np.zeros((2, n_seg, N_SEG)), np.zeros((2, n_seg), np.bool_)
    callback_path = path_mode and reliable and est_mode != EST_INLINE
    pre = np.zeros((2, n_seg, cap if callback_path else 1))
    if path_mode:
        pre_all = np.zeros((P, n_seg, cap if callback_path else 1))
        if callback_path:
            for i in range(P):
                _fill_pre(m, estimator, wp[i, :-1], wp[i, 1:], thr, pc, pre_all[i])
        all_segments(wp, kin, pc, reliable, est_mode, fo, pre_all, seg)
        cost = np.array([cost_path(wp[i], seg[i], reliable, lam, s.nu1, s.nu2, m_diag) for i in range(P)])
    else:
        cost = costs(wp, icn, pb, reliable, threshold, lam, s.nu1, s.nu2, m_diag)
    ga = (
        float(s.p_mutation),
        1.0 if s.mutation_draw == "waypoint" else 0.0,
        s.mutation_std_for(turns or free),
        float(reliable),
        float(threshold),
        float(lam),
        float(s.nu1),
        float(s.nu2),
        m_diag,
        a_lo,
        a_hi,
    )
    child_wp, child_icn, child_pb = np.empty((2, n + 2, 3)), np.empty((2, n + 2)), np.empty((2, n + 2))
    pending = np.zeros((2, n + 2), np.bool_)

    def means(b: int) -> tuple[float, float]:
        """Mean ICN and P_bar_F (eq. 6) of individual b: along the path (path mode) or at the waypoints."""
        if not path_mode:
            return float(icn[b].mean()), float(p_bar_f(estimator, wp[b], icn[b], cicn).mean())
        from rmp.paths.sample import sample_path

        sm = sample_path(m, wp[b], step=s.path_step, max_dicn=1.0)
        p = p_bar_f(estimator, sm.poses, sm.icn, cicn)
        return float(np.trapezoid(sm.icn, sm.s) / sm.length), float(np.trapezoid(p, sm.s) / sm.length)

    def best_report(b: int) -> Progress:
        mi, mp = means(b)
        return Progress(int(st[G]), float(cost[b]), wp[b].copy(), mi, mp)

    history = np.empty(s.max_generations)
    best = int(np.argmax(cost))
    st = np.array([0.0, cost[best], best, 0.0])  # generation, best cost, best index, last improvement
    stall = max(1, int(round(s.stall_fraction * s.max_generations)))
    chunk = max(1, report_every) if on_progress is not None else 500
    stopped_by: StoppedBy = "max_generations"
    resume = False
    while True:
        if cancel is not None and cancel.is_set():
            stopped_by = "cancelled"
            break
        g_end = min((int(st[G]) // chunk + 1) * chunk, s.max_generations)
        code = evolve(
            wp,
            icn,
            pb,
            cost,
            st,
            history,
            rng,
            g_end,
            stall,
            resume,
            ga,
            kin,
            est_mode,
            fo,
            child_wp,
            child_icn,
            child_pb,
            pending,
            pc,
            seg,
            child_seg,
            dirty,
            pre,
        )
        resume = False
        if code == NEED_P_F:  # estimator without a compiled kernel: evaluate the new waypoints here
            idx = np.nonzero(pending)
            child_pb[idx] = p_bar_f(estimator, child_wp[idx], child_icn[idx], reliable_cicn)
            resume = True
            continue
        if code == NEED_SEG_P_F:  # the same for the samples of the new segments (path mode)
            for w, k in zip(*np.nonzero(dirty)):
                _fill_pre(m, estimator, child_wp[w, k : k + 1], child_wp[w, k + 1 : k + 2], thr, pc, pre[w, k : k + 1])
            resume = True
            continue
        if code == STALLED:
            stopped_by = "stall"
            break
        if on_progress is not None and int(st[G]) % report_every == 0:
            on_progress(best_report(int(st[BEST])))
        if st[G] >= s.max_generations:
            break
    g = int(st[G])
    best = int(np.argmax(cost))
    check: dict[str, Any] = dict(
        cicn=cicn,
        threshold=thr,
        threshold_name=label,
        max_p_f=eps,
        n_samples=None,
        obstacles=obstacles,
        link_radius=link_radius,
    )
    report = check_path_of(m, wp[best], estimator, **check)
    if path_mode and not report.feasible:  # the best individual that passes the exact whole-path check
        for b in np.argsort(-cost, kind="stable")[1:]:
            r = check_path_of(m, wp[b], estimator, **check)
            if r.feasible:
                best, report = int(b), r
                break
    if on_progress is not None:
        on_progress(best_report(best))
    p6 = p_bar_f(estimator, wp[best], icn[best], cicn)
    p7 = p_bar_f(estimator, wp[best], icn[best], rc_curve.at(wp[best][:, 2]))
    hist_g, hist = compact_history(np.arange(1, g + 1), history[:g])
    del history
    return PlanResult(
        strategy=strategy,
        seed=seed,
        waypoints=wp[best].copy(),
        icn=icn[best].copy(),
        p_f=p6,
        p_f_reliable=p7,
        cost=float(cost[best]),
        generations=g,
        stopped_by=stopped_by,
        history=hist,
        history_generations=hist_g,
        cicn=cicn,
        reliable_cicns=rc_curve,
        estimator=estimator.name,
        elapsed_s=time.perf_counter() - t0,
        settings=s,
        population=wp.copy(),
        icn_threshold=thr,
        max_p_f=eps,
        path=report,
        warnings=warnings,
        obstacles=obstacles,
        link_radius=link_radius if obstacles else None,
        metric=arch_of(m).metric,  # a Delta's lengths are Euclidean, as the graph planner's
    )
