"""Every script in examples/ runs in quick mode (`--quick`, RMP_EXAMPLES_QUICK=1) in a subprocess, exits 0, writes
only into its --out folder and prints or writes what its docstring promises.

A new example is picked up by the glob: it gets the generic checks (exit 0, output, nothing written outside --out,
`--help`, docstring, typed `main`) and, once added to CHECKS, its own.
"""

from __future__ import annotations

import ast
import json
import os
import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
SLOW = {"planar_3rpr": "builds the 3RPR's map and planner field on first use (~50 s), then ~5 s"}
NUMBER = r"[-+]?\d*\.?\d+(?:e[-+]?\d+)?"


def run_example(path: Path, tmp_path: Path, *args: str) -> tuple[str, Path]:
    """Run one example in quick mode from an empty folder; (its stdout, its --out folder). Asserts exit 0 and that
    it wrote nothing into the folder it ran from."""
    out, cwd = tmp_path / "out", tmp_path / "cwd"
    cwd.mkdir(parents=True)
    env = {**os.environ, "RMP_EXAMPLES_QUICK": "1", "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, str(path), "--quick", "--out", str(out), *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, f"{path.name} exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}"
    assert proc.stdout.strip(), f"{path.name} printed nothing"
    assert not any(cwd.iterdir()), f"{path.name} wrote outside --out: {sorted(cwd.iterdir())}"
    return proc.stdout, out


def parse_p_f(text: str) -> tuple[float, float, float]:
    """(P_F, lo, hi) of a printed "8.0e-4 [3.5e-4, 1.6e-3]", or (0, 0, hi) of a bound "< 3.7e-4 (95 %)"."""
    if m := re.match(rf"\s*<\s*({NUMBER}) \(95 %\)", text):
        return 0.0, 0.0, float(m[1])
    m = re.match(rf"\s*({NUMBER}) \[({NUMBER}), ({NUMBER})\]", text)
    assert m, f"not a P_F with its interval: {text!r}"
    return float(m[1]), float(m[2]), float(m[3])


def after(label: str, stdout: str) -> str:
    """The text after the first `label` in stdout (to its line's end)."""
    m = re.search(re.escape(label) + r"(.*)", stdout)
    assert m, f"{label!r} not printed:\n{stdout}"
    return m[1]


def p_f_after(label: str, stdout: str) -> tuple[float, float, float]:
    p, lo, hi = parse_p_f(after(label, stdout))
    assert 0.0 <= lo <= p <= hi <= 1.0, (label, p, lo, hi)
    return p, lo, hi


def assert_png(path: Path) -> None:
    assert path.is_file(), f"{path} not written"
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, f"{path}: not a figure ({len(data)} bytes)"


def check_pose_failure_probability(stdout: str, out: Path) -> None:
    rows = json.loads((out / "pose_failure_probability.json").read_text())["poses"]
    lines = [line for line in stdout.splitlines() if line.startswith("pose ")]
    assert len(rows) == len(lines) == 4
    for row, line in zip(rows, lines):
        p, lo, hi = p_f_after("P_F ", line)
        assert row["p_f_ci95"][0] <= row["p_f"] <= row["p_f_ci95"][1]
        assert p == pytest.approx(row["p_f"], rel=0.05, abs=1e-12) and hi == pytest.approx(row["p_f_ci95"][1], rel=0.05)
        assert (row["p_f_count"] == 0) == ("(95 %)" in line)  # zero failures: a bound
    assert rows[0]["p_f"] == 0 and "< 3.7e-4 (95 %)" in lines[0]  # the centre at n_s = 10,000: no failure
    assert 0 < rows[3]["p_f"] < 0.01  # near the CICN: a few failures
    assert not re.search(r"\b0(\.0+)? ?%", stdout), "a zero P_F printed as 0 %"


def check_failure_map(stdout: str, out: Path) -> None:
    pngs = sorted((out / "failure_map").glob("*.png"))
    assert len(pngs) == 6  # five alpha slices and the Reliable CICN over alpha
    for p in pngs:
        assert_png(p)
    cicns = [float(v) for v in re.findall(rf"Reliable CICN ({NUMBER})", stdout)]
    assert len(cicns) == 5 and all(0.1 < c < 1 for c in cicns)
    assert cicns[-1] == pytest.approx(0.1052, abs=1e-4)  # the paper robot's at alpha = 30 deg


def check_plan_and_check(stdout: str, out: Path) -> None:
    report = json.loads((out / "plan_and_check.json").read_text())
    assert "feasible: True" in stdout and report["feasible"] is True
    min_icn, threshold = float(after("min ICN: ", stdout).split(";")[0]), report["threshold"]
    assert min_icn == pytest.approx(report["min_icn"], abs=1e-4) and min_icn > threshold == pytest.approx(0.1052)
    p, lo, hi = p_f_after("P_F(path): ", stdout)
    assert report["n_samples"] == 10_000 and p == pytest.approx(report["p_f_path"], rel=0.05)
    assert [lo, hi] == pytest.approx(report["p_f_path_ci95"], rel=0.05) and p < 0.01
    assert_png(out / "plan_and_check.png")


