"""Whole-path reliability: a plan is reliable only if the whole motion is, not only its waypoints.

A path is a list of waypoints (n, 3) = (x, y, alpha) joined by straight segments in (x, y, alpha).
Arc length is measured in the metric M = diag(1, 1, 1.8/pi) of eq. (11), so at constant alpha it is
the length in the plane [m].

Resolution of the nominal-ICN search (`sample_path`), tested in ``tests/test_path.py``:
- samples every ``step`` (default 0.5 mm) of arc length on every segment, waypoints included;
- every interval whose ICN changes by more than ``max_dicn`` (default 0.002) is bisected, down to
  1 um, so steep stretches (slope > 4 per metre at the default step) are sampled finely;
- every local minimum of the samples is refined by golden-section search on both neighbouring
  intervals (to 1e-9 of their length), and the minimizer is added to the samples.
A dip can only be missed if it is narrower than the local step and shallower than the ICN's change
across it (<= max_dicn).
Turning segments (alpha changes) are searched the same way: their arc length in M includes alpha, so the
default step is 0.5 mm in (x, y) or 0.87 mrad (0.05 deg) in alpha, and the same bisection and golden-section
refinement apply in (x, y, alpha). A threshold that changes with alpha (the Reliable CICN over alpha)
holds each sample to its value at the sample's alpha.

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

import numpy as np

from rmp.clearance import PathClearance, path_clearance
from rmp.constants import DEFAULT_LINK_RADIUS, PAPER_CICN, DEFAULT_SAMPLES
from rmp.errors import InvalidParameter
from rmp.intervals import ci95
from rmp.arch import Geometry
from rmp.arch import arch_of, nominal_icn, uncertainty_of
from rmp.poses import M_DIAG, TURN_TOLERANCE, as_poses, fmt_pose
from rmp.thresholds import Threshold, as_threshold
from rmp.reliability import check_cicn, check_samples

DEFAULT_STEP = 0.0005  # [m] base sampling step along the path
P_F_LEVEL = 0.01  # "length with P_F above 1 %"
_MIN_STEP = 1e-6  # [m] bisection floor
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
MAX_POINTS = 2_000_000  # samples along one path (memory guard: ~100 MB of work arrays)


def check_step(step: float) -> float:
    step = float(step)
    if not (math.isfinite(step) and 1e-6 <= step <= 0.05):
        raise InvalidParameter(f"path step must lie in [1e-6, 0.05] m, got {step}")
    return step


def as_path(waypoints, *, name: str = "path") -> np.ndarray:
    """Validate a path: (n, 3) finite floats with n >= 2."""
    wp = as_poses(waypoints, name=name)
    if len(wp) < 2:
        raise InvalidParameter(f"a {name} needs at least 2 waypoints, got {len(wp)}")
    return wp


def segment_lengths(waypoints: np.ndarray, m_diag=M_DIAG) -> np.ndarray:
    """Length of each segment in the metric M, (n - 1,) [m]."""
    return np.linalg.norm(np.diff(waypoints, axis=0) * np.asarray(m_diag), axis=1)


@dataclass(frozen=True)
class PathSamples:
    """Points along a path, sorted by arc length; every array has one entry per point.

    Attributes:
        poses: (K, 3) [m, m, rad]; seg: (K,) segment index (a waypoint ends the segment before it);
        t: (K,) position on that segment in [0, 1]; s: (K,) arc length from the start [m];
        icn: (K,) nominal ICN (eq. 26), 0 outside the workspace.
    """

    poses: np.ndarray
    seg: np.ndarray
    t: np.ndarray
    s: np.ndarray
    icn: np.ndarray

    @property
    def length(self) -> float:
        return float(self.s[-1])


def _poses_at(wp: np.ndarray, seg: np.ndarray, t: np.ndarray) -> np.ndarray:
    return wp[seg] + t[:, None] * (wp[seg + 1] - wp[seg])


def sample_path(m: Geometry, waypoints, *, step: float = DEFAULT_STEP, max_dicn: float = 0.002) -> PathSamples:
    """Nominal ICN along the whole path at the resolution stated in the module docstring."""
    wp = as_path(waypoints)
    step = check_step(step)
    lengths = segment_lengths(wp)
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    counts = np.maximum(1, np.ceil(lengths / step).astype(np.int64))
    if counts.sum() > MAX_POINTS:
        raise InvalidParameter(f"path of {cum[-1]:.3f} m at step {step:g} m needs {int(counts.sum()):,} samples "
                               f"(more than {MAX_POINTS:,}); use a larger --step")
    seg = np.concatenate([[0]] + [np.full(c, k) for k, c in enumerate(counts)])
    t = np.concatenate([[0.0]] + [np.arange(1, c + 1) / c for c in counts])
    icn = nominal_icn(m, _poses_at(wp, seg, t))

    def insert(new_seg, new_t):
        nonlocal seg, t, icn
        if len(new_seg) == 0:
            return
        v = nominal_icn(m, _poses_at(wp, new_seg, new_t))
        seg, t, icn = (np.concatenate([seg, new_seg]), np.concatenate([t, new_t]), np.concatenate([icn, v]))
        order = np.lexsort((t, seg))
        seg, t, icn = seg[order], t[order], icn[order]
        # a waypoint is stored once, as the end (t = 1) of the segment before it
        keep = np.ones(len(t), bool)
        keep[1:] = ~((seg[1:] == seg[:-1]) & (t[1:] == t[:-1]))
        seg, t, icn = seg[keep], t[keep], icn[keep]

    def intervals():
        """(segment, t_lo, t_hi) of each interval between neighbouring samples."""
        k = seg[1:]
        lo = np.where(seg[:-1] == k, t[:-1], 0.0)
        return k, lo, t[1:]

    # bisect steep intervals
    for _ in range(40):
        k, lo, hi = intervals()
        steep = (np.abs(np.diff(icn)) > max_dicn) & ((hi - lo) * lengths[k] > _MIN_STEP)
        if not steep.any():
            break
        insert(k[steep], 0.5 * (lo[steep] + hi[steep]))
    # golden-section refinement around every local minimum of the samples
    v = icn
    is_min = np.zeros(len(v), bool)
    is_min[1:-1] = (v[1:-1] <= v[:-2]) & (v[1:-1] <= v[2:])
    is_min[0] = len(v) > 1 and v[0] <= v[1]
    is_min[-1] = len(v) > 1 and v[-1] <= v[-2]
    k, lo, hi = intervals()
    around = np.zeros(len(k), bool)
    around |= is_min[:-1]
    around |= is_min[1:]
    around &= (hi - lo) * lengths[k] > 0
    if around.any():
        gk, gt = _golden_min(m, wp, k[around], lo[around], hi[around])
        insert(gk, gt)
    poses = _poses_at(wp, seg, t)
    return PathSamples(poses=poses, seg=seg, t=t, s=cum[seg] + t * lengths[seg], icn=icn)


def _golden_min(m: Geometry, wp: np.ndarray, k: np.ndarray, a: np.ndarray, b: np.ndarray,
                iterations: int = 45) -> tuple[np.ndarray, np.ndarray]:
    """Vectorized golden-section search for the ICN minimum on each interval [a, b] of segment k;
    returns (k, t_min)."""
    a, b = a.astype(float), b.astype(float)
    c = b - _GOLDEN * (b - a)
    d = a + _GOLDEN * (b - a)
    fc = nominal_icn(m, _poses_at(wp, k, c))
    fd = nominal_icn(m, _poses_at(wp, k, d))
    for _ in range(iterations):
        left = fc <= fd  # the minimum is in [a, d]
        a, b = np.where(left, a, c), np.where(left, d, b)
        keep, fkeep = np.where(left, c, d), np.where(left, fc, fd)
        new = np.where(left, b - _GOLDEN * (b - a), a + _GOLDEN * (b - a))
        fnew = nominal_icn(m, _poses_at(wp, k, new))
        c, fc = np.where(left, new, keep), np.where(left, fnew, fkeep)
        d, fd = np.where(left, keep, new), np.where(left, fkeep, fnew)
    return k, np.where(fc <= fd, c, d)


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


def path_monte_carlo(m: Geometry, poses: np.ndarray, icn: np.ndarray, *,
                     uncertainty=None, cicn: float = PAPER_CICN,
                     n_samples: int = DEFAULT_SAMPLES, seed: int = 0, exhaustive: bool = False) -> PathMonteCarlo:
    """P_F(path): the fraction of drawn robots that fail at any of the points (K, 3); see module docstring.
    uncertainty: the architecture's model (None: its default)."""
    cicn = check_cicn(cicn)
    n_samples = check_samples(n_samples)
    a, uncertainty = arch_of(m), uncertainty_of(m, uncertainty)
    smp = a.sample_robots(m, uncertainty, n_samples, seed)
    fail, per_point, n_evaluated = a.path_failures(m, poses, icn, smp, uncertainty, float(cicn),
                                                            bool(exhaustive))
    p = float(fail.mean())
    return PathMonteCarlo(p_f_path=p, se=math.sqrt(p * (1 - p) / n_samples), p_f_points=per_point,
                          n_samples=n_samples, seed=int(seed), n_evaluated=n_evaluated)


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
    clearance: PathClearance | None = None  # with obstacles: the clearance along the path (`rmp.clearance`)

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
        out = []
        icn = self.samples.icn[1:-1]
        margin = icn - self.thresholds()[1:-1]
        if len(icn) and margin.min() <= 0:
            # the lowest ICN at a constant threshold (as always), the deepest violation when it changes with alpha
            i = 1 + int(np.argmin(icn if self.threshold_curve is None else margin))
            out.append(f"ICN {self.samples.icn[i]:.4f} <= {self.threshold_name} {self.thresholds()[i]:.4f} at "
                       f"{fmt_pose(self.samples.poses[i])} (s = {self.samples.s[i]:.4f} m)")
        if self.max_p_f > self.max_p_f_allowed:
            i = self.max_p_f_index
            out.append(f"P_F {self.max_p_f:.3g} > {self.max_p_f_allowed:g} at "
                       f"{fmt_pose(self.samples.poses[i])} (s = {self.samples.s[i]:.4f} m)")
        if self.clearance is not None and self.clearance.violation():
            out.append(self.clearance.violation())
        return out

    @property
    def feasible(self) -> bool:
        return not self.violations()

    def to_dict(self) -> dict:
        sm = self.samples
        d = {"cicn": self.cicn, "threshold": self.threshold, "threshold_name": self.threshold_name,
             "max_p_f_allowed": self.max_p_f_allowed, "estimator": self.estimator,
             "n_samples": self.mc.n_samples if self.mc else 0, "seed": self.mc.seed if self.mc else None,
             "step_m": self.step, "n_points": len(sm.s), "length_m": sm.length,
             "min_icn": self.min_icn, "min_icn_at": _at(sm.poses[self.min_icn_index]),
             "min_icn_s_m": float(sm.s[self.min_icn_index]),
             "max_p_f": self.max_p_f, "max_p_f_at": _at(sm.poses[self.max_p_f_index]),
             "max_p_f_s_m": float(sm.s[self.max_p_f_index]), "mean_p_f": self.mean_p_f,
             "length_above_1pct_m": self.length_above,
             "p_f_path": self.mc.p_f_path if self.mc else None, "p_f_path_se": self.mc.se if self.mc else None,
             "max_p_f_mc": float(self.p_f_mc.max()) if self.mc else None,
             "mc_points_evaluated": self.mc.n_evaluated if self.mc else 0,
             "p_f_path_ci95": ci95(self.mc.p_f_path, self.mc.n_samples) if self.mc else None,
             "max_p_f_mc_ci95": self.max_p_f_mc_ci95,
             "feasible": self.feasible, "violations": self.violations(), "segments": self.segments}
        if self.threshold_curve is not None:
            d["threshold_curve"] = self.threshold_curve.to_dict()
            d["alpha_range_deg"] = [math.degrees(float(sm.poses[:, 2].min())), math.degrees(float(sm.poses[:, 2].max()))]
        if self.clearance is not None:
            d.update(self.clearance.to_dict())
        return d

    @property
    def max_p_f_mc_ci95(self) -> list[float] | None:
        """Exact 95 % interval of the largest Monte Carlo point P_F ([1, 1] where eq. 6 set it)."""
        if self.mc is None:
            return None
        i = int(np.argmax(self.p_f_mc))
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
        rows.append({"k": k, "length_m": float(sm.s[last[k]] - sm.s[a]), "min_icn": float(sm.icn[sl].min()),
                     "max_p_f": float(p_f[sl].max())})
    return rows


