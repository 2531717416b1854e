"""rmp: reliable motion planning for parallel manipulators (the paper's 3RRR, and the planar 3RPR).

What a user calls (the library knows nothing of the GUI: `app.py` wires widgets to these functions):

    robot = load_robot("assets/robots/3rpr.toml")       # or None: the paper's 3RRR
    fmap, est = map_for(robot), estimator_for(robot)     # the failure map (built once, cached) and P_F estimator
    result = plan_task(robot.manipulator, est, fmap, start, goal)            # `rmp plan`
    report = check_path(robot.manipulator, result.waypoints, est, uncertainty=robot.uncertainty, cicn=robot.cicn)
    estimate = monte_carlo(robot.manipulator, poses, uncertainty=robot.uncertainty)  # `rmp evaluate`

Architectures (their geometry and uncertainty classes) live behind `rmp.arch`; robots come from files.
"""

import os as _os
from pathlib import Path as _Path


def _numba_cache_fallback() -> None:
    """numba caches compiled kernels next to the sources; when this user cannot write there (a venv made
    by another user), use a per-user cache folder instead (kernels then compile once for this user)."""
    if _os.environ.get("NUMBA_CACHE_DIR"):
        return
    here = _Path(__file__).resolve().parent
    probe = [here, *here.rglob("__pycache__")]
    if all(_os.access(d, _os.W_OK) for d in probe if d.exists()):
        return
    cache = _Path(_os.environ.get("XDG_CACHE_HOME") or _Path.home() / ".cache") / "rmp" / "numba"
    try:
        cache.mkdir(parents=True, exist_ok=True)
    except OSError:
        return  # numba then reports its own error, which the CLI turns into one line saying what to do
    _os.environ["NUMBA_CACHE_DIR"] = str(cache)


_numba_cache_fallback()

from rmp.errors import AssetError, InvalidParameter, InvalidPose, InvalidTask, RmpError  # noqa: E402
from rmp.arch import icn, in_workspace, inverse_kinematics  # noqa: E402

__version__ = "0.1.0"

# name -> module; imported on first use, so that `import rmp` stays light (the planners compile kernels)
_LAZY = {"load_robot": "rmp.robot", "Robot": "rmp.robot", "plan_task": "rmp.planning", "run_plan": "rmp.planning",
         "check_path": "rmp.path", "monte_carlo": "rmp.reliability", "FailureEstimate": "rmp.reliability",
         "map_for": "rmp.assets", "estimator_for": "rmp.assets", "build_map": "rmp.maps", "load_map": "rmp.maps"}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'rmp' has no attribute {name!r}")


__all__ = [
    "AssetError", "InvalidParameter", "InvalidPose", "InvalidTask", "RmpError", "icn", "in_workspace",
    "inverse_kinematics", "__version__", *_LAZY,
]
