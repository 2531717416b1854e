"""Exact binomial intervals: the bound of zero failures, the formatter, and coverage as 95 % predicts."""

import math

import numpy as np
import pytest
from scipy.stats import binom

from rmp.io.robot import PAPER_ROBOT
from rmp.reliability.intervals import ci95, clopper_pearson, fmt_p, upper_bound_zero
from rmp.reliability.monte_carlo import monte_carlo


def test_zero_failures_give_the_bound_about_3_7_over_n():
    lo, hi = clopper_pearson(0, 40_000)
    assert lo == 0 and hi == pytest.approx(1 - 0.025 ** (1 / 40_000)) and hi == pytest.approx(3.689 / 40_000, rel=1e-3)
    assert upper_bound_zero(40_000) == pytest.approx(hi)
    assert fmt_p(0.0, (lo, hi)) == "< 9.2e-5 (95 %)"
    assert fmt_p(0.0, (lo, hi), percent=True) == "< 0.0092 % (95 %)"
    assert "0 %" not in fmt_p(0.0, (lo, hi), percent=True)


def test_interval_matches_the_beta_definition_and_brackets_k_over_n():
    k, n = 50, 40_000
    lo, hi = clopper_pearson(k, n)
    assert binom.sf(k - 1, n, lo) == pytest.approx(0.025, rel=1e-6)  # P(X >= k | lo) = 2.5 %
    assert binom.cdf(k, n, hi) == pytest.approx(0.025, rel=1e-6)  # P(X <= k | hi) = 2.5 %
    assert lo < k / n < hi
    assert clopper_pearson(n, n).tolist() == [pytest.approx(0.025 ** (1 / n)), 1.0]
    assert fmt_p(k / n, (lo, hi)) == "1.3e-3 [9.3e-4, 1.6e-3]"


def test_binomial_coverage_at_known_p_is_at_least_95_percent():
    # exact coverage of Clopper-Pearson over all outcomes k ~ Bin(n, p): >= 95 % for every p (conservative)
    n = 40_000
    k = np.arange(0, 400)
    iv = clopper_pearson(k, n)
    for p in (1e-5, 3.7e-5, 1e-4, 1e-3, 5e-3):
        inside = (iv[:, 0] <= p) & (p <= iv[:, 1])
        cover = binom.pmf(k, n, p)[inside].sum()
        assert 0.95 <= cover <= 0.995, (p, cover)


# 5 rare poses (P_F ~ 3e-6 .. 3e-4) and 8 band poses (P_F ~ 1e-3 .. 5e-2) of the paper's 3RRR
RARE = [
    (-0.0025, -0.21, math.pi / 6),
    (0.145, -0.01, math.pi / 6),
    (-0.0375, 0.105, math.pi / 6),
    (-0.0075, -0.21, math.pi / 6),
    (-0.135, -0.1525, 0.0),
]
BAND = [
    (0.14, 0.18, 0.0),
    (-0.025, 0.235, 0.0),
    (-0.01, 0.225, math.pi / 6),
    (0.19, -0.18, math.pi / 12),
    (0.125, 0.175, -math.pi / 6),
    (-0.215, -0.17, -math.pi / 6),
    (0.215, -0.17, math.pi / 6),
    (-0.18, -0.045, math.pi / 12),
]


@pytest.mark.slow
def test_reported_intervals_cover_an_independent_high_sample_monte_carlo():
    """At 13 poses, 30 seeds of n_s = 40,000 each give 390 intervals; the truth is taken from an independent
    Monte Carlo of 4 * 10^6 robots (another seed; its own error is < 2 % of P_F at the band poses). Intervals
    that contain it: 95 % predicted, at least (Clopper-Pearson is conservative, more so where n_s P_F is
    small). Tolerance: the count of misses is Bin(390, <= 0.05): mean <= 19.5, sd 4.3; we accept at most 34
    (mean + 3.5 sd) misses and require at least 88 % coverage on each group. Misses caused by the reference's
    own error are included, which only makes the test stricter."""
    poses = np.array(RARE + BAND)
    truth = np.mean(
        [monte_carlo(PAPER_ROBOT, poses, samples=1_000_000, seed=900 + s).p_f_count for s in range(4)], axis=0
    )
    inside = []
    for seed in range(30):
        e = monte_carlo(PAPER_ROBOT, poses, samples=40_000, seed=seed)
        iv = np.array(ci95(e.p_f_count, 40_000))
        inside.append((iv[:, 0] <= truth) & (truth <= iv[:, 1]))
    inside = np.array(inside)  # (seeds, poses)
    assert (~inside).sum() <= 34, (~inside).sum(0)
    assert inside[:, :5].mean() >= 0.88 and inside[:, 5:].mean() >= 0.88
    assert truth[5:].min() > 5e-4 and truth[:5].max() < 1e-3  # the groups are what they claim
