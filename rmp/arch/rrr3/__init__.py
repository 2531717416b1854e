"""The 3RRR planar parallel manipulator of the paper (Sec. 3): its `Architecture` record.

Modules: `model` (geometry, IK, Jacobians, reference ICN, reach), `kernels` (the compiled ICN and Monte
Carlo kernels), `hit_or_miss` (segment test, Alg. 1: exact at constant alpha, conservative by 1 um when
turning), `first_order` (delta-method constants and kernel), `path_mc` (Monte Carlo over a path), `compiled`
(overloads of `rmp.arch.compiled`), `drawing`, `robot_file` (the [geometry] table).
"""

from __future__ import annotations

from rmp.arch import Architecture
from rmp.arch.rrr3 import compiled as _compiled  # registers the overloads
from rmp.arch.rrr3 import drawing, first_order, hit_or_miss, kernels, model, path_mc, robot_file


def _sample_robots(m, u, n, seed):
    from rmp.reliability import sample_robots

    return sample_robots(m, u, n, seed)


ARCH = Architecture(
    name="3RRR",
    model=model.Manipulator,
    default=model.PAPER,
    symmetry_order=3,
    is_symmetric=lambda m: m.is_symmetric,
    geometry_from_table=robot_file.geometry_from_table,
    geometry_keys=robot_file.KEYS,
    geometry_toml=robot_file.geometry_toml,
    geometry_from_dict=lambda d: model.Manipulator(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}),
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
    sample_robots=_sample_robots,
    icn_samples=kernels.icn_samples_robots,
    icn_stats=kernels.icn_stats_robots,
    path_failures=path_mc.path_failures,
    first_order=first_order.constants,
    pose_terms=kernels.pose_terms,
    kernel_constants=_compiled.kernel_constants,
    p_ws=lambda m, u, poses: kernels.p_ws_closed_form(m, u.sigma_l1, u.sigma_l2, poses),
    icn_samples_torch=kernels.icn_samples_torch,
)
