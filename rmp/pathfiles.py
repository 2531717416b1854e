"""Pose and path files: a CSV with header ``x,y,alpha``, or a plan JSON (its ``"waypoints"``).

Both are read as spreadsheet programs save them (a UTF-8 byte-order mark is accepted) and every value is
checked: a CSV cell through `rmp.numbers.parse_number` (an alpha through `rmp.angles.parse_angle`: ``30deg``; so ``pi/6`` works and 120,000 characters do not),
a JSON value as a JSON number (``true`` is not 1). Every problem is one line that names the file.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from rmp.angles import parse_angle
from rmp.errors import InvalidParameter, InvalidPose, RmpError
from rmp.jsonvalues import load_json, pose_rows
from rmp.numbers import parse_number
from rmp.path import as_path

MAX_BYTES = 200_000_000  # a CSV of a few million poses; anything larger is not a pose file


def _checked_file(path: str | Path, what: str) -> Path:
    p = Path(path)
    if not p.is_file():
        raise InvalidParameter(f"{what} not found: {p}")
    if p.stat().st_size > MAX_BYTES:
        raise InvalidParameter(f"{p}: {p.stat().st_size:,} bytes; a {what} is at most {MAX_BYTES:,}")
    return p


def read_poses_csv(path: str | Path, what: str = "poses file") -> np.ndarray:
    """Poses (N, 3) [m, m, rad] from a CSV with header ``x,y,alpha`` (extra columns after them are ignored)."""
    p = _checked_file(path, what)
    try:
        with p.open(newline="", encoding="utf-8-sig") as f:
            return _read_rows(p, csv.reader(f))
    except UnicodeDecodeError:
        raise InvalidParameter(f"{p}: not a text CSV file (header x,y,alpha)") from None
    except csv.Error as exc:
        raise InvalidParameter(f"{p}: not a readable CSV file ({exc})") from None


def _read_rows(p: Path, reader) -> np.ndarray:
    header = next(reader, [])
    cols = [c.strip() for c in header]
    if cols[:3] != ["x", "y", "alpha"]:
        raise InvalidParameter(f"{p}: header must be x,y,alpha, got {','.join(cols) or 'nothing'}")
    rows = []
    for n, row in enumerate(reader, start=2):
        if not row:
            continue
        try:
            if len(row) < 3:
                raise InvalidPose("short row")
            rows.append([parse_number(row[0]), parse_number(row[1]), parse_angle(row[2])])
        except RmpError as exc:
            raise InvalidPose(f"{p}:{n}: bad pose row {[v[:20] for v in row[:6]]} ({exc})") from None
    if not rows:
        raise InvalidParameter(f"{p}: no poses")
    return np.asarray(rows)


def read_path_file(path: str | Path) -> np.ndarray:
    """Waypoints (n, 3) from a CSV with header x,y,alpha or a plan JSON (its "waypoints"), validated as a path."""
    p = _checked_file(path, "path file")
    if p.suffix.lower() == ".json":
        try:
            content = p.read_bytes()
        except OSError as exc:
            raise InvalidParameter(f"{p}: not a readable JSON file ({exc.strerror})") from None
        obj = load_json(content, str(p))
        wp = obj.get("waypoints") if isinstance(obj, dict) else None
        if wp is None:
            raise InvalidParameter(f"{p}: no \"waypoints\" list (write one with rmp plan --json)")
        arr = pose_rows(wp, f"{p}: \"waypoints\"")
    else:
        arr = read_poses_csv(p, "path file")
    return as_path(arr, name=f"path in {p}")
