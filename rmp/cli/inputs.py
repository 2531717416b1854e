"""What the commands read: the robot, its map (built on first use with a progress bar), poses and paths
(`rmp.pathfiles` reads the files)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from tqdm import tqdm

from rmp.assets import cache_dir, map_for
from rmp.errors import InvalidParameter
from rmp.pathfiles import read_path_file, read_poses_csv  # noqa: F401  (re-exported)
from rmp.poses import as_poses
from rmp.quoting import escape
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
            print(f"rmp: building the map of {escape(robot.name)} ({robot.hash}) once; it is cached in {cache_dir()}",
                  file=sys.stderr)
            bar = progress_bar(total, "map (first use)")
        bar.n = done
        bar.refresh()

    try:
        return map_for(robot, path=Path(path) if path else None, progress=progress)
    finally:
        if bar is not None:
            bar.close()


def collect_poses(args: argparse.Namespace) -> np.ndarray:
    """The poses of --pose (repeatable) and --poses-file, (N, 3)."""
    out = np.asarray([list(p) for p in (args.pose or [])], float).reshape(-1, 3)
    if args.poses_file:
        out = np.vstack([out, read_poses_csv(args.poses_file)])
    if len(out) == 0:
        raise InvalidParameter("give at least one --pose X Y ALPHA or a --poses-file")
    return as_poses(out)
