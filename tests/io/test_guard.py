"""rmp.io.guard: every failure as one line and an exit code."""

import pytest

from rmp.errors import InvalidParameter
from rmp.io.guard import debug_enabled, describe_failure, run_guarded


@pytest.mark.parametrize(
    "value, on",
    [
        ("1", True),
        ("true", True),
        ("YES", True),
        ("on", True),
        ("", False),
        ("0", False),
        ("false", False),
        ("no", False),
        ("off", False),
    ],
)
def test_rmp_debug_values(monkeypatch, value, on):
    monkeypatch.setenv("RMP_DEBUG", value)
    assert debug_enabled([]) is on
    assert debug_enabled(["--debug"]) is True


def test_codes_bad_input_2_bug_1():
    assert describe_failure(InvalidParameter("bad --x")) == ("bad --x", 2)
    assert describe_failure(FileNotFoundError(2, "No such file or directory", "a.json"))[1] == 2
    line, code = describe_failure(ZeroDivisionError("boom"))
    assert code == 1 and "internal error (a bug)" in line and "\n" not in line


def test_run_guarded_prints_one_escaped_line(capsys):
    def body(argv):
        raise InvalidParameter("robot 'a\nb' is bad")

    assert run_guarded("rmp", [], body) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("rmp: error: ")
