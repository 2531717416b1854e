"""The GA's first population (step 1 of Fig. 2): paths whose waypoints are uniform over the workspace, every
segment valid (hit-or-miss) and, among obstacles, clear of them (`rmp.collision.clearance.segment_collision`)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numba as nb
import numpy as np

from rmp.arch import Geometry, kernel_constants, metric_of, nominal_icn, reach_radius, segments_valid
from rmp.collision.clearance import packed, segment_collision
from rmp.collision.obstacles import Obstacles
from rmp.errors import InvalidTask


def initial_population(
    m: Geometry,
    start: np.ndarray,
    goal: np.ndarray,
    n: int,
    P: int,
    rng: np.random.Generator,
    clear: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
) -> np.ndarray:
    """Step 1 of Fig. 2: P paths (P, n + 2, 3) from start to goal whose n waypoints are uniform over the
    workspace, with every segment valid (hit-or-miss). Waypoint k has alpha0 + k / (n + 1) (alpha1 - alpha0):
    the start's alpha at constant alpha (the paper), a linear schedule for a turning task.

    With obstacles, `clear(a, b)` -> (N,) bool says which segments a -> b keep the mechanism clear of them: the
    paths start clear as well (a path that cannot continue clear within CLEAR_TRIES draws starts again; after
    CLEAR_ROUNDS such rounds the rest are drawn valid only, so that the GA still starts). A
    population that starts in collision everywhere has no clear individual to select, and its penalty (one count
    per colliding sample, as a point below the threshold) then only ranks collisions against each other."""
    radius = reach_radius(m)

    def uniform_points(k: int, alpha: float) -> np.ndarray:
        """k points uniform over the workspace at this alpha (rejection from the bounding disk)."""
        out = []
        have = 0
        while have < k:
            r = radius * np.sqrt(rng.random(4 * k + 16))
            phi = rng.random(4 * k + 16) * 2 * math.pi
            c = np.column_stack([r * np.cos(phi), r * np.sin(phi), np.full(len(r), alpha)])
            c = c[nominal_icn(m, c) > 0]
            out.append(c)
            have += len(c)
        return np.concatenate(out)[:k]

    wp = np.empty((P, n + 2, 3))
    wp[:, 0], wp[:, -1] = start, goal
    todo = np.arange(P)
    for round_ in range(10_000):
        if len(todo) == 0:
            break
        if clear is not None and round_ < CLEAR_ROUNDS:
            todo = _draw_clear(m, wp, todo, n, start, goal, uniform_points, clear)
            continue
        for k in range(1, n + 1):  # the paper's step 1 (and, after CLEAR_ROUNDS, the obstacles' fallback)
            need = todo.copy()
            for _ in range(1000):
                if len(need) == 0:
                    break
                cand = uniform_points(len(need), start[2] + (goal[2] - start[2]) * (k / (n + 1)))
                ok = segments_valid(m, wp[need, k - 1], cand)
                if k == n:
                    ok &= segments_valid(m, cand, wp[need, -1])
                wp[need[ok], k] = cand[ok]
                need = need[~ok]
            if len(need):
                break  # these could not continue; restart them below
        full = segments_valid(m, wp[todo, :-1].reshape(-1, 3), wp[todo, 1:].reshape(-1, 3)).reshape(len(todo), -1)
        todo = todo[~full.all(1)]
    if len(todo):
        raise InvalidTask("could not build an initial population of valid paths for this task")
    return wp


def _draw_clear(
    m: Geometry,
    wp: np.ndarray,
    todo: np.ndarray,
    n: int,
    start: np.ndarray,
    goal: np.ndarray,
    uniform_points: Callable[[int, float], np.ndarray],
    clear: Callable[[np.ndarray, np.ndarray], np.ndarray],
) -> np.ndarray:
    """One round of drawing the paths `todo` into wp, each waypoint valid and clear (up to CLEAR_TRIES draws): a
    path that cannot continue drops out of the round; the paths still to draw are returned."""
    active = todo.copy()
    for k in range(1, n + 1):
        need = active.copy()
        for _ in range(CLEAR_TRIES):
            if len(need) == 0:
                break
            cand = uniform_points(len(need), start[2] + (goal[2] - start[2]) * (k / (n + 1)))
            ok = segments_valid(m, wp[need, k - 1], cand)
            if k == n:
                ok &= segments_valid(m, cand, wp[need, -1])
            if ok.any():
                ok[ok] &= clear(wp[need[ok], k - 1], cand[ok])
            if k == n and ok.any():
                ok[ok] &= clear(cand[ok], wp[need[ok], -1])
            wp[need[ok], k] = cand[ok]
            need = need[~ok]
        active = np.setdiff1d(active, need)  # these start again next round
        if len(active) == 0:
            break
    return np.setdiff1d(todo, active)


CLEAR_TRIES = 40  # draws per waypoint of a path that must keep clear of the obstacles, before the path starts again
CLEAR_ROUNDS = 6  # rounds of such restarts, before the paths still to draw need only be valid (so the GA starts)


def _clear_segments(
    m: Geometry, obstacles: Obstacles, link_radius: float, step: float
) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """clear(a, b) -> (N,) bool for segments a -> b (N, 3): no point of the mechanism (capsules of `link_radius`)
    touches the obstacles (`rmp.collision.clearance.segment_collision`, dips between samples refined)."""
    kin, ob, m_diag = kernel_constants(m), packed(obstacles, link_radius), metric_of(m)

    def clear(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        out = np.empty(len(a), dtype=np.bool_)
        _segments_clear(np.ascontiguousarray(a, float), np.ascontiguousarray(b, float), step, m_diag, kin, ob, out)
        return out

    return clear


@nb.njit(cache=True)
def _segments_clear(a, b, step, m_diag, kin, ob, out):  # pragma: no cover - compiled
    for i in range(a.shape[0]):
        out[i] = segment_collision(a[i], b[i], step, m_diag, kin, ob) < 0.0
