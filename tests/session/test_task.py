"""rmp.session.task: the one task record."""

import dataclasses
import math

import pytest

from rmp.session.task import DEFAULT_ALPHA, Task


def test_one_alpha_sets_both_and_two_alphas_turn():
    t = Task(alpha=0.2)
    assert t.alpha_start == t.alpha_goal == 0.2 and not t.turns
    u = Task(alpha_start=0.1, alpha_goal=0.3)
    assert u.turns and u.endpoint_alpha("goal") == 0.3 and u.alpha == 0.1
    assert Task().alpha_start == DEFAULT_ALPHA


def test_frozen_hashable_and_replaceable():
    t = Task()
    with pytest.raises(dataclasses.FrozenInstanceError):
        t.seed = 3
    assert dataclasses.replace(t, seed=3).seed == 3 and t.seed == 0
    assert hash(t) == hash(Task()) and t == Task()


def test_endpoints_are_the_same_task_whatever_the_strategy():
    t = Task(start=(-0.045, 0.215), goal=(0.14, -0.18), alpha=math.pi / 6)
    same = dataclasses.replace(t, start=(-0.04500004, 0.215), strategy="unreliable", planner="ga", seed=9)
    assert same.endpoints() == t.endpoints()
    assert dataclasses.replace(t, goal=(0.1402, -0.18)).endpoints() != t.endpoints()
    assert {t.endpoints(), same.endpoints()} == {t.endpoints()}


def test_described_with_its_turn():
    t = Task(start=(0.0, 0.1), goal=(0.1, 0.0), alpha_start=0.0, alpha_goal=math.radians(20))
    assert t.describe() == "start (0.0, 100.0) mm → goal (100.0, 0.0) mm, α 0.0° → 20.0°"
