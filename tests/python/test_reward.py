"""Tests of marl_ik_cpp.Reward, the global reward of section II B:
r = 0 inside the target radius, else -ceil((d - radius) / quantum).
Mirrors the reward part of tests/cpp/test_solver.cpp."""

from __future__ import annotations

import math

import pytest

import marl_ik_cpp as mik


@pytest.fixture()
def reward() -> mik.Reward:
    return mik.Reward(target_radius=0.008, quantum=0.001)


@pytest.mark.parametrize("distance", [0.0, 0.001, 0.005, 0.0079999, 0.008])
def test_reward_is_zero_inside_the_target_radius_boundary_included(reward: mik.Reward, distance: float) -> None:
    assert reward(distance) == 0.0


@pytest.mark.parametrize("distance", [0.0080001, 0.0085, 0.0089])
def test_reward_is_minus_one_just_outside_the_target_radius(reward: mik.Reward, distance: float) -> None:
    assert reward(distance) == -1.0


@pytest.mark.parametrize(
    ("distance", "expected"),
    [
        (0.0125, -5.0),   # (0.0125 - 0.008) / 0.001 = 4.5 -> -5
        (0.1005, -93.0),  # 92.5 -> -93
        (0.0093, -2.0),   # 1.3 -> -2
        (0.5, -492.0),    # 492 exactly -> -492
        (1.33, -1322.0),
    ],
)
def test_reward_grows_by_one_level_per_quantum(reward: mik.Reward, distance: float, expected: float) -> None:
    assert reward(distance) == expected
    assert reward(distance) == -math.ceil((distance - 0.008) / 0.001)


def test_reward_with_another_radius_and_quantum() -> None:
    # (0.075 - 0.05) / 0.01 = 2.5 -> -3
    assert mik.Reward(target_radius=0.05, quantum=0.01)(0.075) == -3.0
    assert mik.Reward(target_radius=0.05, quantum=0.01)(0.05) == 0.0


def test_reward_is_non_increasing_in_distance(reward: mik.Reward) -> None:
    values = [reward(0.0005 * i) for i in range(400)]
    assert all(a >= b for a, b in zip(values, values[1:]))
    assert max(values) == 0.0


def test_reward_defaults_match_the_paper() -> None:
    default = mik.Reward()
    assert default.target_radius == 0.008
    assert default.quantum == 0.001
    assert default(0.0125) == -5.0


def test_reward_returns_a_float(reward: mik.Reward) -> None:
    assert isinstance(reward(0.02), float)
    assert isinstance(reward(0.0), float)


def test_reward_arguments_are_keyword_only() -> None:
    with pytest.raises(TypeError):
        mik.Reward(0.008, 0.001)  # type: ignore[call-arg]


def test_reward_fields_are_read_only(reward: mik.Reward) -> None:
    with pytest.raises(AttributeError):
        reward.target_radius = 0.1  # type: ignore[misc]
