"""The architecture boundary: everything specific to one kind of parallel robot sits behind it.

An architecture (the 3RRR of the paper, `rmp.arch.rrr3`; the planar 3RPR, `rmp.arch.rpr3`) is a package that builds one
`Architecture` record and registers it. The maps, estimators, planners, path check, robot files and
app never import an architecture's modules; they ask for the record of a geometry with `arch_of(m)`
(or of a robot file's ``architecture`` key with `architecture(name)`) and call what it holds.

Two levels:
- Python (this record): kinematics, the fast nominal ICN, reach, robot-file tables, the uncertainty model
  and its Monte Carlo primitives, symmetry, first-order constants, drawing.
- Compiled (`rmp.arch.compiled`): a handful of numba functions (pose terms, ICN, first-order P_F,
  one Monte Carlo sample, the hit-or-miss segment test) that the compiled GA loop, the exact segment
  check and the path Monte Carlo call. Each architecture overloads them for its own constants types,
  so the generic loops compile once per architecture and stay cacheable.

Adding an architecture means a package ``rmp/arch/<name>/`` that builds its record and its overloads, and
one line in `_REGISTERED` below. No module outside ``rmp/arch/<name>/`` names that architecture's parameters
(tested in ``tests/test_arch.py``).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, Self

import numpy as np

from rmp.arch.poses import M_DIAG, PLANAR, PoseCoordinate
from rmp.errors import InvalidParameter

if TYPE_CHECKING:
    import torch

    from rmp.arch.drawing import Mechanism

Geometry = Any  # an architecture's geometry (its `Architecture.model` instance)
Uncertainty = Any  # an architecture's uncertainty model (of `Architecture.default_uncertainty`'s type)
Samples = Any  # an architecture's drawn robots (opaque to generic code; ``len()`` gives their number)
KernelConstants = tuple[Any, ...]  # an architecture's NamedTuple of constants that numba's overloads dispatch on
Where = Callable[[str], str]  # a robot-file key -> the prefix of a message about it ("robot.toml: [geometry] l1")


class InverseKinematics(Protocol):
    """What `Architecture.inverse_kinematics` returns (and the attributes `JointColumns.source` names)."""

    @property
    def theta(self) -> np.ndarray: ...
    @property
    def reachable(self) -> np.ndarray: ...
    @property
    def in_workspace(self) -> np.ndarray: ...


class UncertaintyModel(Protocol):
    """The generic face of an architecture's uncertainty model (`Architecture.default_uncertainty`)."""

    def to_dict(self) -> dict[str, Any]: ...
    def values(self) -> dict[str, Any]: ...
    def tolerances(self) -> tuple[Tolerance, ...]: ...
    def scaled(self, factors: float | Sequence[float] | np.ndarray) -> Self: ...


@dataclass(frozen=True)
class JointColumns:
    """One family of joint values along a trajectory: columns `name`_1..k from the inverse kinematics' attribute
    `source` (N, k), in `unit` ("rad": unwrapped along the path; "m": as they are).

    Attributes:
        name: the column prefix, e.g. "theta".
        source: the attribute of `Architecture.inverse_kinematics`'s result, e.g. "theta".
        unit: "rad" or "m".
        meaning: what the values are, for a reader (e.g. "actuated base-joint angles").
        actuated: whether these are the actuated joints.
    """

    name: str
    source: str
    unit: str
    meaning: str
    actuated: bool

    def __post_init__(self) -> None:
        if self.unit not in ("rad", "m"):
            raise ValueError(f"joint unit must be rad or m, got {self.unit!r}")


@dataclass(frozen=True)
class Tolerance:
    """One independent tolerance parameter of an uncertainty model.

    Attributes:
        name: how the user reads it: the robot file's key, with the chain in brackets where the key holds one value
            per chain (``key[2]``: chain 2).
        key: the robot file's [uncertainty] key it sits under.
        sigma: its standard deviation [m].
        columns: the columns of ``Architecture.draw_normals`` that it scales (one per error coordinate).
    """

    name: str
    key: str
    sigma: float
    columns: tuple[int, ...]


