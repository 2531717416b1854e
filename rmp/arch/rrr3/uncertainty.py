"""The 3RRR's uncertainty model: link-length and joint-position errors, seeded robot samples, the robot file's
[uncertainty] table.

Random numbers: one seeded (S, 6) standard-normal matrix of link errors is drawn per call and shared by all
poses (common random numbers); joint errors, when present, are drawn after it from the same generator.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from rmp.arch import Tolerance
from rmp.arch.rrr3.kernels import pose_terms
from rmp.arch.sigmas import chain_sigmas, joint_sigma
from rmp.errors import InvalidParameter
from rmp.io.tomlvalues import length, one_or_three, triple
from rmp.reliability.constants import check_samples


@dataclass(frozen=True)
class Uncertainty:
    """Independent Gaussian manufacturing errors of a 3RRR; standard deviations in metres.

    - Link lengths l_ij ~ N(nominal, sigma) per chain (Sec. 3: the paper's only error source).
    - ``sigma_base_joint``: each base joint A_i is off by an isotropic (x, y) error, fixed in the base.
    - ``sigma_platform_joint``: each platform joint C_i is off by an isotropic error fixed in the platform;
      it is drawn in the joint's own radial/tangential frame (radial along C_i - X), which for an isotropic
      error has the same distribution as in any frame fixed to the platform.
    Both joint errors are new to rmp (the paper names "only uncertainties in the links" as a limit).
    """

    sigma_l1: tuple[float, float, float] = (0.0006, 0.0006, 0.0006)
    sigma_l2: tuple[float, float, float] = (0.0006, 0.0006, 0.0006)
    sigma_base_joint: float = 0.0
    sigma_platform_joint: float = 0.0

    def __post_init__(self) -> None:
        for name in ("sigma_l1", "sigma_l2"):
            object.__setattr__(self, name, chain_sigmas(name, getattr(self, name)))
        for name in ("sigma_base_joint", "sigma_platform_joint"):
            object.__setattr__(self, name, joint_sigma(name, getattr(self, name)))
        if not any(self.sigma_l1 + self.sigma_l2) and not self.joints:
            raise InvalidParameter("at least one standard deviation must be > 0 (all are 0: nothing is uncertain)")

    @property
    def joints(self) -> bool:
        """True when joint positions are uncertain too (the kernels then take the general path)."""
        return self.sigma_base_joint > 0 or self.sigma_platform_joint > 0

    @property
    def chains_alike(self) -> bool:
        """True when every chain has the same errors (what a symmetric map needs of the error distribution)."""
        return len(set(self.sigma_l1)) == 1 and len(set(self.sigma_l2)) == 1

    def to_dict(self) -> dict:
        """What maps store (joint sigmas absent when zero, so maps made before joint errors existed still match)."""
        d: dict[str, Any] = {"sigma_l1": list(self.sigma_l1), "sigma_l2": list(self.sigma_l2)}
        if self.joints:
            d.update(sigma_base_joint=self.sigma_base_joint, sigma_platform_joint=self.sigma_platform_joint)
        return d

    def values(self) -> dict:
        """Every value, as the robot's content hash covers them."""
        return {
            "sigma_l1": list(self.sigma_l1),
            "sigma_l2": list(self.sigma_l2),
            "sigma_base_joint": self.sigma_base_joint,
            "sigma_platform_joint": self.sigma_platform_joint,
        }

    def tolerances(self) -> tuple[Tolerance, ...]:
        """The eight tolerance parameters: each link of each chain (columns 0-5 of `draw_normals`), then the base
        and the platform joints (columns 6-11 and 12-17, present when the joints are uncertain)."""
        links = tuple(
            Tolerance(f"{key}[{i + 1}]", key, s, (3 * c + i,))
            for c, key in enumerate(("sigma_l1", "sigma_l2"))
            for i, s in enumerate(getattr(self, key))
        )
        return links + (
            Tolerance("sigma_base_joint", "sigma_base_joint", self.sigma_base_joint, tuple(range(6, 12))),
            Tolerance("sigma_platform_joint", "sigma_platform_joint", self.sigma_platform_joint, tuple(range(12, 18))),
        )

    def scaled(self, factors) -> Uncertainty:
        """Every sigma times `factors` (a number), or parameter j's times factors[j] (`tolerances()` order)."""
        f = np.broadcast_to(np.asarray(factors, float), (8,))
        return Uncertainty(
            tuple(f[:3] * self.sigma_l1),
            tuple(f[3:6] * self.sigma_l2),
            float(f[6] * self.sigma_base_joint),
            float(f[7] * self.sigma_platform_joint),
        )


LinkUncertainty = Uncertainty  # the name before joint errors existed
PAPER_UNCERTAINTY = Uncertainty()


def sample_links(m, u: Uncertainty, n_samples: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Seeded link-length samples l1, l2, each (S, 3) [m]."""
    z = np.random.default_rng(seed).standard_normal((check_samples(n_samples), 6))
    return (np.asarray(m.l1) + np.asarray(u.sigma_l1) * z[:, :3], np.asarray(m.l2) + np.asarray(u.sigma_l2) * z[:, 3:])


@dataclass(frozen=True)
class Samples:
    """One seeded draw of S manufactured robots: link lengths l1, l2 (S, 3) [m] and, when the joints are
    uncertain, base-joint errors d_a (S, 3, 2) [m] (world x, y) and platform-joint errors d_c (S, 3, 2) [m]
    (radial, tangential in each joint's frame); None when they are all zero."""

    l1: np.ndarray
    l2: np.ndarray
    d_a: np.ndarray | None = None
    d_c: np.ndarray | None = None

    def __len__(self) -> int:
        return self.l1.shape[0]


def draw_normals(u: Uncertainty, n_samples: int, seed: int) -> np.ndarray:
    """The seeded standard normals of `sample_robots`, (S, 6) or with joint errors (S, 18): the link columns are
    drawn first, exactly as `sample_links` does, so a model without joint errors gives the very same samples as
    before joint errors existed; then the 12 joint coordinates (base x, y per joint, platform radial, tangential)."""
    rng = np.random.default_rng(seed)
    z = rng.standard_normal((check_samples(n_samples), 6))
    if not u.joints:
        return z
    return np.concatenate([z, rng.standard_normal((n_samples, 12))], axis=1)


def robots_from_normals(m, u: Uncertainty, z: np.ndarray) -> Samples:
    """The robots of standard normals z (S, 6 or 18) at the standard deviations of u."""
    l1 = np.asarray(m.l1) + np.asarray(u.sigma_l1) * z[:, :3]
    l2 = np.asarray(m.l2) + np.asarray(u.sigma_l2) * z[:, 3:6]
    if not u.joints:
        return Samples(l1, l2)
    if z.shape[1] < 18:
        raise InvalidParameter("these normals were drawn without joint errors; draw them with a model that has them")
    return Samples(
        l1,
        l2,
        u.sigma_base_joint * z[:, 6:12].reshape(-1, 3, 2),
        u.sigma_platform_joint * z[:, 12:18].reshape(-1, 3, 2),
    )


def sample_robots(m, u: Uncertainty, n_samples: int, seed: int) -> Samples:
    """Seeded robot samples: `robots_from_normals` of `draw_normals` (common random numbers across models)."""
    return robots_from_normals(m, u, draw_normals(u, n_samples, seed))


KEYS = frozenset({"sigma_l1", "sigma_l2", "sigma_base_joint", "sigma_platform_joint"})


def uncertainty_from_table(t: dict[str, Any], where: Callable[[str], str]) -> Uncertainty:
    """The [uncertainty] table of a robot file (defaults: the paper's); `where(key)` names a key in messages."""
    sig: dict[str, Any] = {}  # a triple per link, a number per joint
    for key in ("sigma_l1", "sigma_l2"):
        sig[key] = one_or_three(where(key), t.get(key, 0.0006), length)
    for key in ("sigma_base_joint", "sigma_platform_joint"):
        sig[key] = length(where(key), t.get(key, 0.0))
    for key, v in sig.items():
        if min(np.atleast_1d(v)) < 0:
            raise InvalidParameter(f"{where(key)} must be >= 0 [m], got {v}")
    return Uncertainty(**sig)


def uncertainty_toml(u: Uncertainty) -> list[str]:
    """The [uncertainty] lines of a robot file (round-trip through `uncertainty_from_table`)."""
    fmt = lambda v: repr(float(v))  # noqa: E731
    return [
        "[uncertainty]",
        f"sigma_l1 = {triple(u.sigma_l1)}",
        f"sigma_l2 = {triple(u.sigma_l2)}",
        f"sigma_base_joint = {fmt(u.sigma_base_joint)}",
        f"sigma_platform_joint = {fmt(u.sigma_platform_joint)}",
    ]


# -- standard-normal space (what the rare-event estimators move in) -----------------------------------
def normal_dim(u: Uncertainty) -> int:
    """d, the number of independent standard normals behind one robot: 6 links, plus 12 joint coordinates."""
    return 18 if u.joints else 6


def reach_slack(m, poses: np.ndarray, smp: Samples) -> np.ndarray:
    """(N, S) [m]: how far every chain of each drawn robot is from not closing at each pose,
    min_i min(l1 + l2 - |d_i|, |d_i| - |l1 - l2|) with d_i = C_i - A_i (joint errors included); < 0: it cannot."""
    t = pose_terms(m, np.asarray(poses, float).reshape(-1, 3))  # (N, 3, 6): dx, dy, |d|^2, 1/|d|, cos, sin
    dx, dy = t[:, None, :, 0], t[:, None, :, 1]  # (N, 1, 3)
    if smp.d_a is not None:
        assert smp.d_c is not None  # both drawn, or neither
        ca, sa = t[:, None, :, 4], t[:, None, :, 5]
        dcr, dct = smp.d_c[None, :, :, 0], smp.d_c[None, :, :, 1]  # (1, S, 3)
        dx = dx + dcr * ca - dct * sa - smp.d_a[None, :, :, 0]
        dy = dy + dcr * sa + dct * ca - smp.d_a[None, :, :, 1]
    d = np.hypot(dx, dy)  # (N, S or 1, 3)
    s = np.minimum(smp.l1 + smp.l2 - d, d - np.abs(smp.l1 - smp.l2))  # (N, S, 3)
    return s.min(axis=-1)
