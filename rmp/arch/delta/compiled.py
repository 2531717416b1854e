"""The Delta's overloads of `rmp.arch.compiled` (dispatch on `Kin`, `FirstOrderConstants` and the sample sets
`LinkSamples` and `JointSamples`). The pose arguments (x, y, alpha) of the generic interface are (x, y, z) [m] here;
``new_bodies`` gives 3-D arrays ((6, 2, 3), (3, 3))."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba.extending import overload

from rmp.arch import compiled
from rmp.arch.delta.collision import N_LINKS, bodies_one
from rmp.arch.delta.first_order import FirstOrderConstants, p_f_one
from rmp.arch.delta.hit_or_miss import segment_ok
from rmp.arch.delta.kernels import (
    JointSamples,
    LinkSamples,
    arm_terms,
    frame_constants,
    icn_one,
    icn_one_joints,
    terms_one,
)
from rmp.arch.delta.model import Delta


class Kin(NamedTuple):
    """Nominal constants of one Delta for the compiled loops."""

    cphi: np.ndarray  # (3,) cos phi_i
    sphi: np.ndarray  # (3,) sin phi_i
    dr: float  # r - R [m]
    rb: float  # R [m]
    rp: float  # r [m]
    k: np.ndarray  # (3, 1) L_A^2 - L_B^2 (one "sample": the nominal arms)
    inv2la: np.ndarray  # (3, 1) 1 / (2 L_A)
    la: np.ndarray  # (3, 1) L_A
    k_flat: np.ndarray  # (3,) the same for hit-or-miss
    la_flat: np.ndarray  # (3,)


_KIN: dict[Delta, Kin] = {}


def kernel_constants(m: Delta) -> Kin:
    """The `Kin` of a geometry (cached per geometry)."""
    c = _KIN.get(m)
    if c is None:
        cphi, sphi, dr = frame_constants(m)
        k, inv2la, la = arm_terms(m.la[None], m.lb[None])
        c = _KIN[m] = Kin(
            cphi,
            sphi,
            float(dr),
            float(m.base_radius),
            float(m.platform_radius),
            k,
            inv2la,
            la,
            np.ascontiguousarray(k[:, 0]),
            np.ascontiguousarray(la[:, 0]),
        )
    return c


@overload(compiled.new_scratch, inline="always")
def _new_scratch(kin):
    if compiled.is_kind(kin, Kin):
        return lambda kin: np.empty((3, 6))


@overload(compiled.pose_terms, inline="always")
def _pose_terms(kin, x, y, z, t):
    if compiled.is_kind(kin, Kin):
        return lambda kin, x, y, z, t: terms_one(x, y, z, kin.cphi, kin.sphi, kin.dr, t)


@overload(compiled.nominal_icn, inline="always")
def _nominal_icn(kin, t):
    if compiled.is_kind(kin, Kin):
        return lambda kin, t: icn_one(t, kin.k, kin.inv2la, kin.la, 0)


@overload(compiled.first_order_p_f, inline="always")
def _first_order_p_f(fo, t):
    if compiled.is_kind(fo, FirstOrderConstants):
        return lambda fo, t: p_f_one(t, fo)


@overload(compiled.segment_inside)  # not inlined (numba IR-assumption warnings)
def _segment_inside(kin, a, b):
    if compiled.is_kind(kin, Kin):
        return lambda kin, a, b: segment_ok(
            a[0], a[1], a[2], b[0], b[1], b[2], kin.cphi, kin.sphi, kin.dr, kin.k_flat, kin.la_flat
        )


@overload(compiled.n_samples, inline="always")
def _n_samples(sc):
    if compiled.is_kind(sc, LinkSamples) or compiled.is_kind(sc, JointSamples):
        return lambda sc: sc.la.shape[1]


@overload(compiled.sample_icn, inline="always")
def _sample_icn(sc, t, j):
    if compiled.is_kind(sc, LinkSamples):
        return lambda sc, t, j: icn_one(t, sc.k, sc.inv2la, sc.la, j)
    if compiled.is_kind(sc, JointSamples):
        return lambda sc, t, j: icn_one_joints(t, sc.k, sc.inv2la, sc.la, sc.dq, j)


@overload(compiled.new_bodies, inline="always")
def _new_bodies(kin):
    if compiled.is_kind(kin, Kin):
        return lambda kin: (np.empty((N_LINKS, 2, 3)), np.empty((3, 3)))


@overload(compiled.bodies, inline="always")
def _bodies(kin, x, y, z, segs, plat):
    if compiled.is_kind(kin, Kin):
        return lambda kin, x, y, z, segs, plat: bodies_one(
            x, y, z, kin.cphi, kin.sphi, kin.rb, kin.rp, kin.k, kin.inv2la, kin.la, segs, plat
        )
