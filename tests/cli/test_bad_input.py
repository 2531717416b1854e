"""Every bad input is answered in one line on stderr with exit code 2, and leaves the folder as it was.

The battery covers every command of `rmp` and `app.py`: bad numbers, files, assets, sizes, output
paths and options. Each case runs in a folder holding files a user made; afterwards every file must
be byte for byte and time for time as before, and nothing new may exist.
"""

import json
import os
from pathlib import Path

import numpy as np
import pytest

import app as app_py
from rmp.cli import main
from rmp.io.assets import ASSETS

ROOT = Path(__file__).resolve().parents[2]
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
    (d / "big.csv").write_text(
        "x,y,alpha\n" + "\n".join(f"{x:.4f},{y:.4f},0" for x, y in rng.uniform(-0.1, 0.1, (6000, 2)))
    )
    (d / "figs").mkdir()
    (d / "figs" / "maps_alpha_-030deg.png").write_bytes(b"a figure the user keeps")
    (d / "rep").mkdir()
    (d / "rep" / "report.md").write_text("an earlier report")
    # assets cut short, inputs too deep or too large, robots that cannot work
    (d / "empty.npz").write_bytes(b"")
    (d / "trunc.npz").write_bytes((ASSETS / "paper_map.npz").read_bytes()[:5000])
    (d / "deep.json").write_text('{"waypoints": ' + "[" * 100_000 + "]" * 100_000 + "}")
    (d / "bigint.json").write_text('{"waypoints": [[1' + "0" * 400 + ", 0, 0], [0.01, 0, 0]]}")
    (d / "hugeint.json").write_text('{"waypoints": [[1' + "0" * 5000 + ", 0, 0], [0.01, 0, 0]]}")
    (d / "bool.json").write_text('{"waypoints": [[true, 0, 0], [0.01, 0, 0]]}')
    (d / "boolrow.json").write_text('{"waypoints": [[0, 0, 0], [0.01, false, 0]]}')
    (d / "far.csv").write_text("x,y,alpha\n0,0,0\n1e300,0,0\n")
    (d / "far2.csv").write_text("x,y,alpha\n0,0,0\n0,-1e200,1e200\n")
    (d / "longcell.csv").write_text("x,y,alpha\n0,0," + "+" * 120_000 + "0\n0.01,0,0\n")
    (d / "bigint.toml").write_text("[geometry]\nl1 = 1" + "0" * 400 + "\n")
    (d / "tiny.toml").write_text("[geometry]\nl1 = 0.1001\nl2 = 0.1001\n")  # one lattice node, ICN 0.03
    (d / "strict.toml").write_text('name = "too strict"\n[failure]\ncicn = 0.99995\n')  # no ICN above it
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
    "ob_key.toml": "[[cylinder]]\ncenter = [0, 0]\n",
    "ob_inner.toml": "[[circle]]\ncentre = [0.12, -0.02]\nradius = 0.01\n",
    "ob_missing.toml": "[[circle]]\ncenter = [0.12, -0.02]\n",
    "ob_text.toml": '[[circle]]\ncenter = ["a", 0]\nradius = 0.01\n',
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
    ("rmp", ["maps", "build", "--out", "adir"], "--out adir is a folder"),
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
    (
        "rmp",
        [
            "plan",
            "--start",
            "0.148",
            "-0.0442",
            "-0.3119",
            "--goal",
            "-0.2465",
            "-0.0616",
            "0.4586",
            "--turn-spacing",
            "0.001",
        ],
        "turning lattice spacing",
    ),
    (
        "rmp",
        [
            "plan",
            "--planner",
            "ga",
            "--check",
            "waypoints",
            "--start",
            "0.148",
            "-0.0442",
            "-0.3119",
            "--goal",
            "-0.2465",
            "-0.0616",
            "0.4586",
        ],
        "constant-alpha method",
    ),
    ("rmp", ["reproduce", "--seeds", "0", "--out", "r2"], "--seeds"),
    ("rmp", ["reproduce", "--out", "rep"], "exists"),
    ("rmp", ["reproduce", "--out", "afile.txt"], "not a folder"),
    ("rmp", ["reproduce", "--out", "r3", "--generations", "0"], "max_generations"),
    ("rmp", ["nonsense"], "invalid choice"),
    # cache: the --json file is checked before anything is listed or cleared
    ("rmp", ["cache", "--json", "existing.json"], "exists"),
    ("rmp", ["cache", "--clear", "--json", "afile.txt/o.json"], "afile.txt"),
    ("rmp", ["cache", "--clear", "--json", "o.txt"], "extension"),
    ("rmp", ["cache", "--clear", "yes"], "unrecognized"),
    # app.py (headless and the arguments of the interactive app)
    ("app", ["--headless", "--json", "a.json"], "needs --start"),
    ("app", HL, "at least one"),
    ("app", [*HL, "--screenshot", "x.jpg"], "extension"),
    ("app", [*HL, "--screenshot", "x.png", "--width", "10"], "--width"),
    ("app", [*HL, "--screenshot", "x.png", "--height", "100000"], "--height"),
    ("app", [*HL, "--screenshot", "x.png", "--browser", "/nonexistent/chromium"], "--browser"),
    ("app", [*HL, "--json", "existing.json"], "exists"),
    ("app", [*HL, "--json", "a.json", "--export-html", "a.json"], "extension"),
    (
        "app",
        ["--headless", "--start", "0.5", "0.5", "pi/6", "--goal", "0.14", "-0.18", "pi/6", "--json", "a.json"],
        "outside the workspace",
    ),
    (
        "app",
        ["--headless", "--start", "-0.045", "0.215", "0.7", "--goal", "0.14", "-0.18", "0.1", "--json", "a.json"],
        "outside the map's range",
    ),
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
    ("rmp", ["plan", *T, "--obstacles", "ob_key.toml"], "unknown key 'cylinder'"),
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
    (
        "rmp",
        ["evaluate", "--pose", "0.14", "0.18", "0", "--method", "subset", "--target-cov", "0"],
        "--target-cov must",
    ),
    (
        "rmp",
        ["evaluate", "--pose", "0.14", "0.18", "0", "--method", "subset", "--target-cov", "1"],
        "--target-cov must",
    ),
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


