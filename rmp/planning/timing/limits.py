"""The robot file's [limits] table: how fast the actuated joints (and the platform) may move.

```toml
[limits]                     # actuated joints; a number or one per chain
joint_speed = 3.0            # [rad/s] for revolute, [m/s] for prismatic actuators
joint_acceleration = 30.0    # [rad/s^2] or [m/s^2]
tool_speed = 1.0             # optional: the platform's translational speed [m/s]
```

The unit of the joint limits follows the architecture's actuated joints (`rmp.arch.JointColumns.unit`: "rad" for
the 3RRR's and the Delta's revolute actuators, "m" for the 3RPR's prismatic legs). A value is a plain number in
those units: a unit written into it ("3rad/s") is refused. The table is not part of the robot's hash: maps and
untimed plans do not depend on it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from rmp.arch import Architecture, JointColumns
from rmp.errors import InvalidParameter
from rmp.io.tomlvalues import fmt, number

KEYS = frozenset({"joint_speed", "joint_acceleration", "tool_speed"})
REQUIRED = ("joint_speed", "joint_acceleration")
CHAINS = 3  # every registered architecture has three actuated chains
MAX_VALUE = 1e6  # beyond this a limit is a unit mistake (and the time scales underflow)


def actuated(arch: Architecture) -> JointColumns:
    """The actuated joints' `JointColumns` of an architecture (their name and unit)."""
    found = [jc for jc in arch.joint_columns if jc.actuated]
    if len(found) != 1:
        raise InvalidParameter(f"the {arch.name} lists {len(found)} actuated joint families; timing needs one")
    return found[0]


def speed_unit(unit: str) -> str:
    """The speed unit of joints in `unit` ("rad" -> "rad/s", "m" -> "m/s")."""
    return f"{unit}/s"


def acceleration_unit(unit: str) -> str:
    """The acceleration unit of joints in `unit` ("rad" -> "rad/s^2")."""
    return f"{unit}/s^2"


@dataclass(frozen=True)
class JointLimits:
    """Speed and acceleration limits of the actuated joints (and, optionally, of the platform).

    Attributes:
        joint_speed: (k,) |dq_j/dt| <= joint_speed[j] [unit/s].
        joint_acceleration: (k,) |d2q_j/dt2| <= joint_acceleration[j] [unit/s^2].
        unit: the actuated joints' unit, "rad" (revolute) or "m" (prismatic).
        tool_speed: the platform's translational speed limit [m/s], or None (no limit).
    """

    joint_speed: tuple[float, ...]
    joint_acceleration: tuple[float, ...]
    unit: str = "rad"
    tool_speed: float | None = None

    def __post_init__(self) -> None:
        if self.unit not in ("rad", "m"):
            raise InvalidParameter(f"joint unit must be rad or m, got {self.unit!r}")
        if len(self.joint_speed) != len(self.joint_acceleration):
            raise InvalidParameter(
                f"joint_speed has {len(self.joint_speed)} values, joint_acceleration {len(self.joint_acceleration)}"
            )
        checks = [("joint_speed", v, speed_unit(self.unit)) for v in self.joint_speed]
        checks += [("joint_acceleration", v, acceleration_unit(self.unit)) for v in self.joint_acceleration]
        if self.tool_speed is not None:
            checks.append(("tool_speed", self.tool_speed, "m/s"))
        for key, v, unit in checks:
            _check_positive(key, float(v), unit)

    @property
    def dof(self) -> int:
        """k, the number of actuated joints."""
        return len(self.joint_speed)

    def to_dict(self) -> dict[str, Any]:
        """The limits with their units, for JSON outputs."""
        return {
            "joint_speed": list(self.joint_speed),
            "joint_speed_unit": speed_unit(self.unit),
            "joint_acceleration": list(self.joint_acceleration),
            "joint_acceleration_unit": acceleration_unit(self.unit),
            "tool_speed": self.tool_speed,
            "tool_speed_unit": "m/s",
        }

    def toml(self) -> list[str]:
        """The [limits] lines of a robot file (round-trip through `limits_from_table`)."""
        one = lambda t: fmt(t[0]) if len(set(t)) == 1 else "[" + ", ".join(fmt(x) for x in t) + "]"  # noqa: E731
        lines = [
            "[limits]",
            f"joint_speed = {one(self.joint_speed)}  # [{speed_unit(self.unit)}]",
            f"joint_acceleration = {one(self.joint_acceleration)}  # [{acceleration_unit(self.unit)}]",
        ]
        if self.tool_speed is not None:
            lines.append(f"tool_speed = {fmt(self.tool_speed)}  # [m/s]")
        return lines


def _check_positive(where: str, v: float, unit: str) -> float:
    if not math.isfinite(v):
        raise InvalidParameter(f"{where} must be a finite number [{unit}], got {v}")
    if v <= 0:
        raise InvalidParameter(f"{where} must be > 0 [{unit}], got {v:g}")
    if v > MAX_VALUE:
        raise InvalidParameter(f"{where} = {v:g} {unit} is too large: at most {MAX_VALUE:g} {unit}")
    return v


def _value(where: str, v: Any, unit: str) -> float:
    """One limit: a positive finite plain number in `unit`."""
    if isinstance(v, str):
        why = "without a unit" if any(c.isalpha() for c in v) else "not a quoted string"
        raise InvalidParameter(f"{where} takes a plain number in {unit}, {why}: got {v!r}")
    return _check_positive(where, number(where, v), unit)


def _per_chain(where: str, v: Any, unit: str, k: int) -> tuple[float, ...]:
    """A number (every chain) or a list of k numbers (chains 1..k)."""
    if isinstance(v, list):
        if len(v) != k:
            raise InvalidParameter(f"{where} must be a number or {k} numbers (chains 1..{k}) [{unit}], got {len(v)}")
        return tuple(_value(f"{where}[{i + 1}]", x, unit) for i, x in enumerate(v))
    return (_value(where, v, unit),) * k


def limits_from_table(table: Any, where: Callable[[str], str], unit: str, k: int = CHAINS) -> JointLimits:
    """The limits of a [limits] table; `where(key)` prefixes messages, `unit` is the actuated joints' ("rad" or
    "m"). InvalidParameter names the bad key and value in one line."""
    if not isinstance(table, dict):
        raise InvalidParameter(f"limits must be a table [limits], got {table!r}")
    for key in table:
        if key not in KEYS:
            raise InvalidParameter(f"{where(key)}: unknown key (known: {', '.join(sorted(KEYS))})")
    for key in REQUIRED:
        if key not in table:
            raise InvalidParameter(f"{where(key)} is missing: [limits] needs joint_speed and joint_acceleration")
    tool = table.get("tool_speed")
    return JointLimits(
        joint_speed=_per_chain(where("joint_speed"), table["joint_speed"], speed_unit(unit), k),
        joint_acceleration=_per_chain(
            where("joint_acceleration"), table["joint_acceleration"], acceleration_unit(unit), k
        ),
        unit=unit,
        tool_speed=None if tool is None else _value(where("tool_speed"), tool, "m/s"),
    )
