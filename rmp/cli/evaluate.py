"""``rmp evaluate``: Monte Carlo failure probabilities of given poses."""

from __future__ import annotations

import argparse
import sys
from dataclasses import fields, replace

import numpy as np
from tqdm import tqdm

from rmp.cli.args import add_force_arg, add_json_arg, add_pose_args, add_robot_arg, integer, number, seed_value
from rmp.cli.fmt import declare_json, emit_json, fmt_table, json_to_stdout
from rmp.cli.inputs import collect_poses, robot_of
from rmp.constants import DEFAULT_SAMPLES
from rmp.outputs import Outputs
from rmp.reliability import check_cicn, check_samples, check_workload, monte_carlo


def cmd_evaluate(args: argparse.Namespace) -> int:
    outs = Outputs(force=args.force)
    declare_json(outs, args)
    outs.check()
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
        parts = [monte_carlo(m, poses[a:a + chunk], uncertainty=u, n_samples=args.samples, cicn=args.cicn,
                             seed=args.seed, method=args.method, backend=args.backend)
                 for a in tqdm(range(0, len(poses), chunk), desc="Monte Carlo", unit="chunk", file=sys.stderr)]
        arrays = {f.name: np.concatenate([getattr(p, f.name) for p in parts]) for f in fields(parts[0])
                  if isinstance(getattr(parts[0], f.name), np.ndarray)}
        est = replace(parts[0], **arrays)
    rows = est.rows()
    with outs:
        emit_json(outs, args, {"robot": robot.to_dict(), "cicn": est.cicn, "n_samples": est.n_samples,
                               "seed": est.seed, "method": est.method, "poses": rows}, indent=2)
    if not json_to_stdout(args):
        for r, se in zip(rows, est.se_count):
            r["se_count"] = float(se)
        print(f"Monte Carlo: n_s = {est.n_samples}, seed = {est.seed}, CICN = {est.cicn}, p_f by {est.method} "
              f"(eq. 6 applied)")
        print(fmt_table(rows, ["x", "y", "alpha", "in_workspace", "icn", "p_ws", "p_icn", "p_f", "p_f_count",
                               "se_count", "p_f_gaussian", "icn_mean", "icn_std"]))
        if args.json:
            print(f"wrote {args.json}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evaluate", help="Monte Carlo failure probabilities of given poses")
    add_pose_args(p)
    p.add_argument("--samples", type=integer, default=DEFAULT_SAMPLES,
                   help=f"n_s, manufactured robots drawn per pose (default {DEFAULT_SAMPLES})")
    p.add_argument("--cicn", type=number, default=None, help="critical ICN (default: the robot's, 0.1 for the paper's)")
    p.add_argument("--seed", type=seed_value, default=0, help="random seed (default 0)")
    add_robot_arg(p)
    p.add_argument("--method", choices=("count", "gaussian"), default="count",
                   help="estimate reported as p_f: count (default) or gaussian (eq. 4)")
    p.add_argument("--backend", choices=("auto", "numba", "torch"), default="auto",
                   help="Monte Carlo carrier: numba (CPU), torch (CUDA when present); auto (default) picks")
    add_json_arg(p, "the poses' results")
    add_force_arg(p)
    p.set_defaults(func=cmd_evaluate)
