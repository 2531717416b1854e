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
- Alg. 3's "until both adjacent segments are valid" draws candidates in batches of 32 and takes
  the first valid one: the same distribution as drawing one at a time.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import asdict, dataclass, field
from typing import Callable, Literal

import numpy as np

from rmp.errors import InvalidParameter, InvalidTask
from rmp.estimators import check_alpha, p_bar_f
from rmp.kernels import icn_samples_numba
from rmp.manipulator import Manipulator, as_poses
from rmp.maps import reach_radius
from rmp.planner.costs import M_DIAG, cost_reliable, cost_unreliable
from rmp.planner.hit_or_miss import segments_valid

Strategy = Literal["reliable", "unreliable"]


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
    var_alpha: float = 0.0
    nu1: float = 10.0
    nu2: float = 5.0
    lambda_u: float = 0.1
    lambda_r: float = 0.002
    m_diag: tuple[float, float, float] = M_DIAG
    mutation_draw: Literal["waypoint", "individual"] = "waypoint"
    variance_is_std: bool = False

    def __post_init__(self) -> None:
        checks = [
            (self.population >= 4 and int(self.population) == self.population, "population must be an integer >= 4"),
            (self.waypoints >= 2 and int(self.waypoints) == self.waypoints, "waypoints must be an integer >= 2"),
            (0.0 <= self.p_mutation <= 1.0, "p_mutation must lie in [0, 1]"),
            (self.max_generations >= 1 and int(self.max_generations) == self.max_generations,
             "max_generations must be an integer >= 1"),
            (0.0 < self.stall_fraction <= 1.0, "stall_fraction must lie in (0, 1]"),
            (self.var_x > 0 and self.var_y > 0 and self.var_alpha >= 0, "mutation variances must be > 0 (alpha: >= 0)"),
            (self.nu1 > 1 and self.nu2 >= 0, "penalties need nu1 > 1 and nu2 >= 0"),
            (self.lambda_u > 0 and self.lambda_r > 0, "lambda_u and lambda_r must be > 0"),
            (self.mutation_draw in ("waypoint", "individual"), "mutation_draw must be waypoint or individual"),
        ]
        for ok, msg in checks:
            if not ok:
                raise InvalidParameter(f"{msg}: got {asdict(self)}")

    @property
    def mutation_std(self) -> np.ndarray:
        v = np.array([self.var_x, self.var_y, self.var_alpha])
        return v if self.variance_is_std else np.sqrt(v)


@dataclass(frozen=True)
class Progress:
    """What the planner reports while it runs."""

    generation: int
    best_cost: float
    best_waypoints: np.ndarray
    mean_icn: float
    mean_p_f: float


@dataclass
class PlanResult:
    """A finished (or stopped) plan; per-point arrays have n_wp + 2 rows including start and goal."""

    strategy: Strategy
    seed: int
    waypoints: np.ndarray
    icn: np.ndarray
    p_f: np.ndarray
    p_f_reliable: np.ndarray
    cost: float
    generations: int
    stopped_by: Literal["max_generations", "stall", "cancelled"]
    history: np.ndarray
    cicn: float
    reliable_cicn: float
    estimator: str
    elapsed_s: float
    settings: GASettings = field(default_factory=GASettings)

    @property
    def mean_icn(self) -> float:
        return float(self.icn.mean())

    @property
    def mean_p_f(self) -> float:
        return float(self.p_f.mean())

    @property
    def path_length(self) -> float:
        return float(np.linalg.norm(np.diff(self.waypoints[:, :2], axis=0), axis=1).sum())

    def to_dict(self) -> dict:
        return {"strategy": self.strategy, "seed": self.seed, "start": self.waypoints[0].tolist(),
                "goal": self.waypoints[-1].tolist(), "waypoints": self.waypoints.tolist(), "icn": self.icn.tolist(),
                "p_f": self.p_f.tolist(), "p_f_reliable": self.p_f_reliable.tolist(), "estimator": self.estimator,
                "mean_icn": self.mean_icn, "mean_p_f": self.mean_p_f, "cost": self.cost,
                "generations": self.generations, "stopped_by": self.stopped_by, "history": self.history.tolist(),
                "cicn": self.cicn, "reliable_cicn": self.reliable_cicn, "elapsed_s": self.elapsed_s,
                "path_length_m": self.path_length, "settings": asdict(self.settings)}


