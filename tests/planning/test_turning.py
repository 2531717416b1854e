"""Turning motions (issue 11): start alpha != goal alpha, through every planner and the whole-path check."""

from __future__ import annotations

import json
import math

import numba as nb
import numpy as np
import pytest

from rmp.arch import in_workspace, nominal_icn, segments_valid
from rmp.arch.rrr3.hit_or_miss import SAGITTA
from rmp.arch.rrr3.model import PAPER, chain_vectors
from rmp.errors import InvalidParameter
from rmp.maps.reliable_cicn import reliable_cicn_at, reliable_curve
from rmp.maps.thresholds import Threshold, threshold_at

# a task whose straight segment fails the constraint (found by a seeded search; both ends above the curve)
START, GOAL = np.array([0.148, -0.0442, -0.3119]), np.array([-0.2465, -0.0616, 0.4586])


@pytest.fixture(scope="module")
def curve(env):
    return reliable_curve(env[0])


def test_reliable_curve_is_the_map_values_linear_in_between(env, curve):
    fmap = env[0]
    for a in np.linspace(-math.pi / 6, math.pi / 6, 41):
        assert curve.at(float(a)) == reliable_cicn_at(fmap, float(a))
    assert curve.values == tuple(reliable_cicn_at(fmap, float(a)) for a in sorted(fmap.alphas))


@nb.njit(cache=False)
def _compiled_at(tab, alphas):  # pragma: no cover - compiled
    out = np.empty(alphas.shape[0])
    for i in range(alphas.shape[0]):
        out[i] = threshold_at(tab, alphas[i])
    return out


