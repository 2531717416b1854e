"""Reproduction of the paper's Sec. 4.2-4.3 over many seeds, verified by direct Monte Carlo.

Both tasks x both strategies x K seeds; every solution's waypoints get a Monte Carlo P_F
(n_s = 40,000). Statistics are over the n_wp intermediate waypoints X_1..X_8, as in the paper's
Tables 1-4 and its quoted averages (start and goal are the same for every plan and are left out).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from rmp.maps import FailureMap
from rmp.planner import GASettings, PlanResult

TASKS = {
    "task1": ((-0.045, 0.215, math.pi / 6), (0.14, -0.18, math.pi / 6)),
    "task2": ((0.21, -0.035, math.pi / 6), (0.14, -0.18, math.pi / 6)),
}
STRATEGIES = ("reliable", "unreliable")

# The paper's reported values (Tables 1-4 and the text of Sec. 4.2-4.3), for comparison only.
PAPER = {
    ("task1", "reliable"): {"table": 1, "generations": 15_000,
                            "icn": [0.1264, 0.1068, 0.1052, 0.1515, 0.1993, 0.1905, 0.1227, 0.1086],
                            "p_f": [0.0001, 0.0003, 0.0022, 0.0001, 0.0002, 0.0001, 0.0001, 0.0020]},
    ("task2", "reliable"): {"table": 2, "generations": 15_000,
                            "icn": [0.1095, 0.1062, 0.1125, 0.1209, 0.1118, 0.1082, 0.1070, 0.1061],
                            "p_f": [0.0001, 0.0007, 0.0001, 0.0001, 0.0001, 0.0007, 0.0014, 0.0113]},
    ("task1", "unreliable"): {"table": 3, "generations": 12_350,
                              "icn": [0.1007, 0.1252, 0.1797, 0.2185, 0.2021, 0.1651, 0.1052, 0.1008],
                              "p_f": [0.3011, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0057, 0.3424]},
    ("task2", "unreliable"): {"table": 4, "generations": 13_598,
                              "icn": [0.1235, 0.1021, 0.1201, 0.1421, 0.1391, 0.1298, 0.1002, 0.1014],
                              "p_f": [0.0001, 0.0387, 0.0001, 0.0001, 0.0001, 0.0001, 0.4562, 0.2316]},
}
METRICS = ("mean_icn", "min_icn", "mean_p_f_est", "max_p_f_est", "mean_p_f_mc", "max_p_f_mc", "path_length_m",
           "generations", "elapsed_s")


def paper_metrics(task: str, strategy: str) -> dict:
    """The paper's values of METRICS where it reports them (None elsewhere)."""
    p = PAPER[(task, strategy)]
    icn, pf = np.array(p["icn"]), np.array(p["p_f"])
    return {"mean_icn": float(icn.mean()), "min_icn": float(icn.min()), "mean_p_f_est": float(pf.mean()),
            "max_p_f_est": float(pf.max()), "mean_p_f_mc": None, "max_p_f_mc": None, "path_length_m": None,
            "generations": p["generations"], "elapsed_s": None, "table": p["table"]}


@dataclass
class Run:
    task: str
    strategy: str
    seed: int
    result: PlanResult
    p_f_mc: np.ndarray  # (n_wp + 2,) Monte Carlo P_F at every point

    def metrics(self) -> dict:
        r, inner = self.result, slice(1, -1)
        return {"mean_icn": float(r.icn[inner].mean()), "min_icn": float(r.icn[inner].min()),
                "mean_p_f_est": float(r.p_f[inner].mean()), "max_p_f_est": float(r.p_f[inner].max()),
                "mean_p_f_mc": float(self.p_f_mc[inner].mean()), "max_p_f_mc": float(self.p_f_mc[inner].max()),
                "path_length_m": r.path_length, "generations": r.generations, "elapsed_s": r.elapsed_s}


def run_all(m, estimator, fmap: FailureMap, *, seeds: int = 20, settings: GASettings = GASettings(),
            mc_samples: int = 40_000, progress: Callable[[int, int], None] | None = None,
            tasks: dict = TASKS, strategies=STRATEGIES) -> list[Run]:
    """Plan every task x strategy for seeds 0..seeds-1 and verify each by Monte Carlo."""
    from rmp.planner import plan
    from rmp.reliability import monte_carlo
    from rmp.reliable_cicn import reliable_cicn_at

    runs, total = [], len(tasks) * len(strategies) * seeds
    for task, (start, goal) in tasks.items():
        rc = reliable_cicn_at(fmap, start[2])
        for strategy in strategies:
            for seed in range(seeds):
                r = plan(m, estimator, start, goal, strategy=strategy, cicn=fmap.cicn, reliable_cicn=rc,
                         settings=settings, seed=seed)
                mc = monte_carlo(m, r.waypoints, n_samples=mc_samples, cicn=fmap.cicn).p_f
                runs.append(Run(task, strategy, seed, r, mc))
                if progress is not None:
                    progress(len(runs), total)
    return runs


