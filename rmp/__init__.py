"""rmp: reliable motion planning for parallel manipulators (the paper's 3RRR, the planar 3RPR, the spatial Delta).

Every call takes the robot first; the robot carries its geometry, uncertainty model, CICN and collision
radius, so no call answers for another robot:

    import rmp

    robot = rmp.load_robot()                       # the paper's 3RRR; or rmp.load_robot("my_robot.toml")
    est = rmp.monte_carlo(robot, [[0.0, 0.0, 0.0]], samples=10_000)       # `rmp evaluate`
    result = rmp.plan(robot, (-0.045, 0.215, 0.5236), (0.14, -0.18, 0.5236))   # `rmp plan`
    report = rmp.check_path(robot, result.waypoints, threshold="reliable")     # `rmp check-path`
    timed = rmp.retime(robot, result.waypoints)    # `rmp retime`: needs a [limits] table in the robot file

`import rmp` stays light: the names below are imported on first use (the planners compile kernels).
The library knows nothing of the GUI: `rmp.app` wires widgets to these functions.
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

from typing import TYPE_CHECKING  # noqa: E402

from rmp.errors import AssetError, InvalidParameter, InvalidPose, InvalidTask, RmpError  # noqa: E402

__version__ = "0.2.0"

if TYPE_CHECKING:  # what IDEs and mypy see; at run time the same names come from `__getattr__`
    from rmp.arch import icn as icn
    from rmp.arch import in_workspace as in_workspace
    from rmp.arch import inverse_kinematics as inverse_kinematics
    from rmp.collision.obstacles import Obstacles as Obstacles
    from rmp.collision.obstacles import load_obstacles as load_obstacles
    from rmp.io.assets import estimator as estimator
    from rmp.io.assets import failure_map as failure_map
    from rmp.io.robot import Robot as Robot
    from rmp.io.robot import load_robot as load_robot
    from rmp.maps.failure_map import FailureMap as FailureMap
    from rmp.maps.failure_map import load_map as load_map
    from rmp.maps.reliable_cicn import reliable_cicn as reliable_cicn
    from rmp.paths.check import PathReport as PathReport
    from rmp.paths.check import check_path as check_path
    from rmp.planning.ga import GASettings as GASettings
    from rmp.planning.graph import GraphSettings as GraphSettings
    from rmp.planning.result import PlanResult as PlanResult
    from rmp.planning.result import Progress as Progress
    from rmp.planning.run import plan as plan
    from rmp.reliability.intervals import ci95 as ci95
    from rmp.reliability.intervals import fmt_p as fmt_p
    from rmp.reliability.monte_carlo import FailureEstimate as FailureEstimate
    from rmp.reliability.monte_carlo import monte_carlo as monte_carlo
    from rmp.reliability.subset import SubsetResult as SubsetResult
    from rmp.reliability.subset import subset_simulation as subset_simulation
    from rmp.reliability.tolerances import ToleranceAllocation as ToleranceAllocation
    from rmp.reliability.tolerances import tolerances as tolerances
    from rmp.report.plots import plot_maps as plot_maps
    from rmp.report.plots import plot_plan as plot_plan

# name -> module that owns it; imported on first use, so that `import rmp` stays light
_LAZY = {
    "icn": "rmp.arch",
    "in_workspace": "rmp.arch",
    "inverse_kinematics": "rmp.arch",
    "Obstacles": "rmp.collision.obstacles",
    "load_obstacles": "rmp.collision.obstacles",
    "estimator": "rmp.io.assets",
    "failure_map": "rmp.io.assets",
    "Robot": "rmp.io.robot",
    "load_robot": "rmp.io.robot",
    "FailureMap": "rmp.maps.failure_map",
    "load_map": "rmp.maps.failure_map",
    "reliable_cicn": "rmp.maps.reliable_cicn",
    "PathReport": "rmp.paths.check",
    "check_path": "rmp.paths.check",
    "GASettings": "rmp.planning.ga",
    "PlanResult": "rmp.planning.result",
    "Progress": "rmp.planning.result",
    "GraphSettings": "rmp.planning.graph",
    "plan": "rmp.planning.run",
    "JointLimits": "rmp.planning.timing.limits",
    "TimedTrajectory": "rmp.planning.timing.retime",
    "retime": "rmp.planning.timing.retime",
    "ci95": "rmp.reliability.intervals",
    "fmt_p": "rmp.reliability.intervals",
    "FailureEstimate": "rmp.reliability.monte_carlo",
    "monte_carlo": "rmp.reliability.monte_carlo",
    "SubsetResult": "rmp.reliability.subset",
    "subset_simulation": "rmp.reliability.subset",
    "ToleranceAllocation": "rmp.reliability.tolerances",
    "tolerances": "rmp.reliability.tolerances",
    "plot_maps": "rmp.report.plots",
    "plot_plan": "rmp.report.plots",
}
# the old top-level names: they still work for one release, with a DeprecationWarning naming the new call
_DEPRECATED = {
    "plan_task": ("rmp.planning.run", "rmp.plan(robot, start, goal, ...)"),
    "run_plan": ("rmp.planning.run", "rmp.plan(robot, start, goal, ...)"),
    "map_for": ("rmp.io.assets", "rmp.failure_map(robot)"),
    "estimator_for": ("rmp.io.assets", "rmp.estimator(robot, kind)"),
    "build_map": ("rmp.maps.failure_map", "rmp.failure_map(robot)"),
}


def __getattr__(name: str) -> object:
    import importlib

    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value  # once: later lookups do not come here
        return value
    if name in _DEPRECATED:
        import warnings

        module, new = _DEPRECATED[name]
        warnings.warn(
            f"rmp.{name} is deprecated and goes in the next release; use {new}", DeprecationWarning, stacklevel=2
        )
        return getattr(importlib.import_module(module), name)
    raise AttributeError(f"module 'rmp' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = ["AssetError", "InvalidParameter", "InvalidPose", "InvalidTask", "RmpError", "__version__", *_LAZY]
