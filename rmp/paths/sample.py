"""Samples along a path, for the whole-path check (`rmp.paths.check`).

A path is a list of waypoints (n, 3) = (x, y, alpha) joined by straight segments in (x, y, alpha).
Arc length is measured in the metric M = diag(1, 1, 1.8/pi) of eq. (11), so at constant alpha it is
the length in the plane [m].

Resolution of the nominal-ICN search (`sample_path`), tested in ``tests/paths/test_check.py``:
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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rmp.arch import Geometry, arch_of, metric_of, nominal_icn
from rmp.arch.poses import M_DIAG, PLANAR, PoseCoordinate, as_poses
from rmp.errors import InvalidParameter

DEFAULT_STEP = 0.0005  # [m] base sampling step along the path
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
    """Length of each segment in the metric M, (n - 1,) [m]; `m_diag` the metric's weights (`rmp.arch.metric_of`: the
    planar robots' by default)."""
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
    coords: tuple[PoseCoordinate, PoseCoordinate, PoseCoordinate] = PLANAR  # the architecture's pose coordinates

    @property
    def length(self) -> float:
        return float(self.s[-1])


def _poses_at(wp: np.ndarray, seg: np.ndarray, t: np.ndarray) -> np.ndarray:
    return wp[seg] + t[:, None] * (wp[seg + 1] - wp[seg])


def sample_path(m: Geometry, waypoints, *, step: float = DEFAULT_STEP, max_dicn: float = 0.002) -> PathSamples:
    """Nominal ICN along the whole path at the resolution stated in the module docstring."""
    wp = as_path(waypoints)
    step = check_step(step)
    lengths = segment_lengths(wp, metric_of(m))
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    counts = np.maximum(1, np.ceil(lengths / step).astype(np.int64))
    if counts.sum() > MAX_POINTS:
        raise InvalidParameter(
            f"path of {cum[-1]:.3f} m at step {step:g} m needs {int(counts.sum()):,} samples "
            f"(more than {MAX_POINTS:,}); use a larger --step"
        )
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
    coords = arch_of(m).pose_coordinates
    return PathSamples(poses=poses, seg=seg, t=t, s=cum[seg] + t * lengths[seg], icn=icn, coords=coords)


def _golden_min(
    m: Geometry, wp: np.ndarray, k: np.ndarray, a: np.ndarray, b: np.ndarray, iterations: int = 45
) -> tuple[np.ndarray, np.ndarray]:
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
