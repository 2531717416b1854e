"""Timed trajectories: time-optimal motion along a checked path under the robot's joint limits.

One idea per module:
- `limits`: the robot file's [limits] table (`JointLimits`).
- `path`: the pose path by arc length and the joint path q(s) that toppra reads.
- `topp`: TOPP-RA (toppra) from rest to rest on one path, its grid refined until the limits hold between gridpoints.
- `blend`: the corners: stop at each, or blend by an arc where it passes the plan's check.
- `sampling`: the timing sampled at a fixed time step, and the finite-difference check of the rows.
- `retime`: the entry point (`retime(robot, waypoints, dt=..., blend=...)`), used by ``rmp retime`` and
  ``rmp plan --timing``.
- `objective`: ``--objective time`` for the graph planner (edge durations at the joint speed limits).

This package's face is `JointLimits` only: `rmp.io.robot` imports it, so the modules that import the robot (the
path check, the retiming) are imported by their full names.
"""

from rmp.planning.timing.limits import JointLimits as JointLimits
