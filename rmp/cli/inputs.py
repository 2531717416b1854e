"""What the commands read: the robot, its map (built on first use with a progress bar), poses and paths."""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np
from tqdm import tqdm

from rmp.angles import parse_angle
from rmp.assets import cache_dir, map_for
from rmp.errors import InvalidParameter, InvalidPose, RmpError
from rmp.numbers import parse_number
from rmp.path import as_path
from rmp.poses import as_poses
from rmp.robot import load_robot


def progress_bar(total: int, desc: str, unit: str = "cell") -> tqdm:
    """A progress bar on stderr."""
    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True, mininterval=0.5)


def robot_of(args: argparse.Namespace):
    """The `--robot` file's robot (default: the paper's 3RRR)."""
    return load_robot(getattr(args, "robot", None))


def robot_map(robot, path: str | None = None):
    """The robot's map (`--map`, the shipped one, or built on first use with a progress bar and cached)."""
    bar = None

    def progress(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            print(f"rmp: building the map of {robot.name} ({robot.hash}) once; it is cached in {cache_dir()}",
                  file=sys.stderr)
            bar = progress_bar(total, "map (first use)")
        bar.n = done
        bar.refresh()

    try:
        return map_for(robot, path=Path(path) if path else None, progress=progress)
    finally:
        if bar is not None:
            bar.close()


def read_poses_csv(path: str | Path) -> np.ndarray:
    """Poses (N, 3) from a CSV with header ``x,y,alpha`` (angles in radians, or with a ``deg`` suffix)."""
    p = Path(path)
    if not p.is_file():
        raise InvalidParameter(f"poses file not found: {p}")
    try:
        return _read_poses_csv(p)
    except UnicodeDecodeError:
        raise InvalidParameter(f"{p}: not a text CSV file (header x,y,alpha)") from None


def _read_poses_csv(p: Path) -> np.ndarray:
    with p.open(newline="") as f:
        reader = csv.DictReader(f)
        cols = [c.strip() for c in (reader.fieldnames or [])]
        if cols[:3] != ["x", "y", "alpha"]:
            raise InvalidParameter(f"{p}: header must be x,y,alpha, got {','.join(cols) or 'nothing'}")
        keys = reader.fieldnames[:3]
        rows = []
        for n, row in enumerate(reader, start=2):
            try:
                rows.append([parse_number(row[keys[0]]), parse_number(row[keys[1]]), parse_angle(row[keys[2]])])
            except (RmpError, TypeError):
                raise InvalidPose(f"{p}:{n}: bad pose row {list(row.values())}") from None
    if not rows:
        raise InvalidParameter(f"{p}: no poses")
    return np.asarray(rows)


def collect_poses(args: argparse.Namespace) -> np.ndarray:
    """The poses of --pose (repeatable) and --poses-file, (N, 3)."""
    out = np.asarray([list(p) for p in (args.pose or [])], float).reshape(-1, 3)
    if args.poses_file:
        out = np.vstack([out, read_poses_csv(args.poses_file)])
    if len(out) == 0:
        raise InvalidParameter("give at least one --pose X Y ALPHA or a --poses-file")
    return as_poses(out)


def read_path_file(path: str | Path) -> np.ndarray:
    """Waypoints (n, 3) from a CSV with header x,y,alpha or a plan JSON (its "waypoints")."""
    p = Path(path)
    if not p.is_file():
        raise InvalidParameter(f"path file not found: {p}")
    if p.suffix.lower() == ".json":
        try:
            obj = json.loads(p.read_text())
        except (UnicodeDecodeError, json.JSONDecodeError, OSError) as exc:
            raise InvalidParameter(f"{p}: not a readable JSON file ({type(exc).__name__})") from None
        wp = obj.get("waypoints") if isinstance(obj, dict) else None
        if wp is None:
            raise InvalidParameter(f"{p}: no \"waypoints\" list (write one with rmp plan --json)")
        try:
            arr = np.asarray(wp, dtype=float)
        except (TypeError, ValueError):
            raise InvalidParameter(f"{p}: \"waypoints\" must be a list of [x, y, alpha]") from None
        if arr.ndim != 2 or arr.shape[1] != 3:
            raise InvalidParameter(f"{p}: \"waypoints\" must be a list of [x, y, alpha], got shape {arr.shape}")
    else:
        arr = read_poses_csv(p)
    return as_path(arr, name=f"path in {p}")
