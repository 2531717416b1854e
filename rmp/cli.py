"""The ``rmp`` command: the headless scripted mode.

Every command turns an `RmpError` (bad input, bad file) into one line on stderr and exit 2.
Numbers may be written as expressions (``pi/6``, ``-pi/12``).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import sys
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from rmp import __version__
from rmp.constants import DEFAULT_SAMPLES
from rmp.errors import InvalidParameter, InvalidPose, RmpError
from rmp.numbers import parse_number
from rmp.guard import debug_enabled, describe_failure, run_guarded  # noqa: F401  (re-exported)

_NEG = re.compile(r"^-(\d|\.|\(|pi|e\b|tau)")


class OneLineParser(argparse.ArgumentParser):
    """argparse whose errors are one line (an InvalidParameter: exit 2 in `main`)."""

    def error(self, message: str) -> None:  # one line, exit 2
        raise InvalidParameter(f"{self.prog}: {message}")


def protect_negative(argv: Sequence[str]) -> list[str]:
    """ "-pi/6" would look like an option to argparse; a leading space keeps it a value."""
    return [" " + a if _NEG.match(a) else a for a in argv]


def _typed(fn: Callable[[str], float]) -> Callable[[str], float]:
    """An argparse type whose error message is ours (argparse otherwise says only "invalid value")."""

    def parse(text: str):
        try:
            return fn(text)
        except InvalidParameter as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = fn.__name__
    return parse


@_typed
def number(text: str) -> float:
    return parse_number(text)


def threshold_value(text: str):
    """--threshold: a number, or the word 'reliable'."""
    return "reliable" if text.strip().lower() == "reliable" else number(text)


def _integer(text: str) -> int:
    v = parse_number(text)
    if v != int(v):
        raise InvalidParameter(f"not an integer: {text.strip()!r}")
    if abs(v) > 2**63:
        raise InvalidParameter(f"integer out of range: {text.strip()!r}")
    return int(v)


integer = _typed(_integer)


@_typed
def seed_value(text: str) -> int:
    """A random seed: an integer in [0, 2**63)."""
    v = _integer(text)
    if not 0 <= v < 2**63:
        raise InvalidParameter(f"a seed must be an integer in [0, 2**63), got {text.strip()!r}")
    return v


def read_poses_csv(path: str | Path) -> np.ndarray:
    """Poses from a CSV with header ``x,y,alpha`` (angles in radians), (N, 3)."""
    p = Path(path)
    if not p.is_file():
        raise InvalidParameter(f"poses file not found: {p}")
    try:
        return _read_poses_csv(p)
    except UnicodeDecodeError:
        raise InvalidParameter(f"{p}: not a text CSV file (header x,y,alpha)") from None


def _read_poses_csv(p: Path) -> np.ndarray:
    with p.open(newline="") as f:
        reader = csv.DictReader(f)
        cols = [c.strip() for c in (reader.fieldnames or [])]
        if cols[:3] != ["x", "y", "alpha"]:
            raise InvalidParameter(f"{p}: header must be x,y,alpha, got {','.join(cols) or 'nothing'}")
        rows = []
        for n, row in enumerate(reader, start=2):
            try:
                rows.append([parse_number(row[k]) for k in reader.fieldnames[:3]])
            except (RmpError, TypeError):
                raise InvalidPose(f"{p}:{n}: bad pose row {list(row.values())}") from None
    if not rows:
        raise InvalidParameter(f"{p}: no poses")
    return np.asarray(rows)


def robot_of(args: argparse.Namespace):
    """The `--robot` file's robot (default: the paper's 3RRR)."""
    from rmp.robot import load_robot

    return load_robot(getattr(args, "robot", None))


def robot_map(robot, path: str | None = None):
    """The robot's map (`--map`, the shipped one, or built on first use with a progress bar and cached)."""
    from rmp.assets import cache_dir, map_for

    bar = None

    def progress(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            print(f"rmp: building the map of {robot.name} ({robot.hash}) once; it is cached in {cache_dir()}",
                  file=sys.stderr)
            bar = _progress(total, "map (first use)")
        bar.n = done
        bar.refresh()

    try:
        return map_for(robot, path=Path(path) if path else None, progress=progress)
    finally:
        if bar is not None:
            bar.close()


def add_robot_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", metavar="FILE.toml",
                   help="the robot: geometry, tolerances and CICN (default: the paper's, assets/robots/paper.toml)")


def collect_poses(args: argparse.Namespace) -> np.ndarray:
    poses = [list(p) for p in (args.pose or [])]
    out = np.asarray(poses, float).reshape(-1, 3)
    if args.poses_file:
        out = np.vstack([out, read_poses_csv(args.poses_file)])
    if len(out) == 0:
        raise InvalidParameter("give at least one --pose X Y ALPHA or a --poses-file")
    from rmp.poses import as_poses

    return as_poses(out)