class _Evaluator:
    """Nominal ICN and P_bar_F of new waypoints, and the strategy's cost of individuals."""

    def __init__(self, m, estimator, strategy, cicn, reliable_cicn, s: GASettings):
        self.m, self.est, self.strategy, self.cicn, self.rcicn, self.s = m, estimator, strategy, cicn, reliable_cicn, s
        self._l1 = np.asarray(m.l1)[None]
        self._l2 = np.asarray(m.l2)[None]

    def icn(self, poses: np.ndarray) -> np.ndarray:
        return icn_samples_numba(self.m, poses, self._l1, self._l2)[:, 0]

    def pbar(self, poses: np.ndarray, icn: np.ndarray, threshold: float) -> np.ndarray:
        return p_bar_f(self.est, poses, icn, threshold)

    def point_pbar(self, poses: np.ndarray, icn: np.ndarray) -> np.ndarray:
        """The P_bar_F the cost needs (eq. 7 for the reliable strategy; unused, zeros, for the unreliable)."""
        if self.strategy == "reliable":
            return self.pbar(poses, icn, self.rcicn)
        return np.zeros(len(icn))

    def cost(self, wp: np.ndarray, icn: np.ndarray, pb: np.ndarray) -> np.ndarray:
        s = self.s
        if self.strategy == "reliable":
            return cost_reliable(wp, icn, pb, reliable_cicn=self.rcicn, lambda_r=s.lambda_r, nu1=s.nu1, nu2=s.nu2,
                                 m_diag=s.m_diag)
        return cost_unreliable(wp, icn, cicn=self.cicn, lambda_u=s.lambda_u, nu1=s.nu1, nu2=s.nu2, m_diag=s.m_diag)


def validate_task(m: Manipulator, estimator, start, goal, strategy: Strategy, cicn: float,
                  reliable_cicn: float) -> tuple[np.ndarray, np.ndarray]:
    """Check a task; returns start, goal as (3,) arrays. Raises InvalidTask / InvalidParameter."""
    if strategy not in ("reliable", "unreliable"):
        raise InvalidParameter(f"strategy must be reliable or unreliable, got {strategy!r}")
    start, goal = as_poses(start, name="start")[0], as_poses(goal, name="goal")[0]
    if np.allclose(start, goal, atol=1e-12):
        raise InvalidTask(f"start and goal are the same pose {start.tolist()}")
    if abs(start[2] - goal[2]) > 1e-12:
        raise InvalidTask(f"planning is at constant alpha (as in the paper): start alpha {start[2]:.6g} != goal "
                          f"alpha {goal[2]:.6g}")
    check_alpha(estimator, np.array([start, goal]))
    ev = _Evaluator(m, estimator, strategy, cicn, reliable_cicn, GASettings())
    threshold = reliable_cicn if strategy == "reliable" else cicn
    label = "Reliable CICN" if strategy == "reliable" else "CICN"
    for name, p, v in (("start", start, ev.icn(start[None])[0]), ("goal", goal, ev.icn(goal[None])[0])):
        if v <= 0:
            raise InvalidTask(f"{name} {np.round(p, 6).tolist()} is outside the workspace")
        if v <= threshold:
            raise InvalidTask(f"{name} {np.round(p, 6).tolist()} has ICN {v:.4f} <= {label} {threshold:.4f}")
    return start, goal


