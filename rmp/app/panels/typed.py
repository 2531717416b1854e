"""Typed numbers in the panel: checked here against their range, in the panel's units, never clamped.

viser's number inputs clamp a typed value to their min and max when the field loses focus (Mantine's
behaviour), so a typed 200 % would silently become 100 %. The panel's number fields therefore have no min or max;
each is checked against a `Range` here, the panel's bounds (within the library's: the Tolerances tab takes EPS in
(0, 50] % and n_s in [1000, 10^6], inside what `rmp.reliability.tolerances` takes), and a value outside it is refused
with one line naming it, the task or obstacle staying as it was.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Range:
    """The values a field takes: lo..hi in the field's `unit`, each end open or closed, integers only or not."""

    name: str
    lo: float
    hi: float
    unit: str = ""
    integer: bool = False
    lo_open: bool = False
    hi_open: bool = False

    def text(self) -> str:
        """The range as a message writes it: "(0, 100] %", "[4, 5,000]"."""
        fmt = (lambda v: f"{int(v):,}") if self.integer else (lambda v: f"{v:g}")
        hi = "∞" if math.isinf(self.hi) else fmt(self.hi)
        body = (
            f"{'(' if self.lo_open else '['}{fmt(self.lo)}, {hi}{')' if self.hi_open or math.isinf(self.hi) else ']'}"
        )
        return body + (f" {self.unit}" if self.unit else "")

    def problem(self, value) -> str | None:
        """Why `value` is not in the range (one line, in the field's unit), or None."""
        try:
            x = float(value)
        except (TypeError, ValueError, OverflowError):
            return f"{self.name} must be a number, got {value!r}"
        unit = f" {self.unit}" if self.unit else ""
        if not math.isfinite(x):
            return f"{self.name} must be a finite number{unit}, got {value!r}"
        if self.integer and x != int(x):
            return f"{self.name} must be a whole number, got {x:g}"
        if x < self.lo or (self.lo_open and x == self.lo) or x > self.hi or (self.hi_open and x == self.hi):
            return f"{self.name} = {x:.6g}{unit} is outside {self.text()}"
        return None


def first_problem(checks) -> str | None:
    """The first problem of (Range, value) pairs, or None."""
    for rng, value in checks:
        why = rng.problem(value)
        if why:
            return why
    return None
