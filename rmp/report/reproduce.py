"""Reproduction of the paper's Sec. 4.2-4.3 over many seeds, verified by direct Monte Carlo.

Both tasks x both strategies x both checks x K seeds. The "waypoints" check is the paper's method
(its plans are bit for bit those of the paper's reading); "path" is the whole-path check (default
of `rmp plan`). Every solution gets a Monte Carlo P_F at its waypoints (n_s = 40,000) and the whole-
path report (`rmp.paths.check.check_path`: min ICN and max P_F along the path, P_F(path) by Monte Carlo).
Waypoint statistics are over the n_wp intermediate waypoints X_1..X_8, as in the paper's Tables 1-4
and its quoted averages (start and goal are the same for every plan and are left out).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rmp.errors import InvalidTask
from rmp.maps.failure_map import FailureMap, MapSpec, check_usable, plan_work
from rmp.planning.ga import GASettings, PlanResult
from rmp.planning.task import STRATEGIES
from rmp.reliability.constants import DEFAULT_SAMPLES
from rmp.reliability.intervals import ci95, clopper_pearson, fmt_p, upper_bound_zero

TASKS = {
    "task1": ((-0.045, 0.215, math.pi / 6), (0.14, -0.18, math.pi / 6)),
    "task2": ((0.21, -0.035, math.pi / 6), (0.14, -0.18, math.pi / 6)),
}
CHECKS = ("waypoints", "path")

# The paper's reported values (Tables 1-4 and the text of Sec. 4.2-4.3), for comparison only.
PAPER = {
    ("task1", "reliable"): {
        "table": 1,
        "generations": 15_000,
        "icn": [0.1264, 0.1068, 0.1052, 0.1515, 0.1993, 0.1905, 0.1227, 0.1086],
        "p_f": [0.0001, 0.0003, 0.0022, 0.0001, 0.0002, 0.0001, 0.0001, 0.0020],
    },
    ("task2", "reliable"): {
        "table": 2,
        "generations": 15_000,
        "icn": [0.1095, 0.1062, 0.1125, 0.1209, 0.1118, 0.1082, 0.1070, 0.1061],
        "p_f": [0.0001, 0.0007, 0.0001, 0.0001, 0.0001, 0.0007, 0.0014, 0.0113],
    },
    ("task1", "unreliable"): {
        "table": 3,
        "generations": 12_350,
        "icn": [0.1007, 0.1252, 0.1797, 0.2185, 0.2021, 0.1651, 0.1052, 0.1008],
        "p_f": [0.3011, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0057, 0.3424],
    },
    ("task2", "unreliable"): {
        "table": 4,
        "generations": 13_598,
        "icn": [0.1235, 0.1021, 0.1201, 0.1421, 0.1391, 0.1298, 0.1002, 0.1014],
        "p_f": [0.0001, 0.0387, 0.0001, 0.0001, 0.0001, 0.0001, 0.4562, 0.2316],
    },
}
METRICS = (
    "mean_icn",
    "min_icn",
    "mean_p_f_est",
    "max_p_f_est",
    "mean_p_f_mc",
    "max_p_f_mc",
    "path_length_m",
    "generations",
    "elapsed_s",
    "path_min_icn",
    "path_max_p_f_est",
    "path_mean_p_f_est",
    "path_length_above_1pct_m",
    "path_p_f_mc",
    "path_feasible",
)


def paper_metrics(task: str, strategy: str) -> dict:
    """The paper's values of METRICS where it reports them (None elsewhere)."""
    p = PAPER[(task, strategy)]
    icn, pf = np.array(p["icn"]), np.array(p["p_f"])
    return {
        "mean_icn": float(icn.mean()),
        "min_icn": float(icn.min()),
        "mean_p_f_est": float(pf.mean()),
        "max_p_f_est": float(pf.max()),
        "mean_p_f_mc": None,
        "max_p_f_mc": None,
        "path_length_m": None,
        "generations": p["generations"],
        "elapsed_s": None,
        "table": p["table"],
        **{k: None for k in METRICS if k.startswith("path_")},
    }


