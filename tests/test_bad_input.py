"""Every bad input is answered in one line on stderr with exit code 2, and leaves the folder as it was.

The battery covers every command of `rmp` and `app.py`: bad numbers, files, assets, sizes, output
paths and options. Each case runs in a folder holding files a user made; afterwards every file must
be byte for byte and time for time as before, and nothing new may exist.
"""

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import app as app_py
from rmp.assets import ASSETS
from rmp.cli import main

ROOT = Path(__file__).resolve().parent.parent
T = ["--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/6"]
HL = ["--headless", *T, "--generations", "50"]


def _user_files(d: Path) -> None:
    """What a user already has in the folder."""
    (d / "existing.json").write_text("{}")
    np.savez(d / "existing.npz", a=np.zeros(2))
    (d / "existing.pt").write_bytes(b"weights")
    (d / "adir").mkdir()
    (d / "afile.txt").write_text("not a folder")
    (d / "corrupt.npz").write_bytes(os.urandom(256))
    np.savez(d / "notmap.npz", something=np.arange(3))
    (d / "binary.csv").write_bytes(b"\xff\xfe\x00\x01garbage")
    (d / "badheader.csv").write_text("a,b,c\n1,2,3\n")
    rng = np.random.default_rng(0)
    (d / "big.csv").write_text("x,y,alpha\n" + "\n".join(f"{x:.4f},{y:.4f},0" for x, y in rng.uniform(-0.1, 0.1,
                                                                                                          (6000, 2))))
    (d / "figs").mkdir()
    (d / "figs" / "maps_alpha_-030deg.png").write_bytes(b"a figure the user keeps")
    (d / "rep").mkdir()
    (d / "rep" / "report.md").write_text("an earlier report")


def _state(d: Path) -> dict:
    return {str(p.relative_to(d)): (p.stat().st_size, p.stat().st_mtime_ns, p.is_dir()) for p in d.rglob("*")}


