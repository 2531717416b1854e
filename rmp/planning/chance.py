"""A chance constraint on the whole motion: P_F(path) <= EPS_PATH, held by its upper 95 % bound.

The per-point constraint P_bar_F <= EPS (``--max-p-f``) bounds each point's failure probability; P_F(path),
the fraction of manufactured robots that fail anywhere along the motion, can be larger (failures at
different points add up). `plan_with_path_bound` plans with a per-point EPS, measures P_F(path) of the plan by
path Monte Carlo (`rmp.paths.check.check_path`, common random numbers: one seeded robot draw shared by every point
and by every replan), and takes the upper end of its exact binomial 95 % interval (`rmp.reliability.intervals`). While
that bound exceeds EPS_PATH, EPS is tightened: first by factors of 10, then by bisection in log EPS between
the loosest EPS that failed and the tightest that held, at most `max_replans` plans in all. The plan returned
is the one with the loosest EPS whose bound holds (usually the shortest); when none holds,
`PathBoundNotMet` says so in one line with the best P_F(path) found.

Samples: n_s = max(40,000, 20 / EPS_PATH) robots (capped at 2 * 10^6), so that the bound can hold with a
handful of failed robots (at EPS_PATH = 3e-4: 66,667 robots, up to 10 failures).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from rmp.errors import InvalidParameter, InvalidTask
from rmp.paths.check import check_path_of
from rmp.reliability.constants import DEFAULT_SAMPLES
from rmp.reliability.intervals import clopper_pearson, count_of, fmt_p

if TYPE_CHECKING:
    from rmp.planning.result import PlanResult

MAX_PATH_SAMPLES = 2_000_000
MAX_REPLANS = 8
EPS_FLOOR = 1e-9  # the tightest per-point EPS tried


class PathBoundNotMet(InvalidTask):
    """No plan found whose P_F(path) upper 95 % bound is <= EPS_PATH."""


def smallest_shown(n_samples: int) -> float:
    """The smallest P_F(path) bound that n_samples robots can show: the upper 95 % bound of zero failures."""
    return float(clopper_pearson(0, n_samples)[1])


def check_max_p_f_path(v: float, n_samples: int = MAX_PATH_SAMPLES, name: str = "--max-p-f-path") -> float:
    """EPS_PATH as a float; InvalidParameter, at once, unless it lies in (0, 1) and n_samples robots (at most
    MAX_PATH_SAMPLES, what the path Monte Carlo draws) can show it: a bound below `smallest_shown` never holds."""
    v = float(v)
    if not (math.isfinite(v) and 0.0 < v < 1.0):
        raise InvalidParameter(f"{name} must lie in (0, 1), got {v:g}")
    low = smallest_shown(n_samples)
    if v < low:
        raise InvalidParameter(
            f"{name} {v:g} cannot be shown: even zero failures among {n_samples:,} robots give an upper 95 % "
            f"bound of {low:.3g}; the smallest target that can be shown is {low:.3g}"
        )
    return v


def path_samples(max_p_f_path: float) -> int:
    """n_s of the path Monte Carlo for the bound EPS_PATH (module docstring)."""
    return int(min(MAX_PATH_SAMPLES, max(DEFAULT_SAMPLES, math.ceil(20.0 / max_p_f_path))))


@dataclass
class PathBoundResult:
    """The plan that met the bound (or the best one tried), and every try."""

    result: PlanResult
    max_p_f_path: float
    eps: float
    p_f_path: float
    ci95: list[float]
    n_samples: int
    seed: int
    met: bool
    tries: list[dict] = field(default_factory=list)

    def to_dict(self) -> dict:
        """The plan JSON's keys (beside the plan's own)."""
        return {
            "max_p_f_path": self.max_p_f_path,
            "p_f_path": self.p_f_path,
            "p_f_path_ci95": self.ci95,
            "p_f_path_eps": self.eps,
            "p_f_path_samples": self.n_samples,
            "p_f_path_seed": self.seed,
            "p_f_path_met": self.met,
            "p_f_path_tries": self.tries,
        }


def plan_with_path_bound(
    plan: Callable[[float], PlanResult],
    m,
    estimator,
    *,
    uncertainty,
    cicn: float,
    max_p_f_path: float,
    eps0: float,
    seed: int = 0,
    max_replans: int = MAX_REPLANS,
    n_samples: int | None = None,
) -> PathBoundResult:
    """Plan with per-point EPS (``plan(eps)`` -> PlanResult, raising InvalidTask when no plan exists) until the
    upper 95 % bound of P_F(path) is <= max_p_f_path; see the module docstring."""
    n = n_samples or path_samples(check_max_p_f_path(max_p_f_path))
    max_p_f_path = check_max_p_f_path(max_p_f_path, n, name="max P_F(path)")
    tries: list[dict] = []
    measured: list[tuple[float, PlanResult, float, list[float]]] = []  # (eps, result, p, ci) of every plan made

    def attempt(eps: float) -> bool | None:
        """True: the bound holds; False: it does not; None: no plan at this EPS."""
        try:
            res = plan(eps)
        except InvalidTask as exc:  # not connected, or an endpoint above EPS
            tries.append({"eps": eps, "plan": False, "reason": str(exc)})
            return None
        assert res.path is not None  # every planner checks the path it returns
        if not res.feasible:
            tries.append({"eps": eps, "plan": False, "reason": "; ".join(res.path.violations())})
            return None
        rep = check_path_of(
            m,
            res.waypoints,
            estimator,
            uncertainty=uncertainty,
            cicn=cicn,
            threshold=res.icn_threshold,
            threshold_name=res.path.threshold_name,
            max_p_f=eps,
            n_samples=n,
            seed=seed,
        )
        assert rep.mc is not None  # n_samples = n: the path Monte Carlo ran
        p = rep.mc.p_f_path
        ci = clopper_pearson(count_of(p, n), n).tolist()
        tries.append({"eps": eps, "plan": True, "length_m": res.path_length, "p_f_path": p, "p_f_path_ci95": ci})
        measured.append((eps, res, p, ci))
        return ci[1] <= max_p_f_path

    hi_fail, lo_ok = None, None  # the loosest EPS whose bound failed, the loosest EPS whose bound held
    eps = eps0
    while len(tries) < max_replans and eps >= EPS_FLOOR:
        ok = attempt(eps)
        if ok:
            lo_ok = eps
            break
        if ok is None:  # no plan: tighter EPS will not help
            break
        hi_fail = eps
        eps /= 10.0
    if lo_ok is not None and hi_fail is not None:  # bisection in log EPS between them
        while len(tries) < max_replans and hi_fail / lo_ok > 1.5:
            mid = math.sqrt(hi_fail * lo_ok)
            ok = attempt(mid)
            if ok:
                lo_ok = mid
            else:
                hi_fail = mid
    if not measured:
        raise PathBoundNotMet(
            f"no plan for P_F(path) <= {max_p_f_path:g}: {tries[-1]['reason']}"
            if tries
            else f"no plan for P_F(path) <= {max_p_f_path:g}"
        )
    if lo_ok is None:
        eps, res, p, ci = min(measured, key=lambda t: t[3][1])
        raise PathBoundNotMet(
            f"no plan meets P_F(path) <= {max_p_f_path:g} (upper 95 % bound, n_s = {n:,}): the best "
            f"found is {fmt_p(p, ci)} at per-point EPS {eps:.3g} after {len(tries)} plans"
        )
    eps, res, p, ci = next(t for t in measured if t[0] == lo_ok)
    return PathBoundResult(
        result=res,
        max_p_f_path=max_p_f_path,
        eps=eps,
        p_f_path=p,
        ci95=ci,
        n_samples=n,
        seed=seed,
        met=True,
        tries=tries,
    )
