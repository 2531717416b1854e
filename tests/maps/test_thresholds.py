"""rmp.maps.thresholds: an ICN threshold over alpha, linear between knots and constant beyond, the same in Python
and compiled code."""

import math

import numba as nb
import numpy as np
import pytest

from rmp.errors import InvalidParameter
from rmp.maps.thresholds import Threshold, as_threshold, describe_threshold, span_text, threshold_at

CURVE = Threshold((-0.5, 0.0, 0.5), (0.2, 0.1, 0.3))


@nb.njit
def _compiled(tab, alphas):
    out = np.empty(alphas.shape[0])
    for i in range(alphas.shape[0]):
        out[i] = threshold_at(tab, alphas[i])
    return out


def test_linear_between_knots_and_constant_beyond():
    assert CURVE.at(-0.25) == pytest.approx(0.15, abs=1e-15)
    assert CURVE.at(0.25) == pytest.approx(0.2, abs=1e-15)
    assert CURVE.at(-9.0) == 0.2 and CURVE.at(9.0) == 0.3
    np.testing.assert_array_equal(CURVE.at(np.array([0.0, 0.5])), [0.1, 0.3])


@pytest.mark.slow
def test_compiled_equals_python_bit_for_bit():
    a = np.random.default_rng(3).uniform(-1, 1, 2001)
    np.testing.assert_array_equal(_compiled(CURVE.table(), a), CURVE.at(a))
    one = Threshold.constant(0.17)
    np.testing.assert_array_equal(_compiled(one.table(), a), np.full(len(a), 0.17))


def test_span_lowered_and_constant():
    assert CURVE.span(-0.25, 0.25) == pytest.approx((0.1, 0.2))
    assert CURVE.span(0.5, -0.5) == pytest.approx((0.1, 0.3))
    low = CURVE.lowered(0.15, 0.12)
    assert low.values == (0.15, 0.12, 0.15)
    assert as_threshold(0.1) == Threshold.constant(0.1) and as_threshold(CURVE) is CURVE
    assert Threshold.constant(0.1).is_constant and not CURVE.is_constant


@pytest.mark.parametrize(
    "alphas, values",
    [((), ()), ((0.0, 0.0), (0.1, 0.2)), ((0.1, 0.0), (0.1, 0.2)), ((0.0,), (math.nan,)), ((0.0, 1.0), (0.1,))],
)
def test_bad_knots_are_refused(alphas, values):
    with pytest.raises(InvalidParameter):
        Threshold(alphas, values)


def test_described_as_a_number_or_its_range():
    assert describe_threshold(0.1052) == "0.1052"
    assert describe_threshold(Threshold.constant(0.1052)) == "0.1052"
    assert describe_threshold(CURVE, (-0.25, 0.25)) == "0.1000..0.2000 over the turn"
    assert describe_threshold(CURVE) == "0.1000..0.3000 over alpha"
    # a range whose ends print alike is one number, not "0.2005..0.2005"
    assert describe_threshold(Threshold((0.0, 1.0), (0.20051, 0.20054)), (0.0, 1.0)) == "0.2005"
    assert (
        span_text(0.20051, 0.20054, " over z") == "0.2005" and span_text(0.2, 0.3, " over z") == "0.2000..0.3000 over z"
    )
