"""Property-based tests of the readers: whatever a user types or a file holds, a reader gives its value or one
`InvalidParameter` (an `RmpError` for pose rows), never another exception (a traceback, exit 1).

Seeded (derandomize=True) and small (max_examples), so the file runs in seconds and fails the same way each time.
"""

import json
import math
import tomllib
from datetime import date, datetime, time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rmp.collision.obstacles import Obstacles, obstacles_from_dict
from rmp.errors import InvalidParameter, RmpError
from rmp.io.angles import parse_angle
from rmp.io.jsonvalues import load_json, number, pose_rows
from rmp.io.numbers import parse_integer, parse_number, parse_seed
from rmp.io.pathfiles import read_path_file, read_poses_csv
from rmp.io.robot import Robot, robot_from_dict


def seeded(max_examples: int, fixture: bool = False) -> settings:
    """Seeded settings (derandomize: the same examples every run, no database), `max_examples` of them."""
    checks = [HealthCheck.too_slow, *([HealthCheck.function_scoped_fixture] if fixture else [])]
    return settings(max_examples=max_examples, deadline=None, derandomize=True, suppress_health_check=checks)


# pieces of what people type for a number or an angle: the reader must take or refuse any arrangement
TOKENS = [
    *"0123456789", ".", "e", "E", "_", "pi", "tau", "+", "-", "*", "/", "**", "(", ")", " ", "deg", "°", "j",
    "1e308", "1e-308", "inf", "nan", "0x1", "x", ",", "%", "//", "not", "lambda", "[1]", "'a'", "\x00", "\n",
]  # fmt: skip
typed = st.one_of(
    st.text(max_size=40),
    st.lists(st.sampled_from(TOKENS), max_size=14).map("".join),
)


@seeded(400)
@given(typed)
def test_numbers_angles_and_integers_are_a_value_or_one_invalid_parameter(text):
    for read, kind in ((parse_number, float), (parse_angle, float), (parse_integer, int), (parse_seed, int)):
        try:
            v = read(text)
        except InvalidParameter as exc:
            assert "\n" not in str(exc).strip("\n") or "\\n" in repr(text), str(exc)
            continue
        assert type(v) is kind, (read, text, v)
        assert kind is int or math.isfinite(v), (read, text, v)


@pytest.mark.parametrize(
    "text", ["(-1)**0.5", "(-8)**(1/3)", "-2**0.5j", "1j", "(-1)**0.5deg", "(0-1)**pi", "-(-1)**0.5"]
)
def test_complex_results_are_refused_as_not_real(text):
    with pytest.raises(InvalidParameter, match="not a (real )?number"):
        parse_number(text) if not text.endswith("deg") else parse_angle(text)


@pytest.mark.parametrize("text", ["30degdeg", "deg", "°", "x deg", "30 deg deg", "1e999deg", "(-1)**0.5deg"])
def test_an_angle_message_quotes_all_that_was_typed(text):
    with pytest.raises(InvalidParameter) as err:
        parse_angle(text)
    assert repr(text.strip()) in str(err.value), str(err.value)


