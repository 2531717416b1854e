"""``rmp reproduce``: the paper's two tasks x both strategies over K seeds, with a Monte Carlo-verified report."""

from __future__ import annotations

import argparse
import sys
from dataclasses import asdict
from pathlib import Path

from tqdm import tqdm

from rmp import __version__
from rmp.cli.args import add_estimator_arg, add_force_arg, add_json_arg, add_robot_arg, integer
from rmp.cli.commands import help_of
from rmp.cli.fmt import declare_json, emit_json, json_to_stdout
from rmp.cli.inputs import estimator_of, robot_of
from rmp.errors import InvalidParameter
from rmp.io.outputs import Outputs
from rmp.io.progress import robot_map
from rmp.io.quoting import escape
from rmp.io.robot import DEFAULT_ARCHITECTURE as PAPER_ARCHITECTURE
from rmp.maps.reliable_cicn import reliable_cicn_at
from rmp.planning.ga import GASettings
from rmp.reliability.constants import DEFAULT_SAMPLES
from rmp.report.reproduce import findings, report_files, run_all, tasks_for, write_report

DEFAULT_SEEDS = 20


def cmd_reproduce(args: argparse.Namespace) -> int:
    if not 1 <= args.seeds <= 1000:
        raise InvalidParameter(f"--seeds must be an integer in [1, 1000], got {args.seeds}")
    robot = robot_of(args)
    if robot.arch.name != PAPER_ARCHITECTURE:
        raise InvalidParameter(
            f"reproduce runs the paper's {PAPER_ARCHITECTURE} tasks; {robot.name} is a "
            f"{robot.arch.name} (plan and check its own tasks with rmp plan and rmp check-path)"
        )
    est = estimator_of(args, robot)
    tasks, skipped = tasks_for(robot, est)
    for line in skipped:
        print(f"rmp: warning: {escape(line)}", file=sys.stderr)
    if not tasks:
        raise InvalidParameter(f"neither paper task is valid for {robot.name}: {'; '.join(skipped)}")
    outs = Outputs(force=args.force)
    outs.add_folder("--out", args.out, [p.name for p in report_files(args.out, tasks)])
    declare_json(outs, args)
    outs.check()
    settings = GASettings(max_generations=args.generations)
    fmap = robot_map(robot)
    bar = tqdm(
        total=4 * len(tasks) * args.seeds, desc="plans + Monte Carlo", unit="plan", file=sys.stderr, mininterval=0.3
    )

    def progress(done, total):
        bar.n = done
        bar.refresh()

    runs = run_all(
        robot.manipulator,
        est,
        fmap,
        seeds=args.seeds,
        settings=settings,
        progress=progress,
        tasks=tasks,
        uncertainty=robot.uncertainty,
    )
    bar.close()
    first = next(iter(tasks.values()))[0]
    meta = {
        "seeds": args.seeds,
        "estimator": est.name,
        "settings": asdict(settings),
        "mc_samples": DEFAULT_SAMPLES,
        "cicn": fmap.cicn,
        "reliable_cicn": reliable_cicn_at(fmap, first[2]),
        "version": __version__,
        "robot": robot.to_dict(),
        "tasks_skipped": skipped,
    }
    with outs:
        written, summary = write_report(runs, fmap, outs.staging("--out"), meta)
        names = [str(Path(args.out) / p.name) for p in written]
        emit_json(outs, args, {"findings": findings(summary), "written": names, "meta": meta})
    if not json_to_stdout(args):
        for line in findings(summary):
            print(line)
        for p in names:
            print(f"wrote {p}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reproduce", help=help_of("reproduce"))
    p.add_argument(
        "--seeds",
        type=integer,
        default=DEFAULT_SEEDS,
        help=f"K, seeds 0..K-1 per task and strategy (default {DEFAULT_SEEDS})",
    )
    add_estimator_arg(p)
    p.add_argument(
        "--generations",
        type=integer,
        default=GASettings.max_generations,
        help=f"g_max (default {GASettings.max_generations})",
    )
    p.add_argument("--out", default="reproduce", help="report folder (default reproduce/)")
    add_robot_arg(p)
    add_json_arg(p, "the findings and the files written")
    add_force_arg(p, "an existing report")
    p.set_defaults(func=cmd_reproduce)
