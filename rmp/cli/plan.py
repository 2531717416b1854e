"""``rmp plan``: a reliable or unreliable motion, by the graph planner (default) or the paper's GA."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

import numpy as np
from tqdm import tqdm

from rmp.arch.poses import fmt_span
from rmp.cli.args import (
    add_estimator_arg,
    add_force_arg,
    add_json_arg,
    add_obstacles_arg,
    add_robot_arg,
    number,
    refuse_unless,
    tracked,
)
from rmp.cli.commands import help_of
from rmp.cli.fmt import declare_json, emit_json, fmt_table, json_to_stdout, path_summary
from rmp.cli.inputs import estimator_of, obstacles_of, robot_of
from rmp.cli.retime import BLEND_HELP, summary
from rmp.cli.task_args import add_task_args, check_task_flags, ga_settings, graph_settings
from rmp.cli.warmup import load_kernels
from rmp.errors import InvalidParameter
from rmp.io.guard import EXIT_FAILS_CHECK
from rmp.io.outputs import Outputs
from rmp.io.progress import robot_map
from rmp.io.quoting import escape
from rmp.maps.thresholds import span_text
from rmp.paths.check import check_path_of
from rmp.paths.sample import check_step
from rmp.paths.trajectory import joint_trajectory, write_csv
from rmp.planning.chance import plan_with_path_bound
from rmp.planning.run import run_plan
from rmp.planning.timing.objective import TimeCost, fastest
from rmp.planning.timing.retime import DEFAULT_DT, check_dt, limits_of, retime, rules_of_result
from rmp.reliability.constants import DEFAULT_SAMPLES
from rmp.reliability.intervals import ci95_or_one, fmt_p
from rmp.reliability.monte_carlo import monte_carlo_of

DEFAULT_TRAJECTORY_STEP = 0.001  # [m] of M-length between trajectory rows


def _verify(robot, fmap, result, est, obj: dict):
    """Monte Carlo at every waypoint and the whole-path check (--verify) with estimator `est`; the path report."""
    m, u = robot.manipulator, robot.uncertainty
    mc = monte_carlo_of(m, result.waypoints, uncertainty=u, n_samples=DEFAULT_SAMPLES, cicn=fmap.cicn)
    obj["p_f_mc"] = mc.p_f.tolist()
    obj["p_f_mc_ci95"] = ci95_or_one(mc.p_f_count, mc.n_samples, ~(mc.icn > mc.cicn))
    thr = result.icn_threshold
    report = check_path_of(
        m,
        result.waypoints,
        est,
        uncertainty=u,
        cicn=fmap.cicn,
        threshold=thr,
        threshold_name=result.path.threshold_name,
        max_p_f=result.max_p_f,
        n_samples=DEFAULT_SAMPLES,
        obstacles=result.obstacles,
        link_radius=robot.link_radius,
    )
    obj["path"] = report.to_dict()
    return report


def _print_plan(result, report, obj: dict, verify: bool) -> None:
    turns = result.threshold_curve is not None or np.ptp(result.waypoints[:, 2]) > 0
    third = report.samples.coords[2]  # alpha (shown in degrees where it changes), or a Delta's z [m] (always shown)

    def third_column(v: float) -> dict[str, float]:
        return {"alpha_deg": math.degrees(v)} if third.angle else {third.name: float(v)}

    rows: list[dict[str, Any]] = [
        {
            "k": k,
            "x": float(w[0]),
            "y": float(w[1]),
            **(third_column(w[2]) if turns or not third.angle else {}),
            "icn": float(c),
            "p_f": float(p),
        }
        for k, (w, c, p) in enumerate(zip(result.waypoints, result.icn, result.p_f))
    ]
    if verify:
        for r, v, iv in zip(rows, obj["p_f_mc"], obj["p_f_mc_ci95"]):
            r["p_f_mc"] = v
            r["p_f_mc (95 %)"] = fmt_p(v, iv)
    lattice = (
        result.settings.turn_spacing if result.planner == "graph" and turns else getattr(result.settings, "spacing", 0)
    )
    how = (
        f"lattice {1000 * lattice:g} mm, bound {result.bound_length_m:.4f} m"
        if result.planner == "graph"
        else f"{result.settings.check} check, {result.generations} generations ({result.stopped_by})"
    )
    rc_text = f"{result.reliable_cicn:.4f}"
    if result.reliable_cicn_curve is not None:
        a0, a1 = float(result.waypoints[0, 2]), float(result.waypoints[-1, 2])  # over the turn
        if not third.angle:  # a Delta's z: over the path's whole z range (it may rise over an obstacle)
            a0, a1 = float(result.waypoints[:, 2].min()), float(result.waypoints[:, 2].max())
        lo, hi = result.reliable_cicn_curve.span(a0, a1)
        over = "the turn" if third.angle else f"{third.name} {fmt_span(a0, a1, third)}"
        rc_text = span_text(lo, hi, f" over {over}")
    print(
        f"{result.strategy} plan by the {result.planner} planner ({how}), {result.elapsed_s:.3f} s, length "
        f"{result.path_length:.4f} m; CICN {result.cicn}, Reliable CICN {rc_text}"
    )
    for line in path_summary(report):
        print(line)
    print("waypoints:")
    print(fmt_table(rows, list(rows[0])))


def cmd_plan(args: argparse.Namespace) -> int:
    check_task_flags(args)
    refuse_unless(args, {"step": "--step"}, bool(args.trajectory), "without --trajectory (the trajectory's step)")
    refuse_unless(args, {"step": "--step"}, not args.timing, "with --timing (its rows are every --dt)")
    refuse_unless(args, {"dt": "--dt", "blend": "--blend"}, args.timing, "without --timing")
    refuse_unless(args, {"objective": "--objective"}, args.planner == "graph", "to the GA (graph planner only)")
    if args.timing and not args.trajectory:
        raise InvalidParameter("--timing writes the timed trajectory: give --trajectory PATH.csv")
    outs = Outputs(force=args.force)
    declare_json(outs, args)
    outs.add("--figure", args.figure, (".png",))
    outs.add("--trajectory", args.trajectory, (".csv",))
    outs.check()
    if args.trajectory:
        check_step(args.step)
    settings, gsettings = ga_settings(args), graph_settings(args)  # bad flags first, before the robot is read
    bar = None

    def progress(p):
        nonlocal bar
        if args.planner != "ga":
            return
        if bar is None:  # created on the first report, so a bad task prints only its error line
            bar = tqdm(
                total=settings.max_generations, desc=f"{args.strategy} GA", unit="gen", file=sys.stderr, mininterval=0.3
            )
        bar.n = p.generation
        bar.set_postfix(cost=f"{p.best_cost:.4g}", icn=f"{p.mean_icn:.4f}", p_f=f"{p.mean_p_f:.2e}", refresh=False)
        bar.refresh()

    robot = robot_of(args)
    gsettings = graph_settings(args, robot.arch)  # the architecture's defaults for the flags not typed
    timed = args.timing or args.objective == "time"
    limits = limits_of(robot) if timed else None  # no [limits]: one line, before any work
    dt = check_dt(args.dt) if timed else DEFAULT_DT
    obstacles = obstacles_of(args)
    fmap = robot_map(robot)
    est = estimator_of(args, robot)
    load_kernels(robot.manipulator, est, obstacles)  # numba's start-up, off the clock

    timings: dict[int, Any] = {}  # id(plan) -> (plan, its timed trajectory): --timing, --objective time

    def timing_of(r):
        if id(r) not in timings:
            rules = rules_of_result(r, est, robot.link_radius)
            tt = retime(robot, r.waypoints, dt=dt, blend=args.blend, rules=rules, estimator=rules.estimator)
            timings[id(r)] = (r, tt)
        return timings[id(r)][1]

    objective: dict[str, Any] = {}

    def plan_at(eps: float):
        if limits is None or args.objective != "time":
            return plan_one(eps)
        kept, r, durations = fastest(  # the time-weighted and the shortest plan, retimed: the faster kept
            {
                "shortest": lambda: plan_one(eps),
                "time-weighted": lambda: plan_one(eps, TimeCost(robot.manipulator, limits)),
            },
            lambda r: timing_of(r).duration,
        )
        objective.update(name="time", kept=kept, durations_s=durations)
        return r

    def plan_one(eps: float, edge_cost: TimeCost | None = None):
        return run_plan(
            args.start,
            args.goal,
            planner=args.planner,
            strategy=args.strategy,
            seed=args.seed,
            estimator=est,
            settings=settings,
            graph_settings=gsettings,
            max_p_f=eps,
            on_progress=progress,
            robot=robot,
            fmap=fmap,
            obstacles=obstacles,
            edge_cost=edge_cost,
        )[1]

    bound = None
    if args.max_p_f_path is None:
        result = plan_at(args.max_p_f)
    else:  # the chance constraint on the whole motion (rmp.planning.chance)
        bound = plan_with_path_bound(
            plan_at,
            robot.manipulator,
            est,
            uncertainty=robot.uncertainty,
            cicn=fmap.cicn,
            max_p_f_path=args.max_p_f_path,
            eps0=args.max_p_f,
            seed=args.seed,
        )
        result = bound.result
    if bar is not None:
        bar.close()
    for w in result.warnings:
        print(f"rmp: warning: {escape(w)}", file=sys.stderr)
    obj = {"robot": robot.to_dict(), **result.to_dict(), **(bound.to_dict() if bound else {})}
    if objective:
        obj["objective"] = objective
    if args.timing:
        obj["timing"] = timing_of(result).to_dict()
    report = _verify(robot, fmap, result, est, obj) if args.verify else result.path
    with outs:
        emit_json(outs, args, obj, indent=2)
        if args.figure:
            from rmp.report.plots import plot_plan  # matplotlib (0.4 s to import) only when a figure is asked for

            plot_plan(fmap, result, outs.temp("--figure"), m=robot.manipulator)
        if args.timing:
            write_csv(outs.temp("--trajectory"), timing_of(result).columns)
        elif args.trajectory:
            write_csv(
                outs.temp("--trajectory"),
                joint_trajectory(robot.manipulator, result.waypoints, args.step, estimator=est),
            )
    if not json_to_stdout(args):
        _print_plan(result, report, obj, args.verify)
        if bound is not None:
            print(
                f"P_F(path) <= {bound.max_p_f_path:g} held: {fmt_p(bound.p_f_path, bound.ci95)} "
                f"(path Monte Carlo, n_s = {bound.n_samples:,}, seed {bound.seed}) at per-point EPS {bound.eps:.3g}, "
                f"after {len(bound.tries)} plan(s)"
            )
    if args.timing:
        print(summary(timing_of(result)), file=sys.stderr if json_to_stdout(args) else sys.stdout)
    written = [p for p in (args.json, args.figure, args.trajectory) if p and p != "-"]
    for p in written:
        print(f"wrote {p}", file=sys.stderr if json_to_stdout(args) else sys.stdout)
    why = result.failure()
    if why is None and args.verify and not report.feasible:
        why = f"the {result.strategy} plan fails the --verify check: {'; '.join(report.violations())}"
    if why is not None:  # delivered, but not a success: the status says so (rmp.io.guard)
        print(f"rmp: {escape(why)}", file=sys.stderr)
        return EXIT_FAILS_CHECK
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plan", help=help_of("plan"))
    add_task_args(p)
    add_estimator_arg(p)
    add_robot_arg(p)
    add_obstacles_arg(p)
    p.add_argument(
        "--verify",
        action="store_true",
        help=f"Monte Carlo P_F (n_s = {DEFAULT_SAMPLES}) at every waypoint and of the whole path "
        "(JSON key 'path') (default: off)",
    )
    add_json_arg(p, "the plan")
    p.add_argument("--figure", metavar="PATH.png", help="a figure of the plan on the maps (default: none)")
    p.add_argument(
        "--trajectory",
        metavar="PATH.csv",
        help="joint-space path, densified every --step of M-length; each column's header ends in "
        "its unit: s_m, x_m, y_m, alpha_rad, then the robot's joint values as its architecture "
        "names them (actuated first; joint angles _rad, leg lengths _m), then icn, p_f "
        "(dimensionless) (default: none)",
    )
    tracked(
        p,
        "--step",
        type=number,
        default=DEFAULT_TRAJECTORY_STEP,
        help=f"with --trajectory: its step [m of M-length] (default {DEFAULT_TRAJECTORY_STEP:g})",
    )
    tracked(
        p,
        "--timing",
        action="store_true",
        help="--trajectory is timed: time-optimal (TOPP-RA) under the robot's [limits], one row every --dt, with "
        "t_s first and each actuated joint's velocity and acceleration last (rmp retime) (default: off)",
    )
    tracked(
        p, "--dt", type=number, default=DEFAULT_DT, help=f"with --timing: its time step [s] (default {DEFAULT_DT:g})"
    )
    tracked(p, "--blend", type=number, default=None, metavar="RADIUS", help=f"with --timing: {BLEND_HELP}")
    tracked(
        p,
        "--objective",
        choices=("length", "time"),
        default="length",
        help="graph only: length (the shortest motion, default) or time (edges cost their durations at the "
        "[limits] joint speeds; the time-weighted and the shortest plan are both retimed and the faster kept)",
    )
    add_force_arg(p)
    p.set_defaults(func=cmd_plan)
