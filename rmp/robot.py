"""The robot: geometry, tolerances and failure threshold, from one TOML file.

One object owns these three concepts; every command, map, estimator and planner receives it.

```toml
name = "paper 3RRR"
[geometry]
base_radius = 0.2598           # a [m], base joints A_i on this circle
platform_radius = 0.0597       # h [m], platform joints C_i on this circle
l1 = 0.191                     # proximal links [m]: a number, or three numbers (chains 1..3)
l2 = 0.232                     # distal links [m]: a number or three
gamma_deg = [90.0, 330.0, 210.0]   # angular positions of A_i and C_i [deg]
modes = [-1, -1, -1]           # working mode per chain: -1 is the "-" of eq. (18), +1 its "+"
[uncertainty]                  # standard deviations of independent normal errors
sigma_l1 = 0.0006              # [m], a number or three
sigma_l2 = 0.0006              # [m], a number or three
sigma_base_joint = 0.0         # [m], isotropic x and y error of each base joint A_i
sigma_platform_joint = 0.0     # [m], isotropic x and y error of each platform joint C_i
[failure]
cicn = 0.1
```

Every key has the paper's value as its default. Angles in degrees that are exact fractions of 180
convert as n*pi/d (so 210 deg is exactly the 7*pi/6 the code always used). The content hash is a
SHA-256 of the values (not of the file's text): comments, order and spelling of numbers do not matter.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rmp.errors import InvalidParameter
from rmp.arch import Geometry, arch_of, architecture, in_workspace, reach_radius
from rmp.tomlvalues import number as _number
from rmp.tomlvalues import one_or_three as _one_or_three
from rmp.reliability import PAPER_UNCERTAINTY, Uncertainty, check_cicn

from rmp.constants import DEFAULT_SAMPLES, PAPER_CICN  # noqa: E402,F401  (re-exported)

DEFAULT_ARCHITECTURE = "3RRR"
_KEYS = {
    "": {"name", "architecture"},
    "uncertainty": {"sigma_l1", "sigma_l2", "sigma_base_joint", "sigma_platform_joint"},
    "failure": {"cicn"},
}


@dataclass(frozen=True)
class Robot:
    """A robot (geometry of a registered architecture) with its tolerances and failure threshold (defaults:
    the paper's 3RRR)."""

    name: str = "paper 3RRR"
    manipulator: Geometry = architecture(DEFAULT_ARCHITECTURE).default
    uncertainty: Uncertainty = PAPER_UNCERTAINTY
    cicn: float = PAPER_CICN
    source: str | None = field(default=None, compare=False)  # the file it came from

    def __post_init__(self) -> None:
        check_cicn(self.cicn, "[failure] cicn")

    @property
    def arch(self):
        """The `rmp.arch.Architecture` of the geometry."""
        return arch_of(self.manipulator)

    @property
    def values(self) -> dict:
        """Everything that defines the robot, as plain JSON values (what the hash covers)."""
        m, u = self.manipulator, self.uncertainty
        out = {"geometry": m.to_dict(), "uncertainty": {"sigma_l1": list(u.sigma_l1), "sigma_l2": list(u.sigma_l2),
                                                       "sigma_base_joint": u.sigma_base_joint,
                                                       "sigma_platform_joint": u.sigma_platform_joint},
               "cicn": self.cicn}
        if self.arch.name != DEFAULT_ARCHITECTURE:  # the 3RRR's hashes stay those of the files without the key
            out["architecture"] = self.arch.name
        return out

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
        from rmp.tomlvalues import triple

        u, fmt = self.uncertainty, (lambda v: repr(float(v)))
        head = [f"name = {json.dumps(self.name)}"]
        if self.arch.name != DEFAULT_ARCHITECTURE:
            head.append(f"architecture = {json.dumps(self.arch.name)}")
        return "\n".join([
            *head, *self.arch.geometry_toml(self.manipulator), "[uncertainty]",
            f"sigma_l1 = {triple(u.sigma_l1)}", f"sigma_l2 = {triple(u.sigma_l2)}",
            f"sigma_base_joint = {fmt(u.sigma_base_joint)}", f"sigma_platform_joint = {fmt(u.sigma_platform_joint)}",
            "[failure]", f"cicn = {fmt(self.cicn)}", ""])


def _no_negative_zero(v):
    """The values with -0.0 written as 0.0 (the same value; JSON would spell it differently)."""
    if isinstance(v, dict):
        return {k: _no_negative_zero(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_no_negative_zero(x) for x in v]
    return 0.0 if isinstance(v, float) and v == 0.0 else v


PAPER_ROBOT = Robot()


def robot_from_dict(doc: dict, source: str = "robot file") -> Robot:
    """A Robot from parsed TOML; InvalidParameter names the bad key."""
    where = lambda sec, key: f"{source}: [{sec}] {key}" if sec else f"{source}: {key}"
    arch_name = doc.get("architecture", DEFAULT_ARCHITECTURE)
    if not isinstance(arch_name, str):
        raise InvalidParameter(f"{source}: architecture must be a string, got {arch_name!r}")
    try:
        arch = architecture(arch_name)
    except InvalidParameter as exc:
        raise InvalidParameter(f"{source}: {exc}") from None
    keys = {**_KEYS, "geometry": arch.geometry_keys}
    for key, value in doc.items():
        if key in keys[""]:
            continue
        if key not in keys:
            raise InvalidParameter(f"{source}: unknown key {key!r} (known: name, architecture, [geometry], "
                                   "[uncertainty], [failure])")
        if not isinstance(value, dict):
            raise InvalidParameter(f"{source}: {key} must be a table [{key}]")
        for k in value:
            if k not in keys[key]:
                raise InvalidParameter(f"{source}: unknown key {k!r} in [{key}] (known: {', '.join(sorted(keys[key]))})")
    g, u, f = doc.get("geometry", {}), doc.get("uncertainty", {}), doc.get("failure", {})
    name = doc.get("name", PAPER_ROBOT.name)
    if not isinstance(name, str) or not name.strip():
        raise InvalidParameter(f"{source}: name must be a non-empty string, got {name!r}")
    sig = {}
    for key in ("sigma_l1", "sigma_l2"):
        sig[key] = _one_or_three(where("uncertainty", key), u.get(key, 0.0006))
    for key in ("sigma_base_joint", "sigma_platform_joint"):
        sig[key] = _number(where("uncertainty", key), u.get(key, 0.0))
    for key, v in sig.items():
        if min(np.atleast_1d(v)) < 0:
            raise InvalidParameter(f"{where('uncertainty', key)} must be >= 0 [m], got {v}")
    cicn = _number(where("failure", "cicn"), f.get("cicn", PAPER_CICN))
    if not 0 < cicn < 1:
        raise InvalidParameter(f"{where('failure', 'cicn')} must lie in (0, 1), got {cicn}")
    try:
        m = arch.geometry_from_table(g, lambda key: where("geometry", key))
        unc = Uncertainty(**sig)
    except InvalidParameter as exc:
        raise InvalidParameter(str(exc) if str(exc).startswith(source) else f"{source}: {exc}") from None
    if not has_workspace(m):
        raise InvalidParameter(f"{source}: [geometry] gives an empty workspace (no pose at any orientation closes "
                               "all three chains); check base_radius, platform_radius, l1 and l2")
    return Robot(name=name, manipulator=m, uncertainty=unc, cicn=cicn, source=source)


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


def load_robot(path: str | Path | None) -> Robot:
    """The robot of a TOML file (None: the paper's); InvalidParameter names the bad key or the file."""
    if path is None:
        return PAPER_ROBOT
    p = Path(path)
    if not p.is_file():
        raise InvalidParameter(f"robot file not found: {p}")
    try:
        doc = tomllib.loads(p.read_text(encoding="utf-8-sig"))  # as editors on Windows save it, with a BOM
    except UnicodeDecodeError:
        raise InvalidParameter(f"{p}: not a text TOML file") from None
    except tomllib.TOMLDecodeError as exc:
        raise InvalidParameter(f"{p}: not valid TOML ({exc})") from None
    return robot_from_dict(doc, str(p))
