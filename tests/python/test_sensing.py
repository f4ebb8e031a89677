"""Sensor noise (issue 18): honest reached from noisy, glitching and drifting tip measurements.

The noise is the arm's: a real robot's fk wrapped with seeded Gaussian noise
(marl_ik_cpp.experiment.noise.NoisyArm); the solver is only told sensor_noise. "True"
errors are the noise-free fk of the returned pose.
"""

import numpy as np
import pytest

import marl_ik_cpp as mik
from marl_ik_cpp.experiment.noise import NoisyArm
from marl_ik_cpp.targets import random_reachable


@pytest.fixture(scope="module")
def baxter() -> mik.Robot:
    return mik.Robot.baxter_left_arm()


def _config(arm: mik.Robot, **fields) -> mik.SolverConfig:
    fields.setdefault("target_radius", 1e-3)
    return mik.SolverConfig.for_robot(arm).replace(**fields)


@pytest.mark.parametrize(("field", "value", "message"), [
    ("sensor_noise", -1e-3, "sensor_noise must be"),
    ("sensor_noise", float("nan"), "sensor_noise must be"),
    ("confidence", 0.5, "confidence must be"),
    ("confidence", 1.0, "confidence must be"),
    ("max_confirmations", 1, "max_confirmations must be"),
    ("drift_check", -1.0, "drift_check must be"),
])
def test_bad_sensing_fields_raise_value_errors_naming_the_field(field, value, message) -> None:
    with pytest.raises(ValueError, match=message):
        mik.SolverConfig().replace(**{field: value})


def test_sensing_defaults_are_exact_measurements() -> None:
    c = mik.SolverConfig()
    assert (c.sensor_noise, c.confidence, c.max_confirmations, c.drift_check) == (0.0, 0.95, 64, 0.0)


def test_exact_solves_report_one_observation_and_no_standard_error(baxter) -> None:
    res = mik.Solver(baxter, _config(baxter)).solve(random_reachable(baxter, 1, seed=2)[0], seed=1)
    assert (res.error_sd, res.observations_of_final, res.lost_measurements, res.reason) == (0.0, 1, 0, "")


def test_noise_of_half_a_millimetre_gives_no_false_reached_on_the_baxter(baxter) -> None:
    arm = NoisyArm(baxter, 5e-4, seed=11)
    solver = mik.Solver(arm.robot, _config(arm.robot, sensor_noise=5e-4))
    targets = random_reachable(baxter, 8, seed=3)
    reached = 0
    for i, t in enumerate(targets):
        res = solver.solve(t, seed=i)
        true = arm.true_error(res.q, t)
        if res.reached:
            reached += 1
            assert true <= 1e-3, (i, true, res.error)
            assert res.observations_of_final >= 3
            assert res.error_sd == pytest.approx(5e-4 / np.sqrt(res.observations_of_final))
        assert res.fk_evaluations >= res.observations_of_final
    assert reached >= 6  # the noise does not stop it from reaching most targets


def test_a_radius_the_noise_cannot_confirm_ends_not_reached_with_its_reason(baxter) -> None:
    arm = NoisyArm(baxter, 1e-3, seed=5)
    # z(0.95 over the looks) x 1 mm / sqrt(8) is about 0.85 mm: a 0.1 mm radius can never be confirmed.
    solver = mik.Solver(arm.robot, _config(arm.robot, target_radius=1e-4, sensor_noise=1e-3, max_confirmations=8))
    res = solver.solve(random_reachable(baxter, 1, seed=4)[0], seed=0)
    assert not res.reached and res.status == mik.Status.not_reached
    assert "cannot confirm target_radius" in res.reason and "sensor_noise" in res.reason
    assert res.fk_evaluations < solver.config.max_evaluations  # it gives up instead of spending the budget


def test_nan_glitches_are_lost_measurements_counted_in_the_evaluations(baxter) -> None:
    arm = NoisyArm(baxter, 1e-4, seed=2, glitch=0.2)
    res = mik.Solver(arm.robot, _config(arm.robot, sensor_noise=1e-4)).solve(random_reachable(baxter, 1, seed=6)[0],
                                                                             seed=3)
    assert res.lost_measurements > 0
    assert res.fk_evaluations == arm.calls  # every call counted, the lost ones too
    if res.reached:
        assert arm.true_error(res.q, res.target) <= 1e-3


