"""Large polygons (a CAD outline of 10,000 points): read and validated in well under a second, and their clearance
by the edge trees (rmp.collision.distance.edge_tree) equal to a brute-force numpy distance to every edge of the
original polygon, written here."""

import math
import time

import numpy as np
import pytest

from rmp.arch import bodies, kernel_constants
from rmp.arch.poses import M_DIAG
from rmp.collision.clearance import clearance, is_clear, packed, segment_collision
from rmp.collision.distance import edge_tree
from rmp.collision.obstacles import MAX_POINTS, Obstacles, Polygon, _first_crossing, load_obstacles
from rmp.errors import InvalidParameter
from rmp.io.robot import PAPER_ROBOT

M = PAPER_ROBOT.manipulator
R = PAPER_ROBOT.link_radius
CENTER = np.array([-0.095, 0.03])  # on the obstacle-free route of paper task 1


def outline(n=MAX_POINTS, center=CENTER, half=(0.015, 0.010), jag=0.0003, seed=0):
    """A rounded rectangle (superellipse) of n points, each pulled inwards by up to `jag` [m] (star-shaped)."""
    th = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    c, s = np.cos(th), np.sin(th)
    r = (np.abs(c / half[0]) ** 8 + np.abs(s / half[1]) ** 8) ** (-1 / 8)
    r = r - np.random.default_rng(seed).uniform(0.0, jag, n)
    return np.column_stack([center[0] + r * c, center[1] + r * s])


def _obstacles(p):
    return Obstacles(polygons=(Polygon(tuple((float(x), float(y)) for x, y in p)),))


# --- the brute force: every edge, in numpy -------------------------------------------------------------------------


def _pt_seg(p, a, b):
    """Distances (K, E) of the points p (K, 2) to the segments a -> b (E, 2)."""
    d = b - a
    q = np.maximum((d * d).sum(axis=1), 1e-300)
    t = np.clip(((p[:, None, :] - a[None]) * d[None]).sum(axis=2) / q, 0.0, 1.0)
    return np.linalg.norm(a[None] + t[..., None] * d[None] - p[:, None, :], axis=2)


def _seg_dist(a, b, c, d):
    """Distance of the segment ab (2,) to each segment c -> d (E, 2): 0 where they cross."""

    def orient(o, u, v):
        return (u[..., 0] - o[..., 0]) * (v[..., 1] - o[..., 1]) - (u[..., 1] - o[..., 1]) * (v[..., 0] - o[..., 0])

    cross = (np.sign(orient(c, d, a)) * np.sign(orient(c, d, b)) < 0) & (
        np.sign(orient(a, b, c)) * np.sign(orient(a, b, d)) < 0
    )
    out = np.minimum(
        np.minimum(_pt_seg(a[None], c, d)[0], _pt_seg(b[None], c, d)[0]),
        np.minimum(_pt_seg(c, a[None], b[None])[:, 0], _pt_seg(d, a[None], b[None])[:, 0]),
    )
    return np.where(cross, 0.0, out)


