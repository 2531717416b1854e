"""The 3RRR's overloads of `rmp.arch.compiled` (dispatch on `Kin`, `FirstOrderConstants` and the sample sets
`LinkSamples` and `JointSamples`)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba.extending import overload

from rmp.arch import compiled
from rmp.arch.hit_or_miss import segment_ok
from rmp.arch.rrr3.collision import N_LINKS, bodies_one
from rmp.arch.rrr3.first_order import FirstOrderConstants, p_f_one
from rmp.arch.rrr3.hit_or_miss import reach
from rmp.arch.rrr3.kernels import JointSamples, LinkSamples, icn_one, icn_one_joints, sample_terms, terms_one
from rmp.arch.rrr3.model import Manipulator


class Kin(NamedTuple):
    """Nominal constants of one 3RRR for the compiled loops."""

    base: np.ndarray  # (3, 2) base joints A_i [m]
    gamma: np.ndarray  # (3,) [rad]
    h: float  # platform radius [m]
    k: np.ndarray  # (3, 1) L1^2 - L2^2 (one "sample": the nominal links)
    inv2l1: np.ndarray  # (3, 1) 1 / (2 L1)
    l1: np.ndarray  # (3, 1) L1
    modes: np.ndarray  # (3,) working modes as floats
    h_lc: float  # h / L_c
    # the chains' annuli |l1 - l2| <= |C_i - A_i| <= l1 + l2 for hit-or-miss (`rmp.arch.hit_or_miss.Reach`'s fields:
    # a nested NamedTuple would not pass into numba's parallel loops)
    r_h: np.ndarray  # (3,) h per chain [m]
    r_lo: np.ndarray  # (3,) |l1 - l2| [m]
    r_hi: np.ndarray  # (3,) l1 + l2 [m]
    r_lo2: np.ndarray  # (3,) (l1 - l2)^2 [m^2]
    r_hi2: np.ndarray  # (3,) (l1 + l2)^2 [m^2]


_KIN: dict[Manipulator, Kin] = {}


def kernel_constants(m: Manipulator) -> Kin:
    """The `Kin` of a geometry (cached per geometry)."""
    c = _KIN.get(m)
    if c is None:
        r = reach(m)
        c = _KIN[m] = Kin(
            r.base,
            np.asarray(m.gamma, float),
            float(m.h),
            *sample_terms(np.asarray(m.l1)[None], np.asarray(m.l2)[None]),
            np.asarray(m.modes, float),
            m.h / m.lc,
            r.h,
            r.lo,
            r.hi,
            r.lo2,
            r.hi2,
        )
    return c


@overload(compiled.new_scratch, inline="always")
def _new_scratch(kin):
    if compiled.is_kind(kin, Kin):
        return lambda kin: np.empty((3, 6))


@overload(compiled.pose_terms, inline="always")
def _pose_terms(kin, x, y, al, t):
    if compiled.is_kind(kin, Kin):
        return lambda kin, x, y, al, t: terms_one(x, y, al, kin.base, kin.gamma, kin.h, t)


@overload(compiled.nominal_icn, inline="always")
def _nominal_icn(kin, t):
    if compiled.is_kind(kin, Kin):
        return lambda kin, t: icn_one(t, kin.k, kin.inv2l1, kin.l1, 0, kin.modes, kin.h_lc)


@overload(compiled.first_order_p_f, inline="always")
def _first_order_p_f(fo, t):
    if compiled.is_kind(fo, FirstOrderConstants):
        return lambda fo, t: p_f_one(t, fo)


@overload(compiled.segment_inside)  # not inlined: inlining its body set off numba's IR-assumption warnings
def _segment_inside(kin, a, b):
    if compiled.is_kind(kin, Kin):
        return lambda kin, a, b: segment_ok(
            a[0], a[1], a[2], b[0], b[1], b[2], kin.base, kin.r_h, kin.gamma, kin.r_lo, kin.r_hi, kin.r_lo2, kin.r_hi2
        )


@overload(compiled.n_samples, inline="always")
def _n_samples(sc):
    if compiled.is_kind(sc, LinkSamples) or compiled.is_kind(sc, JointSamples):
        return lambda sc: sc.l1.shape[1]


@overload(compiled.sample_icn, inline="always")
def _sample_icn(sc, t, j):
    if compiled.is_kind(sc, LinkSamples):
        return lambda sc, t, j: icn_one(t, sc.k, sc.inv2l1, sc.l1, j, sc.modes, sc.h_lc)
    if compiled.is_kind(sc, JointSamples):
        return lambda sc, t, j: icn_one_joints(t, sc.k, sc.inv2l1, sc.l1, sc.da, sc.dc, j, sc.modes, sc.h, sc.inv_lc)


@overload(compiled.new_bodies, inline="always")
def _new_bodies(kin):
    if compiled.is_kind(kin, Kin):
        return lambda kin: (np.empty((N_LINKS, 2, 2)), np.empty((3, 2)))


@overload(compiled.bodies, inline="always")
def _bodies(kin, x, y, al, segs, plat):
    if compiled.is_kind(kin, Kin):
        return lambda kin, x, y, al, segs, plat: bodies_one(
            x, y, al, kin.base, kin.gamma, kin.h, kin.k, kin.inv2l1, kin.l1, kin.modes, segs, plat
        )
