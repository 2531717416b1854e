"""The on-disk caches stay under their cap, least recently used out first, touch only their own files, and
`rmp cache` lists and clears them; a plan rebuilt after a clear is the same bit for bit."""

import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import rmp.maps.failure_map
from rmp.cli import main
from rmp.errors import InvalidParameter
from rmp.io import assets, cache
from rmp.io.cache import FIELDS, MAPS, max_mb
from rmp.io.robot import load_robot
from rmp.maps.failure_map import MapSpec
from rmp.planning import field
from tests.golden import strip_times

ROOT = Path(__file__).resolve().parents[2]

T = ["--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/6"]
KB = 1000


@pytest.fixture()
def tmp_cache(tmp_path, monkeypatch):
    """An empty cache folder ($RMP_CACHE) and empty in-memory field caches."""
    monkeypatch.setenv("RMP_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv(cache.MAX_MB_ENV, raising=False)
    monkeypatch.setattr(field, "_FIELDS", {})
    monkeypatch.setattr(field, "_CLEAR", {})
    return tmp_path / "cache"


def _name(i: int) -> str:
    return f"icn-{i:024x}.npz"


def _put(i: int, kb: int = 100) -> bool:
    """Store a field file of about `kb` kB (random bytes: incompressible) under name i."""
    data = np.random.default_rng(i).integers(0, 255, kb * KB, dtype=np.uint8)
    return FIELDS.store(FIELDS.file(_name(i)), lambda tmp: np.savez(tmp, icn=data))


def _age(path, seconds_ago: float) -> None:
    t = time.time() - seconds_ago
    os.utime(path, (t, t))


def _total(folder) -> int:
    return sum(p.stat().st_size for p in folder.iterdir() if FIELDS.entry.fullmatch(p.name))


def test_the_cap_holds_after_writes_that_exceed_it(tmp_cache, monkeypatch):
    monkeypatch.setenv(cache.MAX_MB_ENV, "0.35")  # room for three files of 100 kB, not four
    for i in range(8):
        assert _put(i)
        assert _total(tmp_cache / "fields") <= 350 * KB
    names = sorted(p.name for p in (tmp_cache / "fields").iterdir())
    assert names == [_name(5), _name(6), _name(7)]  # the last three written
    assert FIELDS.usage().files == 3 and FIELDS.usage().other_files == 0  # no temporary left behind


def test_a_file_read_recently_survives_and_an_older_one_goes(tmp_cache, monkeypatch):
    monkeypatch.setenv(cache.MAX_MB_ENV, "0.35")
    for i in range(3):
        assert _put(i)
        _age(FIELDS.file(_name(i)), 1000 - 100 * i)  # written long ago, 0 first
    got = field._load(FIELDS.file(_name(0)), ("icn",))  # a read of the oldest one
    assert got is not None and got["icn"].size == 100 * KB
    assert _put(3)
    left = {p.name for p in (tmp_cache / "fields").iterdir()}
    assert left == {_name(0), _name(2), _name(3)}  # 1 was used longest ago


def test_files_outside_the_pattern_or_the_folder_are_never_touched(tmp_cache, tmp_path, monkeypatch):
    fields = tmp_cache / "fields"
    fields.mkdir(parents=True)
    outside = tmp_path / "outside"
    outside.mkdir()
    victim = outside / _name(99)  # a name of the cache's own form, outside it
    victim.write_bytes(b"x" * 200 * KB)
    mine = {
        "notes.txt": b"x" * 200 * KB,
        "icn-short.npz": b"x" * 200 * KB,
        _name(1) + ".bak": b"x" * 200 * KB,
        "clear-" + "z" * 24 + ".npz": b"x" * 200 * KB,
    }
    for name, data in mine.items():
        (fields / name).write_bytes(data)
    os.symlink(victim, fields / _name(98))  # a link with an entry's name: neither followed nor removed
    sub = fields / "sub"
    sub.mkdir()
    (sub / _name(97)).write_bytes(b"x" * 200 * KB)
    (tmp_cache / _name(96)).write_bytes(b"x" * 200 * KB)  # in the cache's root, not in the folder
    before = {
        p: (p.lstat().st_size, p.lstat().st_mtime_ns) for p in tmp_path.rglob("*") if p.is_symlink() or p.is_file()
    }
    monkeypatch.setenv(cache.MAX_MB_ENV, "0.15")
    assert _put(1) and _put(2)  # each write makes room by deleting the other
    assert main(["cache", "--clear"]) == 0
    assert not FIELDS.file(_name(1)).exists() and not FIELDS.file(_name(2)).exists()
    for p, st in before.items():
        assert (p.lstat().st_size, p.lstat().st_mtime_ns) == st, p
    assert victim.read_bytes() == b"x" * 200 * KB
    assert field._load(fields / _name(98), ("icn",)) is None  # a link is not read either


@pytest.mark.parametrize("value", ["abc", "-1", "nan", "inf", "1e400", "5 MB", "1\n2"])
def test_a_bad_cap_is_refused_in_one_line(tmp_cache, monkeypatch, capsys, value):
    monkeypatch.setenv(cache.MAX_MB_ENV, value)
    with pytest.raises(InvalidParameter, match=cache.MAX_MB_ENV):
        max_mb()
    for argv in (["cache"], ["plan", *T]):
        assert main(argv) == 2
        err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
        assert len(err) == 1 and cache.MAX_MB_ENV in err[0] and "Traceback" not in err[0], err
    assert not tmp_cache.exists()  # refused before anything was written


@pytest.mark.parametrize("value, mb", [("", 500.0), (" 12.5 ", 12.5), ("0", 0.0), ("2e3", 2000.0)])
def test_good_caps(monkeypatch, value, mb):
    monkeypatch.setenv(cache.MAX_MB_ENV, value)
    assert max_mb() == mb


def test_a_cap_of_zero_keeps_nothing_on_disk(tmp_cache, monkeypatch, capsys):
    monkeypatch.setenv(cache.MAX_MB_ENV, "0")
    assert main(["plan", *T, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["feasible"]
    assert FIELDS.usage().files == 0


def test_a_file_deleted_under_a_reader_is_a_miss(tmp_cache, monkeypatch):
    assert _put(1)
    path = FIELDS.file(_name(1))
    real = np.load

    def load_after_a_clear(p, *a, **k):
        FIELDS.clear()  # another process clears the cache between the check and the read
        return real(p, *a, **k)

    monkeypatch.setattr(field.np, "load", load_after_a_clear)
    assert field._load(path, ("icn",)) is None


def test_two_writers_of_one_entry_do_not_collide(tmp_cache):
    """Each write has its own temporary: a write that finds another's temporary leaves it alone."""
    assert _put(1)
    FIELDS.path.joinpath(_name(1) + ".4242-deadbeef.tmp.npz").write_bytes(b"in flight")
    assert _put(1, kb=50)
    with np.load(FIELDS.file(_name(1))) as z:
        assert z["icn"].size == 50 * KB
    assert (FIELDS.path / (_name(1) + ".4242-deadbeef.tmp.npz")).read_bytes() == b"in flight"
    assert FIELDS.clear().other_files == 0  # a fresh temporary belongs to a write in flight: kept
    _age(FIELDS.path / (_name(1) + ".4242-deadbeef.tmp.npz"), 2 * cache.STALE_TEMP_S)
    assert FIELDS.clear().other_files == 1  # a stale one is a leftover: cleared


def test_rmp_cache_lists_clears_and_the_next_plan_is_the_same(tmp_cache, tmp_path, capsys):
    first = tmp_path / "first.json"
    assert main(["plan", *T, "--json", str(first)]) == 0
    capsys.readouterr()
    assert main(["cache", "--json"]) == 0
    listed = {f["name"]: f for f in json.loads(capsys.readouterr().out)["folders"]}
    on_disk = list((tmp_cache / "fields").iterdir())
    assert listed["fields"]["files"] == len(on_disk) >= 1
    assert listed["fields"]["bytes"] == sum(p.stat().st_size for p in on_disk)
    assert listed["maps"]["files"] == 0 and listed["fields"]["path"] == str(tmp_cache / "fields")
    assert main(["cache", "--clear", "--json"]) == 0
    cleared = {f["name"]: f for f in json.loads(capsys.readouterr().out)["folders"]}
    assert cleared["fields"]["removed_files"] == len(on_disk) and cleared["fields"]["files"] == 0
    assert list((tmp_cache / "fields").iterdir()) == []
    field._FIELDS.clear()
    field._CLEAR.clear()
    again = tmp_path / "again.json"
    assert main(["plan", *T, "--json", str(again)]) == 0  # rebuilt from nothing
    assert FIELDS.usage().files == len(on_disk)
    a, b = (strip_times(json.loads(p.read_text())) for p in (first, again))
    assert a == b and len(a["waypoints"]) >= 3  # every value, bit for bit (times dropped)


def test_rmp_cache_prints_a_table_and_says_what_clear_removed(tmp_cache, capsys):
    assert _put(1)
    assert main(["cache"]) == 0
    out = capsys.readouterr().out
    assert str(tmp_cache) in out and "cap 500 MB" in out and "fields" in out
    assert main(["cache", "--clear"]) == 0
    assert "removed 1 cache files" in capsys.readouterr().out


def test_a_cached_map_is_touched_when_read_and_refound_after_a_clear(tmp_cache, tmp_path, monkeypatch):
    """The map of a robot built on first use goes through the same cache (with a tiny map build)."""

    f = tmp_path / "r.toml"
    f.write_text("[geometry]\nl1 = 0.15\n")
    robot = load_robot(f)
    monkeypatch.setattr(
        rmp.maps.failure_map,
        "MapSpec",
        lambda cicn, **kw: MapSpec(**{**kw, "cicn": cicn, "resolution": 0.02, "n_samples": 200}),
    )
    m1 = assets.map_for(robot)
    path = MAPS.file(f"{robot.hash}.npz")
    assert MAPS.hit(path) and MAPS.usage().files == 1 and MAPS.usage().other_files == 0
    _age(path, 1000)
    old = path.stat().st_mtime_ns
    m2 = assets.map_for(robot)
    assert path.stat().st_mtime_ns > old  # the read counts as a use
    np.testing.assert_array_equal(m1.p_f_count, m2.p_f_count)
    assert MAPS.clear().files == 1 and not path.exists()
    np.testing.assert_array_equal(assets.map_for(robot).p_f_count, m1.p_f_count)


def test_writers_and_readers_at_once_do_not_fail_and_the_cap_holds_after(tmp_cache, monkeypatch):
    """Four threads store and read 25 files each under a cap of three: no error, no temporary left, and once they
    are done the folder is over its cap by at most the three other writes that were in flight with the last one,
    and the next write brings it back under."""
    monkeypatch.setenv(cache.MAX_MB_ENV, "0.35")

    def work(t: int) -> int:
        hits = 0
        for i in range(25):
            assert _put(100 * t + i)
            hits += field._load(FIELDS.file(_name(100 * ((t + 1) % 4) + i)), ("icn",)) is not None
        return hits

    with ThreadPoolExecutor(4) as pool:
        list(pool.map(work, range(4)))
    u = FIELDS.usage()
    assert u.other_files == 0 and 1 <= u.files <= 3 + 3
    assert _put(999) and _total(tmp_cache / "fields") <= 350 * KB


def test_rmp_cache_naming_a_file_is_one_line(tmp_path, monkeypatch, capsys):
    (tmp_path / "c").write_text("a file")
    monkeypatch.setenv("RMP_CACHE", str(tmp_path / "c"))
    assert main(["cache"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is a file, not a folder (RMP_CACHE)" in err[0], err
    assert (tmp_path / "c").read_text() == "a file"


_WRITER = """
import sys
import numpy as np
from rmp.io.cache import FIELDS
t = int(sys.argv[1])
for i in range(60):
    name = f"icn-{i % 20:024x}.npz"  # the same entries in both processes
    data = np.random.default_rng(i).integers(0, 255, 50_000, dtype=np.uint8)
    assert FIELDS.store(FIELDS.file(name), lambda tmp: np.savez(tmp, icn=data)), name
    other = FIELDS.file(f"icn-{(i + 7 * t) % 20:024x}.npz")
    if FIELDS.hit(other):
        try:
            with np.load(other) as z:
                z["icn"]
        except OSError:
            pass  # deleted under this reader: a miss
        FIELDS.touch(other)
"""


@pytest.mark.slow
def test_two_processes_writing_at_once_do_not_crash(tmp_cache, monkeypatch):
    monkeypatch.setenv(cache.MAX_MB_ENV, "0.2")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    procs = [
        subprocess.Popen([sys.executable, "-c", _WRITER, str(t)], env=env, cwd=ROOT, stderr=subprocess.PIPE, text=True)
        for t in (0, 1)
    ]
    errs = [p.communicate(timeout=120)[1] for p in procs]
    assert [p.returncode for p in procs] == [0, 0], errs
    assert FIELDS.usage().other_files == 0 and _put(999, kb=50) and _total(tmp_cache / "fields") <= 200 * KB


@pytest.mark.parametrize("cut", [0, 300, -30])
def test_a_broken_field_file_is_a_miss_and_is_rebuilt(tmp_cache, cut):
    assert _put(1, kb=10)
    path = FIELDS.file(_name(1))
    data = path.read_bytes()
    path.write_bytes(data[:cut] if cut else b"")
    assert field._load(path, ("icn",)) is None
    assert field._load(FIELDS.file(_name(2)), ("icn",)) is None  # no file at all


def test_a_cache_folder_that_is_a_link_is_not_used_and_its_target_is_never_touched(
    tmp_cache, tmp_path, capsys, monkeypatch
):
    target = tmp_path / "elsewhere"
    target.mkdir()
    theirs = {target / _name(1): b"x" * 200 * KB, target / f"clear-{0:024x}.npz": b"y" * 200 * KB}
    for p, data in theirs.items():
        p.write_bytes(data)
    tmp_cache.mkdir()
    os.symlink(target, tmp_cache / "fields")
    for argv in (["cache", "--clear"], ["cache"]):
        code = main(argv)
        err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
        assert all(p.exists() for p in theirs)
        assert code == 2 and len(err) == 1 and "is a symbolic link" in err[0] and "fields" in err[0], err
    monkeypatch.setenv(cache.MAX_MB_ENV, "0.15")  # a write would first delete both files to make room
    assert not _put(2) and not FIELDS.hit(FIELDS.file(_name(1)))
    assert FIELDS.usage().files == 0 and FIELDS.clear().files == 0
    assert sorted(target.iterdir()) == sorted(theirs) and all(p.read_bytes() == d for p, d in theirs.items())
    assert FIELDS.linked and not MAPS.linked


def test_a_write_that_raises_leaves_no_temporary(tmp_cache):
    def write(tmp):
        np.savez(tmp, icn=np.zeros(10))
        raise ValueError("a bug in the writer")

    with pytest.raises(ValueError, match="a bug"):
        FIELDS.store(FIELDS.file(_name(1)), write)
    assert (tmp_cache / "fields").is_dir() and not list((tmp_cache / "fields").iterdir())
    assert _put(2) and [p.name for p in (tmp_cache / "fields").iterdir()] == [_name(2)]  # a good write: no temporary


H = "0123456789abcdef"
ICN = "icn-" + "0" * 24
T1, T2 = ".4242-deadbeef.tmp.npz", ".7-00112233.tmp.npz"
RMPS = {  # every name rmp writes in each folder, and whether it is a finished file
    "maps": {H + ".npz": True, H + ".npz.partial.npz": False, H + ".npz" + T1: False, H + ".npz" + T1 + T2: False}
    | {H + ".npz.partial.npz" + T1: False},
    "fields": {ICN + ".npz": True, ICN + ".npz" + T1: False, "clear-" + "f" * 24 + ".npz": True},
}
FOREIGN = [  # near misses: a person's files, never counted, never removed
    H.upper() + ".npz",
    H + ".tmp.npz",
    H + ".npz.backup-tmp.npz",
    H + ".npz.my_tmp.npz",
    H + ".partial.npz",
    H + ".partial.npz" + T1,
    H + ".npz.old" + T1,
    H + ".npz.١٢-deadbeef.tmp.npz",  # digits of another script
    H + ".npz.12-DEADBEEF.tmp.npz",
    H + ".npz.partial.npz.bak",
    ICN + ".tmp.npz",
    ICN + ".npz.old.tmp.npz",
    "notes.txt",
]


def test_cache_counts_and_clears_exactly_rmps_own_files(tmp_cache, capsys):
    for folder, names in RMPS.items():
        (tmp_cache / folder).mkdir(parents=True)
        for name in [*names, *FOREIGN]:
            (tmp_cache / folder / name).write_bytes(b"x" * (3 if name in names else 1000))
            _age(tmp_cache / folder / name, 2 * cache.STALE_TEMP_S)  # temporaries that are leftovers
    kept = {p: (p.stat().st_size, p.stat().st_mtime_ns) for p in tmp_cache.rglob("*") if p.name in FOREIGN}
    assert main(["cache", "--json"]) == 0
    listed = {f["name"]: f for f in json.loads(capsys.readouterr().out)["folders"]}
    for folder, names in RMPS.items():
        done = [n for n, finished in names.items() if finished]
        assert listed[folder]["files"] == len(done) and listed[folder]["bytes"] == 3 * len(done)
        assert listed[folder]["other_files"] == len(names) - len(done)
    assert main(["cache", "--clear", "--json"]) == 0
    cleared = {f["name"]: f for f in json.loads(capsys.readouterr().out)["folders"]}
    for folder, names in RMPS.items():
        assert cleared[folder]["removed_files"] == len(names) and cleared[folder]["files"] == 0
        assert sorted(p.name for p in (tmp_cache / folder).iterdir()) == sorted(FOREIGN)
    assert {p: (p.stat().st_size, p.stat().st_mtime_ns) for p in kept} == kept


def test_the_names_rmp_writes_are_the_names_the_cache_knows(tmp_cache, monkeypatch):
    """Spy on every rename while a map is stored (its save nests a second temporary) and a partial build saved."""
    real, moved = os.replace, []
    monkeypatch.setattr(
        os, "replace", lambda src, dst: (moved.append((Path(src).name, Path(dst).name)), real(src, dst))
    )
    save = rmp.maps.failure_map._atomic_savez
    assert MAPS.store(MAPS.file(H + ".npz"), lambda tmp: save(tmp, a=np.zeros(3)))
    save(MAPS.path / (H + ".npz.partial.npz"), a=np.zeros(3))
    assert FIELDS.store(FIELDS.file(ICN + ".npz"), lambda tmp: np.savez(tmp, a=np.zeros(3)))
    assert len(moved) == 4
    for src, dst in moved:
        folder = FIELDS if src.startswith("icn-") else MAPS
        assert folder.extra.fullmatch(src) and (folder.entry.fullmatch(dst) or folder.extra.fullmatch(dst)), src
    assert MAPS.usage().files == 1 and MAPS.usage().other_files == 1 and FIELDS.usage().files == 1
