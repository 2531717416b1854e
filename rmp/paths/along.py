"""Poses along a path (n, 3) by arc length in the metric M of eq. (11): a pose at a fraction of the way,
and poses every step (for scrubbing and animating a plan)."""

from __future__ import annotations

import numpy as np

from rmp.errors import RmpError
from rmp.paths.sample import MAX_POINTS, check_step, segment_lengths


def _arc(waypoints: np.ndarray) -> np.ndarray:
    """Cumulative arc length (n,) [m] at the waypoints (n, 3), in the metric of eq. (11)."""
    return np.concatenate([[0.0], np.cumsum(segment_lengths(np.asarray(waypoints, float)))])


def pose_at_fraction(waypoints: np.ndarray, fraction: float) -> np.ndarray:
    """The pose (3,) at `fraction` (clipped to [0, 1]) of the arc length of a path (n, 3); linear in (x, y, alpha)."""
    wp = np.asarray(waypoints, float)
    s = _arc(wp)
    if s[-1] <= 0.0:
        return wp[0].copy()
    target = float(np.clip(fraction, 0.0, 1.0)) * s[-1]
    k = int(np.clip(np.searchsorted(s, target, side="right") - 1, 0, len(wp) - 2))
    t = (target - s[k]) / max(s[k + 1] - s[k], 1e-300)
    if t >= 1.0:
        return wp[k + 1].copy()  # the waypoint itself (the goal at fraction 1), not a rounded blend
    return wp[k] + max(t, 0.0) * (wp[k + 1] - wp[k])


def poses_along(waypoints: np.ndarray, step: float) -> np.ndarray:
    """Poses (K, 3) on every segment of a path (n, 3), every `step` [m] of arc length (metric of eq. (11)), linear
    in (x, y, alpha), the waypoints included."""
    wp = np.asarray(waypoints, float)
    step = check_step(step)
    lengths = segment_lengths(wp)
    if lengths.sum() / step + len(wp) > MAX_POINTS:
        raise RmpError(f"a path of {lengths.sum():.3f} m has more than {MAX_POINTS:,} poses at step {step:g} m")
    pts = [wp[:1]]
    for a, b, length in zip(wp[:-1], wp[1:], lengths):
        t = np.linspace(0.0, 1.0, max(1, int(np.ceil(length / step))) + 1)[1:, None]
        pts.append(a + t * (b - a))
    return np.concatenate(pts)
