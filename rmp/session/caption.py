"""The caption of a planning session's picture (`rmp.session.planner_session.PlannerSession.caption`): the task, the
plan and its path metrics, in words."""

from __future__ import annotations

import numpy as np

from rmp.maps.thresholds import describe_threshold
from rmp.reliability.intervals import ci95, fmt_p


def caption_lines(session, map_alpha: float | None = None) -> list[str]:
    """What a picture of this session shows, in words (angles in degrees): task, plan and path metrics; for a
    turning task also the alpha of the map shown (`map_alpha`)."""
    t = session.task
    at = (
        f"alpha {np.degrees(t.alpha_start):.1f} -> {np.degrees(t.alpha_goal):.1f} deg"
        if t.turns
        else f"at alpha {np.degrees(t.alpha_start):.1f} deg"
    )
    if t.turns and map_alpha is not None:
        at += f" (map shown at alpha {np.degrees(map_alpha):.1f} deg)"
    lines = [
        f"rmp, {session.robot.name} ({session.robot.hash}); task: start ({t.start[0]:.3f}, {t.start[1]:.3f}) m -> "
        f"goal ({t.goal[0]:.3f}, {t.goal[1]:.3f}) m {at}; strategy {t.strategy}, seed {t.seed}"
    ]
    r = session.result
    if r is None:
        return lines + ["no plan yet"]
    rep = session.path_report or r.path
    thr = describe_threshold(r.icn_threshold, (float(r.waypoints[0, 2]), float(r.waypoints[-1, 2])))
    lines.append(
        f"planner {r.planner} ({r.settings.check} check), {r.estimator} estimator; "
        f"length {r.path_length:.3f} m; CICN {r.cicn:g}, threshold {thr}"
    )
    if rep is not None:
        mc = (
            f"; P_F(path) {fmt_p(rep.mc.p_f_path, ci95(rep.mc.p_f_path, rep.mc.n_samples), percent=True)} "
            f"(Monte Carlo, n_s {rep.mc.n_samples}, 95 %)"
            if rep.mc is not None
            else ""
        )
        lines.append(
            f"along the path: min ICN {rep.min_icn:.4f}, max P_F {100 * rep.max_p_f:.3g} %{mc}; "
            f"reliable: {'yes' if rep.feasible else 'no'}"
        )
    b = session.path_bound()
    if b:
        lines.append(
            f"P_F(path) <= {b['max_p_f_path']:g} held: {fmt_p(b['p_f_path'], b['p_f_path_ci95'])} "
            f"(n_s {b['p_f_path_samples']}) at per-point EPS {b['p_f_path_eps']:.3g}"
        )
    return lines
