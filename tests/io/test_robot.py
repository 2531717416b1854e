"""Robot files: round trip, the paper robot bit for bit, other geometries and joint errors against
independent references, the per-robot map cache, mismatches and bad files."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from rmp.arch.rrr3.kernels import icn_samples_robots, nominal_icn
from rmp.arch.rrr3.model import PAPER, Manipulator, icn, in_workspace
from rmp.arch.rrr3.uncertainty import Uncertainty, sample_robots
from rmp.cli import main
from rmp.errors import AssetError, InvalidParameter
from rmp.io.assets import PAPER_HASH, estimator_for, map_for
from rmp.io.robot import PAPER_ROBOT, Robot, load_robot, robot_from_dict
from rmp.reliability.monte_carlo import monte_carlo

ROOT = Path(__file__).resolve().parents[2]
PAPER_TOML = ROOT / "assets" / "robots" / "paper.toml"
OTHER = """name = "wide 3RRR"
[geometry]
base_radius = 0.30
platform_radius = 0.07
l1 = [0.20, 0.21, 0.20]
l2 = 0.25
[uncertainty]
sigma_l1 = 0.0005
sigma_l2 = 0.0004
sigma_base_joint = 0.0003
sigma_platform_joint = 0.0002
[failure]
cicn = 0.08
"""


def test_shipped_paper_file_is_the_default_robot():
    r = load_robot(PAPER_TOML)
    assert r == PAPER_ROBOT and r.manipulator == PAPER and r.hash == PAPER_HASH
    assert r.manipulator.gamma == PAPER.gamma  # 210 deg is exactly 7 pi / 6, bit for bit


def test_round_trip_keeps_every_value(tmp_path):
    f = tmp_path / "wide.toml"
    f.write_text(OTHER)
    r = load_robot(f)
    assert r.manipulator.l1 == (0.20, 0.21, 0.20) and r.uncertainty.sigma_base_joint == 0.0003 and r.cicn == 0.08
    g = tmp_path / "again.toml"
    g.write_text(r.to_toml())
    r2 = load_robot(g)
    assert r2 == r and r2.hash == r.hash and r2.name == "wide 3RRR"
    assert r.hash != PAPER_ROBOT.hash


@pytest.mark.parametrize(
    "args",
    [
        ["evaluate", "--pose", "-0.045", "0.215", "pi/6", "--pose", "0.1", "0", "0", "--samples", "3000", "--json"],
        ["predict", "--pose", "0.14", "-0.18", "pi/6", "--json"],
        ["reliable-cicn", "--alpha", "pi/6", "--json"],
        ["plan", "--start", "0.21", "-0.035", "pi/6", "--goal", "0.14", "-0.18", "pi/6", "--json", "{out}"],
        [
            "plan",
            "--planner",
            "ga",
            "--generations",
            "300",
            "--start",
            "0.21",
            "-0.035",
            "pi/6",
            "--goal",
            "0.14",
            "-0.18",
            "pi/6",
            "--json",
            "{out}",
        ],
    ],
)
@pytest.mark.slow
def test_paper_robot_file_gives_todays_outputs_bit_for_bit(args, tmp_path, capsys):
    def run(extra, name):
        out = tmp_path / name
        a = [x.replace("{out}", str(out)) for x in args] + extra
        assert main(a) == 0
        text = out.read_text() if "{out}" in args else capsys.readouterr().out
        obj = json.loads(text)
        obj.pop("elapsed_s", None)
        return obj

    capsys.readouterr()
    default = run([], "a.json")
    with_file = run(["--robot", str(PAPER_TOML)], "b.json")
    assert with_file == default and default["robot"] == {"name": "paper 3RRR", "hash": PAPER_HASH}


def _reference_icn(m: Manipulator, pose, d_a=np.zeros((3, 2)), d_c=np.zeros((3, 2)), l1=None, l2=None) -> float:
    """Eqs. (18)-(26) written out with numpy for arbitrary joint positions (the test's own model)."""
    x, y, a = pose
    l1 = np.asarray(m.l1 if l1 is None else l1)
    l2 = np.asarray(m.l2 if l2 is None else l2)
    rows = []
    for i in range(3):
        g = m.gamma[i]
        radial = np.array([math.cos(a + g), math.sin(a + g)])
        tangential = np.array([-math.sin(a + g), math.cos(a + g)])
        lever = m.h * radial + d_c[i, 0] * radial + d_c[i, 1] * tangential  # C_i - X
        C = np.array([x, y]) + lever
        A = m.a * np.array([math.cos(g), math.sin(g)]) + d_a[i]
        d = C - A
        r = np.linalg.norm(d)
        if not abs(l1[i] - l2[i]) <= r <= l1[i] + l2[i]:
            return 0.0
        # eq. (18) as cos(theta - phi) = -e1 / sqrt(e2^2 + e3^2), phi = atan2(e3, e2); "-" mode: theta = phi + psi
        e1, e2, e3 = r**2 + l1[i] ** 2 - l2[i] ** 2, -2 * l1[i] * d[0], -2 * l1[i] * d[1]
        psi = math.acos(np.clip(-e1 / math.hypot(e2, e3), -1, 1))
        phi = math.atan2(e3, e2)
        theta = phi + psi if m.modes[i] == -1 else phi - psi
        B = A + l1[i] * np.array([math.cos(theta), math.sin(theta)])
        w = C - B
        rows.append([w[0], w[1], (lever[0] * w[1] - lever[1] * w[0]) / m.lc])
    s = np.linalg.svd(np.array(rows), compute_uv=False)
    return float(s[-1] / s[0])


def test_second_geometry_matches_the_reference_model(tmp_path):
    f = tmp_path / "wide.toml"
    f.write_text(OTHER)
    m = load_robot(f).manipulator
    rng = np.random.default_rng(4)
    p = np.column_stack([rng.uniform(-0.25, 0.25, (3000, 2)), rng.uniform(-0.5, 0.5, 3000)])
    p = p[in_workspace(m, p)][:200]
    fast = nominal_icn(m, p)
    np.testing.assert_allclose(fast, icn(m, p), atol=1e-10)  # the project's SVD model
    ref = np.array([_reference_icn(m, q) for q in p])  # and the test's own
    np.testing.assert_allclose(fast, ref, atol=1e-9)


def test_joint_errors_match_a_brute_force_sampled_model():
    u = Uncertainty(sigma_base_joint=0.0008, sigma_platform_joint=0.0006)
    poses = np.array([[-0.045, 0.215, math.pi / 6], [0.02, 0.05, 0.1], [0.14, -0.15, -0.2]])
    smp = sample_robots(PAPER, u, 300, seed=9)
    fast = icn_samples_robots(PAPER, poses, smp)
    for k, pose in enumerate(poses):
        ref = [_reference_icn(PAPER, pose, smp.d_a[j], smp.d_c[j], smp.l1[j], smp.l2[j]) for j in range(300)]
        np.testing.assert_allclose(fast[k], ref, atol=1e-9)
    # the link columns are the same draw as without joint errors, so those results do not move
    plain = sample_robots(PAPER, Uncertainty(), 300, seed=9)
    np.testing.assert_array_equal(plain.l1, smp.l1)
    assert plain.d_a is None
    # and joint errors widen the ICN spread
    a = monte_carlo(PAPER_ROBOT, poses, samples=20_000)
    b = monte_carlo(Robot(uncertainty=u), poses, samples=20_000)
    assert (b.icn_std > a.icn_std * 1.2).all()


def test_first_order_estimator_follows_monte_carlo_with_joint_errors():
    u = Uncertainty(sigma_base_joint=0.0004, sigma_platform_joint=0.0004)
    rng = np.random.default_rng(1)
    p = np.column_stack([rng.uniform(-0.2, 0.2, (4000, 2)), np.full(4000, math.pi / 6)])
    v = nominal_icn(PAPER, p)
    p = p[(v > 0.1) & (v < 0.13)][:150]
    est = estimator_for(Robot(uncertainty=u))
    mc = monte_carlo(Robot(uncertainty=u), p, samples=20_000).p_f_count
    fo = est.p_f(p)
    assert np.abs(mc - fo).mean() < 0.003 and mc.mean() > 0.02  # it is not a trivial case


@pytest.mark.slow
def test_map_is_built_on_first_use_cached_and_checked(tmp_path, monkeypatch):
    monkeypatch.setenv("RMP_CACHE", str(tmp_path / "cache"))
    f = tmp_path / "wide.toml"
    f.write_text(OTHER)
    robot = load_robot(f)
    calls = []
    fmap = map_for(robot, progress=lambda d, t: calls.append((d, t)))  # miss: built
    assert calls and calls[-1][0] == calls[-1][1]
    assert fmap.meta["robot"]["hash"] == robot.hash and fmap.cicn == 0.08
    cached = tmp_path / "cache" / "maps" / f"{robot.hash}.npz"
    assert cached.is_file()
    again = map_for(robot, progress=lambda d, t: calls.append("rebuilt"))  # hit: loaded
    assert "rebuilt" not in calls
    np.testing.assert_array_equal(again.p_f_count, fmap.p_f_count)
    with pytest.raises(AssetError, match="wide 3RRR"):  # a map belongs to one robot
        map_for(PAPER_ROBOT, path=cached)
    with pytest.raises(AssetError, match="ANN .* trained for paper 3RRR"):
        estimator_for(robot, "ann")


def test_mismatched_map_is_one_line_exit_2(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("RMP_CACHE", str(tmp_path / "cache"))
    f = tmp_path / "other_cicn.toml"
    f.write_text("[failure]\ncicn = 0.12\n")
    assert main(["reliable-cicn", "--robot", str(f), "--map", str(ROOT / "assets" / "paper_map.npz")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "CICN 0.1" in err[0]


@pytest.mark.parametrize(
    "text, msg",
    [
        ("colour = 3\n", "unknown key 'colour'"),
        ("[geometry]\nradius = 0.3\n", "unknown key 'radius' in [geometry]"),
        ("[geometry]\nl1 = 'long'\n", "[geometry] l1 must be a number"),
        ("[geometry]\nl2 = [0.2, 0.3]\n", "[geometry] l2 must be a number or three"),
        ("[geometry]\nbase_radius = -0.2\n", "[geometry] base_radius must be > 0"),
        ("[geometry]\nl1 = 0\n", "[geometry] l1 must be > 0"),
        ("[geometry]\nmodes = [1, 0, -1]\n", "[geometry] modes"),
        ("[uncertainty]\nsigma_l1 = -0.001\n", "[uncertainty] sigma_l1 must be >= 0"),
        ("[uncertainty]\nsigma_platform_joint = -1e-4\n", "[uncertainty] sigma_platform_joint must be >= 0"),
        ("[failure]\ncicn = 1.5\n", "[failure] cicn must lie in (0, 1)"),
        ("[geometry]\nl1 = 0.01\nl2 = 0.012\n", "empty workspace"),
        ("name = [1]\n", "name must be a non-empty string"),
        ("[geometry\n", "not valid TOML"),
    ],
)
def test_bad_robot_files_name_the_key(tmp_path, capsys, text, msg):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(InvalidParameter, match=None) as exc:
        load_robot(f)
    assert msg in str(exc.value)
    assert main(["evaluate", "--pose", "0", "0", "0", "--robot", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and msg in err[0]
    assert main(["evaluate", "--pose", "0", "0", "0", "--robot", str(tmp_path / "missing.toml")]) == 2
    assert "robot file not found" in capsys.readouterr().err


def test_robot_from_dict_defaults_every_key():
    assert robot_from_dict({}) == PAPER_ROBOT


@pytest.mark.parametrize(
    "file, text, name",
    [
        ("my_rpr.toml", 'architecture = "3RPR"\n', "my_rpr"),
        ("wide.toml", "[geometry]\nbase_radius = 0.3\n", "wide"),
        ("same as paper.toml", "[failure]\ncicn = 0.1\n", "same as paper"),  # the paper's values, its own file
        ("named.toml", 'name = "kept"\narchitecture = "3RPR"\n', "kept"),
    ],
)
def test_a_robot_without_a_name_is_named_after_its_file(tmp_path, capsys, file, text, name):
    (tmp_path / file).write_text(text)
    robot = load_robot(tmp_path / file)
    assert robot.name == name and robot.to_dict()["name"] == name
    assert (
        main(["evaluate", "--robot", str(tmp_path / file), "--pose", "0", "0", "0", "--samples", "10", "--json"]) == 0
    )
    assert json.loads(capsys.readouterr().out)["robot"]["name"] == name


def test_a_robot_table_without_a_name_is_never_called_the_paper_robot():
    assert robot_from_dict({}).name == "paper 3RRR"  # the paper's values
    assert robot_from_dict({"architecture": "3RPR"}).name == "unnamed 3RPR"
    assert robot_from_dict({"failure": {"cicn": 0.2}}).name == "unnamed 3RRR"
    assert robot_from_dict({"architecture": "3RPR"}, default_name="mine").name == "mine"
    with pytest.raises(InvalidParameter, match="name must be a non-empty string"):
        robot_from_dict({"name": "  "})


@pytest.mark.parametrize(
    "text, msg",
    [
        ('[geometry]\nl1 = 0.2\narchitecture = "3RPR"\n', "architecture is inside [geometry]"),
        ('[failure]\ncicn = 0.1\nname = "mine"\n', "name is inside [failure]"),
        ('[collision]\nname = "x"\narchitecture = "3RPR"\n', "architecture and name are inside [collision]"),
    ],
)
def test_top_level_keys_written_after_a_table_are_named_as_such(tmp_path, text, msg):
    (tmp_path / "late.toml").write_text(text)
    with pytest.raises(InvalidParameter) as exc:
        load_robot(tmp_path / "late.toml")
    assert msg in str(exc.value) and "before the first table" in str(exc.value)
    assert "known:" not in str(exc.value)  # not the other architecture's key list


@pytest.mark.parametrize(
    "table, key, value, msg",
    [
        ("geometry", "l1", 1e308, "[geometry] l1 = 1e+308 m is too large"),
        ("geometry", "l2", [0.2, 0.2, 1e200], "[geometry] l2 = 1e+200 m is too large"),
        ("geometry", "platform_radius", 1e-9, "[geometry] platform_radius = 1e-09 m is too small"),
        ("geometry", "gamma_deg", [90.0, 330.0, -1e20], "[geometry] gamma_deg = -1e+20 deg is too large"),
        ("uncertainty", "sigma_platform_joint", 1e300, "[uncertainty] sigma_platform_joint = 1e+300 m"),
    ],
)
def test_absurd_magnitudes_are_refused_naming_the_key(table, key, value, msg):
    with pytest.raises(InvalidParameter) as exc:
        robot_from_dict({table: {key: value}}, "r.toml")
    assert str(exc.value).startswith("r.toml: ") and msg in str(exc.value), str(exc.value)
    assert "nan" not in str(exc.value).lower()


def test_the_largest_and_smallest_lengths_still_read():
    assert robot_from_dict({"uncertainty": {"sigma_l1": 100.0}}).uncertainty.sigma_l1 == (100.0,) * 3
    assert robot_from_dict({"geometry": {"gamma_deg": [450.0, 330.0, 210.0]}}).manipulator.gamma[0] == pytest.approx(
        math.radians(450.0)
    )
