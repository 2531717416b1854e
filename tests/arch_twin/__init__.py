"""A second architecture for tests: a 3RRR twin with its own geometry type and compiled constants type.

It is registered the way a new architecture would be (its own record and overloads, one `register` call),
and reuses the 3RRR mathematics, so every result must equal the 3RRR's. If a generic module bypassed the
boundary (imported the 3RRR directly, or dispatched on the 3RRR's types), the twin would fail or differ.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import NamedTuple

import numpy as np
from numba.extending import overload

from rmp.arch import compiled
from rmp.arch.rrr3 import ARCH as RRR3
from rmp.arch.rrr3.compiled import kernel_constants as rrr3_constants
from rmp.arch.rrr3.first_order import FirstOrderConstants, p_f_one
from rmp.arch.rrr3.hit_or_miss import segment_ok
from rmp.arch.rrr3.kernels import icn_one, terms_one
from rmp.arch.rrr3.model import Manipulator


@dataclass(frozen=True)
class Twin(Manipulator):
    """A 3RRR geometry of another type."""


class TwinKin(NamedTuple):
    base: np.ndarray
    gamma: np.ndarray
    h: float
    r_in2: np.ndarray
    r_out2: np.ndarray
    k: np.ndarray
    inv2l1: np.ndarray
    l1: np.ndarray
    modes: np.ndarray
    h_lc: float


TwinFirstOrder = NamedTuple("TwinFirstOrder", list(FirstOrderConstants.__annotations__.items()))


def _as_rrr3(m: Twin) -> Manipulator:
    return Manipulator(a=m.a, h=m.h, l1=m.l1, l2=m.l2, gamma=m.gamma, modes=m.modes)


def _twin(m: Manipulator) -> Twin:
    return Twin(**{f.name: getattr(m, f.name) for f in fields(Manipulator)})


def _lift(f):
    return lambda m, *a, **k: f(_as_rrr3(m), *a, **k)


@overload(compiled.new_scratch, inline="always")
def _scratch(kin):
    if getattr(kin, "instance_class", None) is TwinKin:
        return lambda kin: np.empty((3, 6))


@overload(compiled.pose_terms, inline="always")
def _terms(kin, x, y, al, t):
    if getattr(kin, "instance_class", None) is TwinKin:
        return lambda kin, x, y, al, t: terms_one(x, y, al, kin.base, kin.gamma, kin.h, t)


@overload(compiled.nominal_icn, inline="always")
def _icn(kin, t):
    if getattr(kin, "instance_class", None) is TwinKin:
        return lambda kin, t: icn_one(t, kin.k, kin.inv2l1, kin.l1, 0, kin.modes, kin.h_lc)


@overload(compiled.first_order_p_f, inline="always")
def _pf(fo, t):
    if getattr(fo, "instance_class", None) is TwinFirstOrder:
        return lambda fo, t: p_f_one(t, fo)


@overload(compiled.segment_inside)  # not inlined (numba IR-assumption warnings)
def _seg(kin, a, b):
    if getattr(kin, "instance_class", None) is TwinKin:
        return lambda kin, a, b: segment_ok(a[0], a[1], a[2], b[0], b[1], b[2], kin.base, kin.gamma, kin.h, kin.r_in2,
                                            kin.r_out2)


ARCH = replace(
    RRR3, name="twin", model=Twin, default=Twin(),
    **{f: _lift(getattr(RRR3, f)) for f in (
        "inverse_kinematics", "icn", "nominal_icn", "jacobians", "in_workspace", "reach_radius", "segments_valid",
        "mechanism", "base_edges", "platform_outline", "sample_robots", "icn_samples", "icn_stats", "path_failures",
        "pose_terms", "p_ws")},
    symmetry=lambda m, u: RRR3.symmetry(_as_rrr3(m), u),
    first_order=lambda m, *a: TwinFirstOrder(*RRR3.first_order(_as_rrr3(m), *a)),
    kernel_constants=lambda m: TwinKin(*rrr3_constants(_as_rrr3(m))),
    geometry_from_dict=lambda d: Twin(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}),
    geometry_from_table=lambda g, where: _twin(RRR3.geometry_from_table(g, where)),
)
