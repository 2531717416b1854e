"""One convention per flag: --json [PATH] on every command, help texts with units and defaults, angles in
radians or with a deg suffix."""

import argparse
import json

import numpy as np
import pytest

from rmp.cli import build_parser, main

T = ["--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/6"]


def _subparsers(parser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from ((f"{name} {n}".strip(), p) for n, p in _subparsers(sub))
                if not any(isinstance(a, argparse._SubParsersAction) for a in sub._actions):
                    yield name, sub


def test_every_command_has_json_with_and_without_a_path():
    commands = dict(_subparsers(build_parser()))
    assert {
        "evaluate",
        "predict",
        "reliable-cicn",
        "maps build",
        "maps plot",
        "train",
        "build-assets",
        "plan",
        "check-path",
        "reproduce",
        "cache",
    } <= set(commands)
    for name, p in commands.items():
        if name == "app":  # `rmp app` hands its flags to the app (`app.py --headless --json` is tested there)
            continue
        js = [a for a in p._actions if "--json" in a.option_strings]
        assert js, f"{name} has no --json"
        assert js[0].nargs == "?" and js[0].const == "-", name


def test_every_flag_has_help_with_its_default():
    for name, p in _subparsers(build_parser()):
        for a in p._actions:
            if isinstance(a, argparse._HelpAction) or not a.option_strings:
                continue
            assert a.help, f"{name} {a.option_strings[0]} has no help"
            if a.default not in (None, False, argparse.SUPPRESS) and not a.required:
                assert "default" in a.help, f"{name} {a.option_strings[0]}: the help does not give the default"


def test_plan_help_documents_units(capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args(["plan", "--help"])
    text = capsys.readouterr().out
    for piece in ("[m]", "[rad, or e.g. 30deg]", "default 15000", "default 0.0025", "default 0.001"):
        assert piece in text


def test_json_on_stdout_and_into_a_file_are_the_same_object(tmp_path, capsys):
    argv = ["predict", "--pose", "0.14", "-0.18", "pi/6"]
    assert main([*argv, "--json"]) == 0
    on_stdout = json.loads(capsys.readouterr().out)
    assert main([*argv, "--json", str(tmp_path / "p.json")]) == 0
    capsys.readouterr()
    assert json.loads((tmp_path / "p.json").read_text()) == on_stdout
    assert main([*argv, "--json", "-"]) == 0
    assert json.loads(capsys.readouterr().out) == on_stdout


def test_plan_json_on_stdout_is_the_only_thing_there(capsys):
    assert main(["plan", *T, "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["planner"] == "graph" and len(obj["waypoints"]) >= 2


def test_a_deg_suffix_plans_the_same_motion(capsys):
    assert main(["plan", *T, "--json"]) == 0
    rad = json.loads(capsys.readouterr().out)
    assert main(["plan", "--start", "-0.045", "0.215", "30deg", "--goal", "0.14", "-0.18", "30 deg", "--json"]) == 0
    deg = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(deg["waypoints"], rad["waypoints"], rtol=0, atol=1e-12)


def test_a_deg_suffix_in_a_poses_csv(tmp_path, capsys):
    (tmp_path / "p.csv").write_text("x,y,alpha\n0.14,-0.18,30deg\n0.14,-0.18,0.5235987755982988\n")
    assert main(["predict", "--poses-file", str(tmp_path / "p.csv"), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["poses"]
    assert rows[0]["alpha"] == pytest.approx(rows[1]["alpha"], abs=1e-15)
    assert rows[0]["p_f"] == pytest.approx(rows[1]["p_f"], rel=1e-9)