# -- TOML values: what tomllib can give (no None) ---------------------------------------------------------------
toml_scalar = st.one_of(
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, -1, 3, 1e308, -1e308, 1e-308, 5e-324, 100.0, 100.1, 1e-7, 0.2, 0.0006, 90.0, 3601.0]),
    st.booleans(),
    st.text(max_size=12),
    st.sampled_from([date(2020, 1, 1), datetime(2020, 1, 1, 1, 2), time(1, 2)]),
)
toml_value = st.recursive(
    toml_scalar,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=6), inner, max_size=3)),
    max_leaves=12,
)
near_number = st.one_of(
    st.floats(min_value=-0.5, max_value=0.5, allow_nan=False),
    st.sampled_from([0.0, 0.1, 0.2598, 0.191, 0.232, 0.0597, 1e308, -1e308, 1e-300, 200.0]),
)
GEOMETRY = {
    "base_radius": near_number,
    "platform_radius": near_number,
    "l1": st.one_of(near_number, st.lists(near_number, min_size=2, max_size=4)),
    "l2": st.one_of(near_number, st.lists(near_number, min_size=2, max_size=4)),
    "gamma_deg": st.lists(st.one_of(near_number, st.sampled_from([90.0, 330.0, 210.0, 1e300])), max_size=4),
    "modes": st.lists(st.sampled_from([-1, 1, 0, 2, True, -1.0]), max_size=4),
    "base_joints": st.lists(st.lists(near_number, min_size=1, max_size=3), max_size=4),
    "platform_joints": st.lists(st.lists(near_number, min_size=1, max_size=3), max_size=4),
    "stroke": st.lists(near_number, max_size=3),
    "characteristic_length": near_number,
}
UNCERTAINTY = ["sigma_l1", "sigma_l2", "sigma_base_joint", "sigma_platform_joint"]


@st.composite
def robot_docs(draw):
    doc = {}
    if draw(st.booleans()):
        doc["architecture"] = draw(st.one_of(st.sampled_from(["3RRR", "3RPR", "3rpr", "", "6UPS"]), toml_value))
    if draw(st.booleans()):
        doc["name"] = draw(st.one_of(st.text(max_size=20), toml_value))
    geo = draw(st.lists(st.sampled_from(sorted(GEOMETRY)), max_size=4, unique=True))
    if geo or draw(st.booleans()):
        doc["geometry"] = {k: draw(st.one_of(GEOMETRY[k], toml_value)) for k in geo}
    unc = draw(st.lists(st.sampled_from(UNCERTAINTY), max_size=2, unique=True))
    if unc:
        doc["uncertainty"] = {k: draw(st.one_of(near_number, toml_value)) for k in unc}
    if draw(st.booleans()):
        doc["failure"] = {"cicn": draw(st.one_of(near_number, toml_value))}
    if draw(st.booleans()):
        doc["collision"] = {"link_radius": draw(st.one_of(near_number, toml_value))}
    if draw(st.integers(0, 9)) == 0:  # a stray key or table, or a top-level key inside a table
        doc[draw(st.sampled_from(["geometry", "failure", "extra"]))] = draw(toml_value)
    if draw(st.integers(0, 9)) == 0 and isinstance(doc.get("geometry"), dict):
        doc["geometry"]["architecture"] = "3RPR"
    return doc


@seeded(150)
@given(robot_docs())
def test_a_robot_table_is_a_robot_or_one_invalid_parameter(doc):
    try:
        robot = robot_from_dict(doc, "r.toml")
    except InvalidParameter as exc:
        assert str(exc).startswith("r.toml"), str(exc)
        return
    assert isinstance(robot, Robot)
    again = robot_from_dict(tomllib.loads(robot.to_toml()), "again.toml")  # the file it writes reads back
    assert again.hash == robot.hash and again.name == robot.name
    if "name" not in doc:
        assert robot.name == "paper 3RRR" if robot.is_paper else robot.name == f"unnamed {robot.arch.name}"


@pytest.mark.parametrize(
    "name",
    [
        "del \x7f here",
        "tab\there",
        'quote " and \\',
        "line\nbreak",
        "a\u2028b",
        "é ü",
        "bell\x07",
        "beyond the BMP 😀 𐀀",
    ],
)
def test_a_robot_name_of_any_characters_round_trips_through_its_file(name):
    robot = robot_from_dict({"name": name}, "r.toml")
    assert robot_from_dict(tomllib.loads(robot.to_toml())).name == name


# -- obstacle files ----------------------------------------------------------------------------------------------
pair = st.one_of(st.lists(near_number, min_size=2, max_size=2), toml_value)


