"""``rmp train`` (the paper's ANN metamodel and the estimator comparison) and ``rmp build-assets``."""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Callable
from typing import Any

from tqdm import tqdm

from rmp.arch import reach_radius
from rmp.cli.args import add_force_arg, add_json_arg, add_robot_arg, integer, seed_value
from rmp.cli.commands import help_of
from rmp.cli.fmt import declare_json, emit_json, json_to_stdout
from rmp.cli.inputs import robot_of
from rmp.errors import InvalidParameter
from rmp.io.assets import ANN_PATH, MAP_PATH
from rmp.io.outputs import Outputs
from rmp.io.progress import robot_map

DEFAULT_EPOCHS = 6000


def cmd_train(args: argparse.Namespace) -> int:
    from rmp.reliability.ann import train_ann  # torch: only for this command
    from rmp.reliability.evaluation import compare, stratified_poses
    from rmp.reliability.first_order import FirstOrderEstimator

    if not 1 <= args.max_epochs <= 1_000_000:
        raise InvalidParameter(f"--max-epochs must be an integer in [1, 1000000], got {args.max_epochs}")
    outs = Outputs(force=args.force)
    out = outs.add("--out", args.out, (".pt",))
    assert out is not None  # --out has a default, and an empty name is refused
    outs.add("--out (metrics)", out.with_suffix(".json"), (".json",))
    declare_json(outs, args)
    outs.check()
    robot = robot_of(args)
    fmap = robot_map(robot, args.map)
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
    # test poses over the map's range of the third coordinate (a Delta's z) and the reach; planar: the paper's box
    box: dict[str, Any] = {}
    if not robot.arch.third.angle:
        box = {"alpha_range": (float(min(fmap.alphas)), float(max(fmap.alphas))), "xy_half": reach_radius(m)}
    poses, strata = stratified_poses(m, cicn=fmap.cicn, seed=args.seed + 1, uncertainty=u, **box)
    table = compare(
        {"ann": est, "first-order": FirstOrderEstimator(m, u, cicn=fmap.cicn)},
        m,
        poses,
        strata,
        cicn=fmap.cicn,
        uncertainty=u,
    )
    metrics = {
        "test_set": rep.test,
        "epochs": rep.epochs,
        "best_epoch": rep.best_epoch,
        "train_seconds": round(rep.train_seconds, 1),
        "stratified_vs_monte_carlo": table,
    }
    with outs:
        est.save(outs.temp("--out"), metrics, overwrite=True, metrics_path=outs.temp("--out (metrics)"))
        emit_json(outs, args, {"out": str(out), "metrics": str(out.with_suffix(".json")), **metrics})
    if json_to_stdout(args):
        return 0
    print(f"wrote {out} and {out.with_suffix('.json')}")
    t = rep.test
    print(
        f"test set ({t['n']} cells): MSE {t['mse']:.3g}, MAE {t['mae']:.4f}, R2 {t['r2']:.3f}, "
        f"max |err| {t['max_abs']:.3f}"
    )
    print(
        f"stratified poses vs Monte Carlo (n_s = 40000): {table['_setup']['per_stratum']} "
        f"in {table['_setup']['strata']}"
    )
    for name in ("ann", "first-order"):
        r = table[name]
        band, edge, usable = (_mae(r[f"mae_{k}"]) for k in ("cicn_band", "workspace_edge", "usable"))
        print(
            f"  {name:12s} MAE {r['mae']:.4f}  max {r['max_abs']:.3f}  (band MAE {band}, edge MAE {edge}, "
            f"usable MAE {usable})"
        )
    return 0


def _mae(v: float | None) -> str:
    """A stratum's MAE for the lines printed; "none" where the stratum is empty (a Delta has no usable edge)."""
    return "none" if v is None else f"{v:.4f}"


def cmd_build_assets(args: argparse.Namespace, main: Callable[[list[str]], int]) -> int:
    outs = Outputs(force=args.force)
    outs.add("map", MAP_PATH, (".npz",))
    outs.add("metamodel", ANN_PATH, (".pt",))
    declare_json(outs, args)
    outs.check()
    # with --json on stdout, the two commands' own lines go to stderr
    with contextlib.redirect_stdout(sys.stderr) if json_to_stdout(args) else contextlib.nullcontext():
        code = main(["maps", "build", "--out", str(MAP_PATH), "--force"])
        if code == 0:
            code = main(["train", "--out", str(ANN_PATH), "--force"])
    if code == 0:
        with outs:
            emit_json(outs, args, {"written": [str(MAP_PATH), str(ANN_PATH), str(ANN_PATH.with_suffix(".json"))]})
    return code


def register(sub: argparse._SubParsersAction, main: Callable[[list[str]], int]) -> None:
    t = sub.add_parser("train", help=help_of("train"))
    t.add_argument("--map", help="map .npz (default: the robot's, shipped or built on first use)")
    t.add_argument(
        "--out",
        default="ann_metamodel.pt",
        help="output .pt, with its metrics .json beside it (default ann_metamodel.pt)",
    )
    t.add_argument("--seed", type=seed_value, default=0, help="random seed (default 0)")
    t.add_argument(
        "--max-epochs",
        type=integer,
        default=DEFAULT_EPOCHS,
        help=f"training epochs at most, early stopping (default {DEFAULT_EPOCHS})",
    )
    add_robot_arg(t)
    add_json_arg(t, "the training metrics")
    add_force_arg(t)
    t.set_defaults(func=cmd_train)

    ba = sub.add_parser("build-assets", help=help_of("build-assets"))
    add_json_arg(ba, "the list of assets written")
    add_force_arg(ba, "the shipped assets (required: they exist)")
    ba.set_defaults(func=lambda args: cmd_build_assets(args, main))
