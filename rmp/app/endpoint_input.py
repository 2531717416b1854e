"""An endpoint typed or dragged: the task change it makes, and why a typed one is refused (outside the map)."""

from __future__ import annotations


def moved_to(name: str, p) -> dict:
    """The task change (`PlannerSession.update`) that puts endpoint `name` at `p`: (x, y) [m], or a spatial robot's
    (x, y, z) [m] (z its third coordinate)."""
    third = {f"alpha_{name}": float(p[2])} if len(p) == 3 else {}
    return {name: (float(p[0]), float(p[1])), **third}


def out_of_range(bounds, fmap, name: str, xy) -> str | None:
    """Why a typed endpoint (x, y) [m], or a spatial robot's (x, y, z), is outside the map's range (one line, in mm):
    x and y within `bounds` (the grid's (lo, hi)), z within the map's slices; or None."""
    lo, hi = bounds
    spans = [("x", xy[0], lo[0], hi[0]), ("y", xy[1], lo[1], hi[1])]
    if len(xy) == 3:
        spans.append((fmap.third.name, xy[2], float(min(fmap.alphas)), float(max(fmap.alphas))))
    for axis, v, a, b in spans:
        if not a <= v <= b:
            return (
                f"{name} {axis} = {1000 * v:.4g} mm is outside the map's range [{1000 * a:.0f}, "
                f"{1000 * b:.0f}] mm; the {name} stays where it was"
            )
    return None