def _add_pose_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--pose", nargs=3, type=number, action="append", metavar=("X", "Y", "ALPHA"),
                   help="a pose: x [m], y [m], alpha [rad]; repeatable")
    p.add_argument("--poses-file", metavar="FILE.csv", help="CSV with header x,y,alpha")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def _fmt_table(rows: list[dict], cols: Sequence[str]) -> str:
    def f(v):
        return ("yes" if v else "no") if isinstance(v, bool) else f"{v:.6g}" if isinstance(v, float) else str(v)

    cells = [[f(r[c]) for c in cols] for r in rows]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(cols)]
    lines = ["  ".join(c.rjust(w) for c, w in zip(cols, widths))]
    lines += ["  ".join(v.rjust(w) for v, w in zip(row, widths)) for row in cells]
    return "\n".join(lines)


def cmd_evaluate(args: argparse.Namespace) -> int:
    from rmp.reliability import check_cicn, check_samples, check_workload, monte_carlo

    robot = robot_of(args)
    m, u = robot.manipulator, robot.uncertainty
    args.cicn = robot.cicn if args.cicn is None else args.cicn
    poses = collect_poses(args)
    check_samples(args.samples)
    check_cicn(args.cicn)
    check_workload(len(poses), args.samples)
    chunk = max(1, int(2e8 // args.samples))  # about 4 s of work per progress step
    if len(poses) <= chunk:
        est = monte_carlo(m, poses, uncertainty=u, n_samples=args.samples, cicn=args.cicn, seed=args.seed,
                          method=args.method, backend=args.backend)
    else:  # common random numbers: a pose's result does not depend on its chunk
        from dataclasses import fields, replace

        from tqdm import tqdm

        parts = [monte_carlo(m, poses[a:a + chunk], uncertainty=u, n_samples=args.samples, cicn=args.cicn,
                             seed=args.seed, method=args.method, backend=args.backend)
                 for a in tqdm(range(0, len(poses), chunk), desc="Monte Carlo", unit="chunk", file=sys.stderr)]
        arrays = {f.name: np.concatenate([getattr(p, f.name) for p in parts]) for f in fields(parts[0])
                  if isinstance(getattr(parts[0], f.name), np.ndarray)}
        est = replace(parts[0], **arrays)
    rows = est.rows()
    if args.json:
        print(json.dumps({"robot": robot.to_dict(), "cicn": est.cicn, "n_samples": est.n_samples, "seed": est.seed,
                          "method": est.method, "poses": rows}, indent=2))
    else:
        for r, se in zip(rows, est.se_count):
            r["se_count"] = float(se)
        print(f"Monte Carlo: n_s = {est.n_samples}, seed = {est.seed}, CICN = {est.cicn}, p_f by {est.method} "
              f"(eq. 6 applied)")
        print(_fmt_table(rows, ["x", "y", "alpha", "in_workspace", "icn", "p_ws", "p_icn", "p_f", "p_f_count",
                                "se_count", "p_f_gaussian", "icn_mean", "icn_std"]))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="rmp", description="Reliable motion planning for a 3RRR parallel manipulator.")
    parser.add_argument("--version", action="version", version=f"rmp {__version__}")
    parser.epilog = "Any failure prints one line; add --debug (or set RMP_DEBUG=1) to see the traceback."
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)

    p = sub.add_parser("evaluate", help="Monte Carlo failure probabilities of given poses")
    _add_pose_args(p)
    p.add_argument("--samples", type=integer, default=DEFAULT_SAMPLES, help="n_s, samples per pose (default 40000)")
    p.add_argument("--cicn", type=number, default=None, help="critical ICN (default: the robot's, 0.1 for the paper's)")
    p.add_argument("--seed", type=seed_value, default=0, help="random seed (default 0)")
    add_robot_arg(p)
    p.add_argument("--method", choices=("count", "gaussian"), default="count",
                   help="estimate reported as p_f (default count)")
    p.add_argument("--backend", choices=("auto", "numba", "torch"), default="auto",
                   help="Monte Carlo carrier: numba (CPU), torch (CUDA when present); auto picks")
    p.set_defaults(func=cmd_evaluate)

    for register in _EXTRA_COMMANDS:
        register(sub)
    return parser


_EXTRA_COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = []


def _progress(total: int, desc: str):
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="cell", file=sys.stderr, dynamic_ncols=True, mininterval=0.5)


def map_workload(spec, reach: float) -> float:
    """ICN evaluations of a map build: lattice nodes in the reach disk x alphas / 3 (symmetry) x n_s."""
    nodes = np.pi * reach**2 / (spec.resolution**2 * np.sqrt(3) / 2)
    return nodes * len(spec.alphas) / 3 * spec.n_samples


