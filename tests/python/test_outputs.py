"""Outputs never destroy anything (issue 9): reproduce touches only the files it writes
(the manifest of the directory says which), a second writer on the same directory is
refused, temporary files never share a name, and --resume refuses rows of a robot
whose URDF file changed under the same path. Every solve is short."""

from __future__ import annotations

import json
import logging
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import marl_ik_cpp as mik
from _cli import cli, files
from marl_ik_cpp import experiment as ex
from marl_ik_cpp import reproduce as rp
from marl_ik_cpp.experiment import output, resultfile

FAST = ["--set", "episodes=20", "--quiet", "--threads", "2"]
NAME = "workspace_sweep"


class _Stop(Exception):
    pass


def stop_after_first_row(monkeypatch) -> None:
    """Makes every experiment stop (raise _Stop) right after its first row is on disk."""
    append = resultfile.ResultFile.append

    def append_then_stop(self, row):
        append(self, row)
        raise _Stop

    monkeypatch.setattr(resultfile.ResultFile, "append", append_then_stop)


# --------------------------------------------------------------------------- reproduce


def test_reproduce_keeps_user_files_that_share_a_name_prefix_with_its_own(tmp_path, monkeypatch):
    stop_after_first_row(monkeypatch)
    user = {"planar_sweep_notes.txt": b"my notes", "baxter_grid.backup.csv": b"a,b\n1,2\n",
            "planar_grid.csv.orig": b"x", "timings.json.tmp": b"mine"}
    for name, data in user.items():
        (tmp_path / name).write_bytes(data)
    with pytest.raises(_Stop):
        rp.reproduce(tmp_path, quick=True, threads=2, progress=False, say=None)
    for name, data in user.items():
        assert (tmp_path / name).read_bytes() == data, name
    manifest = json.loads((tmp_path / ex.MANIFEST_NAME).read_text())
    assert not set(user) & set(manifest["files"])
    assert manifest["files"]["planar_grid.csv"] == "reproduce"
    assert (tmp_path / "planar_grid.csv").is_file()


def test_reproduce_refuses_a_report_md_it_did_not_write(tmp_path):
    (tmp_path / "report.md").write_text("# my own report\n")
    before = files(tmp_path)
    with pytest.raises(ex.ForeignFile, match=r"report\.md exists and was not written by marl_ik_cpp"):
        rp.reproduce(tmp_path, quick=True, threads=2, progress=False, say=None)
    after = files(tmp_path)
    assert after.pop(ex.LOCK_NAME) == b""  # only the (empty) lock file is new
    assert after == before
    r = cli("reproduce", "--quick", "--quiet", "--out", tmp_path)
    assert r.returncode == 2 and "error:" in r.stderr and "report.md" in r.stderr and "Traceback" not in r.stderr


def test_reproduce_deletes_and_says_it_replaces_only_an_earlier_reproductions_files(tmp_path, monkeypatch, caplog):
    ex.workspace_sweep("planar", n=2, config=mik.SolverConfig.paper_planar().replace(episodes=5), progress=False,
                       out_dir=tmp_path, name="mine")  # another experiment's files
    stop_after_first_row(monkeypatch)
    with pytest.raises(_Stop):
        rp.reproduce(tmp_path, quick=True, threads=2, progress=False, say=None)
    with ex.OutputDir(tmp_path, run="reproduce") as out:  # a full run's file, which a quick run does not write
        out.claim(["baxter_grid.csv"])
    (tmp_path / "baxter_grid.csv").write_text("stale\n")
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="marl_ik_cpp.experiment"), pytest.raises(_Stop):
        rp.reproduce(tmp_path, quick=True, threads=2, progress=False, say=None)
    said = " ".join(r.getMessage() for r in caplog.records)
    assert "replacing" in said and "of an earlier run" in said and "planar_grid.csv" in said, said
    assert not (tmp_path / "baxter_grid.csv").exists()  # an earlier reproduction's, not written again
    assert (tmp_path / "mine.csv").is_file() and (tmp_path / "mine.json").is_file()  # not reproduce's


def test_plot_refuses_to_overwrite_a_report_it_did_not_write(tmp_path):
    cfg = mik.SolverConfig.paper_planar().replace(episodes=5)
    ex.workspace_sweep("planar", n=2, config=cfg, progress=False, out_dir=tmp_path, name="planar_sweep")
    (tmp_path / "report.md").write_text("mine\n")
    r = cli("plot", tmp_path, "--quiet")
    assert r.returncode == 2 and "report.md exists and was not written by marl_ik_cpp" in r.stderr, r.stderr
    assert (tmp_path / "report.md").read_text() == "mine\n"


# --------------------------------------------------------------------------- one writer at a time

