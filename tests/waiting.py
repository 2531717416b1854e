"""Polling for the app's background work in tests, and a browser page on the app."""

import contextlib
import time

from rmp.report.browser import HeadlessPage, hide_software_webgl_notice, wait_connected


def wait_until(cond, timeout: float = 30.0) -> bool:
    """True as soon as cond() is true, polled every 20 ms; False after `timeout` seconds."""
    t = time.monotonic()
    while time.monotonic() - t < timeout:
        if cond():
            return True
        time.sleep(0.02)
    return False


# [ms] the longest a browser test waits for an element or a click: the suite runs on two busy workers (xdist), where
# a page under load can take tens of seconds to repaint; what a test measures it times itself
BROWSER_WAIT_MS = 90_000


@contextlib.contextmanager
def app_page(app, width: int = 1400, height: int = 900):
    """Headless Chromium on `app` (a `rmp.app.App`): connected, its one client known to the server, the scene given
    1.5 s to arrive, the software-WebGL notice hidden; yields the page."""
    with HeadlessPage(f"http://127.0.0.1:{app.server.get_port()}/", width=width, height=height) as page:
        page.context.set_default_timeout(BROWSER_WAIT_MS)
        wait_connected(page)
        assert wait_until(lambda: len(app.server.get_clients()) == 1)
        page.wait_for_timeout(1500)
        hide_software_webgl_notice(page)
        yield page
