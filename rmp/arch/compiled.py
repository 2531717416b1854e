"""Compiled interface of an architecture: numba functions that generic compiled loops call.

Each function here is a stub that every architecture overloads (``numba.extending.overload``) for
its own constants types (NamedTuples). The compiled GA loop, the exact segment check and the
first-order batch loops call only these, so they compile for any registered architecture, and each
specialisation is cached on disk like any other numba function.

- ``new_scratch(kin)``: an empty per-pose scratch array.
- ``pose_terms(kin, x, y, alpha, t)``: fill the scratch t for the pose (x, y, alpha) [m, m, rad].
- ``nominal_icn(kin, t)``: the nominal ICN of the pose whose scratch is t (0 outside the workspace).
- ``first_order_p_f(fo, t)``: the first-order raw P_F of that pose (fo from ``Architecture.first_order``).
- ``segment_inside(kin, a, b)``: hit-or-miss: True if the straight segment a -> b ((3,) poses, linear in
  (x, y, alpha)) lies inside the workspace; exact or conservative (never True for a segment that leaves it).
- ``n_samples(sc)``: the number of drawn robots in a sample set sc (the architecture's NamedTuple of kernel
  constants for the robots of `Architecture.sample_robots`, or the delta method's step sets).
- ``sample_icn(sc, t, j)``: the ICN of the pose whose scratch is t for drawn robot j of sc (0 when a chain of that
  robot cannot close). The shared Monte Carlo loops (`rmp.arch.loops`) call only these two.
- ``new_bodies(kin)``: empty (segments (L, 2, 2), platform (k, 2)) arrays for ``bodies``.
- ``bodies(kin, x, y, alpha, segs, plat)``: fill the link segments [m] (each the axis of a capsule) and the
  platform's joint polygon at the pose, nominal geometry (`Architecture.bodies` is the numpy reference).

Python calls of the stubs raise: they exist only inside compiled code.
"""

from __future__ import annotations

import warnings

from numba.core.errors import NumbaIRAssumptionWarning

# numba's own pedantic IR check ("Please report the warning ... to numba"): not about our code, and it
# would break the one-line contract of the CLI; inlining a large overload body set it off (not done any more)
warnings.filterwarnings("ignore", category=NumbaIRAssumptionWarning)


def _python_call(name: str):
    def stub(*args):
        raise TypeError(f"rmp.arch.compiled.{name} runs only inside numba-compiled code")

    stub.__name__ = name
    return stub


new_scratch = _python_call("new_scratch")
pose_terms = _python_call("pose_terms")
nominal_icn = _python_call("nominal_icn")
first_order_p_f = _python_call("first_order_p_f")
segment_inside = _python_call("segment_inside")
n_samples = _python_call("n_samples")
sample_icn = _python_call("sample_icn")
new_bodies = _python_call("new_bodies")
bodies = _python_call("bodies")


def is_kind(t, cls) -> bool:
    """In an overload: whether the numba type `t` is the jitclass `cls` (an architecture's own record)."""
    return getattr(t, "instance_class", None) is cls


def loaded() -> None:
    """Import every registered architecture so that its overloads exist before compiling a generic loop."""
    from rmp import arch

    for name in arch.names():
        arch.architecture(name)
