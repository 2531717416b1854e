"""Timed trajectories meet the limits as the written positions show them, start and end at rest, and are as fast as
an independent time-optimal parametrization of the same path (a phase-plane integration written here, not toppra)."""

from dataclasses import replace

import numpy as np
import pytest

from rmp.arch import inverse_kinematics
from rmp.io.assets import estimator_for
from rmp.io.robot import PAPER_ROBOT, load_robot
from rmp.maps.thresholds import Threshold
from rmp.planning.timing.blend import PathRules
from rmp.planning.timing.limits import JointLimits
from rmp.planning.timing.retime import retime

# the graph planner's reliable plan of the paper's task 1 (rmp plan --start -0.045 0.215 30deg --goal 0.14 -0.18 30deg)
PAPER_PATH = np.column_stack(
    [
        [-0.045, -0.065, -0.0675, 0.055, 0.075, 0.14],
        [0.215, 0.1625, 0.1275, -0.1325, -0.1525, -0.18],
        np.full(6, np.pi / 6),
    ]
)
RPR_PATH = np.array([[-0.077, -0.088, -0.4], [0.074, -0.076, -0.4], [0.004, -0.03, -0.4]])


def paper(v=3.0, a=30.0, tool=None):
    return replace(PAPER_ROBOT, limits=JointLimits((v,) * 3, (a,) * 3, "rad", tool))


def rpr(v=0.2, a=2.0, tool=None):
    r = load_robot("rmp/data/robots/3rpr.toml")
    return replace(r, limits=JointLimits((v,) * 3, (a,) * 3, "m", tool))


def phase_plane_duration(robot, a, b, n=4001) -> float:
    """Time-optimal rest-to-rest duration along the straight segment a -> b by the numerical phase plane: the
    largest path speed the joint speeds and accelerations allow at each s (bisection), a forward pass at the largest
    path acceleration and a backward pass at the largest deceleration on a fine s grid."""
    m, lim, w = robot.manipulator, robot.limits, np.asarray(robot.arch.metric)
    length = float(np.linalg.norm((b - a) * w))
    s = np.linspace(0.0, length, n)
    q = np.asarray(inverse_kinematics(m, a + (s / length)[:, None] * (b - a)).theta)
    q = np.unwrap(q, axis=0) if lim.unit == "rad" else q
    ds = s[1] - s[0]
    d1 = np.gradient(q, ds, axis=0, edge_order=2)
    d2 = np.gradient(d1, ds, axis=0, edge_order=2)
    v, acc = np.asarray(lim.joint_speed), np.asarray(lim.joint_acceleration)

    live = np.abs(d1) > 1e-12

    def bounds(x, rows=slice(None)):  # (lo, hi) of the path acceleration at x = sd^2 on the rows of the grid
        p, pp, on = d1[rows], d2[rows], live[rows]
        with np.errstate(divide="ignore", invalid="ignore"):
            u1, u2 = (acc - pp * x[:, None]) / p, (-acc - pp * x[:, None]) / p
        lo, hi = np.where(on, np.minimum(u1, u2), -np.inf), np.where(on, np.maximum(u1, u2), np.inf)
        return lo.max(axis=1), hi.min(axis=1)

    with np.errstate(divide="ignore"):
        x_hi = np.min((v / np.abs(d1)) ** 2, axis=1)
    if lim.tool_speed is not None:
        x_hi = np.minimum(x_hi, (lim.tool_speed / np.linalg.norm(((b - a) / length)[:2])) ** 2)
    lo_b, hi_b = bounds(x_hi)
    ok = lo_b <= hi_b  # the velocity limit itself is reachable there
    x_lo = np.zeros(n)
    for _ in range(60):  # elsewhere the acceleration limits cap the speed below it: bisection
        mid = 0.5 * (x_lo + x_hi)
        lo_b, hi_b = bounds(mid)
        good = (lo_b <= hi_b) & ~ok
        x_lo = np.where(good, mid, x_lo)
        x_hi = np.where(~good & ~ok, mid, x_hi)
    x_lim = np.where(ok, x_hi, x_lo)
    fwd, bwd = np.zeros(n), np.zeros(n)
    for i in range(n - 1):
        hi_i = bounds(fwd[i : i + 1], slice(i, i + 1))[1][0]
        fwd[i + 1] = min(x_lim[i + 1], max(0.0, fwd[i] + 2 * ds * hi_i))
    bwd[-1] = 0.0
    for i in range(n - 1, 0, -1):
        lo_i = bounds(bwd[i : i + 1], slice(i, i + 1))[0][0]
        bwd[i - 1] = min(fwd[i - 1], max(0.0, bwd[i] - 2 * ds * lo_i))
    sd = np.sqrt(bwd)
    return float(np.sum(2 * ds / np.maximum(sd[:-1] + sd[1:], 1e-300)))


def _fd_ratios(cols, limits, name):
    """Largest |finite-difference speed| / v and |acceleration| / a of the written joint positions."""
    t = cols["t_s"]
    dt = float(np.median(np.diff(t)))
    unit = limits.unit
    q = np.column_stack([cols[f"{name}_{j}_{unit}"] for j in (1, 2, 3)])
    vel = np.abs(np.diff(q, axis=0)) / dt / np.asarray(limits.joint_speed)
    acc = np.abs(np.diff(q, 2, axis=0)) / dt**2 / np.asarray(limits.joint_acceleration)
    return float(vel.max()), float(acc.max())


CASES = [
    ("3RRR", paper, PAPER_PATH, "theta"),
    ("3RRR slow joints", lambda: paper(1.0, 100.0), PAPER_PATH, "theta"),
    ("3RRR weak drives", lambda: paper(5.0, 5.0), PAPER_PATH, "theta"),
    ("3RRR tool speed", lambda: paper(3.0, 30.0, 0.1), PAPER_PATH, "theta"),
    ("3RPR", rpr, RPR_PATH, "rho"),
    ("3RPR weak drives", lambda: rpr(0.5, 0.5), RPR_PATH, "rho"),
]


