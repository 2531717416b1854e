"""The joint-space trajectory CSV (rmp.paths.trajectory): every dimensional column's header says its unit, the
architecture's own (`JointColumns.unit`), and the file reads back as a path file."""

import csv
from pathlib import Path

import numpy as np
import pytest

from rmp.arch import arch_of, inverse_kinematics, metric_of
from rmp.io.assets import estimator_for
from rmp.io.pathfiles import read_path_file
from rmp.io.robot import load_robot
from rmp.paths.trajectory import csv_text, densify, joint_trajectory, write_csv

ROBOTS = Path(__file__).resolve().parents[2] / "assets" / "robots"
# a short path inside each shipped robot's workspace (a move and a turn) [m, m, rad]
PATHS = {
    "paper.toml": [[0.0, 0.0, 0.5], [0.03, -0.02, 0.6], [0.03, -0.02, 0.7]],
    "3rpr.toml": [[-0.15, 0.0, -0.17], [-0.12, -0.03, -0.1], [-0.12, -0.03, -0.05]],
    "delta.toml": [[0.0, 0.0, -0.8], [0.1, -0.05, -0.85], [0.1, -0.05, -0.9]],
}
HEADERS = {  # what a user of each shipped robot finds in the file, spelled out
    "paper.toml": "s_m,x_m,y_m,alpha_rad,theta_1_rad,theta_2_rad,theta_3_rad,beta_1_rad,beta_2_rad,beta_3_rad,icn,p_f",
    "3rpr.toml": "s_m,x_m,y_m,alpha_rad,rho_1_m,rho_2_m,rho_3_m,beta_1_rad,beta_2_rad,beta_3_rad,icn,p_f",
    "delta.toml": "s_m,x_m,y_m,z_m,theta_1_rad,theta_2_rad,theta_3_rad,icn,p_f",
}


def test_every_shipped_robot_has_a_path_here():
    assert sorted(p.name for p in ROBOTS.glob("*.toml")) == sorted(PATHS)


@pytest.fixture(scope="module", params=sorted(PATHS))
def written(request, tmp_path_factory):
    """(robot file name, robot, waypoints, the trajectory CSV written as `rmp plan --trajectory` writes it)."""
    robot = load_robot(ROBOTS / request.param)
    wp = np.array(PATHS[request.param])
    cols = joint_trajectory(robot.manipulator, wp, 0.001, estimator=estimator_for(robot, "first-order"))
    f = tmp_path_factory.mktemp("traj") / "t.csv"
    write_csv(f, cols)
    assert f.read_bytes() == csv_text(cols).encode()  # the app's download is the same file
    return request.param, robot, wp, f


def test_the_header_gives_every_dimensional_column_the_architectures_unit(written):
    name, robot, _, f = written
    header = f.read_text().splitlines()[0].split(",")
    assert ",".join(header) == HEADERS[name]
    k = np.asarray(inverse_kinematics(robot.manipulator, np.zeros((1, 3))).theta).shape[1]
    joints = [f"{jc.name}_{i}_{jc.unit}" for jc in arch_of(robot.manipulator).joint_columns for i in range(1, k + 1)]
    third = arch_of(robot.manipulator).third
    assert header == ["s_m", "x_m", "y_m", f"{third.name}_{third.unit}", *joints, "icn", "p_f"]
    assert all(c.endswith(("_m", "_rad")) for c in header[:-2])


def test_the_trajectory_reads_back_as_a_path_file_to_its_written_precision(written):
    name, robot, wp, f = written
    poses, s = densify(wp, 0.001, metric_of(robot.manipulator))
    back = read_path_file(f, robot)
    assert back.shape == poses.shape == (len(s), 3) and len(s) > 50
    np.testing.assert_allclose(back, poses, rtol=1e-8, atol=1e-12)  # 9 significant digits
    rows = list(csv.DictReader(f.open()))
    np.testing.assert_allclose([float(r["s_m"]) for r in rows], s, rtol=1e-8, atol=1e-12)
    third = arch_of(robot.manipulator).third
    assert float(rows[-1][f"{third.name}_{third.unit}"]) == pytest.approx(wp[-1, 2], abs=1e-9)
