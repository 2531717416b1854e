"""PNG figures: failure and conditioning maps (Fig. 5 style), paths and convergence (Figs. 6-9), tolerance
allocation."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, cast

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.tri import Triangulation  # noqa: E402

from rmp.maps.failure_map import FailureMap  # noqa: E402
from rmp.reliability.intervals import clopper_pearson  # noqa: E402

if TYPE_CHECKING:
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # the canvas of the Agg backend


def _save(fig, path: str | Path, dpi: int = 90) -> Path:
    """Lay out `fig`, write it to `path` (its folder made) and close it; returns the path."""
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _triangulation(fmap: FailureMap, k: int) -> Triangulation:
    """Triangles inside the workspace only: holes and the outside stay white."""
    return Triangulation(fmap.xy[:, 0], fmap.xy[:, 1], fmap.inside_triangles(k))


def draw_risk(ax, report, eps: float) -> None:
    """The path of a `rmp.paths.check.PathReport`: white where P_bar_F <= eps, red where above, worst point marked."""
    sm = report.samples
    ax.plot(sm.poses[:, 0], sm.poses[:, 1], "-", color="white", lw=3.2, solid_capstyle="round")
    ax.plot(sm.poses[:, 0], sm.poses[:, 1], "-", color="black", lw=1.0)
    bad = np.ma.masked_where(report.p_f <= eps, sm.poses[:, 0])
    ax.plot(bad, sm.poses[:, 1], "-", color="red", lw=4, label=f"P_F > {eps:g}")
    i = report.max_p_f_index
    ax.plot(*sm.poses[i, :2], "X", color="red", mec="white", ms=11)
    ax.annotate(
        f"max P_F {100 * report.max_p_f:.3g} %\nmin ICN {report.min_icn:.3f}",
        sm.poses[i, :2],
        xytext=(8, 8),
        textcoords="offset points",
        fontsize=8,
        color="black",
        bbox=dict(boxstyle="round", fc="white", alpha=0.85),
    )


def draw_map(ax, fmap: FailureMap, k: int, kind: str, path: np.ndarray | None = None, report=None, eps: float = 0.001):
    """Draw the failure ('failure': P_bar_F, eq. 6) or conditioning ('conditioning': ICN) map of alpha k,
    with a path (waypoints (n, 3)) and, given a path report, its risk along the whole motion."""
    values, vmin, vmax = fmap.display_field(k, kind)
    label = r"$\bar P_F$ (eq. 6)" if kind == "failure" else "ICN"
    art = ax.tripcolor(_triangulation(fmap, k), values, shading="gouraud", cmap="viridis", vmin=vmin, vmax=vmax)
    if path is not None:
        if report is not None:
            draw_risk(ax, report, eps)
        else:
            ax.plot(path[:, 0], path[:, 1], "-", color="red", lw=2)
        ax.plot(path[1:-1, 0], path[1:-1, 1], "o", color="lime", mec="k", ms=6)
        ax.plot(path[[0, -1], 0], path[[0, -1], 1], "s", color="white", mec="k", ms=7)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    plt.colorbar(art, ax=ax, label=label, shrink=0.85)
    return art


def draw_obstacles(ax, obstacles, m=None, pose=None, link_radius: float = 0.0) -> None:
    """The obstacles (`rmp.collision.obstacles.Obstacles`) in grey at their true size; given the geometry m and a pose,
    the mechanism's collision bodies there (links and platform, drawn `link_radius` [m] wide) in orange."""
    from matplotlib.patches import Circle as CirclePatch
    from matplotlib.patches import Polygon as PolygonPatch

    for c in obstacles.circles:
        ax.add_patch(CirclePatch(c.center, c.radius, fc="0.55", ec="0.2", lw=0.8, zorder=5))
    for q in obstacles.polygons:
        ax.add_patch(PolygonPatch(np.array(q.points), closed=True, fc="0.55", ec="0.2", lw=0.8, zorder=5))
    if m is not None and pose is not None:
        from rmp.arch import bodies

        links, plat = bodies(m, np.asarray(pose, float)[None])
        for a, b in links[0]:
            ax.plot([a[0], b[0]], [a[1], b[1]], "-", color="orange", lw=1.5, zorder=6, solid_capstyle="round")
        ring = np.vstack([plat[0], plat[0][:1]])
        ax.plot(
            ring[:, 0],
            ring[:, 1],
            "-",
            color="orange",
            lw=1.5,
            zorder=6,
            label=f"mechanism at the smallest clearance (links {1000 * link_radius:g} mm radius)",
        )