def cmd_maps_build(args: argparse.Namespace) -> int:
    from rmp.maps import MapSpec, build_map, reach_radius
    from rmp.outputs import Outputs
    from rmp.reliability import MAX_EVALUATIONS

    robot = robot_of(args)
    args.cicn = robot.cicn if args.cicn is None else args.cicn
    outs = Outputs(force=args.force)
    out = outs.add("--out", args.out, (".npz",))
    outs.check()
    if not 0.0005 <= args.resolution <= 0.05:
        raise InvalidParameter(f"--resolution must lie in [0.0005, 0.05] m, got {args.resolution}")
    if args.workers is not None and not 1 <= args.workers <= 64:
        raise InvalidParameter(f"--workers must be an integer in [1, 64], got {args.workers}")
    spec = MapSpec(alphas=tuple(args.alphas), resolution=args.resolution, n_samples=args.samples, seed=args.seed,
                   cicn=args.cicn)
    work = map_workload(spec, reach_radius(robot.manipulator))
    if work > MAX_EVALUATIONS:
        raise InvalidParameter(f"this map needs about {work:.2g} ICN evaluations (resolution {spec.resolution:g} m, "
                               f"{len(spec.alphas)} alphas, n_s {spec.n_samples}), more than {MAX_EVALUATIONS:.0e}; "
                               "use a coarser --resolution or fewer --samples")
    partial = out.with_name(out.name + ".partial.npz")
    had_partial = partial.exists()
    client = cluster = None
    bar = None

    def progress(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            bar = _progress(total, "Monte Carlo")
        bar.n = done
        bar.refresh()

    try:
        if args.scheduler or args.workers:
            from dask.distributed import Client, LocalCluster

            print("rmp: starting Dask workers...", file=sys.stderr)
            if args.scheduler:
                client = Client(args.scheduler, timeout=10)
            else:
                cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=None)
                client = Client(cluster)
        with outs:
            fmap = build_map(robot.manipulator, spec, uncertainty=robot.uncertainty, partial_path=partial,
                             client=client, progress=progress)
            if not robot.is_paper:  # the paper's map stays as it always was (bit for bit)
                fmap.meta["robot"] = robot.to_dict()
            fmap.save(outs.temp("--out"), overwrite=True)
    except KeyboardInterrupt:
        if partial.exists():
            print(f"rmp: interrupted; the finished chunks are in {partial}: run the same command again to resume",
                  file=sys.stderr)
        raise
    except BaseException:
        if partial.exists() and not had_partial:
            partial.unlink()  # a failed build leaves nothing behind (a resumed build keeps the user's progress)
        raise
    finally:
        if bar is not None:
            bar.close()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    if partial.exists():
        partial.unlink()
    print(f"wrote {out}: {len(fmap.alphas)} alphas x {len(fmap.xy)} nodes, "
          f"{int(fmap.in_workspace.sum())} in the workspace")
    return 0


def cmd_maps_plot(args: argparse.Namespace) -> int:
    from rmp.outputs import Outputs
    from rmp.plots import map_figure_names, plot_maps

    robot = robot_of(args)
    fmap = robot_map(robot, args.map)
    outs = Outputs(force=args.force)
    outs.add_folder("--out", args.out, map_figure_names(fmap))
    outs.check()
    with outs:
        plot_maps(fmap, outs.staging("--out"))
    for p in outs.folders["--out"][1]:
        print(f"wrote {Path(args.out) / p}")
    return 0


def _curve_json(fmap) -> dict:
    """The Reliable CICN over alpha: its knots, the model, and the curve sampled every degree."""
    from rmp.reliable_cicn import reliable_curve

    curve = reliable_curve(fmap)
    deg = np.arange(math.ceil(math.degrees(min(curve.alphas)) - 1e-9), math.floor(math.degrees(max(curve.alphas)) + 1e-9)
                    + 1)
    return {**curve.to_dict(), "sampled": {"alpha_deg": deg.tolist(), "reliable_cicn": curve.at(np.radians(deg)).tolist()}}


def cmd_reliable_cicn(args: argparse.Namespace) -> int:
    from rmp.reliable_cicn import CRITERION, reliable_cicn

    robot = robot_of(args)
    fmap = robot_map(robot, args.map)
    alphas = [args.alpha] if args.alpha is not None else list(fmap.alphas)
    per = {float(a): reliable_cicn(fmap, a) for a in alphas}
    pooled = reliable_cicn(fmap)
    if args.json:
        if args.alpha is not None:
            obj = {"alpha": float(args.alpha), **per[float(args.alpha)].to_dict()}
        else:
            obj = {**pooled.to_dict(), "alpha": None,
                   "per_alpha": [{"alpha": a, "reliable_cicn": t.reliable_cicn} for a, t in per.items()],
                   "curve": _curve_json(fmap)}
        obj["cicn"] = fmap.cicn
        obj["robot"] = robot.to_dict()
        print(json.dumps(obj))
    else:
        print(f"Reliable CICN (CICN = {fmap.cicn}); criterion: {CRITERION}")
        for a, t in per.items():
            i = int(np.argmin(t.objective))
            print(f"  alpha = {a:+.4f} rad: {t.reliable_cicn:.4f}  (usable workspace {t.usable_fraction[i]:.3f}, "
                  f"mean P_F {t.mean_p_f[i]:.5f} vs {t.mean_p_f[0]:.5f} at CICN)")
        if args.alpha is None:
            print(f"  all alphas pooled: {pooled.reliable_cicn:.4f}")
            print("  between map alphas (turning motions): linear in alpha through the values above "
                  "(--json: \"curve\")")
    return 0


