"""The collision model (rmp.collision.clearance) against capsule distances computed by hand, for both architectures."""

import math

import numpy as np
import pytest

from rmp.arch import arch_of, architecture, kernel_constants
from rmp.arch.poses import M_DIAG
from rmp.collision.clearance import clearance, packed, path_clearance, segment_collision
from rmp.collision.obstacles import Circle, Obstacles, Polygon


def _pt_seg(p, a, b):
    """Distance of the points p (K, 2) to the segment ab, by projection (written here, not imported)."""
    d = b - a
    t = np.clip(((p - a) @ d) / max(d @ d, 1e-300), 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * d - p, axis=1)


def _in_triangle(p, tri):
    s = [
        (tri[(i + 1) % 3, 0] - tri[i, 0]) * (p[1] - tri[i, 1]) - (tri[(i + 1) % 3, 1] - tri[i, 1]) * (p[0] - tri[i, 0])
        for i in range(3)
    ]
    return all(v >= 0 for v in s) or all(v <= 0 for v in s)


def hand_clearance(m, pose, circles, r):
    """Smallest signed distance of the drawn mechanism (`Architecture.mechanism`: links as capsules of radius r, the
    platform a triangle inflated by r) to discs (center, R)."""
    mech = arch_of(m).mechanism(m, pose)
    segs = mech.link_segments()  # links and the platform's edges
    plat = mech.joints()[-3:]
    best = math.inf
    for c, R in circles:
        c = np.asarray(c, float)
        d = min(_pt_seg(c[None], a, b)[0] for a, b in segs)
        if _in_triangle(c, plat):
            d = -d
        best = min(best, d - R - r)
    return best


def _poses(m, n, seed):
    rng = np.random.default_rng(seed)
    p = np.column_stack(
        [rng.uniform(-0.2, 0.2, 20 * n), rng.uniform(-0.2, 0.2, 20 * n), rng.uniform(-0.5, 0.5, 20 * n)]
    )
    return p[arch_of(m).in_workspace(m, p)][:n]


@pytest.mark.parametrize("arch", ["3RRR", "3RPR"])
@pytest.mark.slow
def test_clearance_to_discs_equals_capsule_distances_by_hand(arch):
    m = architecture(arch).default
    rng = np.random.default_rng(1)
    circles = [
        ((float(x), float(y)), float(R))
        for x, y, R in zip(rng.uniform(-0.2, 0.2, 5), rng.uniform(-0.2, 0.2, 5), rng.uniform(0.005, 0.03, 5))
    ]
    ob = Obstacles(tuple(Circle(c, R) for c, R in circles))
    poses = _poses(m, 200, 2)
    got = clearance(m, poses, ob, 0.006).value
    want = np.array([hand_clearance(m, p, circles, 0.006) for p in poses])
    assert (want < 0).any() and (want > 0).any()  # both cases are exercised
    np.testing.assert_allclose(got, want, atol=1e-12)


@pytest.mark.parametrize("arch", ["3RRR", "3RPR"])
def test_compiled_bodies_equal_the_numpy_reference(arch):
    """The clearance of one point obstacle at each joint is -r: the compiled bodies pass through the numpy ones."""
    m = architecture(arch).default
    poses = _poses(m, 50, 3)
    links, plat = arch_of(m).bodies(m, poses)
    for k in (0, 7):
        ends = links[k].reshape(-1, 2)
        for e in ends:
            c = clearance(m, poses[k : k + 1], Obstacles((Circle(tuple(e), 1e-9),)), 0.004).value[0]
            assert c == pytest.approx(-0.004, abs=1e-8)
    assert plat.shape == (50, 3, 2) and links.shape[2:] == (2, 2)


def test_polygon_clearance_matches_dense_sampling_and_overlap_is_negative():
    m = architecture("3RRR").default
    sq = Polygon(((0.05, 0.05), (0.09, 0.05), (0.09, 0.08), (0.05, 0.08)))
    ob = Obstacles((), (sq,))
    poses = _poses(m, 80, 4)
    got = clearance(m, poses, ob, 0.005).value
    ring = np.array(sq.points + (sq.points[0],))
    edge_pts = np.concatenate([a + np.linspace(0, 1, 400)[:, None] * (b - a) for a, b in zip(ring[:-1], ring[1:])])
    for p, g in zip(poses, got):
        mech = arch_of(m).mechanism(m, p)
        segs = mech.link_segments()
        pts = np.concatenate([a + np.linspace(0, 1, 400)[:, None] * (b - a) for a, b in segs])
        inside = ((pts[:, 0] > 0.05) & (pts[:, 0] < 0.09) & (pts[:, 1] > 0.05) & (pts[:, 1] < 0.08)).any()
        corner_in = any(_in_triangle(np.array(c), mech.joints()[-3:]) for c in sq.points)
        if inside or corner_in:
            assert g < 0
        else:
            d = min(min(_pt_seg(edge_pts, a, b).min() for a, b in segs), 1e9)
            assert g == pytest.approx(d - 0.005, abs=2e-4)  # the sampling's resolution


@pytest.mark.slow
def test_segment_collision_finds_a_contact_between_samples():
    """Discs that the mechanism touches only between two 5 mm samples are found by the golden-section refinement."""
    m = architecture("3RRR").default
    a, b = np.array([-0.02, 0.0, 0.0]), np.array([0.02, 0.0, 0.0])
    kin, md = kernel_constants(m), np.asarray(M_DIAG, float)
    coarse = a + np.linspace(0, 1, 9)[:, None] * (b - a)  # the check's samples (5 mm)
    fine = a + np.linspace(0, 1, 8001)[:, None] * (b - a)
    found = 0
    for x in np.linspace(-0.02, 0.02, 41):
        for y in np.linspace(0.0597 + 0.0005, 0.0597 + 0.0025, 9):  # above the top corner C_1's track
            ob = Obstacles((Circle((float(x), float(y)), 0.0001),))
            if clearance(m, coarse, ob, 0.0).value.min() > 0 > clearance(m, fine, ob, 0.0).value.min():
                found += 1
                assert segment_collision(a, b, 0.005, md, kin, packed(ob, 0.0)) > 0
    assert found >= 5
    assert segment_collision(a, b, 0.005, md, kin, packed(Obstacles((Circle((0.0, 0.2), 0.001),)), 0.0)) < 0


def test_path_clearance_refines_the_minimum_between_samples():
    m = architecture("3RRR").default
    wp = np.array([[-0.02, 0.0, 0.0], [0.02, 0.0, 0.0]])
    t = np.linspace(0, 1, 9)  # 5 mm samples
    fine = wp[0] + np.linspace(0, 1, 8001)[:, None] * (wp[1] - wp[0])
    for x in (-0.0125, 0.0025, 0.0175):  # between samples
        ob = Obstacles((Circle((x, 0.0597 + 0.0012), 0.001),))
        pc = path_clearance(m, wp, np.zeros(9, np.int64), t, 0.04 * t, ob, 0.0)
        coarse = clearance(m, wp[0] + t[:, None] * (wp[1] - wp[0]), ob, 0.0).value
        best = clearance(m, fine, ob, 0.0).value.min()
        assert best - 5e-6 <= pc.min <= best + 1e-12  # as low as 8001 samples find, or lower
        assert pc.min < coarse.min() - 1e-5  # below every sample
        assert np.abs(pc.poses[pc.index][0] - (-0.02 + 0.005 * np.arange(9))).min() > 1e-5  # between samples