RELIABLE_CURVE_FIGURE = "reliable_cicn_over_alpha.png"


def _slice_text(a: float, fmap: FailureMap) -> str:
    """A slice for titles: "alpha = 30 deg", "z = -0.800 m" (a Delta's map)."""
    third = fmap.third
    return f"alpha = {np.degrees(a):.0f} deg" if third.angle else f"{third.name} = {a:.3f} m"


def map_figure_names(fmap: FailureMap) -> list[str]:
    """The file names `plot_maps` writes: one per alpha (a Delta's: per z, in mm), and the Reliable CICN over it."""
    third = fmap.third
    if not third.angle:
        return [f"maps_{third.name}_{1000 * a:+05.0f}mm.png" for a in fmap.alphas] + [
            f"reliable_cicn_over_{third.name}.png"
        ]
    return [f"maps_alpha_{np.degrees(a):+04.0f}deg.png" for a in fmap.alphas] + [RELIABLE_CURVE_FIGURE]


def draw_reliable_curve(ax, fmap: FailureMap) -> None:
    """The Reliable CICN over alpha (`rmp.maps.reliable_cicn.reliable_curve`): the map's values and the linear model."""
    from rmp.maps.reliable_cicn import reliable_curve

    curve = reliable_curve(fmap)
    a = np.linspace(min(curve.alphas), max(curve.alphas), 241)
    third = fmap.third
    if not third.angle:  # a Delta's z slices [m]
        name = third.name
        ax.plot(a, curve.at(a), "-", color="tab:blue", label="Reliable CICN (linear between map slices)")
        ax.plot(curve.alphas, curve.values, "o", color="tab:blue", label="per map slice (eq. 7 criterion)")
        ax.axhline(fmap.cicn, color="0.4", ls="--", lw=1, label=f"CICN {fmap.cicn}")
        ax.set_xlabel(f"{name} [m]")
        ax.set_ylabel("ICN threshold")
        ax.set_title(f"Reliable CICN over {name}: the threshold of motions that change {name}")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        return
    ax.plot(np.degrees(a), curve.at(a), "-", color="tab:blue", label="Reliable CICN (linear between map alphas)")
    ax.plot(np.degrees(curve.alphas), curve.values, "o", color="tab:blue", label="per map alpha (eq. 7 criterion)")
    ax.axhline(fmap.cicn, color="0.4", ls="--", lw=1, label=f"CICN {fmap.cicn}")
    ax.set_xlabel("alpha [deg]")
    ax.set_ylabel("ICN threshold")
    ax.set_title("Reliable CICN over alpha: the threshold of turning motions")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)


