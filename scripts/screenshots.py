"""Screenshots of the app as a newcomer sees it at 1400 x 900, for the README (docs/figures/app_*.png).

    .venv/bin/python scripts/screenshots.py [--out docs/figures]

app_start, app_midplan (a GA run: Plan / Stop, progress and convergence together), app_done (a graph
plan and its tables), app_conditioning, app_compare (Compare strategies on the paper's task 1, the Plans
table), app_compare_picture (what Download picture sends as PNG 2x for that view: the cropped render, legend,
contour and caption) and app_figure.svg (Download picture as SVG after the graph plan: the vector figure for a
paper, drawn by `rmp.report.figure` without a browser); then the headless pictures (`app.py --headless --screenshot`):
app_headless_task1, app_headless_turning and 3rpr_app_headless.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import viser  # noqa: E402

from rmp.app.controller import App  # noqa: E402
from rmp.app.launch import free_port, make_session
from rmp.app.pictures import png_picture, svg_bytes  # noqa: E402
from rmp.report.browser import HeadlessPage, hide_software_webgl_notice, wait_connected  # noqa: E402


def wait(cond, timeout: float = 120.0) -> None:
    t = time.monotonic()
    while not cond():
        if time.monotonic() - t > timeout:
            raise TimeoutError("the app did not get there in time")
        time.sleep(0.05)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="docs/figures")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    session = make_session("first-order", "out")
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    a = App(server, session)
    tt = a.task_tab
    with HeadlessPage(f"http://127.0.0.1:{server.get_port()}/", width=1400, height=900) as page:
        wait_connected(page)
        page.wait_for_timeout(2500)

        def shot(name: str) -> None:
            hide_software_webgl_notice(page)
            page.wait_for_timeout(1000)
            page.screenshot(path=str(out / f"app_{name}.png"))
            print(f"wrote {out / f'app_{name}.png'}")

        def tab(name: str) -> None:
            page.get_by_role("tab", name=name).click()

        shot("start")
        tt.planner.value = "ga"
        tt.g_max.value, tt.stall.value = 400_000, 1.0
        a.plan()
        time.sleep(2.5)
        shot("midplan")
        a.stop()
        wait(lambda: not session.running)
        tt.planner.value = "graph"
        tt.g_max.value, tt.stall.value = 15_000, 0.1
        a.plan()
        wait(lambda: not session.running and "Done" in a.run.status.content)
        a.verify()
        a.run.scrub.value = 40.0  # the mechanism, the map and the risk plot's marker at 40 % of the plan
        page.mouse.move(560, 330, steps=4)  # the pointer over the map: the readout under the legend
        wait(lambda: a.probe.point is not None, 10)
        shot("done")
        (out / "app_figure.svg").write_bytes(svg_bytes(a))
        print(f"wrote {out / 'app_figure.svg'}")
        a.map_tab.field.value = "conditioning"
        tab("Map")
        shot("conditioning")
        a.map_tab.field.value = "failure"
        a.compare.compare_strategies()  # paper task 1 (the app's default task)
        wait(lambda: not session.running and "compared strategies" in a.run.status.content)
        wait(lambda: not a.book.pending())
        tab("Compare")
        shot("compare")
        client = next(iter(server.get_clients().values()))
        (out / "app_compare_picture.png").write_bytes(png_picture(a, client, 2))
        print(f"wrote {out / 'app_compare_picture.png'}")
    server.stop()
    headless(out)


HEADLESS = {  # the README's headless pictures: name -> app.py arguments
    "app_headless_task1.png": ["--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/6"],
    "app_headless_turning.png": ["--start", "0.148", "-0.0442", "-0.3119", "--goal", "-0.2465", "-0.0616", "0.4586"],
    "3rpr_app_headless.png": [
        "--robot",
        "assets/robots/3rpr.toml",
        "--start",
        "-0.23",
        "-0.05",
        "0",
        "--goal",
        "-0.06",
        "-0.12",
        "0",
    ],
}


def headless(out: Path) -> None:
    """`app.py --headless --screenshot` for each of HEADLESS (overwriting: these are the README's figures)."""
    root = Path(__file__).resolve().parent.parent
    for name, task in HEADLESS.items():
        subprocess.run(
            [sys.executable, str(root / "app.py"), "--headless", *task, "--screenshot", str(out / name), "--force"],
            check=True,
            cwd=root,
        )
        print(f"wrote {out / name}")


if __name__ == "__main__":
    main()
