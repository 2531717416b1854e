"""Bad input named in its own words: no exit 1 (complex results, empty file names), geometry values that overflow
named by their key, what the user typed quoted, a folder said to be a folder, the flag named, a top-level TOML key
written after a table, a plan JSON made for another robot, a Dask scheduler that does not answer. Each case runs
through the battery of `test_bad_input.py`: one line on stderr, exit 2, nothing the user made changed."""

import pytest

from tests.cli.test_bad_input import HL, ROOT, T
from tests.cli.test_bad_input import test_bad_input_is_one_line_exit_2_and_changes_nothing as _one_line_exit_2

_PLAN = '"waypoints": [[-0.045, 0.215, 0.5236], [0.14, -0.18, 0.5236]]'
WORDS_FILES = {
    "l1_huge.toml": "[geometry]\nl1 = 1e308\n",
    "a_huge.toml": "[geometry]\nbase_radius = 1e20\n",
    "l2_tiny.toml": "[geometry]\nl2 = [0.232, 1e-300, 0.232]\n",
    "gamma_huge.toml": "[geometry]\ngamma_deg = [1e308, 330.0, 210.0]\n",
    "sigma_huge.toml": "[uncertainty]\nsigma_l1 = 1e308\n",
    "rpr_stroke.toml": 'architecture = "3RPR"\n[geometry]\nstroke = [0.1, 1e308]\n',
    "rpr_lc.toml": 'architecture = "3RPR"\n[geometry]\ncharacteristic_length = 1e-308\n',
    "rpr_joint.toml": 'architecture = "3RPR"\n[uncertainty]\nsigma_base_joint = 1e300\n',
    "ob_far.toml": "[[circle]]\ncenter = [1e308, 0]\nradius = 0.01\n",
    "ob_huge.toml": "[[circle]]\ncenter = [0.1, 0]\nradius = 1e300\n",
    "arch_late.toml": '[geometry]\nstroke = [0.1, 0.45]\narchitecture = "3RPR"\n',  # 3RPR keys, then its name
    "name_late.toml": '[failure]\ncicn = 0.1\nname = "mine"\n',
    "both_late.toml": '[uncertainty]\nname = "mine"\narchitecture = "3RPR"\n',
    "other_robot.json": '{"robot": {"name": "my 3RRR", "hash": "0123456789abcdef"}, ' + _PLAN + "}",
    "odd_robot.json": '{"robot": "paper 3RRR", ' + _PLAN + "}",
    "nohash_robot.json": '{"robot": {"name": "paper 3RRR"}, ' + _PLAN + "}",
}
_TOL = ["tolerances", "--path", "ok.csv", "--samples", "100"]
WORDS_CASES = [
    # exit 1 on bad input: complex results, empty output names
    ("rmp", ["evaluate", "--pose", "0", "0", "(-1)**0.5"], "not a real number: '(-1)**0.5'"),
    ("rmp", ["evaluate", "--pose", "(-8)**(1/3)", "0", "0"], "not a real number"),
    ("rmp", ["evaluate", "--pose", "0", "0", "(-1)**0.5deg"], "'(-1)**0.5deg'"),
    ("rmp", ["plan", *T, "--max-p-f", "(-1)**0.5"], "not a real number"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--json", ""], "--json '': the name is empty"),
    ("rmp", ["plan", *T, "--json", ""], "--json '': the name is empty"),
    ("rmp", ["plan", *T, "--figure", ""], "--figure '': the name is empty"),
    ("rmp", ["plan", *T, "--trajectory", " "], "--trajectory ' ': the name is empty"),
    ("rmp", ["check-path", "--path", "ok.csv", "--json", ""], "the name is empty"),
    ("rmp", [*_TOL, "--max-p-f-path", "0.1", "--write-robot", ""], "--write-robot '': the name is empty"),
    ("app", [*HL, "--screenshot", ""], "--screenshot '': the name is empty"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--poses-file", ""], "--poses-file '': the name is empty"),
    ("rmp", ["reliable-cicn", "--map", ""], "--map '': the name is empty"),
    ("rmp", ["maps", "plot", "--map", " ", "--out", "newfigs"], "--map ' ': the name is empty"),
    ("rmp", ["reproduce", "--out", ""], "--out '': the name is empty"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--robot", ""], "--robot '': the name is empty"),
    ("rmp", ["check-path", "--path", "", "--obstacles", "ob_far.toml"], "--path '': the name is empty"),
    ("app", ["--out", "", "--port", "0"], "--out '': the name is empty"),
    ("rmp", ["plan", *T, "--obstacles", ""], "--obstacles '': the name is empty"),
    # geometry values that overflow the computation: the key, not a NaN pose
    ("rmp", ["evaluate", "--robot", "l1_huge.toml", "--pose", "0", "0", "0"], "[geometry] l1 = 1e+308 m is too large"),
    ("rmp", ["evaluate", "--robot", "a_huge.toml", "--pose", "0", "0", "0"], "[geometry] base_radius"),
    ("rmp", ["evaluate", "--robot", "l2_tiny.toml", "--pose", "0", "0", "0"], "[geometry] l2 = 1e-300 m is too small"),
    ("rmp", ["evaluate", "--robot", "gamma_huge.toml", "--pose", "0", "0", "0"], "[geometry] gamma_deg"),
    ("rmp", ["evaluate", "--robot", "sigma_huge.toml", "--pose", "0", "0", "0"], "[uncertainty] sigma_l1"),
    ("rmp", ["evaluate", "--robot", "rpr_stroke.toml", "--pose", "0", "0", "0"], "[geometry] stroke"),
    ("rmp", ["evaluate", "--robot", "rpr_lc.toml", "--pose", "0", "0", "0"], "characteristic_length"),
    ("rmp", ["evaluate", "--robot", "rpr_joint.toml", "--pose", "0", "0", "0"], "sigma_base_joint"),
    ("rmp", ["check-path", "--path", "ok.csv", "--obstacles", "ob_far.toml"], "[[circle]] 1: center = 1e+308"),
    ("rmp", ["check-path", "--path", "ok.csv", "--obstacles", "ob_huge.toml"], "radius = 1e+300"),
    # angles: the message quotes what was typed
    ("rmp", ["evaluate", "--pose", "0", "0", "30degdeg"], "not a number: '30degdeg'"),
    ("rmp", ["evaluate", "--pose", "0", "0", "deg"], "not a number: 'deg'"),
    ("rmp", ["evaluate", "--pose", "0", "0", "°"], "'°'"),
    ("rmp", ["plan", "--start", "-0.045", "0.215", "30 deg deg", "--goal", "0.14", "-0.18", "30deg"], "'30 deg deg'"),
    # an output that is a folder
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--json", "adir"], "--json adir is a folder"),
    ("rmp", ["plan", *T, "--json", "adir"], "is a folder"),
    ("rmp", ["plan", *T, "--figure", "figs"], "--figure figs is a folder"),
    ("rmp", ["cache", "--json", "rep"], "--json rep is a folder"),
    ("rmp", ["check-path", "--path", "adir"], "path file adir is a folder"),
    ("rmp", ["evaluate", "--poses-file", "adir"], "poses file adir is a folder"),
    ("rmp", ["evaluate", "--pose", "0", "0", "0", "--robot", "adir"], "robot file adir is a folder"),
    ("rmp", ["plan", *T, "--obstacles", "adir"], "obstacle file adir is a folder"),
    ("rmp", ["reliable-cicn", "--map", "adir"], "map file adir is a folder"),
    # the flag named
    ("rmp", [*_TOL, "--max-p-f-path", "0"], "--max-p-f-path must lie in (0, 1), got 0"),
    ("rmp", [*_TOL, "--max-p-f-path", "1"], "--max-p-f-path must lie in (0, 1)"),
    ("rmp", [*_TOL, "--max-p-f-path", "-0.01"], "--max-p-f-path must lie in (0, 1)"),
    ("rmp", [*_TOL, "--max-p-f-path", "1e-9"], "--max-p-f-path 1e-09 cannot be shown"),
    # TOML: a top-level key written after a table
    ("rmp", ["evaluate", "--robot", "arch_late.toml", "--pose", "0", "0", "0"], "architecture is inside [geometry]"),
    ("rmp", ["evaluate", "--robot", "name_late.toml", "--pose", "0", "0", "0"], "name is inside [failure]"),
    ("rmp", ["evaluate", "--robot", "both_late.toml", "--pose", "0", "0", "0"], "before the first table"),
    # a plan JSON for another robot
    ("rmp", ["check-path", "--path", "other_robot.json"], "plan for the robot 'my 3RRR' ('0123456789abcdef')"),
    ("rmp", ["check-path", "--path", "other_robot.json"], "not for the robot 'paper 3RRR' (7f3c879136e1f231)"),
    ("rmp", ["tolerances", "--path", "other_robot.json", "--max-p-f-path", "0.01"], "'my 3RRR'"),
    ("rmp", ["check-path", "--path", "odd_robot.json"], '"robot" must be {"name": ..., "hash": ...}'),
    ("rmp", ["check-path", "--path", "nohash_robot.json"], '"robot" must be'),
    ("rmp", ["check-path", "--robot", "assets/robots/3rpr.toml", "--path", "other_robot.json"], "'my 3RPR'"),
]


@pytest.mark.parametrize("prog, argv, msg", WORDS_CASES, ids=[f"{c[0]} {' '.join(c[1])}"[:90] for c in WORDS_CASES])
def test_bad_input_is_named_in_its_own_words(tmp_path, monkeypatch, capsys, prog, argv, msg):
    for name, text in WORDS_FILES.items():
        (tmp_path / name).write_text(text)
    argv = [str(ROOT / a) if a.startswith("assets/") else a for a in argv]
    _one_line_exit_2(tmp_path, monkeypatch, capsys, prog, argv, msg)


@pytest.mark.parametrize(
    "address, msg",
    [
        ("127.0.0.1:9", "--scheduler '127.0.0.1:9': no Dask scheduler answers there"),
        ("tcp://127.0.0.1:9", "no Dask scheduler answers there"),
        ("foo://x", "--scheduler 'foo://x' is not a Dask address"),
        ("nonsense:::", "is not a Dask address"),
    ],
)
def test_a_scheduler_that_does_not_answer_is_named(tmp_path, monkeypatch, capsys, address, msg):
    pytest.importorskip("dask.distributed")
    import rmp.cli.maps

    monkeypatch.setattr(rmp.cli.maps, "SCHEDULER_TIMEOUT_S", 1)
    argv = ["maps", "build", "--out", "m.npz", "--resolution", "0.05", "--samples", "100", "--scheduler", address]
    _one_line_exit_2(tmp_path, monkeypatch, capsys, "rmp", argv, msg)
