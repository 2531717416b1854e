"""The app's own bad inputs: its flags (ports, browsers, flags that do not apply, outputs that cannot be
written), `--json` alone on stdout, connections that are not browsers, and uploads.

Like tests/test_bad_input.py: each bad command line is answered in one line on stderr with exit code 2, and
the user's files stay byte for byte and time for time as they were.
"""

import json
import logging
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

import app as app_py
import rmp.app.headless as headless
from rmp.app.launch import HANDSHAKE_FAILED, NotABrowser, free_port
from rmp.io.assets import ASSETS
from tests.cli.test_bad_input import HL, T, _state, _user_files

ROOT = Path(__file__).resolve().parents[2]


def _programs(d: Path) -> None:
    """Executables that are not browsers, next to the user's files."""
    (d / "fake-chromium").write_text("#!/bin/sh\necho hello\n")
    (d / "fake-chromium").chmod(0o755)
    (d / "says-chromium").write_text("#!/bin/sh\necho 'Chromium 1.0'\nexit 0\n")  # --version passes; no browser
    (d / "says-chromium").chmod(0o755)
    (d / "garbage.bin").write_bytes(os.urandom(64))
    (d / "garbage.bin").chmod(0o755)


CASES = [
    # ports: outside 1..65535, not an integer, and in either mode
    (["--port", "0"], "--port must be in 1..65535"),
    (["--port", "70000"], "--port must be in 1..65535"),
    (["--port", "-1"], "--port must be in 1..65535"),
    (["--port", "99999999999999999999"], "--port: an integer must lie in"),
    (["--port", "80.5"], "not an integer"),
    (["--port", "http"], "--port"),
    ([*HL, "--json", "a.json", "--port", "70000"], "--port must be in 1..65535"),
    ([*HL, "--json", "a.json", "--port", "0"], "--port must be in 1..65535"),
    ([*HL, "--json", "a.json", "--port", "8080"], "--port applies only to the interactive app"),
    ([*HL, "--json", "a.json", "--host", "0.0.0.0"], "--host applies only to the interactive app"),
    # a --browser that is not a browser, named in the line
    ([*HL, "--screenshot", "x.png", "--browser", "afile.txt"], "--browser afile.txt is not executable"),
    ([*HL, "--screenshot", "x.png", "--browser", "adir"], "--browser adir is a folder"),
    ([*HL, "--screenshot", "x.png", "--browser", "/bin/true"], "--browser /bin/true is not a chromium browser"),
    ([*HL, "--screenshot", "x.png", "--browser", "fake-chromium"], "--browser fake-chromium is not a chromium"),
    ([*HL, "--screenshot", "x.png", "--browser", "garbage.bin"], "--browser garbage.bin cannot be run"),
    ([*HL, "--screenshot", "x.png", "--browser", "existing.json"], "--browser existing.json is not executable"),
    ([*HL, "--screenshot", "x.png", "--browser", "says-chromium"], "says-chromium did not start"),
    # headless-only flags without --headless; screenshot-only flags without --screenshot
    (["--screenshot", "x.png"], "--screenshot applies only with --headless"),
    (["--json", "a.json"], "--json applies only with --headless"),
    (["--json"], "--json applies only with --headless"),
    (["--export-html", "a.html"], "--export-html applies only with --headless"),
    (["--width", "800"], "--width applies only with --headless"),
    (["--height", "600"], "--height applies only with --headless"),
    (["--browser", "/usr/bin/chromium"], "--browser applies only with --headless"),
    ([*T], "--start applies only with --headless"),
    (["--seed", "0"], "--seed applies only with --headless"),  # the default value, typed: still refused
    (["--planner", "ga"], "--planner applies only with --headless"),
    (["--verify"], "--verify applies only with --headless"),
    (["--force"], "--force applies only with --headless"),
    (["--map", "conditioning"], "--map applies only with --headless"),
    ([*HL, "--json", "a.json", "--width", "800"], "--width applies only with --screenshot"),
    ([*HL, "--json", "a.json", "--browser", "/usr/bin/chromium"], "--browser applies only with --screenshot"),
    ([*HL, "--json", "a.json", "--map", "conditioning"], "--map applies only with --screenshot or --export-html"),
    # outputs whose folder cannot be created or written: found before any planning
    ([*HL, "--screenshot", "/sys/x/y.png"], "--screenshot folder /sys/x cannot be written"),
    ([*HL, "--json", "/proc/nope/a.json"], "--json folder /proc/nope cannot be written"),
    ([*HL, "--json", "/sys/a.json"], "--json folder /sys cannot be written"),
    (
        [*HL, "--json", "a.json", "--export-html", "/proc/nope/deeper/s.html"],
        "--export-html folder /proc/nope/deeper cannot be written",
    ),
    ([*HL, "--json", "afile.txt/sub/a.json"], "afile.txt"),
]


