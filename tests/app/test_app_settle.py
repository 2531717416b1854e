"""Typed values settle before they apply (rmp.app.settle): a browser sends every keystroke, Python's sets apply at
once, Plan applies what is pending."""

import threading
import time
from types import SimpleNamespace

import pytest

from rmp.app.settle import Settle
from rmp.report.browser import HeadlessPage, hide_software_webgl_notice, wait_connected
from tests.waiting import BROWSER_WAIT_MS, wait_until

BROWSER = SimpleNamespace(client=object())  # an event from a browser tab
PYTHON = SimpleNamespace(client=None)


def test_keystrokes_apply_once_after_the_last_and_python_at_once():
    seen, done = [], threading.Event()
    s = Settle(delay=0.15)
    for v in ("9", "90", "900"):
        s("x", lambda v=v: (seen.append(v), done.set()), BROWSER)
        time.sleep(0.02)
    assert seen == []  # nothing yet: the field is still being typed
    assert done.wait(2.0) and seen == ["900"]
    time.sleep(0.3)
    assert seen == ["900"]  # the earlier keystrokes never apply
    s("x", lambda: seen.append("py"), PYTHON)
    assert seen == ["900", "py"]  # from Python: at once


def test_flush_applies_pending_changes_and_keys_are_independent():
    seen = []
    s = Settle(delay=5.0)
    s("a", lambda: seen.append("a"), BROWSER)
    s("b", lambda: seen.append("b"), BROWSER)
    s("a", lambda: seen.append("a2"), BROWSER)
    s.flush()
    assert sorted(seen) == ["a2", "b"]
    s.flush()
    assert sorted(seen) == ["a2", "b"]  # nothing twice


@pytest.mark.e2e
@pytest.mark.slow
def test_typing_a_refused_coordinate_key_by_key_leaves_the_goal_where_it_was(app):
    a = app
    before = a.session.task.goal
    with HeadlessPage(f"http://127.0.0.1:{a.server.get_port()}/", width=1400, height=900) as page:
        page.context.set_default_timeout(BROWSER_WAIT_MS)
        wait_connected(page)
        assert wait_until(lambda: len(a.server.get_clients()) == 1)
        page.wait_for_timeout(1000)
        hide_software_webgl_notice(page)
        page.get_by_role("tab", name="Task").click()
        goal_x = page.locator(f'[id="{a.task_tab.goal_in._impl.uuid}"]')  # viser: the first input has the uuid
        goal_x.click()
        goal_x.press("Control+a")
        goal_x.press_sequentially("900", delay=60)  # 9, 90, 900: each keystroke reaches the server
        assert wait_until(lambda: "goal x = 900 mm is outside" in a.task_tab.typed_msg.content, 10)
        page.wait_for_timeout(600)
        assert a.session.task.goal == before  # never at x = 9 or 90 mm
        goal_x.press("Control+a")
        goal_x.press_sequentially("120.5", delay=60)
        assert wait_until(lambda: a.session.task.goal == (0.1205, before[1]), 10)
