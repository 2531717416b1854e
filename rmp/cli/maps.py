"""``rmp maps build`` (failure and conditioning maps by Monte Carlo, resumable) and ``rmp maps plot``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from rmp.cli.args import OneLineParser, add_force_arg, add_json_arg, add_robot_arg, angle, integer, number, seed_value
from rmp.cli.commands import help_of
from rmp.cli.fmt import declare_json, emit_json, json_to_stdout
from rmp.cli.inputs import robot_of
from rmp.errors import InvalidParameter
from rmp.io.outputs import Outputs
from rmp.io.progress import progress_bar, robot_map
from rmp.io.quoting import quote
from rmp.maps.failure_map import build_map, lattice_order, reach_radius, spec_for
from rmp.reliability.constants import DEFAULT_SAMPLES
from rmp.reliability.monte_carlo import MAX_EVALUATIONS
from rmp.report.plots import map_figure_names, plot_maps

DEFAULT_RESOLUTION = 0.005  # [m] r_s, the paper's lattice spacing
SCHEDULER_TIMEOUT_S = 10  # [s] how long --scheduler waits for the scheduler to answer


def map_workload(spec, reach: float, order: int) -> float:
    """ICN evaluations of a map build: lattice nodes in the reach disk x alphas / symmetry order x n_s."""
    nodes = np.pi * reach**2 / (spec.resolution**2 * np.sqrt(3) / 2)
    return nodes * len(spec.alphas) / order * spec.n_samples


def _dask_client(args):
    """(client, cluster) for --scheduler or --workers, else (None, None)."""
    if not (args.scheduler or args.workers):
        return None, None
    try:
        from dask.distributed import Client, LocalCluster  # heavy: only when asked for
    except ImportError:
        flag = "--scheduler" if args.scheduler else "--workers"
        raise InvalidParameter(f"{flag} needs Dask: pip install 'rmp[cluster]'") from None

    if args.scheduler:  # said once connected: a failure is then the only line on stderr
        try:
            client = Client(args.scheduler, timeout=SCHEDULER_TIMEOUT_S)
            print(f"rmp: using the Dask scheduler at {quote(args.scheduler)}", file=sys.stderr)
            return client, None
        except (ValueError, TypeError) as exc:  # dask's words for a malformed address
            raise InvalidParameter(f"--scheduler {quote(args.scheduler)} is not a Dask address ({exc})") from None
        except OSError:  # TimeoutError included: a closed port, a host that does not answer
            raise InvalidParameter(
                f"--scheduler {quote(args.scheduler)}: no Dask scheduler answers there "
                f"(tried for {SCHEDULER_TIMEOUT_S} s); start one (dask scheduler) or check the address"
            ) from None
    print("rmp: starting Dask workers...", file=sys.stderr)
    cluster = LocalCluster(
        n_workers=args.workers, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    )
    return Client(cluster), cluster


def _plural(robot) -> str:
    """How the map's slices are called: "alphas" for the planar robots, "z values" for a Delta."""
    third = robot.arch.third
    return "alphas" if third.name == "alpha" else f"{third.name} values"


def _slices(args: argparse.Namespace, robot) -> tuple[float, ...] | None:
    """The slices the user asked for (--alphas for a robot whose third pose coordinate is alpha, --z for one whose
    third is z), or None (the architecture's default); the other flag is refused in one line."""
    third = robot.arch.third.name
    if args.alphas is not None and third != "alpha":
        raise InvalidParameter(f"--alphas: the {robot.arch.name}'s map slices are {third} values [m]; use --z")
    if args.z is not None and third != "z":
        raise InvalidParameter(f"--z: the {robot.arch.name}'s map slices are {third} values; use --alphas")
    given = args.alphas if args.alphas is not None else args.z
    return None if given is None else tuple(float(v) for v in given)


