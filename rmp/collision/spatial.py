"""Clearance in space: a spatial robot's link capsules and platform disk against spheres and boxes [m].

Bodies: every link is a capsule, its axis segment (from `rmp.arch.compiled.bodies`, 3-D) inflated by the link
radius r; the platform is the horizontal disk centred at the pose (x, y, z) through the platform joints (their
largest horizontal distance from the centre), inflated by r. Obstacles (`rmp.collision.solids`): spheres and boxes
turned about z. The clearance is the smallest signed distance between a body and an obstacle [m]:

- sphere: exact, separated or not (distance of the centre to the body's core, minus R + r; closed form for the
  segment and for the disk);
- box, separated: exact to rounding. Segment: in the box's frame the squared distance
  f(t) = sum_k max(0, |p_k(t)| - h_k)^2 is convex, C^1 and piecewise quadratic in t with at most 6 breakpoints
  (where p_k(t) = +-h_k), so its derivative is monotone and piecewise linear: the minimiser is the root of the linear
  piece between the last breakpoint where it is <= 0 and the first where it is > 0, and the distance is measured
  there (no iteration). Disk: the box's z extent and the disk's plane separate, so the distance is
  sqrt(dz^2 + max(0, d_xy - a)^2) with d_xy the planar distance of the centre to the box's rectangle;
- box, overlapping: negative exactly when they overlap, and never optimistic about that. A segment gives -r plus
  the smallest signed distance of its points to the box (golden section of that convex function): 0 when it only
  touches, minus the deepest point's depth inside. A disk gives -r minus the smaller of its vertical and horizontal
  push-out depths (a translation along z or in the plane that separates them, so at least the true depth:
  conservative).

A box whose centre is farther from a body's core than its half diagonal plus what could beat the best so far is not
measured (a lower bound of its distance; the same answers). `body_clearance_np` is the numpy reference (the same
formulas, vectorised, with the segment-box distance found by golden section of the convex distance instead).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

_GOLD = 0.6180339887498949


class SpatialPack(NamedTuple):
    """The compiled clearance's obstacles for a spatial robot: spheres (S, 4), boxes (B, 9) as
    `rmp.collision.solids.solids_packed`, and the link radius r [m]."""

    spheres: np.ndarray
    boxes: np.ndarray
    r: float


@nb.njit(cache=True, inline="always")
def _pt_seg(px, py, pz, ax, ay, az, bx, by, bz):  # pragma: no cover - compiled
    """Distance [m] of the point p to the segment ab, 3-D."""
    dx, dy, dz = bx - ax, by - ay, bz - az
    qx, qy, qz = px - ax, py - ay, pz - az
    dd = dx * dx + dy * dy + dz * dz
    t = 0.0
    if dd > 0.0:
        t = min(1.0, max(0.0, (qx * dx + qy * dy + qz * dz) / dd))
    ex, ey, ez = qx - t * dx, qy - t * dy, qz - t * dz
    return math.sqrt(ex * ex + ey * ey + ez * ez)


@nb.njit(cache=True, inline="always")
def _pt_disk(px, py, pz, cx, cy, cz, a):  # pragma: no cover - compiled
    """Distance [m] of the point p to the horizontal disk of centre c and radius a."""
    e = max(0.0, math.hypot(px - cx, py - cy) - a)
    return math.hypot(pz - cz, e)


@nb.njit(cache=True, inline="always")
def _local(px, py, pz, bx):  # pragma: no cover - compiled
    """The point p in the frame of the box row bx (centre, half sizes, cos, sin, half diagonal)."""
    dx, dy = px - bx[0], py - bx[1]
    return bx[6] * dx + bx[7] * dy, -bx[7] * dx + bx[6] * dy, pz - bx[2]


@nb.njit(cache=True, inline="always")
def _excess(u, h):  # pragma: no cover - compiled
    return max(0.0, abs(u) - h)


@nb.njit(cache=True)
def _box_sd(u, v, w, hx, hy, hz):  # pragma: no cover - compiled
    """Signed distance [m] of a local point to the box [-h, h]^3: exact outside, minus the depth inside."""
    ex, ey, ez = abs(u) - hx, abs(v) - hy, abs(w) - hz
    out = math.sqrt(max(ex, 0.0) ** 2 + max(ey, 0.0) ** 2 + max(ez, 0.0) ** 2)
    return out + min(max(ex, max(ey, ez)), 0.0)


@nb.njit(cache=True)
def _slope(t, u0, v0, w0, du, dv, dw, hx, hy, hz):  # pragma: no cover - compiled
    """d f / d t / 2 of the squared distance f(t) of the local point p0 + t d to the box."""
    g = 0.0
    for p, d, h in ((u0 + t * du, du, hx), (v0 + t * dv, dv, hy), (w0 + t * dw, dw, hz)):
        e = abs(p) - h
        if e > 0.0:
            g += e * d if p > 0.0 else -e * d
    return g


@nb.njit(cache=True)
def seg_box(ax, ay, az, bx_, by_, bz_, bx):  # pragma: no cover - compiled
    """(distance [m], t of the nearest point) of the segment a -> b to the box row bx; 0 when they meet."""
    u0, v0, w0 = _local(ax, ay, az, bx)
    u1, v1, w1 = _local(bx_, by_, bz_, bx)
    du, dv, dw = u1 - u0, v1 - v0, w1 - w0
    hx, hy, hz = bx[3], bx[4], bx[5]
    lo, hi = 0.0, 1.0  # the last breakpoint with slope <= 0, the first with slope > 0 (0 and 1 among them)
    g_lo = _slope(0.0, u0, v0, w0, du, dv, dw, hx, hy, hz)
    g_hi = _slope(1.0, u0, v0, w0, du, dv, dw, hx, hy, hz)
    if g_lo >= 0.0:
        t = 0.0
    elif g_hi <= 0.0:
        t = 1.0
    else:
        for p0, d, h in ((u0, du, hx), (v0, dv, hy), (w0, dw, hz)):
            if d == 0.0:
                continue
            for side in (-h, h):
                tb = (side - p0) / d
                if lo < tb < hi:
                    g = _slope(tb, u0, v0, w0, du, dv, dw, hx, hy, hz)
                    if g <= 0.0:
                        lo, g_lo = tb, g
                    else:
                        hi, g_hi = tb, g
        t = lo - g_lo * (hi - lo) / (g_hi - g_lo)  # the slope is linear on [lo, hi]
        t = min(hi, max(lo, t))
    ex = _excess(u0 + t * du, hx)
    ey = _excess(v0 + t * dv, hy)
    ez = _excess(w0 + t * dw, hz)
    return math.sqrt(ex * ex + ey * ey + ez * ez), t


@nb.njit(cache=True)
def seg_box_signed(ax, ay, az, bx_, by_, bz_, bx):  # pragma: no cover - compiled
    """The smallest signed distance [m] of the points of a -> b to the box (golden section: it is convex in t)."""
    u0, v0, w0 = _local(ax, ay, az, bx)
    u1, v1, w1 = _local(bx_, by_, bz_, bx)
    du, dv, dw = u1 - u0, v1 - v0, w1 - w0
    hx, hy, hz = bx[3], bx[4], bx[5]
    lo, hi = 0.0, 1.0
    c, d = hi - _GOLD, _GOLD
    fc = _box_sd(u0 + c * du, v0 + c * dv, w0 + c * dw, hx, hy, hz)
    fd = _box_sd(u0 + d * du, v0 + d * dv, w0 + d * dw, hx, hy, hz)
    for _ in range(60):
        if fc <= fd:
            hi, d, fd = d, c, fc
            c = hi - _GOLD * (hi - lo)
            fc = _box_sd(u0 + c * du, v0 + c * dv, w0 + c * dw, hx, hy, hz)
        else:
            lo, c, fc = c, d, fd
            d = lo + _GOLD * (hi - lo)
            fd = _box_sd(u0 + d * du, v0 + d * dv, w0 + d * dw, hx, hy, hz)
    f0 = _box_sd(u0, v0, w0, hx, hy, hz)
    f1 = _box_sd(u1, v1, w1, hx, hy, hz)
    return min(min(fc, fd), min(f0, f1))


@nb.njit(cache=True)
def disk_box(cx, cy, cz, a, bx):  # pragma: no cover - compiled
    """Signed distance [m] of the horizontal disk (centre c, radius a) to the box row bx: exact when separated;
    overlapping, minus the smaller push-out depth (vertical, horizontal), at least the true depth."""
    u, v, w = _local(cx, cy, cz, bx)
    hx, hy, hz = bx[3], bx[4], bx[5]
    ex, ey = abs(u) - hx, abs(v) - hy
    sd_xy = math.hypot(max(ex, 0.0), max(ey, 0.0)) + min(max(ex, ey), 0.0)  # centre to the rectangle, signed
    dz = abs(w) - hz
    if dz > 0.0 or sd_xy > a:
        return math.hypot(max(dz, 0.0), max(sd_xy - a, 0.0))
    return -min(-dz, a - sd_xy)


@nb.njit(cache=True)
def spatial_clearance(x, y, z, segs, plat, spheres, boxes, r, cap, sign):  # pragma: no cover - compiled
    """(clearance [m], obstacle index (spheres first), body index (links, then L for the platform)) of the bodies
    segs (L, 2, 3) and the platform disk at (x, y, z) through plat (k, 3), inflated by r, against spheres (S, 4) and
    boxes (B, 9); cap and sign as `rmp.collision.clearance.bodies_clearance`."""
    best, ob, body = cap, -1, -1
    L = segs.shape[0]
    a = 0.0
    for i in range(plat.shape[0]):
        a = max(a, math.hypot(plat[i, 0] - x, plat[i, 1] - y))
    ns = spheres.shape[0]
    for c in range(ns):
        ox, oy, oz, R = spheres[c, 0], spheres[c, 1], spheres[c, 2], spheres[c, 3]
        for s in range(L):
            v = _pt_seg(
                ox, oy, oz, segs[s, 0, 0], segs[s, 0, 1], segs[s, 0, 2], segs[s, 1, 0], segs[s, 1, 1], segs[s, 1, 2]
            )
            if v - R - r < best:
                best, ob, body = v - R - r, c, s
        v = _pt_disk(ox, oy, oz, x, y, z, a) - R - r
        if v < best:
            best, ob, body = v, c, L
        if sign and best <= 0.0:
            return best, ob, body
    for q in range(boxes.shape[0]):
        bx = boxes[q]
        for s in range(L):
            ax, ay, az = segs[s, 0, 0], segs[s, 0, 1], segs[s, 0, 2]
            ex, ey, ez = segs[s, 1, 0], segs[s, 1, 1], segs[s, 1, 2]
            if _pt_seg(bx[0], bx[1], bx[2], ax, ay, az, ex, ey, ez) - bx[8] - r >= best:
                continue  # a lower bound of its clearance: it cannot beat best
            d = seg_box(ax, ay, az, ex, ey, ez, bx)[0]
            if d <= 0.0 and not sign:
                d = seg_box_signed(ax, ay, az, ex, ey, ez, bx)
            if d - r < best:
                best, ob, body = d - r, ns + q, s
                if sign and best <= 0.0:
                    return best, ob, body
        if _pt_disk(bx[0], bx[1], bx[2], x, y, z, a) - bx[8] - r < best:
            v = disk_box(x, y, z, a, bx) - r
            if v < best:
                best, ob, body = v, ns + q, L
                if sign and best <= 0.0:
                    return best, ob, body
    return best, ob, body


def _pt_seg_np(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d, q = b - a, p - a
    dd = np.einsum("...k,...k", d, d)
    t = np.clip(np.einsum("...k,...k", q, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    return np.linalg.norm(q - t[..., None] * d, axis=-1)


def _local_np(p: np.ndarray, box: np.ndarray) -> np.ndarray:
    d = p - box[:3]
    c, s = box[6], box[7]
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1], d[..., 2]], axis=-1)


def _box_sd_np(u: np.ndarray, h: np.ndarray) -> np.ndarray:
    e = np.abs(u) - h
    return np.linalg.norm(np.maximum(e, 0.0), axis=-1) + np.minimum(e.max(axis=-1), 0.0)


def body_clearance_np(
    segs: np.ndarray, centre: np.ndarray, a: float, spheres: np.ndarray, boxes: np.ndarray, r: float
) -> np.ndarray:
    """The numpy reference: (N, L + 1, S + B) signed clearances [m] of the links segs (N, L, 2, 3) and the platform
    disk (centres (N, 3), radius a [m]) against spheres (S, 4) and boxes (B, 9), all inflated by r (as
    `spatial_clearance`, whose minimum it gives)."""
    n, L = segs.shape[:2]
    out = np.empty((n, L + 1, len(spheres) + len(boxes)))
    A, B = segs[:, :, None, 0], segs[:, :, None, 1]  # (N, L, 1, 3)
    for j, sp in enumerate(spheres):
        out[:, :L, j] = _pt_seg_np(sp[:3], A[:, :, 0], B[:, :, 0]) - sp[3] - r
        e = np.maximum(np.hypot(*(sp[:2] - centre[:, :2]).T) - a, 0.0)
        out[:, L, j] = np.hypot(sp[2] - centre[:, 2], e) - sp[3] - r
    lo0, hi0 = np.zeros((n, L)), np.ones((n, L))
    for j, bx in enumerate(boxes, start=len(spheres)):
        u0, u1, h = _local_np(A[:, :, 0], bx), _local_np(B[:, :, 0], bx), bx[3:6]

        def f(t: np.ndarray, u0=u0, u1=u1, h=h) -> np.ndarray:
            return _box_sd_np(u0 + t[..., None] * (u1 - u0), h)

        lo, hi = lo0.copy(), hi0.copy()
        for _ in range(80):  # the signed distance is convex along the segment
            c, d = hi - _GOLD * (hi - lo), lo + _GOLD * (hi - lo)
            left = f(c) <= f(d)
            hi, lo = np.where(left, d, hi), np.where(left, lo, c)
        best = np.minimum(np.minimum(f(lo), f(hi)), np.minimum(f(lo0), f(hi0)))
        out[:, :L, j] = best - r
        u = _local_np(centre, bx)
        e = np.abs(u[:, :2]) - h[:2]
        sd_xy = np.linalg.norm(np.maximum(e, 0.0), axis=-1) + np.minimum(e.max(axis=-1), 0.0)
        dz = np.abs(u[:, 2]) - h[2]
        apart = (dz > 0) | (sd_xy > a)
        sep = np.hypot(np.maximum(dz, 0.0), np.maximum(sd_xy - a, 0.0))
        out[:, L, j] = np.where(apart, sep, -np.minimum(-dz, a - sd_xy)) - r
    return out
