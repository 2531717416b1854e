"""The robot: geometry, tolerances and failure threshold, from one TOML file.

One object owns these three concepts; every command, map, estimator and planner receives it.

```toml
name = "my robot"
architecture = "3RRR"      # a registered architecture (`rmp.arch.names()`); default the paper's 3RRR
[geometry]                 # the architecture's keys (its package's robot_file module documents them)
[uncertainty]              # the architecture's uncertainty model (standard deviations [m])
[failure]
cicn = 0.1
[collision]
link_radius = 0.005        # [m] every link a capsule of this radius, the platform inflated by it
                           # (`rmp.collision.clearance`)
[limits]                   # optional: the actuated joints' limits for timed trajectories
joint_speed = 3.0          # [rad/s] (revolute) or [m/s] (prismatic); a number or one per chain
joint_acceleration = 30.0  # [rad/s^2] or [m/s^2]
tool_speed = 1.0           # optional: the platform's speed [m/s] (`rmp.planning.timing.limits`)
```

The [geometry] and [uncertainty] tables are read by the architecture's package (`Architecture.geometry_from_table`,
`uncertainty_from_table`); every key has a default (for the 3RRR the paper's value). The content hash is a
SHA-256 of the values (not of the file's text): comments, order and spelling of numbers do not matter. The
[collision] table is not part of it (maps and estimators do not depend on it); what depends on it (the planners'
obstacle fields, plans with obstacles) records the link radius itself. Nor is [limits] (`Robot.limits`, None without
the table): only timed trajectories depend on it, and they record the limits they used.
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
import tomllib
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from rmp.arch import (
    DEFAULT_NAME,
    Architecture,
    Geometry,
    UncertaintyModel,
    arch_of,
    architecture,
    in_workspace,
    reach_radius,
    uncertainty_of,
)
from rmp.errors import InvalidParameter
from rmp.io.tomlvalues import number as _number
from rmp.io.tomlvalues import toml_string
from rmp.planning.timing.limits import KEYS as LIMIT_KEYS
from rmp.planning.timing.limits import JointLimits, actuated, limits_from_table
from rmp.reliability.constants import DEFAULT_LINK_RADIUS, PAPER_CICN, check_cicn

DEFAULT_ARCHITECTURE = DEFAULT_NAME
_KEYS = {
    "": {"name", "architecture"},
    "failure": {"cicn"},
    "collision": {"link_radius"},
}


@dataclass(frozen=True)
class Robot:
    """A robot (geometry of a registered architecture) with its tolerances and failure threshold (defaults:
    the paper's 3RRR)."""

    name: str = "paper 3RRR"
    manipulator: Geometry = architecture(DEFAULT_ARCHITECTURE).default
    uncertainty: UncertaintyModel = architecture(DEFAULT_ARCHITECTURE).default_uncertainty
    cicn: float = PAPER_CICN
    source: str | None = field(default=None, compare=False)  # the file it came from
    link_radius: float = DEFAULT_LINK_RADIUS  # [m] the collision model's capsule radius ([collision] link_radius)
    limits: JointLimits | None = None  # [limits]: joint speed and acceleration limits; None: no timing

    def __post_init__(self) -> None:
        check_cicn(self.cicn, "[failure] cicn")
        if not (math.isfinite(self.link_radius) and 0.0 <= self.link_radius <= 0.1):
            raise InvalidParameter(f"[collision] link_radius must lie in [0, 0.1] m, got {self.link_radius}")
        uncertainty_of(self.manipulator, self.uncertainty)  # the geometry's own kind of uncertainty model
        if self.limits is not None and self.limits.unit != actuated(self.arch).unit:
            raise InvalidParameter(
                f"[limits] are in {self.limits.unit}, but the {self.arch.name}'s actuated joints are in "
                f"{actuated(self.arch).unit}"
            )

    @property
    def arch(self) -> Architecture:
        """The `rmp.arch.Architecture` of the geometry."""
        return arch_of(self.manipulator)

    @property
    def values(self) -> dict:
        """Everything that defines the robot, as plain JSON values (what the hash covers)."""
        out = {"geometry": self.manipulator.to_dict(), "uncertainty": self.uncertainty.values(), "cicn": self.cicn}
        if self.arch.name != DEFAULT_ARCHITECTURE:  # the 3RRR's hashes stay those of the files without the key
            out["architecture"] = self.arch.name
        return out  # not the link radius: maps and estimators do not depend on it (obstacle caches name it)

    @property
    def design_warnings(self) -> list[str]:
        """Legal but doubtful designs of the geometry, one line each (`Architecture.design_warnings`)."""
        return list(self.arch.design_warnings(self.manipulator))

    @property
    def hash(self) -> str:
        """Content hash (16 hex digits) of the values; the name is not part of it."""
        blob = json.dumps(_no_negative_zero(self.values), sort_keys=True, separators=(",", ":")).encode()
        return hashlib.sha256(blob).hexdigest()[:16]

    @property
    def is_paper(self) -> bool:
        return self.hash == PAPER_ROBOT.hash

    def to_dict(self) -> dict:
        """What JSON outputs carry: {"name", "hash"}."""
        return {"name": self.name, "hash": self.hash}

    def to_toml(self) -> str:
        """The robot file (round-trips through `robot_from_dict`)."""
        fmt = lambda v: repr(float(v))  # noqa: E731
        head = [f"name = {toml_string(self.name)}"]
        if self.arch.name != DEFAULT_ARCHITECTURE:
            head.append(f"architecture = {json.dumps(self.arch.name)}")
        return "\n".join(
            [
                *head,
                *self.arch.geometry_toml(self.manipulator),
                *self.arch.uncertainty_toml(self.uncertainty),
                "[failure]",
                f"cicn = {fmt(self.cicn)}",
                *(
                    ["[collision]", f"link_radius = {fmt(self.link_radius)}"]
                    if self.link_radius != DEFAULT_LINK_RADIUS
                    else []
                ),
                *(self.limits.toml() if self.limits is not None else []),
                "",
            ]
        )


def _no_negative_zero(v: Any) -> Any:
    """The values with -0.0 written as 0.0 (the same value; JSON would spell it differently)."""
    if isinstance(v, dict):
        return {k: _no_negative_zero(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_no_negative_zero(x) for x in v]
    return 0.0 if isinstance(v, float) and v == 0.0 else v


PAPER_ROBOT = Robot()


def robot_from_dict(doc: dict, source: str = "robot file", default_name: str | None = None) -> Robot:
    """A Robot from parsed TOML; InvalidParameter names the bad key.

    Without a `name` key the robot is called `default_name` (`load_robot`: the file's stem, ``my_robot`` for
    ``my_robot.toml``); without that, "paper 3RRR" when its values are the paper's, else "unnamed <architecture>"
    (never the paper's name for another robot)."""
    where = lambda sec, key: f"{source}: [{sec}] {key}" if sec else f"{source}: {key}"
    for table, value in doc.items():  # TOML puts a key written after a table header into that table
        top = sorted(_KEYS[""] & set(value)) if isinstance(value, dict) else []
        if top:
            raise InvalidParameter(
                f"{source}: {' and '.join(top)} {'is' if len(top) == 1 else 'are'} inside [{table}]: write name "
                "and architecture at the top of the file, before the first table (in TOML a key after a "
                "[table] header belongs to that table)"
            )
    arch_name = doc.get("architecture", DEFAULT_ARCHITECTURE)
    if not isinstance(arch_name, str):
        raise InvalidParameter(f"{source}: architecture must be a string, got {arch_name!r}")
    try:
        arch = architecture(arch_name)
    except InvalidParameter as exc:
        raise InvalidParameter(f"{source}: {exc}") from None
    keys = {**_KEYS, "geometry": arch.geometry_keys, "uncertainty": arch.uncertainty_keys, "limits": LIMIT_KEYS}
    for key, value in doc.items():
        if key in keys[""]:
            continue
        if key not in keys:
            raise InvalidParameter(
                f"{source}: unknown key {key!r} (known: name, architecture, [geometry], "
                "[uncertainty], [failure], [collision], [limits])"
            )
        if not isinstance(value, dict):
            raise InvalidParameter(f"{source}: {key} must be a table [{key}]")
        for k in value:
            if k not in keys[key]:
                raise InvalidParameter(
                    f"{source}: unknown key {k!r} in [{key}] (known: {', '.join(sorted(keys[key]))})"
                )
    g, u, f = doc.get("geometry", {}), doc.get("uncertainty", {}), doc.get("failure", {})
    r = _number(where("collision", "link_radius"), doc.get("collision", {}).get("link_radius", DEFAULT_LINK_RADIUS))
    if not 0.0 <= r <= 0.1:
        raise InvalidParameter(f"{where('collision', 'link_radius')} must lie in [0, 0.1] m, got {r:g}")
    name = doc.get("name")
    if name is not None and (not isinstance(name, str) or not name.strip()):
        raise InvalidParameter(f"{source}: name must be a non-empty string, got {name!r}")
    try:
        unc = arch.uncertainty_from_table(u, lambda key: where("uncertainty", key))
    except InvalidParameter as exc:
        raise InvalidParameter(exc.args[0] if exc.args[0].startswith(source) else f"{source}: {exc}") from None
    cicn = _number(where("failure", "cicn"), f.get("cicn", PAPER_CICN))
    if not 0 < cicn < 1:
        raise InvalidParameter(f"{where('failure', 'cicn')} must lie in (0, 1), got {cicn}")
    try:
        m = arch.geometry_from_table(g, lambda key: where("geometry", key))
    except InvalidParameter as exc:
        raise InvalidParameter(str(exc) if str(exc).startswith(source) else f"{source}: {exc}") from None
    if not has_workspace(m):
        raise InvalidParameter(
            f"{source}: [geometry] gives an empty workspace (no pose at any orientation closes "
            f"all three chains); check {arch.workspace_hint}"
        )
    limits = None
    if "limits" in doc:
        limits = limits_from_table(doc["limits"], lambda key: where("limits", key), actuated(arch).unit)
    robot = Robot(
        name=name or default_name or PAPER_ROBOT.name,
        manipulator=m,
        uncertainty=unc,
        cicn=cicn,
        source=source,
        link_radius=r,
        limits=limits,
    )
    if name is None and not default_name and not robot.is_paper:
        robot = replace(robot, name=f"unnamed {arch.name}")
    return robot


def has_workspace(m: Geometry, n: int = 161) -> bool:
    """True if some pose closes all chains (a grid over the reach disk at 13 orientations)."""
    r = reach_radius(m)
    ax = np.linspace(-r, r, n)
    X, Y = np.meshgrid(ax, ax)
    for alpha in np.linspace(-np.pi, np.pi, 13):
        p = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, alpha)])
        if in_workspace(m, p).any():
            return True
    return False


