"""The 3RPR's overloads of `rmp.arch.compiled` (dispatch on `Kin`, `FirstOrderConstants` and the sample set
`JointSamples`)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba.extending import overload

from rmp.arch import compiled
from rmp.arch.hit_or_miss import segment_ok
from rmp.arch.rpr3.collision import N_LINKS, bodies_one
from rmp.arch.rpr3.first_order import FirstOrderConstants, p_f_one
from rmp.arch.rpr3.hit_or_miss import reach
from rmp.arch.rpr3.kernels import JointSamples, icn_one, limits, terms_one
from rmp.arch.rpr3.model import Planar3RPR


class Kin(NamedTuple):
    """Nominal constants of one 3RPR for the compiled loops."""

    base: np.ndarray  # (3, 2) A_i [m]
    plat: np.ndarray  # (3, 2) c_i [m], platform frame
    lo2: float  # stroke^2 [m^2]
    hi2: float
    inv_lc: float
    zero: np.ndarray  # (3, 2, 1) no joint error: the nominal "sample"
    # the legs' strokes for hit-or-miss (`rmp.arch.hit_or_miss.Reach`'s fields, each (3,))
    r_h: np.ndarray  # |c_i| [m]
    r_g: np.ndarray  # polar angle of c_i [rad]
    r_lo: np.ndarray  # stroke_min [m]
    r_hi: np.ndarray  # stroke_max [m]
    r_lo2: np.ndarray
    r_hi2: np.ndarray


_KIN: dict[Planar3RPR, Kin] = {}


def kernel_constants(m: Planar3RPR) -> Kin:
    """The `Kin` of a geometry (cached per geometry)."""
    c = _KIN.get(m)
    if c is None:
        lo2, hi2, inv_lc = limits(m)
        c = _KIN[m] = Kin(
            np.ascontiguousarray(m.base, float),
            np.ascontiguousarray(m.platform, float),
            lo2,
            hi2,
            inv_lc,
            np.zeros((3, 2, 1)),
            *reach(m)[1:],
        )
    return c


@overload(compiled.new_scratch, inline="always")
def _new_scratch(kin):
    if compiled.is_kind(kin, Kin):
        return lambda kin: np.empty((3, 6))


@overload(compiled.pose_terms, inline="always")
def _pose_terms(kin, x, y, al, t):
    if compiled.is_kind(kin, Kin):
        return lambda kin, x, y, al, t: terms_one(x, y, al, kin.base, kin.plat, t)


@overload(compiled.nominal_icn, inline="always")
def _nominal_icn(kin, t):
    if compiled.is_kind(kin, Kin):
        return lambda kin, t: icn_one(t, kin.zero, kin.zero, 0, kin.lo2, kin.hi2, kin.inv_lc)


@overload(compiled.first_order_p_f, inline="always")
def _first_order_p_f(fo, t):
    if compiled.is_kind(fo, FirstOrderConstants):
        return lambda fo, t: p_f_one(t, fo)


@overload(compiled.segment_inside)  # not inlined (numba IR-assumption warnings)
def _segment_inside(kin, a, b):
    if compiled.is_kind(kin, Kin):
        return lambda kin, a, b: segment_ok(
            a[0], a[1], a[2], b[0], b[1], b[2], kin.base, kin.r_h, kin.r_g, kin.r_lo, kin.r_hi, kin.r_lo2, kin.r_hi2
        )


@overload(compiled.n_samples, inline="always")
def _n_samples(sc):
    if compiled.is_kind(sc, JointSamples):
        return lambda sc: sc.da.shape[2]


@overload(compiled.sample_icn, inline="always")
def _sample_icn(sc, t, j):
    if compiled.is_kind(sc, JointSamples):
        return lambda sc, t, j: icn_one(t, sc.da, sc.dc, j, sc.lo2, sc.hi2, sc.inv_lc)


@overload(compiled.new_bodies, inline="always")
def _new_bodies(kin):
    if compiled.is_kind(kin, Kin):
        return lambda kin: (np.empty((N_LINKS, 2, 2)), np.empty((3, 2)))


@overload(compiled.bodies, inline="always")
def _bodies(kin, x, y, al, segs, plat):
    if compiled.is_kind(kin, Kin):
        return lambda kin, x, y, al, segs, plat: bodies_one(x, y, al, kin.base, kin.plat, segs, plat)