@pytest.mark.parametrize("argv, msg", CASES, ids=[" ".join(c[0])[-70:] for c in CASES])
def test_bad_app_input_is_one_line_exit_2_and_changes_nothing(tmp_path, monkeypatch, capsys, argv, msg):
    _user_files(tmp_path)
    _programs(tmp_path)
    monkeypatch.chdir(tmp_path)
    before, assets = _state(tmp_path), _state(ASSETS)
    code = app_py.main(argv)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip() and "%|" not in ln]  # the progress bar is not a line
    assert code == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err and msg.lower() in lines[0].lower(), lines[0]
    assert _state(tmp_path) == before and _state(ASSETS) == assets


@pytest.mark.parametrize(
    "out",
    [
        ["--screenshot", "/sys/x/y.png"],
        ["--json", "/proc/nope/a.json"],
        ["--json", "ok.json", "--export-html", "/proc/nope/s.html"],
    ],
)
def test_an_output_that_cannot_be_written_fails_before_any_planning(tmp_path, monkeypatch, capsys, out):
    def no_planning(*_a, **_k):
        raise AssertionError("the session was made: planning started before the outputs were checked")

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(headless, "make_session", no_planning)
    assert app_py.main([*HL, *out]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and ("cannot" in err or "not writable" in err), err
    assert "AssertionError" not in err
    assert list(tmp_path.iterdir()) == []  # ok.json's temporary is gone with the failure


def _headless_json(tmp_path, monkeypatch, capsys, *json_args):
    monkeypatch.chdir(tmp_path)
    assert app_py.main([*HL, *json_args]) == 0
    return capsys.readouterr()


@pytest.mark.parametrize("json_args", [["--json"], ["--json", "-"]])
def test_json_alone_prints_the_plan_on_stdout_and_a_path_writes_the_same_plan(tmp_path, monkeypatch, capsys, json_args):
    printed = _headless_json(tmp_path, monkeypatch, capsys, *json_args)
    plan = json.loads(printed.out)  # stdout holds the one JSON object, nothing else
    assert list(tmp_path.iterdir()) == []  # and no file
    assert "reliable plan by the graph planner" in printed.err and "wrote" not in printed.err
    assert "(viser) Server stopped" not in printed.out
    written = _headless_json(tmp_path, monkeypatch, capsys, "--json", "a.json")
    assert written.out.splitlines()[-1] == "wrote a.json"
    from_file = json.loads((tmp_path / "a.json").read_text())
    for key in ("start", "goal", "waypoints", "strategy", "planner", "seed", "robot", "path_length_m"):
        assert plan.get(key) == from_file.get(key), key
    assert len(plan["waypoints"]) >= 2


# -- the server: connections that are not browsers ----------------------------------------------------------
def test_the_handshake_filter_drops_only_failed_handshakes():
    f = NotABrowser()
    record = lambda msg: logging.LogRecord("websockets.server", logging.ERROR, __file__, 1, msg, None, None)
    assert not f.filter(record(HANDSHAKE_FAILED))
    assert f.filter(record("connection handler failed")) and f.filter(record("server listening on %s"))


def _wait_listening(port: int, proc, timeout: float = 120.0) -> None:
    t = time.monotonic()
    while time.monotonic() - t < timeout and proc.poll() is None:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=1):
                return
        except OSError:
            time.sleep(0.2)
    raise AssertionError(f"the app did not listen on {port}: {proc.poll()}")