# The first run pauses after its first row until the file `go` exists (it holds the lock meanwhile).
_PAUSE = """
import sys, time
from pathlib import Path
from marl_ik_cpp.experiment import resultfile
ready, go = Path(sys.argv.pop(1)), Path(sys.argv.pop(1))
_append = resultfile.ResultFile.append
def _append_then_wait(self, row):
    _append(self, row)
    if not ready.exists():
        self.sync()
        ready.touch()
        deadline = time.monotonic() + 60
        while not go.exists() and time.monotonic() < deadline:
            time.sleep(0.01)
resultfile.ResultFile.append = _append_then_wait
from marl_ik_cpp.__main__ import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_second_sweep_on_the_same_out_is_refused_while_the_first_runs(tmp_path):
    out = tmp_path / "out"
    args = ["experiment", "sweep", "--n", "40", *FAST, "--out", str(out)]
    ready, go = tmp_path / "ready", tmp_path / "go"
    first = subprocess.Popen([sys.executable, "-c", _PAUSE, str(ready), str(go), *args], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not ready.exists():
            assert first.poll() is None and time.monotonic() < deadline, first.communicate()
            time.sleep(0.01)
        second = cli(*args[:-2], "--set", "episodes=21", "--out", out)
        assert second.returncode == 2, second.stderr
        assert f"another marl_ik_cpp run is writing to {out}" in second.stderr, second.stderr
        assert "Traceback" not in second.stderr
    finally:
        go.touch()
        _, err = first.communicate(timeout=60)
    assert first.returncode == 0, err
    doc = json.loads((out / f"{NAME}.json").read_text())
    assert len(doc["rows"]) == 40 and doc["summary"]["config"]["episodes"] == 20
    assert len((out / f"{NAME}.csv").read_bytes().splitlines()) == 41
    assert {r["config"]["episodes"] for r in doc["rows"]} == {20}
    # once the first has ended, the directory is free again
    assert cli(*args, "--resume").returncode == 0


def test_the_lock_is_reentrant_within_a_process_and_released_after(tmp_path):
    with ex.OutputDir(tmp_path, run="reproduce") as outer:
        with ex.OutputDir(tmp_path) as inner:
            assert inner.run == "reproduce"  # files claimed inside a reproduction are the reproduction's
        code = ("import sys; from marl_ik_cpp.experiment import OutputDir\n"
                "try:\n    OutputDir(sys.argv[1]).__enter__()\nexcept RuntimeError as e:\n    print(e); sys.exit(3)")
        busy = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True, timeout=60)
        assert busy.returncode == 3 and str(tmp_path) in busy.stdout
        assert outer.path == tmp_path
    free = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert free.returncode == 0, free.stdout


def test_atomic_writes_never_use_a_fixed_temporary_name(tmp_path):
    # the old fixed names are taken (by a directory, which a write to that name would fail on)
    for name in (f"{NAME}.json.tmp", f"{NAME}.csv.tmp", "timings.json.tmp", f"{NAME}.partial.jsonl.tmp"):
        (tmp_path / name).mkdir()
    cfg = mik.SolverConfig.paper_planar().replace(episodes=5)
    res = ex.workspace_sweep("planar", n=3, config=cfg, progress=False, out_dir=tmp_path)
    assert len(json.loads(Path(res.paths["json"]).read_text())["rows"]) == 3
    assert all((tmp_path / name).is_dir() for name in (f"{NAME}.json.tmp", "timings.json.tmp"))
    assert not list(tmp_path.glob(".*.tmp"))  # the unique temporaries are all renamed or removed


def test_a_damaged_manifest_is_refused_by_name(tmp_path):
    (tmp_path / ex.MANIFEST_NAME).write_text("{not json")
    with pytest.raises(ex.ForeignFile, match="is not a manifest of marl_ik_cpp"):
        ex.workspace_sweep("planar", n=1, progress=False, out_dir=tmp_path)


def test_an_output_path_that_is_a_file_is_refused_by_name(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(NotADirectoryError, match="exists and is not a directory"):
        output.OutputDir(tmp_path / "f").__enter__()


# --------------------------------------------------------------------------- resume and the robot's content


def _urdf(tmp_path: Path, spin_z: str) -> Path:
    text = (Path(__file__).parents[1] / "data" / "spin_slide.urdf").read_text()
    assert 'xyz="0 0 0.1"' in text
    path = tmp_path / "arm.urdf"
    path.write_text(text.replace('xyz="0 0 0.1"', f'xyz="0 0 {spin_z}"'))
    return path


@pytest.mark.parametrize("finished", [False, True])
def test_resume_refuses_the_rows_of_a_urdf_file_that_changed_under_the_same_path(tmp_path, finished):
    urdf = _urdf(tmp_path, "0.1")
    targets = tmp_path / "targets.csv"
    targets.write_text("x,y,z\n" + "".join(f"{0.05 * k},{0.2 - 0.03 * k},0.1\n" for k in range(6)))
    out = tmp_path / "out"
    args = ["experiment", "sweep", "--robot", urdf, "--base-link", "base", "--tip-link", "tip",
            "--targets", targets, *FAST, "--out", out]
    r = cli(*args) if finished else cli(*args, crash_after=3)
    assert r.returncode == (0 if finished else -signal.SIGKILL), r.stderr
    _urdf(tmp_path, "0.3")  # the same file, another joint origin
    before = files(out)
    r = cli(*args, "--resume")
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "cannot resume" in r.stderr and "robot" in r.stderr, r.stderr
    assert files(out) == before
    _urdf(tmp_path, "0.1")  # back as it was: the rows are this robot's again
    r = cli(*args, "--resume")
    assert r.returncode == 0, r.stderr


@pytest.mark.parametrize("command", [["experiment", "miscalibration", "--quick"],
                                     ["experiment", "trajectory", "--robot", "planar", "--spacings", "0.02"]])
def test_a_users_timings_json_is_refused_before_the_experiment_runs(tmp_path, command):
    # Issue 21, item 5: miscalibration ran fully, wrote its csv, json and manifest, then
    # exited 2 saying "nothing was written".
    (tmp_path / "timings.json").write_text('{"mine": 1}')
    r = cli(*command, "--out", tmp_path, "--quiet", timeout=60)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "timings.json exists and was not written by marl_ik_cpp" in r.stderr, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir() if not p.name.startswith(".")) == ["timings.json"]
    assert (tmp_path / "timings.json").read_text() == '{"mine": 1}'
