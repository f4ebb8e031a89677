"""The carry-over experiments: trajectories, many targets in sequence, many joints."""

import json

import numpy as np
import pytest

from marl_ik_cpp.__main__ import main
from marl_ik_cpp.experiment import carryover as co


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