@dataclass
class Run:
    task: str
    strategy: str
    seed: int
    result: PlanResult
    p_f_mc: np.ndarray  # (n_wp + 2,) Monte Carlo P_F at every point
    check: str = "waypoints"
    path: dict | None = None  # rmp.paths.check.PathReport.to_dict() with Monte Carlo, segments left out

    @property
    def group(self) -> str:
        return f"{self.task}/{self.strategy}/{self.check}"

    def metrics(self) -> dict:
        r, inner, p = self.result, slice(1, -1), self.path or {}
        return {
            "mean_icn": float(r.icn[inner].mean()),
            "min_icn": float(r.icn[inner].min()),
            "mean_p_f_est": float(r.p_f[inner].mean()),
            "max_p_f_est": float(r.p_f[inner].max()),
            "mean_p_f_mc": float(self.p_f_mc[inner].mean()),
            "max_p_f_mc": float(self.p_f_mc[inner].max()),
            "path_length_m": r.path_length,
            "generations": r.generations,
            "elapsed_s": r.elapsed_s,
            "path_min_icn": p.get("min_icn"),
            "path_max_p_f_est": p.get("max_p_f"),
            "path_mean_p_f_est": p.get("mean_p_f"),
            "path_length_above_1pct_m": p.get("length_above_1pct_m"),
            "path_p_f_mc": p.get("p_f_path"),
            "path_feasible": float(p["feasible"]) if p else None,
        }


def tasks_for(robot, estimator) -> tuple[dict, list[str]]:
    """The paper's tasks that are valid for a robot (both endpoints in its workspace with ICN > CICN), and why
    the others are not. NoUsableWorkspace (one line) when the robot has none; InvalidTask when no task is valid."""
    from rmp.errors import RmpError
    from rmp.planning.ga import validate_task

    ok, skipped = {}, []
    for name, (start, goal) in TASKS.items():
        try:
            validate_task(robot.manipulator, estimator, start, goal, "unreliable", robot.cicn, robot.cicn)
        except RmpError as exc:
            skipped.append(f"{name} skipped for {robot.name}: {exc}")
            continue
        ok[name] = (start, goal)
    if not ok:
        spec = MapSpec(cicn=robot.cicn)
        check_usable(plan_work(robot.manipulator, spec, robot.uncertainty)[1], spec.alphas, spec.cicn)
        raise InvalidTask(f"neither paper task is valid for {robot.name}: {'; '.join(skipped)}")
    return ok, skipped


def run_all(
    m,
    estimator,
    fmap: FailureMap,
    *,
    seeds: int = 20,
    settings: GASettings = GASettings(),
    mc_samples: int = DEFAULT_SAMPLES,
    progress: Callable[[int, int], None] | None = None,
    tasks: dict = TASKS,
    strategies=STRATEGIES,
    checks=CHECKS,
    uncertainty=None,
) -> list[Run]:
    """Plan every task x strategy x check for seeds 0..seeds-1 and verify each by Monte Carlo (waypoints
    and whole path, n_s = mc_samples)."""
    from dataclasses import replace

    from rmp.arch import uncertainty_of
    from rmp.maps.reliable_cicn import reliable_cicn_at
    from rmp.paths.check import check_path_of
    from rmp.planning.ga import plan
    from rmp.reliability.monte_carlo import monte_carlo_of

    u = uncertainty_of(m, uncertainty)
    runs, total = [], len(tasks) * len(strategies) * len(checks) * seeds
    for task, (start, goal) in tasks.items():
        rc = reliable_cicn_at(fmap, start[2])
        for strategy in strategies:
            for check in checks:
                for seed in range(seeds):
                    r = plan(
                        m,
                        estimator,
                        start,
                        goal,
                        strategy=strategy,
                        cicn=fmap.cicn,
                        reliable_cicn=rc,
                        settings=replace(settings, check=check),
                        seed=seed,
                    )
                    mc = monte_carlo_of(m, r.waypoints, uncertainty=u, n_samples=mc_samples, cicn=fmap.cicn).p_f
                    assert r.path is not None  # the GA checks the path it returns
                    rep = check_path_of(
                        m,
                        r.waypoints,
                        estimator,
                        uncertainty=u,
                        cicn=fmap.cicn,
                        threshold=r.threshold,
                        threshold_name=r.path.threshold_name,
                        max_p_f=r.max_p_f,
                        n_samples=mc_samples,
                    )
                    d = rep.to_dict()
                    d.pop("segments")
                    runs.append(Run(task, strategy, seed, r, mc, check, d))
                    if progress is not None:
                        progress(len(runs), total)
    return runs


