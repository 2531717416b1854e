"""Compiled distances between the mechanism's bodies and polygon obstacles: point and segment to segment, inside a
polygon, and the polygons' edge trees (bounding boxes over runs of TREE_LEAF consecutive edges), so that an outline
of 10,000 points costs about what a box does. `rmp.collision.clearance` builds the clearance from these."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

TREE_LEAF = 8  # edges in a leaf of a polygon's edge tree (`edge_tree`)
_SLACK = 1e-9  # [m] a body's distance is measured exactly when it may come within this of the best so far
_STACK = 128  # the trees' traversal stack: > depth + 1 (a balanced tree of MAX_POINTS edges has depth 11)


@nb.njit(cache=True, inline="always")
def _pt_seg(px, py, ax, ay, bx, by):  # pragma: no cover - compiled
    """Distance of the point p to the segment ab [m]."""
    dx, dy = bx - ax, by - ay
    q = dx * dx + dy * dy
    t = 0.0 if q <= 0.0 else ((px - ax) * dx + (py - ay) * dy) / q
    t = min(1.0, max(0.0, t))
    ex, ey = ax + t * dx - px, ay + t * dy - py
    return math.sqrt(ex * ex + ey * ey)


@nb.njit(cache=True, inline="always")
def _orient(ax, ay, bx, by, cx, cy):  # pragma: no cover - compiled
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@nb.njit(cache=True)
def _cross(ax, ay, bx, by, cx, cy, dx, dy):  # pragma: no cover - compiled
    """True if the closed segments ab and cd share a point."""
    d1 = _orient(cx, cy, dx, dy, ax, ay)
    d2 = _orient(cx, cy, dx, dy, bx, by)
    d3 = _orient(ax, ay, bx, by, cx, cy)
    d4 = _orient(ax, ay, bx, by, dx, dy)
    if ((d1 > 0.0 and d2 < 0.0) or (d1 < 0.0 and d2 > 0.0)) and ((d3 > 0.0 and d4 < 0.0) or (d3 < 0.0 and d4 > 0.0)):
        return True
    return (
        (d1 == 0.0 and _pt_seg(ax, ay, cx, cy, dx, dy) == 0.0)
        or (d2 == 0.0 and _pt_seg(bx, by, cx, cy, dx, dy) == 0.0)
        or (d3 == 0.0 and _pt_seg(cx, cy, ax, ay, bx, by) == 0.0)
        or (d4 == 0.0 and _pt_seg(dx, dy, ax, ay, bx, by) == 0.0)
    )


@nb.njit(cache=True)
def _seg_seg(ax, ay, bx, by, cx, cy, dx, dy):  # pragma: no cover - compiled
    """Distance between the segments ab and cd [m] (0 when they meet)."""
    if _cross(ax, ay, bx, by, cx, cy, dx, dy):
        return 0.0
    return min(
        min(_pt_seg(ax, ay, cx, cy, dx, dy), _pt_seg(bx, by, cx, cy, dx, dy)),
        min(_pt_seg(cx, cy, ax, ay, bx, by), _pt_seg(dx, dy, ax, ay, bx, by)),
    )


@nb.njit(cache=True)
def _inside(px, py, pts, i0, i1):  # pragma: no cover - compiled
    """True if p lies inside the polygon pts[i0:i1] (even-odd rule)."""
    inside = False
    j = i1 - 1
    for i in range(i0, i1):
        xi, yi, xj, yj = pts[i, 0], pts[i, 1], pts[j, 0], pts[j, 1]
        if (yi > py) != (yj > py) and px < (xj - xi) * (py - yi) / (yj - yi) + xi:
            inside = not inside
        j = i
    return inside


@nb.njit(cache=True)
def _to_boundary(px, py, pts, i0, i1):  # pragma: no cover - compiled
    """Distance of p to the boundary of the polygon pts[i0:i1] [m]."""
    d = np.inf
    j = i1 - 1
    for i in range(i0, i1):
        d = min(d, _pt_seg(px, py, pts[j, 0], pts[j, 1], pts[i, 0], pts[i, 1]))
        j = i
    return d


@nb.njit(cache=True, inline="always")
def _box_pt(px, py, boxes, nd):  # pragma: no cover - compiled
    """Distance of the point p to the box of tree node nd [m] (0 inside)."""
    dx = max(boxes[nd, 0] - px, 0.0, px - boxes[nd, 2])
    dy = max(boxes[nd, 1] - py, 0.0, py - boxes[nd, 3])
    return math.sqrt(dx * dx + dy * dy)


@nb.njit(cache=True, inline="always")
def _pt_seg2(px, py, ax, ay, dx, dy, q):  # pragma: no cover - compiled
    """Squared distance of p to the segment from a along (dx, dy), q = dx^2 + dy^2 [m^2]."""
    t = 0.0 if q <= 0.0 else ((px - ax) * dx + (py - ay) * dy) / q
    t = min(1.0, max(0.0, t))
    ex, ey = ax + t * dx - px, ay + t * dy - py
    return ex * ex + ey * ey


@nb.njit(cache=True)
def _box_seg(ax, ay, bx, by, boxes, nd):  # pragma: no cover - compiled
    """Distance of the segment ab to the box of tree node nd [m] (0 when they meet): apart, it is attained at an
    end of the segment or a corner of the box."""
    x0, y0, x1, y1 = boxes[nd, 0], boxes[nd, 1], boxes[nd, 2], boxes[nd, 3]
    dx, dy = bx - ax, by - ay
    if min(ax, bx) <= x1 and max(ax, bx) >= x0 and min(ay, by) <= y1 and max(ay, by) >= y0:
        s0 = dx * (y0 - ay) - dy * (x0 - ax)
        s1 = dx * (y0 - ay) - dy * (x1 - ax)
        s2 = dx * (y1 - ay) - dy * (x0 - ax)
        s3 = dx * (y1 - ay) - dy * (x1 - ax)
        if not ((s0 > 0.0 and s1 > 0.0 and s2 > 0.0 and s3 > 0.0) or (s0 < 0.0 and s1 < 0.0 and s2 < 0.0 and s3 < 0.0)):
            return 0.0  # the segment's line passes through the box within the segment's extent
    q = dx * dx + dy * dy
    ex, ey = max(x0 - ax, 0.0, ax - x1), max(y0 - ay, 0.0, ay - y1)
    fx, fy = max(x0 - bx, 0.0, bx - x1), max(y0 - by, 0.0, by - y1)
    d2 = min(ex * ex + ey * ey, fx * fx + fy * fy)
    d2 = min(d2, _pt_seg2(x0, y0, ax, ay, dx, dy, q), _pt_seg2(x1, y0, ax, ay, dx, dy, q))
    d2 = min(d2, _pt_seg2(x0, y1, ax, ay, dx, dy, q), _pt_seg2(x1, y1, ax, ay, dx, dy, q))
    return math.sqrt(d2)


@nb.njit(cache=True)
def _seg_to_edges(ax, ay, bx, by, pts, boxes, nodes, root, d, stack):  # pragma: no cover - compiled
    """min(d, distance of the segment ab to the polygon's edges under tree node `root`) [m]: exact, the
    subtrees whose box lies at least d away are skipped (nearer child first)."""
    stack[0], top = root, 0  # scratch of _STACK
    while top >= 0:
        nd = stack[top]
        top -= 1
        if _box_seg(ax, ay, bx, by, boxes, nd) >= d:
            continue
        left, right = nodes[nd, 2], nodes[nd, 3]
        if left < 0:
            j = nodes[nd, 4]
            for i in range(nodes[nd, 0], nodes[nd, 1]):
                d = min(d, _seg_seg(ax, ay, bx, by, pts[j, 0], pts[j, 1], pts[i, 0], pts[i, 1]))
                j = i
        else:
            if _box_seg(ax, ay, bx, by, boxes, left) < _box_seg(ax, ay, bx, by, boxes, right):
                left, right = right, left
            stack[top + 1], stack[top + 2] = left, right  # the nearer one (right) is popped first
            top += 2
    return d


@nb.njit(cache=True)
def _pt_to_edges(px, py, pts, boxes, nodes, root, stack):  # pragma: no cover - compiled
    """Distance of p to the polygon's boundary (the edges under tree node `root`) [m], as `_to_boundary`."""
    d = np.inf
    stack[0], top = root, 0  # scratch of _STACK
    while top >= 0:
        nd = stack[top]
        top -= 1
        if _box_pt(px, py, boxes, nd) >= d:
            continue
        left, right = nodes[nd, 2], nodes[nd, 3]
        if left < 0:
            j = nodes[nd, 4]
            for i in range(nodes[nd, 0], nodes[nd, 1]):
                d = min(d, _pt_seg(px, py, pts[j, 0], pts[j, 1], pts[i, 0], pts[i, 1]))
                j = i
        else:
            if _box_pt(px, py, boxes, left) < _box_pt(px, py, boxes, right):
                left, right = right, left
            stack[top + 1], stack[top + 2] = left, right
            top += 2
    return d


@nb.njit(cache=True)
def _inside_edges(px, py, pts, boxes, nodes, root, stack):  # pragma: no cover - compiled
    """True if p lies inside the polygon of tree node `root` (even-odd rule, as `_inside`): only the edges whose
    box spans p's height and reaches right of p can cross the ray from p along +x."""
    if px < boxes[root, 0] or px > boxes[root, 2] or py < boxes[root, 1] or py > boxes[root, 3]:
        return False
    inside = False
    stack[0], top = root, 0  # scratch of _STACK
    while top >= 0:
        nd = stack[top]
        top -= 1
        if py < boxes[nd, 1] or py >= boxes[nd, 3] or px > boxes[nd, 2]:
            continue
        if nodes[nd, 2] < 0:
            j = nodes[nd, 4]
            for i in range(nodes[nd, 0], nodes[nd, 1]):
                xi, yi, xj, yj = pts[i, 0], pts[i, 1], pts[j, 0], pts[j, 1]
                if (yi > py) != (yj > py) and px < (xj - xi) * (py - yi) / (yj - yi) + xi:
                    inside = not inside
                j = i
        else:
            stack[top + 1], stack[top + 2] = nodes[nd, 2], nodes[nd, 3]
            top += 2
    return inside


@nb.njit(cache=True)
def _corners_inside(cp, c0, c1, pts, boxes, nodes, root, depth, stack):  # pragma: no cover - compiled
    """max(depth, the largest distance to the boundary of the closed chain cp[c0:c1] of the polygon's corners
    (under tree node `root`) inside it): only the subtrees whose box meets the chain's box are visited."""
    x0, y0, x1, y1 = np.inf, np.inf, -np.inf, -np.inf
    for a in range(c0, c1):
        x0, y0, x1, y1 = min(x0, cp[a, 0]), min(y0, cp[a, 1]), max(x1, cp[a, 0]), max(y1, cp[a, 1])
    stack[0], top = root, 0  # scratch of _STACK
    while top >= 0:
        nd = stack[top]
        top -= 1
        if boxes[nd, 0] > x1 or boxes[nd, 2] < x0 or boxes[nd, 1] > y1 or boxes[nd, 3] < y0:
            continue
        if nodes[nd, 2] < 0:
            for i in range(nodes[nd, 0], nodes[nd, 1]):  # the corners ending the node's edges
                px, py = pts[i, 0], pts[i, 1]
                if x0 <= px <= x1 and y0 <= py <= y1 and _inside(px, py, cp, c0, c1):
                    depth = max(depth, _to_boundary(px, py, cp, c0, c1))
        else:
            stack[top + 1], stack[top + 2] = nodes[nd, 2], nodes[nd, 3]
            top += 2
    return depth


@nb.njit(cache=True)
def _chain_vs_polygon(cp, c0, c1, closed, pts, boxes, nodes, root, bound, sign, stack):  # pragma: no cover - compiled
    """Signed core distance of a chain of points cp[c0:c1] (a closed polygon if `closed`, else one segment) to
    the polygon under tree node `root` (`edge_tree`): the distance when apart, else minus the depth of the deepest
    corner inside the other; a distance >= `bound` is returned as `bound` (the caller's best so far: the edges
    that cannot beat it are not measured), and with `sign` 0 when the boundaries meet (the depth not measured).
    Exactly the value of all edge pairs and corners otherwise: the tree only skips those that cannot change it,
    and when the two boundaries do not meet one corner of each tells whether it lies inside the other (then all
    its corners do)."""
    nc = c1 - c0
    ne = nc if closed else nc - 1
    d = max(bound, _SLACK)  # > 0, so d > 0 below means that no two edges meet
    for e in range(ne):
        a = c0 + e
        b = c0 + (e + 1) % nc
        d = _seg_to_edges(cp[a, 0], cp[a, 1], cp[b, 0], cp[b, 1], pts, boxes, nodes, root, d, stack)
    if sign and d == 0.0:
        return 0.0
    depth = -1.0
    i0 = nodes[root, 0]
    if d > 0.0:  # apart or nested: the chain inside the polygon, or (closed) the polygon inside the chain
        if _inside_edges(cp[c0, 0], cp[c0, 1], pts, boxes, nodes, root, stack):
            for a in range(c0, c1):
                depth = max(depth, _pt_to_edges(cp[a, 0], cp[a, 1], pts, boxes, nodes, root, stack))
        elif closed and _inside(pts[i0, 0], pts[i0, 1], cp, c0, c1):
            depth = _corners_inside(cp, c0, c1, pts, boxes, nodes, root, depth, stack)
    else:
        for a in range(c0, c1):
            if _inside_edges(cp[a, 0], cp[a, 1], pts, boxes, nodes, root, stack):
                depth = max(depth, _pt_to_edges(cp[a, 0], cp[a, 1], pts, boxes, nodes, root, stack))
        if closed:
            depth = _corners_inside(cp, c0, c1, pts, boxes, nodes, root, depth, stack)
    if depth >= 0.0:
        return -depth
    return 0.0 if d == 0.0 else d


def edge_tree(pts: np.ndarray, off: np.ndarray, leaf: int = TREE_LEAF) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The polygons' edges in bounding-box trees, for the compiled distance and inside tests: boxes (N, 4) float
    (x_min, y_min, x_max, y_max) and nodes (N, 5) int64 (first edge, end edge, left child, right child or -1, -1
    at a leaf, start point of the first edge) of every node, and the root of each polygon (Q,) int64. Edge i of
    polygon q runs from point i - 1 (off[q + 1] - 1 for i = off[q]) to point i; a node holds a run of consecutive
    edges (a piece of the outline) halved down to `leaf` edges, so a query visits O(log n) nodes of an outline
    of n points instead of all its edges."""
    boxes: list[np.ndarray] = []
    nodes: list[list[int]] = []
    roots = np.zeros(len(off) - 1, np.int64)

    for q in range(len(off) - 1):
        i0, i1 = int(off[q]), int(off[q + 1])
        p = pts[i0:i1]
        prev = np.roll(p, 1, axis=0)
        lo, hi = np.minimum(p, prev), np.maximum(p, prev)  # edge boxes

        def build(a: int, b: int, i0: int = i0, i1: int = i1, lo: np.ndarray = lo, hi: np.ndarray = hi) -> int:
            k = len(nodes)
            nodes.append([i0 + a, i0 + b, -1, -1, i0 + a - 1 if a > 0 else i1 - 1])
            boxes.append(np.concatenate([lo[a:b].min(axis=0), hi[a:b].max(axis=0)]))
            if b - a > leaf:
                mid = (a + b) // 2
                nodes[k][2], nodes[k][3] = build(a, mid), build(mid, b)
            return k

        roots[q] = build(0, i1 - i0)
    return (
        np.array(boxes, float).reshape(-1, 4),
        np.array(nodes, np.int64).reshape(-1, 5),
        roots,
    )
