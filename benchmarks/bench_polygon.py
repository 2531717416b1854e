"""A plan among a 10,000-point polygon (a CAD outline) against one among its 4-point bounding box, same run.

The outline: a 30 x 20 mm rounded rectangle (a superellipse) of `--points` points, each pulled inwards by up to
0.3 mm at random (an export's jagged edge), on the obstacle-free route of paper task 1 (where
`tests/data/obstacles_task1.toml` puts its post), so both plans detour. Each plan is a fresh
``rmp plan --start -0.045 0.215 pi/6 --goal 0.14 -0.18 pi/6 --obstacles F --json`` process with an empty cache
(the lattice's clear nodes are computed, as on a first plan), box and outline alternated: its wall time and its
``elapsed_s``. In this process: reading and validating each file (`load_obstacles`).

The naive baseline, in the same run: the code before the edge index, kept here. Its O(n^2) self-intersection
test (every pair of edges in Python) is timed on the first `--naive-points` points of the outline and scaled by
n^2; its clearance kernel (every edge of the polygon for every body: links, platform, corners) is timed on
`--naive-poses` lattice poses, checked equal to `rmp.collision.clearance.clearance` there, and scaled to the
58,081 poses of the lattice's clear field (one of several parts of a plan, so the naive plan takes longer).

    python benchmarks/bench_polygon.py [--points 10000] [--runs 3] [--naive-points 1500] [--naive-poses 300]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba as nb
import numpy as np

from rmp.arch import compiled, kernel_constants
from rmp.collision.clearance import clearance, packed
from rmp.collision.distance import _inside, _pt_seg, _seg_seg, _to_boundary
from rmp.collision.obstacles import Obstacles, load_obstacles
from rmp.io.robot import PAPER_ROBOT
from rmp.planning.field import _lattice_axis, _lattice_poses

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "bench_polygon.json"
START, GOAL = ("-0.045", "0.215", "pi/6"), ("0.14", "-0.18", "pi/6")
CENTER, HALF = (-0.095, 0.03), (0.015, 0.010)  # [m] the outline's center and half sides


def outline(n: int, seed: int = 0) -> np.ndarray:
    """(n, 2) [m]: the jagged rounded rectangle (star-shaped about its center, so simple)."""
    th = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    c, s = np.cos(th), np.sin(th)
    r = (np.abs(c / HALF[0]) ** 8 + np.abs(s / HALF[1]) ** 8) ** (-1 / 8)
    r -= np.random.default_rng(seed).uniform(0.0, 0.0003, n)
    return np.column_stack([CENTER[0] + r * c, CENTER[1] + r * s])


def bounding_box(p: np.ndarray) -> np.ndarray:
    (x0, y0), (x1, y1) = p.min(axis=0), p.max(axis=0)
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


def write_polygon(path: Path, p: np.ndarray) -> Path:
    path.write_text("[[polygon]]\npoints = [" + ", ".join(f"[{float(x)!r}, {float(y)!r}]" for x, y in p) + "]\n")
    return path


def plan_process(obstacle_file: Path, out: Path) -> dict:
    """One fresh ``rmp plan`` process with an empty cache: wall [s], elapsed_s, length, min clearance."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, RMP_CACHE=cache)
        cmd = [sys.executable, "-m", "rmp.cli", "plan", "--start", *START, "--goal", *GOAL]
        cmd += ["--obstacles", str(obstacle_file), "--json", str(out)]
        out.unlink(missing_ok=True)
        t = time.perf_counter()
        done = subprocess.run(cmd, env=env, capture_output=True, text=True)
        wall = time.perf_counter() - t
    if done.returncode != 0:
        raise SystemExit(f"rmp plan --obstacles {obstacle_file} exited {done.returncode}: {done.stderr.strip()}")
    d = json.loads(out.read_text())
    return {
        "wall_s": wall,
        "elapsed_s": d["elapsed_s"],
        "length_m": d["path_length_m"],
        "min_clearance_m": d["min_clearance_m"],
        "feasible": d["feasible"],
    }


