"""The session's timing (`rmp.session.timing`): time and arc length read both ways, a run of Animate in real time
(along the timed trajectory with [limits], the whole plan in UNTIMED_S without), and the Plan tab's line."""

import numpy as np
import pytest

from rmp.errors import InvalidParameter
from rmp.io.robot import load_robot
from rmp.session.timing import SPEEDS, UNTIMED_S, Playback, parse_speed, plan_timing
from tests.app.test_app_timing import LIMITS_ROBOT

PATH = np.array([[-0.045, 0.215, np.pi / 6], [-0.0675, 0.1275, np.pi / 6], [0.055, -0.1325, np.pi / 6]])


@pytest.fixture(scope="module")
def timing():
    return plan_timing(load_robot(str(LIMITS_ROBOT)), PATH)


def test_a_robot_without_limits_has_no_timing():
    assert plan_timing(load_robot(None), PATH) is None


def test_time_and_fraction_are_inverse_and_start_and_end_at_rest(timing):
    assert timing.duration == pytest.approx(timing.t[-1]) and timing.duration > 0.5
    assert timing.fraction_at(0.0) == 0.0 and timing.fraction_at(timing.duration) == pytest.approx(1.0)
    assert timing.fraction_at(-1.0) == 0.0 and timing.fraction_at(timing.duration + 5) == pytest.approx(1.0)
    for f in (0.05, 0.3, 0.5, 0.77, 0.99):
        assert timing.fraction_at(timing.time_at(f)) == pytest.approx(f, abs=1e-6)
    ts = np.linspace(0, timing.duration, 50)
    assert np.all(np.diff([timing.fraction_at(t) for t in ts]) >= 0)  # forward only
    v = timing.velocities()
    assert list(v) == [f"dtheta_{j}_rad_s" for j in (1, 2, 3)]
    assert all(abs(c[0]) < 1e-9 and abs(c[-1]) < 1e-9 for c in v.values())
    assert max(np.abs(c).max() for c in v.values()) <= 3.0 * 1.01  # the joint speed limit


def test_the_corner_is_a_stop(timing):
    """Stop at corners (the default): the joints are at rest where the path turns."""
    corner = timing.time_at(float(timing.timed.columns["s_m"][0]) + 0.0)  # 0: the start
    assert corner == 0.0
    s = timing.timed.columns["s_m"]
    k = int(np.argmin(np.abs(s - np.linalg.norm(PATH[1, :2] - PATH[0, :2]))))
    assert max(abs(c[k]) for c in timing.velocities().values()) < 0.05  # [rad/s], 1 ms from the corner


def test_playback_runs_in_real_time_times_the_speed(timing):
    pb = Playback(timing, 0.0, 1.0)
    assert pb.wall_s == pytest.approx(timing.duration)
    half = timing.duration / 2
    assert pb.fraction(half) == pytest.approx(timing.fraction_at(half)) and pb.plan_time(half) == pytest.approx(half)
    fast = Playback(timing, 0.0, 10.0)
    assert fast.wall_s == pytest.approx(timing.duration / 10) and fast.fraction(half / 10) == pytest.approx(
        pb.fraction(half)
    )
    slow = Playback(timing, 0.0, 0.1)
    assert slow.wall_s == pytest.approx(10 * timing.duration)
    mid = Playback(timing, 0.5, 1.0)  # from the scrubber's point: the time left from there
    assert mid.wall_s == pytest.approx(timing.duration - timing.time_at(0.5)) and mid.fraction(0) == pytest.approx(0.5)
    assert pb.fraction(timing.duration + 1) == pytest.approx(1.0)


def test_playback_without_limits_keeps_the_untimed_run():
    pb = Playback(None, 0.0, 1.0)
    assert pb.wall_s == UNTIMED_S and pb.fraction(UNTIMED_S / 2) == pytest.approx(0.5)
    assert Playback(None, 0.0, 2.0).wall_s == UNTIMED_S / 2 and Playback(None, 0.25, 1.0).wall_s == 0.75 * UNTIMED_S


def test_speeds_span_a_tenth_to_ten_times_real_time(timing):
    assert SPEEDS[0] == "0.1x" and SPEEDS[-1] == "10x" and "1x" in SPEEDS
    assert [parse_speed(s) for s in SPEEDS] == sorted(parse_speed(s) for s in SPEEDS)
    with pytest.raises(InvalidParameter, match="speed"):
        parse_speed("3x")
    line = timing.summary()
    assert f"Duration {timing.duration:.3f} s" in line and "3 rad/s" in line and "30 rad/s^2" in line