def _stats(v: np.ndarray) -> dict | None:
    if np.isnan(v).any():
        return None
    q25, med, q75 = np.percentile(v, [25, 50, 75])
    return {"median": float(med), "q25": float(q25), "q75": float(q75), "min": float(v.min()), "max": float(v.max())}


def summarize(runs: list[Run]) -> dict:
    """{"task/strategy/check": {"n": K, metric: stats, "paper": {...}}} over the seeds of each group."""
    out: dict[str, dict[str, Any]] = {}
    for key in dict.fromkeys(r.group for r in runs):
        members = [r for r in runs if r.group == key]
        group = [r.metrics() for r in members]
        row: dict[str, Any] = {"n": len(group)}
        for k in METRICS:
            row[k] = _stats(np.array([np.nan if g[k] is None else g[k] for g in group], float))
        row["stopped_by"] = {
            s: sum(r.result.stopped_by == s for r in members) for s in ("max_generations", "stall", "cancelled")
        }
        task, strategy, _ = key.split("/")
        row["paper"] = paper_metrics(task, strategy) if (task, strategy) in PAPER else None
        out[key] = row
    return out


def median_run(runs: list[Run], task: str, strategy: str, check: str = "waypoints") -> Run:
    """The run whose Monte Carlo P_F(path) (then mean waypoint P_F) is the median of its group (lower median)."""
    group = sorted(
        (r for r in runs if r.group == f"{task}/{strategy}/{check}"),
        key=lambda r: (r.metrics()["path_p_f_mc"] or 0.0, r.metrics()["mean_p_f_mc"], r.seed),
    )
    return group[(len(group) - 1) // 2]


def findings(summary: dict, n_mc: int | None = None) -> list[str]:
    """Plain-sentence verdicts on the paper's claims and on what the whole-path check changes, from the numbers;
    a Monte Carlo median of zero (n_mc robots) is written as its 95 % bound."""
    lines = []
    pct = lambda v: mc_text(v, n_mc) if n_mc else f"{100 * v:.3g} %"  # noqa: E731
    for task in ("task1", "task2"):
        rel, unr = summary.get(f"{task}/reliable/waypoints"), summary.get(f"{task}/unreliable/waypoints")
        if rel is not None and unr is not None:
            paper = rel["paper"]["mean_p_f_est"]
            r_med, u_med = rel["mean_p_f_mc"]["median"], unr["mean_p_f_mc"]["median"]
            verdict = "at or below" if r_med <= paper else "above"
            lines.append(
                f"{task}, paper's method (waypoint check): reliable median Monte Carlo mean waypoint P_F "
                f"{pct(r_med)} is {verdict} the paper's {100 * paper:.3g} % (its ANN's estimate); unreliable "
                f"{pct(u_med)}."
            )
        for strategy in STRATEGIES:
            w, pth = summary.get(f"{task}/{strategy}/waypoints"), summary.get(f"{task}/{strategy}/path")
            if w is None or w["path_min_icn"] is None:
                continue
            n = w["n"]
            feas_w = sum_feasible(w)
            line = (
                f"{task}, {strategy}, along the whole path: the waypoint check gives {int(feas_w)} of {n} plans "
                f"that stay reliable between the waypoints (median min ICN {w['path_min_icn']['median']:.4f}, "
                f"median P_F(path) {pct(w['path_p_f_mc']['median'])})"
            )
            if pth is not None and pth["path_min_icn"] is not None:
                dl = pth["path_length_m"]["median"] / w["path_length_m"]["median"] - 1
                line += (
                    f"; the path check gives {int(sum_feasible(pth))} of {pth['n']} (median min ICN "
                    f"{pth['path_min_icn']['median']:.4f}, median P_F(path) {pct(pth['path_p_f_mc']['median'])}),"
                    f" at {100 * dl:+.1f} % median length and {pth['elapsed_s']['median']:.2f} s against "
                    f"{w['elapsed_s']['median']:.2f} s per plan."
                )
            lines.append(line)
    return lines


def sum_feasible(row: dict) -> float:
    """How many runs of a group pass the whole-path check (stored per group as the 'feasible' counts)."""
    return float(row.get("n_feasible", 0))


def _cell(s: dict | None, pct: bool, digits: int, n_mc: int | None = None) -> str:
    """median [25 %, 75 %] (min-max); a Monte Carlo cell (n_mc robots) writes a zero as its 95 % bound,
    "< 0.0092", and gives the median's exact 95 % interval."""
    if s is None:
        return "-"
    f = (lambda v: f"{100 * v:.{digits}f}") if pct else (lambda v: f"{v:.{digits}f}")
    if n_mc is None:
        return f"{f(s['median'])} [{f(s['q25'])}, {f(s['q75'])}] ({f(s['min'])}-{f(s['max'])})"
    bound = f"< {100 * upper_bound_zero(n_mc):.2g}"
    g = lambda v: bound if v == 0 else f(v)  # noqa: E731
    med = s["median"]
    return f"{g(med)} [{g(s['q25'])}, {g(s['q75'])}] ({g(s['min'])}-{g(s['max'])}); median: {mc_text(med, n_mc)}"


def mc_text(v: float, n: int) -> str:
    """A Monte Carlo fraction of n robots in %: with at most one failed robot behind it (a median of 0 and 1 is
    half a robot) its 95 % upper bound ("< 0.014 % (95 %)"), else the value and its exact interval."""
    k = math.ceil(v * n - 1e-9)
    if k <= 1:
        return f"< {100 * float(clopper_pearson(k, n)[1]):.2g} % (95 %)"
    return fmt_p(v, ci95(v, n), percent=True)


MC_KEYS = ("mean_p_f_mc", "max_p_f_mc", "path_p_f_mc")  # Monte Carlo fractions of n_s robots


_ROWS = (
    ("mean ICN (waypoints)", "mean_icn", False, 4),
    ("min ICN (waypoints)", "min_icn", False, 4),
    ("mean P_F at waypoints, estimator [%]", "mean_p_f_est", True, 3),
    ("max P_F at waypoints, estimator [%]", "max_p_f_est", True, 2),
    ("mean P_F at waypoints, Monte Carlo [%]", "mean_p_f_mc", True, 3),
    ("max P_F at waypoints, Monte Carlo [%]", "max_p_f_mc", True, 2),
    ("**min ICN along the path**", "path_min_icn", False, 4),
    ("**max P_F along the path, estimator [%]**", "path_max_p_f_est", True, 3),
    ("mean P_F along the path, estimator [%]", "path_mean_p_f_est", True, 3),
    ("length with P_F > 1 % [mm]", "path_length_above_1pct_m", False, 4),
    ("**P_F(path), Monte Carlo [%]**", "path_p_f_mc", True, 3),
    ("path length [m]", "path_length_m", False, 3),
    ("generations", "generations", False, 0),
    ("time [s]", "elapsed_s", False, 2),
)


def markdown(summary: dict, meta: dict) -> str:
    lines = [
        f"# Reproduction of Tables 1-4 ({meta['seeds']} seeds per task, strategy and check)",
        "",
        f"Estimator `{meta['estimator']}`, GA settings: the paper's defaults "
        f"(g_max {meta['settings']['max_generations']}, "
        f"p_ga {meta['settings']['population']}, n_wp {meta['settings']['waypoints']}); Monte Carlo "
        f"verification with n_s = {meta['mc_samples']} at every waypoint and of the whole path; CICN {meta['cicn']}, "
        f"Reliable CICN {meta['reliable_cicn']:.4f} (computed from the map). Two checks: **waypoints** is the "
        "paper's method (penalties at the 10 points only); **path** scores the whole motion (rmp's default). "
        "Waypoint rows are over the intermediate waypoints X_1..X_8, as the paper's tables; path rows cover "
        "every point of the motion (`rmp check-path`: 0.5 mm, refined). Cells: median [25 %, 75 %] (min-max) "
        "over seeds; the paper reports one run (its P_F column is its ANN's estimate). Monte Carlo cells: a zero "
        f"(no failed robot among {meta['mc_samples']:,}) is written as its exact 95 % upper bound "
        f"(< {100 * upper_bound_zero(meta['mc_samples']):.2g} %), never as 0; the median's exact (Clopper-Pearson) "
        "interval (or, with at most one failed robot, its upper bound) follows.",
        "",
        "## Findings",
        "",
    ]
    lines += [f"- {s}" for s in findings(summary, meta.get("mc_samples"))] + [""]
    for key, row in summary.items():
        task, strategy, check = key.split("/")
        paper = row["paper"]
        title = f"## {task}, {strategy}, {check} check" + (f" (paper Table {paper['table']})" if paper else "")
        lines += [
            title,
            "",
            f"stopped by: {row['stopped_by']}; reliable along the whole path: "
            f"{int(row.get('n_feasible', 0))} of {row['n']}",
            "",
            "| quantity | this work | paper |",
            "|---|---|---|",
        ]
        for label, k, pct, digits in _ROWS:
            pv = paper.get(k) if paper else None
            ps = "-" if pv is None else (f"{100 * pv:.{digits}f}" if pct else f"{pv:.{digits}f}")
            cell = row[k]
            if k == "path_length_above_1pct_m" and cell is not None:
                cell = {q: 1000 * v for q, v in cell.items()}
                lines.append(f"| {label} | {_cell(cell, False, 1)} | {ps} |")
                continue
            lines.append(
                f"| {label} | {_cell(cell, pct, digits, meta['mc_samples'] if k in MC_KEYS else None)} | {ps} |"
            )
        lines.append("")
        lines.append(f"![{task} {strategy} {check}]({task}_{strategy}_{check}.png)")
        lines.append("")
    lines += ["## All seeds", "", "![summary](summary.png)", ""]
    return "\n".join(lines)


def plot_summary(runs: list[Run], path: str | Path, n_mc: int = DEFAULT_SAMPLES) -> Path:
    """Per-seed P_F at the waypoints and of the whole path, and min ICN along the path, per group. A Monte Carlo
    zero (no failed robot among n_mc) is drawn at its exact 95 % upper bound as an open triangle."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = list(dict.fromkeys(r.group for r in runs))
    fig, axes = plt.subplots(1, 3, figsize=(19, 5.4))
    floor = upper_bound_zero(n_mc)
    for i, key in enumerate(groups):
        ms = [r.metrics() for r in runs if r.group == key]
        jitter = np.random.default_rng(i).uniform(-0.15, 0.15, len(ms))
        color = "C0" if "/reliable/" in key else "C3"
        marker = "o" if key.endswith("/path") else "s"
        for ax, k in ((axes[0], "mean_p_f_mc"), (axes[1], "path_p_f_mc")):
            v = np.array([m[k] or 0.0 for m in ms])
            ax.scatter((i + jitter)[v > 0], v[v > 0], color=color, marker=marker, alpha=0.7, s=18)
            ax.scatter(
                (i + jitter)[v == 0],
                np.full((v == 0).sum(), floor),
                facecolors="none",
                edgecolors=color,
                marker="v",
                alpha=0.9,
                s=26,
            )
        axes[2].scatter(i + jitter, [m["path_min_icn"] or 0.0 for m in ms], color=color, marker=marker, alpha=0.7, s=18)
        task, strategy, check = key.split("/")
        if check == "waypoints":
            axes[0].scatter(
                [i],
                [paper_metrics(task, strategy)["mean_p_f_est"]],
                marker="*",
                s=180,
                color="k",
                zorder=3,
                label="paper (one run, its estimate)" if i == 0 else None,
            )
    labels = [k.replace("/", "\n") for k in groups]
    for ax in axes:
        ax.set_xticks(range(len(groups)), labels, fontsize=7)
        ax.grid(alpha=0.3)
    for ax in axes[:2]:
        ax.set_yscale("log")
    axes[0].set_ylabel(f"mean waypoint P_F, Monte Carlo\n(▽: no failure, at its 95 % bound {floor:.2g})")
    axes[0].set_title("(a) What the paper scores: P_F at the waypoints")
    axes[0].legend(loc="lower right")
    axes[1].set_ylabel(f"P_F(path), Monte Carlo\n(▽: no failure, at its 95 % bound {floor:.2g})")
    axes[1].set_title("(b) What the robot runs: P_F of the whole motion")
    axes[2].axhline(0.1, color="k", ls=":", label="CICN")
    axes[2].set_ylabel("min nominal ICN along the path")
    axes[2].set_title("(c) Closest approach to a singularity")
    axes[2].legend(loc="lower right")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def report_files(out_dir: str | Path, tasks=TASKS, strategies=STRATEGIES, checks=CHECKS) -> list[Path]:
    out_dir = Path(out_dir)
    return [out_dir / n for n in ("report.md", "report.json", "summary.png")] + [
        out_dir / f"{t}_{s}_{c}.png" for t in tasks for s in strategies for c in checks
    ]


def write_report(runs: list[Run], fmap: FailureMap, out_dir: str | Path, meta: dict) -> tuple[list[Path], dict]:
    """report.md, report.json, summary.png and one Figs. 6-9 style figure (median seed) per group;
    returns the files written and the summary."""
    from rmp.report.plots import plot_plan

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = summarize(runs)
    for key, row in summary.items():
        row["n_feasible"] = sum(bool(r.path and r.path["feasible"]) for r in runs if r.group == key)
    written = []
    for key in summary:
        t, s, c = key.split("/")
        written.append(plot_plan(fmap, median_run(runs, t, s, c).result, out_dir / f"{t}_{s}_{c}.png"))
    written.append(plot_summary(runs, out_dir / "summary.png", int(meta.get("mc_samples", DEFAULT_SAMPLES))))
    doc = {
        "meta": meta,
        "summary": summary,
        "findings": findings(summary, meta.get("mc_samples")),
        "runs": [
            {
                "task": r.task,
                "strategy": r.strategy,
                "check": r.check,
                "seed": r.seed,
                **r.metrics(),
                "waypoints": r.result.waypoints.tolist(),
                "icn": r.result.icn.tolist(),
                "p_f": r.result.p_f.tolist(),
                "p_f_mc": r.p_f_mc.tolist(),
                "stopped_by": r.result.stopped_by,
                "path": r.path,
            }
            for r in runs
        ],
    }
    (out_dir / "report.json").write_text(json.dumps(doc, indent=2))
    (out_dir / "report.md").write_text(markdown(summary, meta))
    return [out_dir / "report.md", out_dir / "report.json"] + written, summary
