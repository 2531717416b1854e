"""The statistics and the bisection of tolerance allocation (`rmp.reliability.tolerances`): the exact 95 %
Clopper-Pearson bound of a Monte Carlo count and the largest failure count it accepts, P_F(path) of one path on one
fixed draw of standard normals (`PathFailures`, common random numbers), and the bisection of the largest factor
whose count the bound accepts, evaluating only the robots between the bracket's ends (`bisect`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from rmp.arch import UncertaintyModel, arch_of
from rmp.errors import InvalidTask
from rmp.io.robot import Robot
from rmp.paths.sample import PathSamples
from rmp.reliability import intervals
from rmp.reliability.constants import check_samples

LEVEL = 0.95  # two-sided confidence of the interval whose upper end must meet EPS
RTOL = 1e-3  # the bisection stops when the bracket's ends differ by this relative amount
K_MAX = 1024.0  # the largest factor tried
K_MIN = 2.0**-20  # the smallest factor tried


def clopper_pearson(failures: int, n: int, level: float = LEVEL) -> tuple[float, float]:
    """`rmp.reliability.intervals.clopper_pearson` of one count, as floats (lo, hi)."""
    lo, hi = intervals.clopper_pearson(failures, n, level)
    return float(lo), float(hi)


def max_failures(eps: float, n: int, level: float = LEVEL) -> int:
    """The largest failure count c in n whose upper bound is <= eps; -1 when even 0 failures is above it."""
    if clopper_pearson(0, n, level)[1] > eps:
        return -1
    lo, hi = 0, n  # upper(lo) <= eps; find the last such c
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if clopper_pearson(mid, n, level)[1] <= eps:
            lo = mid
        else:
            hi = mid
    return lo if clopper_pearson(hi, n, level)[1] > eps else hi


def format_p_f(failures: int, n: int, level: float = LEVEL) -> str:
    """A Monte Carlo P_F as text (`rmp.reliability.intervals.fmt_p`): the estimate with its interval, zero failures
    as a bound."""
    return intervals.fmt_p(failures / n, clopper_pearson(failures, n, level))


@dataclass
class _Eval:
    """One Monte Carlo evaluation at factor t: which robots fail (S,), per-point P_F (K,) when every robot was
    evaluated (else None), and how many robots and points were evaluated."""

    t: float
    fail: np.ndarray
    per_point: np.ndarray | None
    robots: int
    points: int

    @property
    def failures(self) -> int:
        return int(self.fail.sum())


class PathFailures:
    """P_F(path) of one path for a family of uncertainty models, on one fixed draw of standard normals."""

    def __init__(self, robot: Robot, samples: PathSamples, n_samples: int, seed: int) -> None:
        self.robot, self.samples, self.arch = robot, samples, arch_of(robot.manipulator)
        self.z = self.arch.draw_normals(robot.uncertainty, check_samples(n_samples), seed)
        self.evaluations = 0

    def at(self, u: UncertaintyModel, t: float, rows: np.ndarray | None = None, poses: slice | None = None) -> _Eval:
        """Which robots (all, or `rows`) fail at any point (all, or the slice `poses`) at uncertainty u."""
        z = self.z if rows is None else self.z[rows]
        sm, m = self.samples, self.robot.manipulator
        sl = slice(None) if poses is None else poses
        smp = self.arch.robots_from_normals(m, u, z)
        fail, per_point, n_eval = self.arch.path_failures(
            m, sm.poses[sl], sm.icn[sl], smp, u, float(self.robot.cicn), False
        )
        self.evaluations += 1
        if rows is not None:
            return _Eval(t, fail, None, len(rows), n_eval)
        return _Eval(t, fail, per_point, len(z), n_eval)


@dataclass
class Bisection:
    """The bracket [lo, hi] of factors (lo meets the bound, hi does not), both evaluated with every robot."""

    lo: _Eval
    hi: _Eval | None  # None: the bound holds up to K_MAX
    steps: list[dict] = field(default_factory=list)
    crn_mismatches: int = 0


def bisect(
    pf: PathFailures,
    u_of: Callable[[float], UncertaintyModel],
    c_max: int,
    t0: float = 1.0,
    rtol: float = RTOL,
    on_step: Callable[[int, float, int], None] | None = None,
) -> Bisection:
    """Largest t with at most c_max failures on the drawn robots at u_of(t) (see the module docstring)."""
    steps: list[dict] = []

    def full(t: float) -> _Eval:
        e = pf.at(u_of(t), t)
        steps.append({"k": t, "failures": e.failures, "robots": e.robots, "points": e.points})
        if on_step:
            on_step(len(steps), t, e.failures)
        return e

    e = full(t0)
    lo = hi = None
    if e.failures <= c_max:
        lo = e
        while lo.t < K_MAX:
            e = full(min(2 * lo.t, K_MAX))
            if e.failures > c_max:
                hi = e
                break
            lo = e
        if hi is None:
            return Bisection(lo, None, steps)
    else:
        hi = e
        while hi.t > K_MIN:
            e = full(hi.t / 2)
            if e.failures <= c_max:
                lo = e
                break
            hi = e
        if lo is None:
            raise InvalidTask(
                f"P_F(path) stays above the bound even at every sigma x {K_MIN:.3g}: the path's nominal "
                "margin above CICN is too small to allocate"
            )
    mismatches = 0
    while True:
        f_lo, f_hi, t_lo, t_hi = lo.fail, hi.fail, lo.t, hi.t
        while t_hi / t_lo > 1 + rtol:
            t = math.sqrt(t_lo * t_hi)
            rows = np.nonzero(f_hi & ~f_lo)[0]
            f = f_lo.copy()
            if len(rows):
                f[rows] = pf.at(u_of(t), t, rows).fail
            c = int(f.sum())
            steps.append({"k": t, "failures": c, "robots": len(rows), "points": None})
            if on_step:
                on_step(len(steps), t, c)
            if c <= c_max:
                f_lo, t_lo = f, t
            else:
                f_hi, t_hi = f, t
        if t_lo == lo.t and t_hi == hi.t:
            break
        # both ends again, with every robot: the counts reported are full evaluations
        if t_lo != lo.t:
            e = full(t_lo)
            mismatches += int((e.fail != f_lo).sum())
            if e.failures > c_max:
                hi = e
                continue
            lo = e
        if t_hi != hi.t:
            e = full(t_hi)
            mismatches += int((e.fail != f_hi).sum())
            if e.failures <= c_max:
                lo = e
                continue
            hi = e
        break
    return Bisection(lo, hi, steps, mismatches)
