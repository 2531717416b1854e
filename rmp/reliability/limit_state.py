"""The failure margin of one pose as a function of the standard-normal vector behind a drawn robot.

    g(z) = min(ICN_e(X; robot(z)) - CICN, K * reach_slack(X; robot(z)))

robot(z) is the architecture's `robots_from_normals`; ICN_e comes from its compiled kernels (`icn_samples`,
batched over the vectors) and is 0 where a chain cannot close, so a robot outside its workspace has
g <= -CICN < 0. The second term grades the approach to the workspace boundary (reach_slack [m], < 0 outside),
so that an estimator that moves towards failure by levels of g (subset simulation) also finds workspace
failures, which the ICN alone does not announce. {g <= 0} is exactly the failure set of `rmp.reliability.monte_carlo`
(ICN_e <= CICN, or a chain cannot close): the second term is <= 0 only where the robot is outside, where
ICN_e = 0 anyway.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rmp.arch import Geometry, arch_of, uncertainty_of
from rmp.arch.poses import as_poses
from rmp.errors import InvalidParameter
from rmp.reliability.constants import check_cicn

REACH_SCALE = 100.0  # K [1/m]: 1 mm of reach slack weighs as 0.1 of ICN


@dataclass
class LimitState:
    """g(z) of one pose; call it on (S, d) standard-normal vectors to get (S,) margins. Counts its calls."""

    m: Geometry
    u: Any
    pose: np.ndarray  # (1, 3) [m, m, rad]
    cicn: float
    dim: int
    reach_scale: float = REACH_SCALE
    n_calls: int = field(default=0)

    def __call__(self, z: np.ndarray) -> np.ndarray:
        a = arch_of(self.m)
        assert a.reach_slack is not None  # limit_state() refuses an architecture without it
        z = np.atleast_2d(np.asarray(z, float))
        smp = a.robots_from_normals(self.m, self.u, z)
        icn_e = a.icn_samples(self.m, self.pose, smp)[0]
        slack = a.reach_slack(self.m, self.pose, smp)[0]
        self.n_calls += len(z)
        return np.minimum(icn_e - self.cicn, self.reach_scale * slack)


def limit_state(m: Geometry, pose, *, uncertainty: object, cicn: float) -> LimitState:
    """The margin g of `pose` (x, y, alpha) for the robot m with errors `uncertainty` (its model) and CICN."""
    a = arch_of(m)
    if a.reach_slack is None or a.normal_dim is None:
        raise InvalidParameter(f"the {a.name} has no standard-normal uncertainty model (rare-event estimators)")
    u = uncertainty_of(m, uncertainty)
    return LimitState(m=m, u=u, pose=as_poses(pose)[:1], cicn=check_cicn(cicn), dim=int(a.normal_dim(u)))
