"""``rmp predict`` (P_bar_F from an estimator, eqs. 6 and 7) and ``rmp reliable-cicn`` (eq. 7's threshold)."""

from __future__ import annotations

import argparse
import math

import numpy as np

from rmp.arch import icn
from rmp.cli.args import (
    add_estimator_arg,
    add_force_arg,
    add_json_arg,
    add_pose_args,
    add_robot_arg,
    angle,
    number,
)
from rmp.cli.commands import help_of
from rmp.cli.fmt import declare_json, emit_json, fmt_table, json_to_stdout
from rmp.cli.inputs import collect_poses, estimator_of, robot_of
from rmp.errors import InvalidParameter
from rmp.io.outputs import Outputs
from rmp.io.progress import robot_map
from rmp.maps.reliable_cicn import CRITERION, reliable_cicn_at, reliable_curve, trade_off_of
from rmp.reliability.estimator import check_alpha, p_bar_f


def cmd_predict(args: argparse.Namespace) -> int:
    outs = Outputs(force=args.force)
    declare_json(outs, args)
    outs.check()
    robot = robot_of(args)
    poses = collect_poses(args, robot.arch.pose_coordinates)
    est = estimator_of(args, robot)
    check_alpha(est, poses, robot.arch.pose_coordinates)
    fmap = robot_map(robot)
    v = icn(robot.manipulator, poses)
    per_alpha = {a: reliable_cicn_at(fmap, a) for a in dict.fromkeys(poses[:, 2].tolist())}
    rel = [per_alpha[a] for a in poses[:, 2].tolist()]
    p6 = p_bar_f(est, poses, v, fmap.cicn)
    p7 = np.empty(len(poses))
    for a, r_cicn in per_alpha.items():  # one batched call per Reliable CICN
        sel = poses[:, 2] == a
        p7[sel] = p_bar_f(est, poses[sel], v[sel], r_cicn)
    third = robot.arch.third.name  # alpha, or a Delta's z
    rows = [
        {
            "x": float(p[0]),
            "y": float(p[1]),
            third: float(p[2]),
            "icn": float(c),
            "p_f": float(a),
            "p_f_reliable": float(b),
        }
        for p, c, a, b in zip(poses, v, p6, p7)
    ]
    reliable = rel[0] if len(set(rel)) == 1 else rel
    with outs:
        emit_json(
            outs,
            args,
            {
                "robot": robot.to_dict(),
                "cicn": fmap.cicn,
                "reliable_cicn": reliable,
                "estimator": est.name,
                "poses": rows,
            },
        )
    if not json_to_stdout(args):
        print(f"estimator: {est.name}, CICN = {fmap.cicn}, Reliable CICN = {reliable}")
        print(fmt_table(rows, ["x", "y", third, "icn", "p_f", "p_f_reliable"]))
    return 0


def _at(value: float, coord) -> str:
    """A slice value for the lines printed: "alpha = +0.5236 rad (+30.00 deg)", "z = -0.7000 m"."""
    if coord.angle:
        return f"{coord.name} = {value:+.4f} rad ({math.degrees(value):+.2f} deg)"
    return f"{coord.name} = {value:+.4f} m"


def _short(value: float, coord) -> str:
    return f"{math.degrees(value):+.2f} deg" if coord.angle else f"{value:+.4f} m"


def _curve_json(fmap) -> dict:
    """The Reliable CICN over alpha (a Delta's z): its knots, the model, and the curve sampled every degree (every
    centimetre of z)."""
    curve = reliable_curve(fmap)
    coord = fmap.third
    if coord.angle:
        deg = np.arange(
            math.ceil(math.degrees(min(curve.alphas)) - 1e-9), math.floor(math.degrees(max(curve.alphas)) + 1e-9) + 1
        )
        sampled = {"alpha_deg": deg.tolist(), "reliable_cicn": curve.at(np.radians(deg)).tolist()}
    else:
        cm = np.arange(math.ceil(100 * min(curve.alphas) - 1e-9), math.floor(100 * max(curve.alphas) + 1e-9) + 1)
        sampled = {f"{coord.name}_m": (cm / 100).tolist(), "reliable_cicn": curve.at(cm / 100).tolist()}
    return {**curve.to_dict(), "sampled": sampled}