def plot_maps(fmap: FailureMap, out_dir: str | Path) -> list[Path]:
    """One PNG per alpha with the failure and the conditioning maps side by side."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for k, a in enumerate(fmap.alphas):
        fig, axes = plt.subplots(1, 2, figsize=(12, 5.2))
        draw_map(axes[0], fmap, k, "failure")
        axes[0].set_title(f"Failure map, {_slice_text(a, fmap)} (CICN {fmap.cicn})")
        draw_map(axes[1], fmap, k, "conditioning")
        axes[1].set_title(f"Conditioning map, {_slice_text(a, fmap)}")
        fig.tight_layout()
        p = out_dir / map_figure_names(fmap)[k]
        fig.savefig(p, dpi=110)
        plt.close(fig)
        written.append(p)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    draw_reliable_curve(ax, fmap)
    fig.tight_layout()
    p = out_dir / map_figure_names(fmap)[-1]
    fig.savefig(p, dpi=110)
    plt.close(fig)
    written.append(p)
    return written


def plot_plan(fmap: FailureMap, result, path: str | Path, *, m=None) -> Path:
    """Figs. 6-9 and more: conditioning and failure maps with the path (red where P_bar_F > EPS), ICN and
    P_bar_F along the whole motion, and the convergence graph. With obstacles (`result.obstacles`) they are drawn
    grey at their true size, and, given the geometry m, the mechanism at the path's smallest clearance."""
    k = int(np.argmin(np.abs(fmap.alphas - result.waypoints[0, 2])))
    rep = getattr(result, "path", None)
    eps = getattr(result, "max_p_f", 1.0)
    eps = 0.001 if eps >= 1.0 else eps
    fig, axes = plt.subplots(2, 2, figsize=(13, 10.5))
    turn = np.ptp(result.waypoints[:, 2]) > 0
    at = f" at the start's map alpha {np.degrees(fmap.alphas[k]):.0f} deg" if turn else ""
    draw_map(axes[0, 0], fmap, k, "conditioning", result.waypoints, rep, eps)
    axes[0, 0].set_title(f"(a) Conditioning map{at}")
    draw_map(axes[0, 1], fmap, k, "failure", result.waypoints, rep, eps)
    axes[0, 1].set_title(f"(b) Failure map{at} (path red where P_F > {eps:g})")
    if getattr(result, "obstacles", None):
        clear = getattr(rep, "clearance", None)
        for ax in axes[0]:
            draw_obstacles(
                ax, result.obstacles, m, None if clear is None else clear.poses[clear.index], result.link_radius or 0.0
            )
        if clear is not None:
            axes[0, 0].set_title(
                f"(a) Conditioning map{at}, obstacles grey (smallest clearance {1000 * clear.min:.1f} mm)"
            )
    ax = axes[1, 0]
    if rep is not None:
        sm = rep.samples
        ax.plot(sm.s, sm.icn, color="C0", label="ICN (nominal)")
        ax.axhline(result.cicn, color="C0", ls=":", label=f"CICN {result.cicn:g}")
        if rep.threshold_curve is not None:  # turning: the threshold at each point's alpha
            ax.plot(sm.s, rep.thresholds(), color="C0", ls="--", label=f"{rep.threshold_name} at each point's alpha")
        elif rep.threshold > result.cicn:
            ax.axhline(rep.threshold, color="C0", ls="--", label=f"{rep.threshold_name} {rep.threshold:.4f}")
        from rmp.paths.sample import segment_lengths

        ends = np.concatenate([[0.0], np.cumsum(segment_lengths(result.waypoints))])  # M-length, as sm.s
        ax.plot(ends, np.interp(ends, sm.s, sm.icn), "o", color="lime", mec="k", ms=5, label="waypoints")
        ax.set_ylim(0, max(0.35, float(sm.icn.max()) * 1.05))
        ax.set_xlabel("arc length s [m] (metric M: alpha counts 1.8/pi m per rad)" if turn else "arc length s [m]")
        ax.set_ylabel("ICN")
        ax2 = ax.twinx()
        ax2.semilogy(sm.s, np.maximum(rep.p_f, 1e-12), color="C3", label="P_F (estimator)")
        ax2.axhline(eps, color="C3", ls=":")
        ax2.set_ylim(1e-12, 2)
        ax2.set_ylabel("P_F (eq. 6), floor 1e-12", color="C3")
        ax.legend(loc="upper left", fontsize=8)
        verdict = "reliable along the whole path" if rep.feasible else "NOT reliable:\n" + rep.violations()[0]
        ax.set_title(f"(c) Along the motion: {verdict}", fontsize=9)
    ax.grid(alpha=0.3)
    if len(result.history):
        axes[1, 1].step(result.history_generations, result.history, where="post", color="C0")
        axes[1, 1].set_xlabel("generation")
        axes[1, 1].set_ylabel("best cost")
        axes[1, 1].set_title(f"(d) Convergence ({result.strategy}, stopped by {result.stopped_by})")
        axes[1, 1].grid(alpha=0.3)
    else:  # a planner without generations (the graph planner): what it reports instead
        bound = getattr(result, "bound_length_m", None)
        lines = [f"{result.planner} planner: no generations", f"final length {result.path_length:.4f} m (metric M)"]
        if bound is not None:
            lines.append(f"lattice path (optimal on the lattice) {bound:.4f} m")
        lines.append(f"{len(result.waypoints)} waypoints, {result.elapsed_s:.2f} s")
        axes[1, 1].text(
            0.5, 0.5, "\n".join(lines), ha="center", va="center", fontsize=11, transform=axes[1, 1].transAxes
        )
        axes[1, 1].set_axis_off()
        axes[1, 1].set_title(f"(d) {result.planner} planner ({result.strategy})")
    check = getattr(result.settings, "check", "waypoints")
    extra = f"; along the path: min ICN {rep.min_icn:.4f}, max P_F {100 * rep.max_p_f:.3g} %" if rep is not None else ""
    a0, a1 = np.degrees(result.waypoints[0, 2]), np.degrees(result.waypoints[-1, 2])
    alpha_text = f"alpha {a0:.1f} -> {a1:.1f} deg" if turn else f"alpha = {a0:.0f} deg"
    fig.suptitle(
        f"{result.strategy} plan ({check} check), {alpha_text}, "
        f"length {result.path_length:.3f} m{extra} ({result.estimator})"
    )
    return _save(fig, path)