CASES = [
    # evaluate
    ("rmp", ["evaluate", "--pose", "0", "0"], "expected 3"),
    ("rmp", ["evaluate", "--pose", "a", "b", "c"], "not a number"),
    ("rmp", ["evaluate", "--pose", "0", "0", "nan"], "not a number"),
    ("rmp", ["evaluate", "--pose", "1e400", "0", "0"], "finite"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--samples", "1"], "samples"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--samples", "0.5"], "not an integer"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--samples", "1e12"], "samples"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--cicn", "0"], "CICN"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--cicn", "1"], "CICN"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--seed", "-3"], "seed"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--method", "foo"], "invalid choice"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--backend", "gpu"], "invalid choice"),
    ("rmp", ["evaluate", "--poses-file", "missing.csv"], "not found"),
    ("rmp", ["evaluate", "--poses-file", "badheader.csv"], "header"),
    ("rmp", ["evaluate", "--poses-file", "binary.csv"], "csv"),
    ("rmp", ["evaluate"], "at least one"),
    ("rmp", ["evaluate", "--poses-file", "big.csv", "--samples", "10000000"], "exceeds"),
    # maps build / plot
    ("rmp", ["maps", "build", "--out", "m.npz", "--resolution", "0"], "resolution"),
    ("rmp", ["maps", "build", "--out", "m.npz", "--resolution", "1e-5"], "resolution"),
    ("rmp", ["maps", "build", "--out", "m.npz", "--resolution", "0.0005"], "ICN evaluations"),
    ("rmp", ["maps", "build", "--out", "m.npz", "--workers", "-2"], "--workers"),
    ("rmp", ["maps", "build", "--out", "m.npz", "--workers", "0"], "--workers"),
    ("rmp", ["maps", "build", "--out", "existing.npz"], "exists"),
    ("rmp", ["maps", "build", "--out", "adir"], "extension"),
    ("rmp", ["maps", "build", "--out", "m.txt"], "extension"),
    ("rmp", ["maps", "build", "--out", "afile.txt/sub/m.npz"], "afile.txt"),
    ("rmp", ["maps", "build", "--out", "m.npz", "--alphas", "nan"], "not a number"),
    ("rmp", ["maps", "build", "--out", "m.npz", "--cicn", "2"], "CICN"),
    ("rmp", ["maps", "build", "--out", "m.npz", "--workers", "2", "--scheduler", "x:1"], "not allowed"),
    ("rmp", ["maps", "plot", "--map", "missing.npz", "--out", "f2"], "not found"),
    ("rmp", ["maps", "plot", "--map", "corrupt.npz", "--out", "f2"], "not a readable"),
    ("rmp", ["maps", "plot", "--map", "notmap.npz", "--out", "f2"], "not a readable"),
    ("rmp", ["maps", "plot", "--out", "figs"], "exists"),
    ("rmp", ["maps", "plot", "--out", "afile.txt"], "not a folder"),
    # reliable-cicn, predict
    ("rmp", ["reliable-cicn", "--alpha", "x"], "not a number"),
    ("rmp", ["reliable-cicn", "--alpha", "3"], "not in the map"),
    ("rmp", ["reliable-cicn", "--map", "missing.npz"], "not found"),
    ("rmp", ["predict", "--pose", "0", "0", "0", "--estimator", "foo"], "unknown estimator"),
    ("rmp", ["predict", "--pose", "0", "0", "2", "--estimator", "ann"], "outside"),
    ("rmp", ["predict"], "at least one"),
    # train, build-assets
    ("rmp", ["train", "--out", "existing.pt"], "exists"),
    ("rmp", ["train", "--out", "model.txt"], "extension"),
    ("rmp", ["train", "--out", "n.pt", "--max-epochs", "0"], "--max-epochs"),
    ("rmp", ["train", "--out", "n.pt", "--map", "corrupt.npz"], "not a readable"),
    ("rmp", ["build-assets"], "exists"),
    # plan
    ("rmp", ["plan", "--start", "0.5", "0.5", "pi/6", "--goal", "0.14", "-0.18", "pi/6"], "outside the workspace"),
    ("rmp", ["plan", "--start", "0.14", "-0.18", "pi/6", "--goal", "0.14", "-0.18", "pi/6"], "same pose"),
    ("rmp", ["plan", "--start", "0.1", "0.1", "0", "--goal", "-0.1", "-0.05", "0.7"], "outside the map's range"),
    ("rmp", ["plan", *T, "--strategy", "foo"], "invalid choice"),
    ("rmp", ["plan", *T, "--generations", "0"], "max_generations"),
    ("rmp", ["plan", *T, "--generations", "1e9"], "max_generations"),
    ("rmp", ["plan", *T, "--population", "2"], "population"),
    ("rmp", ["plan", *T, "--waypoints", "1000"], "waypoints"),
    ("rmp", ["plan", *T, "--json", "o.json", "--trajectory", "o.json"], "extension"),
    ("rmp", ["plan", *T, "--json", "o.json", "--figure", "./o.json"], "extension"),
    ("rmp", ["plan", *T, "--json", "existing.json"], "exists"),
    ("rmp", ["plan", *T, "--figure", "fig.jpg"], "extension"),
    ("rmp", ["plan", *T, "--trajectory", "t.csv", "--step", "0"], "step"),
    ("rmp", ["plan", *T, "--trajectory", "t.csv", "--step", "1e-9"], "step"),
    ("rmp", ["plan", "--start", "-0.045", "0.215", "2", "--goal", "0.14", "-0.18", "2"], "outside the map"),
    ("rmp", ["plan", *T, "--max-p-f", "0"], "EPS"),
    ("rmp", ["plan", *T, "--max-p-f", "2"], "EPS"),
    ("rmp", ["plan", *T, "--check", "foo"], "invalid choice"),
    ("rmp", ["plan", *T, "--json", "afile.txt/o.json"], "afile.txt"),
    ("rmp", ["plan", *T, "--seed", "1.5"], "not an integer"),
    ("rmp", ["plan", *T, "--estimator", "nope"], "unknown estimator"),
    # check-path, reproduce
    ("rmp", ["check-path", "--path", "missing.csv"], "not found"),
    ("rmp", ["check-path", "--path", "existing.json"], "waypoints"),
    ("rmp", ["check-path", "--path", "big.csv", "--threshold", "foo"], "--threshold"),
    ("rmp", ["check-path", "--path", "big.csv", "--threshold", "reliable", "--cicn", "0.12"], "map's CICN"),
    ("rmp", ["plan", "--start", "0.148", "-0.0442", "-0.3119", "--goal", "-0.2465", "-0.0616", "0.4586",
             "--turn-spacing", "0.001"], "turning lattice spacing"),
    ("rmp", ["plan", "--planner", "ga", "--check", "waypoints", "--start", "0.148", "-0.0442", "-0.3119", "--goal",
             "-0.2465", "-0.0616", "0.4586"], "constant-alpha method"),
    ("rmp", ["reproduce", "--seeds", "0", "--out", "r2"], "--seeds"),
    ("rmp", ["reproduce", "--out", "rep"], "exists"),
    ("rmp", ["reproduce", "--out", "afile.txt"], "not a folder"),
    ("rmp", ["reproduce", "--out", "r3", "--generations", "0"], "max_generations"),
    ("rmp", ["nonsense"], "invalid choice"),
    # app.py (headless and the arguments of the interactive app)
    ("app", ["--headless", "--json", "a.json"], "needs --start"),
    ("app", HL, "at least one"),
    ("app", [*HL, "--screenshot", "x.jpg"], "extension"),
    ("app", [*HL, "--screenshot", "x.png", "--width", "10"], "--width"),
    ("app", [*HL, "--screenshot", "x.png", "--height", "100000"], "--height"),
    ("app", [*HL, "--screenshot", "x.png", "--browser", "/nonexistent/chromium"], "--browser"),
    ("app", [*HL, "--json", "existing.json"], "exists"),
    ("app", [*HL, "--json", "a.json", "--export-html", "a.json"], "extension"),
    ("app", ["--headless", "--start", "0.5", "0.5", "pi/6", "--goal", "0.14", "-0.18", "pi/6", "--json", "a.json"],
     "outside the workspace"),
    ("app", ["--headless", "--start", "-0.045", "0.215", "0.7", "--goal", "0.14", "-0.18", "0.1", "--json", "a.json"],
     "outside the map's range"),
    ("app", ["--port", "70000"], "--port"),
    ("app", ["--estimator", "foo"], "unknown estimator"),
]


