"""The app's Tolerances tab (rmp.app.panels.tolerances) through the App object, no browser."""

import time

import pytest

from rmp.io.robot import load_robot


def test_eps_takes_seven_decimals_and_n_s_none(running_app):
    """viser takes an input's decimals from its initial value and step unless `precision` is set: EPS 0.1 % with
    step 0.01 would take two, and 0.0000125 % could not be typed."""
    tt = running_app.tolerances
    assert (tt.eps.precision, tt.samples.precision) == (7, 0)


@pytest.mark.slow
def test_tolerances_tab_allocates_off_the_gui_thread_and_writes_the_robot_file(running_app):
    a = running_app
    tt = a.tolerances
    assert not tt.start() and "Plan first" in tt.status.content  # no plan yet
    a.plan()  # paper task 1 is the app's start task; the graph planner
    a.session.wait(30)
    assert a.session.result is not None
    tt.eps.value = 80.0  # typed out of range: refused in one line, not clamped
    assert not tt.start() and "**Not started:** EPS = 80 % is outside (0, 50] %" in tt.status.content
    tt.eps.value = 0.1
    tt.samples.value = 20_000
    seen = []
    t = time.monotonic()
    assert tt.start()
    assert time.monotonic() - t < 0.5 and tt.running  # the click returns at once; the work runs in a thread
    while tt.running:
        seen.append(tt.progress.value)
        time.sleep(0.05)
    tt.wait(60)
    r = tt.result
    assert r is not None and 0.8 < r.scale < 1.1 and r.failures <= r.c_max
    assert f"k = {r.scale:.4g}" in tt.status.content and "mm" in tt.status.content
    assert tt.eps.value == 0.1 and r.eps == 0.001 and "≤ 0.1 %" in tt.status.content  # EPS in % on screen
    assert " m " not in tt.status.content and "m (min ICN" not in tt.status.content
    assert tt.progress.value == 100.0 and any(0 < v < 100 for v in seen)
    assert tt.chart.image.shape[0] > 100 and not tt.write_btn.disabled
    p1, p2 = tt.write(), tt.write()
    assert p1 != p2 and p1.parent == a.session.out_dir and p2.name == "robot_tolerances-1.toml"  # never overwritten
    written = load_robot(p1)
    assert written.uncertainty == r.uncertainty and written.manipulator == a.session.robot.manipulator
