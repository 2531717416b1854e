"""How a map reads: its colour map, its legend, the threshold contour, and probabilities in words. No GUI code.

- Both maps read the same way: danger at the warm (yellow) end of viridis. P_bar_F (eq. 6) is danger when high,
  so the failure map uses viridis; ICN (eq. 26) is danger when low, so the conditioning map uses it reversed.
- `threshold_contour`: the line ICN = threshold (CICN, or the Reliable CICN at the map's alpha) on the map's
  lattice triangles, the same polylines on both maps.
- `legend_image`: the colorbar with quantity, unit and source, and a swatch naming the contour.
- `percent`: a probability as the app prints it ("0.0357" -> "3.57 %", "1e-145" -> "< 1e-9 %").
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.tri import Triangulation

FIELD_CMAP = {"failure": "viridis", "conditioning": "viridis_r"}  # danger at the yellow end on both
QUANTITY = {
    "failure": ("P̄_F", "%", "probability of failure, eq. 6"),
    "conditioning": ("ICN", "dimensionless", "inverse condition number, eq. 26"),
}
CONTOUR_RGB = (230, 20, 140)  # magenta: the colour the app gives risk (P_bar_F > EPS) on the plan
TINY = 1e-9  # [%] below this a probability prints as "< 1e-9 %"
TINY_TEXT = "< 1e-9 %"


def cmap_for(field: str) -> str:
    """The matplotlib colour map name of a field ("failure" or "conditioning")."""
    return FIELD_CMAP.get(field, "viridis")


def percent(p: float, digits: int = 3) -> str:
    """A probability p in [0, 1] as a percentage with `digits` significant digits; "< 1e-9 %" when tiny (0 stays
    0 %)."""
    v = 100.0 * float(p)
    if v == 0.0:
        return "0 %"
    if v < TINY:
        return TINY_TEXT
    return f"{v:.{digits}g} %"


def threshold_contour(xy: np.ndarray, triangles: np.ndarray, icn: np.ndarray, level: float) -> list[np.ndarray]:
    """Polylines (each (n, 2) [m]) where the ICN (M,) on the lattice nodes xy (M, 2), linear on `triangles` (T, 3),
    equals `level`; empty if it never does."""
    if len(triangles) == 0 or not np.isfinite(level):
        return []
    used, faces = np.unique(triangles, return_inverse=True)
    faces = faces.reshape(triangles.shape)
    z = np.asarray(icn, float)[used]
    if not (z.min() < level < z.max()):
        return []
    tri = Triangulation(xy[used, 0], xy[used, 1], faces)
    ax = Figure().add_subplot()
    cs = ax.tricontour(tri, z, levels=[float(level)])
    return [np.asarray(seg, float) for seg in cs.allsegs[0] if len(seg) > 1]


def contour_segments(lines: list[np.ndarray]) -> np.ndarray:
    """Polylines -> (N, 2, 2) segments (for a line-segment node)."""
    segs = [np.stack([ln[:-1], ln[1:]], axis=1) for ln in lines if len(ln) > 1]
    return np.concatenate(segs) if segs else np.zeros((0, 2, 2))


TITLE_CHARS = 78  # the legend image's title fits this many characters; a longer one leaves out the description


def legend_title(field: str, source: str) -> str:
    """ "P̄_F [%] (probability of failure, eq. 6), from the stored map (Monte Carlo)"; without the description in
    parentheses when that would not fit the legend (TITLE_CHARS)."""
    sym, unit, what = QUANTITY[field]
    unit = "–" if unit == "dimensionless" else unit
    full = f"{sym} [{unit}] ({what}), from {source}"
    return full if len(full) <= TITLE_CHARS else f"{sym} [{unit}], from {source}"


@lru_cache(maxsize=16)
def legend_image(
    field: str, vmin: float, vmax: float, source: str, contour: str, width: int = 420, height: int = 96
) -> np.ndarray:
    """The map's legend, RGB uint8 (height, width, 3): a colorbar (P_bar_F in %, ICN as is) in the field's colour
    map, titled with quantity, unit and `source`, and a magenta swatch named `contour` (the threshold line)."""
    fig = Figure(figsize=(width / 100, height / 100), dpi=100)
    fig.patch.set_facecolor("white")
    ax = fig.add_axes((0.03, 0.52, 0.94, 0.18))
    scale = 100.0 if field == "failure" else 1.0
    sm = ScalarMappable(Normalize(vmin * scale, vmax * scale), cmap_for(field))
    cb = fig.colorbar(sm, cax=ax, orientation="horizontal")
    cb.ax.tick_params(labelsize=7, pad=1)
    fig.text(0.03, 0.93, legend_title(field, source), fontsize=7.5, va="top")
    fig.text(0.97, 0.1, "danger →" if field == "failure" else "← danger", fontsize=7, ha="right", va="center")
    if contour:
        fig.add_artist(Line2D([0.03, 0.09], [0.1, 0.1], lw=2.2, color=np.array(CONTOUR_RGB) / 255))
        fig.text(0.11, 0.1, contour, fontsize=7.5, va="center")
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()
