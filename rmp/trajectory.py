"""Joint-space trajectory along a planned path, densified: the joint values the architecture lists
(`rmp.arch.Architecture.joint_columns`: for the 3RRR the actuated angles theta_i and the distal angles beta_i
[rad], for the 3RPR the actuated leg lengths rho_i [m] and the leg directions beta_i [rad])."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from rmp.arch import Geometry, JointColumns, arch_of, inverse_kinematics


def densify(waypoints: np.ndarray, step: float = 0.001) -> tuple[np.ndarray, np.ndarray]:
    """Points every `step` metres along a polyline (n, 3) and their arc length s [m], both in the metric M
    (the plane's length at constant alpha; a turn in place is sampled too)."""
    from rmp.path import MAX_POINTS, check_step, segment_lengths

    step = check_step(step)
    lengths = segment_lengths(waypoints)
    total = float(lengths.sum())
    if total / step + len(waypoints) > MAX_POINTS:
        from rmp.errors import InvalidParameter

        raise InvalidParameter(f"a trajectory of {total:.3f} m at step {step:g} m has more than {MAX_POINTS:,} rows; "
                               "use a larger --step")
    pts, s_all, s0 = [waypoints[:1]], [np.zeros(1)], 0.0
    for a, b, length in zip(waypoints[:-1], waypoints[1:], lengths):
        length = float(length)
        k = max(1, int(np.ceil(length / step)))
        t = np.linspace(0, 1, k + 1)[1:, None]
        pts.append(a + t * (b - a))
        s_all.append(s0 + t[:, 0] * length)
        s0 += length
    return np.concatenate(pts), np.concatenate(s_all)


def joint_trajectory(m: Geometry, waypoints: np.ndarray, step: float = 0.001, *, estimator=None,
                     cicn: float | None = None) -> dict[str, np.ndarray]:
    """Columns s [m] (metric M), x, y [m], alpha [rad], then the architecture's joint columns (`joint_columns`:
    e.g. theta_1..3, beta_1..3 [rad] for the 3RRR) along the densified path; with an estimator also icn (nominal,
    eq. 26) and p_f (P_bar_F, eq. 6, for `cicn`) at every row."""
    poses, s = densify(waypoints, step)
    ik = inverse_kinematics(m, poses)
    cols = {"s": s, "x": poses[:, 0], "y": poses[:, 1], "alpha": poses[:, 2]}
    for jc in joint_columns(m):
        arr = np.asarray(getattr(ik, jc.source))
        if jc.unit == "rad":  # angles continue across +-pi; lengths are as they are
            arr = np.unwrap(arr, axis=0)
        for i in range(arr.shape[1]):
            cols[f"{jc.name}_{i + 1}"] = arr[:, i]
    if estimator is not None:
        from rmp.estimators import p_bar_f
        from rmp.arch import nominal_icn

        v = nominal_icn(m, poses)
        cols["icn"] = v
        cols["p_f"] = p_bar_f(estimator, poses, v, estimator.cicn if cicn is None else cicn)
    return cols


def joint_columns(m: Geometry) -> tuple[JointColumns, ...]:
    """The joint values m's architecture lists in a trajectory (names, units, which are actuated)."""
    return arch_of(m).joint_columns


def write_csv(path: str | Path, cols: dict[str, np.ndarray]) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(list(cols))
        for row in zip(*cols.values()):
            w.writerow([f"{v:.9g}" for v in row])
