"""Progress on the terminal, shared by both front doors (`rmp` and ``app.py``): tqdm bars on stderr, and a
robot's map built on first use with one line saying so and a bar."""

from __future__ import annotations

import sys
from pathlib import Path

from tqdm import tqdm

from rmp.io.assets import map_for
from rmp.io.cache import cache_dir
from rmp.io.quoting import escape


def progress_bar(total: int, desc: str, unit: str = "cell") -> tqdm:
    """A progress bar on stderr."""
    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True, mininterval=0.5)


def robot_map(robot, path: str | Path | None = None):
    """The robot's map (`path`, the shipped one, or built on first use with a progress bar and cached)."""
    bar = None

    def progress(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            print(
                f"rmp: building the map of {escape(robot.name)} ({robot.hash}) once; it is cached in {cache_dir()}",
                file=sys.stderr,
            )
            bar = progress_bar(total, "map (first use)")
        bar.n = done
        bar.refresh()

    try:
        return map_for(robot, path=Path(path) if path else None, progress=progress)
    finally:
        if bar is not None:
            bar.close()