def _inside(p, ring):
    """(K,) bool: the points p (K, 2) inside the ring (n, 2), even-odd rule."""
    a, b = ring, np.roll(ring, -1, axis=0)
    px, py = p[:, None, 0], p[:, None, 1]
    spans = (a[None, :, 1] > py) != (b[None, :, 1] > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = a[None, :, 0] + (py - a[None, :, 1]) * (b[None, :, 0] - a[None, :, 0]) / (b[None, :, 1] - a[None, :, 1])
    return (spans & (px < x)).sum(axis=1) % 2 == 1


def _chain_vs_ring(chain, closed, ring):
    """As the module docstring of rmp.collision.clearance: the core distance when apart, else minus the depth of
    the deepest corner of either inside the other."""
    e0, e1 = ring, np.roll(ring, -1, axis=0)
    ends = list(zip(chain, np.roll(chain, -1, axis=0))) if closed else [(chain[0], chain[1])]
    d = min(_seg_dist(a, b, e0, e1).min() for a, b in ends)
    depth = -1.0
    inner = chain[_inside(chain, ring)]
    if len(inner):
        depth = _pt_seg(inner, e0, e1).min(axis=1).max()
    if closed:
        inner = ring[_inside(ring, chain)]
        if len(inner):
            depth = max(depth, _pt_seg(inner, chain, np.roll(chain, -1, axis=0)).min(axis=1).max())
    return -depth if depth >= 0 else d


def brute_clearance(pose, ring, r=R):
    segs, plat = bodies(M, np.asarray(pose, float)[None])
    vals = [_chain_vs_ring(s, False, ring) for s in segs[0]] + [_chain_vs_ring(plat[0], True, ring)]
    return min(vals) - r


# --- the tests --------------------------------------------------------------------------------------------------------


def test_a_10000_point_outline_reads_and_validates_in_well_under_a_second(tmp_path):
    p = outline()
    f = tmp_path / "outline.toml"
    f.write_text(_obstacles(p).to_toml())
    t = time.perf_counter()
    ob = load_obstacles(f)
    took = time.perf_counter() - t
    assert len(ob.polygons[0].points) == MAX_POINTS
    assert took < 3.0, took  # 0.3 s here; the pairwise check of every two edges in Python took 82 s
    t = time.perf_counter()
    ob.hash, packed(ob, R)  # content hash and the packed arrays with the edge tree
    assert time.perf_counter() - t < 1.0
    bad = p.copy()
    bad[[5000, 5001]] = bad[[5001, 5000]]  # two neighbours swapped: edges 5000 and 5002 cross
    f.write_text(_obstacles(bad).to_toml())
    t = time.perf_counter()
    with pytest.raises(InvalidParameter, match=r"self-intersecting \(edges 5000 and 5002 cross\)"):
        load_obstacles(f)
    assert time.perf_counter() - t < 3.0


def _pairwise_first_crossing(pts):
    """The validation before: every pair of non-neighbouring closed edges, in order."""

    def orient(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def on(a, b, c, d):
        return d == 0 and min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(a[1], b[1])

    n = len(pts)
    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            p, q, r, s = pts[i], pts[(i + 1) % n], pts[j], pts[(j + 1) % n]
            d1, d2, d3, d4 = orient(r, s, p), orient(r, s, q), orient(p, q, r), orient(p, q, s)
            if ((d1 > 0) != (d2 > 0)) and ((d3 > 0) != (d4 > 0)) and 0 not in (d1, d2, d3, d4):
                return (i, j)
            if on(r, s, p, d1) or on(r, s, q, d2) or on(p, q, r, d3) or on(p, q, s, d4):
                return (i, j)
    return None


def test_the_sweep_finds_the_same_first_crossing_as_every_pair():
    rng = np.random.default_rng(1)
    simple = 0
    for t in range(1500):
        n = int(rng.integers(3, 14))
        grid = t % 3 == 0  # points on a coarse grid: collinear edges, touching corners
        p = rng.integers(0, 4, (n, 2)) / 4 if grid else rng.random((n, 2))
        pts = [(float(x), float(y)) for x, y in p]
        got = _pairwise_first_crossing(pts)
        simple += got is None
        assert _first_crossing(pts) == got, pts
    assert simple > 100


@pytest.fixture(scope="module")
def sample_poses():
    """Poses of the paper robot around the outline: colliding, near (< 10 mm) and farther, 24 of each."""
    ob = _obstacles(outline())
    rng = np.random.default_rng(2)
    n = 6000
    p = np.column_stack([rng.uniform(-0.2, 0.1, n), rng.uniform(-0.12, 0.2, n), rng.uniform(-0.6, 1.2, n)])
    c = clearance(M, p, ob, R).value
    ok = np.isfinite(c)
    groups = [ok & (c <= 0), ok & (c > 0) & (c < 0.01), ok & (c >= 0.01)]
    pick = np.concatenate([np.flatnonzero(g)[:24] for g in groups])
    assert all(g.sum() >= 24 for g in groups)
    return ob, p, c, pick


def test_clearance_to_a_10000_point_outline_equals_the_brute_force(sample_poses):
    ob, p, c, pick = sample_poses
    ring = outline()
    got = clearance(M, p[pick], ob, R).value
    want = np.array([brute_clearance(q, ring) for q in p[pick]])
    assert np.abs(got - want).max() < 1e-9, np.abs(got - want).max()
    assert np.array_equal(got, c[pick])


def test_nested_bodies_and_polygons_equal_the_brute_force():
    """A platform around a small outline, and links wholly inside a large one: the corners decide (no edge meets)."""
    pose = np.array([0.02, 0.01, 0.3])
    segs, plat = bodies(M, pose[None])
    small = outline(MAX_POINTS, center=plat[0].mean(axis=0), half=(0.002, 0.0015), jag=0.0001)
    big = outline(MAX_POINTS, center=segs[0, 3].mean(axis=0), half=(0.2, 0.2), jag=0.0002, seed=3)
    for ring in (small, big):
        got = clearance(M, pose[None], _obstacles(ring), R).value[0]
        assert got < 0
        assert abs(got - brute_clearance(pose, ring)) < 1e-9


def test_the_yes_no_test_and_the_segment_check_agree_with_the_clearance(sample_poses):
    ob, p, c, _ = sample_poses
    ok = np.isfinite(c)
    assert np.array_equal(is_clear(M, p[ok], ob, R), c[ok] > 0)
    kin, md, o = kernel_constants(M), np.asarray(M_DIAG, float), packed(ob, R)
    a, b = np.array([-0.045, 0.215, math.pi / 6]), np.array([-0.2, -0.05, math.pi / 6])  # across the outline
    t = segment_collision(a, b, 0.0005, md, kin, o)
    assert 0 < t < 1 and clearance(M, (a + t * (b - a))[None], ob, R).value[0] <= 0


def test_the_edge_tree_covers_every_edge_once_in_boxes_that_hold_them():
    p = outline(1000)
    off = np.array([0, 4, 1004])
    pts = np.vstack([[[0, 0], [1, 0], [1, 1], [0, 1]], p])
    boxes, nodes, roots = edge_tree(pts, off)
    for q in range(2):
        i0, i1 = off[q], off[q + 1]
        leaves = [k for k in range(len(nodes)) if nodes[k, 2] < 0 and i0 <= nodes[k, 0] < i1]
        covered = sorted(i for k in leaves for i in range(nodes[k, 0], nodes[k, 1]))
        assert covered == list(range(i0, i1))
        for k in leaves:
            j = nodes[k, 4]
            for i in range(nodes[k, 0], nodes[k, 1]):
                for v in (pts[j], pts[i]):
                    assert (boxes[k, :2] <= v).all() and (v <= boxes[k, 2:]).all()
                j = i
        assert nodes[roots[q], 0] == i0 and nodes[roots[q], 1] == i1
