"""Failure probabilities under link-length uncertainty (Sec. 2.1-2.2, eqs. 1-5, 27).

Failure modes for a pose X whose nominal ICN(X) > CICN (Sec. 2.1):
- ICN failure: 0 < ICN_e(X) <= CICN;
- workspace failure: ICN_e(X) = 0, which includes "a chain cannot close its loop".

Random numbers: one seeded (S, 6) standard-normal matrix is drawn per call and shared by all
poses (common random numbers). A pose's estimate therefore does not depend on which other
poses are in the batch or how a map is chunked, and maps come out smooth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from scipy.special import ndtr

from rmp.constants import PAPER_CICN, DEFAULT_SAMPLES
from rmp.errors import InvalidParameter
from rmp.arch import Geometry, arch_of, icn
from rmp.poses import as_poses

Method = Literal["count", "gaussian"]
Backend = Literal["auto", "numba", "torch"]


@dataclass(frozen=True)
class Uncertainty:
    """Independent Gaussian manufacturing errors; standard deviations in metres.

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
            v = getattr(self, name)
            v = (float(v),) * 3 if isinstance(v, (int, float)) else tuple(float(x) for x in v)
            if len(v) != 3 or not all(math.isfinite(x) and x >= 0 for x in v):
                raise InvalidParameter(f"{name} must be 3 finite values >= 0 [m], got {v}")
            object.__setattr__(self, name, v)
        for name in ("sigma_base_joint", "sigma_platform_joint"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v >= 0):
                raise InvalidParameter(f"{name} must be a finite value >= 0 [m], got {v}")
            object.__setattr__(self, name, v)
        if not any(self.sigma_l1 + self.sigma_l2) and not self.joints:
            raise InvalidParameter("at least one standard deviation must be > 0 (all are 0: nothing is uncertain)")

    @property
    def joints(self) -> bool:
        """True when joint positions are uncertain too (the kernels then take the general path)."""
        return self.sigma_base_joint > 0 or self.sigma_platform_joint > 0

    def to_dict(self) -> dict:
        d = {"sigma_l1": list(self.sigma_l1), "sigma_l2": list(self.sigma_l2)}
        if self.joints:  # absent when zero, so maps made before joint errors existed still match
            d.update(sigma_base_joint=self.sigma_base_joint, sigma_platform_joint=self.sigma_platform_joint)
        return d


LinkUncertainty = Uncertainty  # the name before joint errors existed
PAPER_UNCERTAINTY = Uncertainty()


def check_cicn(cicn: float, name: str = "CICN") -> float:
    cicn = float(cicn)
    if not (0.0 < cicn < 1.0):
        raise InvalidParameter(f"{name} must lie in (0, 1), got {cicn}")
    return cicn


MAX_SAMPLES = 10_000_000  # n_s: the sample matrix and its per-sample constants take ~1.2 GB at this size
MAX_EVALUATIONS = 5e10  # poses x samples: about 20 minutes of the engine on this 2-core machine


def check_samples(n_samples: int) -> int:
    if int(n_samples) != n_samples or not 2 <= n_samples <= MAX_SAMPLES:
        raise InvalidParameter(f"number of samples must be an integer in [2, {MAX_SAMPLES:,}], got {n_samples}")
    return int(n_samples)


def check_workload(n_poses: int, n_samples: int, what: str = "Monte Carlo") -> None:
    """Refuse poses x samples beyond MAX_EVALUATIONS (no silent hour-long runs)."""
    if n_poses * n_samples > MAX_EVALUATIONS:
        raise InvalidParameter(f"{what} of {n_poses:,} poses x {n_samples:,} samples = {n_poses * n_samples:.3g} ICN "
                               f"evaluations exceeds {MAX_EVALUATIONS:.0e} (about 20 minutes here); use fewer")


