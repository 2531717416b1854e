"""rmp as a package: the wheel built from the checkout carries the shipped assets and the typing marker, and,
installed apart from the checkout and run from another folder, it plans, checks a path and serves the app."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
import urllib.request
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TASK1 = ["--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/6"]


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, dict]:
    """The wheel, built from the checkout and installed (without its dependencies, which this venv has) into a
    folder of its own; the environment that imports rmp from there."""
    d = tmp_path_factory.mktemp("wheel")
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "-q"]
    subprocess.run([*pip, "wheel", "--no-deps", "--no-build-isolation", "-w", str(d), str(ROOT)], check=True)
    wheel = next(d.glob("rmp-*.whl"))
    target = d / "site"
    subprocess.run([*pip, "install", "--no-deps", "--target", str(target), str(wheel)], check=True)
    env = {**os.environ, "PYTHONPATH": str(target), "RMP_CACHE": str(d / "cache")}
    return wheel, {"env": env, "cwd": d, "target": target}


def test_the_wheel_carries_the_assets_the_typing_marker_and_the_command(installed):
    wheel, _ = installed
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        entry = next(n for n in names if n.endswith("entry_points.txt"))
        assert "rmp = rmp.cli:main" in z.read(entry).decode()
    for f in ("paper_map.npz", "ann_metamodel.pt", "ann_metamodel.json", "robots/paper.toml", "robots/3rpr.toml"):
        assert f"rmp/data/{f}" in names, f
    assert "rmp/py.typed" in names and not any(n.startswith(("tests/", "assets/")) for n in names)


@pytest.mark.slow
def test_installed_apart_from_the_checkout_it_plans_checks_and_serves(installed):
    _, where = installed
    run = lambda *argv, **kw: subprocess.run(  # noqa: E731
        [sys.executable, *argv], env=where["env"], cwd=where["cwd"], capture_output=True, text=True, **kw
    )
    origin = run("-c", "import rmp; print(rmp.__file__, rmp.__version__)")
    assert origin.stdout.startswith(str(where["target"])), origin.stdout + origin.stderr
    version = run("-m", "rmp.cli", "--version")
    assert version.returncode == 0 and version.stdout.strip() == f"rmp {origin.stdout.split()[1]}"
    plan = run("-m", "rmp.cli", "plan", *TASK1, "--json", "p.json", timeout=900)
    assert plan.returncode == 0, plan.stderr
    doc = json.loads((where["cwd"] / "p.json").read_text())
    assert doc["feasible"] and abs(doc["length_m"] - 0.4775) < 1e-3
    check = run("-m", "rmp.cli", "check-path", "--path", "p.json", "--samples", "2000", "--json", timeout=600)
    assert check.returncode == 0 and json.loads(check.stdout)["feasible"], check.stderr
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    app = subprocess.Popen(
        [sys.executable, "-m", "rmp.app", "--port", str(port), "--out", "out"],
        env=where["env"],
        cwd=where["cwd"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        status, deadline = None, time.monotonic() + 120
        while status is None and time.monotonic() < deadline and app.poll() is None:
            try:
                status = urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=2).status
            except OSError:
                time.sleep(0.5)
        assert status == 200
    finally:
        app.terminate()
        app.wait(timeout=30)
