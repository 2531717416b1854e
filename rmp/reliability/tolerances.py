"""Tolerance allocation for a motion: how tight must the robot be built for this path to stay reliable?

The planner's question reversed. Given a path and a target EPS on P_F(path) (the fraction of manufactured
robots that fail somewhere along the whole motion, `rmp.paths.check`), find the largest common factor k on every
standard deviation of the robot file such that P_F(path) at sigma * k still meets EPS:

- *Held by a bound.* k is accepted when the upper end of the two-sided 95 % Clopper-Pearson interval of the
  Monte Carlo count is <= EPS (`rmp.reliability.tolerance_search.clopper_pearson`), so "meets EPS" is a statement
  at 95 %, not a point estimate. Zero failures in n robots are reported as that bound ("< 9.2e-05 (95 %)"), never
  as 0.
- *Common random numbers.* The standard-normal errors of the n robots are drawn once
  (`Architecture.draw_normals`) and multiplied by k * sigma at every k (`robots_from_normals` at
  ``u.scaled(k)``), so the count is a step function of k on one fixed sample and the bisection is on that sample.
- *Reuse across the bisection.* A drawn robot's errors grow along a ray as k grows, so a robot that fails at the
  lower end of the bracket is taken to fail above it and one that survives the upper end to survive below it; a
  bisection step evaluates only the robots between (typically a few dozen), over the points the path Monte
  Carlo's screening keeps (`Architecture.path_failures`). That monotonicity is an assumption (ICN along the ray
  need not be monotone), so both ends of the final bracket are evaluated again with every robot; when that
  disagrees with the bracket, the bisection resumes from the ends so verified. Every reported count is a full
  evaluation; `crn_mismatches` counts the robots whose failure was not monotone between the ends.
- *Where it is decided.* The decisive stretch is the run of path samples around the largest per-point P_F at
  sigma * k whose P_F stays >= 10 % of that maximum; `share_of_failures` is the fraction of the failing robots
  that fail on it.
- *Contributions* (`method` in the result): the first-order variance shares of the ICN margin over the decisive
  stretch: at each of its points the ICN change for +/- one allocated sigma of every error coordinate (central
  differences, as the first-order estimator's delta method), squared and summed per tolerance parameter,
  normalized to 1 per point and averaged with the points' P_F as weights.
- *Per-parameter allocation* (optional): cost ~ sum_j 1 / sigma_j under the first-order model of the margin
  variance sum_j G_j sigma_j^2 (G_j: squared ICN sensitivity per metre of sigma_j on the stretch) is least for
  sigma_j ~ G_j^(-1/3) (Lagrange); that shape's common factor is then bisected by the same Monte Carlo, so EPS
  holds exactly as for the common factor, and the saving is reported against it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rmp.arch import UncertaintyModel
from rmp.arch.poses import fmt_pose
from rmp.errors import InvalidParameter, InvalidTask
from rmp.io.robot import Robot
from rmp.paths.sample import DEFAULT_STEP, PathSamples, sample_path
from rmp.reliability.constants import check_samples
from rmp.reliability.tolerance_search import (
    RTOL,
    Bisection,
    PathFailures,
    _Eval,
    bisect,
    clopper_pearson,
    format_p_f,
    max_failures,
)

STRETCH_LEVEL = 0.1  # the decisive stretch: per-point P_F >= this fraction of its maximum
METHOD = (
    "first-order variance shares of the ICN margin over the decisive stretch: per point, the squared ICN "
    "change for +/- one allocated sigma of each error coordinate (central differences), summed per "
    "parameter, normalized to 1 and averaged with the points' P_F at sigma * k as weights"
)


def decisive_stretch(pf: PathFailures, ev: _Eval, u: UncertaintyModel) -> dict[str, Any] | None:
    """The run of samples around the largest per-point P_F of a full evaluation (>= STRETCH_LEVEL of it), with
    where it is, its minimum nominal ICN and the share of the failing robots that fail on it; None without
    failures. u: the uncertainty model `ev` was evaluated at."""
    p = ev.per_point
    if p is None or ev.failures == 0:
        return None
    i = int(np.argmax(p))
    ok = p >= STRETCH_LEVEL * p[i]
    a, b = i, i
    while a > 0 and ok[a - 1]:
        a -= 1
    while b < len(p) - 1 and ok[b + 1]:
        b += 1
    sm = pf.samples
    j = a + int(np.argmin(sm.icn[a : b + 1]))
    rows = np.nonzero(ev.fail)[0]
    inside = pf.at(u, ev.t, rows, slice(a, b + 1))
    return {
        "s_from_m": float(sm.s[a]),
        "s_to_m": float(sm.s[b]),
        "n_points": b - a + 1,
        "max_p_f_point": float(p[i]),
        "max_p_f_at": [float(v) for v in sm.poses[i]],
        "max_p_f_s_m": float(sm.s[i]),
        "min_icn": float(sm.icn[j]),
        "min_icn_at": [float(v) for v in sm.poses[j]],
        "share_of_failures": float(inside.fail.sum() / len(rows)),
        "_slice": (a, b + 1),
    }


def margin_sensitivities(
    pf: PathFailures, u: UncertaintyModel, poses: np.ndarray, weights: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(shares (T,), G (T,)) over the tolerance parameters of u (``u.tolerances()`` order): the first-order
    variance shares of ICN at the poses (P, 3), averaged with `weights` (P,), and G_j, the weighted squared ICN
    change per metre of sigma_j [1/m^2] (0 for a parameter with sigma 0)."""
    a, m = pf.arch, pf.robot.manipulator
    d = pf.z.shape[1]
    rows = np.vstack([np.eye(d), -np.eye(d)])
    icn = a.icn_samples(m, poses, a.robots_from_normals(m, u, rows))  # (P, 2D)
    g2 = ((icn[:, :d] - icn[:, d:]) / 2.0) ** 2  # (P, D): squared ICN change per sigma of each coordinate
    tols = u.tolerances()
    v = np.zeros((len(poses), len(tols)))
    for j, tol in enumerate(tols):
        if tol.sigma > 0 and max(tol.columns) < d:
            v[:, j] = g2[:, list(tol.columns)].sum(axis=1)
    total = v.sum(axis=1)
    ok = total > 0
    w = np.asarray(weights, float) * ok
    if w.sum() <= 0:
        return np.zeros(len(tols)), np.zeros(len(tols))
    shares = (w[ok] @ (v[ok] / total[ok, None])) / w.sum()
    sig = np.array([t.sigma for t in tols])
    G = np.where(sig > 0, (w @ v) / w.sum() / np.where(sig > 0, sig, 1.0) ** 2, 0.0)
    return shares, G


