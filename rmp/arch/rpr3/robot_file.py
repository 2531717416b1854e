"""The [geometry] table of a 3RPR robot file.

```toml
name = "my 3RPR"
architecture = "3RPR"
[geometry]
base_joints = [[-0.25, -0.145], [0.25, -0.145], [0.0, 0.29]]      # A_i [m], base frame
platform_joints = [[-0.07, -0.004], [0.058, -0.035], [0.033, -0.019]]  # c_i [m], platform frame
stroke = [0.10, 0.45]              # leg length range [m]
characteristic_length = 0.08      # L_c [m]; default sqrt(2) x the mean |c_i|
[uncertainty]
sigma_base_joint = 0.0005          # [m], isotropic x and y error of each A_i
sigma_platform_joint = 0.0005      # [m], isotropic x and y error of each c_i
[failure]
cicn = 0.1
```
Every key defaults to the values above (`rmp.arch.rpr3.model.DEFAULT`).
"""

from __future__ import annotations

from rmp.arch.rpr3.model import DEFAULT, Planar3RPR, similar_triangles
from rmp.errors import InvalidParameter
from rmp.io.tomlvalues import fmt, length

KEYS = frozenset({"base_joints", "platform_joints", "stroke", "characteristic_length"})


def _points(g: dict, key: str, where, default) -> tuple:
    v = g.get(key, [list(p) for p in default])
    if not isinstance(v, list) or len(v) != 3 or any(not isinstance(p, list) or len(p) != 2 for p in v):
        raise InvalidParameter(f"{where(key)} must be three [x, y] points [m], got {v!r}")
    return tuple(tuple(length(where(key), x) for x in p) for p in v)


def geometry_from_table(g: dict, where) -> Planar3RPR:
    """The geometry of a [geometry] table; `where(key)` names a key in messages."""
    base = _points(g, "base_joints", where, DEFAULT.base_joints)
    plat = _points(g, "platform_joints", where, DEFAULT.platform_joints)
    st = g.get("stroke", list(DEFAULT.stroke))
    if not isinstance(st, list) or len(st) != 2:
        raise InvalidParameter(f"{where('stroke')} must be [min, max] [m], got {st!r}")
    lo, hi = (length(where("stroke"), x, positive=True) for x in st)
    if not 0 < lo < hi:
        raise InvalidParameter(f"{where('stroke')} must be [min, max] with 0 < min < max [m], got {[lo, hi]}")
    lc = g.get("characteristic_length", DEFAULT.lc if "platform_joints" not in g else None)
    if lc is not None:
        lc = length(where("characteristic_length"), lc, positive=True)
        if not lc > 0:
            raise InvalidParameter(f"{where('characteristic_length')} must be > 0 [m], got {lc}")
    if len({p for p in base}) < 3 or len({p for p in plat}) < 3:
        key = "base_joints" if len({p for p in base}) < 3 else "platform_joints"
        raise InvalidParameter(f"{where(key)} must be three distinct points")
    if lc is None and not any(x or y for x, y in plat):
        raise InvalidParameter(f"{where('characteristic_length')} is needed: every platform joint is at the centre")
    return Planar3RPR(base_joints=base, platform_joints=plat, stroke=(lo, hi), characteristic_length=lc)


def geometry_toml(m: Planar3RPR) -> list[str]:
    """The [geometry] lines of a robot file for m (round-trips through `geometry_from_table`)."""
    pts = lambda ps: "[" + ", ".join(f"[{fmt(x)}, {fmt(y)}]" for x, y in ps) + "]"  # noqa: E731
    return [
        "[geometry]",
        f"base_joints = {pts(m.base_joints)}",
        f"platform_joints = {pts(m.platform_joints)}",
        f"stroke = [{fmt(m.stroke[0])}, {fmt(m.stroke[1])}]",
        f"characteristic_length = {fmt(m.lc)}",
    ]


def design_warnings(m: Planar3RPR) -> list[str]:
    """Legal but doubtful designs, one line each."""
    if similar_triangles(m):
        return [
            "[geometry] the platform triangle is similar to the base triangle: at the orientation that aligns "
            "them every position is singular; change platform_joints or base_joints"
        ]
    return []
