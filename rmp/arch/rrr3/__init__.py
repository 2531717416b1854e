"""The 3RRR planar parallel manipulator of the paper (Sec. 3): its `Architecture` record.

Modules: `model` (geometry, IK, Jacobians, reference ICN, reach), `kernels` (the compiled ICN and Monte
Carlo kernels), `hit_or_miss` (segment test, Alg. 1: exact at constant alpha, conservative by 1 um when
turning), `first_order` (delta-method constants and kernel), `path_mc` (Monte Carlo over a path), `compiled`
(overloads of `rmp.arch.compiled`), `drawing`, `robot_file` (the [geometry] table), `uncertainty` (link and
joint errors, robot samples, the [uncertainty] table).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from rmp.arch import Architecture, JointColumns
from rmp.arch.rrr3 import collision, drawing, first_order, hit_or_miss, kernels, model, path_mc, robot_file, uncertainty
from rmp.arch.rrr3 import compiled as _compiled  # registers the overloads

if TYPE_CHECKING:
    import torch


def _symmetry(m: model.Manipulator, u: uncertainty.Uncertainty) -> int:
    """3 for identical chains 120 deg apart with equal sigmas per chain, else 1. Joint errors keep it: they are
    i.i.d. isotropic per joint, so a 120 deg rotation maps their distribution onto itself."""
    return 3 if m.is_symmetric and u.chains_alike else 1


def _torch_samples(smp: uncertainty.Samples, device: str) -> tuple[torch.Tensor, torch.Tensor] | None:
    """The link samples as float64 tensors on `device`; None with joint errors (no torch kernel for them)."""
    if smp.d_a is not None:
        return None
    import torch

    return (
        torch.as_tensor(smp.l1, dtype=torch.float64, device=device),
        torch.as_tensor(smp.l2, dtype=torch.float64, device=device),
    )


def _geometry_from_dict(d: dict[str, Any]) -> model.Manipulator:
    """The inverse of ``m.to_dict()``: its lists back to tuples."""
    values: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}
    return model.Manipulator(**values)


ARCH = Architecture(
    name="3RRR",
    model=model.Manipulator,
    default=model.PAPER,
    default_uncertainty=uncertainty.PAPER_UNCERTAINTY,
    symmetry=_symmetry,
    geometry_from_table=robot_file.geometry_from_table,
    geometry_keys=robot_file.KEYS,
    geometry_toml=robot_file.geometry_toml,
    uncertainty_from_table=uncertainty.uncertainty_from_table,
    uncertainty_keys=uncertainty.KEYS,
    uncertainty_toml=uncertainty.uncertainty_toml,
    workspace_hint="base_radius, platform_radius, l1 and l2",
    design_warnings=lambda m: [],
    geometry_from_dict=_geometry_from_dict,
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
    icn_samples=kernels.icn_samples_robots,
    icn_stats=kernels.icn_stats_robots,
    path_failures=path_mc.path_failures,
    first_order=first_order.constants,
    pose_terms=kernels.pose_terms,
    kernel_constants=_compiled.kernel_constants,
    p_ws=lambda m, u, poses: kernels.p_ws_closed_form(m, u.sigma_l1, u.sigma_l2, poses),
    draw_normals=uncertainty.draw_normals,
    robots_from_normals=uncertainty.robots_from_normals,
    torch_samples=_torch_samples,
    icn_samples_torch=kernels.icn_samples_torch,
    joint_columns=(
        JointColumns("theta", "theta", "rad", "actuated base-joint angles theta_i", True),
        JointColumns("beta", "beta", "rad", "distal link angles beta_i (eq. 22)", False),
    ),
    normal_dim=uncertainty.normal_dim,
    reach_slack=uncertainty.reach_slack,
)
