"""Screenshots of the app as a newcomer sees it, for the README (docs/figures/app_*.png).

    .venv/bin/python scripts/screenshots.py [--out docs/figures]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import viser  # noqa: E402

import app as rmp_app  # noqa: E402
from rmp.browser import HeadlessPage, hide_software_webgl_notice, wait_connected  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="docs/figures")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    session = rmp_app.make_session("first-order", "out")
    server = viser.ViserServer(host="127.0.0.1", port=rmp_app.free_port(), verbose=False)
    a = rmp_app.App(server, session)
    with HeadlessPage(f"http://127.0.0.1:{server.get_port()}/", width=1500, height=1250) as page:
        wait_connected(page)
        page.wait_for_timeout(2500)

        def shot(name: str) -> None:
            hide_software_webgl_notice(page)
            page.wait_for_timeout(800)
            page.screenshot(path=str(out / f"app_{name}.png"))
            print(f"wrote {out / f'app_{name}.png'}")

        shot("start")
        a.g_max.value = 400_000
        a.stall.value = 1.0
        a.plan()
        time.sleep(2.0)
        shot("midplan")
        a.stop()
        a.g_max.value = 15_000
        a.stall.value = 0.1
        while a.session.running:
            time.sleep(0.05)
        a.plan()
        a.session.wait()
        time.sleep(0.5)
        shot("done")
        a.field.value = "conditioning"
        shot("conditioning")
        a.height.value = True
        page.wait_for_timeout(1500)
        shot("heightfield")
    server.stop()


if __name__ == "__main__":
    main()
