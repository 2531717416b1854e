"""Delta graph plans across the workspace, each from a fresh process with the field cached on disk, against the
planar defaults applied to the Delta (the naive baseline), same run.

The robot is a long-arm Delta (R 0.2, r 0.05, L_A 0.5, L_B 0.6 m): its top slices are rings of usable poses
around a hole under the base, so most tasks need the lattice (the example's usable set is convex: its plans are the
straight segment, timed too). Each task runs once to fill the cache folder (the map, then the fields), then
``--repeat`` times from a fresh process: the Delta's defaults (`rmp.arch.delta.GRAPH_DEFAULTS`: 5 mm at constant
z, 15 mm lattices every 15 mm of z) through ``rmp plan``, and the planar defaults (2.5 mm, 7.5 mm every 2 deg read
as 35 mm of z) through the library in the same kind of process.

    python benchmarks/bench_delta_plan.py [--repeat 3]

Target: every plan in under 10 s from a fresh process (issue 28).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "assets" / "robots" / "delta.toml"
LONG_ARM = """name = "long-arm delta"
architecture = "delta"
[geometry]
base_radius = 0.2
platform_radius = 0.05
upper_arm = 0.5
forearm = 0.6
chain_angles_deg = [0, 120, 240]
[uncertainty]
sigma_upper_arm = 0.0002
sigma_forearm = 0.0002
sigma_base_joint = 0.0
sigma_platform_joint = 0.0
[failure]
cicn = 0.2
"""
TASKS = [  # (start, goal) [m] across the long-arm Delta's workspace
    ((0.3, 0.0, -0.17), (-0.3, 0.0, -0.5)),  # over the ring's hole and down
    ((0.3, 0.1, -0.2), (-0.3, 0.0, -0.2)),  # around the hole at constant z
    ((-0.3, 0.0, -0.2), (0.25, 0.05, -0.3)),
    ((0.0, -0.4, -0.2), (0.0, 0.4, -0.3)),
    ((0.0, 0.35, -0.17), (0.1, -0.3, -0.9)),  # top to bottom
]
EXAMPLE_TASK = ((-0.3, 0.0, -0.6), (0.25, 0.1, -1.0))
RMP = str(Path(sys.executable).with_name("rmp"))


def child(robot: str, start: list[float], goal: list[float]) -> None:
    """One plan with the planar defaults (`GraphSettings()`), in this fresh process: print its JSON summary."""
    from rmp.cli.warmup import load_kernels
    from rmp.io.assets import estimator_for
    from rmp.io.progress import robot_map
    from rmp.io.robot import load_robot
    from rmp.planning.graph import GraphSettings
    from rmp.planning.run import plan

    rob = load_robot(robot)
    fmap = robot_map(rob)
    load_kernels(rob.manipulator, estimator_for(rob, "first-order"))  # off the clock, as `rmp plan` does
    r = plan(rob, start, goal, fmap=fmap, graph_settings=GraphSettings())
    print(json.dumps({"feasible": r.feasible, "length_m": r.path_length, "elapsed_s": r.elapsed_s}))


def fresh(argv: list[str], env: dict) -> tuple[float, dict]:
    """(wall seconds of the whole process, its JSON on stdout)."""
    t = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, text=True, env=env, check=True)
    return time.perf_counter() - t, json.loads(done.stdout)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--child", nargs=7, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        c = args.child
        return child(c[0], [float(v) for v in c[1:4]], [float(v) for v in c[4:7]])
    with tempfile.TemporaryDirectory() as tmp:
        robot = Path(tmp) / "long_arm.toml"
        robot.write_text(LONG_ARM)
        env = {**os.environ, "RMP_CACHE": str(Path(tmp) / "cache")}
        rows = []
        for name, path, tasks in (("long-arm", robot, TASKS), ("example", EXAMPLE, [EXAMPLE_TASK])):
            for start, goal in tasks:
                pose = [*map(str, start), *map(str, goal)]
                ours = [RMP, "plan", "--robot", str(path), "--start", *pose[:3], "--goal", *pose[3:], "--json"]
                naive = [sys.executable, __file__, "--child", str(path), *pose]
                cold, _ = fresh(ours, env)  # builds the map and our fields
                fresh(naive, env)  # builds the baseline's fields
                t_ours, t_naive, d_ours, d_naive = [], [], {}, {}
                for _ in range(args.repeat):
                    t, d_ours = fresh(ours, env)
                    t_ours.append(t)
                    t, d_naive = fresh(naive, env)
                    t_naive.append(t)
                rows.append(
                    {
                        "robot": name,
                        "task": [list(start), list(goal)],
                        "first_run_s": round(cold, 2),
                        "process_s": round(float(np.median(t_ours)), 2),
                        "plan_s": round(d_ours["elapsed_s"], 3),
                        "length_m": round(d_ours["length_m"], 4),
                        "straight": len(d_ours["waypoints"]) == 2,
                        "feasible": d_ours["feasible"],
                        "naive_process_s": round(float(np.median(t_naive)), 2),
                        "naive_plan_s": round(d_naive["elapsed_s"], 3),
                        "naive_length_m": round(d_naive["length_m"], 4),
                        "naive_over_ours_plan": round(d_naive["elapsed_s"] / max(d_ours["elapsed_s"], 1e-9), 2),
                    }
                )
                print(json.dumps(rows[-1]), file=sys.stderr)
    print(
        json.dumps(
            {
                "rows": rows,
                "max_process_s": max(r["process_s"] for r in rows),
                "target_process_s": 10.0,
                "sum_plan_s": round(sum(r["plan_s"] for r in rows), 3),
                "sum_naive_plan_s": round(sum(r["naive_plan_s"] for r in rows), 3),
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
