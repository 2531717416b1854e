"""The viser app: its wiring without a browser, then end to end in headless Chromium (marker e2e)."""

import ast
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
import viser

from rmp.app.controller import App
from rmp.app.launch import free_port, make_session
from rmp.app.scene_view import GREEN, RED, STALE, Z_HANDLE, colour_of
from rmp.errors import RmpError
from rmp.report.browser import find_chromium
from tests.waiting import wait_until

ROOT = Path(__file__).resolve().parents[2]
TASK = ["--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/6"]


def _long_run(a):
    a.task_tab.planner.value = "ga"
    a.task_tab.g_max.value = 5_000_000
    a.task_tab.stall.value = 1.0


def _wait(cond, timeout=20.0):
    return wait_until(cond, timeout)


# -- wiring, no browser ------------------------------------------------------------------------
def _rmp_imports(path: Path) -> set[str]:
    """The rmp modules a file imports (`from rmp.x import y` counts rmp.x, and rmp.x.y when that is a module)."""
    out = set()
    for n in ast.walk(ast.parse(path.read_text())):
        names = (
            [a.name for a in n.names]
            if isinstance(n, ast.Import)
            else [n.module or ""] + [f"{n.module}.{a.name}" for a in n.names]
            if isinstance(n, ast.ImportFrom)
            else []
        )
        out |= {m for m in names if m.split(".")[0] == "rmp" and _module_file(m) is not None}
    return out


def _module_file(name: str) -> Path | None:
    base = ROOT.joinpath(*name.split("."))
    return next((p for p in (base.with_suffix(".py"), base / "__init__.py") if p.is_file()), None)


def test_the_app_package_is_small_acyclic_and_the_library_never_imports_it():
    app_modules = sorted((ROOT / "rmp" / "app").rglob("*.py"))
    assert len(app_modules) >= 11 and len((ROOT / "app.py").read_text().splitlines()) <= 100
    assert max(len(p.read_text().splitlines()) for p in app_modules) <= 500
    doors = ("app", "cli")  # `rmp app` (rmp.cli) hands over to the app's own front door
    library = [p for p in (ROOT / "rmp").rglob("*.py") if p.relative_to(ROOT / "rmp").parts[0] not in doors]
    assert [p for p in library if any(m.startswith("rmp.app") for m in _rmp_imports(p))] == []
    graph = {".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__"): p for p in app_modules}
    edges = {m: {d for d in _rmp_imports(p) if d in graph and d != m} for m, p in graph.items()}

    def cycle_from(m, stack):
        if m in stack:
            return stack[stack.index(m) :] + [m]
        return next((c for d in sorted(edges[m]) if (c := cycle_from(d, stack + [m]))), None)

    assert [c for m in graph if (c := cycle_from(m, []))] == []


@pytest.mark.slow
def test_plan_twice_does_not_start_a_second_run_and_stop_keeps_the_best(running_app):
    a = running_app
    _long_run(a)
    assert a.session.task.settings.max_generations == 5_000_000  # the GUI number reached the session
    assert a.plan()
    assert _wait(lambda: a.session.snapshot().progress is not None)
    first = a.session._thread
    assert not a.plan() and a.session._thread is first and "already running" in a.run.status.content
    time.sleep(0.3)
    a.stop()
    assert not a.session.running
    assert _wait(lambda: a.session.result is not None)
    assert a.session.result.stopped_by == "cancelled" and "stopped by" not in a.run.status.content
    assert _wait(lambda: "cancelled" in a.run.status.content)
    assert len(a.run.plot.data[0]) >= 2 and a.view.path.visible and not a.files.json_btn.disabled


@pytest.mark.slow
def test_convergence_streams_at_least_five_times_a_second(running_app):
    a = running_app
    _long_run(a)
    pushes = []
    push = a.push
    a.push = lambda: (pushes.append(time.monotonic()), push())
    assert a.plan()
    time.sleep(1.5)
    a.stop()
    during = [t for t in pushes if t <= pushes[0] + 1.0]
    assert len(during) >= 5
    assert len(a.run.plot.data[0]) >= 5 and np.all(np.diff(a.run.plot.data[0]) > 0)


def test_the_live_path_is_sent_again_only_when_it_changed(running_app):
    v = running_app.view
    drawn = []
    draw = v.draw_plan
    v.draw_plan = lambda wp, *a, **k: (drawn.append(np.array(wp)), draw(wp, *a, **k))
    wp = np.array(running_app.session.task.poses())
    for w in (wp, wp.copy(), wp + [0.001, 0, 0], wp + [0.001, 0, 0]):
        v.draw_live(w)
    assert len(drawn) == 2 and np.array_equal(drawn[1], wp + [0.001, 0, 0])
    v.mark_stale()  # the path's colour changed: the same path is drawn afresh
    v.draw_live(wp + [0.001, 0, 0])
    assert len(drawn) == 3 and not v.stale