def check_path(m: Geometry, waypoints, estimator, *, uncertainty=None,
               cicn: float = PAPER_CICN, threshold: "float | Threshold | None" = None, threshold_name: str = "CICN",
               max_p_f: float = 0.001, n_samples: int | None = DEFAULT_SAMPLES, seed: int = 0, step: float = DEFAULT_STEP,
               exhaustive: bool = False, obstacles=None, link_radius: float = DEFAULT_LINK_RADIUS) -> PathReport:
    """Reliability of the whole path `waypoints` (n, 3).

    Args:
        estimator: P_F estimator for P_bar_F along the path (its CICN must be `cicn`).
        uncertainty: the architecture's uncertainty model for the path Monte Carlo (None: its default).
        threshold: ICN that no point between the endpoints may reach (default: CICN); a `Threshold` that
            changes with alpha holds each point to its value at the point's alpha.
        max_p_f: EPS of the chance constraint P_bar_F <= EPS at every point.
        n_samples: n_s of the path Monte Carlo; None skips it.
        obstacles: `rmp.obstacles.Obstacles`; when given (and not empty) the clearance along the path (at the
            samples, its dips refined) is part of the report, and a path that touches one is not feasible.
        link_radius: the collision model's capsule radius [m] (the robot's [collision] link_radius).
    """
    from rmp.estimators import check_alpha, p_bar_f

    cicn = check_cicn(cicn)
    if abs(float(getattr(estimator, "cicn", cicn)) - cicn) > 1e-12:
        raise InvalidParameter(f"the {estimator.name} estimator is for CICN {estimator.cicn}, not {cicn}")
    if not (math.isfinite(max_p_f) and 0.0 <= max_p_f <= 1.0):
        raise InvalidParameter(f"max P_F must lie in [0, 1], got {max_p_f}")
    thr = as_threshold(cicn if threshold is None else threshold)
    wp = as_path(waypoints)
    if np.ptp(wp[:, 2]) <= TURN_TOLERANCE:  # the path keeps one alpha: the threshold collapses to its value there
        thr = Threshold.constant(float(thr.at(float(wp[0, 2]))))
    check_alpha(estimator, wp)
    sm = sample_path(m, wp, step=step)
    pf = p_bar_f(estimator, sm.poses, sm.icn, cicn)
    mc = None
    if n_samples is not None:
        mc = path_monte_carlo(m, sm.poses, sm.icn, uncertainty=uncertainty, cicn=cicn, n_samples=n_samples,
                              seed=seed, exhaustive=exhaustive)
    curve = None if thr.is_constant else thr
    clear = path_clearance(m, wp, sm.seg, sm.t, sm.s, obstacles, link_radius) if obstacles else None
    return PathReport(samples=sm, p_f=pf, waypoints=wp, cicn=cicn, threshold=float(thr.at(float(wp[0, 2]))),
                      threshold_name=threshold_name, max_p_f_allowed=float(max_p_f), step=float(step),
                      estimator=estimator.name, mc=mc, segments=_segment_rows(sm, pf, len(wp) - 1),
                      threshold_curve=curve, clearance=clear)
