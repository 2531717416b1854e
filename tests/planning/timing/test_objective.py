"""``--objective time``: an edge costs the slowest joint's time at its speed limit; the time-weighted plan keeps the
planner's constraints, and the faster of it and the shortest plan after retiming is the one kept."""

import numpy as np
import pytest
from scipy.sparse import csr_matrix

from rmp.arch import inverse_kinematics
from rmp.io.robot import PAPER_ROBOT
from rmp.planning.timing.limits import JointLimits
from rmp.planning.timing.objective import TimeCost, fastest, lattice_poses

M = PAPER_ROBOT.manipulator
LIM = JointLimits((3.0, 1.5, 3.0), (30.0,) * 3, "rad", 1.0)


def test_edge_costs_the_slowest_joints_time_at_its_speed_limit():
    a, b = np.array([0.0, 0.0, 0.5]), np.array([0.01, -0.005, 0.5])
    dq = np.asarray(inverse_kinematics(M, np.array([b])).theta - inverse_kinematics(M, np.array([a])).theta)[0]
    want = max(np.max(np.abs(dq) / np.array([3.0, 1.5, 3.0])), np.hypot(0.01, 0.005) / 1.0)
    assert TimeCost(M, LIM).link(a, b) == pytest.approx(want, rel=1e-12)
    seg = TimeCost(M, LIM).segment(a, b)  # 1 mm steps at full speed, and the stop (v / a = 0.1 s)
    assert seg == pytest.approx(want + 0.1, rel=1e-3)


def test_reweigh_gives_every_edge_its_duration_in_metres_at_the_median_speed():
    poses = lattice_poses(np.array([0.0, 0.0025, 0.005]), np.array([0.0, 0.0025]), 0.5)
    rows, cols = np.array([0, 1, 3, 4]), np.array([1, 2, 4, 5])
    adj = csr_matrix((np.full(4, 0.0025), (rows, cols)), shape=(6, 6))
    out = TimeCost(M, LIM).reweigh(adj, poses).tocoo()
    t = TimeCost(M, LIM).between(poses[out.row], poses[out.col])
    assert (out.data > 0).all() and np.allclose(out.data / t, np.median(0.0025 / t))


def test_fastest_keeps_the_faster_after_retiming_and_survives_a_failing_candidate():
    class Plan:
        feasible = True

        def __init__(self, d):
            self.d = d

    kept, plan, durations = fastest({"time": lambda: Plan(1.0), "length": lambda: Plan(2.0)}, lambda p: p.d)
    assert kept == "time" and plan.d == 1.0 and durations == {"time": 1.0, "length": 2.0}
    kept, _, _ = fastest({"time": lambda: Plan(3.0), "length": lambda: Plan(2.0)}, lambda p: p.d)
    assert kept == "length"

    def fails():
        from rmp.errors import InvalidTask

        raise InvalidTask("not connected")

    assert fastest({"time": fails, "length": lambda: Plan(2.0)}, lambda p: p.d)[0] == "length"
