"""HTML tables for the app's panel (viser's add_html): numbers right-aligned in tabular figures, a little
padding between columns, so columns stay readable in a 460 px panel. No GUI code.

- `html_table`: the generic table.
- `result_tables`: the current plan: per waypoint ICN and P_bar_F (and Monte Carlo P_F once run), per
  segment length, min ICN and max P_bar_F, then the whole path.
"""

from __future__ import annotations

import math
from html import escape

from rmp.reliability.intervals import ci95, fmt_p, fmt_p_exact
from rmp.report.mapstyle import percent

TABLE_STYLE = "border-collapse:collapse;font-size:0.78em;margin:0.2em 0.5em;font-variant-numeric:tabular-nums"
NOTE_STYLE = "font-size:0.8em;margin:0.3em 0.6em"


def html_table(
    head: list[str], rows: list[list[str]], align: str, *, css_class: str = "rmp-table", faded: list[bool] | None = None
) -> str:
    """A table: `head` and each row are cells (HTML allowed); `align` one letter per column, l or r."""
    side = {"l": "left", "r": "right"}
    th = "<th style='padding:1px 5px;text-align:{};font-weight:600;border-bottom:1px solid #999'>{}</th>"
    td = "<td style='padding:1px 5px;text-align:{};white-space:nowrap'>{}</td>"
    out = [
        f"<table class='{css_class}' style='{TABLE_STYLE}'>",
        "<tr>" + "".join(th.format(side[a], h) for h, a in zip(head, align)) + "</tr>",
    ]
    for i, row in enumerate(rows):
        style = " style='opacity:0.45'" if faded and faded[i] else ""
        out.append(f"<tr{style}>" + "".join(td.format(side[a], c) for c, a in zip(row, align)) + "</tr>")
    out.append("</table>")
    return "".join(out)


def note(text: str, *, html: bool = False) -> str:
    return f"<p style='{NOTE_STYLE}'>{text if html else escape(text)}</p>"


def heading(text: str) -> str:
    return f"<p style='{NOTE_STYLE};font-weight:600;margin-bottom:0'>{escape(text)}</p>"


def result_tables(rows: list[dict], result, path_report=None, third=None) -> str:
    """The Result tab's tables for `rows` (`PlannerSession.rows`), `result` (a PlanResult) and the Monte
    Carlo `path_report` (None until run); `third` (a `rmp.arch.poses.PoseCoordinate`) a length: the rows' third
    coordinate (key "alpha") shown in mm under its symbol, else alpha in degrees."""
    if not rows:
        return note("No plan yet.")
    mc = "p_f_mc" in rows[0]
    length = third is not None and not third.angle
    head = ["k", "x [mm]", "y [mm]", f"{third.symbol} [mm]" if length else "α [°]", "ICN", "P̄_F [%]"] + (
        ["MC P_F [%], 95 %"] if mc else []
    )
    body = [
        [
            str(r["k"]),
            f"{1000 * r['x']:.1f}",
            f"{1000 * r['y']:.1f}",
            (f"{1000 * r['alpha']:.1f}" if length else f"{math.degrees(r['alpha']):.2f}") if "alpha" in r else "",
            f"{r['icn']:.4f}",
            f"{100 * r['p_f']:.3f}",
        ]
        + (
            [fmt_p(r["p_f_mc"], r["p_f_mc_ci95"], percent=True) if "p_f_mc_ci95" in r else f"{100 * r['p_f_mc']:.3f}"]
            if mc
            else []
        )
        for r in rows
    ]
    out = [heading("Waypoints"), html_table(head, body, "rrrrrrr"[: len(head)], css_class="rmp-waypoints")]
    if result is not None and result.path is not None:
        seg = [
            [
                f"{s['k']}→{s['k'] + 1}",
                f"{1000 * s['length_m']:.1f}",
                f"{s['min_icn']:.4f}",
                f"{100 * s['max_p_f']:.3g}",
            ]
            for s in result.path.segments
        ]
        out += [
            heading("Segments (whole motion)"),
            html_table(["seg", "length [mm]", "min ICN", "max P̄_F [%]"], seg, "lrrr", css_class="rmp-segments"),
        ]
        p = result.path
        pmc = path_report.mc if path_report is not None else None
        mc_line = (
            f"P_F(path) by Monte Carlo (n_s = {pmc.n_samples:,}): "
            f"<b>{fmt_p_exact(pmc.p_f_path, ci95(pmc.p_f_path, pmc.n_samples), percent=True)}</b>"
            if pmc is not None
            else "P_F(path): press <i>Monte Carlo</i> below"
        )
        out.append(
            note(
                f"<b>Path:</b> {1000 * p.samples.length:.1f} mm, min ICN {p.min_icn:.4f}, max P̄_F "
                f"{percent(p.max_p_f)}, {1000 * p.length_above:.1f} mm above 1 %. {mc_line}",
                html=True,
            )
        )
    return "\n".join(out)
