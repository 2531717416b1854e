"""Pose and path CSVs (rmp.io.pathfiles): x, y and alpha columns found by name, bare (old) or with their unit,
alpha in degrees under alpha_deg; a header without them is one line naming what it holds and what is accepted."""

import math

import numpy as np
import pytest

from rmp.errors import InvalidParameter, InvalidPose
from rmp.io.pathfiles import read_path_file, read_poses_csv

A = math.pi / 6


@pytest.mark.parametrize(
    "text",
    [
        "x,y,alpha\n0.1,-0.2,pi/6\n0.12,-0.18,30deg\n",  # the old bare header, rad or a deg suffix
        "x_m,y_m,alpha_rad\n0.1,-0.2,0.5235987755982988\n0.12,-0.18,30 deg\n",
        "x_m,y_m,alpha_deg\n0.1,-0.2,30\n0.12,-0.18,30deg\n",  # degrees, bare or with the suffix
        "x_m,y,alpha_deg\n0.1,-0.2,30\n0.12,-0.18,30\n",  # each column spelled on its own
        "s_m,x_m,y_m,alpha_rad,theta_1_rad\n0,0.1,-0.2,pi/6,1\n0.03,0.12,-0.18,pi/6,2\n",  # a trajectory CSV
        "alpha_deg,note, y_m ,x_m\n30,a,-0.2,0.1\n30,b,-0.18,0.12\n",  # any order, other columns ignored
    ],
)
def test_every_header_spelling_reads_the_same_poses(tmp_path, text):
    f = tmp_path / "p.csv"
    f.write_text(text)
    np.testing.assert_allclose(read_poses_csv(f), [[0.1, -0.2, A], [0.12, -0.18, A]], rtol=0, atol=1e-15)
    np.testing.assert_allclose(read_path_file(f), [[0.1, -0.2, A], [0.12, -0.18, A]], rtol=0, atol=1e-15)


def test_alpha_deg_reads_a_bare_number_as_degrees_and_alpha_as_radians(tmp_path):
    (tmp_path / "d.csv").write_text("x_m,y_m,alpha_deg\n0,0,1\n")
    (tmp_path / "r.csv").write_text("x_m,y_m,alpha_rad\n0,0,1\n")
    assert read_poses_csv(tmp_path / "d.csv")[0, 2] == math.radians(1)
    assert read_poses_csv(tmp_path / "r.csv")[0, 2] == 1.0


@pytest.mark.parametrize(
    "header, msg",
    [
        ("a,b,c", "no x column (it is a,b,c)"),
        ("x_m,y_m,theta", "no alpha column (it is x_m,y_m,theta)"),
        ("X,Y,ALPHA", "no x column"),
        ("x_mm,y_m,alpha_rad", "no x column"),
        ("x,y,alpha,alpha_deg", "2 alpha columns (alpha, alpha_deg)"),
        ("x,x_m,y,alpha", "2 x columns (x, x_m)"),
        ("", "no x column (it is empty)"),
    ],
)
def test_a_wrong_header_is_one_line_naming_it_and_what_is_accepted(tmp_path, header, msg):
    f = tmp_path / "p.csv"
    f.write_text(header + "\n0,0,0,0\n")
    with pytest.raises(InvalidParameter) as info:
        read_poses_csv(f)
    text = str(info.value)
    assert len(text.splitlines()) == 1 and text.startswith(f"{f}: header has ") and msg in text
    assert text.endswith("accepted, each once: x or x_m; y or y_m; alpha or alpha_rad or alpha_deg")


def test_a_long_wrong_header_is_cut_in_its_message(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text(",".join(f"c{i}" for i in range(10_000)) + "\n")
    with pytest.raises(InvalidParameter, match=r"it is c0,c1,.*\.\.\.\)") as info:
        read_poses_csv(f)
    assert len(str(info.value)) < 400


def test_a_row_short_of_the_last_pose_column_is_named(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("s_m,x_m,y_m,alpha_rad\n0,0.1,-0.2,0.5\n0.1,0.1,-0.2\n")
    with pytest.raises(InvalidPose, match=r"p.csv:3: bad pose row .*short row"):
        read_poses_csv(f)
