"""The ``rmp`` commands: each one's module and its one-line help.

`rmp --help` lists them from this table alone, and `rmp CMD` imports only CMD's module, so the command starts
without importing what the other commands need (the planners, matplotlib, torch).
"""

from __future__ import annotations

COMMANDS: dict[str, tuple[str, str]] = {  # name -> (module under rmp.cli that registers it, one-line help)
    "evaluate": ("evaluate", "Monte Carlo failure probabilities of given poses"),
    "maps": ("maps", "failure and conditioning maps"),
    "reliable-cicn": ("estimates", "the Reliable CICN computed from the map (eq. 7)"),
    "predict": ("estimates", "P_bar_F by eq. 6 and eq. 7 from an estimator"),
    "train": ("assets_cmd", "train the paper's ANN metamodel and compare estimators"),
    "build-assets": ("assets_cmd", "rebuild assets/ (map, ANN, metrics) from their seeds"),
    "plan": ("plan", "plan a reliable or unreliable motion (headless)"),
    "check-path": ("check_path", "reliability along a whole path (nominal ICN, P_F, Monte Carlo P_F(path))"),
    "retime": ("retime", "a time-optimal trajectory along a plan's path under the robot's [limits] (TOPP-RA)"),
    "reproduce": ("reproduce", "both paper tasks x both strategies over K seeds, Monte Carlo-verified report"),
    "tolerances": (
        "tolerances",
        "how tight must the robot be for this motion: the largest common factor on every sigma that keeps "
        "P_F(path) <= EPS",
    ),
    "cache": (
        "cache_cmd",
        "what rmp keeps in its cache folder (maps of robots built on first use, the graph planner's fields): "
        "size and count per folder; --clear removes them",
    ),
    "app": ("app", "the browser app (viser) on the shipped assets: http://127.0.0.1:8080"),
}


def help_of(name: str) -> str:
    """The one-line help of command `name`."""
    return COMMANDS[name][1]
