"""Hover over the map: the browser reports where the pointer is, and the server reads the map there.

viser 1.1 sends the server clicks and drags but no pointer moves. This module adds them: a short script, sent to
every browser that connects (viser's `RunJavascriptMessage`, the way viser itself loads plotly.js), listens for
pointer moves over the 3D canvas (at most one report every `REPORT_MS`, none while a button is held: a drag turns
the camera) and writes the pointer's canvas position (u, v in 0..1, OpenCV image coordinates) into a text
input of the panel, hidden by the script; viser sends that input's value to the server like any other edit.
The server turns (u, v) into a ray through the camera of that browser (`pixel_ray`) and calls `on_ray` with
it (`rmp.app.readout.MapProbe` reads the map where the ray meets it). The input is shared by every tab, as all
the app's state is: when two tabs hover at the same moment, one report can be cast through the other tab's
camera (one wrong reading, replaced by the next report). A browser without the script (another
viser version) still has the click readout of `rmp.app.readout`.
"""

from __future__ import annotations

import threading

import numpy as np
from viser import _messages  # viser's message classes: RunJavascriptMessage is not public API

LABEL = "Map pointer"  # the hidden input's label
REPORT_MS = 60  # [ms] between two reports of the pointer (about 16 a second)
OUT = "out"  # what the script reports when the pointer leaves the canvas

SCRIPT_TEMPLATE = """
(() => {
  if (window.__rmpHover) return;
  window.__rmpHover = true;
  const setValue = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, "value").set;
  let input = null, last = 0, timer = null, queued = null;
  const find = () => {
    if (input && document.contains(input)) return input;
    const label = document.querySelector('label[for="%(uuid)s"]');  // viser labels an input by its uuid
    const row = label && label.closest(".mantine-Flex-root");
    input = row ? row.querySelector("input") : null;
    if (input) (row.parentElement || row).style.display = "none";
    return input;
  };
  const send = (text) => {
    const i = find();
    if (!i || i.value === text) return;
    setValue.call(i, text);
    i.dispatchEvent(new Event("input", { bubbles: true }));
  };
  const report = (text) => {
    const now = performance.now();
    if (now - last >= %(ms)d) { last = now; send(text); return; }
    queued = text;
    if (!timer) timer = setTimeout(() => { timer = null; last = performance.now(); send(queued); }, %(ms)d);
  };
  const attach = () => {
    if (!find()) { setTimeout(attach, 300); return; }
    setInterval(find, 1000);  // the panel can be drawn anew (a narrow window): hide the input again
    let over = false;
    window.addEventListener("pointermove", (e) => {
      const c = e.target;
      const onCanvas = c instanceof HTMLCanvasElement && c.clientWidth > 100;  // the 3D view, not a plot
      if (!onCanvas) { if (over) { over = false; report("%(out)s"); } return; }
      over = true;
      if (e.buttons) return;
      const r = c.getBoundingClientRect();
      report(((e.clientX - r.left) / r.width).toFixed(5) + "," + ((e.clientY - r.top) / r.height).toFixed(5));
    }, true);
  };
  attach();
})();
"""


def quat_matrix(wxyz) -> np.ndarray:
    """The rotation matrix (3, 3) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = np.asarray(wxyz, float) / np.linalg.norm(wxyz)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def pixel_ray(position, wxyz, fov: float, aspect: float, u: float, v: float) -> tuple[np.ndarray, np.ndarray]:
    """(origin, direction) in world coordinates [m] of the ray through canvas point (u, v) (0..1, OpenCV image
    coordinates: u right, v down) of a pinhole camera at `position` with orientation `wxyz` (camera frame: +x
    right, +y down, +z forward, viser's convention), vertical field of view `fov` [rad], `aspect` = width / height.
    """
    t = np.tan(0.5 * float(fov))
    d_cam = np.array([(2.0 * u - 1.0) * t * aspect, (2.0 * v - 1.0) * t, 1.0])
    d = quat_matrix(wxyz) @ d_cam
    return np.asarray(position, float), d / np.linalg.norm(d)


def parse_report(text: str) -> tuple[float, float] | None:
    """(u, v) from the script's "u,v" report; None for "out" or anything else."""
    parts = str(text).split(",")
    if len(parts) != 2:
        return None
    try:
        u, v = float(parts[0]), float(parts[1])
    except ValueError:
        return None
    return (u, v) if 0.0 <= u <= 1.0 and 0.0 <= v <= 1.0 else None


def run_script(client, source: str) -> bool:
    """Run `source` (JavaScript) in one browser, as viser loads plotly.js; False where viser's internals are not as
    expected (another version: nothing is sent)."""
    try:
        client._websock_connection.queue_message(_messages.RunJavascriptMessage(source=source))
    except (AttributeError, TypeError):
        return False
    return True


class HoverBridge:
    """The hidden input and the script; `on_ray(origin, direction)` (world coordinates [m]) is called with the
    ray under the pointer, `on_leave()` when the pointer leaves the 3D view."""

    def __init__(self, server, gui, on_ray, on_leave=None) -> None:
        self.on_ray, self.on_leave = on_ray, on_leave
        self._lock = threading.Lock()
        self.input = gui.add_text(LABEL, initial_value="")
        self.script = SCRIPT_TEMPLATE % {"uuid": self.input._impl.uuid, "ms": REPORT_MS, "out": OUT}
        self.input.on_update(self._moved)
        server.on_client_connect(self._send_script)  # also runs for the tabs already connected

    def _send_script(self, client) -> None:
        """The script to one browser; where viser's internals are not as expected (another version), the input
        is hidden and the click readout is what remains."""
        if not run_script(client, self.script):
            self.input.visible = False

    def _moved(self, event) -> None:
        """One report: viser runs these callbacks on a thread pool, in any order, so each reads the newest value
        under the lock and the last one shown is the newest."""
        with self._lock:
            if self.input.value == OUT and self.on_leave is not None:
                self.on_leave()
                return
            uv = parse_report(self.input.value)
            client = event.client
            if uv is None or client is None:
                return
            cam = client.camera
            try:
                pose = (cam.position, cam.wxyz, cam.fov, cam.aspect)
            except AssertionError:  # viser has no camera state from that browser yet
                return
            self.on_ray(*pixel_ray(*pose, *uv))