def test_compiled_threshold_equals_python_threshold(curve):
    a = np.concatenate([np.linspace(-1.0, 1.0, 401), np.asarray(curve.alphas)])
    np.testing.assert_allclose(_compiled_at(curve.table(), a), curve.at(a), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(_compiled_at(curve.table(), np.asarray(curve.alphas)), curve.values)  # knots exact
    const = Threshold.constant(0.123)
    assert (_compiled_at(const.table(), a) == 0.123).all()


def _dense_margin(p0: np.ndarray, p1: np.ndarray, n: int = 20001) -> np.ndarray:
    """(K,) smallest distance [m] of |C_i - A_i| to the annulus bounds along each segment, negative when it leaves."""
    t = np.linspace(0.0, 1.0, n)
    l1, l2 = np.asarray(PAPER.l1), np.asarray(PAPER.l2)
    out = np.empty(len(p0))
    for k in range(len(p0)):
        q = p0[k] + t[:, None] * (p1[k] - p0[k])
        d = np.linalg.norm(chain_vectors(PAPER, q), axis=-1)  # (n, 3)
        out[k] = np.minimum(d - np.abs(l1 - l2), l1 + l2 - d).min()
    return out


@pytest.mark.slow
def test_turning_hit_or_miss_is_conservative_against_dense_sampling():
    rng = np.random.default_rng(11)
    k = 60000
    p0 = np.column_stack([rng.uniform(-0.3, 0.3, (k, 2)), rng.uniform(-math.pi / 2, math.pi / 2, k)])
    p1 = p0 + np.column_stack([rng.normal(0, 0.15, (k, 2)), rng.normal(0, 0.8, k)])
    keep = in_workspace(PAPER, p0) & in_workspace(PAPER, p1)  # ends inside: the interesting cases
    p0, p1 = p0[keep][:1500], p1[keep][:1500]
    got = segments_valid(PAPER, p0, p1)
    margin = _dense_margin(p0, p1)
    assert not (got & (margin < -1e-9)).any()  # never accepts a segment that leaves the workspace
    # rejects only segments that come within the sagitta (plus the dense sampling's own error) of the boundary
    assert not (~got & (margin > 2 * SAGITTA + 1e-7)).any()
    assert got.sum() > 500 and (~got).sum() > 50  # both outcomes exercised
    near = (margin > 0) & (margin < 2 * SAGITTA)
    assert near.sum() <= 0.01 * len(margin)  # the conservative band is thin


@pytest.mark.slow
def test_constant_alpha_hit_or_miss_stays_exact():
    rng = np.random.default_rng(5)
    a = rng.uniform(-0.5, 0.5, 600)
    p0 = np.column_stack([rng.uniform(-0.3, 0.3, (600, 2)), a])
    p1 = np.column_stack([p0[:, :2] + rng.normal(0, 0.1, (600, 2)), a])
    got = segments_valid(PAPER, p0, p1)
    margin = _dense_margin(p0, p1)
    clear = np.abs(margin) > 1e-7
    np.testing.assert_array_equal(got[clear], margin[clear] > 0)


def test_constant_alpha_task_gives_the_same_plan_through_the_turning_path(env, curve):
    """Passing the Reliable CICN curve (what turning tasks use) for a constant-alpha task changes nothing."""
    from rmp.planning.ga import GASettings, plan
    from rmp.planning.graph import plan_graph

    fmap, est = env
    a = math.pi / 6
    s, g = (-0.045, 0.215, a), (0.14, -0.18, a)
    rc = reliable_cicn_at(fmap, a)
    for kw in ({}, {"settings": GASettings(max_generations=300)}):
        fn = plan_graph if not kw else plan
        r_scalar = fn(PAPER, est, s, g, reliable_cicn=rc, seed=2, **kw)
        r_curve = fn(PAPER, est, s, g, reliable_cicn=curve, seed=2, **kw)
        np.testing.assert_array_equal(r_scalar.waypoints, r_curve.waypoints)
        assert r_scalar.cost == r_curve.cost and r_curve.threshold_curve is None
        assert r_scalar.to_dict()["threshold"] == r_curve.to_dict()["threshold"]


@pytest.mark.parametrize("planner", ["graph", "ga"])
@pytest.mark.slow
def test_turning_plan_holds_every_point_to_its_alphas_threshold(env, curve, planner):
    from rmp.planning.run import plan_task

    fmap, est = env
    res = plan_task(PAPER, est, fmap, START, GOAL, planner=planner, seed=1)
    wp = res.waypoints
    np.testing.assert_array_equal(wp[0], START)
    np.testing.assert_array_equal(wp[-1], GOAL)
    assert res.feasible and res.threshold_curve is not None
    rep = res.path
    a = rep.samples.poses[:, 2]
    assert a.min() >= min(START[2], GOAL[2]) - 1e-12 and a.max() <= max(START[2], GOAL[2]) + 1e-12
    np.testing.assert_allclose(rep.thresholds(), curve.at(a))
    assert (rep.samples.icn[1:-1] > curve.at(a[1:-1])).all()
    assert rep.max_p_f <= 0.001
    assert len(wp) > 2  # the straight segment fails: the planner had to go around
    d = res.to_dict()
    assert d["threshold_curve"]["values"] == list(curve.values) and d["length_m"] == pytest.approx(res.path_length)
    m_len = np.linalg.norm(np.diff(wp, axis=0) * [1, 1, 1.8 / math.pi], axis=1).sum()
    assert res.path_length == pytest.approx(m_len, rel=1e-12)  # length in the metric M, alpha included
    if planner == "ga":  # var_alpha > 0: the waypoints' alphas left the initial linear schedule
        sched = START[2] + (GOAL[2] - START[2]) * np.arange(len(wp)) / (len(wp) - 1)
        assert np.abs(wp[1:-1, 2] - sched[1:-1]).max() > 1e-3


@pytest.mark.slow
def test_graph_is_at_least_as_short_as_the_ga_on_a_turning_task(env):
    from rmp.planning.run import plan_task

    fmap, est = env
    g = plan_task(PAPER, est, fmap, START, GOAL, planner="graph")
    ga = plan_task(PAPER, est, fmap, START, GOAL, planner="ga", seed=1)
    assert g.path_length <= ga.path_length + 1e-9
    assert g.path_length <= g.bound_length_m + 1e-12  # refinement never lengthens the lattice path


@pytest.mark.slow
def test_turning_plan_passes_rmp_check_path(tmp_path, capsys):
    from rmp.cli import main

    for planner in ("graph", "ga"):
        f = tmp_path / f"{planner}.json"
        args = [
            "plan",
            "--planner",
            planner,
            "--start",
            *map(str, START),
            "--goal",
            *map(str, GOAL),
            "--json",
            str(f),
            *(["--seed", "1"] if planner == "ga" else []),
        ]
        assert main(args) == 0
        capsys.readouterr()
        assert main(["check-path", "--path", str(f), "--threshold", "reliable", "--json", "--samples", "4000"]) == 0
        rep = json.loads(capsys.readouterr().out)
        assert rep["feasible"] is True and rep["violations"] == []
        assert rep["threshold_curve"]["values"] == json.loads(f.read_text())["threshold_curve"]["values"]
        lo, hi = rep["alpha_range_deg"]
        assert lo == pytest.approx(math.degrees(START[2])) and hi == pytest.approx(math.degrees(GOAL[2]))
        assert 0.0 <= rep["p_f_path"] < 0.01


def test_check_path_holds_each_sample_to_the_threshold_at_its_alpha(env, curve):
    """A straight turning segment judged against the curve: feasible exactly when every sample clears the
    value at its own alpha (not a single number)."""
    from rmp.paths.check import check_path_of

    fmap, est = env
    wp = np.array([[0.0, 0.0, -0.5], [0.05, 0.02, 0.5]])
    rep = check_path_of(
        PAPER, wp, est, cicn=fmap.cicn, threshold=curve, threshold_name="Reliable CICN", n_samples=None, max_p_f=1.0
    )
    a = rep.samples.poses[:, 2]
    expect = bool((rep.samples.icn[1:-1] > curve.at(a[1:-1])).all())
    assert rep.feasible == expect
    const = check_path_of(PAPER, wp, est, cicn=fmap.cicn, threshold=max(curve.values), n_samples=None, max_p_f=1.0)
    assert const.threshold_curve is None and (const.thresholds() == max(curve.values)).all()


def test_waypoint_check_refuses_turning_tasks(env, curve):
    from rmp.planning.ga import GASettings, plan

    fmap, est = env
    with pytest.raises(InvalidParameter, match="check=waypoints is the paper's constant-alpha method"):
        plan(PAPER, est, START, GOAL, reliable_cicn=curve, settings=GASettings(check="waypoints"))


def test_turning_endpoint_outside_the_map_alpha_range_is_one_line(capsys):
    from rmp.cli import main

    assert main(["plan", "--start", "0.1", "0.1", "0", "--goal", "-0.1", "-0.05", "0.7"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "alpha" in err and "range" in err


def test_turning_lattice_nodes_use_their_layers_threshold(env, curve):
    from rmp.planning.graph import GraphSettings
    from rmp.planning.layers import layers_for

    fmap, est = env
    lay = layers_for(PAPER, est, START, GOAL, curve, 0.001, GraphSettings())
    assert lay.alphas[0] == START[2] and lay.alphas[-1] == GOAL[2]
    assert np.diff(lay.alphas).max() <= GraphSettings().turn_alpha_step + 1e-12
    for k in (0, len(lay.alphas) // 2, len(lay.alphas) - 1):
        f = lay.fields[k]
        np.testing.assert_array_equal(lay.valid[k], (f.icn > curve.at(float(lay.alphas[k]))) & (f.p_f <= 0.001))
    node = int(np.flatnonzero(lay.valid[3])[10]) + 3 * lay.per_layer
    p = lay.pose(node)
    assert p[2] == lay.alphas[3] and nominal_icn(PAPER, p[None])[0] > curve.at(float(p[2]))


def test_turning_plan_file_round_trips_through_the_task_reader(env, tmp_path, curve):
    from rmp.io.taskfile import plan_result, read_task_file
    from rmp.planning.run import plan_task

    fmap, est = env
    res = plan_task(PAPER, est, fmap, START, GOAL, planner="graph")
    f = tmp_path / "p.json"
    f.write_text(json.dumps(res.to_dict()))
    loaded = read_task_file(f.read_bytes(), f.name)
    assert loaded.turns and loaded.task.alpha_start == START[2] and loaded.task.alpha_goal == GOAL[2]
    ch = loaded.changes()
    assert ch["alpha_start"] == START[2] and ch["alpha_goal"] == GOAL[2] and "alpha" not in ch
    back = plan_result(PAPER, est, fmap, loaded)
    np.testing.assert_array_equal(back.waypoints, res.waypoints)
    assert back.threshold_curve is not None and back.feasible
    np.testing.assert_array_equal(back.path.thresholds(), res.path.thresholds())
    assert "→" in loaded.describe()


def test_long_turn_with_an_estimator_called_from_python(env):
    """The ANN has no compiled kernel: the GA fills each new segment's P_bar_F from Python into a buffer sized
    for the longest segment, a turn of 60 deg included (its M-length exceeds the reach disk's diameter)."""
    from rmp.io.assets import load_estimator
    from rmp.planning.ga import GASettings, plan

    fmap = env[0]
    ann = load_estimator("ann", PAPER, cicn=fmap.cicn)
    s, g = (0.1, 0.1, -math.pi / 6), (0.0, 0.0, math.pi / 6)
    r = plan(
        PAPER,
        ann,
        s,
        g,
        reliable_cicn=reliable_curve(fmap),
        seed=0,
        settings=GASettings(max_generations=150, population=16),
    )
    assert r.generations > 0 and np.isfinite(r.cost)
    assert (r.waypoints[:, 2] >= -math.pi / 6 - 1e-12).all() and (r.waypoints[:, 2] <= math.pi / 6 + 1e-12).all()


def test_alpha_never_mutates_at_constant_alpha(env):
    from rmp.planning.ga import GASettings, plan

    fmap, est = env
    a = math.pi / 6
    s, g = (-0.045, 0.215, a), (0.14, -0.18, a)
    base = plan(PAPER, est, s, g, reliable_cicn=0.1052, seed=3, settings=GASettings(max_generations=200))
    wide = plan(
        PAPER, est, s, g, reliable_cicn=0.1052, seed=3, settings=GASettings(max_generations=200, var_alpha=0.05)
    )
    assert (wide.waypoints[:, 2] == a).all()
    np.testing.assert_array_equal(base.waypoints, wide.waypoints)


def test_turning_lattice_too_large_is_one_line(env, curve):
    from rmp.planning.graph import GraphSettings
    from rmp.planning.layers import layers_for

    fmap, est = env
    big = GraphSettings(turn_spacing=0.0025, turn_alpha_step=math.radians(0.25), turn_stencil=4)
    with pytest.raises(InvalidParameter, match=r"turning lattice would have \d+ alpha layers .* M edges"):
        layers_for(PAPER, est, START, GOAL, curve, 0.001, big)


def test_segment_buffer_holds_the_longest_turning_segment():
    from rmp.arch import reach_radius
    from rmp.planning.ga import segment_capacity
    from rmp.planning.ga_kernel import seg_samples

    r = reach_radius(PAPER)
    a, b = np.array([-r, 0.0, -math.pi / 6]), np.array([r, 0.0, math.pi / 6])
    n, _ = seg_samples(a, b, 0.005, np.array([1.0, 1.0, 1.8 / math.pi]))
    assert n > int(math.ceil(2 * (r + 0.01) / 0.005)) + 2  # more than a constant-alpha buffer holds
    assert segment_capacity(PAPER, a, b, 0.005) >= n


def test_whole_path_check_finds_a_singularity_crossed_by_a_pure_rotation(env):
    """A turn in place at (0, 0.15) crosses a singularity near alpha = 30.8 deg: the check finds the dip to within
    what a brute force at 1e-7 rad finds (the step in alpha alone is 0.87 mrad)."""
    from rmp.paths.check import check_path_of

    fmap, est = env
    wp = np.array([[0.0, 0.15, 0.3], [0.0, 0.15, 0.6]])
    rep = check_path_of(PAPER, wp, est, cicn=fmap.cicn, n_samples=None)
    a = np.linspace(0.53, 0.545, 150_001)
    brute = nominal_icn(PAPER, np.column_stack([np.zeros_like(a), np.full_like(a, 0.15), a]))
    assert brute.min() < 1e-5
    assert rep.min_icn <= brute.min() + 1e-6
    at = rep.samples.poses[rep.min_icn_index]
    assert abs(at[2] - a[np.argmin(brute)]) < 1e-5 and at[0] == 0.0 and at[1] == 0.15
    assert not rep.feasible and "ICN" in rep.violations()[0]
    coarse = nominal_icn(PAPER, np.column_stack([np.zeros(346), np.full(346, 0.15), np.linspace(0.3, 0.6, 346)]))
    assert coarse.min() > 100 * max(rep.min_icn, 1e-9)  # sampling at the base step alone would miss the depth


def test_layer_alphas_hold_the_endpoints_exactly_within_the_step_and_the_range():
    from rmp.planning.layers import layer_alphas

    step = math.radians(2.0)
    for a0, a1, margin in ((-0.3, 0.45, 0.0), (0.45, -0.3, math.radians(10)), (0.1, 0.12, math.radians(60))):
        a = layer_alphas(a0, a1, step, margin, (-math.pi / 6, math.pi / 6))
        assert (a == a0).sum() == 1 and (a == a1).sum() == 1
        assert (np.diff(a) > 0).all() and np.diff(a).max() <= step + 1e-12
        assert a[0] >= -math.pi / 6 and a[-1] <= math.pi / 6
        assert a[0] == pytest.approx(max(min(a0, a1) - margin, -math.pi / 6))
        assert a[-1] == pytest.approx(min(max(a0, a1) + margin, math.pi / 6))


def test_turning_plan_with_a_margin_beyond_the_endpoints_alphas(env, curve):
    from rmp.planning.graph import GraphSettings, plan_graph

    fmap, est = env
    r = plan_graph(PAPER, est, START, GOAL, reliable_cicn=curve, settings=GraphSettings(turn_margin=math.radians(5)))
    assert r.feasible and r.path.threshold_curve is not None
    assert (r.path.samples.icn[1:-1] > curve.at(r.path.samples.poses[1:-1, 2])).all()
