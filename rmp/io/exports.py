"""Server-side exports that never overwrite: a free file name, and PNG bytes of an image."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from PIL import Image


def unique_path(folder: Path, stem: str, suffix: str) -> Path:
    """folder/stem.suffix, or stem-1, stem-2, ... if taken: nothing is ever overwritten."""
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / f"{stem}{suffix}"
    k = 1
    while p.exists():
        p = folder / f"{stem}-{k}{suffix}"
        k += 1
    return p


def png_bytes(image: np.ndarray) -> bytes:
    """An RGB(A) uint8 image (H, W, 3|4) as PNG file bytes."""
    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image)).save(buf, format="PNG")
    return buf.getvalue()
