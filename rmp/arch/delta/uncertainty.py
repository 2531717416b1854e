"""The Delta's uncertainty model: arm-length and joint-position errors, seeded drawn robots, the robot file's
[uncertainty] table.

A drawn robot has arm lengths L_A,i ~ N(L_A,i, sigma_upper_arm_i), L_B,i ~ N(L_B,i, sigma_forearm_i), each actuated
joint B_i off by an isotropic 3-D error dB_i (sigma_base_joint per coordinate) and each forearm's platform end P_i
off by an isotropic dP_i (sigma_platform_joint); the joint axes keep their nominal directions. Only q_i = P_i - B_i
enters the kinematics, so the kernels take dq_i = dP_i - dB_i. Joint errors are drawn in the chain frames
(u_i, v_i, e_z): for an isotropic error that is the same distribution as in the base frame.

Random numbers: one seeded standard-normal matrix per draw, shared by all poses (common random numbers): columns
0-2 the upper arms, 3-5 the forearms; with joint errors then 6-14 dB (chain 1 u, v, z, chain 2, ...), 15-23 dP, drawn
after the arm columns from the same generator (so a model without joint errors draws the same arms).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from rmp.arch import Tolerance
from rmp.arch.delta.model import Delta, chain_coordinates
from rmp.arch.sigmas import chain_sigmas, joint_sigma
from rmp.errors import InvalidParameter
from rmp.io.tomlvalues import fmt, length, one_or_three, triple
from rmp.reliability.constants import check_samples

KEYS = frozenset({"sigma_upper_arm", "sigma_forearm", "sigma_base_joint", "sigma_platform_joint"})
N_ARMS, N_JOINTS = 6, 18  # standard normals per robot: arm lengths, joint coordinates


@dataclass(frozen=True)
class ArmUncertainty:
    """Independent Gaussian manufacturing errors of a Delta [m] (standard deviations; see the module docstring)."""

    sigma_upper_arm: tuple[float, float, float] = (0.0002, 0.0002, 0.0002)
    sigma_forearm: tuple[float, float, float] = (0.0002, 0.0002, 0.0002)
    sigma_base_joint: float = 0.0
    sigma_platform_joint: float = 0.0

    def __post_init__(self) -> None:
        for name in ("sigma_upper_arm", "sigma_forearm"):
            object.__setattr__(self, name, chain_sigmas(name, getattr(self, name)))
        for name in ("sigma_base_joint", "sigma_platform_joint"):
            object.__setattr__(self, name, joint_sigma(name, getattr(self, name)))
        if not any(self.sigma_upper_arm + self.sigma_forearm) and not self.joints:
            raise InvalidParameter("at least one standard deviation must be > 0 (all are 0: nothing is uncertain)")

    @property
    def joints(self) -> bool:
        """True when joint positions are uncertain too (the kernels then take the joint-error path)."""
        return self.sigma_base_joint > 0 or self.sigma_platform_joint > 0

    @property
    def chains_alike(self) -> bool:
        """True when every chain has the same arm errors (the joint errors are i.i.d. isotropic anyway)."""
        return len(set(self.sigma_upper_arm)) == 1 and len(set(self.sigma_forearm)) == 1

    def to_dict(self) -> dict:
        return {
            "sigma_upper_arm": list(self.sigma_upper_arm),
            "sigma_forearm": list(self.sigma_forearm),
            "sigma_base_joint": self.sigma_base_joint,
            "sigma_platform_joint": self.sigma_platform_joint,
        }

    def values(self) -> dict:
        return self.to_dict()

    def tolerances(self) -> tuple[Tolerance, ...]:
        """Eight tolerance parameters: each upper arm and forearm (columns 0-5 of `draw_normals`), the base joints
        (6-14) and the platform joints (15-23; both drawn only when the joints are uncertain)."""
        arms = tuple(
            Tolerance(f"{key}[{i + 1}]", key, s, (3 * c + i,))
            for c, key in enumerate(("sigma_upper_arm", "sigma_forearm"))
            for i, s in enumerate(getattr(self, key))
        )
        return arms + (
            Tolerance("sigma_base_joint", "sigma_base_joint", self.sigma_base_joint, tuple(range(6, 15))),
            Tolerance("sigma_platform_joint", "sigma_platform_joint", self.sigma_platform_joint, tuple(range(15, 24))),
        )

    def scaled(self, factors) -> ArmUncertainty:
        """Every sigma times `factors` (a number), or parameter j's times factors[j] (`tolerances()` order)."""
        f = np.broadcast_to(np.asarray(factors, float), (8,))
        arm = lambda v: cast(tuple[float, float, float], tuple(float(x) for x in v))  # noqa: E731 - three
        return ArmUncertainty(
            arm(f[:3] * self.sigma_upper_arm),
            arm(f[3:6] * self.sigma_forearm),
            float(f[6] * self.sigma_base_joint),
            float(f[7] * self.sigma_platform_joint),
        )