# --- the naive baseline: the code before the edge index ---------------------------------------------------------


def _cross2(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _meet(p, q, r, s) -> bool:
    d1, d2, d3, d4 = _cross2(r, s, p), _cross2(r, s, q), _cross2(p, q, r), _cross2(p, q, s)
    if ((d1 > 0) != (d2 > 0)) and ((d3 > 0) != (d4 > 0)) and 0 not in (d1, d2, d3, d4):
        return True

    def on(a, b, c, d) -> bool:
        return d == 0 and min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(a[1], b[1])

    return on(r, s, p, d1) or on(r, s, q, d2) or on(p, q, r, d3) or on(p, q, s, d4)


def naive_simple(pts: list[tuple[float, float]]) -> bool:
    """The validation before: every pair of non-neighbouring edges, in Python."""
    n = len(pts)
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue
            if _meet(pts[i], pts[(i + 1) % n], pts[j], pts[(j + 1) % n]):
                return False
    return True


@nb.njit
def _naive_chain(cp, c0, c1, closed, pts, i0, i1):  # pragma: no cover - compiled
    nc = c1 - c0
    ne = nc if closed else nc - 1
    d = np.inf
    for e in range(ne):
        a = c0 + e
        b = c0 + (e + 1) % nc
        j = i1 - 1
        for i in range(i0, i1):
            d = min(d, _seg_seg(cp[a, 0], cp[a, 1], cp[b, 0], cp[b, 1], pts[j, 0], pts[j, 1], pts[i, 0], pts[i, 1]))
            j = i
    depth = -1.0
    for a in range(c0, c1):
        if _inside(cp[a, 0], cp[a, 1], pts, i0, i1):
            depth = max(depth, _to_boundary(cp[a, 0], cp[a, 1], pts, i0, i1))
    if closed:
        for i in range(i0, i1):
            if _inside(pts[i, 0], pts[i, 1], cp, c0, c1):
                depth = max(depth, _to_boundary(pts[i, 0], pts[i, 1], cp, c0, c1))
    if depth >= 0.0:
        return -depth
    return 0.0 if d == 0.0 else d


@nb.njit
def naive_batch(kin, poses, circles, pts, off, r, out):  # pragma: no cover - compiled
    """The clearance kernel before: every edge of every polygon for every body."""
    segs, plat = compiled.new_bodies(kin)
    for n in range(poses.shape[0]):
        compiled.bodies(kin, poses[n, 0], poses[n, 1], poses[n, 2], segs, plat)
        best = np.inf
        L, k = segs.shape[0], plat.shape[0]
        for c in range(circles.shape[0]):
            ox, oy, R = circles[c, 0], circles[c, 1], circles[c, 2]
            for s in range(L):
                best = min(best, _pt_seg(ox, oy, segs[s, 0, 0], segs[s, 0, 1], segs[s, 1, 0], segs[s, 1, 1]) - R - r)
            d = _to_boundary(ox, oy, plat, 0, k)
            best = min(best, (-d if _inside(ox, oy, plat, 0, k) else d) - R - r)
        for q in range(off.shape[0] - 1):
            for s in range(L):
                best = min(best, _naive_chain(segs[s], 0, 2, False, pts, off[q], off[q + 1]) - r)
            best = min(best, _naive_chain(plat, 0, k, True, pts, off[q], off[q + 1]) - r)
        out[n] = best


def naive_clearance(poses: np.ndarray, ob: Obstacles) -> tuple[np.ndarray, float]:
    circles, pts, off, r = packed(ob, PAPER_ROBOT.link_radius)[:4]
    out = np.empty(len(poses))
    kin = kernel_constants(PAPER_ROBOT.manipulator)
    naive_batch(kin, poses[:1], circles, pts, off, r, out[:1])  # compile
    t = time.perf_counter()
    naive_batch(kin, poses, circles, pts, off, r, out)
    return out, time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=10_000)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--naive-points", type=int, default=1500)
    ap.add_argument("--naive-poses", type=int, default=300)
    args = ap.parse_args()
    pts = outline(args.points)
    res: dict = {"points": args.points, "runs": []}
    with tempfile.TemporaryDirectory() as tmp:
        files = {
            "box": write_polygon(Path(tmp) / "box.toml", bounding_box(pts)),
            "outline": write_polygon(Path(tmp) / "outline.toml", pts),
        }
        for name, f in files.items():
            t = time.perf_counter()
            ob = load_obstacles(f)
            res[f"read_validate_s_{name}"] = time.perf_counter() - t
            res[f"file_kb_{name}"] = f.stat().st_size / 1000
        plan_process(files["box"], Path(tmp) / "warm.json")  # numba's disk cache warm for both
        for _ in range(args.runs):
            for name, f in files.items():
                res["runs"].append({"obstacles": name, **plan_process(f, Path(tmp) / f"{name}.json")})
    for name in ("box", "outline"):
        runs = [r for r in res["runs"] if r["obstacles"] == name]
        for k in ("wall_s", "elapsed_s"):
            res[f"{k}_{name}"] = float(np.median([r[k] for r in runs]))
    res["ratio_elapsed"] = res["elapsed_s_outline"] / res["elapsed_s_box"]
    res["ratio_wall"] = res["wall_s_outline"] / res["wall_s_box"]

    k = min(args.naive_points, args.points)
    t = time.perf_counter()
    assert naive_simple([(float(x), float(y)) for x, y in outline(k)])
    res["naive_validate_s_estimate"] = (time.perf_counter() - t) * (args.points / k) ** 2
    m = PAPER_ROBOT.manipulator
    lattice = _lattice_poses(_lattice_axis(m, 0.0025), math.pi / 6)
    sel = np.random.default_rng(1).choice(len(lattice), args.naive_poses, replace=False)
    poses = np.ascontiguousarray(lattice[sel])
    ob = Obstacles().with_polygon(pts)
    ref, dt = naive_clearance(poses, ob)
    clearance(m, poses[:1], ob, PAPER_ROBOT.link_radius)  # its edge tree built (once per Obstacles)
    t = time.perf_counter()
    new = clearance(m, poses, ob, PAPER_ROBOT.link_radius).value
    res["indexed_us_per_pose"] = (time.perf_counter() - t) / len(poses) * 1e6
    res["naive_us_per_pose"] = dt / len(poses) * 1e6
    res["naive_equal_max_abs_diff_m"] = float(np.max(np.abs(ref - new)))
    res["naive_field_s_estimate"] = dt / len(poses) * len(lattice)
    OUT.write_text(json.dumps(res, indent=2) + "\n")
    print(f"{args.points}-point outline ({res['file_kb_outline']:.0f} kB) against its 4-point bounding box:")
    print(f"  read + validate: {res['read_validate_s_outline']:.3f} s against {res['read_validate_s_box']:.4f} s")
    print(
        f"  plan elapsed_s (median of {args.runs}): {res['elapsed_s_outline']:.3f} s against "
        f"{res['elapsed_s_box']:.3f} s: {res['ratio_elapsed']:.2f}x"
    )
    print(
        f"  rmp plan process wall: {res['wall_s_outline']:.2f} s against {res['wall_s_box']:.2f} s: "
        f"{res['ratio_wall']:.2f}x"
    )
    for r in res["runs"]:
        print(
            f"    {r['obstacles']:8s} elapsed {r['elapsed_s']:.3f} s, wall {r['wall_s']:.2f} s, length "
            f"{r['length_m']:.4f} m, min clearance {1000 * r['min_clearance_m']:.2f} mm, feasible {r['feasible']}"
        )
    print(
        f"  naive baseline: validation ~{res['naive_validate_s_estimate']:.0f} s (timed on {k} points, x n^2); "
        f"clearance {res['naive_us_per_pose']:.0f} us/pose against {res['indexed_us_per_pose']:.1f} "
        f"(equal to {res['naive_equal_max_abs_diff_m']:.1e} m), so ~{res['naive_field_s_estimate']:.0f} s for "
        f"the clear field alone"
    )
    print(f"  -> {OUT.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
