"""The 3-DOF translational Delta robot: its `Architecture` record.

Poses are (x, y, z) [m] (`rmp.arch.poses.SPATIAL`, Euclidean metric): where the planar robots' generic code passes
alpha, the Delta reads z. Modules: `model` (geometry, elbow-out IK, Jacobians, reference ICN, reach), `kernels`
(the compiled ICN and Monte Carlo kernels, first-order P_WS), `torch_kernel` (the same as torch ops), `hit_or_miss`
(segment test: exact, by a Bernstein certificate of each chain's quartic reach polynomial), `first_order`
(delta-method constants and kernel), `path_mc` (Monte Carlo over a path), `compiled` (overloads of
`rmp.arch.compiled`), `drawing` and `collision` (3-D), `robot_file` (the [geometry] table), `uncertainty` (arm and
joint errors, drawn robots, the [uncertainty] table).
"""

from __future__ import annotations

from rmp.arch import Architecture, JointColumns
from rmp.arch.delta import (
    collision,
    drawing,
    first_order,
    hit_or_miss,
    kernels,
    model,
    path_mc,
    robot_file,
    slices,
    torch_kernel,
    uncertainty,
)
from rmp.arch.delta import compiled as _compiled  # registers the overloads
from rmp.arch.poses import SPATIAL

# [m] a map's default lattice spacing: the workspace is about 2 m across (the planar robots' 5 mm would make
# 50 times the nodes), and the ICN changes over tens of mm
MAP_RESOLUTION = 0.02
# the graph planner's defaults (`rmp.planning.graph.GraphSettings`): the planar 2.5 mm lattice over a 2 m reach disk
# and 2 deg (read as 35 mm of z) layers are too fine in x, y and too coarse in z. On a long-arm Delta (L_A 0.5,
# L_B 0.6: a ring-shaped top slice, so the lattice is used) 5 mm / 15 mm / 15 mm plans the hardest of five tasks
# across the workspace in 0.4 s against 2.0 s, with a lattice bound within 1 % of the final length (planar: 18 %).
GRAPH_DEFAULTS = (("spacing", 0.005), ("turn_spacing", 0.015), ("turn_alpha_step", 0.015), ("turn_margin", 0.0))


def _symmetry(m: model.Delta, u: uncertainty.ArmUncertainty) -> int:
    """3 when a 120 deg turn about z maps each chain onto the next (equal arms 120 deg apart) and every chain has
    the same arm errors (the joint errors are i.i.d. isotropic: the turn maps their distribution onto itself);
    else 1. Poses turned about the z axis, z kept, then have the same P_F."""
    return 3 if model.is_three_fold(m) and u.chains_alike else 1


ARCH = Architecture(
    name="delta",
    model=model.Delta,
    default=model.DEFAULT,
    default_uncertainty=uncertainty.DEFAULT_UNCERTAINTY,
    symmetry=_symmetry,
    geometry_from_table=robot_file.geometry_from_table,
    geometry_keys=robot_file.KEYS,
    geometry_toml=robot_file.geometry_toml,
    uncertainty_from_table=uncertainty.uncertainty_from_table,
    uncertainty_keys=uncertainty.KEYS,
    uncertainty_toml=uncertainty.uncertainty_toml,
    workspace_hint="base_radius, platform_radius, upper_arm and forearm",
    design_warnings=robot_file.design_warnings,
    geometry_from_dict=model.from_dict,
    inverse_kinematics=model.inverse_kinematics,
    icn=model.icn,
    nominal_icn=kernels.nominal_icn,
    jacobians=model.jacobians,
    in_workspace=model.in_workspace,
    reach_radius=model.reach_radius,
    segments_valid=hit_or_miss.segments_valid,
    mechanism=drawing.mechanism,
    base_edges=drawing.base_edges,
    platform_outline=drawing.platform_outline,
    bodies=collision.bodies,
    link_names=collision.LINK_NAMES,
    sample_robots=uncertainty.sample_robots,
    icn_samples=kernels.icn_samples,
    icn_stats=kernels.icn_stats,
    path_failures=path_mc.path_failures,
    first_order=first_order.constants,
    pose_terms=kernels.pose_terms,
    kernel_constants=_compiled.kernel_constants,
    p_ws=kernels.p_ws,
    draw_normals=uncertainty.draw_normals,
    robots_from_normals=uncertainty.robots_from_normals,
    torch_samples=torch_kernel.torch_samples,
    icn_samples_torch=torch_kernel.icn_samples_torch,
    joint_columns=(
        JointColumns("theta", "theta", "rad", "actuated upper-arm angles theta_i (from the base plane, down)", True),
    ),
    normal_dim=uncertainty.normal_dim,
    reach_slack=uncertainty.reach_slack,
    pose_coordinates=SPATIAL,
    metric=(1.0, 1.0, 1.0),
    map_slices=slices.map_slices,
    map_resolution=MAP_RESOLUTION,
    graph_defaults=GRAPH_DEFAULTS,
)