def warn_on_stderr(line: str) -> None:
    """The default `load_robot` warning: one line on stderr."""
    print(f"rmp: warning: {line}", file=sys.stderr)


def load_robot(path: str | Path | None = None, *, on_warning: Callable[[str], None] | None = warn_on_stderr) -> Robot:
    """The robot of a TOML file (None: the paper's); InvalidParameter names the bad key or the file.
    on_warning: called with each design warning (file-prefixed line); None: silent."""
    if path is None:
        return PAPER_ROBOT
    p = Path(path)
    if not p.is_file():
        raise InvalidParameter(f"robot file {p} is a folder" if p.is_dir() else f"robot file not found: {p}")
    try:
        doc = tomllib.loads(p.read_text(encoding="utf-8-sig"))  # as editors on Windows save it, with a BOM
    except UnicodeDecodeError:
        raise InvalidParameter(f"{p}: not a text TOML file") from None
    except tomllib.TOMLDecodeError as exc:
        raise InvalidParameter(f"{p}: not valid TOML ({exc})") from None
    robot = robot_from_dict(doc, str(p), default_name=p.stem or p.name)  # no name key: named after its file
    if on_warning is not None:
        for line in robot.design_warnings:
            on_warning(f"{p}: {line}")
    return robot


def robot_of_call(
    first: object, call: str, new_call: str, legacy: dict, cicn: float | None = None, *, stacklevel: int = 3
) -> tuple[Robot, float | None]:
    """The Robot a library call was given: `first` itself, or the robot an old split call stood for.

    The old form passed the geometry first and the rest as keywords (``monte_carlo(m, poses, uncertainty=u,
    cicn=c)``); it still works for one release, with a DeprecationWarning naming `new_call`. It fails with a
    clear message where it left out ``uncertainty=`` or ``cicn=``: those defaults were the paper robot's and
    answered silently for any other robot. `legacy` holds the old keywords; the ones used are removed from it.
    Returns (robot, the explicit `cicn` override): an old call's cicn= is part of the robot it stands for.
    """
    if isinstance(first, Robot):
        return first, cicn
    legacy["cicn"] = cicn
    try:
        arch_of(first)
    except (InvalidParameter, AttributeError, TypeError, KeyError):
        raise InvalidParameter(
            f"{call}: the first argument must be a robot (rmp.load_robot()), got {type(first).__name__}"
        ) from None
    missing = [k for k in ("uncertainty", "cicn") if legacy.get(k) is None]
    if missing:
        raise InvalidParameter(
            f"{call}(geometry, ...) without {' and '.join(k + '=' for k in missing)} would use the "
            f"paper robot's values; pass the robot instead: {new_call}"
        )
    warnings.warn(
        f"{call}(geometry, ..., uncertainty=..., cicn=...) is deprecated and goes in the next release; use {new_call}",
        DeprecationWarning,
        stacklevel=stacklevel,
    )
    robot = Robot(
        name="robot of a geometry",
        manipulator=first,
        uncertainty=legacy.pop("uncertainty"),
        cicn=float(legacy.pop("cicn")),
    )
    return robot, None


def refuse_unknown(call: str, legacy: dict) -> None:
    """TypeError for keywords a call does not take (what Python says for a misspelt keyword)."""
    if legacy:
        raise TypeError(f"{call}() got an unexpected keyword argument {next(iter(legacy))!r}")