def cmd_predict(args: argparse.Namespace) -> int:
    from rmp.assets import estimator_for
    from rmp.estimators import check_alpha, p_bar_f
    from rmp.arch import icn
    from rmp.reliable_cicn import reliable_cicn_at

    robot = robot_of(args)
    poses = collect_poses(args)
    est = estimator_for(robot, args.estimator)
    check_alpha(est, poses)
    fmap = robot_map(robot)
    v = icn(robot.manipulator, poses)
    per_alpha = {a: reliable_cicn_at(fmap, a) for a in dict.fromkeys(poses[:, 2].tolist())}
    rel = [per_alpha[a] for a in poses[:, 2].tolist()]
    p6 = p_bar_f(est, poses, v, fmap.cicn)
    p7 = np.empty(len(poses))
    for a, r_cicn in per_alpha.items():  # one batched call per Reliable CICN
        sel = poses[:, 2] == a
        p7[sel] = p_bar_f(est, poses[sel], v[sel], r_cicn)
    rows = [{"x": float(p[0]), "y": float(p[1]), "alpha": float(p[2]), "icn": float(c), "p_f": float(a),
             "p_f_reliable": float(b)} for p, c, a, b in zip(poses, v, p6, p7)]
    reliable = rel[0] if len(set(rel)) == 1 else rel
    if args.json:
        print(json.dumps({"robot": robot.to_dict(), "cicn": fmap.cicn, "reliable_cicn": reliable, "estimator": est.name,
                          "poses": rows}))
    else:
        print(f"estimator: {est.name}, CICN = {fmap.cicn}, Reliable CICN = {reliable}")
        print(_fmt_table(rows, ["x", "y", "alpha", "icn", "p_f", "p_f_reliable"]))
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    from rmp.estimators.ann import train_ann
    from rmp.estimators.evaluation import compare, stratified_poses
    from rmp.estimators.first_order import FirstOrderEstimator

    from rmp.outputs import Outputs

    if not 1 <= args.max_epochs <= 1_000_000:
        raise InvalidParameter(f"--max-epochs must be an integer in [1, 1000000], got {args.max_epochs}")
    outs = Outputs(force=args.force)
    out = outs.add("--out", args.out, (".pt",))
    outs.add("--out (metrics)", out.with_suffix(".json"), (".json",))
    outs.check()
    robot = robot_of(args)
    fmap = robot_map(robot, args.map)
    from tqdm import tqdm

    bar = tqdm(total=args.max_epochs, desc="training", unit="epoch", file=sys.stderr, mininterval=0.5)

    def progress(epoch, total, val):
        bar.n = epoch
        bar.set_postfix(val_mse=f"{val:.2e}", refresh=False)
        bar.refresh()

    est, rep = train_ann(fmap, seed=args.seed, max_epochs=args.max_epochs, progress=progress)
    bar.close()
    m, u = robot.manipulator, robot.uncertainty
    if not robot.is_paper:
        est.meta["robot"] = robot.to_dict()
    poses, strata = stratified_poses(m, cicn=fmap.cicn, seed=args.seed + 1, uncertainty=u)
    table = compare({"ann": est, "first-order": FirstOrderEstimator(m, u, cicn=fmap.cicn)}, m, poses, strata,
                    cicn=fmap.cicn, uncertainty=u)
    metrics = {"test_set": rep.test, "epochs": rep.epochs, "best_epoch": rep.best_epoch,
               "train_seconds": round(rep.train_seconds, 1), "stratified_vs_monte_carlo": table}
    with outs:
        est.save(outs.temp("--out"), metrics, overwrite=True, metrics_path=outs.temp("--out (metrics)"))
    print(f"wrote {out} and {out.with_suffix('.json')}")
    t = rep.test
    print(f"test set ({t['n']} cells): MSE {t['mse']:.3g}, MAE {t['mae']:.4f}, R2 {t['r2']:.3f}, "
          f"max |err| {t['max_abs']:.3f}")
    print(f"stratified poses vs Monte Carlo (n_s = 40000): {table['_setup']['per_stratum']} "
          f"in {table['_setup']['strata']}")
    for name in ("ann", "first-order"):
        r = table[name]
        print(f"  {name:12s} MAE {r['mae']:.4f}  max {r['max_abs']:.3f}  (band MAE {r['mae_cicn_band']:.4f}, "
              f"edge MAE {r['mae_workspace_edge']:.4f}, usable MAE {r['mae_usable']:.4f})")
    return 0


def cmd_build_assets(args: argparse.Namespace) -> int:
    from rmp.assets import ANN_PATH, MAP_PATH

    from rmp.outputs import Outputs

    outs = Outputs(force=args.force)
    outs.add("map", MAP_PATH, (".npz",))
    outs.add("metamodel", ANN_PATH, (".pt",))
    outs.check()
    code = main(["maps", "build", "--out", str(MAP_PATH), "--force"])
    if code == 0:
        code = main(["train", "--out", str(ANN_PATH), "--force"])
    return code


