"""Subset simulation (Au and Beck 2001) of P_F = P(g(Z) <= 0), Z standard normal in R^d.

One run: N vectors are drawn; the p0 N with the lowest margin g seed N / (p0 N) - 1 steps each of a
component-wise modified Metropolis chain (Au and Beck's MMA: a Gaussian step per coordinate accepted by the
ratio of standard-normal densities, the whole candidate kept only if it stays in {g <= b_k}); the next level
b_{k+1} is the p0 quantile of the N states. The run ends at the first level whose p0 quantile is <= 0:
P_F = p0^k * (fraction of that level's states with g <= 0).

Disconnected failure regions (one near each singular locus): every level keeps p0 N seeds, so each region
keeps seeds in proportion to its share of the conditional probability and its chains stay in it; a region is
lost only if its share at some level falls below about 1 / (p0 N). Several independent runs (different seeds)
make such a loss visible as spread between them.

`subset_p_f` repeats independent runs until the coefficient of variation of their mean, estimated from the
runs' own spread, is at most the target: cov = sd(p_r) / (sqrt(R) mean(p_r)). The 95 % interval is
mean +- t(0.975, R - 1) * sd / sqrt(R), its lower end kept > 0 by the log-normal interval of the same cov when
the t interval would reach 0. When no run reaches failure within MAX_LEVELS levels, P_F is reported as 0 with
the interval [0, p0^MAX_LEVELS] (1e-14): below what subset simulation resolves here. The runs share nothing, so that
spread is honest about every source of error (the chains' correlation and the seeds' share of each region included).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.stats import t as student_t

from rmp.arch import nominal_icn
from rmp.arch.poses import as_poses
from rmp.errors import InvalidParameter
from rmp.io.robot import Robot
from rmp.reliability.limit_state import limit_state

P0 = 0.1
N_PER_LEVEL = 1000
MIN_RUNS = 10
MAX_CALLS = 2_000_000
MAX_LEVELS = 14  # p0^14 = 1e-14: below this P_F is reported as the last level's estimate


def check_target_cov(c: float) -> float:
    c = float(c)
    if not (math.isfinite(c) and 0.0 < c < 1.0):
        raise InvalidParameter(f"--target-cov must lie in (0, 1), got {c:g}")
    return c


@dataclass(frozen=True)
class RunResult:
    """One subset-simulation run: its estimate, limit-state calls and the levels b_k it passed."""

    p_f: float
    n_calls: int
    levels: list[float]
    failures: np.ndarray  # (F, d) the last level's states in the failure set (where each region is seen)


def subset_run(
    g: Callable[[np.ndarray], np.ndarray],
    dim: int,
    rng: np.random.Generator,
    *,
    n: int = N_PER_LEVEL,
    p0: float = P0,
    step: float = 1.0,
) -> RunResult:
    """One run of subset simulation on g (vectorized: (S, dim) -> (S,)); see the module docstring."""
    n_seeds = int(round(p0 * n))
    if n_seeds < 1 or n % n_seeds:
        raise InvalidParameter(f"subset simulation needs p0 * N a whole divisor of N, got p0 = {p0}, N = {n}")
    length = n // n_seeds
    z = rng.standard_normal((n, dim))
    y = g(z)
    calls, levels, p = n, [], 1.0
    for _ in range(MAX_LEVELS):
        order = np.argsort(y, kind="stable")
        b = 0.5 * (y[order[n_seeds - 1]] + y[order[n_seeds]])
        if b <= 0.0:
            break
        levels.append(float(b))
        p *= p0
        x, gx = z[order[:n_seeds]].copy(), y[order[:n_seeds]].copy()
        zs, ys = [x.copy()], [gx.copy()]
        for _ in range(length - 1):
            cand = x + step * rng.standard_normal(x.shape)
            # per coordinate: accept the move with probability min(1, phi(cand) / phi(x))
            keep = np.log(rng.random(x.shape)) < 0.5 * (x * x - cand * cand)
            cand = np.where(keep, cand, x)
            gc = g(cand)
            calls += len(cand)
            inside = gc <= b
            x = np.where(inside[:, None], cand, x)
            gx = np.where(inside, gc, gx)
            zs.append(x.copy())
            ys.append(gx.copy())
        z, y = np.concatenate(zs), np.concatenate(ys)
    return RunResult(p_f=float(p * np.mean(y <= 0.0)), n_calls=int(calls), levels=levels, failures=z[y <= 0.0])


@dataclass(frozen=True)
class SubsetResult:
    """P_F by repeated subset simulation. `to_dict` gives the JSON keys of ``rmp evaluate --method subset``."""

    p_f: float
    cov: float
    n_calls: int
    p_f_ci95: tuple[float, float]
    n_runs: int
    n_per_level: int
    p0: float
    seed: int
    target_cov: float
    elapsed_s: float
    runs: list[float] = field(repr=False, default_factory=list)
    levels: int = 0  # median number of intermediate levels of the runs

    @property
    def se(self) -> float:
        return self.cov * self.p_f

    @property
    def target_reached(self) -> bool:
        """Whether the runs reached the target CoV; False where they stopped at the call budget (MAX_CALLS)
        first, or saw no failure at all."""
        return bool(math.isfinite(self.cov) and self.cov <= self.target_cov)

    def to_dict(self) -> dict:
        return {
            "p_f": self.p_f,
            "cov": self.cov if math.isfinite(self.cov) else None,
            "n_calls": self.n_calls,
            "p_f_ci95": list(self.p_f_ci95),
            "ci95_method": "mean of independent runs +- t(0.975, runs - 1) * their standard error "
            "(log-normal lower end where that would reach 0)",
            "n_runs": self.n_runs,
            "n_per_level": self.n_per_level,
            "p0": self.p0,
            "seed": self.seed,
            "target_cov": self.target_cov,
            "target_reached": self.target_reached,
            "levels": self.levels,
            "elapsed_s": self.elapsed_s,
        }


def _interval(mean: float, sd: float, r: int, p0: float) -> tuple[float, float]:
    if mean <= 0.0:  # no run reached failure within MAX_LEVELS levels: below what the runs resolve
        return 0.0, p0**MAX_LEVELS
    se = sd / math.sqrt(r)
    q = float(student_t.ppf(0.975, r - 1))
    lo, hi = mean - q * se, mean + q * se
    if lo <= 0.0:
        s = math.sqrt(math.log1p((se / mean) ** 2))
        lo = mean * math.exp(-q * s)
    return lo, hi


def subset_p_f(
    g: Callable[[np.ndarray], np.ndarray],
    dim: int,
    *,
    target_cov: float = 0.1,
    seed: int = 0,
    n_per_level: int = N_PER_LEVEL,
    p0: float = P0,
    min_runs: int = MIN_RUNS,
    max_calls: int = MAX_CALLS,
) -> SubsetResult:
    """Independent subset-simulation runs until cov <= target_cov (at least `min_runs`, at most `max_calls`
    limit-state calls in all); see the module docstring. Seeded: the same seed gives the same answer."""
    target_cov = check_target_cov(target_cov)
    if min_runs < 2:
        raise InvalidParameter(f"subset simulation needs at least 2 runs to estimate its spread, got {min_runs}")
    t0 = time.perf_counter()
    rngs = np.random.default_rng(seed)
    runs: list[RunResult] = []
    while True:
        runs.append(subset_run(g, dim, np.random.default_rng(rngs.integers(2**63)), n=n_per_level, p0=p0))
        ps = np.array([r.p_f for r in runs])
        calls = sum(r.n_calls for r in runs)
        if len(runs) >= min_runs:
            mean, sd = float(ps.mean()), float(ps.std(ddof=1))
            cov = sd / (math.sqrt(len(ps)) * mean) if mean > 0 else math.inf
            per_run = calls / len(runs)
            if cov <= target_cov or calls + per_run > max_calls or mean == 0.0:
                break
    return SubsetResult(
        p_f=mean,
        cov=cov,
        n_calls=int(calls),
        p_f_ci95=_interval(mean, sd, len(ps), p0),
        n_runs=len(runs),
        n_per_level=n_per_level,
        p0=p0,
        seed=int(seed),
        target_cov=target_cov,
        elapsed_s=time.perf_counter() - t0,
        runs=ps.tolist(),
        levels=int(np.median([len(r.levels) for r in runs])),
    )


def subset_simulation(
    robot: Robot, pose: ArrayLike, *, target_cov: float = 0.1, seed: int = 0, cicn: float | None = None
) -> SubsetResult:
    """P_F of one pose by subset simulation (`rmp evaluate --method subset`): for small probabilities that
    plain Monte Carlo cannot resolve (1e-6 and below) at a few thousand ICN evaluations per decade.

    Args:
        robot: the robot (`rmp.load_robot`); its architecture must have a standard-normal uncertainty model.
        pose: (3,) [m, m, rad].
        target_cov: stop when the estimate's coefficient of variation is at most this.
        seed: the same seed gives the same answer.
        cicn: an explicit CICN instead of the robot's.

    Returns:
        `SubsetResult`: `p_f`, `p_f_ci95`, `cov`; eq. (6) first: P_F = 1 where the nominal ICN <= CICN.
    """
    c = robot.cicn if cicn is None else cicn
    p = as_poses(pose, name="pose")
    if p.shape[0] != 1:
        raise InvalidParameter(f"subset_simulation takes one pose (3,), got {p.shape[0]} poses")
    if float(nominal_icn(robot.manipulator, p)[0]) <= c:
        return SubsetResult(
            p_f=1.0,
            cov=0.0,
            n_calls=0,
            p_f_ci95=(1.0, 1.0),
            n_runs=0,
            n_per_level=N_PER_LEVEL,
            p0=P0,
            seed=int(seed),
            target_cov=float(target_cov),
            elapsed_s=0.0,
        )
    g = limit_state(robot.manipulator, p, uncertainty=robot.uncertainty, cicn=c)
    return subset_p_f(g, g.dim, target_cov=target_cov, seed=seed)
