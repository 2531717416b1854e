"""Planners side by side on the same tasks and the same constraint: graph, GA (whole path), GA (paper),
OMPL RRT* and BIT*.

Tasks: the paper's two tasks plus N random tasks at each of the map's alphas (seeded: start and goal
uniform over the workspace with ICN above the Reliable CICN and P_F <= EPS, at least 0.1 m apart).
Strategy: reliable, EPS = 0.001. A plan succeeds when its whole path passes the check of
`rmp check-path` (ICN > threshold between the endpoints and P_F <= EPS everywhere). Every returned
path also gets P_F(path) by Monte Carlo (n_s = 40,000). The OMPL rows need the optional extra
(`pip install -e .[baselines]`); without it they are skipped with the reason.

Turning tasks (`--turning N`, issue 11): N seeded tasks with alpha0 and alpha1 drawn uniformly in the map's
range (at least 5 deg apart), endpoints as above (ICN above the Reliable CICN at their own alpha), kept only
when the straight segment between them fails the constraint (otherwise the graph planner returns it at once:
35 of 40 unfiltered tasks were such); the threshold is the Reliable CICN over alpha. The same columns; the paper's
waypoint GA and the OMPL baselines plan at constant alpha only, so they do not take part there.

Obstacle cases (`--obstacles FILE ...`, issue 19): the paper's tasks with each obstacle file, every planner above
(the paper's waypoint GA cannot take obstacles), judged by the same check with the obstacles (clearance > 0 at every
point, dips refined). Each row also gives the smallest clearance, and the graph planner's time once its fields are
cached (median of 5 repeats in this process) next to its first plan's. `--obstacles-only` skips the random tasks.

    python benchmarks/bench_planners.py [--tasks-per-alpha 20] [--turning 40] [--ompl-time 1.0] [--figure PATH]
    python benchmarks/bench_planners.py --obstacles docs/obstacles_example.toml tests/data/obstacles_task1.toml \
        --obstacles-only
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from rmp.arch import nominal_icn, reach_radius
from rmp.collision.obstacles import load_obstacles
from rmp.errors import RmpError
from rmp.io.assets import load_estimator, load_paper_map
from rmp.io.robot import PAPER_ROBOT
from rmp.maps.reliable_cicn import reliable_cicn_at
from rmp.paths.check import check_path
from rmp.planning.ga import GASettings
from rmp.planning.run import plan_task
from rmp.reliability.estimator import p_bar_f
from rmp.reliability.intervals import upper_bound_zero
from rmp.report.reproduce import TASKS

PAPER = PAPER_ROBOT.manipulator

EPS = 0.001


def random_tasks(fmap, est, per_alpha: int, seed: int = 2026) -> list[tuple[str, np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    r = reach_radius(PAPER)
    out = []
    for a in fmap.alphas:
        rc = reliable_cicn_at(fmap, float(a))
        found = 0
        while found < per_alpha:
            p = np.column_stack([rng.uniform(-r, r, (400, 2)), np.full(400, float(a))])
            v = nominal_icn(PAPER, p)
            p = p[(v > rc)]
            p = p[p_bar_f(est, p, nominal_icn(PAPER, p), fmap.cicn) <= EPS]
            for s, g in zip(p[0::2], p[1::2]):
                if found < per_alpha and np.linalg.norm(s[:2] - g[:2]) > 0.1:
                    out.append((f"alpha{np.degrees(a):+.0f}-{found}", s, g))
                    found += 1
    return out


def turning_tasks(fmap, est, n: int, seed: int = 2027) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """n seeded turning tasks: alphas uniform in the map's range, |alpha1 - alpha0| >= 5 deg, ends valid, the
    straight segment not."""
    from rmp.maps.reliable_cicn import reliable_curve
    from rmp.planning.segment_check import SegmentChecker

    rng = np.random.default_rng(seed)
    r = reach_radius(PAPER)
    curve = reliable_curve(fmap)
    lo, hi = min(fmap.alphas), max(fmap.alphas)
    out = []
    while len(out) < n:
        a0, a1 = rng.uniform(lo, hi, 2)
        if abs(a1 - a0) < np.radians(5):
            continue
        p = np.column_stack([rng.uniform(-r, r, (2, 2)), [a0, a1]])
        v = nominal_icn(PAPER, p)
        if not (v > curve.at(p[:, 2])).all() or np.linalg.norm(p[0, :2] - p[1, :2]) <= 0.1:
            continue
        direct = SegmentChecker(PAPER, est, cicn=fmap.cicn, threshold=curve, eps=EPS)
        if (p_bar_f(est, p, v, fmap.cicn) <= EPS).all() and not direct.ok(p[0], p[1], True):
            out.append((f"turn{np.degrees(a0):+.0f}to{np.degrees(a1):+.0f}-{len(out)}", p[0], p[1]))
    return out


def planners(ompl_time: float):
    rows = {
        "graph": dict(planner="graph"),
        "GA, whole path": dict(planner="ga", ga_settings=GASettings(check="path")),
        "GA, paper (waypoints)": dict(planner="ga", ga_settings=GASettings(check="waypoints")),
    }
    try:
        from rmp.planning.ompl import OMPL_AVAILABLE, OMPL_MISSING_REASON, plan_ompl
    except ImportError as exc:  # pragma: no cover - the module itself is part of rmp
        OMPL_AVAILABLE, OMPL_MISSING_REASON = False, str(exc)
    skipped = None
    if OMPL_AVAILABLE:
        for algo, name in (("rrtstar", "OMPL RRT*"), ("bitstar", "OMPL BIT*")):
            rows[name] = dict(ompl=algo, time_limit=ompl_time, fn=plan_ompl)
    else:
        skipped = OMPL_MISSING_REASON
    return rows, skipped


def run_one(spec: dict, est, fmap, start, goal, seed: int = 0, obstacles=None):
    t = time.perf_counter()
    if "ompl" in spec:
        rc = reliable_cicn_at(fmap, float(start[2]))
        r = spec["fn"](
            PAPER,
            est,
            start,
            goal,
            cicn=fmap.cicn,
            reliable_cicn=rc,
            max_p_f=EPS,
            algorithm=spec["ompl"],
            time_limit=spec["time_limit"],
            seed=seed,
            obstacles=obstacles,
        )
    else:
        kw = {k: v for k, v in spec.items() if k in ("planner", "ga_settings")}
        if "ga_settings" in kw:
            kw["ga_settings"] = replace(kw["ga_settings"])
        r = plan_task(PAPER, est, fmap, start, goal, max_p_f=EPS, seed=seed, obstacles=obstacles, **kw)
    return r, time.perf_counter() - t


def obstacle_cases(files: list[str], rows: dict, est, fmap, samples: int) -> list[dict]:
    """Every planner of `rows` (but the waypoint GA) on the paper's tasks with each obstacle file: one row each."""
    out = []
    for f in files:
        ob = load_obstacles(f)
        for tname, (s, g) in TASKS.items():
            s, g = np.array(s), np.array(g)
            for name, spec in rows.items():
                if spec.get("ga_settings") is not None and spec["ga_settings"].check == "waypoints":
                    continue
                row = {"obstacles": f, "n_obstacles": len(ob), "task": tname, "planner": name}
                try:
                    r, el = run_one(spec, est, fmap, s, g, obstacles=ob)
                except RmpError as exc:
                    out.append({**row, "ok": False, "error": str(exc)})
                    continue
                rep = check_path(
                    PAPER_ROBOT,
                    r.waypoints,
                    estimator=est,
                    cicn=fmap.cicn,
                    threshold=r.icn_threshold,
                    max_p_f=EPS,
                    samples=samples,
                    obstacles=ob,
                )
                row.update(
                    ok=bool(rep.feasible),
                    length_m=round(r.path_length, 4),
                    min_clearance_mm=round(1000 * rep.clearance.min, 2),
                    p_f_path=rep.mc.p_f_path,
                    time_s=round(el, 4),
                    violations=rep.violations(),
                )
                if name == "graph":  # once its fields are cached (memory here; disk for a new process)
                    times = [run_one(spec, est, fmap, s, g, obstacles=ob)[0].elapsed_s for _ in range(5)]
                    row["cached_elapsed_s_median"] = round(float(np.median(times)), 4)
                out.append(row)
    return out


