"""Robot.from_function: an arm whose forward kinematics is a Python callable."""

from __future__ import annotations

import textwrap
import threading
import time

import numpy as np
import pytest
from conftest import interrupt_child

import marl_ik_cpp as mik


def _wrapped_baxter(baxter: mik.Robot) -> mik.Robot:
    return mik.Robot.from_function(baxter.fk, baxter.lower, baxter.upper, rest=baxter.rest,
                                   names=baxter.joint_names, origin=baxter.origin,
                                   reach=baxter.reach).with_locked(["left_w2"])


def test_wrapping_the_kdl_baxter_gives_bit_identical_solves(baxter_robot: mik.Robot) -> None:
    wrapped = _wrapped_baxter(baxter_robot)
    assert (wrapped.model_kind, wrapped.concurrent, wrapped.fingerprint) == ("function", False, "")
    cfg = mik.SolverConfig.paper_baxter().replace(episodes=60)
    targets = mik.targets.random_reachable(baxter_robot, 3, seed=4)
    ours = mik.Solver(wrapped, cfg).solve_many(targets, seed=7, threads=2)
    kdl = mik.Solver(baxter_robot, cfg).solve_many(targets, seed=7, threads=2)
    for a, b in zip(ours, kdl):
        assert a.status == b.status and a.q.tobytes() == b.q.tobytes() and a.error == b.error
        assert (a.episodes, a.actions, a.fk_evaluations) == (b.episodes, b.actions, b.fk_evaluations)
        for name in a.history.dtype.names:  # field by field: the records have padding bytes
            assert a.history[name].tobytes() == b.history[name].tobytes(), name


def test_function_gets_float_arrays_and_may_return_lists() -> None:
    seen = []

    def fk(q):
        seen.append((type(q), q.dtype, q.shape))
        return [0.1 * q[0], 0.2 * q[1], 0.3]

    arm = mik.Robot.from_function(fk, [-1, -1], [1, 1], origin=[0, 0, 0], reach=1.0)
    assert np.allclose(arm.fk([1.0, 0.5]), [0.1, 0.1, 0.3])
    assert seen == [(np.ndarray, np.float64, (2,))]
    assert arm.name == "fk" and arm.joint_names == ["q0", "q1"] and arm.function is fk
    assert mik.Robot.planar().function is None


def test_planar_function_returns_two_values() -> None:
    arm = mik.Robot.from_function(lambda q: (np.cos(q[0]), np.sin(q[0])), [-np.pi], [np.pi], dims=2)
    assert arm.is_planar and np.allclose(arm.fk([np.pi / 2]), [0, 1, 0])
    res = mik.Solver(arm, mik.SolverConfig.for_robot(arm)).solve([0.0, -1.0], seed=0)
    assert res.reached


def test_dim_is_another_name_for_dims() -> None:
    arm = mik.Robot.from_function(lambda q: (np.cos(q[0]), np.sin(q[0])), [-np.pi], [np.pi], dim=2)
    assert arm.dims == 2 and arm.is_planar


def test_origin_and_reach_are_estimated_from_fk_samples_when_not_given() -> None:
    calls = []

    def fk(q):
        calls.append(float(q[0]))
        return [q[0], 0.0, 0.0]

    arm = mik.Robot.from_function(fk, [0.0], [2.0])
    assert arm.reach_estimated and len(calls) == 1025  # the rest pose and 1024 samples
    # From those samples: the centre of their bounding box, and 1.1 x the farthest from it
    # (measured 0.99925 and 1.09918; was 1.0 and 1.1 to 1e-2).
    centre = 0.5 * (min(calls) + max(calls))
    assert arm.origin[0] == pytest.approx(centre, abs=1e-15)
    assert arm.reach == pytest.approx(1.1 * max(abs(x - centre) for x in calls), rel=1e-15)
    assert arm.origin[0] == pytest.approx(1.0, abs=1e-3) and arm.reach == pytest.approx(1.1, abs=1e-3)
    calls.clear()
    solver = mik.Solver(arm, mik.SolverConfig.for_robot(arm))  # given ranges: no fk call
    assert not calls and solver.config.ranges == mik.RangeMode.given


def test_exceptions_in_fk_reach_the_caller_with_type_and_message() -> None:
    class CageHit(RuntimeError):
        pass

    def fk(q):
        if q[0] > 0.3:
            raise CageHit(f"the arm hit its cage at q0 = {q[0]:.2f}")
        return [q[0], q[1], 0.0]

    arm = mik.Robot.from_function(fk, [-1, -1], [1, 1], origin=[0, 0, 0], reach=2.0)
    solver = mik.Solver(arm, mik.SolverConfig.for_robot(arm))
    with pytest.raises(CageHit, match=r"the arm hit its cage at q0 = 0\.3"):
        solver.solve([0.9, 0.0, 0.0], seed=0)
    with pytest.raises(CageHit):
        solver.solve_many([[0.9, 0.0, 0.0]] * 3, seed=0, threads=2)


