"""The app with a robot that has [limits] (issue "Timed trajectories"): the Plan tab's duration, the joint-velocity
plot linked to the scrubber, Animate in real time along the timed trajectory, and the timed CSV download; without
[limits] the tab says there is no timing and the untimed behaviour stays."""

import csv
import io
import time
from pathlib import Path

import numpy as np
import pytest

from rmp.app.velocityplot import plot_data, plot_rows
from rmp.session.timing import NO_LIMITS
from tests.conftest import open_app
from tests.waiting import wait_until

LIMITS_ROBOT = Path(__file__).resolve().parents[1] / "data" / "paper_limits.toml"


@pytest.fixture()
def timed_app(tmp_path):
    with open_app(tmp_path, str(LIMITS_ROBOT)) as a:
        a.task_tab.planner.value = "graph"
        assert a.plan() and wait_until(lambda: "Done" in a.run.status.content, 60)
        yield a


def _csv(text):
    rows = list(csv.reader(io.StringIO(text)))
    return rows[0], np.array(rows[1:], float)


def test_plot_rows_keep_the_ends_and_at_most_the_points_asked():
    idx = plot_rows(1568, 600)
    assert idx[0] == 0 and idx[-1] == 1567 and len(idx) <= 600 and np.all(np.diff(idx) > 0)
    assert list(plot_rows(5, 600)) == [0, 1, 2, 3, 4]


@pytest.mark.slow
def test_the_plan_tab_shows_the_duration_the_velocity_plot_and_the_timed_csv(timed_app):
    a = timed_app
    timing = a.session.timing()
    assert timing is not None and timing.duration > 0.5
    assert f"Duration {timing.duration:.3f} s" in a.run.duration.content
    v = a.run.velocity
    assert v.plot.visible and v.heading.visible
    data = v.plot.data
    assert len(data) == 13 and data[0][0] == 0.0 and data[0][-1] == pytest.approx(timing.duration)
    assert np.all(data[4] == 3.0) and np.all(data[7] == -3.0)  # +-joint_speed drawn
    assert np.isfinite(data[10]).sum() == 1 and data[0][np.isfinite(data[10])][0] == 0.0  # the marker at t = 0
    a.run.scrub.value = 50.0  # the scrubber moves the velocity marker to the time at half the arc length
    t_half = timing.time_at(0.5)
    assert abs(v.plot.data[0][np.isfinite(v.plot.data[10])][0] - t_half) <= timing.duration / 500
    assert plot_data(timing, t_half)[0] == pytest.approx(v.plot.data[0])
    head, rows = _csv(a.files.payload("trajectory")[1].decode())
    want = list(timing.timed.columns)  # the columns of `rmp plan --timing --trajectory`
    assert head == want and head[0] == "t_s" and head[-1] == "ddtheta_3_rad_s2" and "icn" in head
    assert rows[-1, 0] == pytest.approx(timing.duration) and len(rows) == len(timing.t)


@pytest.mark.slow
def test_animate_follows_the_timed_trajectory_in_real_time(timed_app):
    a = timed_app
    timing = a.session.timing()
    fractions = []  # (when, fraction of the arc length) of each frame
    a.run.scrub.on_update(lambda _e: fractions.append((time.monotonic(), float(a.run.scrub.value) / 100)))
    assert a.run.speed.value == "1x"
    a.run.speed.value = "2x"
    t0 = time.monotonic()
    a.animation.run()
    wall = time.monotonic() - t0
    assert a.animation.last.timing is timing
    assert timing.duration / 2 - 0.05 <= wall <= timing.duration / 2 + 0.6  # real time at 2x
    assert fractions[-1][1] == pytest.approx(1.0) and len(fractions) > 10
    for when, f in fractions[1:-1]:  # each frame shows the point the timed motion reaches then (at 2x)
        t = 2 * (when - t0)
        assert timing.time_at(f) == pytest.approx(t, abs=0.15), (t, f)


@pytest.mark.slow
def test_without_limits_the_tab_says_there_is_no_timing_and_the_csv_is_untimed(running_app):
    a = running_app
    a.task_tab.planner.value = "graph"
    assert a.plan() and wait_until(lambda: "Done" in a.run.status.content, 60)
    assert a.session.timing() is None and NO_LIMITS in a.run.duration.content
    assert not a.run.velocity.plot.visible
    head, _ = _csv(a.files.payload("trajectory")[1].decode())
    assert head[0] == "s_m" and "t_s" not in head
    pb = a.animation.playback()
    assert pb.timing is None and pb.wall_s == pytest.approx(6.0)
