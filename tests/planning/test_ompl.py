"""OMPL baselines (`rmp.baselines`): skipped where ompl does not import (`pip install -e .[baselines]`)."""

import math
import sys

import numpy as np
import pytest

from rmp.arch.rrr3.model import PAPER
from rmp.errors import InvalidParameter, InvalidTask
from rmp.io.assets import load_estimator
from rmp.planning import ompl as ompl_planner
from rmp.planning.ompl import OMPL_AVAILABLE, OMPL_MISSING_REASON, plan_ompl, point_valid
from rmp.planning.segment_check import SegmentChecker

A = math.pi / 6
START, GOAL = (-0.045, 0.215, A), (0.14, -0.18, A)  # the paper's task 1
RELIABLE_CICN = 0.1052  # reliable_cicn_at(load_paper_map(), pi/6)
needs_ompl = pytest.mark.skipif(not OMPL_AVAILABLE, reason=OMPL_MISSING_REASON)


@pytest.fixture(scope="module")
def est():
    return load_estimator("first-order")


def test_missing_reason_explains(monkeypatch):
    assert OMPL_AVAILABLE or ("ompl" in OMPL_MISSING_REASON and "pip install" in OMPL_MISSING_REASON)
    for name in ("ompl", "ompl.base", "ompl.geometric", "ompl.util"):
        monkeypatch.setitem(sys.modules, name, None)  # makes `import ompl...` raise ImportError
    modules, why = ompl_planner._probe_ompl()
    assert modules is None
    assert why.startswith("ompl is not installed") and "pip install -e .[baselines]" in why and "\n" not in why


def _segments_ok(m, est, r) -> bool:
    sc = SegmentChecker(m, est, cicn=r.cicn, threshold=r.threshold, eps=r.max_p_f)
    wp = r.waypoints
    return all(sc.ok(wp[i], wp[i + 1], is_last=i == len(wp) - 2) for i in range(len(wp) - 1))


@needs_ompl
@pytest.mark.parametrize("algorithm", ["rrtstar", "bitstar"])
def test_task1_reliable_feasible(est, algorithm):
    stats = {}
    r = plan_ompl(
        PAPER, est, START, GOAL, reliable_cicn=RELIABLE_CICN, algorithm=algorithm, time_limit=0.75, seed=0, stats=stats
    )
    assert r.planner == f"ompl-{algorithm}" and r.strategy == "reliable" and r.seed == 0
    assert r.path.feasible and r.feasible, r.path.violations()
    assert _segments_ok(PAPER, est, r)
    wp = r.waypoints
    assert wp.shape[1] == 3 and len(wp) >= 2
    np.testing.assert_array_equal(wp[0], START)
    np.testing.assert_array_equal(wp[-1], GOAL)
    assert (wp[:, 2] == A).all()
    assert r.threshold == RELIABLE_CICN and r.max_p_f == 0.001
    assert r.cost == pytest.approx(r.path_length) and r.cost >= math.dist(START[:2], GOAL[:2])
    assert r.cost < 0.6  # the straight line is 0.435 m; the GA's plans are ~0.48-0.5 m
    assert r.icn.shape == r.p_f.shape == r.p_f_reliable.shape == (len(wp),)
    assert r.generations == 0 and r.history.size == 0 and r.history_generations.size == 0
    assert r.to_dict()["feasible"] is True
    # the motion validator is really OMPL's: it checked every edge the planner tried
    assert stats["motion_checks"] > 50 and stats["status"] == "Exact solution"
    # the time limit bounds the solve; elapsed_s adds validation and the whole-path report
    assert stats["solve_s"] <= 0.75 + 0.5
    assert r.elapsed_s >= stats["solve_s"]


@needs_ompl
def test_unreliable_has_no_chance_constraint(est):
    r = plan_ompl(PAPER, est, START, GOAL, strategy="unreliable", reliable_cicn=RELIABLE_CICN, time_limit=0.3)
    assert r.max_p_f == 1.0 and r.threshold == 0.1 and r.path.feasible and _segments_ok(PAPER, est, r)


