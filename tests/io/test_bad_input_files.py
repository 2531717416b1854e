"""The last bad inputs, class by class (issue 21 §3): hosts, bugs, caches and the environment, assets, expressions
and seeds, task files, byte-order marks, the robot hash, outputs (umask, races, FIFOs, probes) and map alphas.
Each class has several cases; the battery of whole commands is `test_bad_input.py`.
"""

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from rmp.cli import main
from rmp.io.assets import ASSETS
from tests.cli.test_bad_input import ROOT, T, _state, _user_files  # noqa: F401


@pytest.mark.parametrize("host, msg", [("no-such-host.invalid", "--host"), ("192.0.2.1", "cannot be bound")])
@pytest.mark.slow
def test_app_host_that_cannot_be_bound_fails_in_one_line_within_5_s(tmp_path, host, msg):
    t = time.monotonic()
    p = subprocess.run(
        [sys.executable, str(ROOT / "app.py"), "--host", host, "--port", "18080", "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=30,
        cwd=tmp_path,
    )
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert p.returncode == 2 and len(lines) == 1 and msg in lines[0], p.stderr
    assert time.monotonic() - t < 5 + 6  # 5 s for the check, plus the interpreter's start
    assert not (tmp_path / "out").exists()


def test_bug_gives_one_line_and_debug_the_traceback(monkeypatch, capsys):
    import rmp.cli as cli
    import rmp.cli.estimates  # noqa: F401  (`rmp CMD` imports only its module; this test patches one)

    def boom(args):
        raise ZeroDivisionError("a bug")

    real = cli.estimates.cmd_predict
    monkeypatch.setattr(cli.estimates, "cmd_predict", boom)
    parser = cli.build_parser  # the subcommand binds its function at parser build time

    def patched(*args, **kwargs):
        p = parser(*args, **kwargs)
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


@pytest.mark.parametrize(
    "name, content",
    [
        ("empty", b""),
        ("truncated", (ASSETS / "ann_metamodel.pt").read_bytes()[:3000]),
        ("not torch", b"PK\x03\x04 not a zip"),
    ],
)
def test_an_unreadable_metamodel_is_one_line_naming_it(tmp_path, monkeypatch, capsys, name, content):
    import rmp.io.assets

    pt = tmp_path / "net.pt"
    pt.write_bytes(content)
    monkeypatch.setattr(rmp.io.assets, "ANN_PATH", pt)
    assert main(["predict", "--pose", "0", "0", "0", "--estimator", "ann"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"{pt} is not a readable rmp metamodel" in lines[0], lines


@pytest.mark.parametrize(
    "text, msg",
    [
        ("1" * 201, "longer than"),
        ("-" * 33 + "1", "nests"),
        ("(" * 90 + "1" + ")" * 90, None),
        ("-" * 32 + "1", None),
        ("2**5000", "too large"),
        ("pi/6", None),
    ],
)
def test_expressions_are_bounded_in_length_and_depth(text, msg):
    from rmp.errors import InvalidParameter
    from rmp.io.numbers import parse_number

    if msg is None:
        assert np.isfinite(parse_number(text))
    else:
        with pytest.raises(InvalidParameter, match=msg):
            parse_number(text)


@pytest.mark.parametrize(
    "text, value",
    [("18446744073709551615", 2**64 - 1), ("9007199254740993", 2**53 + 1), ("0", 0), ("1e4", 10_000), ("1_000", 1000)],
)
def test_seeds_are_read_exactly_up_to_the_largest_64_bit_integer(text, value):
    from rmp.io.numbers import parse_seed

    assert parse_seed(text) == value and isinstance(parse_seed(text), int)


@pytest.mark.parametrize(
    "text, msg",
    [
        ("18446744073709551616", "2\\*\\*64 - 1"),
        ("-1", "must lie in"),
        ("1.5", "not an integer"),
        ("2**60", "write its digits"),
        ("True", "not a number"),
    ],
)
def test_bad_seeds_are_refused_by_name(text, msg):
    from rmp.errors import InvalidParameter
    from rmp.io.numbers import parse_seed

    with pytest.raises(InvalidParameter, match=msg):
        parse_seed(text)


_TASK = '"goal": [0.14, -0.18, 0.5236]'


@pytest.mark.parametrize(
    "content, msg",
    [
        ('{"start": [true, 0.215, 0.5236], ' + _TASK + "}", "three finite numbers"),
        ('{"start": [-0.045, 0.215, false], ' + _TASK + "}", "three finite numbers"),
        ('{"start": [-0.045, 0.215, 0.5236], ' + _TASK + ', "seed": true}', "seed"),
        ('{"start": [-0.045, 0.215, 0.5236], ' + _TASK + ', "max_p_f": true}', "max_p_f"),
        (
            '{"start": [-0.045, 0.215, 0.5236], ' + _TASK + ', "ga": {"population": true}}',
            "population must be a number",
        ),
        ('{"start": [-0.045, 0.215, 0.5236], ' + _TASK + ', "graph": {"spacing": 1' + "0" * 400 + "}}", "too large"),
        ('{"start": [1' + "0" * 400 + ", 0, 0], " + _TASK + "}", "too large"),
        ('{"start": ' + "[" * 50_000 + "]" * 50_000 + ", " + _TASK + "}", "too deeply"),
        ('{"start": [-0.045, 0.215, 0.5236], ' + _TASK + ', "seed": 1' + "0" * 5000 + "}", "more than 4,300 digits"),
        ('{"start": [-0.045, 0.215, 0.5236], ' + _TASK + ', "seed": 18446744073709551616}', "seed"),
    ],
)
def test_task_files_check_types_depth_and_size(content, msg):
    from rmp.io.taskfile import InvalidTaskFile, read_task_file

    with pytest.raises(InvalidTaskFile, match=msg):
        read_task_file(content.encode(), "t.json")


def test_task_files_with_a_byte_order_mark_and_the_largest_seed_are_read():
    from rmp.io.taskfile import read_task_file

    t = read_task_file(
        b'\xef\xbb\xbf{"start": [-0.045, 0.215, 0.5236], ' + _TASK.encode() + b', "seed": 18446744073709551615}'
    )
    assert t.task.start == (-0.045, 0.215) and t.task.seed == 2**64 - 1


def test_files_with_a_byte_order_mark_are_read(tmp_path, capsys):
    from rmp.io.pathfiles import read_path_file
    from rmp.io.robot import PAPER_ROBOT, load_robot

    bom = b"\xef\xbb\xbf"
    (tmp_path / "p.csv").write_bytes(bom + b"x,y,alpha\n-0.045,0.215,0.5236\n0.14,-0.18,0.5236\n")
    (tmp_path / "p.json").write_bytes(bom + b'{"waypoints": [[-0.045, 0.215, 0.5236], [0.14, -0.18, 0.5236]]}')
    (tmp_path / "r.toml").write_bytes(bom + (ROOT / "assets" / "robots" / "paper.toml").read_bytes())
    assert (
        read_path_file(tmp_path / "p.csv").tolist()
        == read_path_file(tmp_path / "p.json").tolist()
        == [[-0.045, 0.215, 0.5236], [0.14, -0.18, 0.5236]]
    )
    assert load_robot(tmp_path / "r.toml").hash == PAPER_ROBOT.hash


def test_the_robot_hash_does_not_see_the_sign_of_zero(tmp_path):
    from rmp.io.robot import PAPER_ROBOT, load_robot

    (tmp_path / "a.toml").write_text("[uncertainty]\nsigma_base_joint = -0.0\nsigma_platform_joint = -0.0\n")
    (tmp_path / "b.toml").write_text("[uncertainty]\nsigma_base_joint = 0.0\n")
    assert (
        load_robot(tmp_path / "a.toml").hash
        == load_robot(tmp_path / "b.toml").hash
        == PAPER_ROBOT.hash
        == "7f3c879136e1f231"
    )


def test_outputs_follow_the_umask(tmp_path, monkeypatch, capsys):
    from rmp.io.outputs import Outputs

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
    from rmp.io.outputs import Outputs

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
    import rmp.cli.plan  # noqa: F401  (`rmp CMD` imports only its module; this test patches it)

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


@pytest.mark.parametrize(
    "value, on",
    [
        ("1", True),
        ("true", True),
        ("Yes", True),
        ("on", True),
        ("0", False),
        ("false", False),
        ("no", False),
        ("off", False),
        ("", False),
        ("False", False),
    ],
)
def test_rmp_debug_words(monkeypatch, value, on):
    from rmp.io.guard import debug_enabled

    monkeypatch.setenv("RMP_DEBUG", value)
    assert debug_enabled([]) is on


@pytest.mark.parametrize("line", ["a\nb", "tab\there", "esc\x1b[31m", "cr\rover", "ls\u2028ps\u2029", "nul\x00"])
def test_a_failure_line_escapes_control_characters(line):
    from rmp.errors import InvalidParameter
    from rmp.io.guard import describe_failure

    for exc in (InvalidParameter(f"bad {line}"), FileNotFoundError(2, "No such file", f"/x/{line}")):
        text, code = describe_failure(exc)
        assert code == 2 and len(text.splitlines()) == 1 and not any(ord(c) < 32 or c in "\u2028\u2029" for c in text)


@pytest.mark.parametrize("what", ["file", "unwritable"])
def test_rmp_cache_that_cannot_be_used_fails_before_the_map_is_built(tmp_path, monkeypatch, capsys, what):
    import rmp.maps.failure_map

    cache = tmp_path / "cache"
    cache.write_text("a file") if what == "file" else monkeypatch.setattr(
        rmp.io.outputs.tempfile, "mkstemp", lambda **k: (_ for _ in ()).throw(PermissionError(13, "Permission denied"))
    )
    (tmp_path / "r.toml").write_text("[geometry]\nl1 = 0.15\n")
    monkeypatch.setenv("RMP_CACHE", str(cache))
    monkeypatch.setattr(rmp.maps.failure_map, "monte_carlo_of", lambda *a, **k: pytest.fail("the map was built"))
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


@pytest.mark.slow
def test_import_with_unusable_home_prints_nothing(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("MPLCONFIGDIR", "XDG_CACHE_HOME", "XDG_CONFIG_HOME")}
    env.update(HOME="/proc/rmp-no-home", TMPDIR=str(tmp_path), PYTHONPATH=str(ROOT))
    p = subprocess.run(
        [sys.executable, "-c", "import rmp, matplotlib.pyplot as plt; plt.figure(); print('ok')"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        cwd=tmp_path,
    )
    assert p.returncode == 0 and p.stdout.strip() == "ok" and p.stderr == "", p.stderr


def test_maps_build_refuses_what_map_readers_refuse():
    from rmp.errors import InvalidParameter
    from rmp.maps.failure_map import MapSpec
    from rmp.maps.thresholds import Threshold

    for alphas in ((0.5, -0.5, 0.5), (0.0, -0.0)):
        with pytest.raises(InvalidParameter, match="different"):
            MapSpec(alphas=alphas)
        with pytest.raises(InvalidParameter):  # what the reader (the curve over alpha) says of such alphas
            Threshold(tuple(sorted(alphas)), tuple(0.2 for _ in alphas))
    with pytest.raises(InvalidParameter, match="different"):  # alpha_index finds alphas to 1e-9: one of them only
        MapSpec(alphas=(0.1, 0.1 + 1e-12))
    assert MapSpec(alphas=(0.5, -0.5)).alphas == (0.5, -0.5)  # unsorted is fine: readers sort


def test_output_folder_probe_leaves_no_trace(tmp_path):
    from rmp.io.outputs import check_folder

    (tmp_path / "keep").mkdir()
    before = (tmp_path / "keep").stat().st_mtime_ns
    check_folder(tmp_path / "keep", "--out")
    check_folder(tmp_path / "keep" / "new" / "deeper", "--out")
    assert list((tmp_path / "keep").iterdir()) == [] and (tmp_path / "keep").stat().st_mtime_ns == before


@pytest.mark.parametrize(
    "args", [["evaluate", "--poses-file"], ["check-path", "--path"], ["tolerances", "--max-p-f-path", "0.01", "--path"]]
)
def test_a_pose_csv_without_an_alpha_column_is_one_line_naming_its_header(tmp_path, monkeypatch, capsys, args):
    """A header with x_m, y_m but no alpha (a trajectory CSV cut short, say): exit 2, one line naming the file, what
    its header holds and what is accepted, and the folder as it was."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "t.csv").write_text("s_m,x_m,y_m,theta_1_rad\n0,-0.045,0.215,1\n0.001,-0.044,0.215,1\n")
    before = _state(tmp_path)
    assert main([*args, "t.csv"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "t.csv: header has no alpha column (it is s_m,x_m,y_m,theta_1_rad)" in err[0], err
    assert "alpha or alpha_rad or alpha_deg" in err[0]
    assert _state(tmp_path) == before
