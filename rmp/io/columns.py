"""Column names of the CSV files rmp writes: a quantity's name and its unit, ``x_m``, ``alpha_rad``,
``theta_1_rad``, ``rho_1_m`` (files keep SI, m and rad, and their headers say so); a dimensionless column stays
bare (``icn``, ``p_f``). The pose columns a reader accepts (`rmp.io.pathfiles`) are spelled here too."""

from __future__ import annotations

POSE_UNITS = (("x", "m"), ("y", "m"), ("alpha", "rad"))  # a pose's columns and their SI units


def column(name: str, unit: str | None = None) -> str:
    """The header of a column: ``name_unit`` (``column("s", "m") == "s_m"``), or `name` alone for a
    dimensionless one (`unit` None or "")."""
    return f"{name}_{unit}" if unit else name


def pose_columns() -> list[str]:
    """The header of a pose's columns as rmp writes them: ``x_m, y_m, alpha_rad``."""
    return [column(name, unit) for name, unit in POSE_UNITS]
