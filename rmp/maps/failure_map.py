"""Failure and conditioning maps over the workspace (Sec. 2.2.3, Fig. 1, Fig. 5).

A map holds, for each orientation alpha and each node of a hexagonal lattice of spacing r_s
(see `rmp.maps.lattice`), the nominal ICN and the Monte Carlo results. When the robot and its error
distribution have a rotational symmetry that the lattice shares (`rmp.maps.symmetry`: the paper's 3RRR is
three-fold, Sec. 3), Monte Carlo runs only for one node per orbit and the others get copies, so the map
is exactly symmetric; otherwise every node is estimated. Maps are saved as ``.npz`` (numpy opens them without rmp) with
a JSON ``meta`` entry that records everything that made them.
"""

from __future__ import annotations

import contextlib
import json
import os
import secrets
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rmp.arch import DEFAULT_NAME, Geometry, arch_of, architecture, icn, reach_radius, uncertainty_of
from rmp.arch.poses import PoseCoordinate, fmt_coordinate, fmt_span
from rmp.errors import AssetError, InvalidParameter, NoUsableWorkspace
from rmp.maps.lattice import hex_lattice, lattice_xy, orbit_representatives, triangles
from rmp.maps.symmetry import rotation_order
from rmp.reliability.constants import DEFAULT_SAMPLES, PAPER_CICN, check_cicn, check_samples
from rmp.reliability.monte_carlo import apply_eq6, monte_carlo_of

PAPER_ALPHAS = (-np.pi / 6, -np.pi / 12, 0.0, np.pi / 12, np.pi / 6)
FIELDS = ("p_ws", "p_icn", "p_f_count", "p_f_gaussian", "icn_mean", "icn_std")


@dataclass
class FailureMap:
    """Maps for several alpha on one lattice; per-cell arrays are (n_alpha, M). For a robot whose third pose coordinate
    is not alpha (the Delta: z [m]), `alphas` holds the slices' values of that coordinate.

    Attributes:
        ij: lattice indices (M, 2); xy: positions (M, 2) [m]; alphas: (n_alpha,) [rad].
        in_workspace, icn: nominal workspace membership and ICN (eq. 26).
        p_ws, p_icn, p_f_count, p_f_gaussian, icn_mean, icn_std: Monte Carlo results (0 outside).
        n_samples: samples per cell (0 where no Monte Carlo ran, i.e. outside the workspace).
        meta: what made the map (geometry, uncertainty, n_s, seed, CICN, r_s, alphas, version).
    """

    ij: np.ndarray
    xy: np.ndarray
    alphas: np.ndarray
    in_workspace: np.ndarray
    icn: np.ndarray
    p_ws: np.ndarray
    p_icn: np.ndarray
    p_f_count: np.ndarray
    p_f_gaussian: np.ndarray
    icn_mean: np.ndarray
    icn_std: np.ndarray
    n_samples: np.ndarray
    meta: dict = field(default_factory=dict)

    @property
    def cicn(self) -> float:
        return float(self.meta["cicn"])

    @property
    def resolution(self) -> float:
        return float(self.meta["resolution"])

    def p_f(self, method: str = "count", threshold: float | None = None) -> np.ndarray:
        """P_bar_F per cell (eq. 6, or eq. 7 with threshold = Reliable CICN), (n_alpha, M)."""
        raw = self.p_f_count if method == "count" else self.p_f_gaussian
        return apply_eq6(raw, self.icn, self.cicn if threshold is None else threshold)

    @property
    def third(self) -> PoseCoordinate:
        """The pose coordinate the map is sliced at (alpha; a Delta's z), from the architecture that made it."""
        return architecture(str(self.meta.get("architecture", DEFAULT_NAME))).third

    def alpha_index(self, alpha: float) -> int:
        k = int(np.argmin(np.abs(self.alphas - alpha)))
        if abs(self.alphas[k] - alpha) > 1e-9:
            name = self.third.name
            raise InvalidParameter(f"{name} {alpha:.6g} is not in the map (has {np.round(self.alphas, 6).tolist()})")
        return k

    def check_alpha_range(self, alpha: float) -> None:
        """InvalidParameter unless alpha (the slices' coordinate) lies in the map's range (where its Reliable CICN is
        defined)."""
        lo, hi = float(np.min(self.alphas)), float(np.max(self.alphas))
        if not (lo - 1e-9 <= alpha <= hi + 1e-9):
            raise InvalidParameter(
                f"{fmt_coordinate(alpha, self.third)} is outside the map's range {fmt_span(lo, hi, self.third)}"
            )

    def triangles(self) -> np.ndarray:
        """Lattice triangles (T, 3) over all nodes (computed once)."""
        if "_triangles" not in self.__dict__:
            self.__dict__["_triangles"] = triangles(self.ij)
        return self.__dict__["_triangles"]

    def inside_triangles(self, k: int) -> np.ndarray:
        """Lattice triangles (T, 3) whose three nodes are in the workspace at alpha index k."""
        tri = self.triangles()
        return tri[self.in_workspace[k][tri].all(axis=1)]

    def display_field(self, k: int, name: str) -> tuple[np.ndarray, float, float]:
        """What a map figure shows at alpha index k: "failure" (P_bar_F, eq. 6) or "conditioning" (ICN), as
        per-node values (M,) and their colour range (vmin, vmax)."""
        if name == "failure":
            return self.p_f()[k], 0.0, 1.0
        if name == "conditioning":
            v = self.icn[k]
            return v, 0.0, float(v.max())
        raise InvalidParameter(f"map field must be failure or conditioning, got {name!r}")

    def check_matches(self, m: Geometry, u=None) -> None:
        """Raise AssetError if the map was made for another manipulator or uncertainty model (u None: m's default)."""
        want = {"manipulator": m.to_dict(), "uncertainty": uncertainty_of(m, u).to_dict()}
        if self.meta.get("architecture", DEFAULT_NAME) != arch_of(m).name:
            raise AssetError(f"map was made for a {self.meta.get('architecture', '3RRR')}, not a {arch_of(m).name}")
        for key, value in want.items():
            have = self.meta.get(key)
            if have is None or not _close(have, value):
                raise AssetError(f"map was made for {key} {have}, not {value}")

    def save(self, path: str | Path, *, overwrite: bool = False) -> Path:
        path = Path(path)
        if path.exists() and not overwrite:
            raise AssetError(f"{path} exists; pass overwrite=True (CLI: --force) to replace it")
        arrays = {k: getattr(self, k) for k in ("ij", "xy", "alphas", "in_workspace", "icn", *FIELDS, "n_samples")}
        _atomic_savez(path, meta=np.array(json.dumps(self.meta)), **arrays)
        return path


