"""rmp: reliable motion planning for parallel manipulators (a 3RRR case study).

The library knows nothing of the GUI: `app.py` wires widgets to these functions.
"""

import os as _os
from pathlib import Path as _Path


def _numba_cache_fallback() -> None:
    """numba caches compiled kernels next to the sources; when this user cannot write there (a venv made
    by another user), use a per-user cache folder instead (kernels then compile once for this user)."""
    if _os.environ.get("NUMBA_CACHE_DIR"):
        return
    here = _Path(__file__).resolve().parent
    probe = [here, here / "__pycache__", here / "planner" / "__pycache__", here / "estimators" / "__pycache__",
             here / "arch" / "rrr3" / "__pycache__"]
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
from rmp.arch.rrr3.model import PAPER, Manipulator, jacobians  # noqa: E402  (the shipped architecture)
from rmp.reliability import (PAPER_UNCERTAINTY, FailureEstimate, LinkUncertainty, Uncertainty,  # noqa: E402
                             monte_carlo)

__version__ = "0.1.0"

__all__ = [
    "AssetError", "FailureEstimate", "InvalidParameter", "InvalidPose", "InvalidTask", "LinkUncertainty", "Uncertainty",
    "Manipulator", "PAPER", "PAPER_UNCERTAINTY", "RmpError", "icn", "in_workspace", "inverse_kinematics",
    "jacobians", "monte_carlo", "__version__",
]
