"""Every command's output is what it was: each stored golden key has the same value (tests/golden.py).

Integers, booleans, strings, keys and list lengths must match exactly; floats to a relative tolerance of 1e-12
(RTOL): another CPU rounds the last bits differently (0.13450070419400537 against 0.1345007041940055 on an
AVX2 machine). A plan's waypoints may move more than that only where a float tie between two equally short
routes breaks the other way; the message then says so, naming the waypoint.
"""

import json
import math

import pytest

from tests.golden import GOLDEN, RUNS, run

RTOL = 1e-12
ATOL = 1e-15  # for values that are zero in one run and a rounding residue in the other


def _close(a: float, b: float) -> bool:
    return a == b or (math.isfinite(a) and math.isfinite(b) and abs(a - b) <= ATOL + RTOL * max(abs(a), abs(b)))


def _same(stored, now, where: str) -> list[str]:
    """Differences where `now` does not hold `stored` (new keys in `now` are allowed)."""
    if isinstance(stored, dict):
        if not isinstance(now, dict):
            return [f"{where}: {type(now).__name__} instead of an object"]
        diffs = []
        for k, v in stored.items():
            diffs += [f"{where}.{k}: missing"] if k not in now else _same(v, now[k], f"{where}.{k}")
        return diffs
    if isinstance(stored, list):
        if not isinstance(now, list) or len(now) != len(stored):
            return [f"{where}: list of {len(stored)} changed"]
        return [d for i, (a, b) in enumerate(zip(stored, now)) for d in _same(a, b, f"{where}[{i}]")]
    if isinstance(stored, float) and isinstance(now, (int, float)) and not isinstance(now, bool):
        if _close(stored, float(now)):
            return []
        if ".waypoints[" in where:
            return [
                f"{where}: {stored!r} -> {now!r} (a waypoint moved: a float tie between equally short routes may "
                "break the other way on this CPU; every other key still holds)"
            ]
        return [f"{where}: {stored!r} -> {now!r} (beyond rtol {RTOL:g})"]
    if type(stored) is not type(now) or stored != now:
        return [f"{where}: {stored!r} -> {now!r}"]
    return []


def test_comparison_tolerates_last_bits_and_nothing_more():
    assert _same({"p": 0.13450070419400537}, {"p": 0.1345007041940055}, "x") == []
    assert _same({"p": 0.1345}, {"p": 0.1346}, "x") != []
    assert _same({"n": 3}, {"n": 4}, "x") != [] and _same({"ok": True}, {"ok": 1}, "x") != []
    assert _same({"s": "a"}, {"s": "b"}, "x") != [] and _same({"l": [1.0]}, {"l": [1.0, 2.0]}, "x") != []
    assert "float tie" in _same({"waypoints": [[0.1]]}, {"waypoints": [[0.2]]}, "plan")[0]


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("golden")


@pytest.mark.parametrize("name", list(RUNS))
def test_command_output_unchanged(name, folder):
    stored = json.loads((GOLDEN / f"{name}.json").read_text())
    assert _same(stored, run(name, folder), name) == []
