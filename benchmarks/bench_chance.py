"""The chance constraint on the whole motion: P_F(path) against the per-point EPS, and `--max-p-f-path` verified.

For the paper's two tasks (rmp.report.reproduce.TASKS), reliable strategy:
1. P_F(path) of the graph planner's and the GA's plan at per-point EPS 1e-5 .. 1e-2 (path Monte Carlo,
   n_s = 200,000, seed 1), with exact 95 % intervals: docs/figures/p_f_path_vs_eps.png.
2. Each task planned by both planners with max_p_f_path = 3e-4 (`rmp.planning.chance`, seed 0), then P_F(path) of the
   returned plan by an independent path Monte Carlo of 200,000 robots (seed 12345).
Results in docs/chance_constraint.json.

    python benchmarks/bench_chance.py [--max-p-f-path 3e-4]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rmp.errors import InvalidTask  # noqa: E402
from rmp.io.assets import estimator_for, map_for  # noqa: E402
from rmp.io.robot import PAPER_ROBOT  # noqa: E402
from rmp.paths.check import check_path  # noqa: E402
from rmp.planning.chance import plan_with_path_bound  # noqa: E402
from rmp.planning.run import run_plan  # noqa: E402
from rmp.reliability.intervals import ci95, fmt_p  # noqa: E402
from rmp.report.reproduce import TASKS  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
N_CHECK = 200_000
EPS_GRID = [1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2]


def path_mc(result, est, fmap, seed: int, n: int = N_CHECK) -> tuple[float, list[float]]:
    rep = check_path(
        PAPER_ROBOT,
        result.waypoints,
        estimator=est,
        cicn=fmap.cicn,
        threshold=result.icn_threshold,
        samples=n,
        seed=seed,
    )
    return rep.mc.p_f_path, ci95(rep.mc.p_f_path, n)


def figure(out: dict, max_p_f_path: float) -> None:
    """P_F(path) against the per-point EPS, both tasks and planners (docs/figures/p_f_path_vs_eps.png)."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, task in zip(axes, TASKS):
        for planner, mk in (("graph", "o-"), ("ga", "s--")):
            rows = [r for r in out["sweep"] if r["task"] == task and r["planner"] == planner and r["plan"]]
            e = np.array([r["eps"] for r in rows])
            p = np.array([r["p_f_path"] for r in rows])
            lo = np.array([r["p_f_path_ci95"][0] for r in rows])
            hi = np.array([r["p_f_path_ci95"][1] for r in rows])
            shown = np.where(p > 0, p, hi)  # a zero count is drawn at its upper bound, open marker
            ax.errorbar(e, shown, yerr=[shown - lo, hi - shown], fmt=mk, capsize=3, label=f"{planner}: P_F(path)")
            ax.plot(e[p == 0], hi[p == 0], "v", mfc="none", color="k")
        ax.plot(EPS_GRID, EPS_GRID, ":", color="grey", label="P_F(path) = EPS")
        ax.axhline(max_p_f_path, color="r", lw=0.8, label=f"EPS_PATH {max_p_f_path:g}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("per-point EPS (--max-p-f)")
        ax.set_title(f"paper {task}: P_F(path), n_s = 200,000, exact 95 % intervals", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("P_F(path) (v: zero failures, drawn at the bound)")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(ROOT / "docs" / "figures" / "p_f_path_vs_eps.png", dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-p-f-path", type=float, default=3e-4, help="EPS_PATH (default 3e-4)")
    ap.add_argument("--figure-only", action="store_true", help="redraw the figure from docs/chance_constraint.json")
    a = ap.parse_args()
    if a.figure_only:
        figure(json.loads((ROOT / "docs" / "chance_constraint.json").read_text()), a.max_p_f_path)
        return
    fmap = map_for(PAPER_ROBOT)
    est = estimator_for(PAPER_ROBOT, "first-order")
    out = {"n_check": N_CHECK, "sweep_seed": 1, "check_seed": 12345, "sweep": [], "bound": []}
    for task, (start, goal) in TASKS.items():
        for planner in ("graph", "ga"):

            def plan_at(eps, start=start, goal=goal, planner=planner):  # this iteration's task and planner
                return run_plan(start, goal, planner=planner, max_p_f=eps, fmap=fmap)[1]

            for eps in EPS_GRID:
                try:
                    res = plan_at(eps)
                except InvalidTask as exc:
                    out["sweep"].append({"task": task, "planner": planner, "eps": eps, "plan": False, "why": str(exc)})
                    continue
                p, iv = path_mc(res, est, fmap, seed=1)
                out["sweep"].append(
                    {
                        "task": task,
                        "planner": planner,
                        "eps": eps,
                        "plan": True,
                        "feasible": res.feasible,
                        "length_m": res.path_length,
                        "max_p_bar_f": res.path.max_p_f,
                        "p_f_path": p,
                        "p_f_path_ci95": iv,
                    }
                )
                print(f"{task} {planner} EPS {eps:g}: P_F(path) {fmt_p(p, iv)}, length {res.path_length:.4f} m")
            t0 = time.perf_counter()
            b = plan_with_path_bound(
                plan_at,
                PAPER_ROBOT.manipulator,
                est,
                uncertainty=PAPER_ROBOT.uncertainty,
                cicn=fmap.cicn,
                max_p_f_path=a.max_p_f_path,
                eps0=1e-3,
                seed=0,
            )
            elapsed = time.perf_counter() - t0
            p, iv = path_mc(b.result, est, fmap, seed=12345)
            out["bound"].append(
                {
                    "task": task,
                    "planner": planner,
                    **b.to_dict(),
                    "length_m": b.result.path_length,
                    "elapsed_s": elapsed,
                    "independent_p_f_path": p,
                    "independent_ci95": iv,
                }
            )
            print(
                f"{task} {planner} --max-p-f-path {a.max_p_f_path:g}: EPS {b.eps:.3g}, "
                f"planning {fmt_p(b.p_f_path, b.ci95)}"
                f" (n_s {b.n_samples}); independent 200,000: {fmt_p(p, iv)}; {elapsed:.1f} s, {len(b.tries)} plans"
            )
    (ROOT / "docs" / "chance_constraint.json").write_text(json.dumps(out, indent=2))
    figure(out, a.max_p_f_path)
    print("wrote docs/chance_constraint.json, docs/figures/p_f_path_vs_eps.png")


if __name__ == "__main__":
    main()
