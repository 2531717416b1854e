"""The assets shipped in ``assets/``: the paper map, the trained ANN and their metrics.

Rebuild all of them, bit-for-bit from their seeds on the same machine type, with
``rmp build-assets --force``. ``$RMP_ASSETS`` points the package at another assets folder.
"""

from __future__ import annotations

import os
from pathlib import Path

from rmp.errors import InvalidParameter
from rmp.manipulator import PAPER, Manipulator

ASSETS = Path(os.environ.get("RMP_ASSETS") or Path(__file__).resolve().parent.parent / "assets")
MAP_PATH = ASSETS / "paper_map.npz"
ANN_PATH = ASSETS / "ann_metamodel.pt"
ESTIMATORS = ("first-order", "ann")
DEFAULT_ESTIMATOR = "first-order"


def load_paper_map(m: Manipulator = PAPER, path: Path | None = None):
    from rmp.maps import load_map

    return load_map(path or MAP_PATH, m)


def load_estimator(name: str = DEFAULT_ESTIMATOR, m: Manipulator = PAPER, cicn: float = 0.1, ann_path: Path | None = None):
    """An estimator by name: "first-order" (default, no file) or "ann" (the shipped network)."""
    if name == "first-order":
        from rmp.estimators.first_order import FirstOrderEstimator

        return FirstOrderEstimator(m, cicn=cicn)
    if name == "ann":
        from rmp.estimators.ann import load_ann

        est = load_ann(ann_path or ANN_PATH, m)
        if abs(est.cicn - cicn) > 1e-12:
            raise InvalidParameter(f"the ANN was trained for CICN {est.cicn}, not {cicn}; use first-order")
        return est
    raise InvalidParameter(f"unknown estimator {name!r} (choose from {', '.join(ESTIMATORS)})")
