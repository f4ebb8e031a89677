"""The carry-over experiments: trajectories, many targets in sequence, many joints."""

import json
import signal

import numpy as np
import pytest

from _cli import script
from marl_ik_cpp.__main__ import main
from marl_ik_cpp import experiment as co


@pytest.mark.parametrize("shape", co.SHAPES)
def test_path_targets_are_the_spacing_apart_along_the_path(shape):
    pts = co.path_targets(shape, [0.5, 0.2, 0.3], 0.005, 100)
    steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert pts.shape == (100, 3)
    assert np.all(steps <= 0.005 + 1e-9) and np.median(steps) == pytest.approx(0.005, rel=1e-3)
    assert np.allclose(pts[:, 0], 0.5)  # in the y-z plane through the centre
    planar = co.path_targets(shape, [0.5, 0.2, 0.0], 0.02, 25, planar=True)
    assert np.allclose(planar[:, 2], 0.0)


def test_path_targets_refuse_bad_arguments_by_name():
    with pytest.raises(ValueError, match="shape must be one of line, circle, figure8"):
        co.path_targets("spiral", [0, 0, 0], 0.01, 10)
    with pytest.raises(ValueError, match="spacing must be > 0"):
        co.path_targets("line", [0, 0, 0], 0.0, 10)
    with pytest.raises(ValueError, match="longer than the curve"):
        co.path_targets("line", [0, 0, 0], 0.1, 10)


def test_a_trajectory_is_reached_in_a_few_samples_per_target_and_written(tmp_path):
    r = co.trajectory("baxter", shapes=("circle",), spacings=(0.02,), out_dir=tmp_path)
    rows = r.rows
    assert len(rows) == 25 and all(row["reached"] for row in rows)
    samples = [row["fk_evaluations"] for row in rows[10:]]
    # Measured: 1 sample for each of the last 15 targets but the last, which takes 2 (was a median <= 5).
    assert np.median(samples) <= 1 and max(samples) <= 2, samples
    doc = json.loads((tmp_path / "trajectory.json").read_text())
    assert doc["kind"] == "trajectory" and doc["rows"] == json.loads(json.dumps(rows))
    assert (tmp_path / "trajectory.csv").read_text().splitlines()[0].startswith("experiment,shape,spacing,solver")


def test_many_targets_and_many_joints_write_one_row_per_solver_and_target(tmp_path):
    r = co.many_targets("planar", n=12, peers=(), out_dir=tmp_path)
    assert [row["index"] for row in r.rows] == list(range(12))
    assert {s["solver"] for s in r.summary["last_third"]} == {"marl_ik_sequence"}
    j = co.many_joints((6, 12), n=3, peers=(), out_dir=tmp_path)
    assert {(row["joints"], row["solver"]) for row in j.rows} == {
        (k, s) for k in (6, 12) for s in ("marl_ik", "marl_ik_precise", "marl_ik_sequence")}
    assert all(row["reached"] for row in j.rows if row["solver"] != "marl_ik")


def test_the_command_line_runs_the_carryover_experiments(tmp_path, capsys):
    out = str(tmp_path)
    assert main(["experiment", "trajectory", "--robot", "planar", "--shapes", "line", "--spacings", "0.02",
                 "--out", out, "--quiet"]) == 0
    assert main(["experiment", "sequence", "--robot", "planar", "--n", "5", "--peers", "", "--out", out,
                 "--quiet"]) == 0
    assert main(["experiment", "joints", "--joints", "6", "--n", "2", "--peers", "", "--out", out, "--quiet"]) == 0
    for name in ("trajectory", "many_targets", "many_joints"):
        assert (tmp_path / f"{name}.csv").is_file() and (tmp_path / f"{name}.json").is_file()


def test_a_peer_in_the_sequence_experiment_is_counted_like_ours():
    pytest.importorskip("cmaes", reason="needs cmaes, the peers extra: pip install 'marl_ik_cpp[peers]'")
    r = co.many_targets("planar", n=4, peers=("cmaes",))
    peer = [row for row in r.rows if row["solver"] == "cmaes"]
    assert len(peer) == 4 and all(row["fk_evaluations"] > 0 and row["joint_travel"] > 0 for row in peer)
    assert [row["target"] for row in peer] == [row["target"] for row in r.rows if row["solver"] == "marl_ik_sequence"]


_SEQUENCE = """
import sys
from marl_ik_cpp import experiment as ex
run = dict(threads=2, progress=False, out_dir=sys.argv[1], resume=sys.argv[2] == "resume")
ex.many_targets("planar", n=12, peers=(), **run)
ex.many_joints((6,), n=4, peers=(), **run)
"""


def _rows_on_disk(path) -> int:
    return len(path.read_bytes().splitlines()) - 1


@pytest.mark.parametrize("killed_at", [5, 22])  # in the sequence of many_targets; in that of many_joints
def test_a_carryover_run_killed_within_a_sequence_resumes_to_the_same_files(tmp_path, killed_at):
    r = script(_SEQUENCE, tmp_path / "ref", "fresh")
    assert r.returncode == 0, r.stderr
    r = script(_SEQUENCE, tmp_path / "out", "fresh", crash_after=killed_at)
    assert r.returncode == -signal.SIGKILL, r.stderr
    name = "many_targets" if killed_at <= 12 else "many_joints"
    assert _rows_on_disk(tmp_path / "out" / f"{name}.csv") == killed_at - (12 if name == "many_joints" else 0)
    r = script(_SEQUENCE, tmp_path / "out", "resume")
    assert r.returncode == 0, r.stderr
    for name in ("many_targets", "many_joints"):
        for suffix in (".csv", ".json"):
            ref = (tmp_path / "ref" / f"{name}{suffix}").read_bytes()
            assert (tmp_path / "out" / f"{name}{suffix}").read_bytes() == ref


def test_a_resumed_sequence_starts_again_where_its_sequence_began(tmp_path):
    out = tmp_path / "out"
    r = script(_SEQUENCE.replace("ex.many_joints", "pass  # ex.many_joints"), out, "fresh", crash_after=5)
    assert r.returncode == -signal.SIGKILL, r.stderr
    res = co.many_targets("planar", n=12, peers=(), threads=2, progress=False, out_dir=out, resume=True)
    assert res.resumed == 0 and res.solves == 12  # 5 of the 12 rows were on disk: the sequence is solved again
    again = co.many_targets("planar", n=12, peers=(), threads=2, progress=False, out_dir=out, resume=True)
    assert again.resumed == 12 and again.rows == res.rows