def cmd_maps_build(args: argparse.Namespace) -> int:
    robot = robot_of(args)
    args.cicn = robot.cicn if args.cicn is None else args.cicn
    outs = Outputs(force=args.force)
    out = outs.add("--out", args.out, (".npz",))
    assert out is not None  # --out has a default, and an empty name is refused
    declare_json(outs, args)
    outs.check()
    if args.resolution is not None and not 0.0005 <= args.resolution <= 0.05:
        raise InvalidParameter(f"--resolution must lie in [0.0005, 0.05] m, got {args.resolution}")
    if args.workers is not None and not 1 <= args.workers <= 64:
        raise InvalidParameter(f"--workers must be an integer in [1, 64], got {args.workers}")
    spec = spec_for(
        robot.manipulator,
        alphas=_slices(args, robot),
        resolution=args.resolution,
        n_samples=args.samples,
        seed=args.seed,
        cicn=args.cicn,
    )
    work = map_workload(spec, reach_radius(robot.manipulator), lattice_order(robot.manipulator, robot.uncertainty))
    if work > MAX_EVALUATIONS:
        raise InvalidParameter(
            f"this map needs about {work:.2g} ICN evaluations (resolution {spec.resolution:g} m, "
            f"{len(spec.alphas)} {_plural(robot)}, n_s {spec.n_samples}), more than {MAX_EVALUATIONS:.0e}; "
            "use a coarser --resolution or fewer --samples"
        )
    partial = out.with_name(out.name + ".partial.npz")
    had_partial = partial.exists()
    client = cluster = None
    bar = None

    def progress(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            bar = progress_bar(total, "Monte Carlo")
        bar.n = done
        bar.refresh()

    try:
        client, cluster = _dask_client(args)
        with outs:
            fmap = build_map(
                robot.manipulator,
                spec,
                uncertainty=robot.uncertainty,
                partial_path=partial,
                client=client,
                progress=progress,
            )
            if not robot.is_paper:  # the paper's map stays as it always was (bit for bit)
                fmap.meta["robot"] = robot.to_dict()
            fmap.save(outs.temp("--out"), overwrite=True)
            emit_json(
                outs,
                args,
                {
                    "out": str(out),
                    ("alphas" if robot.arch.third.name == "alpha" else robot.arch.third.name): [
                        float(a) for a in fmap.alphas
                    ],
                    "nodes": int(len(fmap.xy)),
                    "in_workspace": int(fmap.in_workspace.sum()),
                    "robot": robot.to_dict(),
                },
            )
    except KeyboardInterrupt:
        if partial.exists():
            print(
                f"rmp: interrupted; the finished chunks are in {partial}: run the same command again to resume",
                file=sys.stderr,
            )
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
    if not json_to_stdout(args):
        print(
            f"wrote {out}: {len(fmap.alphas)} {_plural(robot)} x {len(fmap.xy)} nodes, "
            f"{int(fmap.in_workspace.sum())} in the workspace"
        )
    return 0


def cmd_maps_plot(args: argparse.Namespace) -> int:
    robot = robot_of(args)
    fmap = robot_map(robot, args.map)
    outs = Outputs(force=args.force)
    outs.add_folder("--out", args.out, map_figure_names(fmap))
    declare_json(outs, args)
    outs.check()
    written = [str(Path(args.out) / p) for p in outs.folders["--out"][1]]
    with outs:
        plot_maps(fmap, outs.staging("--out"))
        emit_json(outs, args, {"written": written, "robot": robot.to_dict()})
    if not json_to_stdout(args):
        for p in written:
            print(f"wrote {p}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    maps = sub.add_parser("maps", help=help_of("maps"))
    msub = maps.add_subparsers(dest="maps_command", required=True, parser_class=OneLineParser)
    b = msub.add_parser("build", help="build maps by Monte Carlo (resumable)")
    b.add_argument(
        "--alphas",
        nargs="+",
        type=angle,
        default=None,
        metavar="A",
        help="orientations [rad, or e.g. 30deg] of a planar robot's map (default: the paper's five, -30 to 30 deg "
        "every 15 deg)",
    )
    b.add_argument(
        "--z",
        nargs="+",
        type=number,
        default=None,
        metavar="Z",
        help="heights [m] of a spatial robot's (the Delta's) map slices (default: the architecture's, spread over "
        "its workspace's depth)",
    )
    b.add_argument(
        "--resolution",
        type=number,
        default=None,
        help=f"lattice spacing r_s [m] (default: the architecture's; {DEFAULT_RESOLUTION:g} for the planar robots)",
    )
    b.add_argument(
        "--samples",
        type=integer,
        default=DEFAULT_SAMPLES,
        help=f"n_s, manufactured robots per cell (default {DEFAULT_SAMPLES})",
    )
    b.add_argument("--seed", type=seed_value, default=0, help="random seed (default 0)")
    b.add_argument("--cicn", type=number, default=None, help="critical ICN (default: the robot's)")
    add_robot_arg(b)
    b.add_argument("--out", default="paper_map.npz", help="output .npz (default paper_map.npz)")
    add_json_arg(b, "a summary of the map")
    add_force_arg(b, "an existing output file")
    g = b.add_mutually_exclusive_group()
    g.add_argument(
        "--workers",
        type=integer,
        help="run chunks on a local Dask cluster of N worker processes (default: in this process)",
    )
    g.add_argument("--scheduler", help="run chunks on the Dask scheduler at ADDRESS (default: in this process)")
    b.set_defaults(func=cmd_maps_build)
    pl = msub.add_parser("plot", help="PNG failure and conditioning maps per alpha")
    pl.add_argument("--map", help="map .npz (default: the robot's, shipped or built on first use)")
    pl.add_argument("--out", default="figures", help="output folder (default figures/)")
    add_json_arg(pl, "the list of figures written")
    add_force_arg(pl, "existing figures")
    add_robot_arg(pl)
    pl.set_defaults(func=cmd_maps_plot)