def _off_map_alpha(fmap, alpha: float) -> tuple[dict, str]:
    """(JSON object, line) for an --alpha (a Delta's --z) between two of the map's slices: the value linear between
    theirs (as `reliable_cicn_at`). Outside the map's slices the value is not known: InvalidParameter (the
    library's `reliable_cicn_at` falls back to the pooled value there; the planners keep alpha inside)."""
    a = np.sort(np.asarray(fmap.alphas, float))
    coord = fmap.third
    name = coord.name
    if not a[0] < alpha < a[-1]:
        if coord.angle:
            raise InvalidParameter(
                f"--alpha {alpha:.6g} rad ({math.degrees(alpha):.4g} deg) is not in the map's range "
                f"[{math.degrees(a[0]):.4g}, {math.degrees(a[-1]):.4g}] deg; between its alphas "
                f"({', '.join(f'{math.degrees(x):g}' for x in a)} deg) the value is interpolated"
            )
        raise InvalidParameter(
            f"--{name} {alpha:.6g} m is not in the map's range [{a[0]:.4g}, {a[-1]:.4g}] m; between its slices "
            f"({', '.join(f'{x:g}' for x in a)} m) the value is interpolated"
        )
    k = int(np.searchsorted(a, alpha))  # a[k - 1] < alpha < a[k]: alpha is no map alpha
    knots = [(float(x), trade_off_of(fmap, float(x)).reliable_cicn) for x in (a[k - 1], a[k])]
    value = float(np.interp(alpha, [x for x, _ in knots], [v for _, v in knots]))
    slices = "alphas" if coord.angle else "slices"
    obj = {
        name: alpha,
        "reliable_cicn": value,
        "criterion": CRITERION,
        "interpolated": True,
        "between": [{name: x, "reliable_cicn": v} for x, v in knots],
        "note": f"not a map {name}: linear in {name} between the values at the map's two {slices} around it",
    }
    line = (
        f"  {_at(alpha, coord)}: {value:.4f}, interpolated (linear in {name}) between the map's {slices} "
        f"{_short(knots[0][0], coord)} ({knots[0][1]:.4f}) and {_short(knots[1][0], coord)} ({knots[1][1]:.4f})"
    )
    return obj, line


def _asked(args: argparse.Namespace, fmap) -> float | None:
    """The slice asked for: --alpha for a planar robot's map, --z for a Delta's; the other flag is refused."""
    name = fmap.third.name
    if name == "alpha":
        if args.z is not None:
            raise InvalidParameter("--z: this robot's map slices are alphas; use --alpha")
        return args.alpha
    if args.alpha is not None:
        raise InvalidParameter(f"--alpha: this robot's map slices are {name} values [m]; use --{name}")
    return args.z


def cmd_reliable_cicn(args: argparse.Namespace) -> int:
    outs = Outputs(force=args.force)
    declare_json(outs, args)
    outs.check()
    robot = robot_of(args)
    fmap = robot_map(robot, args.map)
    coord = fmap.third
    name = coord.name
    asked = _asked(args, fmap)
    if asked is not None and np.min(np.abs(np.asarray(fmap.alphas) - asked)) > 1e-9:
        obj, line = _off_map_alpha(fmap, float(asked))  # the docs' promise: other alphas are interpolated
        obj["cicn"] = fmap.cicn
        obj["robot"] = robot.to_dict()
        with outs:
            emit_json(outs, args, obj)
        if not json_to_stdout(args):
            print(f"Reliable CICN (CICN = {fmap.cicn}); criterion: {CRITERION}")
            print(line)
        return 0
    alphas = [asked] if asked is not None else list(fmap.alphas)
    per = {float(a): trade_off_of(fmap, a) for a in alphas}
    pooled = trade_off_of(fmap)
    if asked is not None:
        obj = {name: float(asked), **per[float(asked)].to_dict()}
    else:
        obj = {
            **pooled.to_dict(),
            name: None,
            f"per_{name}": [{name: a, "reliable_cicn": t.reliable_cicn} for a, t in per.items()],
            "curve": _curve_json(fmap),
        }
    obj["cicn"] = fmap.cicn
    obj["robot"] = robot.to_dict()
    with outs:
        emit_json(outs, args, obj)
    if json_to_stdout(args):
        return 0
    print(f"Reliable CICN (CICN = {fmap.cicn}); criterion: {CRITERION}")
    for a, t in per.items():
        i = int(np.argmin(t.objective))
        print(
            f"  {_at(a, coord)}: {t.reliable_cicn:.4f}  (usable workspace "
            f"{t.usable_fraction[i]:.3f}, mean P_F {t.mean_p_f[i]:.5f} vs {t.mean_p_f[0]:.5f} at CICN)"
        )
    if asked is None:
        slices = "alphas" if coord.angle else "slices"
        motions = "turning motions" if coord.angle else f"motions that change {name}"
        print(f"  all {slices} pooled: {pooled.reliable_cicn:.4f}")
        print(f'  between map {slices} ({motions}): linear in {name} through the values above (--json: "curve")')
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    r = sub.add_parser("reliable-cicn", help=help_of("reliable-cicn"))
    r.add_argument(
        "--alpha",
        type=angle,
        help="one orientation [rad, or e.g. 30deg] in the map's range; between map alphas the value is "
        "interpolated linearly (default: every map alpha, pooled, and the curve over alpha)",
    )
    r.add_argument(
        "--z",
        type=number,
        help="a spatial robot's (the Delta's) slice height [m] in the map's range; between map slices the value is "
        "interpolated linearly (default: every map slice, pooled, and the curve over z)",
    )
    r.add_argument("--map", help="map .npz (default: the robot's, shipped or built on first use)")
    add_robot_arg(r)
    add_json_arg(r, "the Reliable CICN")
    add_force_arg(r)
    r.set_defaults(func=cmd_reliable_cicn)

    pr = sub.add_parser("predict", help=help_of("predict"))
    add_pose_args(pr)
    add_estimator_arg(pr)
    add_robot_arg(pr)
    add_json_arg(pr, "the poses' estimates")
    add_force_arg(pr)
    pr.set_defaults(func=cmd_predict)
