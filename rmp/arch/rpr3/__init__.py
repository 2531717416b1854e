"""The planar 3RPR parallel manipulator (issue 18): its `Architecture` record.

Modules: `model` (geometry, IK, Jacobian, reference ICN, reach), `kernels` (the compiled ICN and Monte Carlo
kernels), `hit_or_miss` (segment test: exact at constant alpha, conservative by 1 um when turning),
`first_order` (delta-method constants and kernel), `path_mc` (Monte Carlo over a path), `compiled` (overloads of
`rmp.arch.compiled`), `drawing`, `robot_file` (the [geometry] table), `uncertainty` (joint errors, robot
samples, the [uncertainty] table).
"""

from __future__ import annotations

from rmp.arch import Architecture, JointColumns
from rmp.arch.rpr3 import collision, drawing, first_order, hit_or_miss, kernels, model, path_mc, robot_file, uncertainty
from rmp.arch.rpr3 import compiled as _compiled  # registers the overloads


def _symmetry(m: model.Planar3RPR, u: uncertainty.JointUncertainty) -> int:
    """3 when a 120 deg rotation maps the legs onto each other (the isotropic i.i.d. joint errors always follow),
    else 1 (no symmetry: the generic case)."""
    return 3 if model.is_three_fold(m) else 1


ARCH = Architecture(
    name="3RPR",
    model=model.Planar3RPR,
    default=model.DEFAULT,
    default_uncertainty=uncertainty.DEFAULT_UNCERTAINTY,
    symmetry=_symmetry,
    geometry_from_table=robot_file.geometry_from_table,
    geometry_keys=robot_file.KEYS,
    geometry_toml=robot_file.geometry_toml,
    uncertainty_from_table=uncertainty.uncertainty_from_table,
    uncertainty_keys=uncertainty.KEYS,
    uncertainty_toml=uncertainty.uncertainty_toml,
    workspace_hint="base_joints, platform_joints and stroke",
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
    joint_columns=(
        JointColumns("rho", "theta", "m", "actuated leg lengths rho_i = |B_i - A_i|", True),
        JointColumns("beta", "beta", "rad", "leg directions beta_i (the passive base-joint angles)", False),
    ),
    draw_normals=uncertainty.draw_normals,
    robots_from_normals=uncertainty.robots_from_normals,
    normal_dim=uncertainty.normal_dim,
    reach_slack=uncertainty.reach_slack,
)
