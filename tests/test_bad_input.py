"""Every bad input is answered in one line on stderr with exit code 2, and leaves the folder as it was.

The battery covers every command of `rmp` and `app.py`: bad numbers, files, assets, sizes, output
paths and options. Each case runs in a folder holding files a user made; afterwards every file must
be byte for byte and time for time as before, and nothing new may exist.
"""

import json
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
HL = ["--headless", *T]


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
    # assets cut short, inputs too deep or too large, robots that cannot work
    (d / "empty.npz").write_bytes(b"")
    (d / "trunc.npz").write_bytes((ASSETS / "paper_map.npz").read_bytes()[:5000])
    (d / "deep.json").write_text('{"waypoints": ' + "[" * 100_000 + "]" * 100_000 + "}")
    (d / "bigint.json").write_text('{"waypoints": [[1' + "0" * 400 + ', 0, 0], [0.01, 0, 0]]}')
    (d / "hugeint.json").write_text('{"waypoints": [[1' + "0" * 5000 + ', 0, 0], [0.01, 0, 0]]}')
    (d / "bool.json").write_text('{"waypoints": [[true, 0, 0], [0.01, 0, 0]]}')
    (d / "boolrow.json").write_text('{"waypoints": [[0, 0, 0], [0.01, false, 0]]}')
    (d / "far.csv").write_text("x,y,alpha\n0,0,0\n1e300,0,0\n")
    (d / "far2.csv").write_text("x,y,alpha\n0,0,0\n0,-1e200,1e200\n")
    (d / "longcell.csv").write_text("x,y,alpha\n0,0," + "+" * 120_000 + "0\n0.01,0,0\n")
    (d / "bigint.toml").write_text("[geometry]\nl1 = 1" + "0" * 400 + "\n")
    (d / "tiny.toml").write_text("[geometry]\nl1 = 0.1001\nl2 = 0.1001\n")  # one lattice node, ICN 0.03
    (d / "strict.toml").write_text("name = \"too strict\"\n[failure]\ncicn = 0.99995\n")  # no ICN above it
    (d / "partly.toml").write_text("[failure]\ncicn = 0.9\n")  # usable at -30 and -15 deg only
    (d / "newline.toml").write_text('name = "two\\nlines"\n[geometry]\nl1 = 0.15\n')  # no paper task fits
    (d / "ok.csv").write_text("x,y,alpha\n0,0,0\n0.01,0,0\n")
    os.symlink("nowhere.json", d / "dangling.json")
    for name, text in BAD_OBSTACLES.items():  # obstacle files (issue 19)
        (d / name).write_text(text)


_SQ = "[[0.2, 0.05], [0.23, 0.05], [0.23, 0.08], [0.2, 0.08]]"
BAD_OBSTACLES = {
    "ob_neg.toml": "[[circle]]\ncenter = [0.12, -0.02]\nradius = -0.015\n",
    "ob_zero.toml": "[[circle]]\ncenter = [0.12, -0.02]\nradius = 0\n",
    "ob_two.toml": "[[polygon]]\npoints = [[0.2, 0.05], [0.23, 0.05]]\n",
    "ob_none.toml": "[[polygon]]\npoints = []\n",
    "ob_bowtie.toml": "[[polygon]]\npoints = [[0.2, 0.05], [0.23, 0.08], [0.23, 0.05], [0.2, 0.08]]\n",
    "ob_repeat.toml": f"[[polygon]]\npoints = {_SQ}\n[[polygon]]\npoints = [[0, 0], [0.1, 0], [0, 0], [0, 0.1]]\n",
    "ob_line.toml": "[[polygon]]\npoints = [[0, 0], [0.1, 0], [0.2, 0]]\n",
    "ob_key.toml": "[[box]]\ncenter = [0, 0]\n",
    "ob_inner.toml": "[[circle]]\ncentre = [0.12, -0.02]\nradius = 0.01\n",
    "ob_missing.toml": "[[circle]]\ncenter = [0.12, -0.02]\n",
    "ob_text.toml": "[[circle]]\ncenter = [\"a\", 0]\nradius = 0.01\n",
    "ob_bool.toml": "[[circle]]\ncenter = [0.1, 0]\nradius = true\n",
    "ob_boolpt.toml": "[[polygon]]\npoints = [[0, 0], [0.1, false], [0, 0.1]]\n",
    "ob_short.toml": "[[circle]]\ncenter = [0.1]\nradius = 0.01\n",
    "ob_inf.toml": "[[circle]]\ncenter = [inf, 0]\nradius = 0.01\n",
    "ob_table.toml": "circle = 3\n",
    "ob_bad.toml": "[[circle]\n",
    "ob_start.toml": "[[circle]]\ncenter = [-0.045, 0.215]\nradius = 0.01\n",  # on task 1's start
    "ob_wall.toml": "[[circle]]\ncenter = [0.025, 0.08]\nradius = 0.01\n",  # cuts task 1 off
    "robot_lr.toml": "[collision]\nlink_radius = -0.001\n",
    "robot_lrkey.toml": "[collision]\nradius = 0.004\n",
}


