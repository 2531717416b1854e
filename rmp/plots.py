"""PNG figures: failure and conditioning maps (Fig. 5 style), paths and convergence (Figs. 6-9)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.tri import Triangulation  # noqa: E402

from rmp.maps import FailureMap  # noqa: E402


def _triangulation(fmap: FailureMap, k: int) -> Triangulation:
    """Triangles inside the workspace only: holes and the outside stay white."""
    return Triangulation(fmap.xy[:, 0], fmap.xy[:, 1], fmap.inside_triangles(k))


def draw_map(ax, fmap: FailureMap, k: int, kind: str, path: np.ndarray | None = None):
    """Draw the failure ('failure': P_bar_F, eq. 6) or conditioning ('conditioning': ICN) map of alpha k."""
    values, vmin, vmax = fmap.display_field(k, kind)
    label = r"$\bar P_F$ (eq. 6)" if kind == "failure" else "ICN"
    art = ax.tripcolor(_triangulation(fmap, k), values, shading="gouraud", cmap="viridis", vmin=vmin, vmax=vmax)
    if path is not None:
        ax.plot(path[:, 0], path[:, 1], "-", color="red", lw=2)
        ax.plot(path[1:-1, 0], path[1:-1, 1], "o", color="lime", mec="k", ms=6)
        ax.plot(path[[0, -1], 0], path[[0, -1], 1], "s", color="white", mec="k", ms=7)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    plt.colorbar(art, ax=ax, label=label, shrink=0.85)
    return art


def plot_maps(fmap: FailureMap, out_dir: str | Path) -> list[Path]:
    """One PNG per alpha with the failure and the conditioning maps side by side."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for k, a in enumerate(fmap.alphas):
        fig, axes = plt.subplots(1, 2, figsize=(12, 5.2))
        draw_map(axes[0], fmap, k, "failure")
        axes[0].set_title(f"Failure map, alpha = {np.degrees(a):.0f} deg (CICN {fmap.cicn})")
        draw_map(axes[1], fmap, k, "conditioning")
        axes[1].set_title(f"Conditioning map, alpha = {np.degrees(a):.0f} deg")
        fig.tight_layout()
        p = out_dir / f"maps_alpha_{np.degrees(a):+04.0f}deg.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        written.append(p)
    return written


def plot_plan(fmap: FailureMap, result, path: str | Path) -> Path:
    """Conditioning map, failure map (path red, waypoints green) and convergence graph, like Figs. 6-9."""
    k = int(np.argmin(np.abs(fmap.alphas - result.waypoints[0, 2])))
    fig, axes = plt.subplots(1, 3, figsize=(17, 5.2))
    draw_map(axes[0], fmap, k, "conditioning", result.waypoints)
    axes[0].set_title("(a) Conditioning map")
    draw_map(axes[1], fmap, k, "failure", result.waypoints)
    axes[1].set_title("(b) Failure map")
    axes[2].plot(np.arange(1, len(result.history) + 1), result.history, color="C0")
    axes[2].set_xlabel("generation")
    axes[2].set_ylabel("best cost")
    axes[2].set_title(f"(c) Convergence ({result.strategy}, stopped by {result.stopped_by})")
    axes[2].grid(alpha=0.3)
    fig.suptitle(f"{result.strategy} plan, alpha = {np.degrees(result.waypoints[0, 2]):.0f} deg: mean ICN "
                 f"{result.mean_icn:.4f}, mean P_F {100 * result.mean_p_f:.3f} % ({result.estimator})")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
