"""Accuracy of P_F estimators against direct Monte Carlo at random poses that are not grid nodes.

The poses are stratified so that most lie where planning decisions are made: the thin band
just above the CICN contour (CICN < ICN <= CICN + 0.01) and the workspace edge (closed-form
P_WS in (1e-4, 0.9999)); the rest are uniform over the usable workspace (ICN > CICN).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from rmp.arch import Geometry, arch_of, icn, uncertainty_of
from rmp.errors import InvalidParameter
from rmp.reliability.constants import DEFAULT_SAMPLES, PAPER_CICN
from rmp.reliability.monte_carlo import monte_carlo_of

STRATA = ("cicn_band", "workspace_edge", "usable")


def stratified_poses(
    m: Geometry,
    *,
    cicn: float = PAPER_CICN,
    counts: tuple[int, int, int] = (300, 150, 100),
    alpha_range: tuple[float, float] = (-np.pi / 6, np.pi / 6),
    seed: int = 1,
    uncertainty=None,
    alphas: Sequence[float] | None = None,
    alpha_margin: float | None = None,
    xy_half: float = 0.3,
    max_rounds: int = 50,
) -> tuple[np.ndarray, np.ndarray]:
    """Poses (N, 3) and their stratum index (N,) (0: CICN band, 1: workspace edge, 2: usable).

    alpha [rad]: uniform in `alpha_range` (default); with `alphas` only, drawn uniformly from that set (e.g. a
    map's grid alphas; `alpha_range` is then unused); with `alphas` and `alpha_margin` [rad], uniform in
    `alpha_range` but at least `alpha_margin` from every value of `alphas` (off-grid). The third coordinate is the
    architecture's (a Delta's z [m]: give its range as `alpha_range`). x, y [m]: uniform in [-xy_half, xy_half].
    After `max_rounds` draws of 20,000 poses a stratum still short keeps what it has (the workspace edge is empty
    where the ICN falls below the CICN before it, as for a Delta); InvalidParameter when no pose is usable.
    """
    if alpha_margin is not None and (alphas is None or not alpha_margin >= 0):
        raise InvalidParameter(f"alpha_margin needs alphas and must be >= 0, got {alpha_margin}")
    grid = None if alphas is None else np.asarray(alphas, float).ravel()
    if grid is not None and (grid.size == 0 or not np.isfinite(grid).all()):
        raise InvalidParameter("alphas must be a non-empty set of finite angles [rad]")
    uncertainty = uncertainty_of(m, uncertainty)
    rng = np.random.default_rng(seed)
    want = list(counts)
    got: list[list[np.ndarray]] = [[], [], []]
    rounds = 0
    while any(sum(len(g) for g in got[s]) < want[s] for s in range(3)):
        rounds += 1
        if rounds > max_rounds:  # a stratum that may not exist (a Delta's ICN falls to 0 at its workspace edge)
            want = [min(want[s], sum(len(g) for g in got[s])) for s in range(3)]
            if want[2] == 0:
                raise InvalidParameter(
                    f"no usable pose (ICN > CICN {cicn:g}) within x, y in [{-xy_half:g}, {xy_half:g}] m and the "
                    f"third coordinate in [{alpha_range[0]:.4g}, {alpha_range[1]:.4g}]"
                )
            break
        p = np.column_stack(
            [
                rng.uniform(-xy_half, xy_half, 20000),
                rng.uniform(-xy_half, xy_half, 20000),
                rng.uniform(*alpha_range, 20000)
                if grid is None or alpha_margin is not None
                else rng.choice(grid, 20000),
            ]
        )
        if alpha_margin is not None and grid is not None:  # off-grid: drop poses within the margin of a set alpha
            p = p[np.abs(p[:, 2, None] - grid[None, :]).min(axis=1) >= alpha_margin]
            if not len(p):
                raise InvalidParameter(f"alpha_margin {alpha_margin} rad leaves no alpha in {alpha_range}")
        v = icn(m, p)
        pws = arch_of(m).p_ws(m, uncertainty, p)
        masks = [(v > cicn) & (v <= cicn + 0.01), (v > cicn) & (pws > 1e-4) & (pws < 0.9999), v > cicn]
        for s in range(3):
            have = sum(len(g) for g in got[s])
            got[s].append(p[masks[s]][: max(want[s] - have, 0)])
    poses = np.concatenate([np.concatenate(g) for g in got])
    strata = np.concatenate([np.full(want[s], s) for s in range(3)])
    return poses, strata


def compare(
    estimators: dict,
    m: Geometry,
    poses: np.ndarray,
    strata: np.ndarray,
    *,
    uncertainty: object,
    cicn: float,
    n_samples: int = DEFAULT_SAMPLES,
    seed: int = 7,
) -> dict:
    """MAE and max |error| of each estimator's raw P_F against count Monte Carlo, overall and per stratum
    (None for a stratum without poses)."""
    truth = monte_carlo_of(m, poses, n_samples=n_samples, seed=seed, cicn=cicn, uncertainty=uncertainty).p_f_count
    out: dict[str, dict[str, Any]] = {}
    for name, est in estimators.items():
        err = np.abs(est.p_f(poses) - truth)
        row: dict[str, float | None] = {"mae": float(err.mean()), "max_abs": float(err.max())}
        for s, label in enumerate(STRATA):
            e = err[strata == s]  # an empty stratum (none found): None
            row[f"mae_{label}"] = float(e.mean()) if len(e) else None
            row[f"max_{label}"] = float(e.max()) if len(e) else None
        out[name] = row
    out["_setup"] = {
        "n_poses": int(len(poses)),
        "per_stratum": [int((strata == s).sum()) for s in range(3)],
        "strata": list(STRATA),
        "mc_samples": n_samples,
        "mc_seed": seed,
    }
    return out
