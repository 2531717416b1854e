"""The public face (`import rmp`): one robot in every call, no silent default, typed results whose `to_dict()` is
the CLI's JSON, the old split calls deprecated, and a light import."""

from __future__ import annotations

import contextlib
import io
import json
import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import rmp
from rmp.cli import main
from rmp.errors import InvalidParameter
from tests.io.test_robot import _reference_icn

ROOT = Path(__file__).resolve().parents[1]
# The robot: the paper's geometry with sigma_l1 = 2 mm (the paper's is 0.6 mm)
WIDE_SIGMA = (ROOT / "assets" / "robots" / "paper.toml").read_text().replace("sigma_l1 = 0.0006", "sigma_l1 = 0.002")
# nominal ICN 0.104, 0.110 and 0.118: near CICN = 0.1, where the tolerances decide
POSES = np.array([[0.192, -0.064, 0.3777], [0.0872, -0.1422, -0.4433], [-0.1825, 0.108, -0.2756]])


@pytest.fixture(scope="module")
def wide(tmp_path_factory) -> tuple[Path, rmp.Robot]:
    f = tmp_path_factory.mktemp("robot") / "wide_sigma.toml"
    f.write_text(WIDE_SIGMA)
    return f, rmp.load_robot(f)


def _cli_json(argv: list[str]) -> dict:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(argv) == 0
    return json.loads(buf.getvalue())


def _independent_p_f(robot: rmp.Robot, pose: np.ndarray, n: int, seed: int) -> float:
    """P_F at `pose` by the test's own model: link lengths drawn with numpy, eqs. (18)-(26) written out."""
    m, u = robot.manipulator, robot.uncertainty
    rng = np.random.default_rng(seed)
    l1 = np.asarray(m.l1) + rng.normal(0.0, u.sigma_l1, (n, 3))
    l2 = np.asarray(m.l2) + rng.normal(0.0, u.sigma_l2, (n, 3))
    icn_e = np.array([_reference_icn(m, pose, l1=l1[j], l2=l2[j]) for j in range(n)])
    return float(np.mean(icn_e <= robot.cicn))


def test_custom_sigma_gives_one_p_f_through_python_the_cli_and_an_independent_model(wide):
    f, robot = wide
    assert robot.uncertainty.sigma_l1 == (0.002, 0.002, 0.002) or np.allclose(robot.uncertainty.sigma_l1, 0.002)
    est = rmp.monte_carlo(robot, POSES, samples=20_000, seed=3)
    paper = rmp.monte_carlo(rmp.load_robot(), POSES, samples=20_000, seed=3)
    assert (est.p_f > 3 * paper.p_f).all() and (est.p_f[:2] > paper.p_f[:2] + 0.05).all()  # the file's sigma
    argv = ["evaluate", "--robot", str(f), "--samples", "20000", "--seed", "3", "--json"]
    for p in POSES:
        argv[1:1] = ["--pose", *map(repr, p.tolist())]
    cli = _cli_json(argv)
    by_pose = {tuple(r[k] for k in ("x", "y", "alpha")): r["p_f"] for r in cli["poses"]}
    for p, v in zip(POSES.tolist(), est.p_f.tolist()):
        assert by_pose[tuple(p)] == pytest.approx(v, rel=1e-12)
    for k, p in enumerate(POSES):  # independent draws: agree within 4.5 standard errors of the difference
        ref = _independent_p_f(robot, p, 6000, seed=11 + k)
        se = math.sqrt(est.p_f[k] * (1 - est.p_f[k]) / 20_000 + ref * (1 - ref) / 6000)
        assert abs(ref - est.p_f[k]) <= 4.5 * se + 1e-9, (p, ref, est.p_f[k])


def test_failure_estimate_to_dict_is_the_cli_json(wide):
    f, robot = wide
    est = rmp.monte_carlo(robot, POSES[:2], samples=3000, seed=4)
    argv = ["evaluate", "--robot", str(f), "--samples", "3000", "--seed", "4", "--json"]
    for p in POSES[:2]:
        argv[1:1] = ["--pose", *map(repr, p.tolist())]
    cli = _cli_json(argv)
    cli["poses"] = sorted(cli["poses"], key=lambda r: r["x"])
    mine = est.to_dict()
    mine["poses"] = sorted(mine["poses"], key=lambda r: r["x"])
    assert json.loads(json.dumps(mine)) == cli


