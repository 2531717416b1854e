"""Exported pictures a user can hand on: the browser's render with a colorbar, a scale bar and a caption.

The render comes from the browser (viser's `get_render`); everything added here is drawn on the
server with matplotlib, so the colorbar uses the same colormap and range as the map on screen.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, cast

import numpy as np

from rmp.report.mapstyle import CONTOUR_RGB, QUANTITY, cmap_for

if TYPE_CHECKING:
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # the canvas once matplotlib.use("Agg")

FIELD_LABELS = {"failure": "P̄_F (eq. 6)", "conditioning": "ICN (eq. 26)"}


def annotate(
    render: np.ndarray, *, field: str, vmin: float, vmax: float, caption: list[str], m_per_px: float | None = None
) -> np.ndarray:
    """render (H, W, 3) uint8 -> (H + band, W, 3) uint8 with a colorbar and caption below, and a scale bar
    on the image when the view is top-down (`m_per_px`: metres per pixel)."""
    import matplotlib

    matplotlib.use("Agg")
    import textwrap

    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    h, w = render.shape[:2]
    width_chars = max(40, int((w - 40) / 6.8))  # 8 pt monospace is about 6.7 px per character at 100 dpi
    lines = [part for line in caption for part in textwrap.wrap(line, width_chars, subsequent_indent="  ")]
    band = 62 + 14 * len(lines)
    dpi = 100
    fig = plt.figure(figsize=(w / dpi, (h + band) / dpi), dpi=dpi)
    ax = fig.add_axes((0, band / (h + band), 1, h / (h + band)))
    ax.imshow(render, interpolation="nearest")
    ax.set_axis_off()
    if m_per_px is not None and m_per_px > 0:
        length = 0.1 if 0.1 / m_per_px < 0.4 * w else 0.01
        px = length / m_per_px
        x0, y0 = 20, h - 24
        ax.plot([x0, x0 + px], [y0, y0], color="black", lw=4, solid_capstyle="butt")
        ax.text(x0 + px / 2, y0 - 8, f"{length * 1000:.0f} mm", ha="center", va="bottom", fontsize=9)
    cax = fig.add_axes((0.03, (band - 22) / (h + band), min(0.4, 360 / w), 12 / (h + band)))
    sm = plt.cm.ScalarMappable(norm=Normalize(vmin, vmax), cmap=cmap_for(field))
    cb = fig.colorbar(sm, cax=cax, orientation="horizontal")
    cb.ax.tick_params(labelsize=7)
    fig.text(
        0.03 + min(0.4, 360 / w) + 0.02,
        (band - 16) / (h + band),
        FIELD_LABELS.get(field, field),
        ha="left",
        va="center",
        fontsize=9,
    )
    fig.text(
        0.03,
        (band - 48) / (h + band),
        "\n".join(lines),
        ha="left",
        va="top",
        fontsize=8,
        family="monospace",
        linespacing=1.25,
    )
    fig.canvas.draw()
    out = np.asarray(cast("FigureCanvasAgg", fig.canvas).buffer_rgba())[..., :3].copy()
    plt.close(fig)
    return out


def top_view_scale(position, look_at, fov: float, height_px: int) -> float | None:
    """Metres per pixel on z = 0 for a camera looking straight down (None for any other view)."""
    p, t = np.asarray(position, float), np.asarray(look_at, float)
    d = t - p
    if np.linalg.norm(d[:2]) > 1e-3 * abs(d[2]) or d[2] >= 0:
        return None
    return float(2 * abs(p[2]) * np.tan(fov / 2) / height_px)


def annotate_figure(
    render: np.ndarray,
    *,
    field: str,
    vmin: float,
    vmax: float,
    source: str,
    contour: str,
    caption: list[str],
    scale: int = 2,
    m_per_px: float | None = None,
    kept: Sequence[tuple[tuple[int, int, int], str]] = (),
) -> np.ndarray:
    """A cropped render (H, W, 3) uint8 at `scale` (2x, 3x) -> (H + band, W, 3): a scale bar on it, below it the
    colorbar in the field's colour map (P_bar_F in %), quantity, unit and source, the threshold contour's name, one
    line per kept plan (a swatch of its colour (RGB 0..255) and its label) and a short caption; every size is
    `scale` times that of a 1x figure (fonts included)."""
    import matplotlib

    matplotlib.use("Agg")
    import textwrap

    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize
    from matplotlib.lines import Line2D

    h, w = render.shape[:2]
    k = float(scale)
    caption = [p for line in caption for p in textwrap.wrap(line, max(40, int(w / (5.6 * k))), subsequent_indent="  ")]
    band = int(k * (58 + 13 * len(caption) + 13 * len(kept)))
    dpi = 100 * k
    fig = plt.figure(figsize=(w / dpi, (h + band) / dpi), dpi=dpi)
    H = h + band
    ax = fig.add_axes((0, band / H, 1, h / H))
    ax.imshow(render, interpolation="nearest")
    ax.set_axis_off()
    if m_per_px is not None and m_per_px > 0:
        length = 0.05 if 0.05 / m_per_px < 0.4 * w else 0.01
        px = length / m_per_px
        x0, y0 = 12 * k, h - 14 * k
        ax.plot([x0, x0 + px], [y0, y0], color="black", lw=3, solid_capstyle="butt")
        ax.text(x0 + px / 2, y0 - 5 * k, f"{length * 1000:.0f} mm", ha="center", va="bottom", fontsize=8)
    cw = min(0.42, 260 * k / w)
    cax = fig.add_axes((0.03, (band - 20 * k) / H, cw, 9 * k / H))
    s = 100.0 if field == "failure" else 1.0
    cb = fig.colorbar(
        plt.cm.ScalarMappable(norm=Normalize(vmin * s, vmax * s), cmap=cmap_for(field)),
        cax=cax,
        orientation="horizontal",
    )
    cb.ax.tick_params(labelsize=6, pad=1)
    sym, unit, _ = QUANTITY[field]
    fig.text(0.03 + cw + 0.02, (band - 12 * k) / H, f"{sym} [{unit}], {source}", ha="left", va="center", fontsize=7)
    fig.text(
        0.03 + cw + 0.02,
        (band - 24 * k) / H,
        f"— {contour}",
        ha="left",
        va="center",
        fontsize=7,
        color=np.array(CONTOUR_RGB) / 255,
    )
    for i, (rgb, label) in enumerate(kept):
        y = (band - (44 + 13 * i) * k) / H
        fig.add_artist(Line2D([0.03, 0.03 + 18 * k / w], [y, y], color=np.array(rgb) / 255, lw=2.5))
        fig.text(0.03 + 24 * k / w, y, label, ha="left", va="center", fontsize=7)
    fig.text(
        0.03,
        (band - (42 + 13 * len(kept)) * k) / H,
        "\n".join(caption),
        ha="left",
        va="top",
        fontsize=7,
        linespacing=1.3,
    )
    fig.canvas.draw()
    out = np.asarray(cast("FigureCanvasAgg", fig.canvas).buffer_rgba())[..., :3].copy()
    plt.close(fig)
    return out
