"""Golden runs: one small run per command, whose JSON is stored in tests/data/golden/ and compared.

``python -m tests.golden`` (from the repository root) writes the files; `tests/test_golden.py` reruns the
same commands and checks that every stored key has the same value (new keys may be added; times are
dropped): integers, booleans, strings and list lengths exactly, floats to a relative 1e-12 (another CPU's
libm and SIMD width round the last bits differently). The runs are small so that the check takes seconds.
"""

from __future__ import annotations

import contextlib
import io
import json
import sys
from pathlib import Path

from rmp.cli import main

GOLDEN = Path(__file__).resolve().parent / "data" / "golden"
TASK1 = ["--start", "-0.045", "0.215", "pi/6", "--goal", "0.14", "-0.18", "pi/6"]
TURN = ["--start", "0.148", "-0.0442", "-0.3119", "--goal", "-0.2465", "-0.0616", "0.4586"]
DROPPED = ("elapsed", "seconds", "time_s")

# name -> (argv, where the JSON goes: "stdout" or the --json file)
RUNS: dict[str, tuple[list[str], str]] = {
    "evaluate": (
        [
            "evaluate",
            "--pose",
            "-0.045",
            "0.215",
            "pi/6",
            "--pose",
            "0.1",
            "0",
            "0",
            "--samples",
            "3000",
            "--seed",
            "4",
            "--json",
        ],
        "stdout",
    ),
    "predict": (["predict", "--pose", "0.14", "-0.18", "pi/6", "--pose", "0", "0.1", "-pi/12", "--json"], "stdout"),
    "reliable_cicn": (["reliable-cicn", "--json"], "stdout"),
    "reliable_cicn_alpha": (["reliable-cicn", "--alpha", "pi/6", "--json"], "stdout"),
    "plan_graph": (["plan", *TASK1, "--json", "{out}"], "file"),
    "plan_ga": (["plan", *TASK1, "--planner", "ga", "--generations", "400", "--seed", "3", "--json", "{out}"], "file"),
    "plan_turning": (["plan", *TURN, "--json", "{out}"], "file"),
    "check_path": (["check-path", "--path", "{plan_graph}", "--samples", "4000", "--json"], "stdout"),
}


def strip_times(obj):
    """The object without keys that hold wall-clock times."""
    if isinstance(obj, dict):
        return {k: strip_times(v) for k, v in obj.items() if not any(d in k for d in DROPPED)}
    if isinstance(obj, list):
        return [strip_times(v) for v in obj]
    return obj


def run(name: str, folder: Path) -> dict:
    """Run one golden command into `folder`; its JSON object (times dropped)."""
    argv, where = RUNS[name]
    out = folder / f"{name}.json"
    argv = [a.replace("{out}", str(out)).replace("{plan_graph}", str(folder / "plan_graph.json")) for a in argv]
    if name == "check_path" and not (folder / "plan_graph.json").exists():
        run("plan_graph", folder)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(argv)
    if code != 0:
        raise RuntimeError(f"golden run {name} exited {code}")
    text = buf.getvalue() if where == "stdout" else out.read_text()
    return strip_times(json.loads(text))


if __name__ == "__main__":
    import tempfile

    GOLDEN.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as d:
        for name in RUNS:
            obj = run(name, Path(d))
            (GOLDEN / f"{name}.json").write_text(json.dumps(obj, indent=1, sort_keys=True) + "\n")
            print(f"wrote {GOLDEN / name}.json", file=sys.stderr)
