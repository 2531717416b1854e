import math
import threading

import numpy as np
import pytest

from rmp.arch import path_valid, segments_valid
from rmp.arch.rrr3.model import PAPER, in_workspace
from rmp.errors import InvalidParameter, InvalidTask
from rmp.io.assets import load_estimator
from rmp.io.robot import PAPER_ROBOT
from rmp.planning.costs import cost_reliable, cost_unreliable, spread
from rmp.planning.ga import GASettings, plan

TASK1 = ((-0.045, 0.215, math.pi / 6), (0.14, -0.18, math.pi / 6))
SHORT = GASettings(max_generations=400, population=30)


@pytest.fixture(scope="module")
def est():
    return load_estimator("first-order")


def test_costs_match_hand_computation():
    wp = np.array([[[0.0, 0.0, 0.0], [0.3, 0.4, 0.0], [0.3, 0.4, math.pi / 1.8]]])  # steps 0.5 and 1.0 (M scales alpha)
    icn = np.array([[0.2, 0.05, 0.0]])  # one ICN failure (0 < 0.05 <= 0.1), one workspace failure
    d = (0.5 + 1.0) * (0.25 + 1.0)
    assert spread(wp)[0] == pytest.approx(d)
    nu = 10.0 ** (1 + 5 * 1)
    assert cost_unreliable(wp, icn, cicn=0.1)[0] == pytest.approx(0.1 * (0.25 / 3) / (nu * d))
    pb = np.array([[0.0, 1.0, 1.0]])
    icn2 = np.array([[0.2, 0.104, 0.3]])  # 0.104 <= Reliable CICN 0.105: n_f3 = 1, n_f2 = 0
    assert cost_reliable(wp, icn2, pb, reliable_cicn=0.105)[0] == pytest.approx(0.002 * (2 - 2 / 3) / (10.0 * d))


def test_compiled_costs_equal_the_reference_costs():
    from rmp.planning.ga_kernel import costs

    rng = np.random.default_rng(5)
    wp = np.column_stack([rng.uniform(-0.2, 0.2, (40 * 10, 2)), rng.uniform(-0.5, 0.5, 400)]).reshape(40, 10, 3)
    icn = rng.choice([0.0, 0.05, 0.104, 0.2, 0.5], (40, 10))
    pb = rng.random((40, 10))
    md = np.array([1.0, 1.0, 1.8 / math.pi])
    np.testing.assert_allclose(
        costs(wp, icn, pb, False, 0.1, 0.1, 10.0, 5.0, md), cost_unreliable(wp, icn, cicn=0.1), rtol=1e-12
    )
    np.testing.assert_allclose(
        costs(wp, icn, pb, True, 0.105, 0.002, 10.0, 5.0, md),
        cost_reliable(wp, icn, pb, reliable_cicn=0.105),
        rtol=1e-12,
    )


@pytest.mark.slow
def test_first_order_inline_and_callback_paths_plan_alike(est):
    """The compiled in-loop estimator and the Python callback route give the same plan."""

    class Callback:  # the same estimator, without its compiled kernel
        name, alpha_range, cicn = est.name, est.alpha_range, est.cicn
        p_f = staticmethod(est.p_f)

    a = plan(PAPER, est, *TASK1, reliable_cicn=0.1052, settings=SHORT, seed=3)
    b = plan(PAPER, Callback(), *TASK1, reliable_cicn=0.1052, settings=SHORT, seed=3)
    np.testing.assert_allclose(a.waypoints, b.waypoints, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.history, b.history, rtol=1e-12)


@pytest.mark.parametrize("strategy", ["reliable", "unreliable"])
@pytest.mark.slow
def test_operators_keep_every_individual_valid(est, strategy):
    """Crossover and mutation (here at p_m = 0.5, far above the paper's 5 %) never make an invalid path."""
    s = GASettings(max_generations=800, population=20, p_mutation=0.5, stall_fraction=1.0)
    r = plan(PAPER, est, *TASK1, strategy=strategy, reliable_cicn=0.1052, settings=s, seed=2)
    assert r.population.shape == (20, 10, 3)
    assert all(path_valid(PAPER, ind) for ind in r.population)
    assert np.all(r.population[:, 0] == TASK1[0]) and np.all(r.population[:, -1] == TASK1[1])
    assert len(np.unique(r.population.round(9), axis=0)) > 1  # mutation did move waypoints