def _stats(v: np.ndarray) -> dict:
    q25, med, q75 = np.percentile(v, [25, 50, 75])
    return {"median": float(med), "q25": float(q25), "q75": float(q75), "min": float(v.min()), "max": float(v.max())}


def summarize(runs: list[Run]) -> dict:
    """{"task/strategy": {"n": K, metric: stats, "paper": {...}}} over the seeds of each group."""
    out = {}
    for task in dict.fromkeys(r.task for r in runs):
        for strategy in dict.fromkeys(r.strategy for r in runs):
            group = [r.metrics() for r in runs if r.task == task and r.strategy == strategy]
            if not group:
                continue
            row = {"n": len(group)}
            for k in METRICS:
                row[k] = _stats(np.array([g[k] for g in group], float))
            row["stopped_by"] = {s: sum(r.result.stopped_by == s for r in runs
                                        if r.task == task and r.strategy == strategy)
                                 for s in ("max_generations", "stall", "cancelled")}
            row["paper"] = paper_metrics(task, strategy) if (task, strategy) in PAPER else None
            out[f"{task}/{strategy}"] = row
    return out


def median_run(runs: list[Run], task: str, strategy: str) -> Run:
    """The run whose Monte Carlo mean waypoint P_F is the median of its group (lower median)."""
    group = sorted((r for r in runs if r.task == task and r.strategy == strategy),
                   key=lambda r: (r.metrics()["mean_p_f_mc"], r.seed))
    return group[(len(group) - 1) // 2]


def findings(summary: dict) -> list[str]:
    """Plain-sentence verdicts on the paper's claims, from the numbers."""
    lines = []
    for task in ("task1", "task2"):
        rel, unr = summary.get(f"{task}/reliable"), summary.get(f"{task}/unreliable")
        if rel is None or unr is None:
            continue
        paper = rel["paper"]["mean_p_f_est"]
        r_med, u_med = rel["mean_p_f_mc"]["median"], unr["mean_p_f_mc"]["median"]
        verdict = "at or below" if r_med <= paper else "above"
        lines.append(f"{task}: reliable median Monte Carlo mean P_F {100 * r_med:.3f} % is {verdict} the paper's "
                     f"{100 * paper:.2f} % (max over seeds {100 * rel['mean_p_f_mc']['max']:.3f} %).")
        ratio = u_med / r_med if r_med > 0 else math.inf
        lines.append(f"{task}: unreliable median {100 * u_med:.3f} % is "
                     + (f"{ratio:.0f}x the reliable one" if math.isfinite(ratio) else "above a reliable median of 0")
                     + (" (at least an order of magnitude, as the paper finds)." if ratio >= 10 else
                        " (less than the paper's order of magnitude; see the spread).")
                     + f" The paper's single unreliable run: {100 * unr['paper']['mean_p_f_est']:.2f} %.")
    return lines


def _cell(s: dict | None, pct: bool, digits: int) -> str:
    if s is None:
        return "-"
    f = (lambda v: f"{100 * v:.{digits}f}") if pct else (lambda v: f"{v:.{digits}f}")
    return f"{f(s['median'])} [{f(s['q25'])}, {f(s['q75'])}] ({f(s['min'])}-{f(s['max'])})"


_ROWS = (("mean ICN", "mean_icn", False, 4), ("min ICN", "min_icn", False, 4),
         ("mean P_F, estimator [%]", "mean_p_f_est", True, 3), ("max P_F, estimator [%]", "max_p_f_est", True, 2),
         ("mean P_F, Monte Carlo [%]", "mean_p_f_mc", True, 3), ("max P_F, Monte Carlo [%]", "max_p_f_mc", True, 2),
         ("path length [m]", "path_length_m", False, 3), ("generations", "generations", False, 0),
         ("time [s]", "elapsed_s", False, 2))


def markdown(summary: dict, meta: dict) -> str:
    lines = [f"# Reproduction of Tables 1-4 ({meta['seeds']} seeds per task and strategy)", "",
             f"Estimator `{meta['estimator']}`, GA settings: the paper's defaults (g_max {meta['settings']['max_generations']}, "
             f"p_ga {meta['settings']['population']}, n_wp {meta['settings']['waypoints']}); Monte Carlo "
             f"verification with n_s = {meta['mc_samples']} at every waypoint; CICN {meta['cicn']}, "
             f"Reliable CICN {meta['reliable_cicn']:.4f} (computed from the map). Statistics over the intermediate "
             "waypoints X_1..X_8, as the paper's tables. Cells: median [25 %, 75 %] (min-max) over seeds; the paper "
             "reports one run (its P_F column is its ANN's estimate).", "", "## Findings", ""]
    lines += [f"- {s}" for s in findings(summary)] + [""]
    for key, row in summary.items():
        task, strategy = key.split("/")
        paper = row["paper"]
        title = f"## {task}, {strategy}" + (f" (paper Table {paper['table']})" if paper else "")
        lines += [title, "", f"stopped by: {row['stopped_by']}", "", "| quantity | this work | paper |", "|---|---|---|"]
        for label, k, pct, digits in _ROWS:
            pv = paper.get(k) if paper else None
            ps = "-" if pv is None else (f"{100 * pv:.{digits}f}" if pct else f"{pv:.{digits}f}")
            lines.append(f"| {label} | {_cell(row[k], pct, digits)} | {ps} |")
        lines.append("")
        lines.append(f"![{task} {strategy}]({task}_{strategy}.png)")
        lines.append("")
    lines += ["## All seeds", "", "![summary](summary.png)", ""]
    return "\n".join(lines)


def plot_summary(runs: list[Run], path: str | Path) -> Path:
    """Per-seed Monte Carlo mean P_F and mean ICN per task and strategy, with the paper's values."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = [(t, s) for t in TASKS for s in STRATEGIES if any(r.task == t and r.strategy == s for r in runs)]
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
    floor = 1e-6
    for i, (t, s) in enumerate(groups):
        ms = [r.metrics() for r in runs if r.task == t and r.strategy == s]
        jitter = np.random.default_rng(i).uniform(-0.15, 0.15, len(ms))
        color = "C0" if s == "reliable" else "C3"
        axes[0].scatter(i + jitter, [max(m["mean_p_f_mc"], floor) for m in ms], color=color, alpha=0.7, s=18)
        axes[1].scatter(i + jitter, [m["mean_icn"] for m in ms], color=color, alpha=0.7, s=18)
        pm = paper_metrics(t, s)
        axes[0].scatter([i], [pm["mean_p_f_est"]], marker="*", s=180, color="k", zorder=3,
                        label="paper (one run)" if i == 0 else None)
        axes[1].scatter([i], [pm["mean_icn"]], marker="*", s=180, color="k", zorder=3)
    for ax in axes:
        ax.set_xticks(range(len(groups)), [f"{t}\n{s}" for t, s in groups])
        ax.grid(alpha=0.3)
    axes[0].set_yscale("log")
    axes[0].set_ylabel(f"mean waypoint P_F, Monte Carlo (0 drawn at {floor:g})")
    axes[0].set_title("(a) Monte Carlo-verified mean P_F per seed")
    axes[0].legend(loc="lower right")
    axes[1].set_ylabel("mean waypoint ICN")
    axes[1].set_title("(b) Mean ICN per seed")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def report_files(out_dir: str | Path, tasks=TASKS, strategies=STRATEGIES) -> list[Path]:
    out_dir = Path(out_dir)
    return [out_dir / n for n in ("report.md", "report.json", "summary.png")] + [
        out_dir / f"{t}_{s}.png" for t in tasks for s in strategies]


def write_report(runs: list[Run], fmap: FailureMap, out_dir: str | Path, meta: dict) -> tuple[list[Path], dict]:
    """report.md, report.json, summary.png and one Figs. 6-9 style figure (median seed) per task/strategy;
    returns the files written and the summary."""
    from rmp.plots import plot_plan

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = summarize(runs)
    written = []
    for key in summary:
        t, s = key.split("/")
        written.append(plot_plan(fmap, median_run(runs, t, s).result, out_dir / f"{t}_{s}.png"))
    written.append(plot_summary(runs, out_dir / "summary.png"))
    doc = {"meta": meta, "summary": summary, "findings": findings(summary),
           "runs": [{"task": r.task, "strategy": r.strategy, "seed": r.seed, **r.metrics(),
                     "waypoints": r.result.waypoints.tolist(), "icn": r.result.icn.tolist(),
                     "p_f": r.result.p_f.tolist(), "p_f_mc": r.p_f_mc.tolist(), "stopped_by": r.result.stopped_by}
                    for r in runs]}
    (out_dir / "report.json").write_text(json.dumps(doc, indent=2))
    (out_dir / "report.md").write_text(markdown(summary, meta))
    return [out_dir / "report.md", out_dir / "report.json"] + written, summary