@needs_ompl
@pytest.mark.parametrize("algorithm", ["rrtstar", "bitstar"])
@pytest.mark.slow
def test_same_seed_same_plan_with_check_budget(est, algorithm):
    kw = dict(reliable_cicn=RELIABLE_CICN, algorithm=algorithm, time_limit=10.0, max_motion_checks=1500)
    a = plan_ompl(PAPER, est, START, GOAL, seed=7, **kw)
    b = plan_ompl(PAPER, est, START, GOAL, seed=7, **kw)
    np.testing.assert_array_equal(a.waypoints, b.waypoints)
    assert a.elapsed_s < 10.0


@needs_ompl
def test_disconnected_start_raises_one_line(est):
    """EPS = 1e-200: P_bar_F at the start is 4e-48 and no pose within 10 mm of it (the nearest is ~26 mm away)
    meets P_bar_F <= 1e-200. The start is always valid, but every segment leaving it has its first sample
    within 0.5 mm, so no motion leaves the start: the task is disconnected, not merely hard."""
    eps = 1e-200
    g = np.linspace(-0.01, 0.01, 81)
    disk = np.array([(START[0] + x, START[1] + y, A) for x in g for y in g if 0 < math.hypot(x, y) <= 0.01])
    assert not point_valid(PAPER, est, disk, cicn=0.1, threshold=RELIABLE_CICN, eps=eps).any()
    with pytest.raises(InvalidTask) as e:
        plan_ompl(PAPER, est, START, GOAL, reliable_cicn=RELIABLE_CICN, max_p_f=eps, time_limit=0.4)
    msg = str(e.value)
    assert "\n" not in msg
    assert msg.startswith("OMPL rrtstar found no motion within 0.4 s that keeps ICN > Reliable CICN 0.1052")
    assert "P_F <= 1e-200" in msg


@needs_ompl
def test_state_check_is_the_definition(est):
    """The compiled point check in OMPL's state validity checker equals nominal ICN > threshold and
    P_bar_F (eq. 6) <= EPS."""
    s, gl = np.array(START), np.array(GOAL)
    xs = np.linspace(-0.3, 0.3, 41)
    poses = np.array([(x, y, A) for x in xs for y in xs])
    for thr, eps in ((RELIABLE_CICN, 1e-3), (0.1, 1.0)):
        f = ompl_planner._state_checker(PAPER, est, cicn=0.1, threshold=thr, eps=eps, start=s, goal=gl)
        ref = point_valid(PAPER, est, poses, cicn=0.1, threshold=thr, eps=eps)
        assert 0.1 < ref.mean() < 0.9
        assert [f(p[0], p[1]) for p in poses] == ref.tolist()
        assert f(s[0], s[1]) and f(gl[0], gl[1])


@needs_ompl
@pytest.mark.parametrize(
    "kw, text",
    [
        (dict(algorithm="prm"), "algorithm"),
        (dict(time_limit=0.0), "time_limit"),
        (dict(max_p_f=0.0), "EPS"),
        (dict(seed=-1), "seed"),
        (dict(max_motion_checks=0), "max_motion_checks"),
    ],
)
def test_bad_settings(est, kw, text):
    with pytest.raises(InvalidParameter, match=text):
        plan_ompl(PAPER, est, START, GOAL, reliable_cicn=RELIABLE_CICN, **kw)


@needs_ompl
def test_bad_task_as_the_ga(est):
    with pytest.raises(InvalidTask, match="constant alpha"):
        plan_ompl(PAPER, est, START, (0.14, -0.18, 0.5), reliable_cicn=RELIABLE_CICN)


@needs_ompl
def test_error_in_a_check_stops_and_propagates(est, monkeypatch):
    n = [0]
    real = SegmentChecker.ok

    def flaky(self, a, b, is_last=False):
        n[0] += 1
        if n[0] == 20:
            raise RuntimeError("boom")
        return real(self, a, b, is_last)

    monkeypatch.setattr(SegmentChecker, "ok", flaky)
    with pytest.raises(RuntimeError, match="boom"):
        plan_ompl(PAPER, est, START, GOAL, reliable_cicn=RELIABLE_CICN, time_limit=5.0)
    assert n[0] < 1000  # the solve stopped at the error, not at the time limit