@pytest.mark.slow
def test_hit_or_miss_agrees_with_dense_sampling():
    rng = np.random.default_rng(0)
    p0 = np.column_stack([rng.uniform(-0.25, 0.25, (3000, 2)), np.full(3000, math.pi / 6)])
    p0 = p0[in_workspace(PAPER, p0)][:600]
    p1 = p0 + np.column_stack([rng.normal(0, 0.08, (len(p0), 2)), np.zeros(len(p0))])
    exact = segments_valid(PAPER, p0, p1)
    t = np.linspace(0, 1, 4001)
    dense = np.array([in_workspace(PAPER, a + t[:, None] * (b - a)).all() for a, b in zip(p0, p1)])
    # dense sampling can only miss a graze (say valid where exact says invalid), never the reverse
    assert not (exact & ~dense).any()
    disagree = ~exact & dense
    assert disagree.sum() <= 2  # grazes thinner than 1/4000 of a segment
    assert exact.sum() > 100 and (~exact).sum() > 100  # both kinds, holes included


def test_segment_grazing_a_hole_is_invalid():
    # a segment whose endpoints are in the workspace but whose middle enters the hole near (0.03, 0.21)
    a, b = np.array([[-0.03, 0.16, math.pi / 6]]), np.array([[0.09, 0.16, math.pi / 6]])
    t = np.linspace(0, 1, 2001)
    inside = in_workspace(PAPER, a + t[:, None] * (b - a))
    assert inside[0] and inside[-1]
    assert segments_valid(PAPER, a, b)[0] == inside.all()


def test_short_run_improves_and_returns_a_valid_path(est):
    r = plan(PAPER, est, *TASK1, reliable_cicn=0.1052, settings=SHORT, seed=1)
    assert r.history[-1] > r.history[0]
    assert path_valid(PAPER, r.waypoints)
    assert np.allclose(r.waypoints[0], TASK1[0]) and np.allclose(r.waypoints[-1], TASK1[1])
    assert (r.icn > 0.1052).all()  # the reliable penalty drove every point above the Reliable CICN
    assert r.waypoints.shape == (10, 3) and np.allclose(r.waypoints[:, 2], math.pi / 6)


def test_same_seed_same_plan(est):
    a = plan(PAPER, est, *TASK1, strategy="unreliable", reliable_cicn=0.1052, settings=SHORT, seed=4)
    b = plan(PAPER, est, *TASK1, strategy="unreliable", reliable_cicn=0.1052, settings=SHORT, seed=4)
    c = plan(PAPER, est, *TASK1, strategy="unreliable", reliable_cicn=0.1052, settings=SHORT, seed=5)
    np.testing.assert_array_equal(a.waypoints, b.waypoints)
    np.testing.assert_array_equal(a.history, b.history)
    assert not np.array_equal(a.waypoints, c.waypoints)


def test_cancel_from_another_thread_keeps_the_best(est):
    cancel = threading.Event()
    seen = []

    def progress(p):
        seen.append(p.generation)
        if p.generation >= 200:
            cancel.set()

    r = plan(
        PAPER,
        est,
        *TASK1,
        reliable_cicn=0.1052,
        settings=GASettings(max_generations=15_000),
        seed=0,
        on_progress=progress,
        report_every=50,
        cancel=cancel,
    )
    assert r.stopped_by == "cancelled" and 200 <= r.generations <= 201
    assert path_valid(PAPER, r.waypoints)


def test_stall_stops_early(est):
    r = plan(
        PAPER,
        est,
        *TASK1,
        reliable_cicn=0.1052,
        seed=0,
        settings=GASettings(max_generations=2000, population=20, stall_fraction=0.02),
    )
    assert r.stopped_by == "stall" and r.generations < 2000


@pytest.mark.parametrize(
    "start, goal, match",
    [
        ((0.4, 0.0, 0.5), (0.14, -0.18, 0.5), "outside the workspace"),
        ((0.14, -0.18, math.pi / 6), (0.14, -0.18, math.pi / 6), "same pose"),
        ((0.0, 0.0, 0.0), (0.14, -0.18, 0.0), "goal .* has ICN"),
        ((0.03, 0.15, math.pi / 6), (0.14, -0.18, math.pi / 6), "ICN"),
    ],
)
def test_bad_tasks_fail_fast(est, start, goal, match):
    with pytest.raises(InvalidTask, match=match):
        plan(PAPER, est, start, goal, reliable_cicn=0.1052, settings=SHORT)


def test_alpha_outside_estimator_range_is_refused():
    ann = load_estimator("ann")
    with pytest.raises(InvalidParameter, match="outside"):
        plan(PAPER, ann, (0.0, 0.0, 0.7), (0.05, 0.0, 0.7), reliable_cicn=0.1052, settings=SHORT)


@pytest.mark.parametrize(
    "kw",
    [{"population": 2}, {"waypoints": 1}, {"p_mutation": 1.5}, {"nu1": 1.0}, {"var_x": 0.0}, {"max_generations": 0}],
)
def test_nonsensical_settings_are_refused(kw):
    with pytest.raises(InvalidParameter):
        GASettings(**kw)


