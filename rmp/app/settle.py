"""Typed values from a browser arrive key by key: typing 900 into a field sends 9, 90, then 900. Applied one by one,
the endpoint would jump to x = 9 mm and stay there when 900 is refused. `Settle` applies a field's change only
when no other change to that field came for `SETTLE_S` seconds; a change made from Python (no client: tests,
task files) applies at once, and `flush` applies what is pending (Plan does, so a click right after typing
plans what was typed)."""

from __future__ import annotations

import threading
from collections.abc import Callable

SETTLE_S = 0.4  # [s] a typed field is applied this long after its last keystroke


class Settle:
    """Per-key debounce of GUI callbacks (see the module docstring)."""

    def __init__(self, delay: float = SETTLE_S) -> None:
        self.delay = float(delay)
        self._pending: dict[str, tuple[threading.Timer, Callable[[], object]]] = {}
        self._lock = threading.Lock()

    def __call__(self, key: str, apply: Callable[[], object], event: object) -> None:
        """Run `apply()` now if `event` comes from Python, else `delay` seconds after the last call for `key`."""
        if getattr(event, "client", None) is None:
            self._cancel(key)
            apply()
            return
        timer = threading.Timer(self.delay, self._fire, args=(key,))
        timer.daemon = True
        with self._lock:
            old = self._pending.pop(key, None)
            self._pending[key] = (timer, apply)
        if old is not None:
            old[0].cancel()
        timer.start()

    def _cancel(self, key: str) -> None:
        with self._lock:
            old = self._pending.pop(key, None)
        if old is not None:
            old[0].cancel()

    def _fire(self, key: str) -> None:
        with self._lock:
            entry = self._pending.pop(key, None)
        if entry is not None:
            entry[1]()

    def flush(self) -> None:
        """Apply every pending change now."""
        with self._lock:
            pending, self._pending = self._pending, {}
        for timer, apply in pending.values():
            timer.cancel()
            apply()
