"""The robot file's [limits] table: good tables read back, every class of bad value is one line naming it, and the
table changes no robot hash (maps and untimed plans are cached and compared by it)."""

import tomllib

import pytest

from rmp.errors import InvalidParameter
from rmp.io.robot import PAPER_ROBOT, load_robot, robot_from_dict

RPR = 'architecture = "3RPR"\n'


def _robot(text: str, head: str = ""):
    return robot_from_dict(tomllib.loads(head + "[limits]\n" + text), "r.toml")


@pytest.mark.parametrize(
    ("text", "speed", "acc", "tool"),
    [
        ("joint_speed = 3.0\njoint_acceleration = 30.0", (3.0,) * 3, (30.0,) * 3, None),
        ("joint_speed = [3, 2, 4]\njoint_acceleration = 30\ntool_speed = 1.0", (3.0, 2.0, 4.0), (30.0,) * 3, 1.0),
        ("joint_speed = 1e-3\njoint_acceleration = [1, 2, 3]", (1e-3,) * 3, (1.0, 2.0, 3.0), None),
    ],
)
def test_good_limits_read_as_written_and_round_trip(text, speed, acc, tool):
    r = _robot(text)
    assert r.limits.joint_speed == speed and r.limits.joint_acceleration == acc and r.limits.tool_speed == tool
    assert robot_from_dict(tomllib.loads(r.to_toml())).limits == r.limits


def test_units_follow_the_actuators():
    assert _robot("joint_speed = 3\njoint_acceleration = 30").limits.unit == "rad"
    r = _robot("joint_speed = 0.2\njoint_acceleration = 2", RPR)
    assert r.limits.unit == "m" and r.limits.to_dict()["joint_speed_unit"] == "m/s"
    with pytest.raises(InvalidParameter, match=r"\[m/s\]"):
        _robot("joint_speed = 0\njoint_acceleration = 2", RPR)
    with pytest.raises(InvalidParameter, match=r"\[rad/s\^2\]"):
        _robot("joint_speed = 1\njoint_acceleration = -2")


def test_limits_change_no_hash_and_missing_limits_are_none():
    assert PAPER_ROBOT.limits is None
    r = _robot("joint_speed = 3\njoint_acceleration = 30\ntool_speed = 2")
    assert r.hash == PAPER_ROBOT.hash and r.values == PAPER_ROBOT.values and r.is_paper
    rpr = robot_from_dict(tomllib.loads(RPR), "r.toml")
    assert _robot("joint_speed = 1\njoint_acceleration = 2", RPR).hash == rpr.hash
    assert load_robot("rmp/data/robots/paper.toml").limits is None


@pytest.mark.parametrize(
    ("text", "words"),
    [
        # zero
        ("joint_speed = 0\njoint_acceleration = 30", "joint_speed must be > 0 [rad/s], got 0"),
        ("joint_speed = 3\njoint_acceleration = 0.0", "joint_acceleration must be > 0"),
        ("joint_speed = 3\njoint_acceleration = 30\ntool_speed = 0", "tool_speed must be > 0 [m/s]"),
        # negative
        ("joint_speed = -3\njoint_acceleration = 30", "got -3"),
        ("joint_speed = [3, -1, 3]\njoint_acceleration = 30", "joint_speed[2] must be > 0"),
        ("joint_speed = 3\njoint_acceleration = 30\ntool_speed = -1", "tool_speed must be > 0"),
        # non-finite
        ("joint_speed = inf\njoint_acceleration = 30", "joint_speed must be finite"),
        ("joint_speed = 3\njoint_acceleration = nan", "joint_acceleration must be finite"),
        ("joint_speed = [3, 3, -inf]\njoint_acceleration = 30", "joint_speed[3] must be finite"),
        # wrong count
        ("joint_speed = [3, 3]\njoint_acceleration = 30", "3 numbers (chains 1..3) [rad/s], got 2"),
        ("joint_speed = 3\njoint_acceleration = [1, 2, 3, 4]", "got 4"),
        ("joint_speed = []\njoint_acceleration = 30", "got 0"),
        # a unit suffix
        ('joint_speed = "3rad/s"\njoint_acceleration = 30', "plain number in rad/s, without a unit: got '3rad/s'"),
        ('joint_speed = 3\njoint_acceleration = "30 rad/s^2"', "without a unit"),
        ('joint_speed = 3\njoint_acceleration = 30\ntool_speed = "1m/s"', "tool_speed takes a plain number in m/s"),
        ('joint_speed = ["3", 3, 3]\njoint_acceleration = 30', "not a quoted string"),
        # missing keys, unknown keys, wrong types
        ("joint_speed = 3", "joint_acceleration is missing"),
        ("joint_speed = 3\njoint_acceleration = 30\nspeed = 1", "unknown key 'speed' in [limits]"),
        ("joint_speed = true\njoint_acceleration = 30", "must be a number, got True"),
        ("joint_speed = 1e9\njoint_acceleration = 30", "too large"),
    ],
)
def test_bad_limits_are_one_line_naming_the_value(text, words):
    with pytest.raises(InvalidParameter) as exc:
        _robot(text)
    msg = str(exc.value)
    assert words in msg and "\n" not in msg and msg.startswith("r.toml: "), msg


def test_limits_must_be_a_table():
    with pytest.raises(InvalidParameter, match="limits must be a table"):
        robot_from_dict({"limits": 3.0}, "r.toml")