def test_nan_from_fk_stays_an_error_without_sensor_noise(baxter) -> None:
    arm = NoisyArm(baxter, 0.0, seed=2, glitch=0.9)
    with pytest.raises(ValueError, match="non-finite"):
        for seed in range(20):
            mik.Solver(arm.robot, _config(arm.robot)).solve(random_reachable(baxter, 1, seed=6)[0], seed=seed)


def test_after_a_drift_no_sequence_target_is_reached_without_an_observation(baxter) -> None:
    arm = NoisyArm(baxter, 1e-4, seed=9)
    solver = mik.Solver(arm.robot, _config(arm.robot, sensor_noise=1e-4))
    targets = random_reachable(baxter, 5, seed=8)
    first = solver.solve_sequence(targets, seed=1)
    assert sum(r.reached for r in first) >= 4
    arm.shift = np.array([0.005, 0.0, 0.0])  # the arm's tip drifts by 5 mm
    again = solver.solve_sequence(targets, seed=1)
    for r, t in zip(again, targets):
        assert r.fk_evaluations >= 1
        if r.reached:
            assert arm.true_error(r.q, t) <= 1e-3
        else:
            assert r.status != mik.Status.reached


def test_noisy_results_pickle_with_their_sensing_fields(baxter) -> None:
    import pickle

    arm = NoisyArm(baxter, 5e-4, seed=1)
    res = mik.Solver(arm.robot, _config(arm.robot, sensor_noise=5e-4)).solve(random_reachable(baxter, 1, seed=1)[0])
    back = pickle.loads(pickle.dumps(res))
    assert (back.error_sd, back.observations_of_final, back.lost_measurements, back.reason) == (
        res.error_sd, res.observations_of_final, res.lost_measurements, res.reason)


def test_the_broyden_peer_confirms_its_final_pose_under_noise(baxter) -> None:
    pytest.importorskip("scipy")
    from marl_ik_cpp import peers

    arm = NoisyArm(baxter, 5e-4, seed=4)
    for i, t in enumerate(random_reachable(baxter, 3, seed=12)):
        r = peers.broyden_solve(arm.robot, t, 1e-3, seed=i, sensor_noise=5e-4)
        if r.reached:
            assert r.observations_of_final >= 3 and arm.true_error(r.q, t) <= 1e-3


def test_the_peers_rule_steps_on_near_the_radius_as_the_solvers_does() -> None:
    pytest.importorskip("scipy")
    from marl_ik_cpp.peers import Sensing

    s = Sensing(5e-4)  # the numbers of tests/cpp/test_sensing.cpp
    assert s.step_on(0.9e-3, 3, 1e-3) and not s.step_on(0.2e-3, 3, 1e-3)
    assert s.looks_to_confirm(0.2e-3, 1e-3) == 6 and s.looks_to_confirm(1.1e-3, 1e-3) == 2 * s.max_n
    assert s.can_confirm(1e-3) and not s.can_confirm(1e-4)
    assert not Sensing(1e-3).step_on(0.3e-3, 3, 1e-3)


def test_the_peers_rule_confirms_a_pose_at_the_radius_at_most_one_minus_the_confidence() -> None:
    pytest.importorskip("scipy")
    from marl_ik_cpp.peers import Sensing

    s, trials, radius = Sensing(5e-4), 4000, 1e-3
    rng = np.random.default_rng(5)
    tip, target = np.array([radius, 0.0, 0.0]), np.zeros(3)
    confirmed = first = 0
    for _ in range(trials):
        tips = tip + rng.normal(0.0, s.sigma, (s.max_n, 3))
        look, i = s.next_look(0), 0
        while True:
            _, n, _, _, raw, _ = s.estimate(tips[:look], target)
            if s.confirms(raw, n, i, radius):
                confirmed, first = confirmed + 1, first + (i == 0)
                break
            if look >= s.max_n:
                break
            look, i = s.next_look(look), i + 1
    alpha = 0.05
    assert confirmed / trials <= alpha + 3.0 * np.sqrt(alpha * (1 - alpha) / trials)
    a0 = s.alpha[0]  # the test's size is exact at d = radius: the first look spends its share
    assert abs(first / trials - a0) <= 3.0 * np.sqrt(a0 * (1 - a0) / trials)