def sample_links(m: Geometry, u: Uncertainty, n_samples: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Seeded link-length samples l1, l2, each (S, 3) [m]."""
    z = np.random.default_rng(seed).standard_normal((check_samples(n_samples), 6))
    return (np.asarray(m.l1) + np.asarray(u.sigma_l1) * z[:, :3],
            np.asarray(m.l2) + np.asarray(u.sigma_l2) * z[:, 3:])


@dataclass(frozen=True)
class Samples:
    """One seeded draw of S manufactured robots: link lengths l1, l2 (S, 3) [m] and, when the joints are
    uncertain, base-joint errors d_a (S, 3, 2) [m] (world x, y) and platform-joint errors d_c (S, 3, 2) [m]
    (radial, tangential in each joint's frame); None when they are all zero."""

    l1: np.ndarray
    l2: np.ndarray
    d_a: np.ndarray | None = None
    d_c: np.ndarray | None = None


def sample_robots(m: Geometry, u: Uncertainty, n_samples: int, seed: int) -> Samples:
    """Seeded robot samples. The link columns are drawn first, exactly as `sample_links` does, so a model
    without joint errors gives the very same samples as before joint errors existed."""
    rng = np.random.default_rng(seed)
    z = rng.standard_normal((check_samples(n_samples), 6))
    l1 = np.asarray(m.l1) + np.asarray(u.sigma_l1) * z[:, :3]
    l2 = np.asarray(m.l2) + np.asarray(u.sigma_l2) * z[:, 3:]
    if not u.joints:
        return Samples(l1, l2)
    w = rng.standard_normal((n_samples, 12))
    return Samples(l1, l2, u.sigma_base_joint * w[:, :6].reshape(-1, 3, 2),
                   u.sigma_platform_joint * w[:, 6:].reshape(-1, 3, 2))


@dataclass(frozen=True)
class FailureEstimate:
    """Monte Carlo failure probabilities for N poses; every field is an (N,) array.

    p_f_count (eq. 3) and p_f_gaussian (eqs. 5, 27) are the raw estimates; p_f is the chosen
    method with eq. (6) applied (1 where the nominal ICN <= CICN).
    """

    poses: np.ndarray
    in_workspace: np.ndarray
    icn: np.ndarray
    p_ws: np.ndarray
    p_icn: np.ndarray
    p_f_count: np.ndarray
    p_f_gaussian: np.ndarray
    p_f: np.ndarray
    se_count: np.ndarray
    icn_mean: np.ndarray
    icn_std: np.ndarray
    cicn: float
    n_samples: int
    seed: int
    method: Method = "count"
    extra: dict = field(default_factory=dict, repr=False)

    def rows(self) -> list[dict]:
        """One plain dict per pose (the keys of `rmp evaluate --json`)."""
        keys = ("in_workspace", "icn", "p_ws", "p_icn", "p_f", "p_f_count", "p_f_gaussian", "icn_mean", "icn_std")
        out = []
        for i, (x, y, a) in enumerate(self.poses.tolist()):
            row = {"x": x, "y": y, "alpha": a}
            for k in keys:
                v = getattr(self, k)[i]
                row[k] = bool(v) if k == "in_workspace" else float(v)
            out.append(row)
        return out


def gaussian_p_icn(mu: np.ndarray, sigma: np.ndarray, cicn: float) -> np.ndarray:
    """Integral of N(mu, sigma) over (0, CICN] (eqs. 4, 27)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        out = ndtr((cicn - mu) / sigma) - ndtr(-mu / sigma)
    return np.where(sigma > 0, out, ((mu > 0) & (mu <= cicn)).astype(float))


def apply_eq6(p_f: np.ndarray, nominal_icn: np.ndarray, threshold: "float | np.ndarray") -> np.ndarray:
    """P_bar_F (eq. 6, or eq. 7 with threshold = Reliable CICN): 1 where ICN <= threshold."""
    return np.where(nominal_icn > threshold, p_f, 1.0)


def _stats_torch(m: Geometry, poses: np.ndarray, l1: np.ndarray, l2: np.ndarray, cicn: float,
                 shift: np.ndarray, device: str, chunk: int = 2_000_000) -> np.ndarray:
    import torch

    icn_samples_torch = arch_of(m).icn_samples_torch
    if icn_samples_torch is None:
        raise InvalidParameter(f"the {arch_of(m).name} has no torch backend; use --backend numba")
    L1 = torch.as_tensor(l1, dtype=torch.float64, device=device)
    L2 = torch.as_tensor(l2, dtype=torch.float64, device=device)
    per = max(1, chunk // L1.shape[0])
    out = np.empty((poses.shape[0], 5))
    for a in range(0, poses.shape[0], per):
        v = icn_samples_torch(m, poses[a:a + per], L1, L2, device=device)
        sh = torch.as_tensor(shift[a:a + per], dtype=torch.float64, device=device)[:, None]
        nz = v > 0
        dv = torch.where(nz, v - sh, torch.zeros_like(v))
        out[a:a + per] = torch.stack([(~nz).sum(1).double(), (nz & (v <= cicn)).sum(1).double(),
                                      nz.sum(1).double(), dv.sum(1), (dv * dv).sum(1)], 1).cpu().numpy()
    return out


def resolve_backend(backend: Backend = "auto") -> tuple[str, str]:
    """(backend, device): 'auto' picks torch on CUDA when a GPU is present, else numba on the CPU."""
    if backend == "numba":
        return "numba", "cpu"
    try:
        import torch

        cuda = torch.cuda.is_available()
    except ImportError:  # pragma: no cover - torch is a dependency
        cuda = False
    if backend == "torch":
        return "torch", "cuda" if cuda else "cpu"
    if backend != "auto":
        raise InvalidParameter(f"backend must be auto, numba or torch, got {backend!r}")
    return ("torch", "cuda") if cuda else ("numba", "cpu")


def monte_carlo(m: Geometry, poses: np.ndarray, *, uncertainty: Uncertainty = PAPER_UNCERTAINTY,
                n_samples: int = DEFAULT_SAMPLES, cicn: float = PAPER_CICN, seed: int = 0, method: Method = "count",
                backend: Backend = "auto") -> FailureEstimate:
    """Monte Carlo failure probabilities of N poses (N, 3) (eqs. 1-5, 27).

    Args:
        n_samples: n_s, samples per pose (the same samples for every pose).
        cicn: critical ICN of the failure modes.
        method: which estimate goes into `p_f` ("count": eq. 3, "gaussian": eq. 5).
        backend: "numba" (CPU), "torch" (CUDA if present) or "auto".
    """
    poses = as_poses(poses)
    cicn = check_cicn(cicn)
    if method not in ("count", "gaussian"):
        raise InvalidParameter(f"method must be count or gaussian, got {method!r}")
    smp = sample_robots(m, uncertainty, n_samples, seed)
    nominal = icn(m, poses)
    inside = nominal > 0
    which, device = resolve_backend(backend)
    if which == "torch" and smp.d_a is not None:
        if backend == "torch":
            raise InvalidParameter("the torch backend has no joint-position errors yet; use --backend numba")
        which = "numba"
    if which == "numba":
        st = arch_of(m).icn_stats(m, poses, smp, cicn, nominal)
    else:
        st = _stats_torch(m, poses, smp.l1, smp.l2, cicn, nominal, device)
    n = float(n_samples)
    n_zero, n_low, n_nz, s1, s2 = st.T
    p_ws = n_zero / n  # eq. (1)
    p_icn = n_low / n  # eq. (2)
    p_f_count = p_ws + p_icn  # eq. (3)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_dev = np.where(n_nz > 0, s1 / np.maximum(n_nz, 1), 0.0)
        var = np.where(n_nz > 1, (s2 - n_nz * mean_dev**2) / np.maximum(n_nz - 1, 1), 0.0)
    mu = np.where(n_nz > 0, nominal + mean_dev, 0.0)
    sd = np.sqrt(np.maximum(var, 0.0))
    p_f_gauss = np.where(n_nz > 1, p_ws + (1 - p_ws) * gaussian_p_icn(mu, sd, cicn), 1.0)  # eqs. (5), (27)
    raw = p_f_count if method == "count" else p_f_gauss
    return FailureEstimate(
        poses=poses, in_workspace=inside, icn=nominal, p_ws=p_ws, p_icn=p_icn, p_f_count=p_f_count,
        p_f_gaussian=p_f_gauss, p_f=apply_eq6(raw, nominal, cicn),
        se_count=np.sqrt(p_f_count * (1 - p_f_count) / n), icn_mean=mu, icn_std=sd,
        cicn=cicn, n_samples=int(n_samples), seed=int(seed), method=method)


def icn_samples(m: Geometry, poses: np.ndarray, *, uncertainty: Uncertainty = PAPER_UNCERTAINTY,
                n_samples: int = DEFAULT_SAMPLES, seed: int = 0) -> np.ndarray:
    """The raw ICN_e samples, (N, S): for histograms and checks (joint errors included)."""
    return arch_of(m).icn_samples(m, as_poses(poses), sample_robots(m, uncertainty, n_samples, seed))