def _close(a, b) -> bool:
    return (
        bool(np.allclose(np.asarray(a, float), np.asarray(b, float), rtol=0, atol=1e-12))
        if not isinstance(a, dict)
        else a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)
    )


def _atomic_savez(path: Path, **arrays) -> None:
    """Compressed arrays into `path`, through a temporary of this process next to it (two writers never share one)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.{os.getpid()}-{secrets.token_hex(4)}.tmp.npz")
    try:
        np.savez_compressed(tmp, **arrays)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def load_map(path: str | Path, manipulator: Geometry | None = None, uncertainty=None) -> FailureMap:
    """Load a map; with `manipulator`, check that it was made for it (AssetError otherwise)."""
    path = Path(path)
    if not path.is_file():
        raise AssetError(f"map file {path} is a folder" if path.is_dir() else f"map file not found: {path}")
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
        meta = json.loads(str(data.pop("meta")))
        fmap = FailureMap(meta=meta, **data)
    except Exception as exc:  # empty (EOFError), truncated (BadZipFile, zlib.error), not ours: one answer
        raise AssetError(f"{path} is not a readable rmp map ({type(exc).__name__}: {exc})") from None
    if manipulator is not None:
        fmap.check_matches(manipulator, uncertainty)
    return fmap


@dataclass(frozen=True)
class MapSpec:
    """What a map is made of (the paper's settings by default)."""

    alphas: tuple[float, ...] = PAPER_ALPHAS
    resolution: float = 0.005
    n_samples: int = DEFAULT_SAMPLES
    seed: int = 0
    cicn: float = PAPER_CICN
    chunk: int = 512

    def __post_init__(self) -> None:
        check_samples(self.n_samples)
        check_cicn(self.cicn)
        if not self.alphas or not all(np.isfinite(self.alphas)):
            raise InvalidParameter(f"alphas must be finite numbers, got {self.alphas}")
        a = np.sort(np.asarray(self.alphas, float))
        if len(a) > 1 and np.diff(a).min() <= 1e-9:  # the map's readers find alphas by value (alpha_index, curve)
            twice = float(a[1:][np.diff(a) <= 1e-9][0])
            raise InvalidParameter(
                f"alphas must be different from each other, got {twice:g} rad twice in "
                f"{[float(x) for x in self.alphas]}"
            )
        if not (self.resolution > 0 and np.isfinite(self.resolution)):
            raise InvalidParameter(f"resolution must be > 0 [m], got {self.resolution}")


def spec_for(m: Geometry, **settings) -> MapSpec:
    """The default `MapSpec` of geometry m's architecture (its slices and lattice spacing: the paper's for the planar
    robots), with `settings` (MapSpec's fields) given by the caller taking precedence; None values are defaults."""
    a = arch_of(m)
    given = {k: v for k, v in settings.items() if v is not None}
    if "alphas" not in given and a.map_slices is not None:
        given["alphas"] = tuple(float(v) for v in a.map_slices(m))
    given.setdefault("resolution", a.map_resolution)
    return MapSpec(**given)


_SYMMETRY_LABEL = {
    1: "none, every node",
    2: "two-fold, orbit representatives",
    3: "three-fold, orbit representatives",
    6: "six-fold, orbit representatives",
}


def _meta(m: Geometry, u, spec: MapSpec) -> dict:
    from rmp import __version__

    arch = {} if arch_of(m).name == DEFAULT_NAME else {"architecture": arch_of(m).name}  # 3RRR maps: as before
    return {
        **arch,
        "manipulator": m.to_dict(),
        "uncertainty": u.to_dict(),
        "n_samples": spec.n_samples,
        "seed": spec.seed,
        "cicn": spec.cicn,
        "resolution": spec.resolution,
        "alphas": [float(a) for a in spec.alphas],
        "lattice": "hex",
        "symmetry": _symmetry_label(m, u),
        "rmp_version": __version__,
        "common_random_numbers": True,
    }


def _symmetry_label(m: Geometry, u) -> str:
    """The meta's symmetry entry. A 3RRR map has always said three-fold (also when it had to estimate every
    node), and keeps saying it so that its meta, and a resumed build's, stay as they were."""
    order = lattice_order(m, u)
    return _SYMMETRY_LABEL[3] if arch_of(m).name == DEFAULT_NAME else _SYMMETRY_LABEL[order]


def lattice_order(m: Geometry, u) -> int:
    """The symmetry order the map uses: the robot's (`rmp.maps.symmetry.rotation_order`) if the hexagonal lattice
    shares it (2, 3 or 6), else 1."""
    order = rotation_order(m, u)
    return order if order in (2, 3, 6) else 1


def mc_chunk(m: Geometry, u, poses: np.ndarray, n_samples: int, cicn: float, seed: int) -> np.ndarray:
    """Monte Carlo of one chunk of poses (K, 3) -> (K, len(FIELDS)); a plain function so Dask can ship it."""
    est = monte_carlo_of(m, poses, uncertainty=u, n_samples=n_samples, cicn=cicn, seed=seed)
    return np.column_stack([getattr(est, f) for f in FIELDS])


def plan_work(m: Geometry, spec: MapSpec, u=None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Lattice, nominal ICN and the work list: returns ij, icn (A, M), reps (M,), work (W, 2) of (alpha k, node).

    Monte Carlo runs once per symmetry orbit when the robot and its error distribution are symmetric
    (`lattice_order`; for the 3RRR: identical chains 120 deg apart, equal sigmas per chain). P_F is then exactly
    symmetric, although a single drawn robot is not (the map estimates the probability, not a draw).
    """
    ij = hex_lattice(spec.resolution, reach_radius(m))
    xy = lattice_xy(ij, spec.resolution)
    alphas = np.asarray(spec.alphas, float)
    poses = np.concatenate([np.column_stack([xy, np.full(len(xy), a)]) for a in alphas])
    nominal = icn(m, poses).reshape(len(alphas), len(xy))
    order = lattice_order(m, u)
    reps = orbit_representatives(ij, order) if order > 1 else np.arange(len(ij))
    is_rep = reps == np.arange(len(ij))
    work = np.argwhere((nominal > 0) & is_rep[None])  # (W, 2): alpha index, node index
    return ij, nominal, reps, work, xy


def check_usable(icn: np.ndarray, alphas, cicn: float) -> None:
    """NoUsableWorkspace unless every alpha has a lattice node with nominal ICN > CICN; icn (n_alpha, M)."""
    empty = [float(a) for a, row in zip(alphas, np.asarray(icn).reshape(len(alphas), -1)) if not (row > cicn).any()]
    if empty:
        where = (
            "at any map alpha"
            if len(empty) == len(alphas)
            else "at alpha " + ", ".join(f"{np.degrees(a):.4g}" for a in empty) + " deg"
        )
        raise NoUsableWorkspace(
            f"the robot has no usable workspace {where}: no pose of the map's lattice has an ICN "
            f"above its CICN {cicn:g} (check the geometry, or lower [failure] cicn)"
        )


def build_map(
    m: Geometry,
    spec: MapSpec = MapSpec(),
    *,
    uncertainty=None,
    partial_path: str | Path | None = None,
    client=None,
    progress: Callable[[int, int], None] | None = None,
) -> FailureMap:
    """Build failure and conditioning maps (Fig. 1) for every alpha of `spec`.

    Args:
        partial_path: where finished chunks are saved as the build goes; a build started again
            with the same path and settings resumes from it. Removed when the build completes.
        client: a ``dask.distributed.Client``; chunks then run on its workers. None: in-process.
        progress: called with (cells done, cells total) after each chunk.
    """
    uncertainty = uncertainty_of(m, uncertainty)
    ij, nominal, reps, work, xy = plan_work(m, spec, uncertainty)
    check_usable(nominal, spec.alphas, spec.cicn)  # before any Monte Carlo
    meta = _meta(m, uncertainty, spec)
    alphas = np.asarray(spec.alphas, float)
    results = np.zeros((len(work), len(FIELDS)))
    done = np.zeros(len(work), bool)
    partial_path = Path(partial_path) if partial_path else None
    if partial_path and partial_path.is_file():
        try:
            with np.load(partial_path, allow_pickle=False) as z:
                if json.loads(str(z["meta"])) == meta and z["results"].shape == results.shape:
                    results, done = z["results"].copy(), z["done"].copy()
        except Exception as exc:  # a partial file cut short (a full disk, a killed run)
            raise AssetError(
                f"{partial_path} (an interrupted build) is not readable ({type(exc).__name__}); "
                "delete it to build from the start"
            ) from None
    chunks = [np.arange(a, min(a + spec.chunk, len(work))) for a in range(0, len(work), spec.chunk)]
    todo = [c for c in chunks if not done[c].all()]

    def poses_of(c: np.ndarray) -> np.ndarray:
        k, node = work[c, 0], work[c, 1]
        return np.column_stack([xy[node], alphas[k]])

    last_save = time.monotonic()

    def finish(c: np.ndarray, res: np.ndarray) -> None:
        nonlocal last_save
        results[c] = res
        done[c] = True
        if progress:
            progress(int(done.sum()), len(work))
        if partial_path and time.monotonic() - last_save > 5.0:
            _atomic_savez(partial_path, meta=np.array(json.dumps(meta)), results=results, done=done)
            last_save = time.monotonic()

    try:
        if client is None:
            for c in todo:
                finish(c, mc_chunk(m, uncertainty, poses_of(c), spec.n_samples, spec.cicn, spec.seed))
        else:
            from dask.distributed import as_completed

            futures = {
                client.submit(
                    mc_chunk, m, uncertainty, poses_of(c), spec.n_samples, spec.cicn, spec.seed, pure=False
                ): c
                for c in todo
            }
            for fut in as_completed(futures):
                finish(futures[fut], fut.result())
    except BaseException:
        if partial_path:
            _atomic_savez(partial_path, meta=np.array(json.dumps(meta)), results=results, done=done)
        raise
    fields = {f: np.zeros_like(nominal) for f in FIELDS}
    for n, f in enumerate(FIELDS):
        fields[f][work[:, 0], work[:, 1]] = results[:, n]
        fields[f] = fields[f][:, reps]  # copy each orbit's values to its rotated nodes (exact)
    n_cells = np.where(nominal > 0, spec.n_samples, 0)
    if partial_path:
        partial_path.unlink(missing_ok=True)  # missing: another process cleared the cache meanwhile
    return FailureMap(
        ij=ij, xy=xy, alphas=alphas, in_workspace=nominal > 0, icn=nominal, n_samples=n_cells, meta=meta, **fields
    )
