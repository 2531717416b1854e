"""The spatial clearance's distances (rmp.collision.spatial) against brute force: dense points on the segment or the
disk, each measured to the box exactly by clamping; the compiled kernel against its numpy reference."""

import math

import numpy as np
import pytest

from rmp.collision.solids import Box, Sphere, solids_packed
from rmp.collision.spatial import body_clearance_np, disk_box, seg_box, seg_box_signed, spatial_clearance

RNG = np.random.default_rng(7)


def _boxes(k):
    out = []
    for _ in range(k):
        c = RNG.uniform(-0.3, 0.3, 3)
        out.append(Box(tuple(c), tuple(RNG.uniform(0.02, 0.4, 3)), float(RNG.uniform(-180, 180))))
    return out


def _point_box(p, b: Box):
    """Exact distance of points (N, 3) to a box: each point in the box's frame, clamped."""
    t = math.radians(b.rotation_deg)
    d = p - np.array(b.center)
    u = np.stack(
        [math.cos(t) * d[:, 0] + math.sin(t) * d[:, 1], -math.sin(t) * d[:, 0] + math.cos(t) * d[:, 1], d[:, 2]]
    )
    e = np.maximum(np.abs(u) - np.array(b.size)[:, None] / 2, 0.0)
    return np.sqrt((e**2).sum(axis=0))


def test_segment_box_distance_is_the_brute_force_minimum():
    n_sep = 0
    for b in _boxes(60):
        row = solids_packed((), (b,))[1][0]
        for _ in range(5):
            a, e = RNG.uniform(-0.6, 0.6, 3), RNG.uniform(-0.6, 0.6, 3)
            t = np.linspace(0, 1, 20001)
            pts = (a[:, None] + t * (e - a)[:, None]).T
            brute = float(_point_box(pts, b).min())
            d, _ = seg_box(*a, *e, row)
            step = np.linalg.norm(e - a) / 20000
            assert brute - step <= d <= brute + 1e-12  # never above what the samples see, within a sample step
            if brute > 0:
                n_sep += 1
            else:
                assert d == 0.0 and seg_box_signed(*a, *e, row) <= 0.0
    assert n_sep > 100


def test_disk_box_distance_is_the_brute_force_minimum_and_overlap_is_negative():
    rr, th = np.meshgrid(np.linspace(0, 1, 201), np.linspace(0, 2 * math.pi, 721))
    for b in _boxes(80):
        row = solids_packed((), (b,))[1][0]
        c, a = RNG.uniform(-0.5, 0.5, 3), float(RNG.uniform(0.01, 0.2))
        pts = np.stack([c[0] + a * rr * np.cos(th), c[1] + a * rr * np.sin(th), np.full_like(rr, c[2])]).reshape(3, -1)
        brute = float(_point_box(pts.T, b).min())
        d = disk_box(*c, a, row)
        if brute > 0:
            assert brute - 2 * a * math.pi / 720 <= d <= brute + 1e-12
        else:
            assert d <= 0.0


def test_the_kernel_matches_its_numpy_reference_and_spheres_are_exact():
    spheres = tuple(Sphere(tuple(RNG.uniform(-0.4, 0.4, 3)), float(RNG.uniform(0.01, 0.1))) for _ in range(4))
    sp, bx = solids_packed(spheres, tuple(_boxes(4)))
    r = 0.01
    for _ in range(200):
        segs = RNG.uniform(-0.5, 0.5, (6, 2, 3))
        x, y, z = RNG.uniform(-0.3, 0.3, 3)
        plat = np.array([[x + 0.05 * math.cos(p), y + 0.05 * math.sin(p), z] for p in (0, 2.1, 4.2)])
        v, ob, body = spatial_clearance(x, y, z, segs, plat, sp, bx, r, np.inf, False)
        ref = body_clearance_np(segs[None], np.array([[x, y, z]]), 0.05, sp, bx, r)[0]
        assert v == pytest.approx(ref.min(), abs=1e-9)
        assert ref[body, ob] == pytest.approx(v, abs=1e-9)
        c0, R0 = sp[0, :3], sp[0, 3]  # a sphere to a link: the closed form against dense samples
        t = np.linspace(0, 1, 100001)[:, None]
        brute = np.linalg.norm(segs[0, 0] + t * (segs[0, 1] - segs[0, 0]) - c0, axis=1).min() - R0 - r
        assert ref[0, 0] == pytest.approx(brute, abs=1e-5)
        v2, _, _ = spatial_clearance(x, y, z, segs, plat, sp, bx, r, 1e-3, True)  # the planners' yes/no test
        assert (v2 > 0) == (v > 0)
