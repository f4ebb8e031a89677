"""Inputs that used to be accepted without complaint and then misled a solve (issue 21,
item 6): each is now refused with an error naming the argument, the function or the field."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

import marl_ik_cpp as mik

_PLANAR = mik.Robot.planar(n_joints=3)


def _arm(fk, **kw) -> mik.Robot:
    kw.setdefault("origin", [0, 0, 0])
    kw.setdefault("reach", 1.0)
    return mik.Robot.from_function(fk, _PLANAR.lower, _PLANAR.upper, **kw)


@pytest.mark.parametrize("value, dtype", [
    (["0.1", "0.2", "0.3"], "<U3"),
    ([0.1 + 1j, 0.2, 0.3], "complex128"),
    ([True, False, True], "bool"),
])
def test_an_fk_returning_strings_complex_numbers_or_bools_is_refused_naming_it(value, dtype):
    def odd_fk(q):
        return value

    arm = _arm(odd_fk)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # complex numbers used to give only a ComplexWarning
        with pytest.raises(ValueError, match=rf"fk function 'odd_fk' must return an array of 2 or 3 numbers \(the tip position \[m\], real: .*"
                                             rf"\(dtype {dtype}\)"):
            arm.fk(np.zeros(3))


@pytest.mark.parametrize("far", [1e300, -2e6])
def test_an_fk_returning_a_tip_beyond_a_million_metres_is_a_lost_measurement_naming_the_fk(far):
    def lost_fk(q):
        return [far, 0.0, 0.0]

    with pytest.raises(ValueError, match=r"fk function 'lost_fk' returned .* at index 0 for q = \[0, 0, 0\]: a tip "
                                         r"farther than 1000000 m \(Robot::kMaxReach\) is no measurement"):
        _arm(lost_fk).fk(np.zeros(3))


def test_dims_and_dim_that_disagree_are_refused_also_when_dims_is_3():
    # dims = 3, dim = 2 silently took dim.
    with pytest.raises(ValueError, match=r"^dim and dims name the same setting; got dim = 2 and dims = 3$"):
        _arm(lambda q: _PLANAR.fk(q), dims=3, dim=2)
    assert _arm(lambda q: _PLANAR.fk(q)[:2], dim=2).dims == 2
    assert _arm(lambda q: _PLANAR.fk(q)[:2], dims=2, dim=2).dims == 2
    assert _arm(lambda q: _PLANAR.fk(q)).dims == 3


def test_a_reach_of_zero_is_refused():
    # Every target was out_of_reach, untried.
    with pytest.raises(ValueError, match=r"^reach must be > 0 m"):
        _arm(lambda q: _PLANAR.fk(q), reach=0.0)


def test_a_reach_smaller_than_the_rest_tips_distance_is_refused_by_the_first_solve():
    arm = _arm(lambda q: _PLANAR.fk(q), dims=2, reach=0.5)  # the tip at rest is 1 m out
    solver = mik.Solver(arm, mik.SolverConfig.for_robot(arm))
    message = (r"the tip of robot '<lambda>' at its rest pose is 1.000000 m from its origin, beyond its reach of "
               r"0.500000 m: reach must bound")
    with pytest.raises(ValueError, match=message):
        solver.solve([0.9, 0.3])  # beyond the claimed reach: was out_of_reach untried
    with pytest.raises(ValueError, match=message):
        solver.solve([0.3, 0.2])
    with pytest.raises(ValueError, match=message):
        solver.solve_sequence([[0.3, 0.2]])


def test_a_reward_quantum_that_overflows_the_learners_is_refused_naming_it():
    # 1e-300 made every solve "diverged" after 2 samples.
    with pytest.raises(ValueError, match=r"^reward_quantum = 1e-300 m gives rewards down to -1e\+300 over the reach "
                                         r"of robot 'planar-6' \(1 m\), beyond divergence_limit \(1e\+09\)"):
        mik.Solver(mik.Robot.planar(), mik.SolverConfig().replace(reward_quantum=1e-300))


@pytest.mark.parametrize("radius", [1e-200, 1e-13])
def test_a_target_radius_below_a_picometre_is_refused(radius):
    # 1e-200 ended "diverged" at 1e-16 m.
    with pytest.raises(ValueError, match=r"^target_radius must be >= 1e-12 \(a smaller radius is below what FK in "
                                         r"double precision resolves\), got "):
        mik.SolverConfig(target_radius=radius)


def test_an_absurd_tendon_radius_is_refused():
    with pytest.raises(ValueError, match=r"^tendon_radius must be at most the longest section \(0.04 m\), got 1e\+300"):
        mik.Robot.continuum(actuation="tendons", tendon_radius=1e300)


def test_a_loaded_experience_with_q_outside_the_limits_is_refused_naming_the_entry(tmp_path):
    arm = mik.Robot.planar(n_joints=3)
    solver = mik.Solver(arm, mik.SolverConfig.for_robot(arm).replace(target_radius=0.001))
    solver.solve_sequence([[0.5, 0.3]], seed=0)
    doc = json.loads(_saved(solver, tmp_path))
    doc["experience"]["memory"][1][2] = 100.0
    path = tmp_path / "far.solver"
    path.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match=r"far\.solver: experience\.memory\[1\]\.q\[2\] = 100\.0 is outside the "
                                         r"limits \[-3\.14159.*, 3\.14159.*\] of joint 'joint3'"):
        mik.Solver.load(path)
    doc["experience"]["memory"][1][2] = 0.0
    doc["experience"]["q"][0] = -100.0
    path.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match=r"experience\.q\[0\] = -100\.0 is outside the limits"):
        mik.Solver.load(path)


def _saved(solver: mik.Solver, tmp_path) -> str:
    path = tmp_path / "saved.solver"
    solver.save(path)
    return path.read_text()


def test_a_loaded_tip_beyond_a_million_metres_is_refused_naming_the_entry(tmp_path):
    # Found by fuzz_solver (UBSan): a remembered tip of 1e19 m overflowed the memory grid's
    # cell index (tests/fuzz/regressions/solver/ub_memory_tip_beyond_long_long.solver).
    arm = mik.Robot.planar(n_joints=3)
    solver = mik.Solver(arm, mik.SolverConfig.for_robot(arm).replace(target_radius=0.001))
    solver.solve_sequence([[0.5, 0.3]], seed=0)
    doc = json.loads(_saved(solver, tmp_path))
    doc["experience"]["memory"][1][3] = 1e19  # q0..q2, then the tip
    path = tmp_path / "far_tip.solver"
    path.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match=r"experience\.memory\[1\]\.tip\[0\] = 1e\+19 is beyond 1e\+06 m "
                                         r"\(Robot::kMaxReach\): no arm's tip"):
        mik.Solver.load(path)
