"""rmp.io.angles: radians, or degrees with a deg suffix."""

import math

import pytest

from rmp.errors import InvalidParameter
from rmp.io.angles import parse_angle


def test_angles_take_radians_or_a_deg_suffix():
    assert parse_angle("pi/6") == pytest.approx(math.pi / 6, abs=0)
    assert parse_angle("30deg") == pytest.approx(math.pi / 6, rel=1e-15)
    assert parse_angle(" -15 deg ") == pytest.approx(-math.pi / 12, rel=1e-15)
    assert parse_angle("30°") == pytest.approx(math.pi / 6, rel=1e-15)
    assert parse_angle("90/3deg") == pytest.approx(math.pi / 6, rel=1e-15)
    for bad in ("deg", "30 degrees", "x deg"):
        with pytest.raises(InvalidParameter):
            parse_angle(bad)
