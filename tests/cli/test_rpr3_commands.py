"""The planar 3RPR through every command (`rmp.cli.main`, `app.py --headless`) and through the App, end to end,
with small sample counts: its own map built and cached, plans with both planners at constant and turning alpha
that pass the whole-path check, joint-space trajectories in leg lengths, the app's drawing of the machine, and
`reproduce` refused in one line."""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rmp import arch
from rmp.app.scene_view import BLUE, HOUSING, ORANGE, RED, ROLE_COLOURS, Z_HANDLE
from rmp.cli import main
from rmp.errors import RmpError
from rmp.io.robot import load_robot
from rmp.report.browser import find_chromium
from tests.conftest import open_app
from tests.waiting import BROWSER_WAIT_MS, wait_until

ROOT = Path(__file__).resolve().parents[2]
ROBOT = str(ROOT / "assets" / "robots" / "3rpr.toml")
DETOUR = ["--start", "-0.23", "-0.05", "0", "--goal", "-0.06", "-0.12", "0"]  # the stroke notch: a detour
TURN = ["--start", "-0.15", "0.0", "-10deg", "--goal", "-0.08", "-0.1", "10deg"]  # the platform turns by 20 deg
SMALL_MAP = ["--resolution", "0.01", "--samples", "4000"]  # the five paper alphas, a coarse lattice


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """A private map cache holding the 3RPR's map, built by `rmp maps build` (small) where the commands look
    for a robot's map (its content hash), so every command below uses it instead of building its own."""
    folder = tmp_path_factory.mktemp("rmp_cache")
    mp = pytest.MonkeyPatch()
    mp.setenv("RMP_CACHE", str(folder))
    robot = load_robot(ROBOT)
    out = folder / "maps" / f"{robot.hash}.npz"
    out.parent.mkdir()
    assert (
        main(["maps", "build", "--robot", ROBOT, *SMALL_MAP, "--out", str(out), "--json", str(folder / "build.json")])
        == 0
    )
    summary = json.loads((folder / "build.json").read_text())
    assert summary["robot"]["hash"] == robot.hash and len(summary["alphas"]) == 5
    assert 0 < summary["in_workspace"] < 5 * summary["nodes"]  # cells over the five alphas
    yield folder
    mp.undo()


def _json(args, tmp_path, name="out.json"):
    path = tmp_path / name
    assert main([*args, "--robot", ROBOT, "--json", str(path)]) == 0
    return json.loads(path.read_text())


@pytest.mark.slow
def test_evaluate_and_predict_agree_at_a_band_pose_and_outside_the_stroke(cache, tmp_path):
    """Monte Carlo and the first-order estimator of the 3RPR agree where P_F is neither 0 nor 1; a pose with a leg
    outside its stroke has ICN 0 and P_F 1."""
    m = load_robot(ROBOT).manipulator
    rng = np.random.default_rng(0)
    cand = np.column_stack([rng.uniform(-0.2, 0.2, 4000), rng.uniform(-0.1, 0.2, 4000), np.zeros(4000)])
    v = arch.nominal_icn(m, cand)
    band = cand[(v > 0.102) & (v < 0.106)][0]
    pose = [repr(float(c)) for c in band]
    ev = _json(["evaluate", "--pose", *pose, "--samples", "20000"], tmp_path, "ev.json")
    pr = _json(["predict", "--pose", *pose], tmp_path, "pr.json")
    mc, fo = ev["poses"][0]["p_f"], pr["poses"][0]["p_f"]
    assert 0.02 < mc < 0.98 and abs(mc - fo) < 0.1, (mc, fo)
    out = _json(["evaluate", "--pose", "0.3", "0.3", "0", "--samples", "2000"], tmp_path, "out.json")["poses"][0]
    assert out["icn"] == 0 and out["p_f"] == 1.0


def test_reliable_cicn_of_the_3rpr_map_lies_between_cicn_and_one(cache, tmp_path, capsys):
    obj = _json(["reliable-cicn", "--alpha", "0"], tmp_path)
    assert obj["cicn"] == 0.1 < obj["reliable_cicn"] < 1
    curve = _json(["reliable-cicn"], tmp_path, "all.json")
    assert len(curve["curve"]["alphas"]) == 5 and all(0.1 < c < 1 for c in curve["curve"]["values"])
    assert obj["reliable_cicn"] in curve["curve"]["values"]  # alpha = 0 is a map alpha: its own value


