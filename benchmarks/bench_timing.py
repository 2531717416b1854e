"""Timed trajectories: TOPP-RA against a constant-speed profile, and --objective time against --objective length.

Tasks: the paper's two tasks plus N seeded random tasks at each of the map's alphas (`bench_planners.random_tasks`:
start and goal with ICN above the Reliable CICN and P_F <= EPS, at least 0.1 m apart), reliable strategy, EPS =
0.001, the graph planner. Robot: the paper's 3RRR with [limits] joint_speed = 3 rad/s, joint_acceleration =
30 rad/s^2, tool_speed = 1 m/s (`--speed`, `--acceleration`, `--tool-speed`).

(a) The length plan, timed by `rmp.planning.timing.retime` (stop at each corner) against what a user without rmp
does: one constant path speed along the whole path, the largest at which no joint exceeds its speed limit anywhere
(min over s and j of v_j / |dq_j/ds|), accelerations ignored (so that profile is faster than physics allows at its
ends and corners; a ratio < 1 is rmp's gain even so). With `--blend R` the retimed path also blends its corners.
(b) The same task planned with --objective length and --objective time (the time-weighted plan and the shortest
plan both retimed, the faster kept): the retimed durations side by side, and whether time was ever slower.

    python benchmarks/bench_timing.py [--tasks-per-alpha 2] [--blend 0.03] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_planners import random_tasks  # noqa: E402

from rmp.errors import RmpError  # noqa: E402
from rmp.io.assets import load_estimator, load_paper_map  # noqa: E402
from rmp.io.robot import PAPER_ROBOT  # noqa: E402
from rmp.planning.run import plan_task  # noqa: E402
from rmp.planning.timing.limits import JointLimits  # noqa: E402
from rmp.planning.timing.objective import TimeCost, fastest  # noqa: E402
from rmp.planning.timing.path import JointPath, segment_paths  # noqa: E402
from rmp.planning.timing.retime import retime, rules_of_result  # noqa: E402
from rmp.report.reproduce import TASKS  # noqa: E402

EPS = 0.001


def constant_speed_duration(robot, waypoints: np.ndarray, step: float = 0.0005) -> float:
    """L / sd: the whole path at the one path speed sd [m/s] at which the fastest-moving joint, where it moves
    fastest, is at its speed limit (accelerations ignored)."""
    v = np.asarray(robot.limits.joint_speed)
    sd, total = np.inf, 0.0
    for p in segment_paths(waypoints, np.asarray(robot.arch.metric, float)):
        jp = JointPath(robot.manipulator, p, "rad")
        s = np.linspace(0.0, p.length, max(3, int(np.ceil(p.length / step)) + 1))
        rate = np.max(np.abs(jp.derivatives(s)[1]) / v, axis=1)
        if robot.limits.tool_speed is not None:
            rate = np.maximum(rate, jp.tool_rate(s) / robot.limits.tool_speed)
        sd = min(sd, 1.0 / float(rate.max()))
        total += p.length
    return total / sd


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks-per-alpha", type=int, default=2)
    ap.add_argument("--speed", type=float, default=3.0)
    ap.add_argument("--acceleration", type=float, default=30.0)
    ap.add_argument("--tool-speed", type=float, default=1.0)
    ap.add_argument("--blend", type=float, default=None)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    fmap = load_paper_map()
    est = load_estimator("first-order", PAPER_ROBOT.manipulator, cicn=fmap.cicn)
    limits = JointLimits((args.speed,) * 3, (args.acceleration,) * 3, "rad", args.tool_speed)
    robot = replace(PAPER_ROBOT, limits=limits)
    tasks = [(n, np.array(s), np.array(g)) for n, (s, g) in TASKS.items()]
    tasks += random_tasks(fmap, est, args.tasks_per_alpha)
    rows = []
    for name, start, goal in tasks:

        def plan(cost=None, start=start, goal=goal):
            kw = dict(planner="graph", strategy="reliable", max_p_f=EPS, edge_cost=cost, link_radius=robot.link_radius)
            return plan_task(robot.manipulator, est, fmap, start, goal, **kw)

        def timed(r):
            return retime(robot, r.waypoints, blend=args.blend, rules=rules_of_result(r, est, robot.link_radius))

        try:
            t0 = time.perf_counter()
            length_plan = plan()
            t_len = timed(length_plan)
            elapsed = time.perf_counter() - t0
            kept, _, durations = fastest(
                {
                    "shortest": lambda p=length_plan: p,
                    "time-weighted": lambda: plan(TimeCost(robot.manipulator, limits)),
                },
                lambda r: timed(r).duration,
            )
        except RmpError as exc:
            print(f"{name}: skipped ({exc})")
            continue
        const = constant_speed_duration(robot, length_plan.waypoints)
        row = {
            "task": name,
            "length_m": length_plan.path_length,
            "corners": len(length_plan.waypoints) - 2,
            "topp_s": t_len.duration,
            "constant_speed_s": const,
            "ratio_topp_to_constant": t_len.duration / const,
            "objective_length_s": durations["shortest"],
            "objective_time_s": min(durations.values()),
            "time_weighted_plan_s": durations.get("time-weighted"),
            "kept": kept,
            "plan_and_retime_s": elapsed,
            "limit_check": max(t_len.limit_check.values()),
        }
        rows.append(row)
        print(
            f"{name:16s} L {row['length_m']:.3f} m, {row['corners']} corners: TOPP-RA {row['topp_s']:.3f} s vs "
            f"constant speed {const:.3f} s (ratio {row['ratio_topp_to_constant']:.3f}); objective length "
            f"{row['objective_length_s']:.3f} s, time {row['objective_time_s']:.3f} s ({kept}); FD check "
            f"{row['limit_check']:.4f}"
        )
    ratios = np.array([r["ratio_topp_to_constant"] for r in rows])
    gain = np.array([r["objective_time_s"] / r["objective_length_s"] for r in rows])
    summary = {
        "tasks": len(rows),
        "limits": limits.to_dict(),
        "blend": args.blend,
        "ratio_topp_to_constant": {
            "median": float(np.median(ratios)),
            "min": float(ratios.min()),
            "max": float(ratios.max()),
        },
        "time_over_length": {"median": float(np.median(gain)), "min": float(gain.min()), "max": float(gain.max())},
        "time_slower_than_length": int(sum(r["objective_time_s"] > r["objective_length_s"] + 1e-12 for r in rows)),
        "time_weighted_kept": int(sum(r["kept"] == "time-weighted" for r in rows)),
        "worst_limit_check": float(max(r["limit_check"] for r in rows)),
    }
    print(json.dumps(summary, indent=1))
    if args.json:
        Path(args.json).write_text(json.dumps({"summary": summary, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