def test_old_split_call_without_uncertainty_fails_and_with_it_warns(wide):
    _, robot = wide
    with pytest.raises(InvalidParameter, match="uncertainty= and cicn=.*pass the robot"):
        rmp.monte_carlo(robot.manipulator, POSES, n_samples=1000)
    with pytest.raises(InvalidParameter, match="cicn=.*pass the robot"):
        rmp.check_path(robot.manipulator, POSES, rmp.estimator(robot), uncertainty=robot.uncertainty)
    with pytest.warns(DeprecationWarning, match=r"monte_carlo\(robot, poses"):
        old = rmp.monte_carlo(
            robot.manipulator, POSES, uncertainty=robot.uncertainty, cicn=robot.cicn, n_samples=2000, seed=1
        )
    new = rmp.monte_carlo(robot, POSES, samples=2000, seed=1)
    np.testing.assert_array_equal(old.p_f, new.p_f)
    with pytest.warns(DeprecationWarning, match=r"rmp\.plan\(robot"):
        assert callable(rmp.plan_task)
    with pytest.raises(InvalidParameter, match="first argument must be a robot"):
        rmp.monte_carlo("paper", POSES)
    with pytest.raises(TypeError, match="unexpected keyword argument 'sample'"):
        rmp.monte_carlo(robot, POSES, sample=10)


def test_an_explicit_cicn_overrides_the_robots_and_nothing_else_does():
    robot = rmp.load_robot()
    a = rmp.monte_carlo(robot, POSES, samples=4000, seed=2)
    b = rmp.monte_carlo(robot, POSES, samples=4000, seed=2, cicn=0.12)
    assert a.cicn == robot.cicn == 0.1 and b.cicn == 0.12 and (b.p_f >= a.p_f).all()


def test_plan_and_check_path_take_the_robot_and_report_as_the_cli_does(tmp_path):
    robot = rmp.load_robot()
    start, goal = (-0.045, 0.215, math.pi / 6), (0.14, -0.18, math.pi / 6)
    result = rmp.plan(robot, start, goal)
    assert result.feasible and result.to_dict()["robot"] == robot.to_dict()
    out = tmp_path / "plan.json"
    assert main(["plan", "--start", *map(repr, start), "--goal", *map(repr, goal), "--json", str(out)]) == 0
    cli = json.loads(out.read_text())
    mine = result.to_dict()
    for key in ("robot", "waypoints", "feasible", "length_m", "threshold", "planner", "strategy"):
        assert json.dumps(mine[key]) == json.dumps(cli[key]), key
    report = rmp.check_path(robot, result.waypoints, threshold="reliable", samples=4000)
    assert report.feasible and report.min_icn > rmp.reliable_cicn(robot, alpha=math.pi / 6)
    cli = _cli_json(["check-path", "--path", str(out), "--threshold", "reliable", "--samples", "4000", "--json"])
    mine = report.to_dict()
    assert mine["robot"] == cli["robot"] and mine["min_icn"] == pytest.approx(cli["min_icn"], rel=1e-12)
    assert mine["p_f_path"] == pytest.approx(cli["p_f_path"], rel=1e-12)


def test_every_public_name_resolves_and_is_listed():
    for name in rmp.__all__:
        assert getattr(rmp, name) is not None, name
    assert {
        "load_robot",
        "monte_carlo",
        "check_path",
        "plan",
        "failure_map",
        "estimator",
        "reliable_cicn",
        "tolerances",
        "subset_simulation",
        "Robot",
    } <= set(dir(rmp))
    with pytest.raises(AttributeError):
        rmp.no_such_name  # noqa: B018


def test_import_rmp_is_light():
    """`import rmp` loads no planner, numba, torch, scipy or matplotlib (0.04 s here; the issue asks < 0.5 s)."""
    code = "import sys, rmp; print(sorted(m for m in ('numba', 'torch', 'scipy', 'matplotlib') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


def test_rmp_help_imports_no_command_module():
    code = (
        "import sys, contextlib, io\nfrom rmp.cli import main\nwith contextlib.redirect_stdout(io.StringIO()):\n"
        "    try: main(['--help'])\n    except SystemExit: pass\n"
        "print(sorted(m for m in ('numba', 'torch', 'scipy', 'matplotlib', 'rmp.cli.plan') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


def test_no_deprecation_warning_from_the_library_itself():
    """The library's own calls use the robot-first forms (or the engines): a plan and a path check raise none."""
    robot = rmp.load_robot()
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        r = rmp.plan(robot, (-0.045, 0.215, math.pi / 6), (0.14, -0.18, math.pi / 6))
        rmp.check_path(robot, r.waypoints, samples=1000)
