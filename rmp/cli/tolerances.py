"""``rmp tolerances``: how tight must the robot be built for this motion? (`rmp.reliability.tolerances`)."""

from __future__ import annotations

import argparse

from rmp.cli.args import POSES_CSV, add_force_arg, add_json_arg, add_robot_arg, integer, number, seed_value
from rmp.cli.commands import help_of
from rmp.cli.fmt import declare_json, emit_json, fmt_table, json_to_stdout
from rmp.cli.inputs import robot_of
from rmp.io.outputs import Outputs
from rmp.io.pathfiles import read_path_file
from rmp.reliability.constants import DEFAULT_SAMPLES, check_samples
from rmp.reliability.tolerances import allocate_tolerances, check_target


def cmd_tolerances(args: argparse.Namespace) -> int:
    check_target(args.max_p_f_path, args.samples, "--max-p-f-path")  # at once, naming the flag
    outs = Outputs(force=args.force)
    declare_json(outs, args)
    if args.write_robot is not None:
        outs.add("--write-robot", args.write_robot, (".toml",))
    outs.check()
    robot = robot_of(args)
    check_samples(args.samples)
    wp = read_path_file(args.path, robot)  # a plan JSON for another robot: refused
    res = allocate_tolerances(
        robot, wp, args.max_p_f_path, n_samples=args.samples, seed=args.seed, per_parameter=args.per_parameter
    )
    obj = res.to_dict()
    written = None
    with outs:
        if args.write_robot is not None:
            new = res.allocated_robot()
            outs.temp("--write-robot").write_text(new.to_toml(), encoding="utf-8")
            written = {"path": str(args.write_robot), **new.to_dict()}
            obj["written_robot"] = written
        emit_json(outs, args, obj)
    if not json_to_stdout(args):
        for line in res.summary():
            print(line)
        print(f"contributions ({obj['contributions_method'].split(':')[0]}):")
        print(fmt_table(obj["contributions"], ["rank", "parameter", "sigma", "share"]))
        if written:
            print(f"wrote {written['path']} (robot hash {written['hash']})")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    c = sub.add_parser(
        "tolerances",
        help=help_of("tolerances"),
    )
    c.add_argument("--path", required=True, metavar="FILE", help=f"{POSES_CSV}; or a plan JSON (required)")
    c.add_argument(
        "--max-p-f-path",
        type=number,
        required=True,
        metavar="EPS",
        help="the target on P_F(path), the fraction of robots that fail somewhere along the path, held by "
        "the upper end of its 95 %% Clopper-Pearson interval (a probability in (0, 1); required)",
    )
    add_robot_arg(c)
    c.add_argument(
        "--samples",
        type=integer,
        default=DEFAULT_SAMPLES,
        help=f"n_s: robots drawn once and scaled at every factor (default {DEFAULT_SAMPLES})",
    )
    c.add_argument("--seed", type=seed_value, default=0, help="random seed of the drawn robots (default 0)")
    c.add_argument(
        "--per-parameter",
        action="store_true",
        help="also allocate one factor per tolerance parameter under the cost model cost ~ sum 1/sigma "
        "and report the saving against the common factor (default: off)",
    )
    c.add_argument(
        "--write-robot",
        metavar="OUT.toml",
        help="write the robot file with the allocated sigmas (the per-parameter ones with "
        "--per-parameter); never replaced without --force (default: none)",
    )
    add_json_arg(c, "the allocation")
    add_force_arg(c)
    c.set_defaults(func=cmd_tolerances)