# Cases the library answers (rmp.io.pathfiles, rmp.io.numbers) but rmp/cli.py does not call yet: it still has its own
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


@pytest.mark.parametrize("prog, argv, msg", CLI_CASES, ids=[f"{c[0]} {' '.join(c[1])}"[:90] for c in CLI_CASES])
def test_bad_input_through_the_cli_readers(tmp_path, monkeypatch, capsys, prog, argv, msg):
    test_bad_input_is_one_line_exit_2_and_changes_nothing(tmp_path, monkeypatch, capsys, prog, argv, msg)


@pytest.mark.parametrize(
    "argv",
    [
        ["--path", "bom.csv"],
        ["--path", "-1.csv"],
        ["--path", "bom.json"],
        ["--path", "ok.csv", "--seed", "18446744073709551615"],
    ],
)
def test_good_input_through_the_cli_readers(tmp_path, monkeypatch, capsys, argv):
    """A BOM (as spreadsheets save CSV), a file named -1.csv, the largest 64-bit seed: accepted, checked and answered
    (the straight path is not reliable: exit 3 with its report, not a refusal)."""
    rows = b"x,y,alpha\n-0.045,0.215,0.5236\n0.14,-0.18,0.5236\n"
    (tmp_path / "bom.csv").write_bytes(b"\xef\xbb\xbf" + rows)
    (tmp_path / "-1.csv").write_bytes(rows)
    (tmp_path / "ok.csv").write_bytes(rows)
    (tmp_path / "bom.json").write_bytes(b'\xef\xbb\xbf{"waypoints": [[-0.045, 0.215, 0.5236], [0.14, -0.18, 0.5236]]}')
    monkeypatch.chdir(tmp_path)
    assert main(["check-path", *argv, "--samples", "2", "--json"]) == 3, capsys.readouterr().err
    out = capsys.readouterr()
    assert json.loads(out.out)["feasible"] is False and out.err.startswith("rmp: the path fails its check: ")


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
    assert {c[1][0] for c in CASES if c[0] == "rmp"} >= {
        "evaluate",
        "maps",
        "reliable-cicn",
        "predict",
        "train",
        "build-assets",
        "plan",
        "check-path",
        "reproduce",
        "cache",
    }
