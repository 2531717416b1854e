"""How the commands print: tables, path summaries, and the one JSON object of ``--json``."""

from __future__ import annotations

import json
from collections.abc import Sequence

import numpy as np

from rmp.io.outputs import Outputs
from rmp.maps.thresholds import span_text
from rmp.reliability.intervals import fmt_p, fmt_p_exact


def fmt_table(rows: list[dict], cols: Sequence[str]) -> str:
    """Right-aligned columns; floats to 6 significant digits, booleans as yes/no."""

    def f(v):
        return ("yes" if v else "no") if isinstance(v, bool) else f"{v:.6g}" if isinstance(v, float) else str(v)

    cells = [[f(r[c]) for c in cols] for r in rows]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(cols)]
    lines = ["  ".join(c.rjust(w) for c, w in zip(cols, widths))]
    lines += ["  ".join(v.rjust(w) for v, w in zip(row, widths)) for row in cells]
    return "\n".join(lines)


def json_to_stdout(args) -> bool:
    """Whether ``--json`` asks for the object on stdout (then nothing else is printed there)."""
    return getattr(args, "json", None) == "-"


def declare_json(outs: Outputs, args) -> None:
    """Declare the ``--json PATH`` file (if one is asked for) before any work."""
    if getattr(args, "json", None) not in (None, "-"):
        outs.add("--json", args.json, (".json",))


def emit_json(outs: Outputs, args, obj: dict, *, indent: int | None = None) -> None:
    """Write the ``--json`` object: on stdout, or into the declared temporary (committed with `outs`)."""
    text = json.dumps(obj, indent=indent)
    if json_to_stdout(args):
        print(text)
    elif getattr(args, "json", None) is not None:
        outs.temp("--json").write_text(text)


def path_summary(rep) -> list[str]:
    """Human-readable lines of a `rmp.paths.check.PathReport`."""
    d = rep.to_dict()
    lines = [
        f"path: {d['length_m']:.4f} m, {d['n_points']} points (step {1000 * d['step_m']:g} mm, refined), "
        f"estimator {d['estimator']}, CICN {d['cicn']:g}",
        f"  min ICN {d['min_icn']:.4f} at {np.round(d['min_icn_at'], 4).tolist()} (s = {d['min_icn_s_m']:.4f} m)",
        f"  max P_F {100 * d['max_p_f']:.4g} % at {np.round(d['max_p_f_at'], 4).tolist()}; arc-length mean "
        f"{100 * d['mean_p_f']:.4g} %; length with P_F > 1 %: {1000 * d['length_above_1pct_m']:.1f} mm",
    ]
    if d["p_f_path"] is not None:
        lines.append(
            f"  P_F(path), Monte Carlo n_s = {d['n_samples']}: "
            f"{fmt_p_exact(d['p_f_path'], d['p_f_path_ci95'], percent=True)}; "
            f"max point P_F {fmt_p(d['max_p_f_mc'], d['max_p_f_mc_ci95'], percent=True)}"
        )
    if "min_clearance_m" in d:
        lines.append(
            f"  min clearance to the obstacles {1000 * d['min_clearance_m']:.2f} mm ({d['min_clearance_body']} "
            f"to {d['min_clearance_obstacle']}) at {np.round(d['min_clearance_at'], 4).tolist()} "
            f"(s = {d['min_clearance_s_m']:.4f} m)"
        )
    verdict = "yes" if d["feasible"] else "no: " + "; ".join(d["violations"])
    level = f"{d['threshold']:.4f}"
    if rep.threshold_curve is not None:  # a turning path (or a Delta's z changing): the threshold at each point's own
        a = rep.samples.poses[:, 2]
        lo, hi = rep.threshold_curve.span(float(a.min()), float(a.max()))
        level = span_text(lo, hi, f" (at each point's {rep.samples.coords[2].name})")
    lines.append(
        f"  reliable (no point with ICN <= {d['threshold_name']} {level} between the endpoints, "
        f"P_F <= {d['max_p_f_allowed']:g} everywhere): {verdict}"
    )
    return lines
