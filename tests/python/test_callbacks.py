"""An fk given to Robot.from_function that touches its own Solver while the solver runs it
(issue 21, item 2). Each case runs in a child process: the bug was a hang that only SIGKILL
ended, which must fail the test, not the suite."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest
from conftest import interrupt_child

# The child: a 3-joint planar arm behind a Python fk that, at its 5th call inside the
# sequence, runs CALL on its own solver and prints what happened; then the sequence ends.
_CHILD = textwrap.dedent(
    """
    import copy, pickle, sys
    import marl_ik_cpp as mik
    planar = mik.Robot.planar(n_joints=3)
    calls = [0]
    inside = [False]
    def fk(q):
        calls[0] += 1
        if inside[0] and calls[0] == 5:
            try:
                value = CALL
                print("returned", type(value).__name__, flush=True)
            except Exception as e:
                print("raised", type(e).__name__, e, flush=True)
        return planar.fk(q)
    arm = mik.Robot.from_function(fk, planar.lower, planar.upper, dims=2, origin=[0, 0, 0], reach=1.0, name="arm3")
    solver = mik.Solver(arm, mik.SolverConfig.for_robot(arm).replace(target_radius=0.001))
    inside[0] = True
    calls[0] = 0
    rows = RUN
    print("finished", [r.status.name for r in rows], flush=True)
    """
)


def _run(call: str, run: str = "solver.solve_sequence([[0.5, 0.3], [0.4, 0.4]], seed=0)") -> str:
    code = _CHILD.replace("CALL", call).replace("RUN", run)
    try:
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{call} from the fk hung the process")
    assert out.returncode == 0, out.stdout + out.stderr
    return out.stdout


_BUSY = "RuntimeError the Solver of robot 'arm3' is busy: its solve_sequence is running, and this call"


@pytest.mark.parametrize(
    "call, what",
    [
        ("solver.solved_targets", "reads its experience"),
        ("solver.forget()", "forgets its experience"),
        ("solver.solve_sequence([[0.3, 0.2]])", "runs solve_sequence"),
        ("pickle.dumps(solver)", "reads its experience"),
        ("copy.deepcopy(solver)", "copies it"),
    ],
)
def test_an_fk_that_touches_its_solver_during_solve_sequence_gets_runtime_error(call: str, what: str) -> None:
    out = _run(call)
    assert f"{_BUSY} ({what}) came from inside it" in out, out
    assert "finished ['reached', 'reached']" in out, out


@pytest.mark.parametrize("call", ["solver.solved_targets", "solver.forget()", "solver.solve([0.3, 0.2])"])
def test_the_same_calls_during_solve_work(call: str) -> None:
    out = _run(call, run="[solver.solve([0.5, 0.3], seed=0)]")
    assert "returned" in out, out
    assert "finished ['" in out, out


def test_another_thread_reading_the_solver_while_a_sequence_runs_waits_for_it() -> None:
    # The reader held the GIL while it waited for the sequence, whose fk waited for the GIL.
    code = textwrap.dedent(
        """
        import threading, time
        import marl_ik_cpp as mik
        planar = mik.Robot.planar(n_joints=3)
        def fk(q):
            time.sleep(0.001)
            return planar.fk(q)
        arm = mik.Robot.from_function(fk, planar.lower, planar.upper, dims=2, origin=[0, 0, 0], reach=1.0)
        solver = mik.Solver(arm, mik.SolverConfig.for_robot(arm).replace(target_radius=0.001))
        reads = []
        done = threading.Event()
        def reader():
            while not done.is_set():
                reads.append(len(solver.solved_targets))
        t = threading.Thread(target=reader)
        t.start()
        rows = solver.solve_sequence([[0.5, 0.3], [0.4, 0.4], [0.3, -0.5]], seed=0)
        done.set()
        t.join()
        print("finished", len(rows), "reads", len(reads) > 0, max(reads) <= 3, flush=True)
        """
    )
    try:
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    except subprocess.TimeoutExpired:
        pytest.fail("a thread reading solved_targets deadlocked the sequence")
    assert out.returncode == 0, out.stdout + out.stderr
    assert "finished 3 reads True True" in out.stdout, out.stdout


_SEQUENCE_CTRL_C = textwrap.dedent(
    """
    import signal, sys, threading, time
    import marl_ik_cpp as mik
    signal.signal(signal.SIGINT, signal.default_int_handler)
    planar = mik.Robot.planar(n_joints=3)
    solver = None
    def fk(q):
        try:
            solver.solved_targets  # re-enters its solver at every call: the hang of issue 21
        except RuntimeError:
            pass
        time.sleep(0.002)
        return planar.fk(q)
    arm = mik.Robot.from_function(fk, planar.lower, planar.upper, dims=2, origin=[0, 0, 0], reach=1.0)
    solver = mik.Solver(arm, mik.SolverConfig.for_robot(arm).replace(target_radius=1e-9, max_evaluations=0))
    print("solving", flush=True)
    try:
        solver.solve_sequence([[0.31, -0.52]] * 1000, seed=0)
    except KeyboardInterrupt:
        print(f"interrupted {time.perf_counter():.6f} threads {threading.active_count()}", flush=True)
        sys.exit(0)
    sys.exit(1)
    """
)


def test_ctrl_c_stops_a_sequence_whose_fk_re_enters_its_solver():
    # The re-entering fk used to deadlock the sequence: only SIGKILL ended it.
    assert interrupt_child(_SEQUENCE_CTRL_C, "", after=0.3) < 0.5
