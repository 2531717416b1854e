"""Whole-path reliability: a plan is reliable only if the whole motion is, not only its waypoints.

A path is a list of waypoints (n, 3) = (x, y, alpha) joined by straight segments in (x, y, alpha).
Arc length is measured in the metric M = diag(1, 1, 1.8/pi) of eq. (11), so at constant alpha it is
the length in the plane [m].

The path's samples and their resolution: `rmp.paths.sample`.

Monte Carlo over the whole path (`path_monte_carlo`): a manufactured robot has one fixed set of
errors, so P_F(path) is the fraction of drawn robots that fail at some sample point (ICN_e <= CICN, or
the robot leaves its workspace). All points share one seeded draw (common random numbers), so
P_F(path) >= P_F of every single point, exactly. Points that no drawn robot can fail are screened out
first, by the architecture (`Architecture.path_failures`): for the 3RRR, every chain closes for the extreme
drawn errors (exact), and the nominal ICN exceeds CICN by more than 1.5 times the largest first-order change
over the drawn errors (|grad ICN| max_j |z_j|, Cauchy-Schwarz) plus 0.005, a margin for curvature. ``exhaustive=True``
switches the screening off; a test checks both agree on the paper's plans.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from rmp.arch import Geometry, arch_of, uncertainty_of
from rmp.arch.poses import TURN_TOLERANCE, fmt_pose
from rmp.collision.clearance import PathClearance, path_clearance
from rmp.collision.obstacles import Obstacles
from rmp.errors import InvalidParameter
from rmp.io.assets import EstimatorName, estimator_for, map_for
from rmp.io.robot import Robot, refuse_unknown, robot_of_call
from rmp.maps.reliable_cicn import reliable_curve
from rmp.maps.thresholds import Threshold, as_threshold
from rmp.paths.sample import DEFAULT_STEP, PathSamples, as_path, sample_path
from rmp.planning.task import task_threshold
from rmp.reliability.constants import DEFAULT_LINK_RADIUS, DEFAULT_MAX_P_F, DEFAULT_SAMPLES, check_cicn, check_samples
from rmp.reliability.estimator import Estimator, check_alpha, p_bar_f
from rmp.reliability.first_order import FirstOrderEstimator
from rmp.reliability.intervals import ci95

P_F_LEVEL = 0.01  # "length with P_F above 1 %"


# -- Monte Carlo over the whole path -----------------------------------------------------------------
@dataclass(frozen=True)
class PathMonteCarlo:
    """P_F(path) and per-point P_F from one shared sample matrix."""

    p_f_path: float
    se: float
    p_f_points: np.ndarray  # (K,) raw count P_F per point (0 at screened points)
    n_samples: int
    seed: int
    n_evaluated: int  # points not screened out

    @property
    def p_f_path_ci95(self) -> list[float]:
        """The exact binomial (Clopper-Pearson) 95 % interval of `p_f_path`: [lo, hi]."""
        return ci95(self.p_f_path, self.n_samples)


def path_monte_carlo(
    m: Geometry,
    poses: np.ndarray,
    icn: np.ndarray,
    *,
    uncertainty: object,
    cicn: float,
    n_samples: int = DEFAULT_SAMPLES,
    seed: int = 0,
    exhaustive: bool = False,
) -> PathMonteCarlo:
    """P_F(path): the fraction of drawn robots that fail at any of the points (K, 3); see module docstring.
    uncertainty: the architecture's model of the robot; cicn: its CICN."""
    cicn = check_cicn(cicn)
    n_samples = check_samples(n_samples)
    a, uncertainty = arch_of(m), uncertainty_of(m, uncertainty)
    smp = a.sample_robots(m, uncertainty, n_samples, seed)
    fail, per_point, n_evaluated = a.path_failures(m, poses, icn, smp, uncertainty, float(cicn), bool(exhaustive))
    p = float(fail.mean())
    return PathMonteCarlo(
        p_f_path=p,
        se=math.sqrt(p * (1 - p) / n_samples),
        p_f_points=per_point,
        n_samples=n_samples,
        seed=int(seed),
        n_evaluated=n_evaluated,
    )


