"""``rmp predict`` (P_bar_F from an estimator, eqs. 6 and 7) and ``rmp reliable-cicn`` (eq. 7's threshold)."""

from __future__ import annotations

import argparse
import math

import numpy as np

from rmp.arch import icn
from rmp.cli.args import add_estimator_arg, add_force_arg, add_json_arg, add_pose_args, add_robot_arg, angle
from rmp.cli.commands import help_of
from rmp.cli.fmt import declare_json, emit_json, fmt_table, json_to_stdout
from rmp.cli.inputs import collect_poses, robot_of
from rmp.errors import InvalidParameter
from rmp.io.assets import estimator_for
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
    est = estimator_for(robot, args.estimator)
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


def _curve_json(fmap) -> dict:
    """The Reliable CICN over alpha: its knots, the model, and the curve sampled every degree."""
    curve = reliable_curve(fmap)
    deg = np.arange(
        math.ceil(math.degrees(min(curve.alphas)) - 1e-9), math.floor(math.degrees(max(curve.alphas)) + 1e-9) + 1
    )
    return {
        **curve.to_dict(),
        "sampled": {"alpha_deg": deg.tolist(), "reliable_cicn": curve.at(np.radians(deg)).tolist()},
    }


def _off_map_alpha(fmap, alpha: float) -> tuple[dict, str]:
    """(JSON object, line) for an --alpha between two of the map's alphas: the value linear in alpha between
    theirs (as `reliable_cicn_at`). Outside the map's alphas the value is not known: InvalidParameter (the
    library's `reliable_cicn_at` falls back to the pooled value there; the planners keep alpha inside)."""
    a = np.sort(np.asarray(fmap.alphas, float))
    deg = lambda x: f"{math.degrees(x):+.2f} deg"  # noqa: E731
    if not a[0] < alpha < a[-1]:
        raise InvalidParameter(
            f"--alpha {alpha:.6g} rad ({math.degrees(alpha):.4g} deg) is not in the map's range "
            f"[{math.degrees(a[0]):.4g}, {math.degrees(a[-1]):.4g}] deg; between its alphas "
            f"({', '.join(f'{math.degrees(x):g}' for x in a)} deg) the value is interpolated"
        )
    k = int(np.searchsorted(a, alpha))  # a[k - 1] < alpha < a[k]: alpha is no map alpha
    knots = [(float(x), trade_off_of(fmap, float(x)).reliable_cicn) for x in (a[k - 1], a[k])]
    value = float(np.interp(alpha, [x for x, _ in knots], [v for _, v in knots]))
    obj = {
        "alpha": alpha,
        "reliable_cicn": value,
        "criterion": CRITERION,
        "interpolated": True,
        "between": [{"alpha": x, "reliable_cicn": v} for x, v in knots],
        "note": "not a map alpha: linear in alpha between the values at the map's two alphas around it",
    }
    line = (
        f"  alpha = {alpha:+.4f} rad ({math.degrees(alpha):+.2f} deg): {value:.4f}, interpolated (linear in alpha) "
        f"between the map's alphas {deg(knots[0][0])} ({knots[0][1]:.4f}) and {deg(knots[1][0])} ({knots[1][1]:.4f})"
    )
    return obj, line


def cmd_reliable_cicn(args: argparse.Namespace) -> int:
    outs = Outputs(force=args.force)
    declare_json(outs, args)
    outs.check()
    robot = robot_of(args)
    fmap = robot_map(robot, args.map)
    if args.alpha is not None and np.min(np.abs(np.asarray(fmap.alphas) - args.alpha)) > 1e-9:
        obj, line = _off_map_alpha(fmap, float(args.alpha))  # the docs' promise: other alphas are interpolated
        obj["cicn"] = fmap.cicn
        obj["robot"] = robot.to_dict()
        with outs:
            emit_json(outs, args, obj)
        if not json_to_stdout(args):
            print(f"Reliable CICN (CICN = {fmap.cicn}); criterion: {CRITERION}")
            print(line)
        return 0
    alphas = [args.alpha] if args.alpha is not None else list(fmap.alphas)
    per = {float(a): trade_off_of(fmap, a) for a in alphas}
    pooled = trade_off_of(fmap)
    if args.alpha is not None:
        obj = {"alpha": float(args.alpha), **per[float(args.alpha)].to_dict()}
    else:
        obj = {
            **pooled.to_dict(),
            "alpha": None,
            "per_alpha": [{"alpha": a, "reliable_cicn": t.reliable_cicn} for a, t in per.items()],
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
            f"  alpha = {a:+.4f} rad ({math.degrees(a):+.2f} deg): {t.reliable_cicn:.4f}  (usable workspace "
            f"{t.usable_fraction[i]:.3f}, mean P_F {t.mean_p_f[i]:.5f} vs {t.mean_p_f[0]:.5f} at CICN)"
        )
    if args.alpha is None:
        print(f"  all alphas pooled: {pooled.reliable_cicn:.4f}")
        print('  between map alphas (turning motions): linear in alpha through the values above (--json: "curve")')
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    r = sub.add_parser("reliable-cicn", help=help_of("reliable-cicn"))
    r.add_argument(
        "--alpha",
        type=angle,
        help="one orientation [rad, or e.g. 30deg] in the map's range; between map alphas the value is "
        "interpolated linearly (default: every map alpha, pooled, and the curve over alpha)",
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
