"""rmp: reliable motion planning for parallel manipulators (a 3RRR case study).

The library knows nothing of the GUI: `app.py` wires widgets to these functions.
"""

from rmp.errors import AssetError, InvalidParameter, InvalidPose, InvalidTask, RmpError
from rmp.manipulator import PAPER, Manipulator, icn, in_workspace, inverse_kinematics, jacobians
from rmp.reliability import PAPER_UNCERTAINTY, FailureEstimate, LinkUncertainty, monte_carlo

__version__ = "0.1.0"

__all__ = [
    "AssetError", "FailureEstimate", "InvalidParameter", "InvalidPose", "InvalidTask", "LinkUncertainty",
    "Manipulator", "PAPER", "PAPER_UNCERTAINTY", "RmpError", "icn", "in_workspace", "inverse_kinematics",
    "jacobians", "monte_carlo", "__version__",
]
