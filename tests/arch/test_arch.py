"""The architecture boundary (rmp.arch): registry, compiled interface, and a second architecture (the 3RPR,
registered by `register` alone) end to end."""

from __future__ import annotations

import ast
import math
import re
from pathlib import Path

import numba as nb
import numpy as np
import pytest

from rmp import arch
from rmp.arch import compiled
from rmp.errors import InvalidParameter

ROOT = Path(__file__).resolve().parents[2]
_ARCH_PACKAGES = sorted(p.name for p in (ROOT / "rmp" / "arch").iterdir() if (p / "__init__.py").exists())
A = math.pi / 6


def test_no_module_outside_the_boundary_imports_an_architecture():
    """Only rmp/arch (and the package's top-level re-exports of the shipped 3RRR) may name an architecture's
    modules: the library's other modules and app.py go through `rmp.arch`. (Benchmarks and tests may time or
    check the 3RRR's kernels directly.)"""
    offenders = []
    for path in sorted((ROOT / "rmp").rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if rel.startswith("rmp/arch/") or rel == "rmp/__init__.py":
            continue
        text = path.read_text()
        for node in ast.walk(ast.parse(text)):
            names = (
                [node.module or ""]
                if isinstance(node, ast.ImportFrom)
                else [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else []
            )
            if isinstance(node, ast.ImportFrom) and node.module == "rmp.arch":  # from rmp.arch import rrr3
                names += [f"rmp.arch.{a.name}" for a in node.names if a.name in _ARCH_PACKAGES]
            offenders += [
                f"{rel}: {n}" for n in names if n.startswith("rmp.arch.") and n.split(".")[2] in _ARCH_PACKAGES
            ]
        offenders += [f"{rel}: names {p}" for p in _ARCH_PACKAGES if f"rmp.arch.{p}" in text]  # importlib, strings
    app = ast.parse((ROOT / "app.py").read_text())
    offenders += [
        f"app.py: {n.module}"
        for n in ast.walk(app)
        if isinstance(n, ast.ImportFrom) and (n.module or "").startswith("rmp.arch.")
    ]
    assert offenders == []


def _parameter_names(name: str) -> set[str]:
    """The names that belong to one architecture: its geometry's fields, its robot-file keys and its uncertainty
    model's fields, less the names every architecture shares and one-letter names."""

    def own(a):
        m, u = a.default, a.default_uncertainty
        return (
            {f for f in m.to_dict()}
            | set(a.geometry_keys)
            | set(a.uncertainty_keys)
            | set(u.to_dict())
            | set(getattr(u, "__dataclass_fields__", {}))
        )

    everyone = [own(arch.architecture(n)) for n in arch.names()]
    shared = set.intersection(*everyone)
    return {p for p in own(arch.architecture(name)) - shared if len(p) > 1}


def _named_in(path: Path) -> set[str]:
    """Identifiers, attribute and argument names of a module, and the parameter-like words (with a digit or an
    underscore: l1, sigma_l2, base_joints) of its strings, docstrings too. Plain words ("failure modes", a plot's
    stroke colour keyword) are prose."""
    words = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Name):
            words.add(node.id)
        elif isinstance(node, ast.Attribute):
            words.add(node.attr)
        elif isinstance(node, ast.arg):
            words.add(node.arg)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            words |= {w for w in re.findall(r"[A-Za-z_][A-Za-z0-9_]*", node.value) if re.search(r"[0-9_]", w)}
    return words


def test_no_module_outside_an_architecture_names_its_parameters():
    """l1, l2, sigma_l1, modes, base_radius (3RRR), base_joints, stroke, characteristic_length (3RPR)...: only
    the architecture's own package (and tests) may name them; generic modules and app.py go through the record."""
    owners = {n: arch.architecture(n) for n in arch.names()}
    offenders = []
    for path in sorted([*(ROOT / "rmp").rglob("*.py"), ROOT / "app.py"]):
        rel = path.relative_to(ROOT).as_posix()
        words = _named_in(path)
        for n in owners:
            if rel.startswith("rmp/arch/") and rel.count("/") > 2:  # inside an architecture's package
                continue
            offenders += [f"{rel}: {w} ({n})" for w in sorted(words & _parameter_names(n))]
    assert _parameter_names("3RRR") >= {"l1", "l2", "sigma_l1", "sigma_l2", "modes", "base_radius"}
    assert _parameter_names("3RPR") >= {"base_joints", "stroke", "characteristic_length"}
    assert offenders == []


def test_registry_names_and_unknown_architecture():
    assert {"3RRR", "3RPR"} <= set(arch.names())
    rec = arch.architecture("3RRR")
    assert rec.name == "3RRR" and arch.symmetry(rec.default) == 3
    assert arch.symmetry(arch.architecture("3RPR").default) == 1  # a generic 3RPR has no symmetry
    assert arch.arch_of(rec.default) is rec
    with pytest.raises(InvalidParameter, match="unknown architecture '6RUS'"):
        arch.architecture("6RUS")
    with pytest.raises(InvalidParameter, match="no registered architecture has geometry type str"):
        arch.arch_of("not a geometry")


def test_compiled_stubs_refuse_python_calls():
    with pytest.raises(TypeError, match="only inside numba"):
        compiled.nominal_icn(None, None)


@nb.njit(cache=False)
def _icn_through_interface(kin, poses):  # pragma: no cover - compiled
    out = np.empty(poses.shape[0])
    t = compiled.new_scratch(kin)
    for i in range(poses.shape[0]):
        compiled.pose_terms(kin, poses[i, 0], poses[i, 1], poses[i, 2], t)
        out[i] = compiled.nominal_icn(kin, t)
    return out


@pytest.mark.slow
def test_compiled_interface_matches_the_reference_svd_icn():
    m = arch.architecture("3RRR").default
    rng = np.random.default_rng(3)
    poses = np.column_stack([rng.uniform(-0.25, 0.25, 400), rng.uniform(-0.25, 0.25, 400), rng.uniform(-A, A, 400)])
    got = _icn_through_interface(arch.kernel_constants(m), poses)
    np.testing.assert_allclose(got, arch.icn(m, poses), atol=1e-10)
    assert (got > 0).sum() > 100 and (got == 0).sum() > 10  # inside and outside both exercised


def test_robot_file_architecture_key(tmp_path):
    from rmp.io.robot import PAPER_ROBOT, load_robot

    f = tmp_path / "r.toml"
    f.write_text('architecture = "3RRR"\n')
    assert load_robot(f).hash == PAPER_ROBOT.hash  # naming the default changes nothing
    f.write_text('architecture = "6RUS"\n')
    with pytest.raises(InvalidParameter, match=r"r.toml: unknown architecture '6RUS' \(known: 3RRR, 3RPR"):
        load_robot(f)
    f.write_text("architecture = 3\n")
    with pytest.raises(InvalidParameter, match="architecture must be a string"):
        load_robot(f)


def test_robot_file_architecture_key_on_the_command_line(tmp_path, capsys):
    from rmp.cli import main

    f = tmp_path / "r.toml"
    f.write_text('architecture = "6RUS"\n')
    assert main(["evaluate", "--robot", str(f), "--pose", "0", "0", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown architecture '6RUS'" in err


_SECOND_SCRIPT = """
import json
import numpy as np
from rmp import arch
if REGISTER:  # the 3RPR enters only by `register`, as a new architecture's package would
    del arch._REGISTERED["3RPR"]
    assert "3RPR" not in arch.names()
    arch.register("3RPR", "rmp.arch.rpr3")
from rmp.reliability.first_order import FirstOrderEstimator
from rmp.paths.check import check_path_of
from rmp.planning.ga import GASettings, plan
from rmp.planning.graph import GraphSettings, plan_graph

m = arch.architecture("3RPR").default
assert arch.arch_of(m).name == "3RPR" and type(m).__name__ != "Manipulator"
start, goal = (-0.23, -0.05, 0.0), (-0.06, -0.12, 0.0)  # round the stroke notch: a detour
est = FirstOrderEstimator(m)
ga = plan(m, est, start, goal, reliable_cicn=0.105, settings=GASettings(max_generations=400), seed=4)
gr = plan_graph(m, est, start, goal, reliable_cicn=0.105, settings=GraphSettings(spacing=0.01))
u = arch.architecture("3RPR").default_uncertainty
rep = check_path_of(m, ga.waypoints, est, uncertainty=u, cicn=0.1, n_samples=2000, threshold=0.105)
rep_gr = check_path_of(m, gr.waypoints, est, uncertainty=u, cicn=0.1, n_samples=2000, threshold=0.105)
OUT = {"arch": arch.arch_of(m).name, "ga": ga.waypoints.tolist(), "cost": ga.cost.hex(),
       "graph": gr.waypoints.tolist(), "min_icn": rep.min_icn.hex(), "p_f_path": rep.mc.p_f_path.hex(),
       "feasible": [bool(rep.feasible), bool(rep_gr.feasible)],
       "straight_ok": bool(arch.path_valid(m, np.array([start, goal])))}
if __name__ == "__main__":
    print(json.dumps(OUT))
"""


@pytest.mark.slow
def test_a_second_architecture_plans_and_checks_through_the_boundary():
    """A registered architecture other than the 3RRR is enough for the GA (compiled loop), the graph planner, the
    first-order estimator and the whole-path check: the 3RPR, registered in a fresh process by `register` alone,
    plans a detour with both planners that passes the check, and its results equal bit for bit those of the
    package's own registration (in this process, cached kernels)."""
    import json
    import os
    import subprocess
    import sys

    r = subprocess.run(
        [sys.executable, "-c", "REGISTER = True\n" + _SECOND_SCRIPT],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        timeout=900,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    registered = json.loads(r.stdout.strip().splitlines()[-1])
    scope = {"__name__": "reference", "REGISTER": False}
    exec(_SECOND_SCRIPT, scope)
    ref = scope["OUT"]
    assert registered == ref
    assert ref["arch"] == "3RPR" and len(ref["ga"]) == 10 and float.fromhex(ref["min_icn"]) > 0.105
    assert ref["feasible"] == [True, True] and not ref["straight_ok"]  # both detour, and both pass
    assert len(ref["graph"]) > 2
