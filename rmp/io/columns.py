"""Column names of the CSV files rmp writes: a quantity's name and its unit, ``x_m``, ``alpha_rad``,
``theta_1_rad``, ``rho_1_m`` (files keep SI, m and rad, and their headers say so); a dimensionless column stays
bare (``icn``, ``p_f``). The pose columns a reader accepts (`rmp.io.pathfiles`) are spelled here too."""

from __future__ import annotations

from collections.abc import Sequence

from rmp.arch.poses import PLANAR, PoseCoordinate

POSE_UNITS = tuple((c.name, c.unit) for c in PLANAR)  # a planar pose's columns and their SI units


def pose_units(coords: Sequence[PoseCoordinate] = PLANAR) -> tuple[tuple[str, str], ...]:
    """A pose's columns and their SI units, for an architecture's pose coordinates (default: the planar
    ``x, y, alpha``; the Delta's are ``x, y, z``)."""
    return tuple((c.name, c.unit) for c in coords)


def column(name: str, unit: str | None = None) -> str:
    """The header of a column: ``name_unit`` (``column("s", "m") == "s_m"``), or `name` alone for a
    dimensionless one (`unit` None or "")."""
    return f"{name}_{unit}" if unit else name


def pose_columns(coords: Sequence[PoseCoordinate] = PLANAR) -> list[str]:
    """The header of a pose's columns as rmp writes them: ``x_m, y_m, alpha_rad`` (a Delta: ``x_m, y_m, z_m``)."""
    return [column(name, unit) for name, unit in pose_units(coords)]
