"""What the status line says of a result and of an accepted marginal endpoint, in the GUI's units (mm, P̄_F in %)."""

from __future__ import annotations

import math
import re

from rmp.paths.risk_profile import point_risk
from rmp.report.mapstyle import percent


def verdict(result) -> str:
    """A finished plan in one sentence: planner and length [mm], time, min ICN and max P̄_F along the path, and
    whether it is reliable along the whole path (with the violations where not)."""
    rep = result.path
    verdict = (
        "**reliable along the whole path**"
        if result.feasible
        else "**not reliable along the path**: " + "; ".join(rep.violations())
    )
    how = (
        f"graph planner, length {1000 * result.path_length:.1f} mm"
        + (f" (lattice bound {1000 * result.bound_length_m:.1f} mm)" if result.bound_length_m else "")
        if result.planner == "graph"
        else f"{result.generations:,} generations ({result.stopped_by.replace('_', ' ')}), "
        f"{result.settings.check} check, length {1000 * result.path_length:.1f} mm"
    )
    return (
        f"{how}, {result.elapsed_s:.2f} s. Along the path: min ICN {rep.min_icn:.4f}, max P̄_F "
        f"{percent(rep.max_p_f)} ({result.estimator}); {verdict}."
    )


def endpoint_words(session, name: str) -> str | None:
    """An accepted marginal endpoint ("start" or "goal") of `session`'s task in words ("goal accepted: P̄_F 3.6 %
    exceeds EPS 0.1 %; plans will end there at that risk"), or None when its P̄_F is within EPS."""
    s = session
    pose = s.task.poses()[0 if name == "start" else 1]
    _, pf = point_risk(s.m, s.estimator, pose, s.fmap.cicn)
    eps = s.task.max_p_f
    if pf <= eps or s.task.strategy != "reliable":
        return None
    where = "start" if name == "start" else "end"
    return f"{name} accepted: P̄_F {percent(pf, 2)} exceeds EPS {percent(eps, 2)}; plans will {where} there at that risk"


_POSE = re.compile(r"\((-?\d+(?:\.\d+)?), (-?\d+(?:\.\d+)?)\) m, alpha (-?\d+(?:\.\d+)?) deg")
_ARC = re.compile(r"\bs = (-?\d+(?:\.\d+)?) m\b")


def on_screen(text: str) -> str:
    """A library message in the GUI's units: its poses ("(x, y) m, alpha A deg", `rmp.arch.poses.fmt_pose`) in mm and
    degrees, arc lengths ("s = 0.1234 m") in mm, "<=" as "≤". The library and the CLI keep SI."""
    text = _POSE.sub(
        lambda m: f"({1000 * float(m[1]):.1f}, {1000 * float(m[2]):.1f}) mm, α {float(m[3]):.2f}°", str(text)
    )
    text = _ARC.sub(lambda m: f"s = {1000 * float(m[1]):.1f} mm", text)
    return text.replace("<=", "≤")


def third_words(value: float, coord, fmt: str = ".4g", sep: str = " ") -> str:
    """The third pose coordinate (`rmp.arch.poses.PoseCoordinate`) as the panel writes it: an angle in degrees
    ("α 30°", `fmt` its number's format), a length in mm ("z -800.0 mm")."""
    if coord.angle:
        return f"{coord.symbol}{sep}{format(math.degrees(value), fmt)}°"
    return f"{coord.symbol}{sep}{1000 * value:.1f} mm"
