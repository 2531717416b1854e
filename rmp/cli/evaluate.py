"""``rmp evaluate``: Monte Carlo failure probabilities of given poses."""

from __future__ import annotations

import argparse
import sys
from dataclasses import fields, replace
from typing import Any

import numpy as np
from tqdm import tqdm

from rmp.arch import nominal_icn
from rmp.arch.poses import fmt_pose
from rmp.cli.args import (
    add_force_arg,
    add_json_arg,
    add_pose_args,
    add_robot_arg,
    integer,
    number,
    refuse_unless,
    seed_value,
    tracked,
)
from rmp.cli.commands import help_of
from rmp.cli.fmt import declare_json, emit_json, fmt_table, json_to_stdout
from rmp.cli.inputs import collect_poses, robot_of
from rmp.io.guard import EXIT_FAILS_CHECK
from rmp.io.outputs import Outputs
from rmp.reliability.constants import DEFAULT_SAMPLES, check_cicn, check_samples
from rmp.reliability.intervals import fmt_p
from rmp.reliability.limit_state import limit_state
from rmp.reliability.monte_carlo import check_workload, monte_carlo
from rmp.reliability.subset import check_target_cov, subset_p_f

DEFAULT_TARGET_COV = 0.1


def _subset(args, robot, poses, outs: Outputs) -> int:
    """--method subset: subset simulation per pose (eq. 6 first: P_F = 1 where the nominal ICN <= CICN)."""
    m, u = robot.manipulator, robot.uncertainty
    icn = nominal_icn(m, poses)
    third = robot.arch.third.name  # alpha, or a Delta's z
    rows = []
    for p, c in zip(poses.tolist(), icn.tolist()):
        row = {"x": p[0], "y": p[1], third: p[2], "in_workspace": c > 0, "icn": c}
        if c <= args.cicn:
            row.update(p_f=1.0, cov=0.0, n_calls=0, p_f_ci95=[1.0, 1.0], note="eq. 6: nominal ICN <= CICN")
        else:
            g = limit_state(m, p, uncertainty=u, cicn=args.cicn)
            row.update(subset_p_f(g, g.dim, target_cov=args.target_cov, seed=args.seed).to_dict())
            row["n_calls"] = g.n_calls
        rows.append(row)
    with outs:
        emit_json(
            outs,
            args,
            {
                "robot": robot.to_dict(),
                "cicn": args.cicn,
                "method": "subset",
                "target_cov": args.target_cov,
                "seed": args.seed,
                "poses": rows,
            },
            indent=2,
        )
    if not json_to_stdout(args):
        print(f"subset simulation: target CoV {args.target_cov:g}, p0 0.1, seed {args.seed}, CICN {args.cicn}")
        for r in rows:
            r["p_f (95 %)"] = fmt_p(r["p_f"], r["p_f_ci95"])
            r["time_s"] = r.get("elapsed_s", 0.0)
        print(fmt_table(rows, ["x", "y", third, "icn", "p_f", "p_f (95 %)", "cov", "n_calls", "time_s"]))
        if args.json:
            print(f"wrote {args.json}")
    missed = [r for r in rows if r.get("target_reached") is False]
    for r in missed:  # an estimate, but less precise than asked: not a success (rmp.io.guard)
        cov = "no failure seen" if r["cov"] is None else f"CoV {r['cov']:.3g}"
        print(
            f"rmp: subset simulation at {fmt_pose([r['x'], r['y'], r[third]], robot.arch.pose_coordinates)} "
            "stopped at its budget of "
            f"{r['n_calls']:,} ICN evaluations with {cov}, above the target --target-cov {args.target_cov:g}",
            file=sys.stderr,
        )
    return EXIT_FAILS_CHECK if missed else 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    outs = Outputs(force=args.force)
    declare_json(outs, args)
    outs.check()
    robot = robot_of(args)
    args.cicn = robot.cicn if args.cicn is None else args.cicn
    poses = collect_poses(args, robot.arch.pose_coordinates)
    subset = args.method == "subset"
    refuse_unless(
        args,
        {"samples": "--samples", "backend": "--backend"},
        not subset,
        "to --method subset (it draws its own robots, on the CPU)",
    )
    refuse_unless(args, {"target_cov": "--target-cov"}, subset, "without --method subset")
    check_cicn(args.cicn)
    if subset:
        check_target_cov(args.target_cov)
        return _subset(args, robot, poses, outs)
    check_samples(args.samples)
    check_workload(len(poses), args.samples)
    chunk = max(1, int(2e8 // args.samples))  # about 4 s of work per progress step
    if len(poses) <= chunk:
        est = monte_carlo(
            robot, poses, samples=args.samples, cicn=args.cicn, seed=args.seed, method=args.method, backend=args.backend
        )
    else:  # common random numbers: a pose's result does not depend on its chunk
        parts = [
            monte_carlo(
                robot,
                poses[a : a + chunk],
                samples=args.samples,
                cicn=args.cicn,
                seed=args.seed,
                method=args.method,
                backend=args.backend,
            )
            for a in tqdm(range(0, len(poses), chunk), desc="Monte Carlo", unit="chunk", file=sys.stderr)
        ]
        arrays: dict[str, Any] = {
            f.name: np.concatenate([getattr(p, f.name) for p in parts])
            for f in fields(parts[0])
            if isinstance(getattr(parts[0], f.name), np.ndarray)
        }
        est = replace(parts[0], **arrays)
    doc = est.to_dict()  # with the exact binomial interval of the count (eq. 6: [1, 1] where it set 1)
    rows = doc["poses"]
    with outs:
        emit_json(outs, args, doc, indent=2)
    if not json_to_stdout(args):
        for r, se in zip(rows, est.se_count):
            r["se_count"] = float(se)
            r["p_f_count (95 %)"] = fmt_p(r["p_f_count"], r["p_f_count_ci95"])
        print(
            f"Monte Carlo: n_s = {est.n_samples}, seed = {est.seed}, CICN = {est.cicn}, p_f by {est.method} "
            f"(eq. 6 applied); intervals: exact binomial (Clopper-Pearson), 95 %"
        )
        print(
            fmt_table(
                rows,
                [
                    "x",
                    "y",
                    est.third,
                    "in_workspace",
                    "icn",
                    "p_ws",
                    "p_icn",
                    "p_f",
                    "p_f_count",
                    "se_count",
                    "p_f_count (95 %)",
                    "p_f_gaussian",
                    "icn_mean",
                    "icn_std",
                ],
            )
        )
        if args.json:
            print(f"wrote {args.json}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evaluate", help=help_of("evaluate"))
    add_pose_args(p)
    tracked(
        p,
        "--samples",
        type=integer,
        default=DEFAULT_SAMPLES,
        help=f"n_s, manufactured robots drawn per pose (default {DEFAULT_SAMPLES})",
    )
    p.add_argument("--cicn", type=number, default=None, help="critical ICN (default: the robot's, 0.1 for the paper's)")
    p.add_argument("--seed", type=seed_value, default=0, help="random seed (default 0)")
    add_robot_arg(p)
    p.add_argument(
        "--method",
        choices=("count", "gaussian", "subset"),
        default="count",
        help="estimate reported as p_f: count (default; with its exact 95 %% interval, p_f_ci95), "
        "gaussian (eq. 4), or subset: subset simulation, a rare-event estimator for P_F down to 1e-6 "
        "(p_f, cov, n_calls, p_f_ci95)",
    )
    tracked(
        p,
        "--target-cov",
        type=number,
        default=DEFAULT_TARGET_COV,
        metavar="C",
        help=f"--method subset only: its coefficient of variation to reach, in (0, 1) (dimensionless; default "
        f"{DEFAULT_TARGET_COV:g})",
    )
    tracked(
        p,
        "--backend",
        choices=("auto", "numba", "torch"),
        default="auto",
        help="Monte Carlo carrier: numba (CPU), torch (CUDA when present); auto (default) picks",
    )
    add_json_arg(p, "the poses' results")
    add_force_arg(p)
    p.set_defaults(func=cmd_evaluate)
