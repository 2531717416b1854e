"""Every command's output is what it was: each stored golden key has the same value (tests/golden.py)."""

import json

import pytest

from tests.golden import GOLDEN, RUNS, run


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
    return [] if stored == now else [f"{where}: {stored!r} -> {now!r}"]


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("golden")


@pytest.mark.parametrize("name", list(RUNS))
def test_command_output_unchanged(name, folder):
    stored = json.loads((GOLDEN / f"{name}.json").read_text())
    assert _same(stored, run(name, folder), name) == []
