"""``rmp retime``: a time-optimal trajectory along a plan's path, at a fixed time step, under the robot's [limits]."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rmp.cli.args import add_force_arg, add_json_arg, add_robot_arg, number
from rmp.cli.commands import help_of
from rmp.cli.fmt import declare_json, emit_json, json_to_stdout
from rmp.cli.inputs import robot_of
from rmp.errors import InvalidParameter
from rmp.io.assets import estimator_for
from rmp.io.jsonvalues import load_json
from rmp.io.outputs import Outputs
from rmp.io.pathfiles import read_path_file
from rmp.paths.trajectory import write_csv
from rmp.planning.timing.retime import DEFAULT_DT, TimedTrajectory, check_dt, limits_of, retime, rules_from_plan

TRAJECTORY_HELP = (
    "the timed trajectory: t_s, then the columns of plan --trajectory (s_m, x_m, y_m, alpha_rad, the joint values, "
    "icn, p_f), then each actuated joint's velocity and acceleration (dtheta_1_rad_s, ddtheta_1_rad_s2; a "
    "3RPR: drho_1_m_s, ddrho_1_m_s2), one row every --dt"
)
BLEND_HELP = (
    "blend each corner by an arc of this radius [m of M-length], kept where the blended path passes the plan's "
    "check (ICN threshold, EPS, obstacles); elsewhere, and by default, the motion stops at the corner"
)


def summary(tt: TimedTrajectory) -> str:
    """One line about a timed trajectory."""
    d = tt.to_dict()
    n = len(tt.corners)
    corners = f"{d['blended_corners']} of {n} corners blended" if d["blended_corners"] else f"stops at {n} corners"
    worst = max(tt.limit_check.values())
    return (
        f"timed {float(tt.columns['s_m'][-1]):.4f} m in {tt.duration:.3f} s (TOPP-RA {tt.optimal_duration:.4f} s), "
        f"{d['rows']} rows every {tt.dt:g} s, {corners}; largest finite-difference ratio to a limit {worst:.4f}"
    )


def cmd_retime(args: argparse.Namespace) -> int:
    outs = Outputs(force=args.force)
    declare_json(outs, args)
    outs.add("--trajectory", args.trajectory, (".csv",))
    outs.check()
    dt = check_dt(args.dt)
    robot = robot_of(args)
    limits_of(robot)  # a robot without [limits] is refused before any work
    waypoints = read_path_file(args.plan, robot)
    plan = load_json(Path(args.plan).read_bytes(), str(args.plan)) if args.plan.lower().endswith(".json") else None
    if args.blend is not None and not isinstance(plan, dict):
        raise InvalidParameter("--blend needs a plan JSON: a blend must keep the plan's threshold, EPS and obstacles")
    name = plan.get("estimator", "first-order") if isinstance(plan, dict) else "first-order"
    if args.ann is not None and name != "ann":
        raise InvalidParameter(
            f"--ann {args.ann}: the plan's estimator is {name}, not ann"
            if isinstance(plan, dict)
            else f"--ann {args.ann} needs a plan JSON made with --estimator ann (a path CSV names no estimator)"
        )
    est = estimator_for(robot, name, ann_path=Path(args.ann) if args.ann is not None else None)
    rules = rules_from_plan(robot, plan, est) if args.blend is not None and isinstance(plan, dict) else None
    tt = retime(robot, waypoints, dt=dt, blend=args.blend, rules=rules, estimator=est)
    with outs:
        emit_json(outs, args, {"robot": robot.to_dict(), "plan": str(args.plan), **tt.to_dict()}, indent=2)
        write_csv(outs.temp("--trajectory"), tt.columns)
    out = sys.stderr if json_to_stdout(args) else sys.stdout
    print(summary(tt), file=out)
    for p in (args.json, args.trajectory):
        if p and p != "-":
            print(f"wrote {p}", file=out)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("retime", help=help_of("retime"))
    p.add_argument("plan", metavar="PLAN.json", help="a plan JSON (rmp plan --json) or a path CSV (x_m,y_m,alpha_rad)")
    add_robot_arg(p)
    p.add_argument("--trajectory", required=True, metavar="PATH.csv", help=TRAJECTORY_HELP + " (required)")
    p.add_argument("--dt", type=number, default=DEFAULT_DT, help=f"the time step [s] (default {DEFAULT_DT:g})")
    p.add_argument("--blend", type=number, default=None, metavar="RADIUS", help=BLEND_HELP)
    p.add_argument(
        "--ann",
        metavar="FILE.pt",
        help="for a plan made with --estimator ann --ann FILE.pt: that metamodel, which checks the blends",
    )
    add_json_arg(p, "the timing (duration_s, the limits, which limit binds where)")
    add_force_arg(p)
    p.set_defaults(func=cmd_retime)
