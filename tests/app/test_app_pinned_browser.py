"""In a real browser (Debian chromium, headless) at 1400 x 900: scrolled down to the result tables, the panel keeps
Plan, Stop and the status line in view (`rmp.app.pinned`), and the rows under them did scroll."""

import pytest

from rmp.report.browser import HeadlessPage, wait_connected
from tests.app.test_app import _chromium, _plan_and_wait, _wait
from tests.waiting import BROWSER_WAIT_MS

W, H = 1400, 900
SCROLL_DOWN = """() => {
  let moved = 0;
  for (const v of document.querySelectorAll(".mantine-ScrollArea-viewport")) {
    const before = v.scrollTop;
    v.scrollTop = v.scrollHeight;
    moved += v.scrollTop - before;
  }
  return moved;
}"""


def _in_view(box) -> bool:
    """Wholly inside the window (the pinning must not widen the panel's column either)."""
    return (
        box is not None
        and box["y"] >= 0
        and box["y"] + box["height"] <= H
        and box["x"] >= 0
        and box["x"] + box["width"] <= W
    )


@pytest.mark.e2e
@pytest.mark.slow
def test_plan_stop_and_the_status_line_stay_in_view_when_the_panel_scrolls(running_app):
    _chromium()
    a = running_app
    a.task_tab.planner.value = "graph"
    with HeadlessPage(f"http://127.0.0.1:{a.server.get_port()}/", width=W, height=H) as pg:
        pg.context.set_default_timeout(BROWSER_WAIT_MS)
        wait_connected(pg)
        assert _wait(lambda: len(a.server.get_clients()) == 1)
        _plan_and_wait(a)  # the result tables make the panel longer than the window
        pg.wait_for_timeout(1500)  # the pinning script runs every 0.5 s
        plan = pg.get_by_role("button", name="Plan", exact=True)
        stop = pg.get_by_role("button", name="Stop", exact=True)
        status = pg.get_by_text("Done", exact=False).first
        below = pg.get_by_role("button", name="Monte Carlo: waypoints and whole path", exact=True)
        y_below = below.bounding_box()["y"]
        assert pg.evaluate(SCROLL_DOWN) > 100  # the panel scrolled
        pg.wait_for_timeout(500)
        assert below.bounding_box()["y"] < y_below - 100  # what is under the controls moved up
        for widget in (plan, stop, status):
            assert _in_view(widget.bounding_box()), widget
        plan_box, stop_box = plan.bounding_box(), stop.bounding_box()
        assert stop_box["y"] >= plan_box["y"] + plan_box["height"] - 1  # one under the other, not overlapping
