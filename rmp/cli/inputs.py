"""What the commands read: the robot, its map (built on first use with a progress bar), poses and paths
(`rmp.io.pathfiles` reads the files)."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np

from rmp.arch.poses import PLANAR, PoseCoordinate, as_poses
from rmp.cli.args import check_pose_units
from rmp.collision.obstacles import load_obstacles
from rmp.errors import InvalidParameter
from rmp.io.assets import ann_file, estimator_for
from rmp.io.pathfiles import read_poses_csv
from rmp.io.robot import load_robot
from rmp.reliability.estimator import Estimator


def robot_of(args: argparse.Namespace):
    """The `--robot` file's robot (default: the paper's 3RRR); a pose typed with a degree suffix where the robot's
    third pose coordinate is a length (a Delta's z) is refused in one line."""
    robot = load_robot(getattr(args, "robot", None))
    check_pose_units(args, robot.arch.pose_coordinates)
    return robot


def estimator_of(args: argparse.Namespace, robot) -> Estimator:
    """The `--estimator` for `robot` (`rmp.io.assets.estimator_for`), the ANN from `--ann` when given; `--ann`
    without `--estimator ann` is refused in one line."""
    return estimator_for(robot, args.estimator, ann_path=ann_file(args.estimator, getattr(args, "ann", None)))


def obstacles_of(args: argparse.Namespace):
    """The `--obstacles` file's obstacles (default: none)."""
    return load_obstacles(getattr(args, "obstacles", None))


def collect_poses(args: argparse.Namespace, coords: Sequence[PoseCoordinate] = PLANAR) -> np.ndarray:
    """The poses of --pose (repeatable) and --poses-file, (N, 3), in the robot's pose coordinates `coords`."""
    out = np.asarray([list(p) for p in (args.pose or [])], float).reshape(-1, 3)
    if args.poses_file:
        out = np.vstack([out, read_poses_csv(args.poses_file, coords=coords)])
    if len(out) == 0:
        raise InvalidParameter(f"give at least one --pose X Y {coords[2].name.upper()} or a --poses-file")
    return as_poses(out)
