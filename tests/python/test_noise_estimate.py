"""Measuring the sensor noise (``estimate_sensor_noise``, issue 18 item 1): repeated observations
of one pose of an arm whose noise is known (NoisyArm) give an interval that covers it, and a
config built from it solves honestly."""

from __future__ import annotations

import numpy as np
import pytest

import marl_ik_cpp as mik
from marl_ik_cpp.experiment.noise import NoisyArm
from marl_ik_cpp.targets import random_reachable


@pytest.fixture(scope="module")
def baxter() -> mik.Robot:
    return mik.Robot.baxter_left_arm()


def test_the_interval_covers_the_true_sigma_on_nearly_every_draw(baxter) -> None:
    covered = 0
    for seed in range(20):
        e = mik.estimate_sensor_noise(NoisyArm(baxter, 5e-4, seed=seed).robot)
        assert (e.observations, e.lost, e.outliers, e.dims, e.confidence) == (30, 0, 0, 3, 0.95)
        assert e.sigma_low < e.sigma < e.sigma_high
        covered += e.sigma_low <= 5e-4 <= e.sigma_high
    assert covered >= 17  # a 95 % interval: 19 of 20 on average; 16 or fewer has probability 1.6 %


def test_a_planar_arm_pools_its_two_measured_coordinates_at_a_given_pose() -> None:
    planar = mik.Robot.planar(n_joints=6, length=1.0)
    arm = NoisyArm(planar, 1e-3, seed=4)
    q = np.full(6, 0.3)
    e = mik.estimate_sensor_noise(arm.robot, q, n=200)
    assert e.dims == 2 and arm.calls == 200
    assert e.sigma == pytest.approx(1e-3, rel=0.1)
    assert np.linalg.norm(e.mean[:2] - planar.fk(q)[:2]) < 3e-4


def test_glitches_are_dropped_as_outliers_and_nans_counted_as_lost(baxter) -> None:
    arm = NoisyArm(baxter, 1e-4, seed=3, glitch=0.1)
    e = mik.estimate_sensor_noise(arm.robot, n=200)
    assert e.lost > 0 and e.outliers > 0 and e.observations + e.outliers + e.lost == 200
    assert e.lost == arm.lost
    assert e.sigma_low <= 1e-4 <= e.sigma_high


def test_an_exact_arm_measures_no_noise(baxter) -> None:
    e = mik.estimate_sensor_noise(baxter, n=4)
    assert (e.sigma, e.sigma_low, e.sigma_high, e.observations) == (0.0, 0.0, 0.0, 4)
    assert "NoiseEstimate(sigma=0" in repr(e)


def test_a_config_with_the_estimated_noise_solves_without_a_false_reached(baxter) -> None:
    arm = NoisyArm(baxter, 5e-4, seed=8)
    sigma = mik.estimate_sensor_noise(arm.robot).sigma
    config = mik.SolverConfig.for_robot(arm.robot).replace(target_radius=1e-3, sensor_noise=sigma)
    solver = mik.Solver(arm.robot, config)
    for i, t in enumerate(random_reachable(baxter, 3, seed=5)):
        r = solver.solve(t, seed=i)
        assert r.observations_of_final >= 3 and (not r.reached or arm.true_error(r.q, t) <= 1e-3)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"n": 1}, "n must be >= 2"),
    ({"q": np.zeros(3)}, "q must have size 7, got 3"),
    ({"q": np.zeros((7, 1))}, "q must be 1-D"),
    ({"q": np.full(7, 9.0)}, r"q\[0\] must be within the limits"),
    ({"confidence": 1.5}, r"confidence must be in \(0, 1\)"),
])
def test_bad_arguments_raise_value_errors_naming_them(baxter, kwargs, message) -> None:
    with pytest.raises(ValueError, match=message):
        mik.estimate_sensor_noise(baxter, **kwargs)


def test_an_arm_that_loses_every_measurement_is_refused_naming_the_robot(baxter) -> None:
    lost = mik.Robot.from_function(lambda q: np.full(3, np.nan), baxter.lower, baxter.upper, rest=baxter.rest,
                                   reach=baxter.reach, origin=baxter.origin, name="blind")
    with pytest.raises(ValueError, match=r"robot 'blind': its fk gave 0 finite tip\(s\) in 10 observations"):
        mik.estimate_sensor_noise(lost, n=10)
