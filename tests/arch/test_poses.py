"""rmp.arch.poses: pose validation, the metric M of eq. (11) and what counts as a turn."""

import math

import numpy as np
import pytest

from rmp.arch.poses import M_DIAG, MAX_COORDINATE, TURN_TOLERANCE, as_poses, fmt_pose, turns
from rmp.errors import InvalidPose


def test_as_poses_shapes_and_refusals():
    assert as_poses([0.1, 0.2, 0.3]).shape == (1, 3)
    assert as_poses(np.zeros((4, 3))).shape == (4, 3)
    for bad in ([0.1, 0.2], [[0.1, math.nan, 0.0]], [[0.0, 0.0, math.inf]], [[2 * MAX_COORDINATE, 0.0, 0.0]]):
        with pytest.raises(InvalidPose):
            as_poses(bad)


def test_metric_weighs_a_radian_as_1_8_over_pi_metres():
    assert M_DIAG == (1.0, 1.0, 1.8 / math.pi)
    assert math.radians(100) * M_DIAG[2] == pytest.approx(1.0)


def test_turns_beyond_the_tolerance_only():
    assert not turns(0.5, 0.5) and not turns(0.5, 0.5 + TURN_TOLERANCE / 2)
    assert turns(0.5, 0.5 + 10 * TURN_TOLERANCE) and turns(0.1, -0.1)


def test_poses_are_shown_in_degrees():
    assert fmt_pose([0.1, -0.2, math.pi / 6]) == "(0.1000, -0.2000) m, alpha 30.00 deg"
