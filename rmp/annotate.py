"""Exported pictures a user can hand on: the browser's render with a colorbar, a scale bar and a caption.

The render comes from the browser (viser's `get_render`); everything added here is drawn on the
server with matplotlib, so the colorbar uses the same colormap and range as the map on screen.
"""

from __future__ import annotations

import numpy as np

FIELD_LABELS = {"failure": "P_F (eq. 6)", "conditioning": "ICN"}


def annotate(render: np.ndarray, *, field: str, vmin: float, vmax: float, caption: list[str],
             m_per_px: float | None = None) -> np.ndarray:
    """render (H, W, 3) uint8 -> (H + band, W, 3) uint8 with a colorbar and caption below, and a scale bar
    on the image when the view is top-down (`m_per_px`: metres per pixel)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    import textwrap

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
    sm = plt.cm.ScalarMappable(norm=Normalize(vmin, vmax), cmap="viridis")
    cb = fig.colorbar(sm, cax=cax, orientation="horizontal")
    cb.ax.tick_params(labelsize=7)
    fig.text(0.03 + min(0.4, 360 / w) + 0.02, (band - 16) / (h + band), FIELD_LABELS.get(field, field), ha="left",
             va="center", fontsize=9)
    fig.text(0.03, (band - 48) / (h + band), "\n".join(lines), ha="left", va="top", fontsize=8, family="monospace",
             linespacing=1.25)
    fig.canvas.draw()
    out = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    plt.close(fig)
    return out


def top_view_scale(position, look_at, fov: float, height_px: int) -> float | None:
    """Metres per pixel on z = 0 for a camera looking straight down (None for any other view)."""
    p, t = np.asarray(position, float), np.asarray(look_at, float)
    d = t - p
    if np.linalg.norm(d[:2]) > 1e-3 * abs(d[2]) or d[2] >= 0:
        return None
    return float(2 * abs(p[2]) * np.tan(fov / 2) / height_px)
