"""Named errors. The CLI turns every `RmpError` into one line on stderr and exit code 2."""

from __future__ import annotations


class RmpError(ValueError):
    """Base class for errors caused by bad input or bad files, not by bugs."""


class InvalidParameter(RmpError):
    """A setting is out of its valid range (sigma <= 0, n_s < 2, CICN outside (0, 1), ...)."""


class InvalidPose(RmpError):
    """A pose is malformed (wrong shape, NaN, infinite)."""


class InvalidTask(RmpError):
    """A planning task cannot be planned (start/goal outside the workspace, too ill-conditioned, ...)."""


class AssetError(RmpError):
    """A map or model file is missing, corrupt, or was made for another manipulator."""


class NoUsableWorkspace(InvalidTask):
    """The robot has no usable workspace: no pose of its map's lattice has an ICN above its CICN (at some alpha)."""
