"""The assets shipped in ``assets/``: the paper map, the trained ANN and their metrics.

Rebuild all of them, bit-for-bit from their seeds on the same machine type, with
``rmp build-assets --force``. ``$RMP_ASSETS`` points the package at another assets folder.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from rmp.arch import Geometry
from rmp.errors import AssetError, InvalidParameter
from rmp.io.cache import MAPS
from rmp.io.robot import PAPER_ROBOT, Robot
from rmp.reliability.constants import PAPER_CICN

PAPER = PAPER_ROBOT.manipulator

if TYPE_CHECKING:
    from rmp.maps.failure_map import FailureMap
    from rmp.reliability.estimator import Estimator

ASSETS = Path(os.environ.get("RMP_ASSETS") or Path(__file__).resolve().parents[1] / "data")  # package data
MAP_PATH = ASSETS / "paper_map.npz"
ANN_PATH = ASSETS / "ann_metamodel.pt"
ESTIMATORS = ("first-order", "ann")
EstimatorName = Literal["first-order", "ann"]
DEFAULT_ESTIMATOR = "first-order"


def load_paper_map(m: Geometry = PAPER, path: Path | None = None) -> FailureMap:
    from rmp.maps.failure_map import load_map

    return load_map(path or MAP_PATH, m)


def load_estimator(
    name: str = DEFAULT_ESTIMATOR, m: Geometry = PAPER, cicn: float = PAPER_CICN, ann_path: Path | None = None
) -> Estimator:
    """An estimator by name: "first-order" (default, no file) or "ann" (the shipped network)."""
    if name == "first-order":
        from rmp.reliability.first_order import FirstOrderEstimator

        return FirstOrderEstimator(m, cicn=cicn)
    if name == "ann":
        from rmp.reliability.ann import load_ann

        est = load_ann(ann_path or ANN_PATH, m)
        if abs(est.cicn - cicn) > 1e-12:
            raise InvalidParameter(f"the ANN was trained for CICN {est.cicn}, not {cicn}; use first-order")
        return est
    raise InvalidParameter(f"unknown estimator {name!r} (choose from {', '.join(ESTIMATORS)})")


def check_map_for(fmap: FailureMap, robot: Robot, where: str) -> None:
    """AssetError (one line) unless the map was made for this robot (geometry, uncertainty and CICN)."""
    from rmp.errors import AssetError

    try:
        fmap.check_matches(robot.manipulator, robot.uncertainty)
    except AssetError:
        have = fmap.meta.get(
            "robot", {"name": "paper 3RRR" if fmap.meta.get("manipulator") == PAPER.to_dict() else "another robot"}
        )
        raise AssetError(
            f"{where} was made for {have.get('name')} ({have.get('hash', 'no hash')}), not for "
            f"{robot.name} ({robot.hash})"
        ) from None
    if abs(fmap.cicn - robot.cicn) > 1e-12:
        raise AssetError(f"{where} was made for CICN {fmap.cicn}, not the robot's {robot.cicn}")


def map_for(robot: Robot, *, path: Path | None = None, progress: Callable[[int, int], Any] | None = None) -> FailureMap:
    """The failure map of a robot: `path` if given (checked), the shipped map for the paper robot, else a
    map built on first use (the paper's settings, with a progress callback) and cached by the robot's hash."""
    from rmp.maps.failure_map import build_map, load_map, spec_for

    if path is not None:
        fmap = load_map(path)
        check_map_for(fmap, robot, f"map {path}")
        return fmap
    if robot.is_paper:
        fmap = load_map(MAP_PATH)
        check_map_for(fmap, robot, f"the shipped map {MAP_PATH}")
        return fmap
    cached = MAPS.file(f"{robot.hash}.npz")
    if MAPS.hit(cached):
        hit: FailureMap | None
        try:
            hit = load_map(cached)
        except AssetError:
            if MAPS.hit(cached):
                raise
            hit = None  # deleted under this reader (another process made room or cleared it): a miss
        if hit is not None:
            MAPS.touch(cached)
            check_map_for(hit, robot, f"cached map {cached}")
            return hit
    usable = cache_usable(cached.parent)  # before the build: RMP_CACHE naming a file fails now, not after it
    spec = spec_for(robot.manipulator, cicn=robot.cicn)
    fmap = build_map(
        robot.manipulator,
        spec,
        uncertainty=robot.uncertainty,
        progress=progress,
        partial_path=cached.with_name(cached.name + ".partial.npz") if usable else None,
    )
    fmap.meta["robot"] = robot.to_dict()
    if usable:  # an unwritable cache only costs a rebuild next time
        MAPS.store(cached, lambda tmp: fmap.save(tmp, overwrite=True))
    return fmap


def cache_usable(folder: Path) -> bool:
    """Whether maps can be cached in `folder`: InvalidParameter (one line) if $RMP_CACHE names a folder that
    cannot be used (a file, not writable); False if the default cache cannot (HOME not writable): no cache then."""
    from rmp.io.outputs import check_folder

    try:
        check_folder(folder, "map cache")
    except InvalidParameter as exc:
        if os.environ.get("RMP_CACHE"):
            raise InvalidParameter(f"RMP_CACHE={os.environ['RMP_CACHE']}: {exc}") from None
        return False
    return True


def ann_file(estimator: str, ann: str | Path | None) -> Path | None:
    """The `--ann` file as a Path (None: not given); InvalidParameter when it comes without `--estimator ann`."""
    if ann is None:
        return None
    if estimator != "ann":
        raise InvalidParameter(f"--ann {ann} needs --estimator ann (the estimator is {estimator})")
    return Path(ann)


def estimator_for(robot: Robot, name: str = DEFAULT_ESTIMATOR, ann_path: Path | None = None) -> Estimator:
    """An estimator for a robot: first-order (any robot), or the ANN, which must have been trained for it."""
    from rmp.errors import AssetError

    if name == "first-order":
        from rmp.reliability.first_order import FirstOrderEstimator

        return FirstOrderEstimator(robot.manipulator, robot.uncertainty, cicn=robot.cicn)
    if name == "ann":
        from rmp.reliability.ann import load_ann

        est = load_ann(ann_path or ANN_PATH)
        have = est.meta.get("robot")
        same = (
            est.m == robot.manipulator
            and abs(est.cicn - robot.cicn) < 1e-12
            and (have is None and robot.is_paper or have is not None and have.get("hash") == robot.hash)
        )
        if not same:
            who = have or {"name": "paper 3RRR", "hash": PAPER_HASH}
            raise AssetError(
                f"the ANN {ann_path or ANN_PATH} was trained for {who['name']} ({who.get('hash')}), "
                f"not for {robot.name} ({robot.hash}); use --estimator first-order, or train one with "
                "rmp train --robot ROBOT --out FILE.pt and pass --ann FILE.pt"
            )
        return est
    raise InvalidParameter(f"unknown estimator {name!r} (choose from {', '.join(ESTIMATORS)})")


PAPER_HASH = "7f3c879136e1f231"  # the paper robot's content hash (tested against rmp.io.robot.PAPER_ROBOT)


def failure_map(
    robot: Robot, *, path: str | Path | None = None, progress: Callable[[int, int], Any] | None = None
) -> FailureMap:
    """The failure and conditioning map of a robot (`rmp maps build`): ICN and P_F over its workspace.

    The paper's robot gets the shipped map; any other robot's map is built on first use (the paper's
    settings: about a minute on 2 cores for a planar robot) and cached by the robot's content hash.

    Args:
        robot: the robot (`rmp.load_robot`).
        path: a map file to use instead (checked against the robot).
        progress: called with (done, total) as a new map is built.
    """
    return map_for(robot, path=None if path is None else Path(path), progress=progress)


def estimator(robot: Robot, kind: EstimatorName = "first-order", *, ann_path: str | Path | None = None) -> Estimator:
    """A P_F estimator for a robot: "first-order" (any robot, no file) or "ann" (a network trained for it,
    `ann_path` or the shipped one, trained for the paper's robot). Its `p_f(poses)` gives raw P_F, (N,)."""
    return estimator_for(robot, kind, None if ann_path is None else Path(ann_path))