@st.composite
def obstacle_docs(draw):
    doc = {}
    if draw(st.booleans()):
        doc["circle"] = draw(
            st.one_of(
                st.lists(
                    st.fixed_dictionaries({"center": pair, "radius": st.one_of(near_number, toml_value)}), max_size=3
                ),
                toml_value,
            )
        )
    if draw(st.booleans()):
        doc["polygon"] = draw(
            st.one_of(
                st.lists(st.fixed_dictionaries({"points": st.lists(pair, max_size=6)}), max_size=2),
                toml_value,
            )
        )
    if draw(st.integers(0, 9)) == 0:
        doc[draw(st.text(max_size=6))] = draw(toml_value)
    return doc


@seeded(200)
@given(st.one_of(obstacle_docs(), toml_value))
def test_an_obstacle_table_is_obstacles_or_one_invalid_parameter(doc):
    try:
        ob = obstacles_from_dict(doc, "o.toml")
    except InvalidParameter as exc:
        assert str(exc).startswith("o.toml"), str(exc)
        return
    assert isinstance(ob, Obstacles)
    circles, edges, _ = ob.packed()
    assert np.isfinite(np.asarray(circles, float)).all() and np.isfinite(np.asarray(edges, float)).all()


# -- path CSV and JSON files --------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("readers")


HEADERS = ["x,y,alpha", "x_m,y_m,alpha_rad", "x_m,y_m,alpha_deg", "alpha,x,y,s", "x,x,alpha", "y,alpha", ""]
cell = st.one_of(typed, st.sampled_from(["0", "0.1", "-0.05", "30deg", "pi/6", "1e308", "nan", ""]))
csv_text = st.one_of(
    st.text(max_size=80),
    st.builds(
        lambda head, rows: "\n".join([head, *(",".join(r) for r in rows)]),
        st.sampled_from(HEADERS),
        st.lists(st.lists(cell, max_size=4), max_size=4),
    ),
)


@seeded(120, fixture=True)
@given(csv_text, st.sampled_from(["utf-8", "utf-8-sig", "latin-1"]))
def test_a_pose_or_path_csv_is_poses_or_one_error(folder, text, encoding):
    p = folder / "p.csv"
    p.write_bytes(text.encode(encoding, errors="replace"))
    for read in (read_poses_csv, read_path_file):
        try:
            got = read(p)
        except RmpError:
            continue
        assert got.ndim == 2 and got.shape[1] == 3 and np.isfinite(got).all()


json_value = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        st.integers(),
        st.floats(allow_nan=True, allow_infinity=True),
        st.text(max_size=8),
    ),
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=6), inner, max_size=3)),
    max_leaves=16,
)
robot_value = st.one_of(
    json_value,
    st.fixed_dictionaries({"name": json_value, "hash": st.one_of(json_value, st.sampled_from(["7f3c879136e1f231"]))}),
)
plan_json = st.one_of(
    json_value,
    st.fixed_dictionaries(
        {"waypoints": st.one_of(json_value, st.lists(st.lists(near_number, min_size=3, max_size=3), max_size=4))},
        optional={"robot": robot_value},
    ),
)


@seeded(150, fixture=True)
@given(st.one_of(plan_json.map(lambda v: json.dumps(v).encode()), st.binary(max_size=40)))
def test_a_plan_json_is_waypoints_or_one_invalid_parameter(folder, content):
    p = folder / "p.json"
    p.write_bytes(content)
    try:
        wp = read_path_file(p, Robot())
    except RmpError:
        return
    assert wp.ndim == 2 and wp.shape[1] == 3 and len(wp) >= 2 and np.isfinite(wp).all()


@seeded(200)
@given(st.one_of(json_value.map(json.dumps), st.text(max_size=30), st.binary(max_size=30)))
def test_json_values_are_read_or_refused_in_one_invalid_parameter(content):
    try:
        obj = load_json(content, "f.json")
    except InvalidParameter:
        return
    for read in (lambda v: number(v, "v"), lambda v: pose_rows(v, "v")):
        try:
            read(obj)
        except InvalidParameter:
            pass