@pytest.mark.slow
def test_invalid_handle_disables_plan_and_says_why(running_app):
    a = running_app
    a.view.handles["goal"].position = (0.5, 0.5, Z_HANDLE)
    a._handle_moved("goal")
    assert a.session.task.goal == (0.5, 0.5)
    assert tuple(a.task_tab.goal_in.value) == (500.0, 500.0)  # the panel shows mm
    assert a.run.plan_btn.disabled and "outside the workspace" in a.run.status.content
    assert a.view.dots["goal"].color == RED and "outside" in a.view.labels["goal"].text
    assert not a.plan()
    a.task_tab.goal_in.value = (140.0, -180.0)  # typing a valid goal moves the handle back
    assert np.allclose(a.view.handles["goal"].position[:2], (0.14, -0.18))
    assert not a.run.plan_btn.disabled and a.view.dots["goal"].color == GREEN


@pytest.mark.slow
def test_alpha_sliders_set_each_endpoint_and_the_map_follows_the_one_edited(running_app):
    a = running_app
    tt, note = a.task_tab, lambda: a.map_tab.legend_note.content  # noqa: E731
    assert tt.alpha_start.value == tt.alpha_goal.value == 30.0 and a.session.task.alpha_start == math.pi / 6
    assert (tt.alpha_start.min, tt.alpha_start.max, tt.alpha_start.step) == (-30.0, 30.0, 0.5)
    before = a.view.map_flat.image.copy()
    tt.alpha_start.value = 0.0
    assert a.session.task.alpha_start == 0.0 and a.session.task.alpha_goal == math.pi / 6  # one endpoint only
    assert "0.1742" in tt.thresholds.content and "α = 0° (start), from the stored map" in note()
    assert a.view.map_flat.image.shape != before.shape or not np.array_equal(a.view.map_flat.image, before)
    stored = a.view.map_flat.image.copy()
    tt.alpha_goal.value = 12.5  # between the map's alphas: no snapping, the estimator's map
    assert a.session.task.alpha_goal == math.radians(12.5) and a.session.task.turns
    assert "α = 12.5° (goal), from the first-order estimator" in note()
    assert not np.array_equal(a.view.map_flat.image, stored)
    assert "at the goal (α = 12.5°)" in tt.thresholds.content
    platform = a.view.joints.points[6:9, :2].astype(float)  # the mechanism is drawn at the goal, turned to 12.5 deg
    want = a.view.sc.platform_outlines(a.session.m, [[0.14, -0.18, math.radians(12.5)]])[:, 0]  # C_1, C_2, C_3
    np.testing.assert_allclose(platform, want, atol=2e-4)  # viser keeps points as float16
    at30 = a.view.sc.platform_outlines(a.session.m, [[0.14, -0.18, math.pi / 6]])[:, 0]
    assert np.abs(platform - at30).max() > 0.005
    tt.start_in.value = (-40.0, 210.0)  # editing the start: the map follows the start's alpha again
    assert "α = 0° (start)" in note() and np.array_equal(a.view.map_flat.image, stored)
    tt.alpha_goal.value = 30.0
    assert a.session.task.alpha_goal == math.pi / 6  # the map's alpha exactly
    a.map_tab.field.value = "conditioning"
    assert "ICN" in note() and a.view.map_flat.visible


@pytest.mark.slow
def test_app_cli_errors_are_one_line(tmp_path):
    def run(*args, env=None):
        r = subprocess.run(
            [sys.executable, "app.py", *args],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=120,
            env={**os.environ, **(env or {})},
        )
        return r.returncode, r.stderr.strip()

    code, err = run(
        "--headless",
        "--start",
        "0.5",
        "0.5",
        "pi/6",
        "--goal",
        "0.14",
        "-0.18",
        "pi/6",
        "--json",
        str(tmp_path / "x.json"),
    )
    assert code == 2 and "outside the workspace" in err and len(err.splitlines()) == 1 and "Traceback" not in err
    code, err = run("--port", "70000")
    assert code == 2 and "70000" in err
    code, err = run("--headless", *TASK, "--json", str(tmp_path / "x.json"), env={"RMP_ASSETS": str(tmp_path)})
    assert code == 2 and "map file not found" in err and len(err.splitlines()) == 1
    code, err = run("--headless", *TASK)
    assert code == 2 and "--screenshot" in err
    code, err = run("--headless", *TASK, "--json", str(tmp_path / "y.json"), "--ann", str(tmp_path / "none.pt"))
    assert code == 2 and err.endswith("needs --estimator ann (the estimator is first-order)") and "\n" not in err
    code, err = run("--headless", *TASK, "--json", str(tmp_path / "y.json"), "--estimator", "ann", "--ann", "no.pt")
    assert code == 2 and "metamodel file not found: no.pt" in err and "\n" not in err