def _register_maps(sub: argparse._SubParsersAction) -> None:
    from rmp.maps import PAPER_ALPHAS

    maps = sub.add_parser("maps", help="failure and conditioning maps")
    msub = maps.add_subparsers(dest="maps_command", required=True, parser_class=OneLineParser)
    b = msub.add_parser("build", help="build maps by Monte Carlo (resumable)")
    b.add_argument("--alphas", nargs="+", type=number, default=list(PAPER_ALPHAS), metavar="A",
                   help="orientations [rad] (default: the paper's five)")
    b.add_argument("--resolution", type=number, default=0.005, help="lattice spacing r_s [m] (default 0.005)")
    b.add_argument("--samples", type=integer, default=DEFAULT_SAMPLES, help="n_s per cell (default 40000)")
    b.add_argument("--seed", type=seed_value, default=0)
    b.add_argument("--cicn", type=number, default=None, help="critical ICN (default: the robot's)")
    add_robot_arg(b)
    b.add_argument("--out", default="paper_map.npz", help="output .npz (default paper_map.npz)")
    b.add_argument("--force", action="store_true", help="replace an existing output file")
    g = b.add_mutually_exclusive_group()
    g.add_argument("--workers", type=integer, help="run chunks on a local Dask cluster of N worker processes")
    g.add_argument("--scheduler", help="run chunks on the Dask scheduler at ADDRESS")
    b.set_defaults(func=cmd_maps_build)
    pl = msub.add_parser("plot", help="PNG failure and conditioning maps per alpha")
    pl.add_argument("--map", help="map .npz (default: the shipped one)")
    pl.add_argument("--out", default="figures", help="output folder (default figures/)")
    pl.add_argument("--force", action="store_true", help="replace existing figures")
    add_robot_arg(pl)
    pl.set_defaults(func=cmd_maps_plot)

    r = sub.add_parser("reliable-cicn", help="the Reliable CICN computed from the map (eq. 7)")
    r.add_argument("--alpha", type=number)
    r.add_argument("--map", help="map .npz (default: the shipped one)")
    r.add_argument("--json", action="store_true")
    add_robot_arg(r)
    r.set_defaults(func=cmd_reliable_cicn)

    pr = sub.add_parser("predict", help="P_bar_F by eq. 6 and eq. 7 from an estimator")
    _add_pose_args(pr)
    pr.add_argument("--estimator", default="first-order", help="first-order (default) or ann")
    add_robot_arg(pr)
    pr.set_defaults(func=cmd_predict)

    t = sub.add_parser("train", help="train the paper's ANN metamodel and compare estimators")
    t.add_argument("--map", help="map .npz (default: the shipped one)")
    t.add_argument("--out", default="ann_metamodel.pt")
    t.add_argument("--seed", type=seed_value, default=0)
    t.add_argument("--max-epochs", type=integer, default=6000)
    add_robot_arg(t)
    t.add_argument("--force", action="store_true")
    t.set_defaults(func=cmd_train)

    ba = sub.add_parser("build-assets", help="rebuild assets/ (map, ANN, metrics) from their seeds")
    ba.add_argument("--force", action="store_true")
    ba.set_defaults(func=cmd_build_assets)


_EXTRA_COMMANDS.append(_register_maps)


from rmp.planning import run_plan  # noqa: E402  (re-exported: the Python entry point lives in rmp.planning)


def _path_summary(rep) -> list[str]:
    """Human-readable lines of a `rmp.path.PathReport`."""
    d = rep.to_dict()
    lines = [f"path: {d['length_m']:.4f} m, {d['n_points']} points (step {1000 * d['step_m']:g} mm, refined), "
             f"estimator {d['estimator']}, CICN {d['cicn']:g}",
             f"  min ICN {d['min_icn']:.4f} at {np.round(d['min_icn_at'], 4).tolist()} (s = {d['min_icn_s_m']:.4f} m)",
             f"  max P_F {100 * d['max_p_f']:.4g} % at {np.round(d['max_p_f_at'], 4).tolist()}; arc-length mean "
             f"{100 * d['mean_p_f']:.4g} %; length with P_F > 1 %: {1000 * d['length_above_1pct_m']:.1f} mm"]
    if d["p_f_path"] is not None:
        lines.append(f"  P_F(path), Monte Carlo n_s = {d['n_samples']}: {100 * d['p_f_path']:.4g} % "
                     f"(SE {100 * d['p_f_path_se']:.2g} %); max point P_F {100 * d['max_p_f_mc']:.4g} %")
    verdict = "yes" if d["feasible"] else "no: " + "; ".join(d["violations"])
    level = f"{d['threshold']:.4f}"
    if rep.threshold_curve is not None:  # a turning path: the threshold at each point's alpha
        a = rep.samples.poses[:, 2]
        lo, hi = rep.threshold_curve.span(float(a.min()), float(a.max()))
        level = f"{lo:.4f}..{hi:.4f} (at each point's alpha)"
    lines.append(f"  reliable (no point with ICN <= {d['threshold_name']} {level} between the endpoints, "
                 f"P_F <= {d['max_p_f_allowed']:g} everywhere): {verdict}")
    return lines


