"""Shared argument types and arguments of the `rmp` commands (and of ``app.py``).

One convention per flag on every command:
- numbers may be expressions (``pi/6``); angles are radians, or degrees with a ``deg`` suffix (``30deg``);
- ``--json [PATH]``: one JSON object on stdout, or with PATH into that file (checked before any work,
  written atomically, replaced only with ``--force``);
- every flag's help states its unit and default, taken from the named constants.
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Callable, Sequence
from typing import NoReturn

from rmp.errors import InvalidParameter
from rmp.io.angles import SUFFIXES as ANGLE_SUFFIXES
from rmp.io.angles import parse_angle
from rmp.io.numbers import parse_integer, parse_number, parse_seed
from rmp.io.quoting import quote

_NEG = re.compile(r"^-[-+]*(\d|\.|\(|pi|e\b|tau)")
GIVEN = "_given"  # namespace attribute: the dests the user typed (see `given`)


class OneLineParser(argparse.ArgumentParser):
    """argparse whose errors are one line (an InvalidParameter: exit 2 in `main`)."""

    def error(self, message: str) -> NoReturn:  # one line, exit 2
        raise InvalidParameter(f"{self.prog}: {message}")

    def parse_known_args(self, args=None, namespace=None):  # argparse's own signature
        """As argparse, and an empty or blank value typed for a file or folder option (``--json ""``,
        ``--poses-file ""``, ``--out " "``) is refused by name: it would otherwise read as "not given" (the
        default map, no poses file) or as the current folder (``Path("")`` is ``.``)."""
        ns, extras = super().parse_known_args(args, namespace)
        for action in self._actions:
            flags = sorted(set(action.option_strings) & PATH_OPTIONS)
            v = getattr(ns, action.dest, None)
            if flags and isinstance(v, str) and not v.strip() and v != action.default:
                raise InvalidParameter(f"{self.prog}: {flags[-1]} {v!r}: the name is empty; give a file or folder name")
        return ns, extras


# options whose one value is a file name: "--path -1.csv" is passed on as "--path=-1.csv"
PATH_OPTIONS = frozenset(
    {
        "--path",
        "--poses-file",
        "--json",
        "--robot",
        "--map",
        "--obstacles",
        "--out",
        "--figure",
        "--trajectory",
        "--screenshot",
        "--export-html",
        "--browser",
        "--write-robot",
    }
)

# the columns a pose or path CSV names (rmp.io.pathfiles), for help texts
POSES_CSV = (
    "CSV whose header names x_m,y_m,alpha_rad [m, m, rad] (or x,y,alpha; alpha_deg for degrees), in any "
    "order, other columns ignored (a --trajectory CSV reads); an alpha may be written 30deg"
)


def protect_negative(argv: Sequence[str]) -> list[str]:
    """Values that start with "-" would look like options to argparse: a number ("-pi/6") gets a leading space
    (numbers are parsed stripped), a file name after an option that takes one is joined to it with "="."""
    out: list[str] = []
    for a in argv:
        if out and out[-1] in PATH_OPTIONS and a.startswith("-") and a != "-" and not a.startswith("--"):
            out[-1] = f"{out[-1]}={a}"
        elif _NEG.match(a):
            out.append(" " + a)
        else:
            out.append(a)
    return out


def _typed(fn: Callable[[str], float]) -> Callable[[str], float]:
    """An argparse type whose error message is ours (argparse otherwise says only "invalid value")."""

    def parse(text: str):
        try:
            return fn(text)
        except InvalidParameter as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = fn.__name__
    return parse


@_typed
def number(text: str) -> float:
    """A number or expression (``0.2``, ``pi/6``)."""
    return parse_number(text)


@_typed
def angle(text: str) -> float:
    """An angle [rad]: radians, or degrees with a ``deg`` suffix."""
    return parse_angle(text)


def threshold_value(text: str):
    """--threshold: a number, or the word 'reliable'."""
    return "reliable" if text.strip().lower() == "reliable" else number(text)


@_typed
def integer(text: str) -> int:
    """An integer, read exactly (``18446744073709551615``) or from an expression of integral value (``1e4``)."""
    return parse_integer(text, -(2**63), 2**63, "an integer")


@_typed
def seed_value(text: str) -> int:
    """A random seed: an integer in [0, 2**64 - 1], read exactly."""
    return parse_seed(text)


def _record(namespace: argparse.Namespace, dest: str) -> None:
    given = getattr(namespace, GIVEN, None)
    if given is None:
        given = set()
        setattr(namespace, GIVEN, given)
    given.add(dest)


class _Store(argparse._StoreAction):
    def __call__(self, parser, namespace, values, option_string=None):
        _record(namespace, self.dest)
        super().__call__(parser, namespace, values, option_string)


class _StoreTrue(argparse._StoreTrueAction):
    def __call__(self, parser, namespace, values, option_string=None):
        _record(namespace, self.dest)
        super().__call__(parser, namespace, values, option_string)


DEGREE_POSES = "_degree_poses"  # namespace attribute: (flag, text) of each third coordinate typed in degrees


class PoseAction(argparse.Action):
    """X Y A: x [m], y [m], alpha [rad, or deg with a suffix]; ``append=True`` collects repeats. For a Delta the
    third value is z [m]: a degree suffix is refused once the robot is known (`check_pose_units`)."""

    def __init__(self, option_strings, dest, append: bool = False, **kw):
        kw.setdefault("nargs", 3)
        super().__init__(option_strings, dest, **kw)
        self.append = append

    def __call__(self, parser, namespace, values, option_string=None):
        try:
            pose = [parse_number(values[0]), parse_number(values[1]), parse_angle(values[2])]
        except InvalidParameter as exc:
            raise argparse.ArgumentError(self, str(exc)) from None
        if str(values[2]).strip().lower().endswith(ANGLE_SUFFIXES):
            typed = getattr(namespace, DEGREE_POSES, None) or []
            setattr(namespace, DEGREE_POSES, [*typed, (option_string or self.dest, str(values[2]))])
        _record(namespace, self.dest)
        if self.append:
            setattr(namespace, self.dest, [*(getattr(namespace, self.dest) or []), pose])
        else:
            setattr(namespace, self.dest, pose)


class ThirdValueAction(_Store):
    """A value of the third pose coordinate [rad, or deg with a suffix] (``--turn-margin``); for a Delta it is z [m]:
    a degree suffix is refused once the robot is known (`check_pose_units`), as for a pose."""

    def __call__(self, parser, namespace, values, option_string=None):
        try:
            value = parse_angle(values)
        except InvalidParameter as exc:
            raise argparse.ArgumentError(self, str(exc)) from None
        if str(values).strip().lower().endswith(ANGLE_SUFFIXES):
            typed = getattr(namespace, DEGREE_POSES, None) or []
            setattr(namespace, DEGREE_POSES, [*typed, (option_string or self.dest, str(values))])
        super().__call__(parser, namespace, value, option_string)


def check_pose_units(args: argparse.Namespace, coords) -> None:
    """InvalidParameter naming the first pose flag whose third value carries a degree suffix when the robot's third
    pose coordinate (`coords`, its `rmp.arch.poses.PoseCoordinate` triple) is a length (a Delta's z [m])."""
    third = coords[2]
    for flag, text in getattr(args, DEGREE_POSES, None) or []:
        if not third.angle:
            raise InvalidParameter(
                f"{flag} {quote(text.strip())}: the robot's third pose coordinate is {third.name} [{third.unit}]; "
                "it takes no degree suffix"
            )


def tracked(p, *flags: str, **kw) -> argparse.Action:
    """`add_argument` whose use is recorded, so that a flag that does not apply can be refused (`given`)."""
    kw["action"] = _StoreTrue if kw.get("action") == "store_true" else kw.get("action", _Store)
    return p.add_argument(*flags, **kw)


def given(args: argparse.Namespace) -> set[str]:
    """The dests of the tracked flags the user typed."""
    return set(getattr(args, GIVEN, None) or ())


def refuse_unless(args: argparse.Namespace, flags: dict[str, str], ok: bool, why: str) -> None:
    """InvalidParameter for the first typed flag of `flags` (dest -> flag) when `ok` is false."""
    if ok:
        return
    for dest, flag in flags.items():
        if dest in given(args):
            raise InvalidParameter(f"{flag} does not apply {why}")


def add_json_arg(p, what: str = "the result") -> None:
    """``--json [PATH]``: stdout without PATH (or with ``-``), else that file."""
    p.add_argument(
        "--json",
        nargs="?",
        const="-",
        default=None,
        metavar="PATH",
        help=f"{what} as one JSON object: on stdout, or with PATH written into that file (checked before "
        "any work, written atomically; an existing file is replaced only with --force)",
    )


def add_force_arg(p, what: str = "existing output files") -> None:
    p.add_argument("--force", action="store_true", help=f"replace {what} (default: refuse)")


def add_robot_arg(p) -> None:
    p.add_argument(
        "--robot",
        metavar="FILE.toml",
        help="the robot: geometry, tolerances and CICN (default: the paper's, assets/robots/paper.toml)",
    )


def add_obstacles_arg(p) -> None:
    p.add_argument(
        "--obstacles",
        metavar="FILE.toml",
        help="obstacles to keep the links and platform clear of: [[circle]] center, radius and [[polygon]] "
        "points [m], base frame; capsule radius from the robot's [collision] link_radius "
        "(default 0.005 m) (default: no obstacles)",
    )


def add_pose_args(p) -> None:
    """--pose X Y A (repeatable) and --poses-file."""
    p.add_argument(
        "--pose",
        action=PoseAction,
        append=True,
        metavar=("X", "Y", "A"),
        help="a pose: x [m], y [m], alpha [rad, or e.g. 30deg]; repeatable (default: none)",
    )
    p.add_argument("--poses-file", metavar="FILE.csv", help=f"{POSES_CSV} (default: none)")


def add_estimator_arg(p) -> None:
    p.add_argument(
        "--estimator",
        default="first-order",
        metavar="first-order|ann",
        help="P_bar_F estimator: first-order (default) or ann (the paper's metamodel, or --ann's)",
    )
    p.add_argument(
        "--ann",
        metavar="FILE.pt",
        help="with --estimator ann: a metamodel trained for this robot by rmp train --robot (default: the shipped "
        "one, the paper robot's)",
    )
