"""No lost results: experiments write their rows as they go, and --resume carries
on after a crash or Ctrl-C, giving byte-identical files to an uninterrupted run.

The crash comes from the tests, not from the library: the child process runs the
command line (or a script) after wrapping ResultFile.append so that the process
SIGKILLs itself once N rows are written and fsync'ed (``crash_after``, see _cli.py),
which makes "killed at target 80 of 150" deterministic. Every solve is short (40 episodes).
"""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from _cli import cli, files, script
from marl_ik_cpp import experiment as ex
from marl_ik_cpp.backends import _InOrder
from marl_ik_cpp.targets import planar_workspace, save_targets

FAST = ["--set", "episodes=40", "--quiet", "--threads", "2"]
SWEEP = ["experiment", "sweep", "--n", "150", *FAST]
NAME = "workspace_sweep"
KILLED_AT = 79  # the hook's N: 79 rows on disk, target 80 of 150 in progress


def lines(path: Path) -> list[bytes]:
    return path.read_bytes().splitlines(keepends=True)


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """An uninterrupted run of the 150-target sweep."""
    out = tmp_path_factory.mktemp("reference")
    r = cli(*SWEEP, "--out", out)
    assert r.returncode == 0, r.stderr
    return out


@pytest.fixture(scope="module")
def crashed(tmp_path_factory) -> Path:
    """The same sweep, killed (SIGKILL) right after its 79th row reached the disk."""
    out = tmp_path_factory.mktemp("crashed")
    r = cli(*SWEEP, "--out", out, crash_after=KILLED_AT)
    assert r.returncode == -signal.SIGKILL, (r.returncode, r.stderr)
    return out


