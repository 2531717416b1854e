"""The failure and conditioning map of the paper's 3RRR.

Loads the robot's map (`rmp.failure_map`: shipped for the paper robot, built once and cached for another), prints
per alpha slice its workspace, ICN range, the share of the workspace with P_bar_F > 1 % and the Reliable CICN, and
plots each slice to a PNG (`rmp.plot_maps`) in --out/failure_map.

    .venv/bin/python examples/failure_map.py [--robot FILE.toml] [--out out/examples]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import rmp


def main(argv: list[str] | None = None) -> None:
    """Parse the options, load the map, print one line per alpha and write the PNGs."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", type=Path, help="robot TOML file (default: the paper's 3RRR, whose map is shipped)")
    ap.add_argument("--quick", action="store_true", help="accepted like every example's; the map is read, not computed")
    ap.add_argument("--out", type=Path, default=Path("out/examples"), help="output folder (created)")
    a = ap.parse_args(argv)

    robot = rmp.load_robot(a.robot)
    fmap = rmp.failure_map(robot)
    p_f = fmap.p_f()  # (n_alpha, M) P_bar_F, eq. (6)
    print(
        f"{robot.name}: map of {fmap.xy.shape[0]:,} lattice nodes (r_s = {1000 * fmap.resolution:g} mm), "
        f"CICN {fmap.cicn:g}"
    )
    for k, alpha in enumerate(fmap.alphas):
        ws = fmap.in_workspace[k]
        icn = fmap.icn[k, ws]
        risky = float(np.mean(p_f[k, ws] > 0.01))
        print(
            f"alpha {math.degrees(alpha):+5.1f} deg: {int(ws.sum()):5d} nodes in the workspace, "
            f"ICN {icn.min():.4f}..{icn.max():.4f}, P_F > 1 % on {100 * risky:.1f} %, "
            f"Reliable CICN {rmp.reliable_cicn(robot, alpha=float(alpha)):.4f}"
        )

    for path in rmp.plot_maps(fmap, a.out / "failure_map"):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
