"""Headless Chromium for screenshots and browser tests (Playwright's Python package driving the
system's Chromium: no browser download, software WebGL).

The executable is, in order: the `executable` argument, $RMP_CHROMIUM, /usr/bin/chromium,
then `chromium` or `chromium-browser` on PATH.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import time
from pathlib import Path

from rmp.errors import RmpError

ARGS = ["--no-sandbox", "--disable-gpu"]  # software WebGL (SwiftShader); never --disable-software-rasterizer
CHROMIUM_FAMILY = re.compile(r"chromium|chrome|edge|brave|opera|vivaldi", re.IGNORECASE)  # in `--version`
VERSION_TIMEOUT = 10.0  # [s] for `PATH --version`


NO_PLAYWRIGHT = (
    "PNG screenshots need Playwright's Python package: pip install playwright (or this project with its extra, "
    "pip install '.[browser]' in the checkout), and Debian's chromium; SVG pictures need nothing more"
)


def need_playwright() -> None:
    """RmpError (`NO_PLAYWRIGHT`) unless Playwright's Python package imports: checked before any work."""
    import importlib.util

    if importlib.util.find_spec("playwright") is None:
        raise RmpError(NO_PLAYWRIGHT)


def find_chromium(executable: str | None = None) -> str:
    """Path of a Chromium executable, or RmpError saying how to get one."""
    for c in (executable, os.environ.get("RMP_CHROMIUM"), "/usr/bin/chromium"):
        if c and Path(c).is_file():
            return str(c)
    for name in ("chromium", "chromium-browser"):
        p = shutil.which(name)
        if p:
            return p
    raise RmpError(
        "no Chromium found (looked at $RMP_CHROMIUM, /usr/bin/chromium, PATH); "
        "install it with `sudo apt-get install chromium` or pass --browser PATH"
    )


def check_browser(path: str, what: str = "browser") -> str:
    """`path` if it is an executable whose `--version` names a Chromium-family browser; RmpError (one line,
    naming `what` and the path) otherwise: missing, a folder, not executable, not a program, or another program."""
    p = Path(path)
    if not p.exists():
        raise RmpError(f"{what} {path} does not exist")
    if p.is_dir():
        raise RmpError(f"{what} {path} is a folder, not a browser")
    if not os.access(p, os.X_OK):
        raise RmpError(f"{what} {path} is not executable, so not a browser")
    try:
        r = subprocess.run(
            [str(p.absolute()), "--version"], stdin=subprocess.DEVNULL, capture_output=True, timeout=VERSION_TIMEOUT
        )
    except subprocess.TimeoutExpired:
        raise RmpError(
            f"{what} {path} did not answer `--version` within {VERSION_TIMEOUT:.0f} s; not a browser"
        ) from None
    except OSError as exc:
        raise RmpError(f"{what} {path} cannot be run ({exc.strerror or type(exc).__name__}); not a browser") from None
    said = (r.stdout or r.stderr).decode(errors="replace").strip().splitlines()
    if r.returncode != 0 or not said or not CHROMIUM_FAMILY.search(said[0]):
        first = said[0][:60] if said else "nothing"
        raise RmpError(f"{what} {path} is not a Chromium browser (`--version` says {first!r}, exit {r.returncode})")
    return str(p)


class HeadlessPage:
    """A context manager: one headless Chromium page at `url` (with ``fixedDpr=1``)."""

    def __init__(self, url: str, *, width: int = 1280, height: int = 800, executable: str | None = None) -> None:
        self.url = url + ("&" if "?" in url else "?") + "fixedDpr=1"
        self.width, self.height = width, height
        self.executable = find_chromium(executable)

    def __enter__(self):
        try:
            from playwright.sync_api import Error as PlaywrightError
            from playwright.sync_api import sync_playwright
        except ImportError:
            raise RmpError(NO_PLAYWRIGHT) from None

        self._pw = sync_playwright().start()
        try:
            try:
                self._browser = self._pw.chromium.launch(executable_path=self.executable, headless=True, args=ARGS)
            except PlaywrightError as exc:  # not a browser after all: one line naming it
                why = str(exc).strip().splitlines()[0][:120] if str(exc).strip() else type(exc).__name__
                raise RmpError(f"the browser {self.executable} did not start ({why})") from None
            context = self._browser.new_context(viewport={"width": self.width, "height": self.height})
            self.page = context.new_page()  # more tabs: self.page.context.new_page()
            self.page.goto(self.url)
        except Exception:
            self._pw.stop()
            raise
        return self.page

    def __exit__(self, *exc) -> None:
        try:
            self._browser.close()
        finally:
            self._pw.stop()


def wait_connected(page, timeout: float = 30.0) -> None:
    """Wait until the viser client no longer shows "Connecting..."."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if page.get_by_text("Connecting").count() == 0 and page.locator("canvas").count() > 0:
            return
        page.wait_for_timeout(100)
    raise RmpError(f"the browser did not connect to the app within {timeout:.0f} s")


def hide_software_webgl_notice(page) -> None:
    """Hide viser's "Software WebGL rendering detected" notice (it covers part of page screenshots)."""
    page.evaluate("""() => {
        const re = /Software WebGL/i;
        for (const el of document.querySelectorAll('body *')) {
            if (!re.test(el.textContent || '')) continue;
            if ([...el.children].some(c => re.test(c.textContent || ''))) continue;  // not the deepest
            const box = el.closest('.mantine-Notification-root, [role="alert"]') || el.parentElement || el;
            box.style.display = 'none';
        }
    }""")