def run_tasks(tasks: list, rows: dict, est, fmap, samples: int) -> tuple[dict, dict]:
    """Every planner of `rows` on every task: (per-task results, summary)."""
    from tqdm import tqdm

    results = {name: [] for name in rows}
    for tname, s, g in tqdm(tasks, desc="tasks x planners", unit="task", file=sys.stderr):
        for name, spec in rows.items():
            try:
                r, el = run_one(spec, est, fmap, s, g)
            except RmpError as exc:
                results[name].append({"task": tname, "ok": False, "error": str(exc), "time_s": None})
                continue
            thr = r.icn_threshold
            rep = check_path(
                PAPER_ROBOT, r.waypoints, estimator=est, cicn=fmap.cicn, threshold=thr, max_p_f=EPS, samples=samples
            )
            results[name].append(
                {
                    "task": tname,
                    "ok": bool(rep.feasible),
                    "length_m": r.path_length,
                    "min_icn": rep.min_icn,
                    "max_p_f": rep.max_p_f,
                    "p_f_path": rep.mc.p_f_path,
                    "time_s": el,
                    "bound_length_m": r.bound_length_m,
                    "n_waypoints": len(r.waypoints),
                }
            )
    summary = {}
    graph_ok = {x["task"] for x in results["graph"] if x["ok"]}
    any_ok = {x["task"] for rs in results.values() for x in rs if x["ok"]}
    graph_len = {x["task"]: x["length_m"] for x in results["graph"] if x["ok"]}
    for name, rs in results.items():
        ok = [x for x in rs if x["ok"]]
        lengths = np.array([x["length_m"] for x in rs if "length_m" in x])
        ratio = np.array([x["length_m"] / graph_len[x["task"]] for x in ok if x["task"] in graph_len])
        pq = lambda v: [round(float(q), 4) for q in np.percentile(v, [25, 50, 75])] if len(v) else None
        summary[name] = {
            "tasks": len(rs),
            "success": len(ok),
            "success_rate": round(len(ok) / len(rs), 3),
            "straight_segment_plans": sum(1 for x in ok if x.get("n_waypoints") == 2),
            "length_m_q25_median_q75": pq(lengths),
            "length_vs_graph_q25_median_q75 (successes)": pq(ratio),
            "min_icn_median": round(float(np.median([x["min_icn"] for x in rs if "min_icn" in x])), 4)
            if lengths.size
            else None,
            "max_p_f_median": float(np.median([x["max_p_f"] for x in rs if "max_p_f" in x])) if lengths.size else None,
            "p_f_path_median": float(np.median([x["p_f_path"] for x in rs if "p_f_path" in x]))
            if lengths.size
            else None,
            "p_f_path_max": float(np.max([x["p_f_path"] for x in rs if "p_f_path" in x])) if lengths.size else None,
            "time_s_median": round(float(np.median([x["time_s"] for x in rs if x["time_s"] is not None])), 4)
            if any(x["time_s"] is not None for x in rs)
            else None,
        }
    g = [x for x in results["graph"] if x["ok"]]
    out = {
        "tasks": len(tasks),
        "eps": EPS,
        "graph_succeeds_wherever_any_succeeds": any_ok <= graph_ok,
        "graph_max_p_f_path": max(x["p_f_path"] for x in g) if g else None,
        "graph_min_icn_over_tasks": min(x["min_icn"] for x in g) if g else None,
        "summary": summary,
    }
    return results, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks-per-alpha", type=int, default=20)
    ap.add_argument("--ompl-time", type=float, default=1.0)
    ap.add_argument("--turning", type=int, default=0, help="also N seeded turning tasks (alpha0 != alpha1)")
    ap.add_argument("--samples", type=int, default=40_000)
    ap.add_argument("--figure", default=None, help="write a PNG summary here")
    ap.add_argument("--json", default=None, help="write all per-task results here")
    ap.add_argument(
        "--obstacles",
        nargs="+",
        default=[],
        metavar="FILE.toml",
        help="also the paper's tasks with each of these obstacle files (issue 19)",
    )
    ap.add_argument("--obstacles-only", action="store_true", help="only the obstacle cases")
    ap.add_argument("--replot", metavar="RESULTS.json", help="only redraw --figure from a stored --json")
    args = ap.parse_args()
    if args.replot:
        stored = json.loads(Path(args.replot).read_text())
        if "results" in stored:
            plot(stored["results"], stored["out"]["summary"], args.figure, args.samples)
        if "turning" in stored and "summary" in stored["out"].get("turning", {}):
            plot(
                stored["turning"],
                stored["out"]["turning"]["summary"],
                str(Path(args.figure).with_name(Path(args.figure).stem + "_turning.png")),
                args.samples,
            )
        return
    fmap = load_paper_map()
    est = load_estimator("first-order", PAPER, cicn=fmap.cicn)
    if args.obstacles_only:
        rows, skipped = planners(args.ompl_time)
        plan_task(PAPER, est, fmap, *[np.array(p) for p in next(iter(TASKS.values()))], planner="graph")  # warm-up
        print(
            json.dumps(
                {
                    "obstacle_cases": obstacle_cases(args.obstacles, rows, est, fmap, args.samples),
                    "ompl_time_limit_s": args.ompl_time,
                    "ompl_skipped": skipped,
                },
                indent=2,
            )
        )
        return
    tasks = [(name, np.array(s), np.array(g)) for name, (s, g) in TASKS.items()]
    tasks += random_tasks(fmap, est, args.tasks_per_alpha)
    rows, skipped = planners(args.ompl_time)
    plan_task(PAPER, est, fmap, *tasks[0][1:], planner="ga", ga_settings=GASettings(max_generations=50))  # warm-up
    plan_task(PAPER, est, fmap, *tasks[0][1:], planner="graph")
    results, out = run_tasks(tasks, rows, est, fmap, args.samples)
    out.update({"ompl_time_limit_s": args.ompl_time, "ompl_skipped": skipped})
    if args.obstacles:
        out["obstacle_cases"] = obstacle_cases(args.obstacles, rows, est, fmap, args.samples)
    if args.turning:
        turning_rows = {k: v for k, v in rows.items() if k in ("graph", "GA, whole path")}
        t_results, t_out = run_tasks(turning_tasks(fmap, est, args.turning), turning_rows, est, fmap, args.samples)
        out["turning"] = t_out
    print(json.dumps(out, indent=2))
    if args.json:
        Path(args.json).write_text(
            json.dumps({"out": out, "results": results, **({"turning": t_results} if args.turning else {})}, indent=1)
        )
    if args.figure:
        plot(results, out["summary"], args.figure, args.samples)
        if args.turning:
            plot(
                t_results,
                t_out["summary"],
                str(Path(args.figure).with_name(Path(args.figure).stem + "_turning.png")),
                args.samples,
            )