@pytest.mark.parametrize("prog, argv, msg", CASES, ids=[f"{c[0]} {' '.join(c[1])}"[:90] for c in CASES])
def test_bad_input_is_one_line_exit_2_and_changes_nothing(tmp_path, monkeypatch, capsys, prog, argv, msg):
    _user_files(tmp_path)
    monkeypatch.chdir(tmp_path)
    before, assets = _state(tmp_path), _state(ASSETS)
    code = main(argv) if prog == "rmp" else app_py.main(argv)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err and msg.lower() in lines[0].lower(), lines[0]
    assert _state(tmp_path) == before and _state(ASSETS) == assets


def test_battery_is_large_enough():
    assert len(CASES) + 13 >= 60  # plus the check-path cases of test_cli_plan.py
    assert {c[1][0] for c in CASES if c[0] == "rmp"} >= {"evaluate", "maps", "reliable-cicn", "predict", "train",
                                                          "build-assets", "plan", "check-path", "reproduce"}


@pytest.mark.parametrize("host, msg", [("no-such-host.invalid", "--host"), ("192.0.2.1", "cannot be bound")])
def test_app_host_that_cannot_be_bound_fails_in_one_line_within_5_s(tmp_path, host, msg):
    t = time.monotonic()
    p = subprocess.run([sys.executable, str(ROOT / "app.py"), "--host", host, "--port", "18080", "--out",
                        str(tmp_path / "out")], capture_output=True, text=True, timeout=30, cwd=tmp_path)
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert p.returncode == 2 and len(lines) == 1 and msg in lines[0], p.stderr
    assert time.monotonic() - t < 5 + 6  # 5 s for the check, plus the interpreter's start
    assert not (tmp_path / "out").exists()


def test_bug_gives_one_line_and_debug_the_traceback(monkeypatch, capsys):
    import rmp.cli as cli

    def boom(args):
        raise ZeroDivisionError("a bug")

    real = cli.cmd_predict
    monkeypatch.setattr(cli, "cmd_predict", boom)
    parser = cli.build_parser  # the subcommand binds its function at parser build time

    def patched():
        p = parser()
        p._subparsers._group_actions[0].choices["predict"].set_defaults(func=boom)
        return p

    monkeypatch.setattr(cli, "build_parser", patched)
    assert cli.main(["predict", "--pose", "0", "0", "0"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "internal error (a bug): ZeroDivisionError" in err[0] and "--debug" in err[0]
    assert cli.main(["predict", "--pose", "0", "0", "0", "--debug"]) == 1
    assert "Traceback" in capsys.readouterr().err
    assert real is not boom


def test_a_venv_of_another_user_falls_back_to_a_per_user_numba_cache(tmp_path, monkeypatch):
    """When rmp's own folders are not writable, compiled kernels go to the user's cache folder."""
    import rmp

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    real = os.access
    here = str(Path(rmp.__file__).resolve().parent)
    monkeypatch.setattr(os, "access", lambda p, mode: False if str(p).startswith(here) else real(p, mode))
    rmp._numba_cache_fallback()
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path / "cache" / "rmp" / "numba")
    assert (tmp_path / "cache" / "rmp" / "numba").is_dir()
    monkeypatch.setattr(os, "access", real)
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    rmp._numba_cache_fallback()  # writable: numba's default next to the sources stays
    assert "NUMBA_CACHE_DIR" not in os.environ
