"""Every command on a Delta that is not the example (unequal chains, joint errors, long upper arms whose top slices
are rings of usable poses), judged by an independent numpy model written here from the robot file's convention
(elbow-out IK, A p_dot = B theta_dot, ICN = 1 / cond(A^-1 B)): plans by both planners are safe along the whole
path, ``evaluate`` agrees with an independent Monte Carlo near the CICN, and infeasible tasks are told in one line.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from rmp.arch import nominal_icn
from rmp.cli import main
from rmp.io.robot import load_robot

ROBOT = """name = "hidden long-arm delta"
architecture = "delta"
[geometry]
base_radius = 0.2
platform_radius = 0.05
upper_arm = [0.5, 0.52, 0.48]
forearm = [0.6, 0.58, 0.62]
chain_angles_deg = [0, 120, 240]
[uncertainty]
sigma_upper_arm = [0.0004, 0.0005, 0.0004]
sigma_forearm = 0.0005
sigma_base_joint = 0.0003
sigma_platform_joint = 0.0
[failure]
cicn = 0.2
"""
R, RP, CICN = 0.2, 0.05, 0.2
LA, LB, PHI = np.array([0.5, 0.52, 0.48]), np.array([0.6, 0.58, 0.62]), np.radians([0.0, 120.0, 240.0])
S_LA, S_LB, S_B = np.array([0.0004, 0.0005, 0.0004]), 0.0005, 0.0003
U = np.stack([np.cos(PHI), np.sin(PHI), np.zeros(3)], 1)  # u_i
V = np.stack([-np.sin(PHI), np.cos(PHI), np.zeros(3)], 1)  # e_z x u_i
EZ = np.array([0.0, 0.0, 1.0])


def ref_icn(p, la=LA, lb=LB, db=None) -> np.ndarray:
    """ICN (N,) of poses p (N, 3) [m] for arms la, lb ((3,) or (N, 3)) and actuated-joint offsets db (N, 3, 3)."""
    p = np.atleast_2d(np.asarray(p, float))
    n = len(p)
    la, lb = np.broadcast_to(la, (n, 3)), np.broadcast_to(lb, (n, 3))
    b = R * U[None] + (0.0 if db is None else db)
    q = p[:, None, :] + RP * U[None] - b  # P_i - B_i
    a, c = np.einsum("nij,ij->ni", q, U), q[..., 2]
    k = ((q * q).sum(-1) + la * la - lb * lb) / (2 * la)  # a cos(theta) - c sin(theta) = k
    rho = np.hypot(a, c)
    ok = (np.abs(k) <= rho).all(1)
    d = np.arccos(np.clip(k / np.where(rho > 0, rho, 1.0), -1.0, 1.0))
    t1, t2 = -np.arctan2(c, a) + d, -np.arctan2(c, a) - d
    th = np.where(np.cos(t1) >= np.cos(t2), t1, t2)  # elbow out: the larger cos(theta)
    cth, sth = np.cos(th)[..., None], np.sin(th)[..., None]
    e = b + la[..., None] * (cth * U[None] - sth * EZ)
    s = (q + b - e) / lb[..., None]
    de = la[..., None] * (-sth * U[None] - cth * EZ)
    out = np.zeros(n)
    j = np.linalg.solve(s[ok], np.eye(3)[None] * np.einsum("nij,nij->ni", s, de)[ok][:, None, :])
    sv = np.linalg.svd(j, compute_uv=False)
    out[ok] = sv[:, -1] / sv[:, 0]
    return out


def draws(n: int, seed: int):
    rng = np.random.default_rng(seed)
    return (
        LA + S_LA * rng.standard_normal((n, 3)),
        LB + S_LB * rng.standard_normal((n, 3)),
        S_B * rng.standard_normal((n, 3, 3)),
    )


def densify(w: np.ndarray, step: float = 0.001) -> np.ndarray:
    pts = [w[:1]]
    for a, b in zip(w[:-1], w[1:]):
        k = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1)
        pts.append(a + (b - a) * (np.arange(1, k + 1) / k)[:, None])
    return np.concatenate(pts)


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    """The robot file, its map built once into a private cache."""
    folder = tmp_path_factory.mktemp("delta")
    path = folder / "hidden.toml"
    path.write_text(ROBOT)
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("RMP_CACHE", str(folder / "cache"))
        yield path


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_the_reference_model_is_the_library_s(robot):
    m = load_robot(robot).manipulator
    rng = np.random.default_rng(3)
    p = np.column_stack([rng.uniform(-0.7, 0.7, (3000, 2)), rng.uniform(-1.1, -0.1, 3000)])
    np.testing.assert_allclose(nominal_icn(m, p), ref_icn(p), rtol=0, atol=1e-7)


def test_evaluate_count_agrees_with_an_independent_monte_carlo_near_the_cicn(robot, tmp_path, capsys):
    rng = np.random.default_rng(5)
    p = np.column_stack([rng.uniform(-0.6, 0.6, (40000, 2)), rng.uniform(-0.95, -0.2, 40000)])
    v = ref_icn(p)
    near = p[(v > CICN) & (v < CICN + 0.0015)][:4]
    assert len(near) == 4
    n = 20000
    argv = [a for q in near for a in ("--pose", *map(repr, q.tolist()))]
    code, out, _ = run(capsys, "evaluate", "--robot", robot, *argv, "--samples", n, "--json")
    assert code == 0
    lib = np.array([row["p_f_count"] for row in json.loads(out)["poses"]])
    la, lb, db = draws(n, 11)
    ours = np.array([(ref_icn(np.repeat(q[None], n, 0), la, lb, db) < CICN).mean() for q in near])
    assert ((ours > 0.02) & (ours < 0.98)).any()  # the band is where P_F is neither 0 nor 1
    se = np.sqrt(lib * (1 - lib) / n + ours * (1 - ours) / n)
    assert (np.abs(lib - ours) <= 4.5 * se + 1e-3).all(), (lib, ours)


def _safe_by_the_reference(d: dict, eps_path: float | None) -> None:
    w = np.asarray(d["waypoints"], float)
    assert w.shape[1] == 3 and d["feasible"]
    path = densify(w)
    assert ref_icn(path).min() > CICN  # the whole path, by the independent model
    if eps_path is not None:
        assert d["p_f_path_ci95"][1] <= eps_path
        la, lb, db = draws(300, 21)  # P_F(path) by the independent model: a drawn robot fails anywhere on the path
        fails = [
            ref_icn(path, la[k], lb[k], np.broadcast_to(db[k], (len(path), 3, 3))).min() <= CICN for k in range(300)
        ]
        assert np.mean(fails) <= eps_path + 3 * np.sqrt(eps_path / 300)


@pytest.mark.parametrize(
    "start, goal",
    [
        ((0.3, 0.0, -0.164), (-0.3, 0.0, -0.5)),  # across the top ring and down: z changes
        ((0.3, 0.0, -0.2), (-0.15, -0.3, -0.2)),  # around the ring's hole at constant z
    ],
)
def test_graph_plans_are_safe_along_the_whole_path(robot, tmp_path, capsys, start, goal):
    assert ref_icn(np.linspace(start, goal, 400)).min() < CICN  # the straight motion is not safe: the lattice is used
    out = tmp_path / "plan.json"
    code, text, err = run(
        capsys, "plan", "--robot", robot, "--start", *start, "--goal", *goal, "--max-p-f-path", 0.01, "--json", out
    )
    assert code == 0, err
    d = json.loads(out.read_text())
    assert d["planner"] == "graph" and d["length_m"] > np.linalg.norm(np.subtract(goal, start))
    _safe_by_the_reference(d, 0.01)


def test_ga_plans_are_safe_along_the_whole_path(robot, tmp_path, capsys):
    start, goal = (0.3, 0.0, -0.164), (-0.3, 0.0, -0.5)
    out = tmp_path / "ga.json"
    code, _, err = run(
        capsys, "plan", "--robot", robot, "--start", *start, "--goal", *goal, "--planner", "ga", "--json", out
    )
    assert code == 0, err
    d = json.loads(out.read_text())
    assert d["planner"] == "ga"
    _safe_by_the_reference(d, None)


@pytest.mark.parametrize(
    "goal, says",
    [
        ((1.5, 0.0, -0.5), "is outside the workspace"),
        ((0.0, 0.0, -0.164), "<= CICN"),  # the ring's hole
        ((0.0, 0.0, -1.5), "outside the map's range"),
    ],
)
def test_an_infeasible_task_is_told_in_one_line(robot, capsys, goal, says):
    code, _, err = run(capsys, "plan", "--robot", robot, "--start", 0.3, 0.0, -0.2, "--goal", *goal)
    assert code == 2 and says in err and len(err.strip().splitlines()) == 1, err


def test_a_degree_suffix_on_z_is_refused(robot, capsys):
    for argv in (["--goal", "0", "0", "30deg"], ["--goal", "-0.3", "0", "-0.5", "--turn-margin", "5deg"]):
        code, _, err = run(capsys, "plan", "--robot", robot, "--start", 0.3, 0.0, -0.2, *argv)
        assert code == 2 and "no degree suffix" in err and len(err.strip().splitlines()) == 1, err


def test_plan_messages_name_z_not_alpha(robot, capsys):
    code, out, _ = run(capsys, "plan", "--robot", robot, "--start", 0.3, 0.0, -0.164, "--goal", -0.3, 0.0, -0.5)
    assert code == 0 and "over z [-0.5, -0.164] m" in out and "at each point's z" in out
    assert "alpha" not in out and "turn" not in out


def test_maps_build_on_dask_equals_in_process_and_trains_the_ann_on_x_y_z(robot, tmp_path, capsys):
    """A small z stack: the Dask build (--workers 2) writes the same map as the in-process one; the ANN trains on it
    (every cell: the chains differ, so there is no sector to fold into) and reports the empty workspace-edge
    stratum (the ICN falls below the CICN before the workspace edge) as none."""
    small = ["--robot", robot, "--z", -0.3, -0.5, "--resolution", 0.05, "--samples", 2000]
    assert run(capsys, "maps", "build", *small, "--out", tmp_path / "a.npz")[0] == 0
    assert run(capsys, "maps", "build", *small, "--out", tmp_path / "b.npz", "--workers", 2)[0] == 0
    a, b = np.load(tmp_path / "a.npz"), np.load(tmp_path / "b.npz")
    for key in ("alphas", "xy", "icn", "p_f_count"):
        np.testing.assert_array_equal(a[key], b[key])
    np.testing.assert_array_equal(a["alphas"], [-0.3, -0.5])
    code, out, err = run(
        capsys, "train", "--robot", robot, "--map", tmp_path / "a.npz", "--out", tmp_path / "ann.pt", "--max-epochs", 30
    )
    assert code == 0, err
    assert "edge MAE none" in out
    metrics = json.loads((tmp_path / "ann.json").read_text())["metrics"]
    assert metrics["stratified_vs_monte_carlo"]["_setup"]["per_stratum"][1] == 0
    # the trained metamodel is the one --ann names: predict gives its values (not the first-order estimator's)
    from rmp.reliability.ann import load_ann
    from rmp.reliability.estimator import p_bar_f

    poses = np.array([[0.02, -0.03, -0.4], [0.1, 0.05, -0.45]])
    at = [a for p in poses for a in ("--pose", *map(str, p))]
    code, out, err = run(capsys, "predict", "--robot", robot, "--estimator", "ann", "--ann", tmp_path / "ann.pt", *at)
    assert code == 0, err
    code, out, err = run(
        capsys, "predict", "--robot", robot, "--estimator", "ann", "--ann", tmp_path / "ann.pt", *at, "--json", "-"
    )
    doc = json.loads(out)
    est = load_ann(tmp_path / "ann.pt")
    m = load_robot(robot).manipulator
    want = p_bar_f(est, poses, nominal_icn(m, poses), doc["cicn"])
    assert doc["estimator"] == "ann" and np.allclose([r["p_f"] for r in doc["poses"]], want, rtol=1e-12, atol=0)
    code, _, err = run(capsys, "predict", "--robot", robot, "--estimator", "ann", *at)  # the shipped ANN: the paper's
    assert code == 2 and "pass --ann FILE.pt" in err and len(err.strip().splitlines()) == 1
    code, _, err = run(capsys, "predict", "--robot", robot, "--ann", tmp_path / "ann.pt", *at)
    assert code == 2 and "needs --estimator ann" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("method", ["count", "gaussian", "subset", "torch"])
def test_evaluate_every_method_names_z(robot, capsys, method):
    how = ["--method", method] if method != "torch" else ["--backend", "torch"]
    samples = [] if method == "subset" else ["--samples", 2000]  # subset simulation draws its own robots
    code, out, err = run(capsys, "evaluate", "--robot", robot, "--pose", 0.1, 0.0, -0.6, *how, *samples, "--json")
    assert code in (0, 3), err  # subset simulation may stop at its budget with no failure seen (exit 3, said)
    row = json.loads(out)["poses"][0]
    assert row["z"] == -0.6 and "alpha" not in row and abs(row["icn"] - ref_icn([[0.1, 0.0, -0.6]])[0]) < 1e-7


def test_check_path_tolerances_and_retime_take_a_delta_plan(robot, tmp_path, capsys):
    plan = tmp_path / "plan.json"
    start, goal = (0.3, 0.0, -0.2), (-0.15, -0.3, -0.2)
    assert run(capsys, "plan", "--robot", robot, "--start", *start, "--goal", *goal, "--json", plan)[0] == 0
    code, out, err = run(capsys, "check-path", "--robot", robot, "--path", plan, "--threshold", "reliable")
    assert code == 0 and "reliable" in out and "yes" in out, err
    code, out, err = run(capsys, "tolerances", "--robot", robot, "--path", plan, "--max-p-f-path", 0.01, "--json")
    assert code == 0, err
    limits = tmp_path / "timed.toml"
    limits.write_text(ROBOT.replace("[failure]", "[limits]\njoint_speed = 3.0\njoint_acceleration = 30.0\n[failure]"))
    code, _, err = run(capsys, "retime", "--robot", robot, plan, "--trajectory", tmp_path / "none.csv")
    assert code == 2 and "no [limits] table" in err and len(err.strip().splitlines()) == 1
    csv = tmp_path / "timed.csv"
    code, _, err = run(capsys, "retime", "--robot", limits, plan, "--trajectory", csv)
    assert code == 0, err
    header = csv.read_text().splitlines()[0].split(",")
    assert header[:8] == ["t_s", "s_m", "x_m", "y_m", "z_m", "theta_1_rad", "theta_2_rad", "theta_3_rad"]


def test_graph_defaults_and_layer_messages_fit_a_length(robot):
    from rmp.cli.warmup import load_kernels
    from rmp.errors import InvalidParameter
    from rmp.io.assets import estimator_for
    from rmp.planning.graph import GraphSettings
    from rmp.planning.run import default_graph_settings

    r = load_robot(robot)
    s = default_graph_settings(r.manipulator)
    assert (s.spacing, s.turn_spacing, s.turn_alpha_step, s.turn_margin) == (0.005, 0.015, 0.015, 0.0)
    for bad in ({"turn_alpha_step": 0.2}, {"turn_margin": 2.0}):
        with pytest.raises(InvalidParameter, match=r"m for z\), got (0\.2|2)$"):
            GraphSettings(**bad)
    assert load_kernels(r.manipulator, estimator_for(r, "first-order")) >= 0  # at a pose inside the workspace