def plot(results: dict, summary: dict, path: str, n_samples: int = 40_000) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(results)
    graph_len = {x["task"]: x["length_m"] for x in results["graph"] if x["ok"]}
    fig, axes = plt.subplots(1, 3, figsize=(17, 4.8))
    ratios = [
        [x["length_m"] / graph_len[x["task"]] for x in results[n] if x["ok"] and x["task"] in graph_len] for n in names
    ]
    axes[0].boxplot([r if r else [np.nan] for r in ratios], showfliers=True)
    axes[0].axhline(1.0, color="k", lw=0.8)
    axes[0].set_ylabel("path length / graph planner's (successful plans)")
    axes[0].set_title("(a) Length relative to the graph planner")
    # a count of zero is a bound, not 0: drawn at its 95 % upper end (rmp.reliability.intervals), as open triangles
    bound = upper_bound_zero(n_samples)
    pf = [
        [x["p_f_path"] if x["p_f_path"] > 0 else bound for x in results[n] if x.get("p_f_path") is not None]
        for n in names
    ]
    axes[1].boxplot([p if p else [np.nan] for p in pf], showfliers=True)
    for i, n in enumerate(names, start=1):
        zeros = sum(1 for x in results[n] if x.get("p_f_path") == 0)
        if zeros:
            axes[1].plot([i], [bound], "v", mfc="none", mec="C1", ms=9)
            axes[1].annotate(
                f"{zeros}× 0", (i, bound), textcoords="offset points", xytext=(8, -12), fontsize=7, color="C1"
            )
    axes[1].set_yscale("log")
    axes[1].axhline(0.01, color="r", ls=":", label="1 %")
    axes[1].axhline(
        bound, color="C1", ls="--", lw=0.8, label=f"< {bound:.1e}: 0 of {n_samples:,} (95 % bound; N× 0: N plans)"
    )
    axes[1].set_ylabel(f"P_F(path), Monte Carlo, n_s = {n_samples:,}")
    axes[1].set_title("(b) Failure probability of the whole motion")
    axes[1].legend()
    ts = [[x["time_s"] for x in results[n] if x["time_s"] is not None] for n in names]
    axes[2].boxplot([t if t else [np.nan] for t in ts], showfliers=True)
    axes[2].set_yscale("log")
    axes[2].set_ylabel("time per plan [s]")
    axes[2].set_title("(c) Time")
    labels = [f"{n}\n{summary[n]['success']}/{summary[n]['tasks']} ok" for n in names]
    for ax in axes:
        ax.set_xticks(range(1, len(names) + 1), labels, fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    main()
