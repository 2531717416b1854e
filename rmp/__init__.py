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
import stat as _stat
import tempfile as _tempfile
from pathlib import Path as _Path


def _usable_folder(d: _Path, private: bool = False) -> bool:
    """True if folder d exists or could be made, and this user can write it; `private`: also a real folder (not a
    link) owned by this user, as a folder in the shared temporary folder must be (made with mode 0700)."""
    try:
        d.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = _os.lstat(d)
    except (OSError, RuntimeError):
        return False
    if private and (not _stat.S_ISDIR(st.st_mode) or (hasattr(_os, "getuid") and st.st_uid != _os.getuid())):
        return False
    return _os.access(d, _os.W_OK | _os.X_OK)


def _cache_base() -> _Path | None:
    """rmp's per-user cache folder: $XDG_CACHE_HOME/rmp or ~/.cache/rmp, else (HOME not writable) a private
    folder rmp-<uid> in the temporary folder; None if neither can be written."""
    try:
        home = _Path(_os.environ.get("XDG_CACHE_HOME") or _Path.home() / ".cache") / "rmp"
    except RuntimeError:  # no HOME and no password entry
        home = None
    if home is not None and _usable_folder(home):
        return home
    tmp = _Path(_tempfile.gettempdir()) / f"rmp-{_os.getuid() if hasattr(_os, 'getuid') else 'user'}"
    return tmp if _usable_folder(tmp, private=True) else None


def _numba_cache_fallback() -> None:
    """numba caches compiled kernels next to the sources; when this user cannot write there (a venv made
    by another user), use a per-user cache folder instead (kernels then compile once for this user): under
    ~/.cache/rmp, or in the temporary folder when HOME is not writable either."""
    if _os.environ.get("NUMBA_CACHE_DIR"):
        return
    here = _Path(__file__).resolve().parent
    probe = [here, *here.rglob("__pycache__")]
    if all(_os.access(d, _os.W_OK) for d in probe if d.exists()):
        return
    base = _cache_base()
    if base is None or not _usable_folder(base / "numba"):
        return  # numba then reports its own error, which the CLI turns into one line saying what to do
    _os.environ["NUMBA_CACHE_DIR"] = str(base / "numba")


def _matplotlib_config_fallback() -> None:
    """matplotlib warns on stderr when its config folder (~/.config/matplotlib) cannot be written; then point
    MPLCONFIGDIR at a folder under rmp's cache instead (unless it is set)."""
    if _os.environ.get("MPLCONFIGDIR"):
        return
    try:
        config = _Path(_os.environ.get("XDG_CONFIG_HOME") or _Path.home() / ".config") / "matplotlib"
    except RuntimeError:
        config = None
    if config is not None and _usable_folder(config):  # made if missing, as matplotlib would make it
        return
    base = _cache_base()
    if base is not None and _usable_folder(base / "matplotlib"):
        _os.environ["MPLCONFIGDIR"] = str(base / "matplotlib")


_numba_cache_fallback()
_matplotlib_config_fallback()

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
