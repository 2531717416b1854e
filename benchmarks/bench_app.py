"""The app's drag path: one handle update (inverse kinematics, mechanism redraw, task check) on the server,
against a naive redraw that re-creates the mechanism's scene nodes on every update.

    python benchmarks/bench_app.py [--updates 300]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import viser  # noqa: E402

from rmp.app.controller import App  # noqa: E402
from rmp.app.launch import free_port, make_session
from rmp.app.scene_view import BLUE, GREY, ORANGE, Z_HANDLE, Z_ROBOT, at_z  # noqa: E402
from rmp.report.scene import mechanism  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--updates", type=int, default=300)
    args = ap.parse_args()
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    a = App(server, make_session("first-order", "out"))
    t = np.linspace(0, 2 * np.pi, args.updates)
    path = np.column_stack([0.08 * np.cos(t), 0.08 * np.sin(t)])
    colors = np.array([(20, 20, 20)] * 3 + [BLUE] * 3 + [ORANGE] * 3, np.uint8)
    t0 = time.perf_counter()
    for xy in path:
        a.view.handles["start"].position = (*xy, Z_HANDLE)
        a._handle_moved("start")
    fast = (time.perf_counter() - t0) / len(path)
    t0 = time.perf_counter()
    for xy in path:  # naive: new nodes every update
        mech = mechanism(a.session.m, (*xy, a.session.task.alpha))
        seg = at_z(mech.link_segments(), Z_ROBOT)
        for i, (name, color) in enumerate((("proximal", BLUE), ("distal", GREY), ("platform", ORANGE))):
            server.scene.add_line_segments(f"/naive/{name}", seg[3 * i : 3 * i + 3], color, thickness=0.005)
        server.scene.add_point_cloud("/naive/joints", a.view._joints(mech), colors, point_size=0.011)
        a.session.update(start=tuple(xy))
        a.refresh_task()
    naive = (time.perf_counter() - t0) / len(path)
    server.stop()
    out = {
        "updates": len(path),
        "drag_update_ms": round(1e3 * fast, 3),
        "max_rate_hz": round(1 / fast),
        "naive_recreate_ms": round(1e3 * naive, 3),
        "speedup_vs_naive": round(naive / fast, 2),
    }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