@dataclass(frozen=True)
class Architecture:
    """What the rest of rmp needs from one architecture. Poses are (N, 3) [m, m, rad]; m is its geometry.

    Attributes:
        name: the robot file's ``architecture`` value, e.g. "3RRR".
        model: the frozen geometry dataclass (hashable; ``to_dict()`` gives its plain values).
        default: the default geometry (for the 3RRR: the paper's).
        default_uncertainty: the default uncertainty model (a frozen dataclass of this architecture with
            ``to_dict()`` (what maps store), ``values()`` (what the robot's hash covers, in the robot file's keys),
            ``tolerances()`` (its independent tolerance parameters, a tuple of `Tolerance`) and
            ``scaled(factors)`` (the model with every standard deviation times one factor, or parameter j's times
            factors[j], in the order of ``tolerances()``)).
        symmetry(m, u) -> int: the rotation order n of the robot with its error distribution: poses rotated by
            2 pi / n about O, alpha kept, have the same P_F; 1 when there is none.
        geometry_from_table(table, where) -> m: the robot file's [geometry] table (InvalidParameter names the key).
        geometry_keys: the keys that table accepts.
        geometry_toml(m) -> list[str]: the [geometry] lines of a robot file.
        uncertainty_from_table(table, where) -> u: the robot file's [uncertainty] table.
        uncertainty_keys: the keys that table accepts.
        uncertainty_toml(u) -> list[str]: the [uncertainty] lines of a robot file.
        workspace_hint: the [geometry] keys an empty workspace should make the user check (a phrase).
        design_warnings(m) -> list[str]: legal but doubtful designs (one line each).
        geometry_from_dict(d) -> m: the inverse of ``m.to_dict()`` (what maps and metamodels store).
        inverse_kinematics(m, poses) -> object with theta (N, k) (actuated joints, in the unit `joint_columns`
            says), reachable (N, k) and in_workspace (N,); and what else `joint_columns` names.
        icn(m, poses) -> (N,): reference ICN (numpy SVD); 0 outside the workspace.
        nominal_icn(m, poses) -> (N,): the compiled equivalent, tested against `icn`.
        jacobians(m, poses) -> (A (N, 3, 3), diag B (N, k)).
        in_workspace(m, poses) -> (N,) bool.
        reach_radius(m) -> float [m]: no pose farther than this from O is in the workspace.
        segments_valid(m, p0, p1) -> (K,) bool: hit-or-miss (Alg. 1) of the straight segments p0[k] -> p1[k]
            ((K, 3) each, linear in (x, y, alpha)): exact or conservative, as `compiled.segment_inside`.
        mechanism(m, pose) -> drawing of one pose: ``joints()`` (K, 2), ``link_segments()`` (L, 2, 2) [m], ``ok``.
        base_edges(m) -> (E, 2, 2): the fixed base's outline [m].
        platform_outline(m, poses) -> (N, k, 2): the platform polygon at each pose [m].
        bodies(m, poses) -> (links (N, L, 2, 2), platform (N, k, 2)) [m]: the collision model's bodies
            (`rmp.collision.clearance`): each link the axis of a capsule, the platform its joint polygon (both inflated
            by the robot's link radius), nominal geometry; the reference of the compiled `compiled.bodies`.
        link_names: the L links' names, in the order of `bodies` (for messages).
        sample_robots(m, u, n, seed) -> samples: seeded manufactured robots (opaque to generic code; ``len()``
            gives their number).
        icn_samples(m, poses, samples) -> (N, S): ICN of every pose for every drawn robot.
        icn_stats(m, poses, samples, cicn, shift) -> (N, 5): the Monte Carlo statistics of `monte_carlo`.
        path_failures(m, poses, icn, samples, u, cicn, exhaustive) -> (fail (S,) bool, per_point (K,), n_evaluated):
            which drawn robots fail somewhere on the points, each point's failure fraction, and the number of
            points evaluated (the others screened out as safe unless `exhaustive`).
        first_order(m, u, cicn, second_order_mean, edge_samples, seed) -> constants for
            `rmp.arch.compiled.first_order_p_f`.
        pose_terms(m, poses) -> (N, ...) per-pose scratch that the compiled functions read.
        kernel_constants(m) -> constants for `rmp.arch.compiled.pose_terms`, `nominal_icn` and
            `segment_inside` (a NamedTuple the overloads dispatch on).
        p_ws(m, u, poses) -> (N,): closed-form (or first-order) workspace-failure probability.
        draw_normals(u, n, seed) -> (n, D): the seeded standard-normal errors behind `sample_robots` (D columns,
            each driving one error coordinate; ``Tolerance.columns`` says which parameter scales which).
        robots_from_normals(m, u, z) -> samples: the robots of normals z (S, D) at the standard deviations of u;
            ``sample_robots(m, u, n, seed)`` is ``robots_from_normals(m, u, draw_normals(u, n, seed))``, so the same
            normals at ``u.scaled(k)`` are common random numbers across k.
        torch_samples(samples, device) -> tuple of tensors, or None where the torch backend cannot take them.
        icn_samples_torch(m, poses, *tensors, device) -> tensor (N, S): the Monte Carlo as torch ops (the field
            None: no torch backend).
        joint_columns: the joint values a trajectory lists (`JointColumns`: names, units, which are actuated).
        normal_dim(u) -> int: d, the independent standard normals behind one drawn robot.
        reach_slack(m, poses, samples) -> (N, S) [m]: how far each drawn robot is from leaving its workspace at
            each pose (< 0: outside); the graded part of the failure margin (`rmp.reliability.limit_state`).
        pose_coordinates: the three pose coordinates' names, units and symbols (`rmp.arch.poses.PoseCoordinate`):
            (x, y, alpha) [m, m, rad] for the planar robots (`PLANAR`), (x, y, z) [m, m, m] for a translational
            spatial robot (`SPATIAL`). The third names the map slices, flags, CSV columns and JSON keys.
        metric: the diagonal weights of the pose metric M (lengths are sqrt(sum (w_k dq_k)^2) [m]): the paper's
            (1, 1, 1.8/pi) for the planar robots (eq. 11), (1, 1, 1) (Euclidean) for the Delta.
        map_slices(m) -> tuple of values of the third coordinate: the default slices of a map (None: the paper's five
            alphas, -30 to 30 deg).
        map_resolution: the default lattice spacing r_s of a map [m] (the paper's 5 mm).
        graph_defaults: (field, value) pairs of `rmp.planning.graph.GraphSettings` that this architecture sets
            otherwise than the planar defaults (a Delta's lattice is coarser, its layers are z slices [m]).
    """

    name: str
    model: type
    default: Geometry
    default_uncertainty: Uncertainty
    symmetry: Callable[[Geometry, Uncertainty], int]
    geometry_from_table: Callable[[dict[str, Any], Where], Geometry]
    geometry_keys: frozenset[str]
    geometry_toml: Callable[[Geometry], list[str]]
    uncertainty_from_table: Callable[[dict[str, Any], Where], Uncertainty]
    uncertainty_keys: frozenset[str]
    uncertainty_toml: Callable[[Uncertainty], list[str]]
    workspace_hint: str
    design_warnings: Callable[[Geometry], list[str]]
    geometry_from_dict: Callable[[dict[str, Any]], Geometry]
    inverse_kinematics: Callable[[Geometry, np.ndarray], InverseKinematics]
    icn: Callable[[Geometry, np.ndarray], np.ndarray]
    nominal_icn: Callable[[Geometry, np.ndarray], np.ndarray]
    jacobians: Callable[[Geometry, np.ndarray], tuple[np.ndarray, np.ndarray]]
    in_workspace: Callable[[Geometry, np.ndarray], np.ndarray]
    reach_radius: Callable[[Geometry], float]
    segments_valid: Callable[[Geometry, np.ndarray, np.ndarray], np.ndarray]
    mechanism: Callable[[Geometry, np.ndarray | Sequence[float]], Mechanism]
    base_edges: Callable[[Geometry], np.ndarray]
    platform_outline: Callable[[Geometry, np.ndarray], np.ndarray]
    sample_robots: Callable[[Geometry, Uncertainty, int, int], Samples]
    icn_samples: Callable[[Geometry, np.ndarray, Samples], np.ndarray]
    icn_stats: Callable[[Geometry, np.ndarray, Samples, float, np.ndarray], np.ndarray]
    path_failures: Callable[
        [Geometry, np.ndarray, np.ndarray, Samples, Uncertainty, float, bool], tuple[np.ndarray, np.ndarray, int]
    ]
    first_order: Callable[[Geometry, Uncertainty, float, bool, int, int], KernelConstants]
    pose_terms: Callable[[Geometry, np.ndarray], np.ndarray]
    kernel_constants: Callable[[Geometry], KernelConstants]
    p_ws: Callable[[Geometry, Uncertainty, np.ndarray], np.ndarray]
    draw_normals: Callable[[Uncertainty, int, int], np.ndarray]
    robots_from_normals: Callable[[Geometry, Uncertainty, np.ndarray], Samples]
    torch_samples: Callable[[Samples, str], tuple[torch.Tensor, ...] | None] | None = None
    # (m, poses, *the tensors of torch_samples, device=...): their number is the architecture's
    icn_samples_torch: Callable[..., torch.Tensor] | None = None
    joint_columns: tuple[JointColumns, ...] = ()
    bodies: Callable[[Geometry, np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None
    link_names: tuple[str, ...] = ()
    normal_dim: Callable[[Uncertainty], int] | None = None
    reach_slack: Callable[[Geometry, np.ndarray, Samples], np.ndarray] | None = None
    pose_coordinates: tuple[PoseCoordinate, PoseCoordinate, PoseCoordinate] = PLANAR
    metric: tuple[float, float, float] = M_DIAG
    map_slices: Callable[[Geometry], tuple[float, ...]] | None = None
    map_resolution: float = 0.005
    graph_defaults: tuple[tuple[str, float], ...] = ()

    @property
    def third(self) -> PoseCoordinate:
        """The third pose coordinate (alpha for the planar robots, z for the Delta)."""
        return self.pose_coordinates[2]


# The architecture a file without an ``architecture`` key means (robot files, maps and metamodels written before
# there was a second one): the paper's.
DEFAULT_NAME = "3RRR"
# name -> module that defines ARCH; imported on first use
_REGISTERED = {"3RRR": "rmp.arch.rrr3", "3RPR": "rmp.arch.rpr3", "delta": "rmp.arch.delta"}
_LOADED: dict[str, Architecture] = {}


def register(name: str, module: str) -> None:
    """Register an architecture: `module` defines ``ARCH`` (an `Architecture`) and its compiled overloads."""
    _REGISTERED[name] = module
    _LOADED.pop(name, None)


def names() -> list[str]:
    """The registered architecture names."""
    return list(_REGISTERED)


def architecture(name: str) -> Architecture:
    """The record of a registered architecture; InvalidParameter names an unknown one."""
    if name not in _REGISTERED:
        raise InvalidParameter(f"unknown architecture {name!r} (known: {', '.join(_REGISTERED)})")
    if name not in _LOADED:
        _LOADED[name] = importlib.import_module(_REGISTERED[name]).ARCH
    return _LOADED[name]


def arch_of(m: Any) -> Architecture:
    """The record of the architecture whose geometry `m` is (its exact type)."""
    for name in _REGISTERED:
        a = architecture(name)
        if type(m) is a.model:
            return a
    raise InvalidParameter(f"no registered architecture has geometry type {type(m).__name__}")


# -- the record's functions, dispatched on the geometry (what generic modules import) ----------------
def inverse_kinematics(m: Geometry, poses: np.ndarray) -> InverseKinematics:
    """`Architecture.inverse_kinematics` of m's architecture."""
    return arch_of(m).inverse_kinematics(m, poses)


def icn(m: Geometry, poses: np.ndarray) -> np.ndarray:
    """Reference ICN (N,) of poses (N, 3); 0 outside the workspace."""
    return arch_of(m).icn(m, poses)


def nominal_icn(m: Geometry, poses: np.ndarray) -> np.ndarray:
    """Compiled nominal ICN (N,) of poses (N, 3); equal to `icn` to rounding."""
    return arch_of(m).nominal_icn(m, poses)


def in_workspace(m: Geometry, poses: np.ndarray) -> np.ndarray:
    """(N,) bool: every chain closes at the nominal geometry."""
    return arch_of(m).in_workspace(m, poses)


def uncertainty_of(m: Geometry, u: Uncertainty | None = None) -> Uncertainty:
    """u, or m's architecture's default uncertainty when None; InvalidParameter if u is another architecture's."""
    a = arch_of(m)
    if u is None:
        return a.default_uncertainty
    if type(u) is not type(a.default_uncertainty):
        raise InvalidParameter(
            f"the {a.name} takes a {type(a.default_uncertainty).__name__} uncertainty model, not a {type(u).__name__}"
        )
    return u


def symmetry(m: Geometry, u: Uncertainty | None = None) -> int:
    """Rotation order of the robot m with errors u (None: the default ones); 1 when there is no symmetry."""
    return int(arch_of(m).symmetry(m, uncertainty_of(m, u)))


def reach_radius(m: Geometry) -> float:
    """Radius [m] about O beyond which no pose is in the workspace."""
    return arch_of(m).reach_radius(m)


def kernel_constants(m: Geometry) -> KernelConstants:
    """The constants the compiled interface (`rmp.arch.compiled`) dispatches on."""
    return arch_of(m).kernel_constants(m)


def segments_valid(m: Geometry, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """(K,) bool: hit-or-miss (Alg. 1) of the segments p0[k] -> p1[k], (K, 3) each (broadcast)."""
    return arch_of(m).segments_valid(m, p0, p1)


def bodies(m: Geometry, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`Architecture.bodies` of m's architecture (links (N, L, 2, 2), platform (N, k, 2)) [m]; InvalidParameter
    where it has no collision model."""
    a = arch_of(m)
    if a.bodies is None:
        raise InvalidParameter(f"the {a.name} has no collision model (obstacles need Architecture.bodies)")
    return a.bodies(m, poses)


def metric_of(m: Geometry) -> np.ndarray:
    """The diagonal weights (3,) of m's architecture's pose metric M (`Architecture.metric`)."""
    return np.asarray(arch_of(m).metric, float)


def path_valid(m: Geometry, waypoints: np.ndarray) -> bool:
    """True if every segment of a path (n, 3) passes hit-or-miss."""
    return bool(segments_valid(m, waypoints[:-1], waypoints[1:]).all())
