"""Helpers of the command-line tests: run ``python -m marl_ik_cpp`` in a child process,
optionally crashing it (SIGKILL, no clean-up) once N result rows are on disk.

The crash comes from the tests, not from the library: the child wraps
ResultFile.append before it runs the command line or a script."""

from __future__ import annotations

import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

# Run in the child first: SIGKILL once sys.argv[1] rows of a result file have been
# written and fsync'ed by this process (the argument is removed from sys.argv).
CRASH_HOOK = """
import os, signal, sys
from marl_ik_cpp.experiment import resultfile
_crash_after, _written, _append = int(sys.argv.pop(1)), [0], resultfile.ResultFile.append
def _append_then_crash(self, row):
    _append(self, row)
    _written[0] += 1
    if _written[0] >= _crash_after:
        self.sync()
        os.kill(os.getpid(), signal.SIGKILL)
resultfile.ResultFile.append = _append_then_crash
"""
_CLI = "import sys; from marl_ik_cpp.__main__ import main; sys.exit(main(sys.argv[1:]))"


def cli(*args, crash_after: int | None = None, timeout: float = 120) -> subprocess.CompletedProcess:
    """python -m marl_ik_cpp ARGS; with crash_after=N, killed once N rows are on disk."""
    if crash_after is None:
        cmd = [sys.executable, "-m", "marl_ik_cpp", *map(str, args)]
    else:
        cmd = [sys.executable, "-c", CRASH_HOOK + _CLI, str(crash_after), *map(str, args)]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def script(code: str, *args, crash_after: int | None = None, timeout: float = 120) -> subprocess.CompletedProcess:
    """python -c CODE ARGS; with crash_after=N, killed once N rows are on disk."""
    hook = [] if crash_after is None else [str(crash_after)]
    prefix = "" if crash_after is None else CRASH_HOOK
    return subprocess.run([sys.executable, "-c", prefix + code, *hook, *map(str, args)], capture_output=True,
                          text=True, timeout=timeout)


def files(d: Path) -> dict[str, bytes]:
    """The files of a directory and their bytes."""
    return {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.is_file()}


def marl_ik_executable() -> str:
    """The marl_ik executable installed with this interpreter's package (its scripts directory), else
    the one on PATH; skips the test when there is none. A PATH that finds another installation first
    (a pyenv shim of an older install) must not be what is tested."""
    beside = Path(sysconfig.get_path("scripts")) / "marl_ik"
    if beside.is_file():
        return str(beside)
    exe = shutil.which("marl_ik")
    if exe is None:
        pytest.skip("the marl_ik executable is neither beside the interpreter nor on PATH")
    return exe