@pytest.mark.parametrize(("label", "make", "path", "name"), CASES, ids=[c[0] for c in CASES])
def test_written_positions_meet_the_limits_within_one_percent(label, make, path, name):
    robot = make()
    tt = retime(robot, path, dt=0.001)
    v, a = _fd_ratios(tt.columns, robot.limits, name)
    assert v <= 1.01 and a <= 1.01, (label, v, a)
    assert max(v, a) > 0.95  # and some limit binds: it is time-optimal, not merely slow
    if robot.limits.tool_speed is not None:
        xy = np.column_stack([tt.columns["x_m"], tt.columns["y_m"]])
        speed = np.linalg.norm(np.diff(xy, axis=0), axis=1) / 0.001
        assert speed.max() <= 1.01 * robot.limits.tool_speed


@pytest.mark.parametrize(("label", "make", "path", "name"), CASES, ids=[c[0] for c in CASES])
def test_trajectory_starts_and_ends_at_rest_at_the_path_ends(label, make, path, name):
    robot = make()
    tt = retime(robot, path, dt=0.002)
    c = tt.columns
    assert np.allclose([c["x_m"][0], c["y_m"][0], c["alpha_rad"][0]], path[0], atol=1e-12)
    assert np.allclose([c["x_m"][-1], c["y_m"][-1], c["alpha_rad"][-1]], path[-1], atol=1e-12)
    assert np.allclose(np.diff(c["t_s"]), 0.002) and c["t_s"][0] == 0.0 and c["t_s"][-1] == pytest.approx(tt.duration)
    for j in (1, 2, 3):
        assert c[f"d{name}_{j}_{robot.limits.unit}_s"][0] == 0.0 and c[f"d{name}_{j}_{robot.limits.unit}_s"][-1] == 0
        assert c[f"dd{name}_{j}_{robot.limits.unit}_s2"][-1] == 0.0
    q = np.column_stack([c[f"{name}_{j}_{robot.limits.unit}"] for j in (1, 2, 3)])
    # at rest by the positions too: from rest, one step covers at most a dt^2 / 2
    step = 1.01 * np.asarray(robot.limits.joint_acceleration) * 0.002**2 / 2
    assert (np.abs(q[1] - q[0]) <= step).all() and (np.abs(q[-1] - q[-2]) <= step).all()


@pytest.mark.slow
@pytest.mark.parametrize(("label", "make", "path", "name"), CASES, ids=[c[0] for c in CASES])
def test_duration_within_three_percent_of_an_independent_time_optimal_parametrization(label, make, path, name):
    robot = make()
    for a, b in zip(path[:-1], path[1:]):  # each segment from rest to rest (the default: stop at corners)
        ref = phase_plane_duration(robot, a, b)
        got = retime(robot, np.array([a, b]), dt=0.001).optimal_duration
        assert abs(got / ref - 1) <= 0.03, (label, got, ref)


def test_columns_are_todays_trajectory_then_rates():
    tt = retime(paper(), PAPER_PATH, estimator=estimator_for(PAPER_ROBOT, "first-order"))
    joints = [f"theta_{j}_rad" for j in (1, 2, 3)] + [f"beta_{j}_rad" for j in (1, 2, 3)]
    rates = [f"dtheta_{j}_rad_s" for j in (1, 2, 3)] + [f"ddtheta_{j}_rad_s2" for j in (1, 2, 3)]
    assert list(tt.columns) == ["t_s", "s_m", "x_m", "y_m", "alpha_rad", *joints, "icn", "p_f", *rates]
    r = retime(rpr(), RPR_PATH).columns
    assert [k for k in r if k.startswith(("drho", "ddrho"))] == [f"drho_{j}_m_s" for j in (1, 2, 3)] + [
        f"ddrho_{j}_m_s2" for j in (1, 2, 3)
    ]


def test_json_names_the_limits_and_where_they_bind():
    d = retime(paper(), PAPER_PATH).to_dict()
    assert d["duration_s"] > 0 and d["limits"]["joint_speed_unit"] == "rad/s" and d["corners"] == "stop at each corner"
    binds = [b for p in d["pieces"] for b in p["binding"]]
    assert {b["limit"] for b in binds} >= {"joint_speed", "joint_acceleration"}
    assert all(b["joint"].startswith("theta_") and b["s_from_m"] < b["s_to_m"] for b in binds)
    assert max(d["limit_check"].values()) <= 1.01


def test_blend_is_kept_where_it_passes_the_check_and_is_faster():
    robot = paper()
    est = estimator_for(robot, "first-order")
    loose = PathRules(est, robot.cicn, Threshold.constant(robot.cicn), "CICN", 1.0)
    blended = retime(robot, PAPER_PATH, blend=0.05, rules=loose)
    stopped = retime(robot, PAPER_PATH)
    assert [c.how for c in blended.corners] == ["blend"] * 4 and blended.duration < stopped.duration
    assert blended.to_dict()["blended_corners"] == 4 and blended.path.feasible
    v, a = _fd_ratios(blended.columns, robot.limits, "theta")
    assert v <= 1.01 and a <= 1.01
    strict = PathRules(est, robot.cicn, Threshold.constant(0.99), "threshold", 1.0)  # no arc can pass
    kept = retime(robot, PAPER_PATH, blend=0.05, rules=strict)
    assert {c.how for c in kept.corners} == {"stop"} and "fails the check" in kept.corners[0].why
    assert kept.duration == pytest.approx(stopped.duration)