PAPER_MODE = __import__("json").loads(
    (__import__("pathlib").Path(__file__).resolve().parents[1] / "data" / "paper_mode_plans.json").read_text()
)["plans"]


@pytest.mark.parametrize("case", PAPER_MODE, ids=lambda c: f"{c['task']}-{c['strategy']}-{c['seed']}")
def test_waypoint_check_reproduces_the_paper_method_bit_for_bit(case):
    """check="waypoints" gives exactly the plans made before the whole-path check existed."""
    from rmp.planning.run import run_plan
    from rmp.report.reproduce import TASKS

    _, r = run_plan(
        *TASKS[case["task"]],
        planner="ga",
        strategy=case["strategy"],
        seed=case["seed"],
        settings=GASettings(check="waypoints"),
    )
    # to the last bits (rtol 1e-12: another CPU rounds them differently); a larger move means the GA's selection
    # took another branch, which on another CPU can come from a float tie between two equal costs breaking the other way
    np.testing.assert_allclose(
        r.waypoints,
        np.array(case["waypoints"]),
        rtol=1e-12,
        atol=1e-15,
        err_msg="the paper-mode plan moved: a regression here, or on another CPU a float tie in the GA's selection",
    )


TASKS_PATH = [
    TASK1,
    ((0.21, -0.035, math.pi / 6), (0.14, -0.18, math.pi / 6)),
    ((-0.15, 0.0, 0.0), (0.15, 0.05, 0.0)),
    ((0.0, -0.15, -math.pi / 12), (-0.05, 0.15, -math.pi / 12)),
]


@pytest.mark.parametrize("task", TASKS_PATH)
@pytest.mark.slow
def test_reliable_plans_never_cross_the_threshold_along_the_path(est, task):
    """Checked independently at 4x the default resolution, between the endpoints."""
    from rmp.io.assets import load_paper_map
    from rmp.maps.reliable_cicn import reliable_cicn_at
    from rmp.paths.check import check_path

    rc = reliable_cicn_at(load_paper_map(), task[0][2])
    r = plan(PAPER, est, *task, reliable_cicn=rc, settings=GASettings(max_generations=3000), seed=0)
    assert r.feasible, r.path.violations()
    fine = check_path(
        PAPER_ROBOT, r.waypoints, estimator=est, threshold=r.threshold, max_p_f=r.max_p_f, step=0.000125, samples=None
    )
    assert fine.samples.icn[1:-1].min() > r.threshold >= 0.1
    assert fine.max_p_f <= 0.001


def test_endpoint_below_the_reliable_cicn_is_accepted_with_a_warning(est):
    """The goal's ICN 0.1635 <= Reliable CICN 0.1742 at alpha = 0, but its P_F is practically zero."""
    from rmp.planning.ga import validate_task

    start, goal = (-0.091, 0.204, 0.0), (0.167, 0.127, 0.0)
    _, _, warnings = validate_task(PAPER, est, start, goal, "reliable", 0.1, 0.1742)
    assert len(warnings) == 1 and warnings[0].startswith("goal") and "(P̄_F < 1e-9 %)" in warnings[0]
    r = plan(PAPER, est, start, goal, reliable_cicn=0.1742, settings=GASettings(max_generations=1500), seed=0)
    assert r.warnings == warnings and r.feasible
    assert 0.1 < r.threshold < 0.1635  # lowered to just below the goal's ICN
    with pytest.raises(InvalidTask, match="CICN"):  # at or below CICN it is still refused
        validate_task(PAPER, est, (0.139, -0.078, math.pi / 6), TASK1[1], "reliable", 0.1, 0.1052)


def test_compacted_history_keeps_every_improvement_and_the_end():
    from rmp.planning.ga import compact_history

    rng = np.random.default_rng(0)
    best = np.maximum.accumulate(np.where(rng.random(200_000) < 0.001, rng.random(200_000), 0.0))
    g = np.arange(1, len(best) + 1)
    cg, cb = compact_history(g, best)
    assert cg[0] == 1 and cg[-1] == len(best) and cb[-1] == best[-1]
    # a step plot of the compacted history is the full history
    np.testing.assert_array_equal(cb[np.searchsorted(cg, g, side="right") - 1], best)
    many = np.arange(1, 100_001, dtype=float)  # improves every generation: thinned to the cap
    cg, cb = compact_history(np.arange(1, 100_001), many, max_points=500)
    assert len(cg) <= 500 and cg[-1] == 100_000 and np.all(np.diff(cb) > 0)