@pytest.mark.slow
def test_health_checks_leave_stderr_clean_and_the_app_still_serves(tmp_path):
    """A TCP probe (connect and close, HTTP/1.0 without a Host, garbage) printed ~60 lines of websocket
    tracebacks each before the filter; now nothing, while a browser's GET still gets the page."""
    port = free_port()
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    p = subprocess.Popen(
        [sys.executable, str(ROOT / "app.py"), "--port", str(port), "--out", str(tmp_path / "o")],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        _wait_listening(port, p)
        for payload in (b"", b"GET / HTTP/1.0\r\n\r\n", b"", b"\x16\x03\x01garbage\r\n\r\n", b""):
            with socket.create_connection(("127.0.0.1", port), timeout=5) as c:
                if payload:
                    c.sendall(payload)
                    c.settimeout(2)
                    try:
                        c.recv(100)
                    except OSError:
                        pass
        with socket.create_connection(("127.0.0.1", port), timeout=5) as c:
            c.sendall(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
            assert c.recv(100).startswith(b"HTTP/1.1 200")
        time.sleep(1.0)
    finally:
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=30)
    assert p.returncode == 0, err
    assert f"127.0.0.1:{port}" in out
    assert err.strip() == "", err[:2000]


# -- uploads into the app ----------------------------------------------------------------------------------
def _refused(a, name, content, *why) -> str:
    before = a.session.task
    assert not a.load_task(name, content)
    msg = a.task_tab.load_msg.content
    assert msg.startswith("**Not loaded:**") and "\n" not in msg and "internal error" not in msg, msg
    assert all(w in msg for w in why), msg
    assert a.session.task == before
    return msg


def _a_plan(a) -> dict:
    assert a.plan()
    t = time.monotonic()
    while (a.session.running or a.session.result is None) and time.monotonic() - t < 60:
        time.sleep(0.05)
    return json.loads(a.session.plan_json())


def test_a_plan_for_another_robot_is_refused_naming_both_robots(app):
    plan = _a_plan(app)
    me = app.session.robot
    other = {**plan, "robot": {"name": "my 3RRR", "hash": "0123456789abcdef"}}
    _refused(
        app, "other.json", json.dumps(other).encode(), "other.json", "my 3RRR", "0123456789abcdef", me.name, me.hash
    )
    newline = {**plan, "robot": {"name": "two\nlines", "hash": "fedcba9876543210"}}
    _refused(app, "bad\nname.json", json.dumps(newline).encode(), "bad\\nname.json", "two\\nlines")
    _refused(app, "odd.json", json.dumps({**plan, "robot": "paper 3RRR"}).encode(), '"robot" must be')
    _refused(app, "nohash.json", json.dumps({**plan, "robot": {"name": me.name}}).encode(), '"robot" must be')
    assert app.load_task("mine.json", json.dumps(plan).encode())  # this robot's own plan loads
    assert "Loaded `mine.json`" in app.task_tab.load_msg.content


START_GOAL = '"start": [-0.045, 0.215, 0.5236], "goal": [0.14, -0.18, 0.5236]'


@pytest.mark.parametrize(
    "content, why",
    [
        (b"[" * 100_000 + b"]" * 100_000, "too deeply"),
        (("{" + START_GOAL + ', "x": ' + "[" * 100_000 + "]" * 100_000 + "}").encode(), "too deeply"),
        (b'{"a": ' * 50_000 + b"1" + b"}" * 50_000, "too deeply"),
        (("{" + START_GOAL + ', "seed": ' + "9" * 5000 + "}").encode(), "more than 4,300 digits"),
        (('{"start": [' + "9" * 4000 + ', 0.215, 0.5236], "goal": [0.14, -0.18, 0.5236]}').encode(), "too large"),
        (("{" + START_GOAL + ', "seed": 1e999}').encode(), '"seed" must be an integer'),
        (
            (
                "{"
                + START_GOAL
                + ', "waypoints": [[-0.045, 0.215, 0.5236], ['
                + "9" * 4000
                + ", 0, 0.5236], [0.14, -0.18, 0.5236]]}"
            ).encode(),
            "too large",
        ),
    ],
    ids=[
        "deep list",
        "deep inside a task",
        "deep objects",
        "5000 digits",
        "4000-digit x",
        "seed 1e999",
        "4000-digit waypoint",
    ],
)
def test_deep_or_huge_number_json_is_one_clear_line_naming_the_file(app, content, why):
    _refused(app, "upload.json", content, "upload.json", why)


def test_a_png_screenshot_without_playwright_is_refused_before_planning(tmp_path, capsys, monkeypatch):
    """Without Playwright's package a PNG is refused in one line at once, not after the plan (no progress bar, no
    other output written)."""
    import importlib.util

    from rmp.app.main import main

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "playwright" else real(name, *a))
    argv = ["--headless", *T, "--screenshot", str(tmp_path / "p.png"), "--json", str(tmp_path / "p.json")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "PNG screenshots need Playwright's Python package: pip install playwright" in err[0]
    assert not (tmp_path / "p.png").exists() and not (tmp_path / "p.json").exists()