def _state(d: Path) -> dict:
    return {str(p.relative_to(d)): (p.lstat().st_size, p.lstat().st_mtime_ns, p.is_dir()) for p in d.rglob("*")}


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
    ("rmp", ["plan", *T, "--planner", "ga", "--generations", "0"], "max_generations"),
    ("rmp", ["plan", *T, "--planner", "ga", "--generations", "1e9"], "max_generations"),
    # flags that do not apply to the planner, strategy or task chosen
    ("rmp", ["plan", *T, "--generations", "50"], "--generations does not apply to the graph planner"),
    ("rmp", ["plan", *T, "--population", "50"], "--population does not apply"),
    ("rmp", ["plan", *T, "--planner", "graph", "--waypoints", "4"], "--waypoints does not apply"),
    ("rmp", ["plan", *T, "--seed", "3"], "--seed does not apply to the graph planner"),
    ("rmp", ["plan", *T, "--planner", "ga", "--spacing", "0.005"], "--spacing does not apply to the GA"),
    ("rmp", ["plan", *T, "--planner", "ga", "--risk-weight", "1"], "--risk-weight does not apply to the GA"),
    ("rmp", ["plan", *T, "--turn-spacing", "0.01"], "--turn-spacing does not apply at constant alpha"),
    ("rmp", ["plan", *T, "--turn-margin", "10deg"], "--turn-margin does not apply at constant alpha"),
    ("rmp", ["plan", *T, "--strategy", "unreliable", "--max-p-f", "0.01"], "--max-p-f does not apply"),
    ("rmp", ["plan", *T, "--step", "0.002"], "--step does not apply without --trajectory"),
    ("rmp", ["plan", *T, "--json", "--json", "x"], "x"),
    # angles with a unit
    ("rmp", ["plan", "--start", "-0.045", "0.215", "30 degs", "--goal", "0.14", "-0.18", "30deg"], "not a number"),
    ("rmp", ["evaluate", "--pose", "0", "0", "deg"], "not a number"),
    ("rmp", ["reliable-cicn", "--alpha", "1e999deg"], "number"),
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
    ("rmp", ["plan", *T, "--planner", "ga", "--seed", "1.5"], "not an integer"),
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
    # expressions: length and depth are limited before parsing
    ("rmp", ["evaluate", "--pose", "0", "0", "+" * 120_000 + "0"], "longer than 200"),
    ("rmp", ["evaluate", "--pose", "0", "0", "-(" * 40 + "1" + ")" * 40], "nests more than"),
    ("rmp", ["evaluate", "--pose", "0", "0", "+".join(["1"] * 60)], "nests more than"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--samples", "9" * 300], "longer than"),
    ("rmp", ["evaluate", "--pose", "0", "0", "2**99999"], "too large"),
    ("rmp", ["plan", *T, "--spacing", "10**400"], "too large"),
    # assets that are empty or cut short: one line naming the file
    ("rmp", ["reliable-cicn", "--map", "empty.npz"], "empty.npz is not a readable rmp map"),
    ("rmp", ["reliable-cicn", "--map", "trunc.npz"], "trunc.npz is not a readable rmp map"),
    ("rmp", ["train", "--out", "n.pt", "--map", "empty.npz"], "empty.npz is not a readable"),
    ("rmp", ["maps", "plot", "--map", "trunc.npz", "--out", "f3"], "trunc.npz"),
    # output folders that cannot be made: found before the work
    ("rmp", ["maps", "build", "--out", "/sys/rmp-test/m.npz"], "/sys/rmp-test"),
    ("rmp", ["maps", "build", "--out", "/proc/rmp-test/m.npz"], "/proc/rmp-test"),
    ("rmp", ["train", "--out", "/sys/rmp-test/n.pt"], "/sys/rmp-test"),
    ("rmp", ["reproduce", "--out", "/sys/rmp-test", "--seeds", "1"], "/sys/rmp-test"),
    ("rmp", ["plan", *T, "--json", "/proc/rmp-test/o.json"], "/proc/rmp-test"),
    # depth and size
    ("rmp", ["check-path", "--path", "far.csv"], "beyond"),
    ("rmp", ["check-path", "--path", "far2.csv"], "beyond"),
    ("rmp", ["evaluate", "--pose", "1e300", "0", "0"], "beyond"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--robot", "bigint.toml"], "too large"),
    # one line, whatever it quotes
    ("rmp", ["check-path", "--path", "two\nlines.csv"], "two\\nlines.csv"),
    ("rmp", ["evaluate", "--poses-file", "a\rb\x1b[2J.csv"], "not found"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--robot", "x\u2028y.toml"], "not found"),
    ("rmp", ["reproduce", "--out", "r4", "--robot", "newline.toml"], "two\\nlines"),
    ("rmp", ["plan", *T, "--json", "out\nput.txt"], "extension"),
    # robots that cannot work: said once, in words
    ("rmp", ["reliable-cicn", "--robot", "tiny.toml"], "no usable workspace"),
    ("rmp", ["reliable-cicn", "--robot", "strict.toml"], "no usable workspace"),
    ("rmp", ["reliable-cicn", "--robot", "partly.toml"], "no usable workspace at alpha 0, 15, 30 deg"),
    ("rmp", ["plan", "--start", "0", "0", "0", "--goal", "0.01", "0", "0", "--robot", "tiny.toml"], "no usable"),
    ("rmp", ["predict", "--pose", "0", "0", "0", "--robot", "strict.toml"], "no usable workspace"),
    ("rmp", ["check-path", "--path", "ok.csv", "--threshold", "reliable", "--robot", "tiny.toml"], "no usable"),
    ("rmp", ["reproduce", "--out", "r5", "--robot", "tiny.toml"], "no usable workspace"),
    ("rmp", ["reproduce", "--out", "r6", "--robot", "strict.toml"], "no usable workspace"),
    ("rmp", ["maps", "build", "--out", "m.npz", "--robot", "strict.toml"], "no usable workspace"),
    # wrong types that pass as numbers
    # outputs: a dangling link exists; a map every reader would refuse is not built
    ("rmp", ["plan", *T, "--json", "dangling.json"], "exists"),
    ("rmp", ["maps", "build", "--out", "m.npz", "--alphas", "0.5", "-0.5", "0.5"], "different"),
    ("rmp", ["maps", "build", "--out", "m.npz", "--alphas", "0", "-0"], "different"),
    # obstacle files (issue 19): one line naming the entry
    ("rmp", ["plan", *T, "--obstacles", "ob_neg.toml"], "[[circle]] 1: radius must be > 0"),
    ("rmp", ["plan", *T, "--obstacles", "ob_zero.toml"], "radius must be > 0"),
    ("rmp", ["check-path", "--path", "ok.csv", "--obstacles", "ob_neg.toml"], "ob_neg.toml: [[circle]] 1"),
    ("rmp", ["plan", *T, "--obstacles", "ob_two.toml"], "[[polygon]] 1: points must be at least 3"),
    ("rmp", ["plan", *T, "--obstacles", "ob_none.toml"], "at least 3"),
    ("rmp", ["plan", *T, "--obstacles", "ob_bowtie.toml"], "self-intersecting"),
    ("rmp", ["plan", *T, "--obstacles", "ob_repeat.toml"], "[[polygon]] 2: points repeat"),
    ("rmp", ["check-path", "--path", "ok.csv", "--obstacles", "ob_line.toml"], "no area"),
    ("rmp", ["plan", *T, "--obstacles", "ob_key.toml"], "unknown key 'box'"),
    ("rmp", ["plan", *T, "--obstacles", "ob_inner.toml"], "[[circle]] 1: unknown key 'centre'"),
    ("rmp", ["check-path", "--path", "ok.csv", "--obstacles", "ob_missing.toml"], "missing key 'radius'"),
    ("rmp", ["plan", *T, "--obstacles", "ob_text.toml"], "center must be a number"),
    ("rmp", ["plan", *T, "--obstacles", "ob_bool.toml"], "radius must be a number, got True"),
    ("rmp", ["check-path", "--path", "ok.csv", "--obstacles", "ob_boolpt.toml"], "point 2 must be a number"),
    ("rmp", ["plan", *T, "--obstacles", "ob_short.toml"], "two numbers"),
    ("rmp", ["plan", *T, "--obstacles", "ob_inf.toml"], "finite"),
    ("rmp", ["plan", *T, "--obstacles", "ob_table.toml"], "array of tables"),
    ("rmp", ["plan", *T, "--obstacles", "ob_bad.toml"], "not valid TOML"),
    ("rmp", ["plan", *T, "--obstacles", "binary.csv"], "not a text TOML"),
    ("rmp", ["plan", *T, "--obstacles", "nowhere.toml"], "obstacle file not found"),
    ("rmp", ["plan", *T, "--obstacles", "ob_start.toml"], "the start is in collision"),
    ("rmp", ["plan", *T, "--obstacles", "ob_wall.toml"], "clear of the 1 obstacle everywhere"),
    ("rmp", ["plan", *T, "--robot", "robot_lr.toml"], "[collision] link_radius must lie in [0, 0.1]"),
    ("rmp", ["plan", *T, "--robot", "robot_lrkey.toml"], "unknown key 'radius' in [collision]"),
    # issue 20: the rare-event estimator and the chance constraint on the whole motion
    ("rmp", ["evaluate", "--pose", "0.14", "0.18", "0", "--method", "subset", "--target-cov", "0"], "--target-cov must"),
    ("rmp", ["evaluate", "--pose", "0.14", "0.18", "0", "--method", "subset", "--target-cov", "1"], "--target-cov must"),
    ("rmp", ["evaluate", "--pose", "0.14", "0.18", "0", "--method", "subset", "--target-cov", "nan"], "not a number"),
    ("rmp", ["evaluate", "--pose", "0.14", "0.18", "0", "--method", "subset", "--samples", "1000"], "does not apply"),
    ("rmp", ["evaluate", "--pose", "0.14", "0.18", "0", "--method", "subset", "--backend", "numba"], "does not apply"),
    ("rmp", ["evaluate", "--pose", "0.14", "0.18", "0", "--target-cov", "0.2"], "does not apply"),
    ("rmp", ["plan", *T, "--max-p-f-path", "0"], "--max-p-f-path must"),
    ("rmp", ["plan", *T, "--max-p-f-path", "1"], "--max-p-f-path must"),
    ("rmp", ["plan", *T, "--max-p-f-path", "-1e-3"], "--max-p-f-path must"),
    ("rmp", ["plan", *T, "--strategy", "unreliable", "--max-p-f-path", "1e-3"], "does not apply"),
    ("app", [*HL, "--strategy", "unreliable", "--max-p-f-path", "1e-3", "--screenshot", "s.png"], "does not apply"),
    ("app", [*HL, "--max-p-f-path", "2", "--screenshot", "s.png"], "--max-p-f-path must"),
]


# Cases the library answers (rmp.pathfiles, rmp.numbers) but rmp/cli.py does not call yet: it still has its own
# read_path_file / read_poses_csv and protect_negative. Strict xfail: once the CLI package calls the library
# they pass, and the mark must go (see the bad-input report).
CLI_CASES = [
    ("rmp", ["evaluate", "--pose", "0", "0", "-" * 40 + "1"], "nests more than"),
    ("rmp", ["check-path", "--path", "longcell.csv"], "longer than"),
    ("rmp", ["check-path", "--path", "deep.json"], "too deeply"),
    ("rmp", ["check-path", "--path", "bigint.json"], "too large"),
    ("rmp", ["check-path", "--path", "hugeint.json"], "hugeint.json"),
    ("rmp", ["check-path", "--path", "bool.json"], "must be a number"),
    ("rmp", ["check-path", "--path", "boolrow.json"], "must be a number"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--seed", "18446744073709551616"], "2**64 - 1"),
]


@pytest.mark.parametrize("prog, argv, msg", CLI_CASES,
                         ids=[f"{c[0]} {' '.join(c[1])}"[:90] for c in CLI_CASES])
def test_bad_input_through_the_cli_readers(tmp_path, monkeypatch, capsys, prog, argv, msg):
    test_bad_input_is_one_line_exit_2_and_changes_nothing(tmp_path, monkeypatch, capsys, prog, argv, msg)


@pytest.mark.parametrize("argv", [["--path", "bom.csv"], ["--path", "-1.csv"], ["--path", "bom.json"],
                                  ["--path", "ok.csv", "--seed", "18446744073709551615"]])
def test_good_input_through_the_cli_readers(tmp_path, monkeypatch, capsys, argv):
    """A BOM (as spreadsheets save CSV), a file named -1.csv, the largest 64-bit seed: accepted."""
    rows = b"x,y,alpha\n-0.045,0.215,0.5236\n0.14,-0.18,0.5236\n"
    (tmp_path / "bom.csv").write_bytes(b"\xef\xbb\xbf" + rows)
    (tmp_path / "-1.csv").write_bytes(rows)
    (tmp_path / "ok.csv").write_bytes(rows)
    (tmp_path / "bom.json").write_bytes(b'\xef\xbb\xbf{"waypoints": [[-0.045, 0.215, 0.5236], [0.14, -0.18, 0.5236]]}')
    monkeypatch.chdir(tmp_path)
    assert main(["check-path", *argv, "--samples", "2", "--json"]) == 0, capsys.readouterr().err


def test_a_seed_above_2_53_keeps_every_digit(tmp_path, monkeypatch, capsys):
    assert main(["evaluate", "--pose", "0", "0", "0", "--samples", "2", "--seed", str(2**53 + 1), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["seed"] == 2**53 + 1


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

    real = cli.estimates.cmd_predict
    monkeypatch.setattr(cli.estimates, "cmd_predict", boom)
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


# --- the last bad inputs: library readers and writers, tested where they live -------------------------------------

@pytest.mark.parametrize("name, content", [("empty", b""), ("truncated", (ASSETS / "ann_metamodel.pt").read_bytes()[:3000]),
                                           ("not torch", b"PK\x03\x04 not a zip")])
def test_an_unreadable_metamodel_is_one_line_naming_it(tmp_path, monkeypatch, capsys, name, content):
    import rmp.assets

    pt = tmp_path / "net.pt"
    pt.write_bytes(content)
    monkeypatch.setattr(rmp.assets, "ANN_PATH", pt)
    assert main(["predict", "--pose", "0", "0", "0", "--estimator", "ann"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"{pt} is not a readable rmp metamodel" in lines[0], lines


@pytest.mark.parametrize("text, msg", [("1" * 201, "longer than"), ("-" * 33 + "1", "nests"), ("(" * 90 + "1" + ")" * 90, None),
                                       ("-" * 32 + "1", None), ("2**5000", "too large"), ("pi/6", None)])
def test_expressions_are_bounded_in_length_and_depth(text, msg):
    from rmp.errors import InvalidParameter
    from rmp.numbers import parse_number

    if msg is None:
        assert np.isfinite(parse_number(text))
    else:
        with pytest.raises(InvalidParameter, match=msg):
            parse_number(text)


@pytest.mark.parametrize("text, value", [("18446744073709551615", 2**64 - 1), ("9007199254740993", 2**53 + 1),
                                         ("0", 0), ("1e4", 10_000), ("1_000", 1000)])
def test_seeds_are_read_exactly_up_to_the_largest_64_bit_integer(text, value):
    from rmp.numbers import parse_seed

    assert parse_seed(text) == value and isinstance(parse_seed(text), int)


@pytest.mark.parametrize("text, msg", [("18446744073709551616", "2\\*\\*64 - 1"), ("-1", "must lie in"),
                                       ("1.5", "not an integer"), ("2**60", "write its digits"), ("True", "not a number")])
def test_bad_seeds_are_refused_by_name(text, msg):
    from rmp.errors import InvalidParameter
    from rmp.numbers import parse_seed

    with pytest.raises(InvalidParameter, match=msg):
        parse_seed(text)


_TASK = '"goal": [0.14, -0.18, 0.5236]'


@pytest.mark.parametrize("content, msg", [
    ('{"start": [true, 0.215, 0.5236], ' + _TASK + "}", "three finite numbers"),
    ('{"start": [-0.045, 0.215, false], ' + _TASK + "}", "three finite numbers"),
    ('{"start": [-0.045, 0.215, 0.5236], ' + _TASK + ', "seed": true}', "seed"),
    ('{"start": [-0.045, 0.215, 0.5236], ' + _TASK + ', "max_p_f": true}', "max_p_f"),
    ('{"start": [-0.045, 0.215, 0.5236], ' + _TASK + ', "ga": {"population": true}}', "population must be a number"),
    ('{"start": [-0.045, 0.215, 0.5236], ' + _TASK + ', "graph": {"spacing": 1' + "0" * 400 + "}}", "too large"),
    ('{"start": [1' + "0" * 400 + ", 0, 0], " + _TASK + "}", "too large"),
    ('{"start": ' + "[" * 50_000 + "]" * 50_000 + ", " + _TASK + "}", "too deeply"),
    ('{"start": [-0.045, 0.215, 0.5236], ' + _TASK + ', "seed": 1' + "0" * 5000 + "}", "more than 4,300 digits"),
    ('{"start": [-0.045, 0.215, 0.5236], ' + _TASK + ', "seed": 18446744073709551616}', "seed"),
])
def test_task_files_check_types_depth_and_size(content, msg):
    from rmp.taskfile import InvalidTaskFile, read_task_file

    with pytest.raises(InvalidTaskFile, match=msg):
        read_task_file(content.encode(), "t.json")


def test_task_files_with_a_byte_order_mark_and_the_largest_seed_are_read():
    from rmp.taskfile import read_task_file

    t = read_task_file(b'\xef\xbb\xbf{"start": [-0.045, 0.215, 0.5236], ' + _TASK.encode() + b', "seed": 18446744073709551615}')
    assert t.start == (-0.045, 0.215) and t.seed == 2**64 - 1


def test_files_with_a_byte_order_mark_are_read(tmp_path, capsys):
    from rmp.pathfiles import read_path_file
    from rmp.robot import PAPER_ROBOT, load_robot

    bom = b"\xef\xbb\xbf"
    (tmp_path / "p.csv").write_bytes(bom + b"x,y,alpha\n-0.045,0.215,0.5236\n0.14,-0.18,0.5236\n")
    (tmp_path / "p.json").write_bytes(bom + b'{"waypoints": [[-0.045, 0.215, 0.5236], [0.14, -0.18, 0.5236]]}')
    (tmp_path / "r.toml").write_bytes(bom + (ROOT / "assets" / "robots" / "paper.toml").read_bytes())
    assert read_path_file(tmp_path / "p.csv").tolist() == read_path_file(tmp_path / "p.json").tolist() == \
        [[-0.045, 0.215, 0.5236], [0.14, -0.18, 0.5236]]
    assert load_robot(tmp_path / "r.toml").hash == PAPER_ROBOT.hash


def test_the_robot_hash_does_not_see_the_sign_of_zero(tmp_path):
    from rmp.robot import PAPER_ROBOT, load_robot

    (tmp_path / "a.toml").write_text("[uncertainty]\nsigma_base_joint = -0.0\nsigma_platform_joint = -0.0\n")
    (tmp_path / "b.toml").write_text("[uncertainty]\nsigma_base_joint = 0.0\n")
    assert load_robot(tmp_path / "a.toml").hash == load_robot(tmp_path / "b.toml").hash == PAPER_ROBOT.hash \
        == "7f3c879136e1f231"


def test_outputs_follow_the_umask(tmp_path, monkeypatch, capsys):
    from rmp.outputs import Outputs

    old = os.umask(0o022)
    try:
        outs = Outputs()
        outs.add("--json", tmp_path / "a.json", (".json",))
        outs.add_folder("--out", tmp_path / "rep", ["r.md"])
        outs.check()
        with outs:
            outs.temp("--json").write_text("{}")
            (outs.staging("--out") / "r.md").write_text("report")
        os.umask(0o077)
        outs = Outputs()
        outs.add("--json", tmp_path / "b.json", (".json",))
        outs.check()
        with outs:
            outs.temp("--json").write_text("{}")
    finally:
        os.umask(old)
    assert oct((tmp_path / "a.json").stat().st_mode & 0o777) == oct(0o644)
    assert oct((tmp_path / "rep" / "r.md").stat().st_mode & 0o777) == oct(0o644)
    assert oct((tmp_path / "b.json").stat().st_mode & 0o777) == oct(0o600)


@pytest.mark.parametrize("kind", ["file", "folder file"])
def test_a_file_that_appears_during_the_work_is_kept(tmp_path, kind):
    from rmp.errors import InvalidParameter
    from rmp.outputs import Outputs

    outs = Outputs()
    if kind == "file":
        target = tmp_path / "o.json"
        outs.add("--json", target, (".json",))
    else:
        target = tmp_path / "rep" / "report.md"
        outs.add_folder("--out", tmp_path / "rep", ["a.md", "report.md"])
    outs.check()
    with pytest.raises(InvalidParameter, match="appeared while this command ran"):
        with outs:
            if kind == "file":
                outs.temp("--json").write_text("second run")
            else:
                d = outs.staging("--out")
                (d / "a.md").write_text("second run")
                (d / "report.md").write_text("second run")
            target.parent.mkdir(exist_ok=True)
            target.write_text("first run")  # the other run finished first
    assert target.read_text() == "first run"
    assert sorted(p.name for p in target.parent.iterdir()) == [target.name]  # no temporary, no half commit


def test_two_plans_onto_one_json_second_refused(tmp_path, monkeypatch, capsys):
    import rmp.cli as cli

    real = cli.plan.run_plan

    def first_run_finishes_meanwhile(*a, **k):
        out = real(*a, **k)
        (tmp_path / "o.json").write_text("the first run's plan")
        return out

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli.plan, "run_plan", first_run_finishes_meanwhile)
    assert main(["plan", *T, "--json", "o.json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "appeared" in err[0] and "--force" in err[0]
    assert (tmp_path / "o.json").read_text() == "the first run's plan"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.json"]


def test_force_onto_a_fifo_writes_into_it(tmp_path, monkeypatch, capsys):
    import threading

    fifo = tmp_path / "plan.json"  # a FIFO, named as a JSON (any name works with --force)
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    monkeypatch.chdir(tmp_path)
    assert main(["plan", *T, "--json", str(fifo), "--force"]) == 0
    reader.join(30)
    assert fifo.is_fifo() and b'"waypoints"' in got[0]
    assert main(["plan", *T, "--json", str(fifo)]) == 2  # without --force it exists like any file
    assert "exists" in capsys.readouterr().err and fifo.is_fifo()


@pytest.mark.parametrize("value, on", [("1", True), ("true", True), ("Yes", True), ("on", True), ("0", False),
                                       ("false", False), ("no", False), ("off", False), ("", False), ("False", False)])
def test_rmp_debug_words(monkeypatch, value, on):
    from rmp.guard import debug_enabled

    monkeypatch.setenv("RMP_DEBUG", value)
    assert debug_enabled([]) is on


@pytest.mark.parametrize("line", ["a\nb", "tab\there", "esc\x1b[31m", "cr\rover", "ls\u2028ps\u2029", "nul\x00"])
def test_a_failure_line_escapes_control_characters(line):
    from rmp.errors import InvalidParameter
    from rmp.guard import describe_failure

    for exc in (InvalidParameter(f"bad {line}"), FileNotFoundError(2, "No such file", f"/x/{line}")):
        text, code = describe_failure(exc)
        assert code == 2 and len(text.splitlines()) == 1 and not any(ord(c) < 32 or c in "\u2028\u2029" for c in text)


@pytest.mark.parametrize("what", ["file", "unwritable"])
def test_rmp_cache_that_cannot_be_used_fails_before_the_map_is_built(tmp_path, monkeypatch, capsys, what):
    import rmp.maps

    cache = tmp_path / "cache"
    cache.write_text("a file") if what == "file" else monkeypatch.setattr(
        rmp.outputs.tempfile, "mkstemp", lambda **k: (_ for _ in ()).throw(PermissionError(13, "Permission denied")))
    (tmp_path / "r.toml").write_text("[geometry]\nl1 = 0.15\n")
    monkeypatch.setenv("RMP_CACHE", str(cache))
    monkeypatch.setattr(rmp.maps, "monte_carlo", lambda *a, **k: pytest.fail("the map was built"))
    assert main(["reliable-cicn", "--robot", str(tmp_path / "r.toml")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "RMP_CACHE" in err[0], err


def test_unusable_home_falls_back_to_a_private_temporary_cache(tmp_path, monkeypatch):
    """HOME not writable (and rmp's sources not either): numba and matplotlib caches go to tmp/rmp-<uid>."""
    import tempfile

    import rmp

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.delenv("MPLCONFIGDIR", raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.delenv("XDG_CONFIG_HOME", raising=False)
    monkeypatch.setenv("HOME", "/proc/rmp-no-home")
    monkeypatch.setattr(tempfile, "gettempdir", lambda: str(tmp_path))
    real = os.access
    here = str(Path(rmp.__file__).resolve().parent)
    monkeypatch.setattr(os, "access", lambda p, mode: False if str(p).startswith(here) else real(p, mode))
    rmp._numba_cache_fallback()
    rmp._matplotlib_config_fallback()
    base = tmp_path / f"rmp-{os.getuid()}"
    assert os.environ["NUMBA_CACHE_DIR"] == str(base / "numba") and (base / "numba").is_dir()
    assert os.environ["MPLCONFIGDIR"] == str(base / "matplotlib")
    assert base.stat().st_mode & 0o777 == 0o700


def test_import_with_unusable_home_prints_nothing(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("MPLCONFIGDIR", "XDG_CACHE_HOME", "XDG_CONFIG_HOME")}
    env.update(HOME="/proc/rmp-no-home", TMPDIR=str(tmp_path), PYTHONPATH=str(ROOT))
    p = subprocess.run([sys.executable, "-c", "import rmp, matplotlib.pyplot as plt; plt.figure(); print('ok')"],
                       capture_output=True, text=True, env=env, timeout=120, cwd=tmp_path)
    assert p.returncode == 0 and p.stdout.strip() == "ok" and p.stderr == "", p.stderr


def test_maps_build_refuses_what_map_readers_refuse():
    from rmp.errors import InvalidParameter
    from rmp.maps import MapSpec
    from rmp.thresholds import Threshold

    for alphas in ((0.5, -0.5, 0.5), (0.0, -0.0)):
        with pytest.raises(InvalidParameter, match="different"):
            MapSpec(alphas=alphas)
        with pytest.raises(InvalidParameter):  # what the reader (the curve over alpha) says of such alphas
            Threshold(tuple(sorted(alphas)), tuple(0.2 for _ in alphas))
    with pytest.raises(InvalidParameter, match="different"):  # alpha_index finds alphas to 1e-9: one of them only
        MapSpec(alphas=(0.1, 0.1 + 1e-12))
    assert MapSpec(alphas=(0.5, -0.5)).alphas == (0.5, -0.5)  # unsorted is fine: readers sort


def test_output_folder_probe_leaves_no_trace(tmp_path):
    from rmp.outputs import check_folder

    (tmp_path / "keep").mkdir()
    before = (tmp_path / "keep").stat().st_mtime_ns
    check_folder(tmp_path / "keep", "--out")
    check_folder(tmp_path / "keep" / "new" / "deeper", "--out")
    assert list((tmp_path / "keep").iterdir()) == [] and (tmp_path / "keep").stat().st_mtime_ns == before
