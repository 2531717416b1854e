"""Subset simulation on the failure margin: the standard-normal robots, the margin's failure set, agreement with
the stored crude Monte Carlo references, and a pose with two disconnected failure regions."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from rmp.arch import arch_of
from rmp.errors import InvalidParameter
from rmp.io.robot import PAPER_ROBOT, load_robot
from rmp.reliability.limit_state import limit_state
from rmp.reliability.monte_carlo import monte_carlo
from rmp.reliability.subset import check_target_cov, subset_p_f, subset_run

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = json.loads((ROOT / "benchmarks" / "data" / "rare_reference.json").read_text())
RPR = load_robot(ROOT / "assets" / "robots" / "3rpr.toml")


def _same_samples(a, b):
    return all(
        np.array_equal(getattr(a, f), getattr(b, f)) for f in a.__dataclass_fields__ if getattr(a, f) is not None
    )


@pytest.mark.parametrize("robot", [PAPER_ROBOT, RPR], ids=["3RRR", "3RPR"])
def test_standard_normal_robots_are_the_sampled_robots(robot):
    m, u = robot.manipulator, robot.uncertainty
    a = arch_of(m)
    rng = np.random.default_rng(3)
    d = a.normal_dim(u)
    first = 6 if d in (6, 18) else d  # the 3RRR draws its links first, then (d = 18) its joints
    z = np.hstack([rng.standard_normal((50, first)), rng.standard_normal((50, d - first))])
    assert _same_samples(a.robots_from_normals(m, u, z), a.sample_robots(m, u, 50, 3))


def test_margin_fails_exactly_where_the_engine_counts_a_failure():
    m, u = PAPER_ROBOT.manipulator, PAPER_ROBOT.uncertainty
    for pose in [(0.14, 0.18, 0.0), (-0.025, 0.235, 0.0), (0.0, 0.0, 0.0)]:
        g = limit_state(m, pose, uncertainty=u, cicn=0.1)
        z = 2.5 * np.random.default_rng(1).standard_normal((20_000, g.dim))  # widened: both kinds of failure occur
        icn_e = arch_of(m).icn_samples(m, np.array([pose]), arch_of(m).robots_from_normals(m, u, z))[0]
        y = g(z)
        assert np.array_equal(y <= 0, icn_e <= 0.1)
        assert np.all(y[icn_e == 0] <= -0.1)  # outside the workspace: a negative margin
    assert g.n_calls == 20_000


@pytest.mark.parametrize(
    "row",
    REFERENCE["poses"],
    ids=lambda r: f"{r['pose'][0]:+.4f},{r['pose'][1]:+.4f},{math.degrees(r['pose'][2]):+.0f}deg",
)
@pytest.mark.slow
def test_subset_agrees_with_the_stored_crude_monte_carlo(row):
    """Within 3 of its own standard errors, at the target CoV 0.1 (references: >= 10^7 robots each)."""
    m, u = PAPER_ROBOT.manipulator, PAPER_ROBOT.uncertainty
    assert row["n_samples"] >= 10_000_000 and 1e-6 <= row["p_f"] <= 1.1e-3
    g = limit_state(m, row["pose"], uncertainty=u, cicn=0.1)
    r = subset_p_f(g, g.dim, target_cov=0.1, seed=0)
    assert r.cov <= 0.1 and r.n_calls == g.n_calls
    assert abs(r.p_f - row["p_f"]) <= 3 * r.se, (r.p_f, row["p_f"], r.se)
    lo, hi = r.p_f_ci95
    assert lo < r.p_f < hi


def test_target_cov_at_1e_5_within_the_call_budget():
    row = next(r for r in REFERENCE["poses"] if 9e-6 < r["p_f"] < 2e-5)
    g = limit_state(PAPER_ROBOT.manipulator, row["pose"], uncertainty=PAPER_ROBOT.uncertainty, cicn=0.1)
    r = subset_p_f(g, g.dim, target_cov=0.1, seed=0)
    assert r.cov <= 0.1 and r.n_calls <= 200_000


def test_two_disconnected_failure_regions_are_both_found():
    """At (0.14, 0.18, 0) chain 3 fails two ways: both its links long (ICN_e <= CICN: a singularity) or both short
    (it cannot close: workspace failure), about half the probability each. The final levels of the runs hold
    states of both, and the estimate agrees with crude Monte Carlo; one region alone would be ~10 SE off."""
    m, u = PAPER_ROBOT.manipulator, PAPER_ROBOT.uncertainty
    row = next(r for r in REFERENCE["poses"] if r["pose"] == [0.14, 0.18, 0.0])
    g = limit_state(m, row["pose"], uncertainty=u, cicn=0.1)
    r = subset_p_f(g, g.dim, target_cov=0.1, seed=0)
    assert abs(r.p_f - row["p_f"]) <= 3 * r.se
    assert abs(r.p_f / 2 - row["p_f"]) > 3 * r.se  # a single region would not pass
    f = np.concatenate([subset_run(g, g.dim, np.random.default_rng(s)).failures for s in range(5)])
    chain3 = f[:, 2] + f[:, 5]  # l1 and l2 errors of chain 3 [sigma]
    long, short = f[chain3 > 2], f[chain3 < -2]
    assert len(long) > 0.2 * len(f) and len(short) > 0.2 * len(f) and len(long) + len(short) == len(f)
    assert np.all(g(short) <= -0.1)  # the short side: the chain cannot close (ICN_e = 0)
    assert np.all(g(long) > -0.1)  # the long side: 0 < ICN_e <= CICN


@pytest.mark.slow
def test_subset_on_the_3rpr():
    m, u = RPR.manipulator, RPR.uncertainty
    pose = (-0.08, -0.12, 0.0)
    g = limit_state(m, pose, uncertainty=u, cicn=RPR.cicn)
    assert g.dim == 12
    r = subset_p_f(g, g.dim, target_cov=0.1, seed=0)
    ref = monte_carlo(RPR, [pose], samples=2_000_000, seed=7).p_f_count[0]
    se_ref = math.sqrt(ref / 2_000_000)
    assert abs(r.p_f - ref) <= 3 * math.hypot(r.se, se_ref)


def test_same_seed_same_answer_and_bad_target():
    g = limit_state(
        PAPER_ROBOT.manipulator, (-0.0375, 0.105, math.pi / 6), uncertainty=PAPER_ROBOT.uncertainty, cicn=0.1
    )
    assert subset_p_f(g, g.dim, seed=4).p_f == subset_p_f(g, g.dim, seed=4).p_f
    for bad in (0, 1, -0.1, float("nan")):
        with pytest.raises(InvalidParameter, match="target-cov"):
            check_target_cov(bad)