def check_own_robot_tolerances(stdout: str, out: Path) -> None:
    import rmp

    robot, paper = rmp.load_robot(out / "own_robot.toml"), rmp.load_robot()
    assert robot.hash != paper.hash and robot.manipulator == paper.manipulator
    assert robot.uncertainty.values()["sigma_l1"] == pytest.approx([0.0009] * 3)  # 1.5 x the paper's 0.6 mm
    lines = [line for line in stdout.splitlines() if line.startswith("pose ")]
    pairs = [(p_f_after("paper 3RRR P_F ", line), p_f_after("yours P_F ", line)) for line in lines]
    assert len(pairs) == 3 and any(mine[0] != theirs[0] for theirs, mine in pairs), "sigma x 1.5 changed no P_F"
    assert all(mine[0] >= theirs[0] for theirs, mine in pairs)  # one draw, scaled: looser tolerances fail more
    k = float(re.search(rf"scale k = (?:at least )?({NUMBER})", stdout)[1])
    assert 0.5 < k < 1.0  # 1.5 x the paper's sigma is too loose for P_F(path) <= 1 %, 0.5 x would be needlessly tight
    assert p_f_after("): P_F(path) ", stdout)[2] <= 0.01  # held by the upper end of its interval


def check_planar_3rpr(stdout: str, out: Path) -> None:
    assert "my 3RPR" in stdout and "feasible: True" in stdout
    icn = [float(v) for v in re.findall(rf"ICN ({NUMBER}), P_F", stdout)]
    assert len(icn) == 2 and all(v > 0.1 for v in icn)  # both endpoints well conditioned
    assert float(after("min ICN ", stdout).split()[0]) > float(after("Reliable CICN ", stdout).rstrip(")"))
    assert p_f_after("P_F(path): ", stdout)[0] < 0.01
    assert_png(out / "planar_3rpr.png")


def check_obstacles(stdout: str, out: Path) -> None:
    assert "3 obstacles" in stdout and "feasible: True" in stdout
    length, free = (
        float(v) for v in re.search(rf"length ({NUMBER}) m \(without obstacles ({NUMBER}) m", stdout).groups()
    )
    assert length > free > 0  # the detour around the post on the obstacle-free path
    c_min = float(after("min clearance: ", stdout).split()[0])
    profile = [float(v) for v in re.findall(rf"^  {NUMBER}  {NUMBER}  {NUMBER}\s+({NUMBER})  ", stdout, re.M)]
    assert c_min > 0 and len(profile) == 10 and min(profile) >= c_min - 1e-9
    assert p_f_after("P_F(path) ", stdout)[0] < 0.05
    assert_png(out / "obstacles.png")


def check_rare_event(stdout: str, out: Path) -> None:
    failures = int(after("Monte Carlo, n_s = 40,000: ", stdout).split()[0])
    line = after("Monte Carlo, n_s = 40,000: ", stdout)
    mc_p, _, mc_hi = p_f_after("P_F ", line)
    assert failures <= 3 and mc_p == failures / 40_000
    p, lo, hi = p_f_after("subset simulation: P_F ", stdout)
    assert 0 < lo < p < hi < mc_hi  # resolved, below what plain Monte Carlo could bound
    assert 1e-6 < p < 1e-4 and float(after("CoV ", stdout).split()[0]) <= 0.2


CHECKS: dict[str, Callable[[str, Path], None]] = {
    name.removeprefix("check_"): f for name, f in globals().items() if name.startswith("check_") and callable(f)
}


def _param(path: Path):
    marks = [pytest.mark.slow] if path.stem in SLOW else []
    return pytest.param(path, id=path.stem, marks=marks)


def test_examples_are_found():
    assert len(EXAMPLES) >= 7 and set(CHECKS) <= {p.stem for p in EXAMPLES}, sorted(CHECKS)


@pytest.mark.slow  # a fresh process each, 3-10 s (the obstacles example's field kernels compile on first use)
@pytest.mark.parametrize("path", [_param(p) for p in EXAMPLES])
def test_example_runs_in_quick_mode_and_prints_what_it_promises(path: Path, tmp_path: Path):
    stdout, out = run_example(path, tmp_path)
    CHECKS.get(path.stem, lambda stdout, out: None)(stdout, out)


@pytest.mark.parametrize("path", [pytest.param(p, id=p.stem) for p in EXAMPLES])
def test_example_has_a_docstring_a_typed_main_and_help(path: Path):
    tree = ast.parse(path.read_text())
    doc = ast.get_docstring(tree)
    assert doc and doc.splitlines()[0].endswith(".") and len(doc.splitlines()) > 2, "title line, blank, sentence"
    main = next((n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main"), None)
    assert main is not None and main.returns is not None, "a typed main()"
    assert all(a.annotation is not None for a in main.args.args)
    assert 'if __name__ == "__main__":' in path.read_text()
    assert max(len(line) for line in path.read_text().splitlines()) <= 120
    proc = subprocess.run([sys.executable, str(path), "--help"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and "--quick" in proc.stdout and "--out" in proc.stdout


@pytest.mark.slow
def test_same_seed_same_answer(tmp_path: Path):
    """Seeded: two runs print the same numbers (paths aside)."""
    path = ROOT / "examples" / "pose_failure_probability.py"
    first, out = run_example(path, tmp_path / "a")
    second, _ = run_example(path, tmp_path / "b")
    assert first.replace(str(tmp_path / "a"), "") == second.replace(str(tmp_path / "b"), "")
