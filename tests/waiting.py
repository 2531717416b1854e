"""Polling for the app's background work in tests."""

import time


def wait_until(cond, timeout: float = 30.0) -> bool:
    """True as soon as cond() is true, polled every 20 ms; False after `timeout` seconds."""
    t = time.monotonic()
    while time.monotonic() - t < timeout:
        if cond():
            return True
        time.sleep(0.02)
    return False