def _weights_on(ev: _Eval, stretch: dict[str, Any], most: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """(indices, weights) of the stretch's points (at most `most`, the highest P_F first)."""
    a, b = stretch["_slice"]
    idx = np.arange(a, b)
    assert ev.per_point is not None  # a full evaluation: `decisive_stretch` found the stretch on it
    p = ev.per_point[a:b]
    if len(idx) > most:
        keep = np.sort(np.argsort(p)[-most:])
        idx, p = idx[keep], p[keep]
    return idx, p


@dataclass
class ToleranceAllocation:
    """What `allocate_tolerances` found; `to_dict` is the ``rmp tolerances --json`` object."""

    robot: Robot
    eps: float
    n_samples: int
    seed: int
    c_max: int
    samples: PathSamples
    common: Bisection
    uncertainty: UncertaintyModel  # the model at sigma * k
    stretch: dict[str, Any] | None
    contributions: list[dict]
    per_parameter: dict | None
    elapsed_s: float
    evaluations: int

    @property
    def scale(self) -> float:
        return self.common.lo.t

    @property
    def failures(self) -> int:
        return self.common.lo.failures

    @property
    def p_f_path(self) -> float:
        return self.failures / self.n_samples

    @property
    def p_f_ci95(self) -> tuple[float, float]:
        return clopper_pearson(self.failures, self.n_samples)

    def allocated_robot(self) -> Robot:
        """The robot with the allocated sigmas (the per-parameter ones when they were asked for)."""
        u = self.per_parameter["uncertainty"] if self.per_parameter else self.uncertainty
        how = "per-parameter" if self.per_parameter else f"x {self.scale:.4g}"
        return Robot(
            name=f"{self.robot.name} (tolerances {how}, P_F(path) <= {self.eps:g})",
            manipulator=self.robot.manipulator,
            uncertainty=u,
            cicn=self.robot.cicn,
        )

    def to_dict(self) -> dict:
        hi = self.common.hi
        d = {
            "robot": self.robot.to_dict(),
            "max_p_f_path": self.eps,
            "bound": "upper end of the two-sided 95 % Clopper-Pearson interval of the Monte Carlo count",
            "n_samples": self.n_samples,
            "seed": self.seed,
            "max_failures": self.c_max,
            "length_m": self.samples.length,
            "n_points": len(self.samples.s),
            "scale": self.scale,
            "scale_is_at_least": hi is None,
            "scale_upper": hi.t if hi else None,
            "failures_upper": hi.failures if hi else None,
            "p_f_path_upper": hi.failures / self.n_samples if hi else None,
            "sigmas": self.uncertainty.values(),
            "failures": self.failures,
            "p_f_path": self.p_f_path,
            "p_f_ci95": list(self.p_f_ci95),
            "p_f_path_text": format_p_f(self.failures, self.n_samples),
            "stretch": None if self.stretch is None else {k: v for k, v in self.stretch.items() if k != "_slice"},
            "contributions_method": METHOD,
            "contributions": self.contributions,
            "per_parameter": None,
            "bisection": self.common.steps,
            "crn_mismatches": self.common.crn_mismatches,
            "evaluations": self.evaluations,
            "elapsed_s": self.elapsed_s,
        }
        if self.per_parameter:
            d["per_parameter"] = {k: v for k, v in self.per_parameter.items() if k != "uncertainty"}
        return d

    def summary(self) -> list[str]:
        """Human-readable lines."""
        d = self.to_dict()
        lines = [
            f"path: {d['length_m']:.4f} m, {d['n_points']} points; {self.robot.name} ({self.robot.hash}); "
            f"n_s = {self.n_samples:,} robots (seed {self.seed}), common random numbers",
            f"  P_F(path) <= {self.eps:g} held by the upper end of its 95 % interval "
            f"(at most {self.c_max} failures of {self.n_samples:,})",
        ]
        at_least = "at least " if d["scale_is_at_least"] else ""
        lines.append(
            f"  scale k = {at_least}{self.scale:.4g} (every sigma x {self.scale:.4g}): P_F(path) "
            f"{d['p_f_path_text']}"
            + (
                f"; at x {d['scale_upper']:.4g}: {d['failures_upper']} failures (> {self.c_max})"
                if d["scale_upper"]
                else ""
            )
        )
        lines.append("  sigmas [m]: " + ", ".join(f"{k} = {_fmt_sigma(v)}" for k, v in d["sigmas"].items()))
        st = d["stretch"]
        if st:
            lines.append(
                f"  decided on s = {st['s_from_m']:.4f}..{st['s_to_m']:.4f} m (max point P_F "
                f"{st['max_p_f_point']:.3g} at {fmt_pose(np.array(st['max_p_f_at']))}), min ICN "
                f"{st['min_icn']:.4f}; {100 * st['share_of_failures']:.0f} % of the failing robots fail there"
            )
        if self.per_parameter:
            pp = self.per_parameter
            lines.append(
                f"  per parameter: P_F(path) {pp['p_f_path_text']}; cost sum 1/sigma {pp['cost']:.4g} /m "
                f"against {pp['cost_common']:.4g} /m with the common factor (saving {100 * pp['saving']:.1f} %); "
                "sigmas [m]: " + ", ".join(f"{k} = {_fmt_sigma(v)}" for k, v in pp["sigmas"].items())
            )
        return lines


def _fmt_sigma(v: float | list[float]) -> str:
    return "[" + ", ".join(f"{x:.4g}" for x in v) + "]" if isinstance(v, list) else f"{v:.4g}"


def _contributions(u: UncertaintyModel, shares: np.ndarray) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = [
        {"parameter": t.name, "key": t.key, "sigma": t.sigma, "share": float(s)} for t, s in zip(u.tolerances(), shares)
    ]
    rows.sort(key=lambda r: -r["share"])
    for rank, r in enumerate(rows, 1):
        r["rank"] = rank
    return rows


def check_target(max_p_f_path: float, n_samples: int, name: str = "max P_F(path)") -> float:
    """The target EPS as a float; InvalidParameter naming `name` (the CLI: its flag) unless it lies in (0, 1)
    and `n_samples` robots can show it (zero failures give an upper bound at or below it)."""
    eps = float(max_p_f_path)
    if not (math.isfinite(eps) and 0 < eps < 1):
        raise InvalidParameter(f"{name} must lie in (0, 1), got {eps:g}")
    n_samples = check_samples(n_samples)
    if max_failures(eps, n_samples) < 0:
        need = math.ceil(math.log(0.025) / math.log1p(-eps))
        raise InvalidParameter(
            f"{name} {eps:g} cannot be shown with {n_samples:,} robots (zero failures give "
            f"an upper bound of {clopper_pearson(0, n_samples)[1]:.2g}); use --samples >= {need:,}"
        )
    return eps


def allocate_tolerances(
    robot: Robot,
    waypoints: ArrayLike,
    max_p_f_path: float,
    *,
    n_samples: int = 40_000,
    seed: int = 0,
    per_parameter: bool = False,
    step: float = DEFAULT_STEP,
    rtol: float = RTOL,
    on_progress: Callable[[float, str], None] | None = None,
) -> ToleranceAllocation:
    """The largest common factor k on every sigma of `robot` for which P_F(path) of `waypoints` (n, 3) meets
    `max_p_f_path` (module docstring); on_progress(fraction in [0, 1], text) after each Monte Carlo step."""
    t0 = time.perf_counter()
    eps = check_target(max_p_f_path, n_samples)
    n_samples = check_samples(n_samples)
    c_max = max_failures(eps, n_samples)
    sm = sample_path(robot.manipulator, waypoints, step=step)
    i = int(np.argmin(sm.icn))
    if sm.icn[i] <= robot.cicn:
        where = "outside the workspace" if sm.icn[i] <= 0 else f"ICN {sm.icn[i]:.4f} <= CICN {robot.cicn:g}"
        raise InvalidTask(
            f"the nominal robot already fails on this path ({where} at {fmt_pose(sm.poses[i])}, "
            f"s = {sm.s[i]:.4f} m): no tolerance is tight enough"
        )
    pf = PathFailures(robot, sm, n_samples, seed)
    u0 = robot.uncertainty
    expected = 14 + (14 if per_parameter else 0)

    def progress(n: int, t: float, c: int, offset: int = 0, what: str = "common factor") -> None:
        if on_progress:
            on_progress(min(0.99, (offset + n) / expected), f"{what}: x {t:.4g}, {c} failures (step {n})")

    common = bisect(pf, lambda t: u0.scaled(t), c_max, 1.0, rtol, progress)
    uk = u0.scaled(common.lo.t)
    ev = common.lo if common.lo.failures > 0 or common.hi is None else common.hi
    u_ev = uk if ev is common.lo else u0.scaled(ev.t)
    stretch = decisive_stretch(pf, ev, u_ev)
    if stretch is not None:
        idx, w = _weights_on(ev, stretch)
        shares, G = margin_sensitivities(pf, uk, sm.poses[idx], w)
    else:  # no robot fails up to K_MAX: the shares at the lowest margin
        j = int(np.argmin(sm.icn))
        shares, G = margin_sensitivities(pf, uk, sm.poses[j : j + 1], np.ones(1))
    if stretch is not None and ev is not common.lo:
        stretch["at_scale"] = ev.t  # no failure at k itself: the stretch where the first ones appear
    pp = None
    if per_parameter:
        pp = _per_parameter(
            pf, u0, common, G, c_max, rtol, lambda n, t, c: progress(n, t, c, len(common.steps), "per parameter")
        )
    if on_progress:
        on_progress(1.0, "done")
    return ToleranceAllocation(
        robot=robot,
        eps=eps,
        n_samples=n_samples,
        seed=int(seed),
        c_max=c_max,
        samples=sm,
        common=common,
        uncertainty=uk,
        stretch=stretch,
        contributions=_contributions(uk, shares),
        per_parameter=pp,
        elapsed_s=time.perf_counter() - t0,
        evaluations=pf.evaluations,
    )


def _per_parameter(
    pf: PathFailures,
    u0: UncertaintyModel,
    common: Bisection,
    G: np.ndarray,
    c_max: int,
    rtol: float,
    on_step: Callable[[int, float, int], None],
) -> dict[str, Any]:
    """sigma_j ~ G_j^(-1/3) (least sum 1/sigma_j for a given first-order margin variance), its factor bisected."""
    sig0 = np.array([t.sigma for t in u0.tolerances()])
    active = (sig0 > 0) & (G > 0)
    if not active.any():
        raise InvalidTask("no tolerance parameter changes the ICN on the decisive stretch: nothing to allocate")
    g = np.where(active, np.maximum(G, G[active].max() * 1e-6), 1.0)
    r = np.where(active, g ** (-1.0 / 3.0) / np.where(sig0 > 0, sig0, 1.0), 1.0)
    r[active] /= math.exp(np.log(r[active]).mean())  # geometric mean 1: the factor starts near k
    k = common.lo.t
    res = bisect(pf, lambda t: u0.scaled(t * r), c_max, k, rtol, on_step)
    u = u0.scaled(res.lo.t * r)
    cost = lambda sig: float((1.0 / sig[sig0 > 0]).sum())  # noqa: E731
    sig_pp = np.array([t.sigma for t in u.tolerances()])
    common_cost, pp_cost = cost(k * sig0), cost(sig_pp)
    return {
        "method": "sigma_j ~ G_j^(-1/3), G_j the squared ICN change per metre of sigma_j on the decisive "
        "stretch (least sum 1/sigma_j for a given first-order margin variance); its common factor "
        "bisected by the same Monte Carlo",
        "factors": {t.name: float(res.lo.t * r[j]) for j, t in enumerate(u0.tolerances()) if sig0[j] > 0},
        "sigmas": u.values(),
        "failures": res.lo.failures,
        "p_f_path": res.lo.failures / pf.z.shape[0],
        "p_f_ci95": list(clopper_pearson(res.lo.failures, pf.z.shape[0])),
        "p_f_path_text": format_p_f(res.lo.failures, pf.z.shape[0]),
        "cost": pp_cost,
        "cost_common": common_cost,
        "saving": 1.0 - pp_cost / common_cost,
        "bisection": res.steps,
        "crn_mismatches": res.crn_mismatches,
        "uncertainty": u,
    }


def tolerances(
    robot: Robot,
    path: ArrayLike,
    *,
    max_p_f_path: float,
    samples: int = 40_000,
    seed: int = 0,
    per_parameter: bool = False,
    on_progress: Callable[[float, str], None] | None = None,
) -> ToleranceAllocation:
    """How tight the robot must be built for a motion to stay reliable (`rmp tolerances`).

    The largest common factor k on every sigma of the robot for which P_F(path) of `path` meets
    `max_p_f_path`, held by the upper end of its exact 95 % interval (module docstring).

    Args:
        robot: the robot (`rmp.load_robot`).
        path: (n, 3) waypoints [m, m, rad], e.g. a plan's `waypoints`.
        max_p_f_path: EPS of the whole motion, in (0, 1).
        samples: n_s, robots drawn per Monte Carlo step.
        seed: the draw's seed.
        per_parameter: also each parameter's own factor, the others held.
        on_progress: called with (fraction in [0, 1], text) after each Monte Carlo step.

    Returns:
        `ToleranceAllocation`: `scale` (k), the sigmas k times the robot's, `summary()`, `to_dict()`.
    """
    return allocate_tolerances(
        robot, path, max_p_f_path, n_samples=samples, seed=seed, per_parameter=per_parameter, on_progress=on_progress
    )