@pytest.mark.slow
def test_maps_plot_draws_every_alpha_of_the_cached_map(cache, tmp_path, capsys):
    out = tmp_path / "figs"
    assert main(["maps", "plot", "--robot", ROBOT, "--out", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(
        [f"maps_alpha_{d:+04d}deg.png" for d in (-30, -15, 0, 15, 30)] + ["reliable_cicn_over_alpha.png"]
    )
    assert all((out / n).stat().st_size > 20_000 for n in names)


@pytest.mark.parametrize("planner", ["graph", "ga"])
@pytest.mark.slow
def test_detour_plans_pass_the_whole_path_check(cache, tmp_path, planner):
    """Both planners go round the stroke notch (longer than the straight line, which leaves the workspace), and
    `check-path --threshold reliable` passes the plan JSON; the trajectory lists leg lengths in metres that equal
    the legs' |B_i - A_i| (not angles)."""
    extra = ["--generations", "3000", "--seed", "1"] if planner == "ga" else []
    traj = tmp_path / "t.csv"
    plan = _json(["plan", *DETOUR, "--planner", planner, *extra, "--trajectory", str(traj)], tmp_path, "plan.json")
    straight = math.hypot(0.17, 0.07)
    assert plan["feasible"] and straight < plan["length_m"] < 3 * straight
    m = load_robot(ROBOT).manipulator
    assert not arch.path_valid(m, np.array([plan["start"], plan["goal"]]))  # the straight segment fails
    rep = _json(
        ["check-path", "--path", str(tmp_path / "plan.json"), "--threshold", "reliable", "--samples", "4000"],
        tmp_path,
        "check.json",
    )
    assert rep["feasible"] and rep["violations"] == [] and rep["min_icn"] > plan["threshold"]
    assert rep["p_f_path"] < 0.01
    rows = list(csv.DictReader(traj.open()))
    assert list(rows[0])[:10] == [
        "s_m",
        "x_m",
        "y_m",
        "alpha_rad",
        "rho_1_m",
        "rho_2_m",
        "rho_3_m",
        "beta_1_rad",
        "beta_2_rad",
        "beta_3_rad",
    ]
    pose = np.array([[float(rows[7][k]) for k in ("x_m", "y_m", "alpha_rad")]])
    legs = np.linalg.norm(arch.inverse_kinematics(m, pose).B[0] - m.base, axis=1)
    np.testing.assert_allclose([float(rows[7][f"rho_{i}_m"]) for i in (1, 2, 3)], legs, atol=1e-8)
    lo, hi = m.stroke
    assert all(lo <= float(r[f"rho_{i}_m"]) <= hi for r in rows for i in (1, 2, 3))


@pytest.mark.parametrize("planner", ["graph", "ga"])
@pytest.mark.slow
def test_turning_plans_keep_both_alphas_and_pass_the_whole_path_check(cache, tmp_path, planner):
    extra = ["--generations", "2000"] if planner == "ga" else []
    plan = _json(["plan", *TURN, "--planner", planner, *extra], tmp_path, "plan.json")
    assert plan["start"][2] == pytest.approx(math.radians(-10)) and plan["goal"][2] == pytest.approx(math.radians(10))
    assert plan["waypoints"][0] == plan["start"] and plan["waypoints"][-1] == plan["goal"]
    alphas = np.array(plan["waypoints"])[:, 2]
    assert (alphas >= math.radians(-10) - 1e-12).all() and (alphas <= math.radians(10) + 1e-12).all()
    assert plan["feasible"] and "threshold_curve" in plan
    rep = _json(
        ["check-path", "--path", str(tmp_path / "plan.json"), "--threshold", "reliable", "--samples", "4000"],
        tmp_path,
        "check.json",
    )
    assert rep["feasible"] and rep["violations"] == [] and rep["p_f_path"] < 0.01


def test_endpoints_on_two_sides_of_the_singular_band_are_infeasible_in_one_line(cache, capsys):
    assert main(["plan", "--robot", ROBOT, "--start", "-0.1", "0.1", "0", "--goal", "0.2", "0.0", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not connected" in err


def test_reproduce_refuses_another_architecture_in_one_line(cache, tmp_path, capsys):
    assert main(["reproduce", "--robot", ROBOT, "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "3RPR" in err and "paper's 3RRR" in err
    assert not (tmp_path / "r").exists()


@pytest.mark.slow
def test_headless_app_plans_and_screenshots_the_3rpr(cache, tmp_path):
    try:
        find_chromium()
    except RmpError as exc:
        if os.environ.get("CI"):
            pytest.fail(f"the headless screenshot needs Chromium in CI: {exc}")
        pytest.skip(str(exc))
    shot = tmp_path / "shot.png"
    r = subprocess.run(
        [
            sys.executable,
            "app.py",
            "--headless",
            "--robot",
            ROBOT,
            *DETOUR,
            "--screenshot",
            str(shot),
            "--width",
            "640",
            "--height",
            "480",
            "--json",
            str(tmp_path / "plan.json"),
            "--out",
            str(tmp_path / "o"),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=240,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert "reliable: yes" in r.stdout
    from PIL import Image

    img = np.asarray(Image.open(shot).convert("RGB"))[:480].astype(int)
    for colour in (HOUSING, BLUE, ORANGE):  # cylinders, rods and the platform are on screen
        assert (np.abs(img - colour).sum(-1) < 40).sum() > 30, colour
    assert json.loads((tmp_path / "plan.json").read_text())["feasible"]


# -- the App object, as tests/test_app.py drives it ---------------------------------------------------------
@pytest.fixture()
def app3rpr(cache, tmp_path):
    with open_app(tmp_path, ROBOT) as a:
        yield a


def _wait(cond, timeout=60.0):
    return wait_until(cond, timeout)


def _at_alpha_zero(a):
    a.task_tab.alpha_start.value = a.task_tab.alpha_goal.value = 0.0  # [deg]; the sliders' callbacks run
    assert a.session.task.alpha_start == a.session.task.alpha_goal == 0.0


def _drag(a, name, xy):
    a.view.handles[name].position = (*xy, Z_HANDLE)
    a._handle_moved(name)


def test_app_draws_cylinders_rods_and_platform_and_warns_outside_the_stroke(app3rpr):
    """The 3RPR's drawing: one node per part of its record (cylinder, rod, platform) in its role's colour; a
    pose with a leg outside its stroke turns the whole mechanism red, with straight legs and no cylinders, and
    the status says which leg."""
    a = app3rpr
    _at_alpha_zero(a)
    _drag(a, "start", (-0.23, -0.05))
    assert [n.name for n in a.view.links] == ["/robot/cylinder", "/robot/rod", "/robot/platform"]
    assert [tuple(n.colors) for n in a.view.links] == [HOUSING, BLUE, ORANGE]
    m = a.session.m
    cyl, rod = a.view.links[0].points, a.view.links[1].points  # (3, 2, 3) each, float32 in the scene
    np.testing.assert_allclose(np.linalg.norm(cyl[:, 1, :2] - cyl[:, 0, :2], axis=1), m.stroke[0], atol=1e-6)
    legs = np.linalg.norm(rod[:, 1, :2] - cyl[:, 0, :2], axis=1)  # cylinder plus rod: the leg length
    np.testing.assert_allclose(legs, arch.inverse_kinematics(m, np.array([[-0.23, -0.05, 0.0]])).theta[0], atol=1e-6)
    assert a.view.mechanism_problem is None and "cannot take" not in a.run.status.content
    _drag(a, "start", (0.0, -0.2))  # leg 3, from the top base joint, is 0.51 m long: above its stroke
    why = a.view.mechanism_problem
    assert why == "leg 3 is 0.5101 m long, above its stroke [0.1, 0.45] m"
    assert all(tuple(n.colors) == RED for n in a.view.links)
    assert (a.view.joints.colors[3:] == RED).all() and (a.view.joints.colors[:3] == ROLE_COLOURS["base"]).all()
    np.testing.assert_allclose(a.view.links[0].points[:, 0], a.view.links[0].points[:, 1])  # no cylinders
    assert "outside the workspace" in a.run.status.content and why in a.run.status.content
    assert a.run.plan_btn.disabled
    _drag(a, "start", (-0.23, -0.05))  # back inside: the machine's colours and no warning
    assert [tuple(n.colors) for n in a.view.links] == [HOUSING, BLUE, ORANGE] and a.view.mechanism_problem is None
    assert "cannot take" not in a.run.status.content


@pytest.mark.slow
def test_app_plans_compares_keeps_and_exports_the_3rpr(app3rpr):
    a = app3rpr
    _at_alpha_zero(a)
    _drag(a, "start", (-0.23, -0.05))
    _drag(a, "goal", (-0.06, -0.12))
    assert a.session.task.poses()[0] == pytest.approx((-0.23, -0.05, 0.0)) and not a.run.plan_btn.disabled
    assert a.plan()
    assert _wait(lambda: not a.session.running and a.session.result is not None)
    r = a.session.result
    assert r.feasible and r.planner == "graph" and "reliable along the whole path" in a.run.status.content
    name, content = a.files.payload("trajectory")
    assert name.endswith("_trajectory.csv")
    header = content.decode().splitlines()[0].split(",")
    assert header[4:10] == ["rho_1_m", "rho_2_m", "rho_3_m", "beta_1_rad", "beta_2_rad", "beta_3_rad"]
    plan = json.loads(a.files.payload("plan")[1])
    assert plan["waypoints"] == r.waypoints.tolist() and plan["robot"]["name"] == "my 3RPR"
    a.task_tab.g_max.value = 1500  # a short GA run: the wiring, not the GA
    assert a.compare.compare_strategies()
    assert _wait(lambda: not a.session.running and "compared strategies" in a.run.status.content, 120)
    assert [(p.result.strategy, p.result.planner) for p in a.book.plans] == [
        ("reliable", "graph"),
        ("unreliable", "graph"),
        ("reliable", "ga"),
        ("unreliable", "ga"),
    ]
    assert _wait(lambda: not a.book.pending(), 120)
    assert a.book.plans[0].p_f_path < 0.01
    assert a.files.payload("plans")[1].decode().splitlines()[1].startswith("1,red,reliable,graph,0,T1")
    a.run.scrub.value = 50.0  # the scrubber draws the machine along the plan: inside the stroke everywhere
    a.scrub()
    assert a.view.mechanism_problem is None and tuple(a.view.links[1].colors) == BLUE


@pytest.mark.e2e
@pytest.mark.slow
def test_in_the_browser_plan_draws_the_3rpr_and_its_path(app3rpr):
    """One browser check: the page connects, Plan clicked in the page plans the 3RPR's detour, and the render shows
    its cylinders and rods; hiding the mechanism's nodes changes the picture (they are on screen)."""
    try:
        find_chromium()
    except RmpError as exc:
        if os.environ.get("CI"):
            pytest.fail(f"e2e tests need Chromium in CI: {exc}")
        pytest.skip(str(exc))
    from rmp.app.headless import render_view
    from rmp.report.browser import HeadlessPage, wait_connected
    from rmp.report.scene import TOP_VIEW

    a = app3rpr
    _at_alpha_zero(a)
    _drag(a, "start", (-0.23, -0.05))
    _drag(a, "goal", (-0.06, -0.12))
    url = f"http://127.0.0.1:{a.server.get_port()}/"
    with HeadlessPage(url, width=1280, height=800) as page:
        page.context.set_default_timeout(BROWSER_WAIT_MS)
        wait_connected(page)
        assert _wait(lambda: len(a.server.get_clients()) == 1)
        page.get_by_role("button", name="Plan", exact=True).click()
        assert _wait(lambda: a.session.result is not None and "Done" in a.run.status.content, 60)
        assert a.session.result.feasible
        page.get_by_text("Done:").first.wait_for(timeout=30_000)  # the page shows it too (slow under load)
        img = render_view(a.server, page, TOP_VIEW, 600, 600).astype(int)
        for colour in (HOUSING, BLUE):
            assert (np.abs(img - colour).sum(-1) < 40).sum() > 20, colour
        for node in a.view.links:
            node.visible = False
        page.wait_for_timeout(500)
        without = render_view(a.server, page, TOP_VIEW, 600, 600).astype(int)
        assert (np.abs(img - without).max(axis=-1) > 60).sum() > 200
