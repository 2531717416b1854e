"""The 3RPR's uncertainty model: isotropic (x, y) errors of the base joints A_i and platform joints c_i, seeded
robot samples, the robot file's [uncertainty] table.

The actuated leg length is measured by the actuator, so its error is not a geometric tolerance here; the
joints' positions are. Random numbers: one seeded (S, 12) standard-normal matrix per draw, shared by all poses
(common random numbers): columns 0-5 the x, y of dA_1..3, columns 6-11 those of dc_1..3 (platform frame).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rmp.arch import Tolerance
from rmp.arch.rpr3.kernels import pose_terms
from rmp.arch.sigmas import joint_sigma
from rmp.errors import InvalidParameter
from rmp.io.tomlvalues import fmt, length
from rmp.reliability.constants import check_samples

KEYS = frozenset({"sigma_base_joint", "sigma_platform_joint"})


@dataclass(frozen=True)
class JointUncertainty:
    """Independent isotropic Gaussian errors [m]: each A_i is off by (N(0, sigma_base_joint), N(0, ...)) in the
    base frame, each c_i by (N(0, sigma_platform_joint), ...) in the platform frame."""

    sigma_base_joint: float = 0.0005
    sigma_platform_joint: float = 0.0005

    def __post_init__(self) -> None:
        for name in ("sigma_base_joint", "sigma_platform_joint"):
            object.__setattr__(self, name, joint_sigma(name, getattr(self, name)))
        if self.sigma_base_joint == 0 and self.sigma_platform_joint == 0:
            raise InvalidParameter("at least one standard deviation must be > 0 (all are 0: nothing is uncertain)")

    @property
    def leg_sigma(self) -> float:
        """Standard deviation of a leg length's first-order change: the two joint errors projected on u_i [m]."""
        return math.hypot(self.sigma_base_joint, self.sigma_platform_joint)

    def to_dict(self) -> dict:
        return {"sigma_base_joint": self.sigma_base_joint, "sigma_platform_joint": self.sigma_platform_joint}

    def values(self) -> dict:
        return self.to_dict()

    def tolerances(self) -> tuple[Tolerance, ...]:
        """The two tolerance parameters: the base joints (columns 0-5 of `draw_normals`), the platform joints (6-11)."""
        return (
            Tolerance("sigma_base_joint", "sigma_base_joint", self.sigma_base_joint, tuple(range(6))),
            Tolerance("sigma_platform_joint", "sigma_platform_joint", self.sigma_platform_joint, tuple(range(6, 12))),
        )

    def scaled(self, factors) -> JointUncertainty:
        """Both sigmas times `factors` (a number), or parameter j's times factors[j] (`tolerances()` order)."""
        f = np.broadcast_to(np.asarray(factors, float), (2,))
        return JointUncertainty(float(f[0] * self.sigma_base_joint), float(f[1] * self.sigma_platform_joint))


DEFAULT_UNCERTAINTY = JointUncertainty()


@dataclass(frozen=True)
class Samples:
    """S drawn robots: joint errors da (A_i, base frame) and dc (c_i, platform frame), each (3, 2, S) [m]
    (the kernels' contiguous layout)."""

    da: np.ndarray
    dc: np.ndarray

    def __len__(self) -> int:
        return self.da.shape[2]


def draw_normals(u: JointUncertainty, n_samples: int, seed: int) -> np.ndarray:
    """The seeded (S, 12) standard normals of `sample_robots` (see the module docstring)."""
    return np.random.default_rng(seed).standard_normal((check_samples(n_samples), 12))


def robots_from_normals(m, u: JointUncertainty, z: np.ndarray) -> Samples:
    """The robots of standard normals z (S, 12) at the standard deviations of u."""
    da = u.sigma_base_joint * z[:, :6].reshape(-1, 3, 2)
    dc = u.sigma_platform_joint * z[:, 6:].reshape(-1, 3, 2)
    return Samples(np.ascontiguousarray(np.transpose(da, (1, 2, 0))), np.ascontiguousarray(np.transpose(dc, (1, 2, 0))))


def sample_robots(m, u: JointUncertainty, n_samples: int, seed: int) -> Samples:
    """Seeded robot samples: `robots_from_normals` of `draw_normals` (common random numbers across models)."""
    return robots_from_normals(m, u, draw_normals(u, n_samples, seed))


def uncertainty_from_table(t: dict, where) -> JointUncertainty:
    """The [uncertainty] table (defaults 0.5 mm each); `where(key)` names a key in messages."""
    vals = {}
    for key in ("sigma_base_joint", "sigma_platform_joint"):
        v = length(where(key), t.get(key, getattr(DEFAULT_UNCERTAINTY, key)))
        if v < 0:
            raise InvalidParameter(f"{where(key)} must be >= 0 [m], got {v}")
        vals[key] = v
    return JointUncertainty(**vals)


def uncertainty_toml(u: JointUncertainty) -> list[str]:
    return [
        "[uncertainty]",
        f"sigma_base_joint = {fmt(u.sigma_base_joint)}",
        f"sigma_platform_joint = {fmt(u.sigma_platform_joint)}",
    ]


# -- standard-normal space (what the rare-event estimators move in) -----------------------------------
def normal_dim(u: JointUncertainty) -> int:
    """d = 12 independent standard normals per robot: x, y of dA_1..3, then of dc_1..3."""
    return 12


def reach_slack(m, poses: np.ndarray, smp: Samples) -> np.ndarray:
    """(N, S) [m]: how far each drawn robot's legs are from leaving their stroke at each pose,
    min_i min(rho_i - stroke_min, stroke_max - rho_i); < 0: a leg is outside it."""
    t = pose_terms(m, poses)  # (N, 3, 6): dx, dy, rx, ry, cos, sin
    ca, sa = t[:, :, 4, None], t[:, :, 5, None]  # (N, 3, 1)
    dcx, dcy = smp.dc[None, :, 0, :], smp.dc[None, :, 1, :]  # (1, 3, S)
    dx = t[:, :, 0, None] + ca * dcx - sa * dcy - smp.da[None, :, 0, :]
    dy = t[:, :, 1, None] + sa * dcx + ca * dcy - smp.da[None, :, 1, :]
    rho = np.hypot(dx, dy)  # (N, 3, S)
    return np.minimum(rho - m.stroke[0], m.stroke[1] - rho).min(axis=1)
