"""``rmp check-path``: the reliability of a whole motion (nominal ICN, P_bar_F, Monte Carlo P_F(path))."""

from __future__ import annotations

import argparse
import sys

from rmp.cli.args import (
    POSES_CSV,
    add_estimator_arg,
    add_force_arg,
    add_json_arg,
    add_obstacles_arg,
    add_robot_arg,
    integer,
    number,
    seed_value,
    threshold_value,
)
from rmp.cli.commands import help_of
from rmp.cli.fmt import declare_json, emit_json, fmt_table, json_to_stdout, path_summary
from rmp.cli.inputs import estimator_of, obstacles_of, robot_of
from rmp.errors import InvalidParameter
from rmp.io.guard import EXIT_FAILS_CHECK
from rmp.io.outputs import Outputs
from rmp.io.pathfiles import read_path_file
from rmp.io.progress import robot_map
from rmp.io.quoting import escape
from rmp.maps.reliable_cicn import reliable_curve
from rmp.paths.check import check_path_of
from rmp.paths.sample import DEFAULT_STEP, check_step
from rmp.planning.task import task_threshold
from rmp.reliability.constants import DEFAULT_MAX_P_F, DEFAULT_SAMPLES, check_cicn, check_samples
from rmp.reliability.estimator import Estimator
from rmp.reliability.first_order import FirstOrderEstimator


def _threshold(args, robot, wp, cicn: float):
    """(threshold, its name) of --threshold: CICN, a number, or the planners' Reliable CICN over alpha."""
    if args.threshold == "reliable":  # the planners' constraint: the Reliable CICN over alpha from the robot's map
        fmap = robot_map(robot)
        if abs(fmap.cicn - cicn) > 1e-12:
            raise InvalidParameter(f"--threshold reliable needs the map's CICN {fmap.cicn}, not --cicn {cicn}")
        for a in (float(wp[:, 2].min()), float(wp[:, 2].max())):
            fmap.check_alpha_range(a)
        # as the planners: lowered below an endpoint accepted between CICN and the Reliable CICN
        return task_threshold(robot.manipulator, wp[0], wp[-1], cicn, reliable_curve(fmap)), "Reliable CICN"
    threshold = cicn if args.threshold is None else float(args.threshold)
    if not cicn <= threshold < 1:
        raise InvalidParameter(f"--threshold must lie in [CICN, 1), got {threshold}")
    return threshold, "CICN" if args.threshold is None else "threshold"


def cmd_check_path(args: argparse.Namespace) -> int:
    outs = Outputs(force=args.force)
    declare_json(outs, args)
    outs.check()
    robot = robot_of(args)
    obstacles = obstacles_of(args)
    cicn = check_cicn(robot.cicn if args.cicn is None else args.cicn)
    check_step(args.step)
    check_samples(args.samples)
    wp = read_path_file(args.path, robot)  # a plan JSON for another robot: refused
    est: Estimator = estimator_of(args, robot)
    if args.estimator == "first-order":  # at the typed --cicn
        est = FirstOrderEstimator(robot.manipulator, robot.uncertainty, cicn=cicn)
    threshold, name = _threshold(args, robot, wp, cicn)
    rep = check_path_of(
        robot.manipulator,
        wp,
        est,
        uncertainty=robot.uncertainty,
        cicn=cicn,
        threshold=threshold,
        threshold_name=name,
        max_p_f=args.max_p_f,
        n_samples=args.samples,
        seed=args.seed,
        step=args.step,
        obstacles=obstacles,
        link_radius=robot.link_radius,
    )
    with outs:
        emit_json(outs, args, {"robot": robot.to_dict(), **rep.to_dict()})
    if not json_to_stdout(args):
        for line in path_summary(rep):
            print(line)
        print(fmt_table(rep.segments, ["k", "length_m", "min_icn", "max_p_f"]))
    if not rep.feasible:  # the answer, and not a reliable path: the status says so (rmp.io.guard)
        print(f"rmp: the path fails its check: {escape('; '.join(rep.violations()))}", file=sys.stderr)
        return EXIT_FAILS_CHECK
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    c = sub.add_parser("check-path", help=help_of("check-path"))
    c.add_argument("--path", required=True, metavar="FILE", help=f"{POSES_CSV}; or a plan JSON (required)")
    c.add_argument(
        "--samples",
        type=integer,
        default=DEFAULT_SAMPLES,
        help=f"n_s of the path Monte Carlo (default {DEFAULT_SAMPLES})",
    )
    c.add_argument(
        "--step",
        type=number,
        default=DEFAULT_STEP,
        help=f"sample step along the path [m of M-length] (default {DEFAULT_STEP:g}), refined at dips",
    )
    c.add_argument("--cicn", type=number, default=None, help="critical ICN (default: the robot's)")
    add_robot_arg(c)
    add_obstacles_arg(c)
    c.add_argument(
        "--threshold",
        type=threshold_value,
        metavar="ICN|reliable",
        help="ICN no point between the endpoints may reach (default CICN); 'reliable': the Reliable CICN "
        "over alpha from the robot's map, each point held to the value at its alpha (as the planners)",
    )
    c.add_argument(
        "--max-p-f",
        type=number,
        default=DEFAULT_MAX_P_F,
        metavar="EPS",
        help=f"allowed P_bar_F per point (default {DEFAULT_MAX_P_F:g})",
    )
    add_estimator_arg(c)
    c.add_argument("--seed", type=seed_value, default=0, help="random seed of the Monte Carlo (default 0)")
    add_json_arg(c, "the path report")
    add_force_arg(c)
    c.set_defaults(func=cmd_check_path)
