"""Failure probabilities under manufacturing uncertainty (Sec. 2.1-2.2, eqs. 1-5, 27).

Failure modes for a pose X whose nominal ICN(X) > CICN (Sec. 2.1):
- ICN failure: 0 < ICN_e(X) <= CICN;
- workspace failure: ICN_e(X) = 0, which includes "a chain cannot close its loop".

The uncertainty model is the architecture's (`Architecture.default_uncertainty`, `sample_robots`): one
seeded draw of manufactured robots per call, shared by all poses (common random numbers). A pose's
estimate therefore does not depend on which other poses are in the batch or how a map is chunked, and
maps come out smooth.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.special import ndtr

from rmp.arch import Geometry, arch_of, icn, uncertainty_of
from rmp.arch.poses import as_poses
from rmp.errors import InvalidParameter
from rmp.io.robot import Robot, refuse_unknown, robot_of_call
from rmp.reliability.constants import DEFAULT_SAMPLES, check_cicn
from rmp.reliability.intervals import ci95_or_one

if TYPE_CHECKING:
    import torch

Method = Literal["count", "gaussian"]
Backend = Literal["auto", "numba", "torch"]


MAX_EVALUATIONS = 5e10  # poses x samples: about 20 minutes of the engine on this 2-core machine


def check_workload(n_poses: int, n_samples: int, what: str = "Monte Carlo") -> None:
    """Refuse poses x samples beyond MAX_EVALUATIONS (no silent hour-long runs)."""
    if n_poses * n_samples > MAX_EVALUATIONS:
        raise InvalidParameter(
            f"{what} of {n_poses:,} poses x {n_samples:,} samples = {n_poses * n_samples:.3g} ICN "
            f"evaluations exceeds {MAX_EVALUATIONS:.0e} (about 20 minutes here); use fewer"
        )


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
    robot: dict | None = None  # the robot's {"name", "hash"} (`Robot.to_dict`), when made by `monte_carlo`
    third: str = "alpha"  # the name of the poses' third coordinate (`Architecture.third`: "z" for a Delta)

    @property
    def p_f_ci95(self) -> np.ndarray:
        """(N, 2) exact binomial (Clopper-Pearson) 95 % interval of the count `p_f_count`; [1, 1] where eq. (6)
        set P_F to 1 (nominal ICN <= CICN)."""
        return np.array(ci95_or_one(self.p_f_count, self.n_samples, ~(self.icn > self.cicn)), dtype=float)

    def to_dict(self) -> dict:
        """What `rmp evaluate --json` writes: the robot, the settings and one row per pose."""
        rows = self.rows()
        for r, iv in zip(rows, self.p_f_ci95.tolist()):
            r["p_f_count_ci95"] = iv
            r["p_f_ci95"] = iv if self.method == "count" else None
        return {
            "robot": self.robot,
            "cicn": self.cicn,
            "n_samples": self.n_samples,
            "seed": self.seed,
            "method": self.method,
            "poses": rows,
        }

    def rows(self) -> list[dict]:
        """One plain dict per pose (the keys of `rmp evaluate --json`)."""
        keys = ("in_workspace", "icn", "p_ws", "p_icn", "p_f", "p_f_count", "p_f_gaussian", "icn_mean", "icn_std")
        out = []
        for i, (x, y, a) in enumerate(self.poses.tolist()):
            row = {"x": x, "y": y, self.third: a}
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


def apply_eq6(p_f: np.ndarray, nominal_icn: np.ndarray, threshold: float | np.ndarray) -> np.ndarray:
    """P_bar_F (eq. 6, or eq. 7 with threshold = Reliable CICN): 1 where ICN <= threshold."""
    return np.where(nominal_icn > threshold, p_f, 1.0)


def _stats_torch(
    m: Geometry,
    poses: np.ndarray,
    prepared: tuple[torch.Tensor, ...],
    cicn: float,
    shift: np.ndarray,
    device: str,
    chunk: int = 2_000_000,
) -> np.ndarray:
    """`Architecture.icn_stats` as torch ops; prepared: the samples as the architecture's tensors."""
    import torch

    icn_samples_torch = arch_of(m).icn_samples_torch
    assert icn_samples_torch is not None  # monte_carlo_of chose torch only where there is one
    per = max(1, chunk // prepared[0].shape[0])
    out = np.empty((poses.shape[0], 5))
    for a in range(0, poses.shape[0], per):
        v = icn_samples_torch(m, poses[a : a + per], *prepared, device=device)
        sh = torch.as_tensor(shift[a : a + per], dtype=torch.float64, device=device)[:, None]
        nz = v > 0
        dv = torch.where(nz, v - sh, torch.zeros_like(v))
        out[a : a + per] = (
            torch.stack(
                [
                    (~nz).sum(1).double(),
                    (nz & (v <= cicn)).sum(1).double(),
                    nz.sum(1).double(),
                    dv.sum(1),
                    (dv * dv).sum(1),
                ],
                1,
            )
            .cpu()
            .numpy()
        )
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


def monte_carlo(
    robot: Robot,
    poses: ArrayLike,
    *,
    samples: int = DEFAULT_SAMPLES,
    seed: int = 0,
    method: Method = "count",
    backend: Backend = "auto",
    cicn: float | None = None,
    **legacy: Any,
) -> FailureEstimate:
    """Monte Carlo failure probabilities of N poses for a robot (eqs. 1-5, 27; `rmp evaluate`).

    One seeded draw of `samples` manufactured robots (the robot's uncertainty model) is shared by every pose.

    Args:
        robot: the robot (`rmp.load_robot`): its geometry, uncertainty model and CICN.
        poses: (N, 3) or (3,) [m, m, rad].
        samples: n_s, robots drawn (the same for every pose).
        seed: the draw's seed; the same seed gives the same answer.
        method: which estimate goes into `p_f` ("count": eq. 3, "gaussian": eq. 5).
        backend: "numba" (CPU), "torch" (CUDA if present) or "auto".
        cicn: an explicit CICN instead of the robot's.

    Returns:
        `FailureEstimate`: (N,) arrays; `p_f_ci95` the exact 95 % intervals of the count, `to_dict()` the JSON
        of `rmp evaluate --json`.
    """
    robot, cicn = robot_of_call(robot, "monte_carlo", "monte_carlo(robot, poses, samples=...)", legacy, cicn)
    n = legacy.pop("n_samples", None)
    refuse_unknown("monte_carlo", legacy)
    est = monte_carlo_of(
        robot.manipulator,
        poses,
        uncertainty=robot.uncertainty,
        cicn=robot.cicn if cicn is None else cicn,
        n_samples=samples if n is None else n,
        seed=seed,
        method=method,
        backend=backend,
    )
    return replace(est, robot=robot.to_dict())


def monte_carlo_of(
    m: Geometry,
    poses: ArrayLike,
    *,
    uncertainty: object,
    cicn: float,
    n_samples: int = DEFAULT_SAMPLES,
    seed: int = 0,
    method: Method = "count",
    backend: Backend = "auto",
) -> FailureEstimate:
    """`monte_carlo` on a robot's parts (the engine below the public call): geometry `m`, its architecture's
    `uncertainty` model and `cicn`, each given (no default stands in for a robot's own value)."""
    if uncertainty is None:
        raise InvalidParameter("monte_carlo_of needs the robot's uncertainty model (pass the robot to monte_carlo)")
    poses = as_poses(poses)
    cicn = check_cicn(cicn)
    if method not in ("count", "gaussian"):
        raise InvalidParameter(f"method must be count or gaussian, got {method!r}")
    a = arch_of(m)
    smp = a.sample_robots(m, uncertainty_of(m, uncertainty), n_samples, seed)
    nominal = icn(m, poses)
    inside = nominal > 0
    which, device = resolve_backend(backend)
    prepared = None
    if which == "torch":
        if a.icn_samples_torch is None or a.torch_samples is None:
            if backend == "torch":
                raise InvalidParameter(f"the {a.name} has no torch backend; use --backend numba")
            which = "numba"
        else:
            prepared = a.torch_samples(smp, device)
            if prepared is None:
                if backend == "torch":
                    raise InvalidParameter("the torch backend has no joint-position errors yet; use --backend numba")
                which = "numba"
    if which == "numba":
        st = a.icn_stats(m, poses, smp, cicn, nominal)
    else:
        assert prepared is not None  # set above wherever torch stayed the backend
        st = _stats_torch(m, poses, prepared, cicn, nominal, device)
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
        poses=poses,
        in_workspace=inside,
        icn=nominal,
        p_ws=p_ws,
        p_icn=p_icn,
        p_f_count=p_f_count,
        p_f_gaussian=p_f_gauss,
        p_f=apply_eq6(raw, nominal, cicn),
        se_count=np.sqrt(p_f_count * (1 - p_f_count) / n),
        icn_mean=mu,
        icn_std=sd,
        cicn=cicn,
        n_samples=int(n_samples),
        seed=int(seed),
        method=method,
        third=a.third.name,
    )


def icn_samples(robot: Robot, poses: ArrayLike, *, samples: int = DEFAULT_SAMPLES, seed: int = 0) -> np.ndarray:
    """The raw ICN_e samples of the robot's drawn copies, (N, samples): for histograms and checks."""
    m, a = robot.manipulator, robot.arch
    return a.icn_samples(m, as_poses(poses), a.sample_robots(m, robot.uncertainty, samples, seed))
