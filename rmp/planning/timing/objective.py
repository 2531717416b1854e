"""``--objective time`` for the graph planner: edges cost their duration at the joint speed limits, not their length.

An edge a -> b of the lattice costs max_j |q_j(b) - q_j(a)| / v_j (and |p(b) - p(a)| / tool_speed): the time the
slowest joint needs at its speed limit (q: the actuated joints by the inverse kinematics, angles differenced modulo
2 pi; p: the translational pose coordinates); `TimeCost.reweigh` gives it in metres at the lattice's median speed.
A segment of the refined path (`segment`) costs the same integrated over 1 mm steps, plus the stop at its end
(max_j v_j / a_j: what a rest-to-rest motion adds to the time at full speed), so that shortcuts which remove a
corner win. The reliability constraints are the planner's own.

The graph's durations ignore acceleration along the way; the plan that counts is the one with the shorter
time-optimal duration after retiming (`fastest`): the time-weighted plan and the shortest plan are both retimed
and the faster kept, so the time objective is never slower than the length objective after retiming.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.sparse import csr_matrix

from rmp.arch import Geometry, arch_of, inverse_kinematics
from rmp.errors import RmpError
from rmp.planning.timing.limits import JointLimits, actuated

_MIN_COST = 1e-12  # [s] scipy's graphs take a zero weight for no edge


@dataclass(frozen=True)
class TimeCost:
    """Edge and segment durations [s] at the joint speed limits of a geometry m (module docstring)."""

    m: Geometry
    limits: JointLimits

    @property
    def _unit(self) -> str:
        return actuated(arch_of(self.m)).unit

    def _joints(self, poses: np.ndarray) -> np.ndarray:
        src = actuated(arch_of(self.m)).source
        return np.asarray(getattr(inverse_kinematics(self.m, poses), src), float)

    def _trans(self) -> np.ndarray:
        return np.array([c.unit == "m" for c in arch_of(self.m).pose_coordinates])

    def between(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(E,) durations [s] of the straight steps a[e] -> b[e] ((E, 3) poses each) at the speed limits."""
        a, b = np.atleast_2d(a), np.atleast_2d(b)
        d = self._joints(b) - self._joints(a)
        if self._unit == "rad":
            d = (d + np.pi) % (2 * np.pi) - np.pi
        t = np.max(np.abs(d) / np.asarray(self.limits.joint_speed), axis=1)
        if self.limits.tool_speed is not None:
            t = np.maximum(t, np.linalg.norm((b - a)[:, self._trans()], axis=1) / self.limits.tool_speed)
        return np.where(np.isfinite(t), np.maximum(t, _MIN_COST), np.inf)

    def link(self, a: np.ndarray, b: np.ndarray) -> float:
        """The duration [s] of one short step a -> b (a lattice edge, a start or goal link)."""
        return float(self.between(a, b)[0])

    def segment(self, a: np.ndarray, b: np.ndarray) -> float:
        """The duration [s] of a refined path's segment a -> b: 1 mm steps at the speed limits, and its stop."""
        w = np.asarray(arch_of(self.m).metric, float)
        n = max(1, int(math.ceil(float(np.linalg.norm((b - a) * w)) / 0.001)))
        pts = a + np.linspace(0.0, 1.0, n + 1)[:, None] * (b - a)
        stop = max(v / acc for v, acc in zip(self.limits.joint_speed, self.limits.joint_acceleration))
        return float(self.between(pts[:-1], pts[1:]).sum()) + stop

    def reweigh(self, adj: csr_matrix, poses: np.ndarray) -> csr_matrix:
        """The lattice graph `adj` (nodes with poses (n, 3)) with each edge's weight its duration, in metres at the
        lattice's median path speed (duration x median(length / duration)): the graph planner's start and goal
        links, short and weighed by their lengths, then add in the same unit."""
        coo = adj.tocoo()
        used = np.unique(np.concatenate([coo.row, coo.col]))
        q = np.full((len(poses), self.limits.dof), np.nan)
        if len(used):
            q[used] = self._joints(poses[used])
        d = q[coo.col] - q[coo.row]
        if self._unit == "rad":
            d = (d + np.pi) % (2 * np.pi) - np.pi
        t = np.max(np.abs(d) / np.asarray(self.limits.joint_speed), axis=1)
        if self.limits.tool_speed is not None:
            step = (poses[coo.col] - poses[coo.row])[:, self._trans()]
            t = np.maximum(t, np.linalg.norm(step, axis=1) / self.limits.tool_speed)
        ok = np.isfinite(t)
        speed = float(np.median(coo.data[ok] / np.maximum(t[ok], _MIN_COST))) if ok.any() else 1.0
        t = np.where(ok, np.maximum(t, _MIN_COST), 1e9) * speed
        return csr_matrix((t, (coo.row, coo.col)), shape=adj.shape)


def lattice_poses(x: np.ndarray, y: np.ndarray, alpha: float) -> np.ndarray:
    """(ny * nx, 3) the poses of a lattice layer's nodes (node id i * nx + j at (x[j], y[i], alpha))."""
    X, Y = np.meshgrid(x, y)
    return np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, float(alpha))])


def layers_poses(fields: list, alphas: np.ndarray) -> np.ndarray:
    """(n_layers * per_layer, 3) the poses of a turning task's layered lattice (`rmp.planning.layers.Layers`)."""
    return np.concatenate([lattice_poses(f.x, f.y, a) for f, a in zip(fields, alphas)])


def fastest(
    candidates: dict[str, Callable[[], Any]], duration_of: Callable[[Any], float]
) -> tuple[str, Any, dict[str, float]]:
    """Plan every candidate (name -> a call that plans), retime each (`duration_of` [s]) and keep the fastest:
    (its name, its plan, every candidate's duration); a tie keeps the first. A candidate that fails to plan is left
    out, unless all do."""
    plans: dict[str, Any] = {}
    durations: dict[str, float] = {}
    first_error: RmpError | None = None
    for name, make in candidates.items():
        try:
            plans[name] = make()
        except RmpError as exc:  # the other candidate may still plan; re-raised if none does
            first_error = first_error or exc
            continue
        durations[name] = duration_of(plans[name]) if plans[name].feasible else math.inf
    if not plans:
        assert first_error is not None
        raise first_error
    best = min(durations, key=lambda k: durations[k])
    return best, plans[best], durations
