"""Joint-space trajectory along a planned path, densified: the joint values the architecture lists
(`rmp.arch.Architecture.joint_columns`: for the 3RRR the actuated angles theta_i and the distal angles beta_i
[rad], for the 3RPR the actuated leg lengths rho_i [m] and the leg directions beta_i [rad]), written as a CSV
whose header gives each dimensional column its unit (`rmp.io.columns`): ``s_m,x_m,y_m,alpha_rad,theta_1_rad,...``."""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import TextIO

import numpy as np

from rmp.arch import Geometry, JointColumns, arch_of, inverse_kinematics
from rmp.io.columns import column, pose_columns


def densify(waypoints: np.ndarray, step: float = 0.001, metric=None) -> tuple[np.ndarray, np.ndarray]:
    """Points every `step` metres along a polyline (n, 3) and their arc length s [m], both in the metric M
    (the plane's length at constant alpha; a turn in place is sampled too)."""
    from rmp.paths.sample import MAX_POINTS, check_step, segment_lengths

    step = check_step(step)
    lengths = segment_lengths(waypoints) if metric is None else segment_lengths(waypoints, metric)
    total = float(lengths.sum())
    if total / step + len(waypoints) > MAX_POINTS:
        from rmp.errors import InvalidParameter

        raise InvalidParameter(
            f"a trajectory of {total:.3f} m at step {step:g} m has more than {MAX_POINTS:,} rows; use a larger --step"
        )
    pts, s_all, s0 = [waypoints[:1]], [np.zeros(1)], 0.0
    for a, b, length in zip(waypoints[:-1], waypoints[1:], lengths):
        length = float(length)
        k = max(1, int(np.ceil(length / step)))
        t = np.linspace(0, 1, k + 1)[1:, None]
        pts.append(a + t * (b - a))
        s_all.append(s0 + t[:, 0] * length)
        s0 += length
    return np.concatenate(pts), np.concatenate(s_all)


def joint_trajectory(
    m: Geometry, waypoints: np.ndarray, step: float = 0.001, *, estimator=None, cicn: float | None = None
) -> dict[str, np.ndarray]:
    """The trajectory's columns, keyed by their CSV header (name and unit, `rmp.io.columns.column`): s_m (arc
    length in the metric M), x_m, y_m, alpha_rad, then the architecture's joint columns (`joint_columns`, each
    with its `JointColumns.unit`: theta_1_rad..theta_3_rad, beta_1_rad..beta_3_rad for the 3RRR) along the
    densified path; with an estimator also icn (nominal, eq. 26) and p_f (P_bar_F, eq. 6, for `cicn`), both
    dimensionless, at every row. Each column (N,)."""
    poses, s = densify(waypoints, step, arch_of(m).metric)
    return trajectory_columns(m, poses, s, estimator=estimator, cicn=cicn)


def trajectory_columns(
    m: Geometry, poses: np.ndarray, s: np.ndarray, *, estimator=None, cicn: float | None = None
) -> dict[str, np.ndarray]:
    """`joint_trajectory`'s columns at given poses (N, 3) [m, m, rad] and their arc lengths s (N,) [m]."""
    ik = inverse_kinematics(m, poses)
    cols = {column("s", "m"): s, **dict(zip(pose_columns(arch_of(m).pose_coordinates), poses.T))}
    for jc in joint_columns(m):
        arr = np.asarray(getattr(ik, jc.source))
        if jc.unit == "rad":  # angles continue across +-pi; lengths are as they are
            arr = np.unwrap(arr, axis=0)
        for i in range(arr.shape[1]):
            cols[column(f"{jc.name}_{i + 1}", jc.unit)] = arr[:, i]
    if estimator is not None:
        from rmp.arch import nominal_icn
        from rmp.reliability.estimator import p_bar_f

        v = nominal_icn(m, poses)
        cols[column("icn")] = v
        cols[column("p_f")] = p_bar_f(estimator, poses, v, estimator.cicn if cicn is None else cicn)
    return cols


def joint_columns(m: Geometry) -> tuple[JointColumns, ...]:
    """The joint values m's architecture lists in a trajectory (names, units, which are actuated)."""
    return arch_of(m).joint_columns


def write_rows(f: TextIO, cols: dict[str, np.ndarray]) -> None:
    """Columns (as `joint_trajectory` gives them) as CSV into the text file `f`: their header, then one row per
    point, every value to 9 significant digits, lines ending in CRLF (what `csv.writer` writes by default)."""
    w = csv.writer(f, lineterminator="\r\n")
    w.writerow(list(cols))
    for row in zip(*cols.values()):
        w.writerow([f"{v:.9g}" for v in row])


def csv_text(cols: dict[str, np.ndarray]) -> str:
    """`write_rows` as text (for a download)."""
    buf = io.StringIO()
    write_rows(buf, cols)
    return buf.getvalue()


def write_csv(path: str | Path, cols: dict[str, np.ndarray]) -> None:
    """`write_rows` into the file `path` (its folder made if need be)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        write_rows(f, cols)