TURN_TASK = ["--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/9"]  # task 1 turning 30 -> 20 deg


class FakeClock:
    """`time` for `rmp.app.animation`: `sleep` moves `monotonic` on, nothing waits."""

    def __init__(self) -> None:
        self.t = 0.0

    def monotonic(self) -> float:
        return self.t

    def sleep(self, dt: float) -> None:
        self.t += dt


def _turning_plan(a, timeout=60):
    a.task_tab.alpha_goal.value = 20.0
    assert a.session.task.turns and a.session.problem() is None
    return _plan_and_wait(a, timeout)


@pytest.mark.slow
def test_turning_plan_shows_the_platform_at_each_waypoint_scrubs_and_animates(running_app):
    a = running_app
    r = _turning_plan(a)
    assert r.feasible and r.waypoints[0, 2] == math.pi / 6 and r.waypoints[-1, 2] == math.radians(20.0)
    n = len(r.waypoints)
    outlines = a.view.platforms.points.astype(float)
    assert a.view.platforms.visible and outlines.shape == (3 * n, 2, 3)
    want = a.view.sc.platform_outlines(a.session.m, r.waypoints)
    np.testing.assert_allclose(outlines[..., :2], want, atol=2e-4)  # C_1 C_2 C_3 at every waypoint (float16)
    assert not a.run.scrub.disabled and "(goal)" in a.map_tab.legend_note.content  # its slider was moved last
    a.run.scrub.value = 50.0  # halfway along the plan: the mechanism there, the map at its alpha
    pose = a.session.pose_along(0.5)
    assert math.radians(20.0) - 1e-9 <= pose[2] <= math.pi / 6 + 1e-9
    np.testing.assert_allclose(
        a.view.joints.points[6:9, :2].astype(float), a.view.sc.platform_outlines(a.session.m, [pose])[:, 0], atol=2e-4
    )
    assert a.map_alpha()[0] == pose[2] and "scrubbed along the plan" in a.map_tab.legend_note.content
    assert f"α = {math.degrees(pose[2]):.4g}°" in a.map_tab.legend_note.content
    a.run.scrub.value = 100.0
    assert "α = 20° (the point scrubbed" in a.map_tab.legend_note.content
    drawn = []
    draw = a.view.draw_mechanism
    a.view.draw_mechanism = lambda p: (drawn.append(np.asarray(p, float)), draw(p))
    clock = FakeClock()  # frames every 1/fps of the animation's own clock: none skipped by a slow frame
    with mock.patch("rmp.app.animation.time", clock):
        a.animation.run(fps=100.0, speed=2.0)  # real time: the untimed plan in 3 s, 300 frames
    assert clock.t == pytest.approx(3.0, abs=0.02)
    alphas = np.array(drawn)[:, 2]
    assert alphas[0] == math.pi / 6 and alphas[-1] == math.radians(20.0) and len(alphas) > 50
    assert np.abs(np.diff(alphas)).max() < math.radians(1.0)  # the platform turns smoothly
    a.task_tab.goal_in.value = (140.0, -170.0)  # editing an endpoint: the map leaves the scrubbed point
    assert "α = 20° (goal)" in a.map_tab.legend_note.content and a.view.stale
    assert colour_of(a.view.platforms) == STALE


