"""JSON input read with one-line errors: a byte-order mark accepted, depth and size bounded, numbers type-checked.

Every JSON file a user gives rmp (a plan JSON, a task file) goes through `load_json`; its numbers through
`number` and its pose lists through `pose_rows`. JSON's ``true`` is not the number 1 here (in Python a bool
is an int), an integer of hundreds of digits is refused by name instead of overflowing a float, and an array
nested a hundred thousand deep is refused before it exhausts the stack.
"""

from __future__ import annotations

import json
import math
from typing import TypeGuard

import numpy as np

from rmp.errors import InvalidParameter, RmpError
from rmp.io.quoting import quote

MAX_DEPTH = 64  # arrays and objects nested in each other; a plan JSON needs 4
BOM = "\ufeff"


def _depth(obj) -> int:
    deepest, stack = 0, [(obj, 1)]
    while stack:
        o, d = stack.pop()
        if isinstance(o, (list, dict)):
            deepest = max(deepest, d)
            stack.extend((x, d + 1) for x in (o.values() if isinstance(o, dict) else o))
    return deepest


def load_json(content: bytes | str, name: str, error: type[RmpError] = InvalidParameter):
    """The object of a JSON text (UTF-8, with or without a byte-order mark); `error` (one line naming `name`) if
    it is not JSON, nests deeper than `MAX_DEPTH` or holds an integer too long to read."""
    try:
        text = content.decode("utf-8-sig") if isinstance(content, bytes) else content.removeprefix(BOM)
    except UnicodeDecodeError:
        raise error(f"{name} is not a JSON file (not UTF-8 text)") from None
    try:
        obj = json.loads(text)
    except RecursionError:
        raise error(f"{name} nests arrays or objects too deeply (at most {MAX_DEPTH} levels)") from None
    except json.JSONDecodeError as exc:
        raise error(f"{name} is not a JSON file (JSONDecodeError: {exc.msg} at line {exc.lineno})") from None
    except ValueError:  # an integer longer than Python's int conversion limit (4300 digits)
        raise error(f"{name} holds an integer of more than 4,300 digits, more than a number can be") from None
    if _depth(obj) > MAX_DEPTH:
        raise error(f"{name} nests arrays or objects too deeply (at most {MAX_DEPTH} levels)")
    return obj


def is_number(v: object) -> TypeGuard[float]:
    """A JSON number: int or float, not a bool."""
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def number(v, where: str, error: type[RmpError] = InvalidParameter) -> float:
    """A finite float from a JSON value; `error` names `where` for a bool, a string, an overflowing integer, NaN."""
    if not is_number(v):
        raise error(f"{where} must be a number, got {quote(json.dumps(v), 30)}")
    try:
        x = float(v)
    except OverflowError:
        raise error(f"{where}: the integer {quote(str(v), 30)} is too large for a number") from None
    if not math.isfinite(x):
        raise error(f"{where} must be a finite number, got {x}")
    return x


def pose_rows(v, where: str, error: type[RmpError] = InvalidParameter) -> np.ndarray:
    """A list of [x, y, alpha] (each a JSON number) as an (n, 3) float array; `error` names `where`."""
    if not isinstance(v, list) or not all(isinstance(r, list) and len(r) == 3 for r in v):
        raise error(f"{where} must be a list of [x, y, alpha] (three numbers each)")
    return np.array([[number(x, f"{where}[{i}]", error) for x in r] for i, r in enumerate(v)], float).reshape(-1, 3)