def copy_of(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    return dst


def resumed_rows(out: Path) -> int:
    return json.loads((out / "timings.json").read_text())[NAME].get("resumed_rows", 0)


# --------------------------------------------------------------------------- (a) crash, then --resume


def test_a_crash_at_target_80_keeps_79_rows(crashed, reference):
    csv_lines = lines(crashed / f"{NAME}.csv")
    assert len(csv_lines) == 1 + KILLED_AT  # the header and 79 complete rows, nothing half-written
    assert all(line.endswith(b"\r\n") for line in csv_lines)
    assert csv_lines == lines(reference / f"{NAME}.csv")[: 1 + KILLED_AT]  # the same bytes, in the same order
    rows = ex.read_rows(crashed / f"{NAME}.csv")
    assert [r["target_index"] for r in rows] == list(range(KILLED_AT))
    journal = lines(crashed / f"{NAME}{ex.JOURNAL_SUFFIX}")
    assert len(journal) == 1 + KILLED_AT and json.loads(journal[0])["tasks"] == 150
    assert not (crashed / f"{NAME}.json").exists()  # written only when the experiment is complete


def test_a_resume_after_the_crash_gives_the_uninterrupted_files(crashed, reference, tmp_path):
    out = copy_of(crashed, tmp_path / "out")
    r = cli(*SWEEP, "--out", out, "--resume")
    assert r.returncode == 0, r.stderr
    for suffix in (".csv", ".json"):
        assert (out / f"{NAME}{suffix}").read_bytes() == (reference / f"{NAME}{suffix}").read_bytes()
    assert not (out / f"{NAME}{ex.JOURNAL_SUFFIX}").exists()
    assert resumed_rows(out) == KILLED_AT  # only the other 71 were solved again


def test_a_resume_of_a_finished_run_changes_nothing(reference, tmp_path):
    out = copy_of(reference, tmp_path / "out")
    before = files(out)
    r = cli(*SWEEP, "--out", out, "--resume")
    assert r.returncode == 0, r.stderr
    assert files(out) == before  # timings.json too: nothing was solved


def test_a_resume_on_another_backend_and_thread_count(crashed, reference, tmp_path):
    out = copy_of(crashed, tmp_path / "out")
    r = cli("experiment", "sweep", "--n", "150", "--set", "episodes=40", "--quiet", "--threads", "1",
            "--out", out, "--resume")
    assert r.returncode == 0, r.stderr
    assert files(out)[f"{NAME}.json"] == (reference / f"{NAME}.json").read_bytes()


_SCRIPT = """
import sys
from marl_ik_cpp import SolverConfig, experiment as ex
cfg = SolverConfig.paper_planar().replace(episodes=40)
kw = dict(config=cfg, threads=2, progress=False, out_dir=sys.argv[2], resume=sys.argv[3] == "resume")
if sys.argv[1] == "grid":
    ex.model_selection("planar", tilings=(2, 4), alphas=(0.16, 0.05), goals=4, runs=2, history=False, **kw)
elif sys.argv[1] == "repeat":
    ex.repeatability("planar", n=12, runs=3, **kw)
else:
    ex.ablation("planar", goals=4, runs=2, **kw)
"""


@pytest.mark.parametrize("kind, name, killed_at", [("grid", "model_selection", 13), ("repeat", "repeatability", 20),
                                                   ("ablation", "ablation", 5)])
def test_a_every_experiment_resumes_to_the_same_files(tmp_path, kind, name, killed_at):
    def run(out, mode, crash_after=None):
        return script(_SCRIPT, kind, out, mode, crash_after=crash_after)

    r = run(tmp_path / "ref", "fresh")
    assert r.returncode == 0, r.stderr
    r = run(tmp_path / "out", "fresh", crash_after=killed_at)
    assert r.returncode == -signal.SIGKILL, r.stderr
    assert len(lines(tmp_path / "out" / f"{name}.csv")) == 1 + killed_at
    r = run(tmp_path / "out", "resume")
    assert r.returncode == 0, r.stderr
    for suffix in (".csv", ".json"):
        assert (tmp_path / "out" / f"{name}{suffix}").read_bytes() == (tmp_path / "ref" / f"{name}{suffix}").read_bytes()


# --------------------------------------------------------------------------- (b) a truncated last line


def _cut(path: Path, keep_lines: int, extra: bytes) -> None:
    kept = lines(path)[:keep_lines]
    path.write_bytes(b"".join(kept) + extra)


@pytest.mark.parametrize(
    "case, expected",
    [
        ("csv_half_row", 49),  # the CSV ends in the middle of row 50
        ("csv_no_newline", 78),  # row 79 lacks its final "\n" (a cut between "\r" and "\n")
        ("journal_half_line", 30),  # the journal ends in the middle of row 31's history
    ],
)
def test_b_a_truncated_last_line_is_dropped_and_redone(crashed, reference, tmp_path, case, expected):
    out = copy_of(crashed, tmp_path / "out")
    csv_path, journal = out / f"{NAME}.csv", out / f"{NAME}{ex.JOURNAL_SUFFIX}"
    if case == "csv_half_row":
        _cut(csv_path, 1 + 49, lines(csv_path)[50][:123])
    elif case == "csv_no_newline":
        _cut(csv_path, 1 + 78, lines(csv_path)[79][:-1])
    else:
        _cut(journal, 1 + 30, lines(journal)[31][:200])
    r = cli(*SWEEP, "--out", out, "--resume")
    assert r.returncode == 0, r.stderr
    for suffix in (".csv", ".json"):
        assert (out / f"{NAME}{suffix}").read_bytes() == (reference / f"{NAME}{suffix}").read_bytes()
    assert resumed_rows(out) == expected


def test_b_the_python_api_reports_what_it_resumed(crashed, reference, tmp_path):
    import marl_ik_cpp as mik

    out = copy_of(crashed, tmp_path / "out")
    _cut(out / f"{NAME}.csv", 1 + 60, b"workspace_sweep,0,60,60,\"[0.1")
    cfg = mik.SolverConfig.paper_planar().replace(episodes=40)
    res = ex.workspace_sweep("planar", n=150, config=cfg, threads=2, progress=False, out_dir=out, resume=True)
    assert res.resumed == 60 and len(res.rows) == 150
    assert (out / f"{NAME}.json").read_bytes() == (reference / f"{NAME}.json").read_bytes()
    with pytest.raises(ValueError, match="needs out_dir"):
        ex.workspace_sweep("planar", n=3, config=cfg, progress=False, resume=True)


# --------------------------------------------------------------------------- (c) another experiment


def _targets_file(tmp_path: Path) -> Path:
    """The 150 sweep targets, but the last one moved: the first 79 rows are the same."""
    t = planar_workspace(150)
    t[-1] = [0.2, 0.3, 0.0]
    path = tmp_path / "targets.csv"
    save_targets(path, t)
    return path


@pytest.mark.parametrize(
    "which, args, message",
    [
        ("crashed", ("--seed", "1"), "row 1 (run 0, target_index 0) has seed 0, this experiment 1"),
        ("crashed", ("--set", "episodes=41"), "another config (episodes: 40 in the file, 41 now)"),
        ("crashed", ("--set", "alpha=0.05"), "alpha: 0.16 in the file, 0.05 now"),
        ("crashed", ("--n", "149"), "has target"),
        ("crashed", ("--targets", "FILE"), "the solves still to do differ"),
        ("crashed", ("--repeat",), "is of a workspace_sweep experiment, this is a repeatability"),
        ("reference", ("--seed", "1"), "has seed 0"),
        ("reference", ("--repeat",), "is of a workspace_sweep experiment, this is a repeatability"),
    ],
)
def test_c_resume_refuses_the_files_of_another_experiment(crashed, reference, tmp_path, which, args, message):
    out = copy_of(crashed if which == "crashed" else reference, tmp_path / "out")
    before = files(out)
    cmd = list(SWEEP)
    if args == ("--repeat",):
        cmd[1], args = "repeat", ("--runs", "2", "--name", NAME)
    elif args == ("--targets", "FILE"):
        cmd[2:4], args = ["--targets", _targets_file(tmp_path)], ()
    elif args[0] == "--n":
        cmd[2:4] = []
    r = cli(*cmd, *args, "--out", out, "--resume")
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "error: cannot resume" in r.stderr and "different experiment" in r.stderr, r.stderr
    assert message in r.stderr, r.stderr
    assert "Traceback" not in r.stderr
    assert files(out) == before  # refused before touching anything


def test_c_without_resume_a_run_starts_over(crashed, reference, tmp_path):
    out = copy_of(crashed, tmp_path / "out")
    r = cli(*SWEEP, "--out", out)
    assert r.returncode == 0, r.stderr
    assert "resumed_rows" not in json.loads((out / "timings.json").read_text())[NAME]
    assert (out / f"{NAME}.json").read_bytes() == (reference / f"{NAME}.json").read_bytes()


# --------------------------------------------------------------------------- (d) Ctrl-C

_CTRL_C = ("import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "  # also in the background
           "from marl_ik_cpp.__main__ import main; sys.exit(main(sys.argv[1:]))")


def test_d_ctrl_c_exits_130_keeps_the_rows_and_says_resume(tmp_path):
    out = tmp_path / "out"
    args = ["experiment", "sweep", "--n", "2000", *FAST, "--out", str(out)]
    child = subprocess.Popen([sys.executable, "-c", _CTRL_C, *args], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    csv_path = out / f"{NAME}.csv"
    deadline = time.monotonic() + 60
    while not (csv_path.is_file() and csv_path.read_bytes().count(b"\n") > 64):
        assert child.poll() is None and time.monotonic() < deadline, "the run ended before the interrupt"
        time.sleep(0.02)
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=30)
    assert child.returncode == 130, err
    assert "interrupted" in err and "--resume" in err and "Traceback" not in err, err
    kept = lines(csv_path)
    n = len(kept) - 1
    assert 64 <= n < 2000 and all(line.endswith(b"\r\n") for line in kept)
    rows = ex.read_rows(csv_path)
    assert [r["seed"] for r in rows] == list(range(n))
    assert ex.rows_match(ex.rerun_row(rows[-1]), rows[-1], history=False)
    assert not (out / f"{NAME}.json").exists()
    # --resume takes them all and carries on: one more row, then the hook stops it
    r = cli(*args, "--resume", crash_after=1)
    assert r.returncode == -signal.SIGKILL, r.stderr
    assert lines(csv_path)[: n + 1] == kept and len(lines(csv_path)) == n + 2


# --------------------------------------------------------------------------- the reorder buffer, Ray


def test_rows_reach_the_callback_in_task_order():
    seen = []
    buf = _InOrder(lambda i, row: seen.append((i, row["k"])))
    for i in (2, 4, 0, 3, 1):
        buf.put(i, {"k": i})
        assert [k for _, k in seen] == list(range(len(seen)))
    assert seen == [(i, i) for i in range(5)] and [r["k"] for r in buf.rows] == list(range(5))


def test_the_reorder_buffer_holds_only_the_rows_that_wait_for_an_earlier_one():
    buf = _InOrder(None, keep=False)
    for i in (1, 2, 3):
        buf.put(i, {"k": i})
    assert len(buf._waiting) == 3 and buf.rows is None
    buf.put(0, {"k": 0})
    assert not buf._waiting and buf.next == 4


@pytest.mark.filterwarnings("ignore::DeprecationWarning", "ignore::FutureWarning")
def test_ray_resumes_a_crashed_thread_run(crashed, reference, tmp_path):
    ray = pytest.importorskip("ray")
    import marl_ik_cpp as mik

    out = copy_of(crashed, tmp_path / "out")
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        cfg = mik.SolverConfig.paper_planar().replace(episodes=40)
        res = ex.workspace_sweep("planar", n=150, config=cfg, backend="ray", progress=False, out_dir=out,
                                 resume=True)
    finally:
        ray.shutdown()
    assert res.resumed == KILLED_AT
    for suffix in (".csv", ".json"):  # Ray batches finish in any order; the file is in task order
        assert (out / f"{NAME}{suffix}").read_bytes() == (reference / f"{NAME}{suffix}").read_bytes()
    assert np.array_equal(res.targets, planar_workspace(150))