@pytest.mark.slow
def test_headless_plans_a_turning_task(tmp_path):
    r = subprocess.run(
        [
            sys.executable,
            "app.py",
            "--headless",
            *TURN_TASK,
            "--json",
            str(tmp_path / "plan.json"),
            "--out",
            str(tmp_path / "o"),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert r.returncode == 0, r.stderr
    plan = json.loads((tmp_path / "plan.json").read_text())
    assert plan["start"] == pytest.approx([-0.045, 0.215, math.pi / 6])
    assert plan["goal"] == pytest.approx([0.14, -0.18, math.pi / 9])
    assert "reliable: yes" in r.stdout


@pytest.mark.slow
def test_headless_alpha_outside_the_map_is_one_line(tmp_path):
    r = subprocess.run(
        [
            sys.executable,
            "app.py",
            "--headless",
            "--start",
            "-0.045",
            "0.215",
            "pi/6",
            "--goal",
            "0.14",
            "-0.18",
            "0.7",
            "--json",
            str(tmp_path / "x.json"),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    err = r.stderr.strip()
    assert r.returncode == 2 and "goal alpha 0.7 rad" in err and "outside the map's range" in err
    assert len(err.splitlines()) == 1 and "Traceback" not in err


# -- end to end, in headless Chromium ---------------------------------------------------------
def _chromium():
    try:
        return find_chromium()
    except RmpError as exc:
        if os.environ.get("CI"):
            pytest.fail(f"e2e tests need Chromium in CI: {exc}")
        pytest.skip(str(exc))


@pytest.mark.slow
def test_risk_along_the_path_is_drawn_and_a_changed_task_marks_the_plan_stale(running_app):
    """The paper's method on task 1 (seed 0) crosses a singularity between waypoints: the app shows where."""
    a = running_app
    a.task_tab.planner.value = "ga"
    a.task_tab.check.value = "waypoints"
    assert a.session.task.settings.check == "waypoints"
    assert a.plan()
    assert _wait(lambda: not a.session.running and a.session.result is not None, 30)
    assert _wait(lambda: "not reliable along the path" in a.run.status.content)
    r = a.session.result
    assert a.view.risk.visible and len(a.view.risk.points) > 10  # the stretches above EPS
    assert a.view.worst.visible and "P̄_F 100 %" in a.view.worst_label.text
    assert "Segments (whole motion)" in a.run.table.content and f"{r.path.min_icn:.4f}" in a.run.table.content
    a.verify()
    assert "P_F(path) by Monte Carlo" in a.run.table.content and a.session.path_report.mc.p_f_path > 0.5
    a.task_tab.start_in.value = (-40.0, 210.0)  # the task changes: the old plan is stale
    assert _wait(lambda: a.view.stale)
    assert "Stale" in a.run.table.content and colour_of(a.view.path) == STALE and not a.view.risk.visible


@pytest.mark.slow
def test_export_errors_show_in_the_panel(tmp_path):
    (tmp_path / "afile").write_text("x")
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        a = App(server, make_session("first-order", str(tmp_path / "afile" / "out")))
        a.files.export(lambda: a.session.export_png(np.zeros((4, 4, 3), np.uint8)))  # the folder is what fails
        assert "Export failed" in a.files.export_msg.content and "afile" in a.files.export_msg.content
    finally:
        server.stop()


def test_endpoint_labels_grow_away_from_the_panel(running_app):
    a = running_app
    a.task_tab.goal_in.value = (150.0, -100.0)
    a.task_tab.start_in.value = (-50.0, 100.0)
    assert a.view.labels["goal"].anchor == "bottom-right" and a.view.labels["start"].anchor == "bottom-left"


def test_graph_planner_is_the_default_and_plans_a_reliable_motion(running_app):
    a = running_app
    assert a.task_tab.planner.value == "graph" and a.session.task.planner == "graph"
    assert a.plan()
    assert _wait(lambda: not a.session.running and a.session.result is not None, 30)
    r = a.session.result
    assert r.planner == "graph" and r.feasible and "reliable along the whole path" in a.run.status.content
    assert "lattice bound" in a.run.status.content and a.run.progress.value == 100.0


@pytest.mark.slow
def test_max_p_f_path_input_holds_the_whole_motion_by_its_bound(running_app):
    """The task panel's Max P_F(path): the plan's P_F(path) upper 95 % bound is <= it, and the plan JSON says so."""
    a = running_app
    assert a.task_tab.eps_path.value == 0.0 and a.session.task.max_p_f_path is None
    a.task_tab.eps_path.value = 0.03  # [%]
    assert _wait(lambda: a.session.task.max_p_f_path == pytest.approx(3e-4, rel=1e-12), 5)
    assert a.plan()
    assert _wait(lambda: not a.session.running and a.session.result is not None, 60)
    d = a.session.plan_dict()
    assert (
        d["max_p_f_path"] == pytest.approx(3e-4) and d["p_f_path_ci95"][1] <= 3e-4 + 1e-15 and d["p_f_path_eps"] < 1e-3
    )
    assert any("P_F(path) <= 0.0003 held" in line for line in a.session.caption())


# -- kept plans, downloads, uploads ----------------------------------------------------------------
def _plan_and_wait(a, timeout=60):
    assert a.plan()
    assert _wait(
        lambda: not a.session.running and a.session.result is not None and "Done" in a.run.status.content, timeout
    )
    return a.session.result


@pytest.mark.slow
def test_compare_strategies_keeps_every_plan_with_its_task_and_measures_p_f_path(running_app):
    """Task 1 of the paper: reliable and unreliable look alike, but P_F(path) differs by orders of magnitude."""
    a = running_app
    a.task_tab.g_max.value = 1500  # a short GA run: this checks the wiring, not the GA
    assert a.compare.compare_strategies()
    assert _wait(lambda: not a.session.running and "compared strategies" in a.run.status.content, 90)
    plans = a.book.plans
    assert [(p.result.strategy, p.result.planner) for p in plans] == [
        ("reliable", "graph"),
        ("unreliable", "graph"),
        ("reliable", "ga"),
        ("unreliable", "ga"),
    ]
    assert len({p.colour for p in plans}) == 4 and all(p.task_no == 1 for p in plans)
    assert sorted(a.view.kept) == [1, 2, 3, 4] and "reliable · graph · seed 0" in a.view.kept[1][3].text
    assert a.session.result is plans[0].result  # the edited task's strategy and planner: shown as current
    assert not a.view.path.visible  # drawn in its kept colour, not twice
    assert _wait(lambda: not a.book.pending(), 60)  # P_F(path) off the GUI thread
    rel, unrel = plans[0], plans[1]
    assert rel.p_f_path < 0.01 < 0.1 < unrel.p_f_path and rel.n_samples == 40_000
    assert _wait(lambda: a.compare.table.content.count("<tr") == 5)
    assert f"{100 * unrel.p_f_path:.3g}" in a.compare.table.content
    a.task_tab.start_in.value = (-40.0, 210.0)  # the task changes: kept plans stay, marked as T1
    assert len(a.book.plans) == 4 and "T1:" in a.compare.table.content and "current task" not in a.compare.table.content
    r = _plan_and_wait(a)
    assert a.compare.keep() and a.book.plans[-1].result is r and a.book.plans[-1].task_no == 2
    a.compare.action(2, "Hide")
    assert not a.book.get(2).visible and not a.view.kept[2][1].visible and a.compare.controls[2].options[0] == "Show"
    a.compare.action(2, "Show")
    assert a.view.kept[2][1].visible
    a.compare.action(3, "Remove")
    assert 3 not in a.view.kept and 3 not in a.compare.controls and len(a.book.plans) == 4
    lines = a.files.caption()
    assert any(ln.startswith("red: #1 reliable") and "P_F(path)" in ln for ln in lines)


def test_download_payloads_carry_the_plan_and_the_task(running_app):
    import csv as csvmod
    import io

    from rmp.io.taskfile import read_task_file

    a = running_app
    r = _plan_and_wait(a)
    name, content = a.files.payload("plan")
    assert name == "plan_reliable_graph_seed0.json" and json.loads(content)["waypoints"] == r.waypoints.tolist()
    name, content = a.files.payload("trajectory")
    rows = list(csvmod.reader(io.StringIO(content.decode())))
    assert name.endswith("_trajectory.csv") and rows[0][:4] == ["s_m", "x_m", "y_m", "alpha_rad"] and "p_f" in rows[0]
    loaded = read_task_file(a.files.payload("task")[1])
    assert loaded.task.start == a.session.task.start and loaded.task.planner == "graph"
    assert a.compare.keep()
    assert a.files.payload("plans")[1].decode().splitlines()[1].startswith("1,red,reliable,graph,0,T1")
    assert json.loads(a.files.payload("kept")[1])["plans"][0]["label"] == "#1 reliable · graph · seed 0"
    assert not a.files.download(None, "plan") and "Download failed" in a.files.download_msg.content


@pytest.mark.parametrize(
    "content, why",
    [
        (b"\x89PNG\r\n", "not a JSON file"),
        (b"[1, 2]", "JSON list"),
        (b'{"goal": [0, 0, 0]}', 'no "start"'),
        (
            b'{"start": [0, 0, 0.7], "goal": [0.1, 0, 0.7]}',
            "start alpha 0.7 rad (40.11 deg) is outside the map's range",
        ),
        (b'{"start": [0, 0, 0], "goal": [0.1, 0, 0], "strategy": "fast"}', '"strategy" must be one of'),
        (b'{"start": [0, 0], "goal": [0.1, 0, 0]}', '"start" must be [x, y, alpha]'),
    ],
)
@pytest.mark.slow
def test_a_bad_upload_says_why_in_one_line_and_keeps_the_task(running_app, content, why):
    a = running_app
    before = a.session.task
    assert not a.load_task("bad.json", content)
    msg = a.task_tab.load_msg.content
    assert msg.startswith("**Not loaded:**") and why in msg and "\n" not in msg and "Traceback" not in msg
    assert a.session.task == before