# -- tolerance allocation (rmp.reliability.tolerances) ------------------------------------------------------------
def draw_contributions(ax, contributions: list[dict]) -> None:
    """Ranked contributions (`ToleranceAllocation.contributions`) as horizontal bars, the largest on top."""
    rows = [c for c in contributions if c["sigma"] > 0]
    names = [f"{c['parameter']} ({1000 * c['sigma']:.3g} mm)" for c in rows]
    ax.barh(np.arange(len(rows))[::-1], [100 * c["share"] for c in rows], color="C1")
    ax.set_yticks(np.arange(len(rows))[::-1], names, fontsize=8)
    ax.set_xlabel("share of the ICN margin's variance\non the decisive stretch [%]")  # two lines: fits the app
    ax.set_xlim(0, 100)
    ax.grid(alpha=0.3, axis="x")


def contributions_image(contributions: list[dict], title: str, width_in: float = 4.6) -> np.ndarray:
    """The bar chart of `draw_contributions` as an RGB image (H, W, 3) uint8 (the app's Tolerances section)."""
    n = sum(c["sigma"] > 0 for c in contributions)
    fig, ax = plt.subplots(figsize=(width_in, 0.9 + 0.28 * n), dpi=100)
    draw_contributions(ax, contributions)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.canvas.draw()
    img = np.asarray(cast("FigureCanvasAgg", fig.canvas).buffer_rgba())[..., :3].copy()
    plt.close(fig)
    return img


def plot_tolerances(result, path: str | Path) -> Path:
    """The allocation of `rmp.reliability.tolerances`: (a) nominal ICN and per-point P_F at sigma * k along the path
    with the decisive stretch, (b) P_F(path) against the factor on the drawn robots (with the 95 % bound and EPS),
    (c) the ranked contributions."""
    d = result.to_dict()
    sm, n = result.samples, result.n_samples
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.6))
    ax = axes[0]
    ax.plot(sm.s, sm.icn, color="C0", label="ICN (nominal)")
    ax.axhline(result.robot.cicn, color="C0", ls=":", label=f"CICN {result.robot.cicn:g}")
    st = d["stretch"]
    if st:
        ax.axvspan(st["s_from_m"], st["s_to_m"], color="C3", alpha=0.2, label="decisive stretch")
    ax.set_xlabel("arc length s [m]")
    ax.set_ylabel("ICN")
    ax.set_ylim(0, max(0.35, float(sm.icn.max()) * 1.05))
    ax2 = ax.twinx()
    ax2.plot(sm.s, result.common.lo.per_point, color="C3", lw=1, label="P_F per point at sigma * k")
    ax2.set_ylabel("P_F per point at sigma * k", color="C3")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title("(a) along the motion", fontsize=10)
    ax = axes[1]
    steps = sorted({(s["k"], s["failures"]) for s in d["bisection"]})
    ks = np.array([s[0] for s in steps])
    c = np.array([s[1] for s in steps])
    hi = np.array([clopper_pearson(int(x), n)[1] for x in c])
    ax.semilogy(ks[c > 0], c[c > 0] / n, "o-", color="C0", ms=4, label="P_F(path), drawn robots (0 not drawn)")
    ax.semilogy(ks, hi, "s--", color="C0", ms=3, alpha=0.6, label="upper end of the 95 % interval")
    ax.axhline(result.eps, color="C3", ls=":", label=f"EPS {result.eps:g}")
    ax.axvline(result.scale, color="k", lw=1, label=f"k = {result.scale:.4g}")
    ax.set_xscale("log")
    ax.set_xlabel("factor on every sigma")
    ax.set_ylabel("P_F(path)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    ax.set_title(f"(b) the bisection, n_s = {n:,}, common random numbers", fontsize=10)
    draw_contributions(axes[2], d["contributions"])
    axes[2].set_title("(c) contributions at sigma * k (first-order variance shares)", fontsize=10)
    fig.suptitle(
        f"How tight must {result.robot.name} be for this motion ({sm.length:.3f} m)? Every sigma x "
        f"{result.scale:.4g}: P_F(path) {d['p_f_path_text']} <= {result.eps:g}"
    )
    return _save(fig, path)