DEFAULT_UNCERTAINTY = ArmUncertainty()


@dataclass(frozen=True)
class Samples:
    """S drawn robots: arm lengths la, lb (S, 3) [m]; with joint errors dB, dP (S, 3, 3) [m] (chain, chain-frame
    u, v, z) and dq = dP - dB, else None."""

    la: np.ndarray
    lb: np.ndarray
    d_b: np.ndarray | None = None
    d_p: np.ndarray | None = None

    @property
    def dq(self) -> np.ndarray | None:
        """dP - dB (S, 3, 3) [m], or None without joint errors."""
        return None if self.d_b is None or self.d_p is None else self.d_p - self.d_b

    def __len__(self) -> int:
        return self.la.shape[0]


def normal_dim(u: ArmUncertainty) -> int:
    """d, the independent standard normals behind one robot: 6 arm lengths, plus 18 joint coordinates."""
    return N_ARMS + (N_JOINTS if u.joints else 0)


def draw_normals(u: ArmUncertainty, n_samples: int, seed: int) -> np.ndarray:
    """The seeded (S, d) standard normals of `sample_robots` (see the module docstring)."""
    rng = np.random.default_rng(seed)
    z = rng.standard_normal((check_samples(n_samples), N_ARMS))
    if not u.joints:
        return z
    return np.concatenate([z, rng.standard_normal((n_samples, N_JOINTS))], axis=1)


def robots_from_normals(m: Delta, u: ArmUncertainty, z: np.ndarray) -> Samples:
    """The robots of standard normals z (S, 6 or 24) at the standard deviations of u."""
    la = m.la + np.asarray(u.sigma_upper_arm) * z[:, :3]
    lb = m.lb + np.asarray(u.sigma_forearm) * z[:, 3:6]
    if not u.joints:
        return Samples(la, lb)
    if z.shape[1] < N_ARMS + N_JOINTS:
        raise InvalidParameter("these normals were drawn without joint errors; draw them with a model that has them")
    d_b = u.sigma_base_joint * z[:, 6:15].reshape(-1, 3, 3)
    return Samples(la, lb, d_b, u.sigma_platform_joint * z[:, 15:24].reshape(-1, 3, 3))


def sample_robots(m: Delta, u: ArmUncertainty, n_samples: int, seed: int) -> Samples:
    """Seeded drawn robots: `robots_from_normals` of `draw_normals` (common random numbers across models)."""
    return robots_from_normals(m, u, draw_normals(u, n_samples, seed))


def uncertainty_from_table(t: dict[str, Any], where: Callable[[str], str]) -> ArmUncertainty:
    """The [uncertainty] table (defaults: 0.2 mm per arm, exact joints); `where(key)` names a key in messages."""
    sig: dict[str, Any] = {}
    for key in ("sigma_upper_arm", "sigma_forearm"):
        sig[key] = one_or_three(where(key), t.get(key, 0.0002), length)
    for key in ("sigma_base_joint", "sigma_platform_joint"):
        sig[key] = length(where(key), t.get(key, 0.0))
    for key, v in sig.items():
        if min(np.atleast_1d(v)) < 0:
            raise InvalidParameter(f"{where(key)} must be >= 0 [m], got {v}")
    return ArmUncertainty(**sig)


def uncertainty_toml(u: ArmUncertainty) -> list[str]:
    """The [uncertainty] lines of a robot file (round-trip through `uncertainty_from_table`)."""
    return [
        "[uncertainty]",
        f"sigma_upper_arm = {triple(u.sigma_upper_arm)}",
        f"sigma_forearm = {triple(u.sigma_forearm)}",
        f"sigma_base_joint = {fmt(u.sigma_base_joint)}",
        f"sigma_platform_joint = {fmt(u.sigma_platform_joint)}",
    ]


def reach_slack(m: Delta, poses: np.ndarray, smp: Samples) -> np.ndarray:
    """(N, S) [m]: how far each drawn robot is from a chain that cannot close, min_i min(L_B - D_min, D_max - L_B)
    (D_min, D_max: the distances from P_i to the nearest and farthest point of the elbow circle; < 0: outside).
    1-Lipschitz in the pose, in q_i and in each arm length."""
    abc = chain_coordinates(m, np.asarray(poses, float).reshape(-1, 3))[:, None]  # (N, 1, 3, 3)
    dq = smp.dq
    if dq is not None:
        abc = abc + dq[None]
    rho = np.hypot(abc[..., 0], abc[..., 2])  # (N, S or 1, 3)
    b2 = abc[..., 1] ** 2
    la, lb = smp.la[None], smp.lb[None]  # (1, S, 3)
    s = np.minimum(lb - np.sqrt(b2 + (rho - la) ** 2), np.sqrt(b2 + (rho + la) ** 2) - lb)
    return s.min(axis=-1)
