"""The planning task's arguments, shared by `rmp plan` and ``app.py --headless``, and the check that every
typed flag applies to the planner, strategy and task chosen."""

from __future__ import annotations

import argparse
import math
from dataclasses import fields

from rmp.cli.args import PoseAction, ThirdValueAction, given, integer, number, refuse_unless, seed_value, tracked
from rmp.errors import InvalidParameter
from rmp.planning.chance import check_max_p_f_path
from rmp.planning.ga import GASettings
from rmp.planning.graph import GraphSettings
from rmp.reliability.constants import DEFAULT_MAX_P_F


def _default(cls, name: str):
    return next(f.default for f in fields(cls) if f.name == name)


GA_FLAGS = {"seed": "--seed", "generations": "--generations", "population": "--population", "waypoints": "--waypoints"}
GRAPH_FLAGS = {
    "risk_weight": "--risk-weight",
    "spacing": "--spacing",
    "turn_spacing": "--turn-spacing",
    "turn_margin": "--turn-margin",
}
TURN_FLAGS = {"turn_spacing": "--turn-spacing", "turn_margin": "--turn-margin"}


def add_task_args(p, *, required: bool = True) -> None:
    """--start, --goal, the strategy, the planner and each planner's settings (defaults from their dataclasses)."""
    g = GASettings
    gr = GraphSettings
    p.add_argument(
        "--start",
        action=PoseAction,
        required=required,
        metavar=("X", "Y", "A"),
        help="start pose: x [m], y [m], alpha [rad, or e.g. 30deg] (a Delta's: x, y, z [m])"
        + ("" if required else " (headless: required)"),
    )
    p.add_argument(
        "--goal",
        action=PoseAction,
        required=required,
        metavar=("X", "Y", "A"),
        help="goal pose, as --start; another alpha makes a turning motion (a Delta's: another z, across z layers)",
    )
    tracked(
        p,
        "--strategy",
        choices=("reliable", "unreliable"),
        default="reliable",
        help="reliable: the chance constraint P_bar_F <= EPS at every point (default); unreliable: ICN > CICN only",
    )
    tracked(
        p,
        "--seed",
        type=seed_value,
        default=0,
        help="random seed of the GA (default 0); the graph planner is deterministic",
    )
    tracked(
        p,
        "--planner",
        choices=("graph", "ga"),
        default="graph",
        help="graph: the shortest motion meeting the constraint, optimal up to its lattice (default); "
        "ga: the paper's genetic planner",
    )
    tracked(
        p,
        "--generations",
        type=integer,
        default=_default(g, "max_generations"),
        help=f"GA only: g_max, generations (default {_default(g, 'max_generations')})",
    )
    tracked(
        p,
        "--population",
        type=integer,
        default=_default(g, "population"),
        help=f"GA only: p_ga, individuals (default {_default(g, 'population')})",
    )
    tracked(
        p,
        "--waypoints",
        type=integer,
        default=_default(g, "waypoints"),
        help=f"GA only: n_wp, intermediate waypoints (default {_default(g, 'waypoints')})",
    )
    tracked(
        p,
        "--check",
        choices=("path", "waypoints"),
        default=None,
        help="GA only: penalties along the whole path (default, and what the graph planner always does) or only "
        "at the waypoints (the paper's method, for reproduction)",
    )
    tracked(
        p,
        "--risk-weight",
        type=number,
        default=_default(gr, "risk_weight"),
        metavar="W",
        help=f"graph only: minimize length + W * integral of P_bar_F ds [m] (default {_default(gr, 'risk_weight'):g}: "
        "the shortest feasible motion)",
    )
    tracked(
        p,
        "--spacing",
        type=number,
        default=_default(gr, "spacing"),
        help=f"graph only: lattice spacing [m] (default {_default(gr, 'spacing'):g})",
    )
    tracked(
        p,
        "--turn-spacing",
        type=number,
        default=_default(gr, "turn_spacing"),
        help=f"graph only, turning tasks (a Delta: z changing): lattice spacing of each alpha (z) layer [m] "
        f"(default {_default(gr, 'turn_spacing'):g})",
    )
    p.add_argument(
        "--turn-margin",
        action=ThirdValueAction,
        default=_default(gr, "turn_margin"),
        help=f"graph only, turning tasks: also search alphas this far beyond the endpoints' [rad, or e.g. 10deg; "
        "a Delta's z: m] "
        f"(default {math.degrees(_default(gr, 'turn_margin')):g})",
    )
    tracked(
        p,
        "--max-p-f",
        type=number,
        default=DEFAULT_MAX_P_F,
        metavar="EPS",
        help=f"reliable strategy only: the chance constraint P_bar_F <= EPS at every point (default "
        f"{DEFAULT_MAX_P_F:g}); with --max-p-f-path, the loosest EPS tried",
    )
    tracked(
        p,
        "--max-p-f-path",
        type=number,
        default=None,
        metavar="EPS_PATH",
        help="reliable strategy only: hold P_F(path), the fraction of robots that fail anywhere on the motion, "
        "<= EPS_PATH in (0, 1) by its upper 95 %% bound (path Monte Carlo), tightening the per-point EPS "
        "(default: none)",
    )


def check_task_flags(args: argparse.Namespace) -> None:
    """Refuse, in one line, a typed flag that does not apply to the chosen planner, strategy or task."""
    if args.planner == "graph" and args.check == "waypoints":
        raise InvalidParameter("--check waypoints is the GA's paper mode; add --planner ga")
    refuse_unless(args, GA_FLAGS, args.planner == "ga", "to the graph planner (a GA setting; add --planner ga)")
    refuse_unless(args, GRAPH_FLAGS, args.planner == "graph", "to the GA (a graph-planner setting)")
    turning = args.start is not None and args.goal is not None and args.start[2] != args.goal[2]
    refuse_unless(
        args,
        TURN_FLAGS,
        turning,
        "at constant alpha (a turning-task setting: the start's and goal's alphas, a Delta's z, are equal)",
    )
    refuse_unless(
        args,
        {"max_p_f": "--max-p-f", "max_p_f_path": "--max-p-f-path"},
        args.strategy == "reliable",
        "to the unreliable strategy (it has no chance constraint)",
    )
    if getattr(args, "max_p_f_path", None) is not None:
        check_max_p_f_path(args.max_p_f_path)


def ga_settings(args: argparse.Namespace) -> GASettings:
    """The GA settings the flags give."""
    return GASettings(
        population=args.population,
        waypoints=args.waypoints,
        max_generations=args.generations,
        check=args.check or "path",
    )


def graph_settings(args: argparse.Namespace, arch=None) -> GraphSettings:
    """The graph planner's settings the flags give; a flag not typed takes the architecture's default
    (`Architecture.graph_defaults`, where `arch` sets one) or the planar one."""
    values = dict(
        spacing=args.spacing, risk_weight=args.risk_weight, turn_spacing=args.turn_spacing, turn_margin=args.turn_margin
    )
    typed = given(args)
    for name, value in arch.graph_defaults if arch is not None else ():
        if name not in typed:
            values[name] = value
    return GraphSettings(**values)