def plan(m: Manipulator, estimator, start, goal, *, strategy: Strategy = "reliable", cicn: float = 0.1,
         reliable_cicn: float, settings: GASettings = GASettings(), seed: int = 0,
         on_progress: Callable[[Progress], None] | None = None, report_every: int = 50,
         cancel: threading.Event | None = None) -> PlanResult:
    """Plan a constant-alpha path from `start` to `goal` (each (x, y, alpha)) with the GA of Sec. 2.3.

    Args:
        estimator: P_F estimator (see `rmp.estimators`).
        reliable_cicn: the Reliable CICN for this alpha (eq. 7; `rmp.reliable_cicn.reliable_cicn_at`).
        on_progress: called every `report_every` generations and at the end.
        cancel: set it from another thread to stop; the best individual so far is returned.
    """
    t0 = time.perf_counter()
    s = settings
    start, goal = validate_task(m, estimator, start, goal, strategy, cicn, reliable_cicn)
    rng = np.random.default_rng(seed)
    ev = _Evaluator(m, estimator, strategy, cicn, reliable_cicn, s)
    n, P = s.waypoints, s.population
    alpha = start[2]
    std = s.mutation_std
    radius = reach_radius(m)

    def uniform_points(k: int) -> np.ndarray:
        """k points uniform over the workspace at this alpha (rejection from the bounding disk)."""
        out = []
        have = 0
        while have < k:
            r = radius * np.sqrt(rng.random(4 * k + 16))
            phi = rng.random(4 * k + 16) * 2 * math.pi
            c = np.column_stack([r * np.cos(phi), r * np.sin(phi), np.full(len(r), alpha)])
            c = c[ev.icn(c) > 0]
            out.append(c)
            have += len(c)
        return np.concatenate(out)[:k]

    # initial population (step 1): waypoints uniform over the workspace, every segment valid
    wp = np.empty((P, n + 2, 3))
    wp[:, 0], wp[:, -1] = start, goal
    todo = np.arange(P)
    for _ in range(10_000):
        if len(todo) == 0:
            break
        for k in range(1, n + 1):
            need = todo.copy()
            for _ in range(1000):
                if len(need) == 0:
                    break
                cand = uniform_points(len(need))
                ok = segments_valid(m, wp[need, k - 1], cand)
                if k == n:
                    ok &= segments_valid(m, cand, wp[need, -1])
                wp[need[ok], k] = cand[ok]
                need = need[~ok]
            if len(need):
                break  # these could not continue; restart them below
        full = segments_valid(m, wp[todo, :-1].reshape(-1, 3), wp[todo, 1:].reshape(-1, 3)).reshape(len(todo), -1)
        todo = todo[~full.all(1)]
    if len(todo):
        raise InvalidTask("could not build an initial population of valid paths for this task")

    icn = ev.icn(wp.reshape(-1, 3)).reshape(P, n + 2)
    pb = ev.point_pbar(wp.reshape(-1, 3), icn.ravel()).reshape(P, n + 2)
    cost = ev.cost(wp, icn, pb)

    def best_report(generation: int, b: int) -> Progress:
        p = ev.pbar(wp[b], icn[b], cicn)
        return Progress(generation, float(cost[b]), wp[b].copy(), float(icn[b].mean()), float(p.mean()))

    history = np.empty(s.max_generations)
    best = int(np.argmax(cost))
    best_cost = cost[best]
    last_improved = 0
    stall = max(1, int(round(s.stall_fraction * s.max_generations)))
    stopped_by = "max_generations"
    g = 0
    for g in range(1, s.max_generations + 1):
        if cancel is not None and cancel.is_set():
            stopped_by = "cancelled"
            g -= 1
            break
        # roulette-wheel selection of two distinct parents (eq. 15)
        cum = np.cumsum(cost)
        r1 = int(np.searchsorted(cum, rng.random() * cum[-1], side="right"))
        r2 = r1
        while r2 == r1:
            r2 = int(np.searchsorted(cum, rng.random() * cum[-1], side="right"))
        r1, r2 = min(r1, P - 1), min(r2, P - 1)
        # crossover (Alg. 2)
        child_wp = wp[[r1, r2]].copy()
        child_icn = icn[[r1, r2]].copy()
        child_pb = pb[[r1, r2]].copy()
        ncr = int(rng.integers(1, n))  # in [1, n_wp - 1]
        a = np.array([wp[r1, ncr], wp[r2, ncr]])
        b = np.array([wp[r2, ncr + 1], wp[r1, ncr + 1]])
        if segments_valid(m, a, b).all():
            for arr in (child_wp, child_icn, child_pb):
                arr[[0, 1], ncr + 1:] = arr[[1, 0], ncr + 1:]
        # mutation (Alg. 3, eqs. 16-17)
        if s.mutation_draw == "waypoint":
            hits = rng.random((2, n)) < s.p_mutation
        else:
            hits = np.repeat(rng.random((2, 1)) < s.p_mutation, n, axis=1)
        changed = []
        for w, k in zip(*np.nonzero(hits)):
            k = int(k) + 1
            prev, nxt = child_wp[w, k - 1], child_wp[w, k + 1]
            for _ in range(10_000):
                cand = child_wp[w, k] + std * rng.standard_normal((32, 3))
                ok = segments_valid(m, prev, cand) & segments_valid(m, cand, nxt)
                if ok.any():
                    child_wp[w, k] = cand[int(np.argmax(ok))]
                    changed.append((w, k))
                    break
        if changed:
            idx = tuple(np.array(changed).T)
            pts = child_wp[idx]
            child_icn[idx] = ev.icn(pts)
            child_pb[idx] = ev.point_pbar(pts, child_icn[idx])
        child_cost = ev.cost(child_wp, child_icn, child_pb)
        # the two new individuals replace the two worst
        worst = np.argpartition(cost, 1)[:2]
        wp[worst], icn[worst], pb[worst], cost[worst] = child_wp, child_icn, child_pb, child_cost
        b = int(np.argmax(cost))
        if cost[b] > best_cost:
            best_cost, best, last_improved = cost[b], b, g
        elif best in worst:  # the best was replaced by children (only if all are equal): follow the argmax
            best = b
        history[g - 1] = cost[best]
        if on_progress is not None and g % report_every == 0:
            on_progress(best_report(g, best))
        if g - last_improved >= stall:
            stopped_by = "stall"
            break
    best = int(np.argmax(cost))
    if on_progress is not None:
        on_progress(best_report(g, best))
    p6 = ev.pbar(wp[best], icn[best], cicn)
    p7 = ev.pbar(wp[best], icn[best], reliable_cicn)
    return PlanResult(strategy=strategy, seed=seed, waypoints=wp[best].copy(), icn=icn[best].copy(), p_f=p6,
                      p_f_reliable=p7, cost=float(cost[best]), generations=g, stopped_by=stopped_by,
                      history=history[:g].copy(), cicn=cicn, reliable_cicn=reliable_cicn, estimator=estimator.name,
                      elapsed_s=time.perf_counter() - t0, settings=s)
