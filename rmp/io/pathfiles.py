"""Pose and path files: a CSV with x, y and alpha columns, or a plan JSON (its ``"waypoints"``).

A CSV's header names its columns, found by name anywhere in it (other columns are ignored, so a trajectory
CSV that rmp wrote, ``s_m,x_m,y_m,alpha_rad,...``, is a path file): ``x`` or ``x_m`` [m], ``y`` or ``y_m`` [m],
and ``alpha`` or ``alpha_rad`` (a bare number is radians) or ``alpha_deg`` (a bare number is degrees). An alpha
value may carry its own ``deg`` suffix (``30deg``) under any of them. Each quantity is named once.

Both are read as spreadsheet programs save them (a UTF-8 byte-order mark is accepted) and every value is
checked: a CSV cell through `rmp.io.numbers.parse_number` (an alpha through `rmp.io.angles.parse_angle`: ``30deg``; so
``pi/6`` works and 120,000 characters do not), a JSON value as a JSON number (``true`` is not 1). Every problem is one
line that names the file.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from rmp.arch.poses import PLANAR, PoseCoordinate
from rmp.errors import InvalidParameter, InvalidPose, RmpError
from rmp.io.angles import SUFFIXES, parse_angle
from rmp.io.columns import column, pose_columns
from rmp.io.jsonvalues import load_json, pose_rows
from rmp.io.numbers import parse_number
from rmp.io.quoting import quote
from rmp.paths.sample import as_path

MAX_BYTES = 200_000_000  # a CSV of a few million poses; anything larger is not a pose file


def _degrees(text: str) -> float:
    """An alpha [rad] from a cell of an ``alpha_deg`` column: a bare number is degrees (``30deg`` too)."""
    src = str(text).strip()
    return parse_angle(src) if src.lower().endswith(SUFFIXES) else math.radians(parse_number(src))


def _metres(name: str) -> Callable[[str], float]:
    """A length [m] from a cell of a metre column; a degree suffix is refused by name (a Delta's z is no angle)."""

    def read(text: str) -> float:
        src = str(text).strip()
        if src.lower().endswith(SUFFIXES):
            raise InvalidParameter(f"{name} {quote(src)} is a length [m]; it takes no degree suffix")
        return parse_number(src)

    return read


def spellings(coords: Sequence[PoseCoordinate] = PLANAR) -> dict[str, dict[str, Callable[[str], float]]]:
    """For each pose coordinate: the spellings a header may use for it and how its cells read (to SI: m, rad).
    An angle takes ``name``, ``name_rad`` and ``name_deg``; a length ``name`` and ``name_m``."""
    out: dict[str, dict[str, Callable[[str], float]]] = {}
    for c in coords:
        read = parse_angle if c.angle else _metres(c.name)
        out[c.name] = {c.name: read, column(c.name, c.unit): read}
        if c.angle:
            out[c.name][column(c.name, "deg")] = _degrees
    return out


SPELLINGS = spellings(PLANAR)  # the planar robots' (x, y, alpha)


def accepted(coords: Sequence[PoseCoordinate] = PLANAR) -> str:
    """The accepted spellings, for the message of a wrong header."""
    return "; ".join(" or ".join(s) for s in spellings(coords).values())


ACCEPTED = accepted(PLANAR)


def _checked_file(path: str | Path, what: str) -> Path:
    p = Path(path)
    if not p.is_file():
        raise InvalidParameter(f"{what} {p} is a folder" if p.is_dir() else f"{what} not found: {p}")
    if p.stat().st_size > MAX_BYTES:
        raise InvalidParameter(f"{p}: {p.stat().st_size:,} bytes; a {what} is at most {MAX_BYTES:,}")
    return p


def read_poses_csv(path: str | Path, what: str = "poses file", coords: Sequence[PoseCoordinate] = PLANAR) -> np.ndarray:
    """Poses (N, 3) [m, m, rad] from a CSV whose header names x, y and alpha columns (see the module docstring:
    ``x,y,alpha``, ``x_m,y_m,alpha_rad``, ``x_m,y_m,alpha_deg``, anywhere in the header; others are ignored).
    `coords`: the robot's pose coordinates (a Delta's: x, y, z [m]: ``x,y,z`` or ``x_m,y_m,z_m``)."""
    p = _checked_file(path, what)
    try:
        with p.open(newline="", encoding="utf-8-sig") as f:
            return _read_rows(p, csv.reader(f), coords)
    except UnicodeDecodeError:
        raise InvalidParameter(f"{p}: not a text CSV file (header {','.join(pose_columns(coords))})") from None
    except csv.Error as exc:
        raise InvalidParameter(f"{p}: not a readable CSV file ({exc})") from None


def _pose_columns(
    header: list[str], where: str, coords: Sequence[PoseCoordinate] = PLANAR
) -> list[tuple[int, Callable[[str], float]]]:
    """For x, y and alpha: (the index of its column in `header`, how its cells read); InvalidParameter in one
    line naming what `header` holds and what is accepted when a quantity is missing or named twice."""
    cols = [c.strip() for c in header]
    found = []
    for name, spelled in spellings(coords).items():
        hits = [i for i, c in enumerate(cols) if c in spelled]
        if len(hits) != 1:
            got = ",".join(cols) or "empty"
            why = (
                f"no {name} column (it is {got if len(got) <= 200 else got[:200] + '...'})"
                if not hits
                else f"{len(hits)} {name} columns ({', '.join(cols[i] for i in hits)})"
            )
            raise InvalidParameter(f"{where}: header has {why}; accepted, each once: {accepted(coords)}")
        found.append((hits[0], spelled[cols[hits[0]]]))
    return found


def _read_rows(p: Path, reader, coords: Sequence[PoseCoordinate] = PLANAR) -> np.ndarray:
    cols = _pose_columns(next(reader, []), str(p), coords)
    need = max(i for i, _ in cols) + 1
    rows = []
    for n, row in enumerate(reader, start=2):
        if not row:
            continue
        try:
            if len(row) < need:
                raise InvalidPose("short row")
            rows.append([read(row[i]) for i, read in cols])
        except RmpError as exc:
            raise InvalidPose(f"{p}:{n}: bad pose row {[v[:20] for v in row[:6]]} ({exc})") from None
    if not rows:
        raise InvalidParameter(f"{p}: no poses")
    return np.asarray(rows)


def check_plan_robot(obj: dict, robot, where: str) -> None:
    """InvalidParameter unless a plan JSON's "robot" ({"name", "hash"}, as `rmp plan --json` writes it) has the
    hash of `robot` (anything with ``name`` and ``hash``): a plan for another robot, checked against this one,
    would answer for the wrong robot. A plan without the key (older files) passes."""
    if "robot" not in obj:
        return
    have = obj["robot"]
    if not isinstance(have, dict) or not isinstance(have.get("hash"), str):
        raise InvalidParameter(f'{where}: "robot" must be {{"name": ..., "hash": ...}} as a plan JSON carries it')
    if have["hash"] != robot.hash:
        other = quote(have.get("name", "another robot"))
        raise InvalidParameter(
            f"{where} is a plan for the robot {other} ({quote(have['hash'], 20)}), not for the robot "
            f"{quote(robot.name)} ({robot.hash}); pass --robot with that robot's file"
        )


def read_path_file(path: str | Path, robot=None) -> np.ndarray:
    """Waypoints (n, 3) [m, m, rad] from a CSV with x, y and alpha columns (`read_poses_csv`) or a plan JSON
    (its "waypoints"), validated as a path. With `robot`, a plan JSON made for another robot is refused
    (`check_plan_robot`), and a CSV's columns are the robot's pose coordinates (a Delta's: x, y, z)."""
    p = _checked_file(path, "path file")
    if p.suffix.lower() == ".json":
        try:
            content = p.read_bytes()
        except OSError as exc:
            raise InvalidParameter(f"{p}: not a readable JSON file ({exc.strerror})") from None
        obj = load_json(content, str(p))
        wp = obj.get("waypoints") if isinstance(obj, dict) else None
        if wp is None:
            raise InvalidParameter(f'{p}: no "waypoints" list (write one with rmp plan --json)')
        arr = pose_rows(wp, f'{p}: "waypoints"')
        if robot is not None:
            check_plan_robot(obj, robot, str(p))
    else:
        coords = PLANAR if robot is None else robot.arch.pose_coordinates
        arr = read_poses_csv(p, "path file", coords)
    return as_path(arr, name=f"path in {p}")
