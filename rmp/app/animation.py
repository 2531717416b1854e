"""Animating a plan in the app: Play moves the Plan tab's "Along the plan" scrubber (and with it the mechanism, the
map, the risk plot's and the velocity plot's markers) to the plan's end in real time times the Speed chosen, on its
own thread; Pause stops it where it is. With [limits] the scrubber follows the timed trajectory (the point reached
at time t, `rmp.session.timing.Playback`); without, the whole plan takes `UNTIMED_S` / speed, linear in arc length.
Frames are set by the wall clock: a slow frame is skipped over, not slowed down. While it runs, the map follows the
scrubbed point at most every `MAP_PERIOD` (a new alpha is a new texture)."""

from __future__ import annotations

import threading
import time

from rmp.errors import RmpError
from rmp.session.timing import Playback, parse_speed

MAP_PERIOD = 0.25  # [s] between map refreshes while animating (a new alpha is a new texture)


class Animation:
    """Play and Pause for one `rmp.app.controller.App`."""

    def __init__(self, app) -> None:
        self.app = app
        self.running = threading.Event()
        self.paused = threading.Event()
        self._last_map = 0.0
        self.last: Playback | None = None  # the run under way (or the last one)

    def play(self) -> None:
        """Animate: move the scrubber along the plan (from where it is; from the start at its end)."""
        self.paused.clear()
        threading.Thread(target=self.run, daemon=True).start()

    def playback(self, speed: float | None = None) -> Playback | None:
        """The run Play starts now: from the scrubber (the start when it is at the end) at `speed` (default: the
        Speed dropdown's), along the plan's timing where it has one; None without a plan."""
        app = self.app
        if app.session.result is None:
            return None
        try:
            timing = app.session.timing()
        except RmpError:  # a plan that cannot be timed (no length) animates as without [limits]
            timing = None
        start = float(app.run.scrub.value) / 100.0
        return Playback(timing, 0.0 if start >= 1.0 else start, speed or parse_speed(app.run.speed.value))

    def run(self, fps: float = 30.0, speed: float | None = None) -> None:
        """Move the "Along the plan" scrubber to the end in real time (times `speed`, default the Speed dropdown's);
        Pause stops it where it is."""
        app = self.app
        if self.running.is_set():
            return
        pb = self.playback(speed)
        if pb is None:
            return
        self.running.set()
        self.last = pb
        try:
            t0 = time.monotonic()
            frame = 0  # the frame index shown last: each pass waits for a later one (a slow frame skips some)
            while not self.paused.is_set() and app.session.result is not None:
                elapsed = time.monotonic() - t0
                done = elapsed >= pb.wall_s
                app.run.scrub.value = float(round(100.0 * pb.fraction(pb.wall_s if done else elapsed), 3))
                if done:
                    break
                frame = max(frame + 1, int(elapsed * fps) + 1)
                time.sleep(max(0.0, frame / fps - (time.monotonic() - t0)))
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
