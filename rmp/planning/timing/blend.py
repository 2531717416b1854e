"""Corners of a polyline: stop at each (the exact path, the default), or blend it by a circular arc that is kept
only where the blended path passes the plan's check.

A polyline's corner has no finite joint acceleration at a non-zero speed, so the exact path stops there. A blend
replaces the corner by the arc of radius r (in the scaled space u = w * pose, so r is in metres of M-length)
tangent to both segments at distance d = r tan(phi / 2) from the corner (phi: the angle the direction turns by),
d at most half of either segment (r lowered to fit). The arc is a new path: it is checked as the plan was
(`PathRules`: nominal ICN above the plan's threshold, P_bar_F <= EPS, clearance from the obstacles, by
`rmp.paths.check.check_path_of` on the arc as a fine polyline), and the corner keeps its stop where it fails.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from rmp.arch import Geometry
from rmp.collision.obstacles import Obstacles
from rmp.maps.thresholds import Threshold
from rmp.paths.check import PathReport, check_path_of
from rmp.planning.timing.path import Piece, PosePath, line
from rmp.reliability.constants import DEFAULT_LINK_RADIUS

MIN_TURN = 1e-9  # [rad] a corner that turns less than this needs no blend (the path goes straight on)


@dataclass(frozen=True)
class PathRules:
    """The check a blended path must pass: a plan's own (`rmp.paths.check.check_path_of`, no Monte Carlo).

    Attributes:
        estimator: the P_bar_F estimator; cicn: the robot's CICN; threshold: the ICN threshold (over alpha);
        threshold_name: its name in messages; max_p_f: EPS; obstacles: kept clear of (None: none);
        link_radius: the collision model's capsule radius [m].
    """

    estimator: Any
    cicn: float
    threshold: Threshold
    threshold_name: str
    max_p_f: float
    obstacles: Obstacles | None = None
    link_radius: float = DEFAULT_LINK_RADIUS

    def check(self, m: Geometry, waypoints: np.ndarray) -> PathReport:
        """The whole-path check of a polyline (n, 3) under these rules."""
        return check_path_of(
            m,
            waypoints,
            self.estimator,
            cicn=self.cicn,
            threshold=self.threshold,
            threshold_name=self.threshold_name,
            max_p_f=self.max_p_f,
            n_samples=None,
            obstacles=self.obstacles,
            link_radius=self.link_radius,
        )


@dataclass(frozen=True)
class Corner:
    """What became of one interior waypoint: "stop" or "blend" (with the arc's radius [m]), and why."""

    k: int
    pose: tuple[float, float, float]
    how: str
    radius_m: float = 0.0
    why: str = ""

    def to_dict(self) -> dict:
        return {"k": self.k, "pose": list(self.pose), "how": self.how, "radius_m": self.radius_m, "why": self.why}


def corner_arc(u0: np.ndarray, c: np.ndarray, u1: np.ndarray, radius: float) -> tuple[float, float, Piece] | None:
    """The blend of the corner c between segments u0 -> c and c -> u1 (scaled poses (3,)): (d, r, arc piece with
    s0 = 0), d the tangent distance from c and r the radius used; None where the path goes straight on."""
    a, b = c - u0, u1 - c
    la, lb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    ea, eb = a / la, b / lb
    phi = math.acos(float(np.clip(np.dot(ea, eb), -1.0, 1.0)))
    if phi < MIN_TURN or phi > math.pi - 1e-6:  # straight on, or a reversal (no arc is tangent to both)
        return None
    tan_half = math.tan(phi / 2)
    d = min(radius * tan_half, 0.5 * la, 0.5 * lb)
    r = d / tan_half
    bis = eb - ea
    centre = c + bis / np.linalg.norm(bis) * (r / math.cos(phi / 2))
    t1 = c - d * ea
    e1 = (t1 - centre) / r
    return d, r, Piece("arc", 0.0, r * phi, centre, e1, ea, r)


def _chain(parts: list[tuple[str, np.ndarray, np.ndarray, Piece | None]], w: np.ndarray) -> PosePath:
    """A `PosePath` from lines (u_from, u_to) and arcs, placed end to end."""
    pieces: list[Piece] = []
    s = 0.0
    for kind, ua, ub, arc in parts:
        if kind == "line":
            p = line(ua, ub, s)
            if p.length <= 0:
                continue
        else:
            assert arc is not None
            p = Piece("arc", s, arc.length, arc.a, arc.d, arc.e2, arc.radius)
        pieces.append(p)
        s += p.length
    return PosePath(tuple(pieces), w)


def blended_paths(
    m: Geometry, waypoints: np.ndarray, w: np.ndarray, radius: float, rules: PathRules | None
) -> tuple[list[PosePath], list[Corner]]:
    """The stop-to-stop paths of a polyline (n, 3) with each corner blended by an arc of `radius` [m] where that
    passes `rules` (None: every corner stops), and what became of each corner."""
    u = np.asarray(waypoints, float) * w
    keep = np.concatenate([[True], np.linalg.norm(np.diff(u, axis=0), axis=1) > 0])
    u, wp = u[keep], np.asarray(waypoints, float)[keep]
    corners: list[Corner] = []
    arcs: dict[int, tuple[float, Piece]] = {}
    for k in range(1, len(u) - 1):
        pose = (float(wp[k, 0]), float(wp[k, 1]), float(wp[k, 2]))
        if rules is None or radius <= 0:
            corners.append(Corner(k, pose, "stop", why="blending not asked for"))
            continue
        found = corner_arc(u[k - 1], u[k], u[k + 1], radius)
        if found is None:
            corners.append(Corner(k, pose, "stop", why="the path goes straight on or reverses here"))
            continue
        d, r, arc = found
        local = PosePath((Piece("arc", 0.0, arc.length, arc.a, arc.d, arc.e2, arc.radius),), w)
        rep = rules.check(m, local.polyline())
        if rep.feasible:
            arcs[k] = (d, arc)
            corners.append(Corner(k, pose, "blend", radius_m=r))
        else:
            corners.append(Corner(k, pose, "stop", why="the blend fails the check: " + "; ".join(rep.violations())))
    paths: list[PosePath] = []
    parts: list[tuple[str, np.ndarray, np.ndarray, Piece | None]] = []
    start = u[0]
    for k in range(1, len(u)):
        if k in arcs:
            d, arc = arcs[k]
            ea = (u[k] - u[k - 1]) / np.linalg.norm(u[k] - u[k - 1])
            eb = (u[k + 1] - u[k]) / np.linalg.norm(u[k + 1] - u[k])
            parts += [("line", start, u[k] - d * ea, None), ("arc", u[k], u[k], arc)]
            start = u[k] + d * eb
            continue
        parts.append(("line", start, u[k], None))
        paths.append(_chain(parts, w))
        parts, start = [], u[k]
    return paths, corners
