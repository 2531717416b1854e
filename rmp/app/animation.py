"""Animating a plan in the app: Play moves the Plan tab's "Along the plan" scrubber (and with it the mechanism, the
map and the risk plot's marker) to the plan's end at the Speed chosen, on its own thread; Pause stops it where it
is. While it runs, the map follows the scrubbed point at most every `MAP_PERIOD` (a new alpha is a new texture)."""

from __future__ import annotations

import threading
import time

import numpy as np

from rmp.app.riskplot import ANIMATION_S

MAP_PERIOD = 0.25  # [s] between map refreshes while animating (a new alpha is a new texture)
MAX_FRAMES = 400  # frames of one animation along the whole plan


class Animation:
    """Play and Pause for one `rmp.app.controller.App`."""

    def __init__(self, app) -> None:
        self.app = app
        self.running = threading.Event()
        self.paused = threading.Event()
        self._last_map = 0.0

    def play(self) -> None:
        """Animate: move the scrubber along the plan (from where it is; from the start at its end)."""
        self.paused.clear()
        threading.Thread(target=self.run, daemon=True).start()

    def run(self, fps: float = 30.0) -> None:
        """Move the "Along the plan" scrubber (and with it the mechanism, the map and the risk plot's marker) to the
        end at the Speed chosen; Pause stops it where it is."""
        app = self.app
        if self.running.is_set() or app.session.result is None:
            return
        self.running.set()
        try:
            speed = float(app.run.speed.value.rstrip("x"))
            start = float(app.run.scrub.value)
            start = 0.0 if start >= 100.0 else start
            steps = max(2, min(MAX_FRAMES, int(ANIMATION_S * fps / speed)) * (100.0 - start) / 100.0)
            steps = int(steps)
            for v in np.linspace(start, 100.0, steps):
                if self.paused.is_set() or app.session.result is None:
                    break
                app.run.scrub.value = float(round(v, 3))  # fires `App.scrub`
                time.sleep(1.0 / fps)
        finally:
            self.running.clear()
            if app.scrubbing:
                app.refresh_map()  # the map at where the animation stopped

    def map_due(self) -> bool:
        """Whether the map follows the scrubbed point now: always, but at most every MAP_PERIOD while animating."""
        now = time.monotonic()
        if self.running.is_set() and now - self._last_map < MAP_PERIOD:
            return False
        self._last_map = now
        return True