def cmd_plan(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from rmp.path import check_path
    from rmp.planner import GASettings
    from rmp.reliability import monte_carlo

    from rmp.outputs import Outputs

    outs = Outputs(force=args.force)
    outs.add("--json", args.json, (".json",))
    outs.add("--figure", args.figure, (".png",))
    outs.add("--trajectory", args.trajectory, (".csv",))
    outs.check()
    if args.trajectory:
        from rmp.path import check_step

        check_step(args.step)
    from rmp.planner.graph import GraphSettings

    if args.planner == "graph" and args.check == "waypoints":
        raise InvalidParameter("--check waypoints is the GA's paper mode; add --planner ga")
    settings = GASettings(population=args.population, waypoints=args.waypoints, max_generations=args.generations,
                          check=args.check or "path")
    graph_settings = GraphSettings(spacing=args.spacing, risk_weight=args.risk_weight, turn_spacing=args.turn_spacing,
                                   turn_margin=args.turn_margin)
    bar = None

    def progress(p):
        nonlocal bar
        if args.planner != "ga":
            return
        if bar is None:  # created on the first report, so a bad task prints only its error line
            bar = tqdm(total=settings.max_generations, desc=f"{args.strategy} GA", unit="gen", file=sys.stderr,
                       mininterval=0.3)
        bar.n = p.generation
        bar.set_postfix(cost=f"{p.best_cost:.4g}", icn=f"{p.mean_icn:.4f}", p_f=f"{p.mean_p_f:.2e}", refresh=False)
        bar.refresh()

    robot = robot_of(args)
    fmap = robot_map(robot)
    fmap, result = run_plan(args.start, args.goal, planner=args.planner, strategy=args.strategy, seed=args.seed,
                            estimator=args.estimator, settings=settings, graph_settings=graph_settings,
                            max_p_f=args.max_p_f, on_progress=progress, robot=robot, fmap=fmap)
    m, u = robot.manipulator, robot.uncertainty
    if bar is not None:
        bar.close()
    for w in result.warnings:
        print(f"rmp: warning: {w}", file=sys.stderr)
    obj = {"robot": robot.to_dict(), **result.to_dict()}
    report = result.path
    if args.verify:
        from rmp.assets import estimator_for
        from rmp.robot import DEFAULT_SAMPLES

        est = estimator_for(robot, args.estimator)
        obj["p_f_mc"] = monte_carlo(m, result.waypoints, uncertainty=u, n_samples=DEFAULT_SAMPLES,
                                    cicn=fmap.cicn).p_f.tolist()
        thr = result.threshold_curve if result.threshold_curve is not None else result.threshold
        report = check_path(m, result.waypoints, est, uncertainty=u, cicn=fmap.cicn, threshold=thr,
                            threshold_name=report.threshold_name, max_p_f=result.max_p_f, n_samples=DEFAULT_SAMPLES)
        obj["path"] = report.to_dict()
    with outs:
        if args.json:
            outs.temp("--json").write_text(json.dumps(obj, indent=2))
        if args.figure:
            from rmp.plots import plot_plan

            plot_plan(fmap, result, outs.temp("--figure"))
        if args.trajectory:
            from rmp.assets import estimator_for
            from rmp.trajectory import joint_trajectory, write_csv

            est = estimator_for(robot, args.estimator)
            write_csv(outs.temp("--trajectory"), joint_trajectory(m, result.waypoints, args.step, estimator=est))
    outputs = [p for p in (args.json, args.figure, args.trajectory) if p]
    turns = result.threshold_curve is not None or np.ptp(result.waypoints[:, 2]) > 0
    rows = [{"k": k, "x": float(w[0]), "y": float(w[1]), **({"alpha_deg": math.degrees(w[2])} if turns else {}),
             "icn": float(c), "p_f": float(p)} for k, (w, c, p) in enumerate(zip(result.waypoints, result.icn, result.p_f))]
    if args.verify:
        for r, v in zip(rows, obj["p_f_mc"]):
            r["p_f_mc"] = v
    lattice = result.settings.turn_spacing if result.planner == "graph" and turns else getattr(result.settings,
                                                                                                   "spacing", 0)
    how = (f"lattice {1000 * lattice:g} mm, bound {result.bound_length_m:.4f} m"
           if result.planner == "graph" else
           f"{result.settings.check} check, {result.generations} generations ({result.stopped_by})")
    rc_text = f"{result.reliable_cicn:.4f}"
    if result.reliable_cicn_curve is not None:
        lo, hi = result.reliable_cicn_curve.span(float(result.waypoints[0, 2]), float(result.waypoints[-1, 2]))
        rc_text = f"{lo:.4f}..{hi:.4f} over the turn"
    print(f"{result.strategy} plan by the {result.planner} planner ({how}), {result.elapsed_s:.3f} s, length "
          f"{result.path_length:.4f} m; CICN {result.cicn}, Reliable CICN {rc_text}")
    for line in _path_summary(report):
        print(line)
    print("waypoints:")
    print(_fmt_table(rows, list(rows[0])))
    for p in outputs:
        print(f"wrote {p}")
    return 0


def read_path_file(path: str | Path) -> np.ndarray:
    """Waypoints (n, 3) from a CSV with header x,y,alpha or a plan JSON (its "waypoints")."""
    p = Path(path)
    if not p.is_file():
        raise InvalidParameter(f"path file not found: {p}")
    if p.suffix.lower() == ".json":
        try:
            obj = json.loads(p.read_text())
        except (UnicodeDecodeError, json.JSONDecodeError, OSError) as exc:
            raise InvalidParameter(f"{p}: not a readable JSON file ({type(exc).__name__})") from None
        wp = obj.get("waypoints") if isinstance(obj, dict) else None
        if wp is None:
            raise InvalidParameter(f"{p}: no \"waypoints\" list (write one with rmp plan --json)")
        try:
            arr = np.asarray(wp, dtype=float)
        except (TypeError, ValueError):
            raise InvalidParameter(f"{p}: \"waypoints\" must be a list of [x, y, alpha]") from None
        if arr.ndim != 2 or arr.shape[1] != 3:
            raise InvalidParameter(f"{p}: \"waypoints\" must be a list of [x, y, alpha], got shape {arr.shape}")
    else:
        try:
            arr = read_poses_csv(p)
        except UnicodeDecodeError:
            raise InvalidParameter(f"{p}: not a text CSV file") from None
    from rmp.path import as_path

    return as_path(arr, name=f"path in {p}")


def cmd_check_path(args: argparse.Namespace) -> int:
    from rmp.estimators.first_order import FirstOrderEstimator
    from rmp.path import check_path, check_step
    from rmp.reliability import check_cicn, check_samples

    robot = robot_of(args)
    cicn = check_cicn(robot.cicn if args.cicn is None else args.cicn)
    check_step(args.step)
    check_samples(args.samples)
    if args.seed < 0:
        raise InvalidParameter(f"--seed must be >= 0, got {args.seed}")
    wp = read_path_file(args.path)
    if args.estimator == "first-order":
        est = FirstOrderEstimator(robot.manipulator, robot.uncertainty, cicn=cicn)
    else:
        from rmp.assets import estimator_for

        est = estimator_for(robot, args.estimator)
    if args.threshold == "reliable":  # the planners' constraint: the Reliable CICN over alpha from the robot's map
        from rmp.reliable_cicn import reliable_curve

        fmap = robot_map(robot)
        if abs(fmap.cicn - cicn) > 1e-12:
            raise InvalidParameter(f"--threshold reliable needs the map's CICN {fmap.cicn}, not --cicn {cicn}")
        for a in (float(wp[:, 2].min()), float(wp[:, 2].max())):
            fmap.check_alpha_range(a)
        from rmp.planner.task import task_threshold

        # as the planners: lowered below an endpoint accepted between CICN and the Reliable CICN
        threshold, name = task_threshold(robot.manipulator, wp[0], wp[-1], cicn, reliable_curve(fmap)), "Reliable CICN"
    else:
        threshold = cicn if args.threshold is None else float(args.threshold)
        if not cicn <= threshold < 1:
            raise InvalidParameter(f"--threshold must lie in [CICN, 1), got {threshold}")
        name = "CICN" if args.threshold is None else "threshold"
    rep = check_path(robot.manipulator, wp, est, uncertainty=robot.uncertainty, cicn=cicn, threshold=threshold,
                     threshold_name=name, max_p_f=args.max_p_f,
                     n_samples=args.samples, seed=args.seed, step=args.step)
    if args.json:
        print(json.dumps({"robot": robot.to_dict(), **rep.to_dict()}))
    else:
        for line in _path_summary(rep):
            print(line)
        print(_fmt_table(rep.segments, ["k", "length_m", "min_icn", "max_p_f"]))
    return 0


def add_task_args(p, *, required: bool = True) -> None:
    """The planning task's arguments, shared by `rmp plan` and `app.py --headless`."""
    p.add_argument("--start", nargs=3, type=number, required=required, metavar=("X", "Y", "A"))
    p.add_argument("--goal", nargs=3, type=number, required=required, metavar=("X", "Y", "A"))
    p.add_argument("--strategy", choices=("reliable", "unreliable"), default="reliable")
    p.add_argument("--seed", type=seed_value, default=0)
    p.add_argument("--generations", type=integer, default=15_000, help="GA only: g_max (default 15000)")
    p.add_argument("--population", type=integer, default=120, help="GA only: p_ga (default 120)")
    p.add_argument("--waypoints", type=integer, default=8, help="GA only: n_wp (default 8)")
    p.add_argument("--planner", choices=("graph", "ga"), default="graph",
                   help="graph: the shortest motion meeting the constraint, optimal up to its lattice (default); "
                        "ga: the paper's genetic planner")
    p.add_argument("--check", choices=("path", "waypoints"), default=None,
                   help="GA only: penalties along the whole path (default) or only at the waypoints (the paper's "
                        "method, for reproduction)")
    p.add_argument("--risk-weight", type=number, default=0.0, metavar="W",
                   help="graph only: minimize length + W * integral of P_F ds (default 0: shortest feasible)")
    p.add_argument("--spacing", type=number, default=0.0025, help="graph only: lattice spacing [m] (default 0.0025)")
    p.add_argument("--turn-spacing", type=number, default=0.0075,
                   help="graph only, turning tasks: lattice spacing of each alpha layer [m] (default 0.0075)")
    p.add_argument("--turn-margin", type=number, default=0.0,
                   help="graph only, turning tasks: also search alphas this far [rad] beyond the endpoints' (default 0)")
    p.add_argument("--max-p-f", type=number, default=0.001, metavar="EPS",
                   help="chance constraint P_F <= EPS along the path, reliable strategy (default 0.001)")


def _register_plan(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plan", help="plan a reliable or unreliable path (headless)")
    add_task_args(p)
    p.add_argument("--estimator", default="first-order", help="first-order (default) or ann")
    add_robot_arg(p)
    p.add_argument("--verify", action="store_true",
                   help="Monte Carlo P_F (n_s = 40000) at every waypoint and of the whole path (JSON key 'path')")
    p.add_argument("--json", metavar="PATH")
    p.add_argument("--figure", metavar="PATH.png")
    p.add_argument("--trajectory", metavar="PATH.csv", help="joint-space path, densified every --step metres")
    p.add_argument("--step", type=number, default=0.001, help="trajectory step [m] (default 0.001)")
    p.add_argument("--force", action="store_true", help="replace existing output files")
    p.set_defaults(func=cmd_plan)

    c = sub.add_parser("check-path", help="reliability along a whole path (nominal ICN, P_F, Monte Carlo P_F(path))")
    c.add_argument("--path", required=True, metavar="FILE", help="CSV with header x,y,alpha, or a plan JSON")
    c.add_argument("--samples", type=integer, default=DEFAULT_SAMPLES, help="n_s of the path Monte Carlo (default 40000)")
    c.add_argument("--step", type=number, default=0.0005, help="sample step along the path [m] (default 0.0005)")
    c.add_argument("--cicn", type=number, default=None, help="critical ICN (default: the robot's)")
    add_robot_arg(c)
    c.add_argument("--threshold", type=threshold_value, metavar="ICN|reliable",
                   help="ICN no point between the endpoints may reach (default CICN); 'reliable': the Reliable CICN "
                        "over alpha from the robot's map, each point held to the value at its alpha (as the planners)")
    c.add_argument("--max-p-f", type=number, default=0.001, metavar="EPS", help="allowed P_F per point (default 0.001)")
    c.add_argument("--estimator", default="first-order", help="first-order (default) or ann")
    c.add_argument("--seed", type=seed_value, default=0)
    c.add_argument("--json", action="store_true", help="print one JSON object")
    c.set_defaults(func=cmd_check_path)


_EXTRA_COMMANDS.append(_register_plan)


def cmd_reproduce(args: argparse.Namespace) -> int:
    from dataclasses import asdict

    from tqdm import tqdm

    from rmp import __version__
    from rmp.assets import estimator_for
    from rmp.outputs import Outputs
    from rmp.planner import GASettings
    from rmp.reliable_cicn import reliable_cicn_at
    from rmp.reproduce import findings, report_files, run_all, tasks_for, write_report
    from rmp.robot import DEFAULT_SAMPLES

    if not 1 <= args.seeds <= 1000:
        raise InvalidParameter(f"--seeds must be an integer in [1, 1000], got {args.seeds}")
    robot = robot_of(args)
    est = estimator_for(robot, args.estimator)
    tasks, skipped = tasks_for(robot, est)
    for line in skipped:
        print(f"rmp: warning: {line}", file=sys.stderr)
    if not tasks:
        raise InvalidParameter(f"neither paper task is valid for {robot.name}: {'; '.join(skipped)}")
    outs = Outputs(force=args.force)
    outs.add_folder("--out", args.out, [p.name for p in report_files(args.out, tasks)])
    outs.check()
    settings = GASettings(max_generations=args.generations)
    fmap = robot_map(robot)
    bar = tqdm(total=4 * len(tasks) * args.seeds, desc="plans + Monte Carlo", unit="plan", file=sys.stderr,
               mininterval=0.3)

    def progress(done, total):
        bar.n = done
        bar.refresh()

    runs = run_all(robot.manipulator, est, fmap, seeds=args.seeds, settings=settings, progress=progress, tasks=tasks,
                   uncertainty=robot.uncertainty)
    bar.close()
    first = next(iter(tasks.values()))[0]
    meta = {"seeds": args.seeds, "estimator": est.name, "settings": asdict(settings), "mc_samples": DEFAULT_SAMPLES,
            "cicn": fmap.cicn, "reliable_cicn": reliable_cicn_at(fmap, first[2]), "version": __version__,
            "robot": robot.to_dict(), "tasks_skipped": skipped}
    with outs:
        written, summary = write_report(runs, fmap, outs.staging("--out"), meta)
    for line in findings(summary):
        print(line)
    for p in written:
        print(f"wrote {Path(args.out) / p.name}")
    return 0


def _register_reproduce(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reproduce", help="both paper tasks x both strategies over K seeds, Monte Carlo-verified report")
    p.add_argument("--seeds", type=integer, default=20, help="K, seeds 0..K-1 per task and strategy (default 20)")
    p.add_argument("--estimator", default="first-order", help="first-order (default) or ann")
    p.add_argument("--generations", type=integer, default=15_000, help="g_max (default 15000)")
    p.add_argument("--out", default="reproduce", help="report folder (default reproduce/)")
    add_robot_arg(p)
    p.add_argument("--force", action="store_true", help="replace an existing report")
    p.set_defaults(func=cmd_reproduce)


_EXTRA_COMMANDS.append(_register_reproduce)


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)

    def body(args_list: list[str]) -> int:
        args = build_parser().parse_args(protect_negative(args_list))
        return args.func(args)

    return run_guarded("rmp", argv, body)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
