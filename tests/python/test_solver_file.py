"""The solver file from Python (Solver.save / Solver.load): the exceptions and their reasons
(issue 21, items 1, 4 and 5; the C++ side is tests/cpp/test_solver_file.cpp)."""

from __future__ import annotations

import errno
import os
import stat
import textwrap

import pytest
from conftest import interrupt_child

import marl_ik_cpp as mik


@pytest.fixture(scope="module")
def solver() -> mik.Solver:
    arm = mik.Robot.planar(n_joints=3)
    s = mik.Solver(arm, mik.SolverConfig.for_robot(arm))
    s.solve_sequence([[0.5, 0.3], [0.4, 0.4]], seed=0)
    return s


def test_a_failed_save_raises_the_os_error_of_its_reason(solver, tmp_path):
    with pytest.raises(ValueError, match="^solver file path must not be empty$"):
        solver.save("")
    with pytest.raises(FileNotFoundError, match=r"folder '/nonexistent-folder' does not exist"):
        solver.save("/nonexistent-folder/x.solver")
    with pytest.raises(IsADirectoryError, match=r"is a directory$") as info:
        solver.save(tmp_path)
    assert info.value.errno == errno.EISDIR


def test_save_writes_through_a_symlink_and_keeps_the_mode(solver, tmp_path):
    real = tmp_path / "real.solver"
    real.write_text("old")
    real.chmod(0o600)
    link = tmp_path / "link.solver"
    link.symlink_to(real)
    solver.save(link)
    assert link.is_symlink()
    assert stat.S_IMODE(real.stat().st_mode) == 0o600
    assert mik.Solver.load(link).robot.fingerprint == solver.robot.fingerprint
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.solver", "real.solver"]


def test_non_utf8_garbage_raises_value_error_not_unicode_decode_error(tmp_path):
    garbage = tmp_path / "garbage.solver"
    garbage.write_bytes(b"\xff\xfe{garbage\x80")
    with pytest.raises(ValueError, match=r"garbage\.solver:1: invalid JSON: unexpected character '\\xff'"):
        mik.Solver.load(garbage)


def test_loading_dev_zero_fails_naming_the_file():
    with pytest.raises(ValueError, match=r"^/dev/zero:1: invalid JSON"):
        mik.Solver.load("/dev/zero")


def test_a_file_beyond_the_cap_is_refused_naming_the_file_and_the_cap(tmp_path):
    big = tmp_path / "big.solver"
    with open(big, "wb") as f:
        f.truncate(mik.Solver.max_file_bytes + 1)  # sparse
    with pytest.raises(ValueError, match=rf"solver file '{big}' has {mik.Solver.max_file_bytes + 1} bytes, more "
                                         rf"than the {mik.Solver.max_file_bytes} allowed"):
        mik.Solver.load(big)


_LOAD_FIFO = textwrap.dedent(
    """
    import os, signal, sys, tempfile, threading, time
    import marl_ik_cpp as mik
    signal.signal(signal.SIGINT, signal.default_int_handler)
    fifo = os.path.join(tempfile.mkdtemp(), "solver.pipe")
    os.mkfifo(fifo)
    print("solving", flush=True)
    try:
        mik.Solver.load(fifo)
    except KeyboardInterrupt:
        print(f"interrupted {time.perf_counter():.6f} threads {threading.active_count()}", flush=True)
        sys.exit(0)
    except BaseException as e:
        print("raised", type(e).__name__, e, flush=True)
        sys.exit(1)
    sys.exit(1)
    """
)


def test_ctrl_c_while_loading_a_fifo_raises_keyboard_interrupt():
    # It used to end with FileNotFoundError: "solver file not found".
    assert interrupt_child(_LOAD_FIFO, "", after=0.3) < 0.5


def test_an_integer_field_of_2_to_the_63_names_the_field():
    with pytest.raises(ValueError, match=r"^tilings must be an integer within 32 bits, got 9223372036854775808$"):
        mik.SolverConfig(tilings=2**63)
    with pytest.raises(ValueError, match=r"^episodes must be an integer within 32 bits, got -170141183460469231731687303715884105728$"):
        mik.SolverConfig().replace(episodes=-(2**127))


def test_an_integer_field_of_2_to_the_63_in_a_file_names_the_file_and_the_field(solver, tmp_path):
    path = tmp_path / "huge.solver"
    solver.save(path)
    text = path.read_text()
    assert '"tilings":4,' in text
    path.write_text(text.replace('"tilings":4,', '"tilings":9223372036854775808,'))
    with pytest.raises(ValueError, match=r"huge\.solver: config: tilings must be an integer"):
        mik.Solver.load(path)


def test_save_to_a_folder_that_is_not_writable_raises_permission_error(solver, tmp_path):
    if os.geteuid() == 0:
        pytest.skip("root writes anywhere")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    with pytest.raises(PermissionError, match="is not writable"):
        solver.save(locked / "x.solver")