# -- the report ---------------------------------------------------------------------------------------
def _length_above(s: np.ndarray, p: np.ndarray, level: float) -> float:
    """Arc length [m] on which the piecewise-linear p(s) exceeds level."""
    h = np.diff(s)
    a, b = p[:-1] - level, p[1:] - level
    both = (a > 0) & (b > 0)
    one = (a > 0) != (b > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(one, np.where(a > 0, a, b) / np.abs(a - b), 0.0)
    return float((h * both).sum() + (h * frac).sum())


def _at(pose: np.ndarray) -> list[float]:
    return [float(v) for v in pose]


@dataclass
class PathReport:
    """Reliability of a whole path (see module docstring). `to_dict` is the `rmp check-path --json` object.

    `feasible` holds when no point between the endpoints has ICN <= its threshold (`thresholds()`: `threshold`,
    or `threshold_curve` at the point's alpha) and P_bar_F <= `max_p_f` everywhere (endpoints included);
    `violations` says where it fails.
    """

    samples: PathSamples
    p_f: np.ndarray  # (K,) P_bar_F by the estimator (eq. 6)
    waypoints: np.ndarray
    cicn: float
    threshold: float
    threshold_name: str
    max_p_f_allowed: float
    step: float
    estimator: str
    mc: PathMonteCarlo | None = None
    segments: list[dict] = field(default_factory=list)
    threshold_curve: Threshold | None = None  # a threshold that changes with alpha (then `threshold` is its value
    # at the first waypoint); every sample is held to the value at its own alpha
    clearance: PathClearance | None = None  # with obstacles: the clearance along the path (`rmp.collision.clearance`)
    robot: dict | None = None  # the robot's {"name", "hash"}, when made by `check_path` (first in `to_dict`)

    def thresholds(self) -> np.ndarray:
        """(K,) the threshold at each sample."""
        if self.threshold_curve is None:
            return np.full(len(self.samples.s), self.threshold)
        return self.threshold_curve.at(self.samples.poses[:, 2])

    @property
    def min_icn_index(self) -> int:
        return int(np.argmin(self.samples.icn))

    @property
    def max_p_f_index(self) -> int:
        return int(np.argmax(self.p_f))

    @property
    def min_icn(self) -> float:
        return float(self.samples.icn.min())

    @property
    def max_p_f(self) -> float:
        return float(self.p_f.max())

    @property
    def mean_p_f(self) -> float:
        s = self.samples.s
        return float(np.trapezoid(self.p_f, s) / s[-1]) if s[-1] > 0 else float(self.p_f.mean())

    @property
    def length_above(self) -> float:
        return _length_above(self.samples.s, self.p_f, P_F_LEVEL)

    def violations(self) -> list[str]:
        out: list[str] = []
        icn = self.samples.icn[1:-1]
        margin = icn - self.thresholds()[1:-1]
        if len(icn) and margin.min() <= 0:
            # the lowest ICN at a constant threshold (as always), the deepest violation when it changes with alpha
            i = 1 + int(np.argmin(icn if self.threshold_curve is None else margin))
            out.append(
                f"ICN {self.samples.icn[i]:.4f} <= {self.threshold_name} {self.thresholds()[i]:.4f} at "
                f"{fmt_pose(self.samples.poses[i], self.samples.coords)} (s = {self.samples.s[i]:.4f} m)"
            )
        if self.max_p_f > self.max_p_f_allowed:
            i = self.max_p_f_index
            out.append(
                f"P_F {self.max_p_f:.3g} > {self.max_p_f_allowed:g} at "
                f"{fmt_pose(self.samples.poses[i], self.samples.coords)} (s = {self.samples.s[i]:.4f} m)"
            )
        if self.clearance is not None and (why := self.clearance.violation()):
            out.append(why)
        return out

    @property
    def feasible(self) -> bool:
        return not self.violations()

    def to_dict(self) -> dict[str, Any]:
        """What `rmp check-path --json` writes (the robot first, when known)."""
        sm, p_f_mc = self.samples, self.p_f_mc
        d = {
            **({"robot": self.robot} if self.robot is not None else {}),
            "cicn": self.cicn,
            "threshold": self.threshold,
            "threshold_name": self.threshold_name,
            "max_p_f_allowed": self.max_p_f_allowed,
            "estimator": self.estimator,
            "n_samples": self.mc.n_samples if self.mc else 0,
            "seed": self.mc.seed if self.mc else None,
            "step_m": self.step,
            "n_points": len(sm.s),
            "length_m": sm.length,
            "min_icn": self.min_icn,
            "min_icn_at": _at(sm.poses[self.min_icn_index]),
            "min_icn_s_m": float(sm.s[self.min_icn_index]),
            "max_p_f": self.max_p_f,
            "max_p_f_at": _at(sm.poses[self.max_p_f_index]),
            "max_p_f_s_m": float(sm.s[self.max_p_f_index]),
            "mean_p_f": self.mean_p_f,
            "length_above_1pct_m": self.length_above,
            "p_f_path": self.mc.p_f_path if self.mc else None,
            "p_f_path_se": self.mc.se if self.mc else None,
            "max_p_f_mc": float(p_f_mc.max()) if p_f_mc is not None else None,
            "mc_points_evaluated": self.mc.n_evaluated if self.mc else 0,
            "p_f_path_ci95": ci95(self.mc.p_f_path, self.mc.n_samples) if self.mc else None,
            "max_p_f_mc_ci95": self.max_p_f_mc_ci95,
            "feasible": self.feasible,
            "violations": self.violations(),
            "segments": self.segments,
        }
        if self.threshold_curve is not None:
            d["threshold_curve"] = self.threshold_curve.to_dict()
            lo, hi = float(sm.poses[:, 2].min()), float(sm.poses[:, 2].max())
            if sm.coords[2].angle:
                d["alpha_range_deg"] = [math.degrees(lo), math.degrees(hi)]
            else:  # a Delta's z
                d[f"{sm.coords[2].name}_range_m"] = [lo, hi]
        if self.clearance is not None:
            d.update(self.clearance.to_dict())
        return d

    @property
    def max_p_f_mc_ci95(self) -> list[float] | None:
        """Exact 95 % interval of the largest Monte Carlo point P_F ([1, 1] where eq. 6 set it)."""
        p_f_mc = self.p_f_mc
        if self.mc is None or p_f_mc is None:
            return None
        i = int(np.argmax(p_f_mc))
        if self.samples.icn[i] <= self.cicn:
            return [1.0, 1.0]
        return ci95(self.mc.p_f_points[i], self.mc.n_samples)

    @property
    def p_f_mc(self) -> np.ndarray | None:
        """(K,) Monte Carlo P_bar_F per point (eq. 6: 1 where the nominal ICN <= CICN)."""
        if self.mc is None:
            return None
        return np.where(self.samples.icn > self.cicn, self.mc.p_f_points, 1.0)


def _segment_rows(sm: PathSamples, p_f: np.ndarray, n_seg: int) -> list[dict]:
    """Per segment k: its points are the waypoint it starts from and every sample on it."""
    first = np.searchsorted(sm.seg, np.arange(n_seg), side="left")
    last = np.searchsorted(sm.seg, np.arange(n_seg), side="right") - 1
    rows = []
    for k in range(n_seg):
        a = max(first[k] - 1, 0) if k > 0 else 0
        sl = slice(a, last[k] + 1)
        rows.append(
            {
                "k": k,
                "length_m": float(sm.s[last[k]] - sm.s[a]),
                "min_icn": float(sm.icn[sl].min()),
                "max_p_f": float(p_f[sl].max()),
            }
        )
    return rows


def check_path(
    robot: Robot,
    waypoints: ArrayLike,
    *legacy_args: Any,
    estimator: Estimator | EstimatorName = "first-order",
    threshold: Literal["cicn", "reliable"] | float | Threshold = "cicn",
    max_p_f: float = DEFAULT_MAX_P_F,
    samples: int | None = DEFAULT_SAMPLES,
    seed: int = 0,
    step: float = DEFAULT_STEP,
    exhaustive: bool = False,
    obstacles: Obstacles | None = None,
    cicn: float | None = None,
    **legacy: Any,
) -> PathReport:
    """Reliability of a robot's whole motion along `waypoints` (`rmp check-path`).

    Args:
        robot: the robot (`rmp.load_robot`): geometry, uncertainty, CICN and collision radius.
        waypoints: (n, 3) [m, m, rad], joined by straight segments in (x, y, alpha); a plan's `waypoints`.
        estimator: the P_F estimator for P_bar_F along the path: "first-order" (any robot), "ann" (the
            shipped network, trained for the paper's robot) or an estimator object made for this robot.
        threshold: the ICN no point between the endpoints may reach: "cicn" (the robot's CICN), "reliable"
            (the planners' Reliable CICN over alpha, from the robot's failure map) or a number in [CICN, 1).
        max_p_f: EPS of the chance constraint P_bar_F <= EPS at every point.
        samples: n_s of the whole-path Monte Carlo P_F(path); None skips it.
        seed: the Monte Carlo draw's seed.
        step: base sample step along the path [m of M-length], refined at dips.
        exhaustive: switch the Monte Carlo's screening off (every point evaluated).
        obstacles: `rmp.load_obstacles`; the mechanism (capsules of the robot's link radius) must clear them.
        cicn: an explicit CICN instead of the robot's.

    Returns:
        `PathReport`: `feasible`, `min_icn`, `max_p_f`, `mc` (P_F(path) with its interval), `to_dict()`.
    """
    if legacy_args:
        legacy["estimator"] = legacy_args[0]
    robot, cicn = robot_of_call(
        robot, "check_path", "check_path(robot, waypoints, estimator=..., samples=...)", legacy, cicn
    )
    if "estimator" in legacy:
        estimator = legacy.pop("estimator")
    n = legacy.pop("n_samples", samples)
    name = legacy.pop("threshold_name", None)
    radius = legacy.pop("link_radius", robot.link_radius)
    refuse_unknown("check_path", legacy)
    c = check_cicn(robot.cicn if cicn is None else cicn)
    wp = as_path(waypoints)
    if isinstance(estimator, str):
        estimator = estimator_for(robot, estimator)
    if isinstance(estimator, FirstOrderEstimator) and abs(estimator.cicn - c) > 1e-12:
        estimator = FirstOrderEstimator(robot.manipulator, robot.uncertainty, cicn=c)
    thr, label = path_threshold(robot, wp, threshold, c)
    report = check_path_of(
        robot.manipulator,
        wp,
        estimator,
        uncertainty=robot.uncertainty,
        cicn=c,
        threshold=thr,
        threshold_name=name or label,
        max_p_f=max_p_f,
        n_samples=n,
        seed=seed,
        step=step,
        exhaustive=exhaustive,
        obstacles=obstacles,
        link_radius=radius,
    )
    report.robot = robot.to_dict()
    return report


def path_threshold(
    robot: Robot, waypoints: np.ndarray, threshold: str | float | Threshold, cicn: float
) -> tuple[float | Threshold, str]:
    """(threshold, its name) for a path: "cicn", "reliable" (the Reliable CICN over alpha from the robot's
    map, lowered below an endpoint accepted between CICN and it, as the planners do), or a number or curve."""
    if isinstance(threshold, Threshold):
        return threshold, "threshold"
    if threshold == "cicn":
        return cicn, "CICN"
    if threshold == "reliable":
        fmap = map_for(robot)
        if abs(fmap.cicn - cicn) > 1e-12:
            raise InvalidParameter(f"threshold 'reliable' needs the map's CICN {fmap.cicn}, not {cicn}")
        for a in (float(waypoints[:, 2].min()), float(waypoints[:, 2].max())):
            fmap.check_alpha_range(a)
        return task_threshold(
            robot.manipulator, waypoints[0], waypoints[-1], cicn, reliable_curve(fmap)
        ), "Reliable CICN"
    if isinstance(threshold, str):
        raise InvalidParameter(f"threshold must be 'cicn', 'reliable' or a number, got {threshold!r}")
    value = float(threshold)
    if not cicn <= value < 1:
        raise InvalidParameter(f"threshold must lie in [CICN, 1) = [{cicn:g}, 1), got {value:g}")
    return value, "threshold"


def check_path_of(
    m: Geometry,
    waypoints: ArrayLike,
    estimator: Estimator,
    *,
    cicn: float,
    uncertainty: object = None,
    threshold: float | Threshold | None = None,
    threshold_name: str = "CICN",
    max_p_f: float = DEFAULT_MAX_P_F,
    n_samples: int | None = DEFAULT_SAMPLES,
    seed: int = 0,
    step: float = DEFAULT_STEP,
    exhaustive: bool = False,
    obstacles: Obstacles | None = None,
    link_radius: float = DEFAULT_LINK_RADIUS,
) -> PathReport:
    """`check_path` on a robot's parts (the engine below the public call, which the planners use).

    Args:
        estimator: P_F estimator for P_bar_F along the path (its CICN must be `cicn`).
        cicn: the robot's CICN.
        uncertainty: the architecture's uncertainty model for the path Monte Carlo; needed unless
            `n_samples` is None (no Monte Carlo).
        threshold: ICN that no point between the endpoints may reach (default: CICN); a `Threshold` that
            changes with alpha holds each point to its value at the point's alpha.
        max_p_f: EPS of the chance constraint P_bar_F <= EPS at every point.
        n_samples: n_s of the path Monte Carlo; None skips it.
        obstacles: `rmp.collision.obstacles.Obstacles`; when given (and not empty) the clearance along the path (at the
            samples, its dips refined) is part of the report, and a path that touches one is not feasible.
        link_radius: the collision model's capsule radius [m] (the robot's [collision] link_radius).
    """
    if n_samples is not None and uncertainty is None:
        raise InvalidParameter(
            "the path Monte Carlo needs the robot's uncertainty model (pass the robot to check_path)"
        )
    cicn = check_cicn(cicn)
    if abs(float(getattr(estimator, "cicn", cicn)) - cicn) > 1e-12:
        raise InvalidParameter(f"the {estimator.name} estimator is for CICN {estimator.cicn}, not {cicn}")
    if not (math.isfinite(max_p_f) and 0.0 <= max_p_f <= 1.0):
        raise InvalidParameter(f"max P_F must lie in [0, 1], got {max_p_f}")
    thr = as_threshold(cicn if threshold is None else threshold)
    wp = as_path(waypoints)
    if np.ptp(wp[:, 2]) <= TURN_TOLERANCE:  # the path keeps one alpha: the threshold collapses to its value there
        thr = Threshold.constant(float(thr.at(float(wp[0, 2]))))
    check_alpha(estimator, wp, arch_of(m).pose_coordinates)
    sm = sample_path(m, wp, step=step)
    pf = p_bar_f(estimator, sm.poses, sm.icn, cicn)
    mc = None
    if n_samples is not None:
        mc = path_monte_carlo(
            m,
            sm.poses,
            sm.icn,
            uncertainty=uncertainty,
            cicn=cicn,
            n_samples=n_samples,
            seed=seed,
            exhaustive=exhaustive,
        )
    curve = None if thr.is_constant else thr
    clear = path_clearance(m, wp, sm.seg, sm.t, sm.s, obstacles, link_radius) if obstacles else None
    return PathReport(
        samples=sm,
        p_f=pf,
        waypoints=wp,
        cicn=cicn,
        threshold=float(thr.at(float(wp[0, 2]))),
        threshold_name=threshold_name,
        max_p_f_allowed=float(max_p_f),
        step=float(step),
        estimator=estimator.name,
        mc=mc,
        segments=_segment_rows(sm, pf, len(wp) - 1),
        threshold_curve=curve,
        clearance=clear,
    )