@pytest.mark.parametrize(
    ("ret", "message"),
    [
        ([1.0, 2.0, 3.0, 4.0], r"fk function 'fk' returned 4 values; it must return the tip position \(x, y, z\)"),
        ([1.0, 2.0], r"fk function 'fk' returned 2 values"),
        ([0.0, float("nan"), 0.0], r"fk function 'fk' returned a non-finite value nan at index 1"),
        ("far", r"fk function 'fk' must return an array of 2 or 3 numbers .* got 'far'"),
        ([[1.0, 2.0, 3.0]], r"fk function 'fk' must return an array of 2 or 3 numbers"),
    ],
)
def test_bad_returns_are_errors_naming_the_function(ret, message: str) -> None:
    def fk(q):
        return ret

    with pytest.raises(ValueError, match=message):
        mik.Robot.from_function(fk, [0.0], [1.0])


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"fk": 3}, TypeError, r"fk must be callable \(q -> tip position\), got int"),
        ({"lower": [0.0, 0.0]}, ValueError, r"upper must have size 2, got 1"),
        ({"lower": [], "upper": []}, ValueError, r"n_joints \(the size of lower and upper\) must be >= 1, got 0"),
        ({"upper": [-1.0]}, ValueError, r"lower\[0\] \(q0\) = 0 is above upper\[0\] = -1"),
        ({"dims": 4}, ValueError, r"dims must be 2 or 3, got 4"),
        ({"dim": 4}, ValueError, r"dims must be 2 or 3, got 4"),
        ({"dim": 3, "dims": 2}, ValueError, r"dim and dims name the same setting; got dim = 3 and dims = 2"),
        ({"rest": [5.0]}, ValueError, r"rest\[0\] \(q0\) = 5 is outside the joint limits"),
        ({"names": ["a", "b"]}, ValueError, r"joint_names must have size 1"),
        ({"origin": [0.0, 0.0]}, ValueError, r"origin must have size 3, got 2"),
        ({"reach": -1.0}, ValueError, r"reach must be finite and in \[0, 1000000\] m \(Robot::kMaxReach\), got -1"),
        ({"lower": [[0.0]]}, ValueError, r"lower must be 1-D"),
    ],
)
def test_bad_arguments_are_named(kwargs: dict, error: type, message: str) -> None:
    args = {"fk": lambda q: [q[0], 0.0, 0.0], "lower": [0.0], "upper": [1.0], **kwargs}
    fk, lower, upper = args.pop("fk"), args.pop("lower"), args.pop("upper")
    with pytest.raises(error, match=message):
        mik.Robot.from_function(fk, lower, upper, origin=args.pop("origin", [0, 0, 0]),
                                reach=args.pop("reach", 1.0), **args)


def test_with_rest_locked_and_limits_keep_the_function() -> None:
    arm = mik.Robot.from_function(lambda q: [q[0], q[1], q[2]], [-1] * 3, [1] * 3, origin=[0, 0, 0], reach=2.0)
    other = arm.with_rest([0.1, 0.2, 0.3]).with_locked(["q2"]).with_limits([-0.5] * 3, [0.5] * 3)
    assert other.model_kind == "function" and other.n_active == 2
    assert np.allclose(other.rest, [0.1, 0.2, 0.3]) and np.allclose(other.fk([0.4, 0.0, 0.0]), [0.4, 0, 0])
    res = mik.Solver(other, mik.SolverConfig.for_robot(other)).solve([0.3, -0.2, 0.3], seed=1)
    assert res.reached and res.q[2] == 0.3


def test_solve_many_serialises_the_calls_and_matches_single_solves() -> None:
    inside, most = [0], [0]
    lock = threading.Lock()

    def fk(q):
        with lock:
            inside[0] += 1
            most[0] = max(most[0], inside[0])
        time.sleep(0)  # let another thread in, if one could be
        with lock:
            inside[0] -= 1
        return [q[0], q[1], 0.1 * q[2]]

    arm = mik.Robot.from_function(fk, [-1] * 3, [1] * 3, origin=[0, 0, 0], reach=2.0)
    solver = mik.Solver(arm, mik.SolverConfig.for_robot(arm).replace(episodes=20))
    targets = np.array([[0.5, 0.5, 0.05], [-0.4, 0.2, 0.0], [0.1, -0.7, -0.05]])
    many = solver.solve_many(targets, seed=3, threads=2)
    assert most[0] == 1
    for i, r in enumerate(many):
        assert r.q.tobytes() == solver.solve(targets[i], seed=3 + i).q.tobytes()


# A solve on an arm whose fk takes 20 ms: Ctrl-C ends it after the current call.
_CHILD = textwrap.dedent(
    """
    import signal, sys, threading, time
    import marl_ik_cpp as mik
    signal.signal(signal.SIGINT, signal.default_int_handler)
    def slow_fk(q):
        time.sleep(0.02)
        return [q[0], q[1], 0.0]
    arm = mik.Robot.from_function(slow_fk, [-1, -1], [1, 1], origin=[0, 0, 0], reach=2.0)
    solver = mik.Solver(arm, mik.SolverConfig.for_robot(arm).replace(episodes=1_000_000))
    print("solving", flush=True)
    try:
        if sys.argv[1] == "many":
            solver.solve_many([[1.9, 0.0, 0.0]] * 4, seed=0, threads=2)
        else:
            solver.solve([1.9, 0.0, 0.0], seed=0)
    except KeyboardInterrupt:
        print(f"interrupted {time.perf_counter():.6f} threads {threading.active_count()}", flush=True)
        sys.exit(0)
    sys.exit(1)
    """
)


@pytest.mark.parametrize("call", ["one", "many"])
def test_ctrl_c_stops_a_solve_on_a_slow_function(call: str) -> None:
    # within the 50 ms signal check, one 20 ms call and the join
    assert interrupt_child(_CHILD, call, after=0.3) < 0.5
