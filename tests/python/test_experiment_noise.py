"""The noise experiment (``experiment noise``, issue 18 item 6): a registered experiment whose
rows hold the true (noise-free) error of every solve, whose summary and checks follow from the
rows, and whose report section and figure render from the files alone."""

from __future__ import annotations

import csv
import json
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from _cli import cli

from marl_ik_cpp.__main__ import main
from marl_ik_cpp.experiment import MANIFEST_NAME, noise, registry
from marl_ik_cpp.specs import robot_from_spec

pytest.importorskip("scipy")
pytest.importorskip("cmaes")

BENCH = Path(__file__).resolve().parents[2] / "bench" / "noise.py"


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("noise")
    assert main(["experiment", "noise", "--quick", "--out", str(out), "--threads", "2", "--quiet"]) == 0
    return out


def _true_error(row) -> float:
    real = robot_from_spec(row["robot"])
    tip = np.asarray(real.fk(np.asarray(row["q"])), dtype=float) + np.array([row["drift"], 0.0, 0.0])
    t = np.asarray(row["target"], dtype=float)
    return float(np.linalg.norm(tip[: len(t)] - t))


def test_the_quick_run_writes_rows_of_every_arm_case_and_solver_with_their_true_errors(run_dir):
    doc = json.loads((run_dir / "noise.json").read_text())
    assert doc["kind"] == "noise" and (run_dir / "noise.csv").is_file() and (run_dir / MANIFEST_NAME).is_file()
    rows = doc["rows"]
    q = noise.QUICK
    per_arm = (len(noise.CASES) - 1) * (2 * q["n"] + q["cmaes_n"]) + q["drift_n"]  # drift: ours only
    assert len(rows) == len(noise.ARMS) * per_arm
    with open(run_dir / "noise.csv", newline="") as f:
        columns = next(csv.reader(f))
    for c in ("arm", "sigma", "glitch", "radius", "solver", "reported_reached", "true_error", "reported_error",
              "error_sd", "observations_of_final", "reason", "fk_evaluations", "joint_travel"):
        assert c in columns
    for r in rows:
        assert r["true_error"] == pytest.approx(_true_error(r), abs=1e-12)
        assert r["fk_evaluations"] >= r["observations_of_final"] >= 1
        if r["sigma"] > 0 and r["reported_reached"]:
            assert r["observations_of_final"] >= 3  # a noisy reached pose is confirmed
            assert r["error_sd"] == pytest.approx(r["sigma"] / np.sqrt(r["observations_of_final"]))


def test_the_summary_and_its_checks_follow_from_the_rows(run_dir):
    doc = json.loads((run_dir / "noise.json").read_text())
    rows, cells = doc["rows"], doc["summary"]["cells"]
    for c in cells:
        mine = [r for r in rows if (r["arm"], r["case"], r["solver"]) == (c["arm"], c["case"], c["solver"])]
        assert c["n"] == len(mine)
        assert c["truly_within"] == sum(r["true_error"] <= r["radius"] for r in mine)
        assert c["false_reached"] == sum(r["reported_reached"] and r["true_error"] > r["radius"] for r in mine)
        assert c["median_samples"] == np.median([r["fk_evaluations"] for r in mine])
    checks = {(x["arm"], x["case"], x["solver"]): x["check"] for x in doc["summary"]["checks"]}
    assert checks == noise.checks(cells)
    drift = [c for c in cells if c["case"] == "drift"]
    assert {c["solver"] for c in drift} == {"ours"} and len(drift) == len(noise.ARMS)
    for c in drift:  # after a 5 mm shift: every target observed, none falsely reached
        assert c["unobserved_reached"] == 0 and c["false_reached"] == 0 and checks[c["arm"], "drift", "ours"] == "pass"


def test_the_same_seed_gives_the_same_rows_on_one_thread_and_in_other_batches(run_dir):
    again = noise.noise_experiment(("planar",), cases=("glitch", "drift"), solvers=("ours", "broyden"), n=3,
                                   drift_n=3, seed=0, threads=1)
    old = [r for r in json.loads((run_dir / "noise.json").read_text())["rows"]
           if r["arm"] == "planar" and r["case"] in ("glitch", "drift") and r["solver"] in ("ours", "broyden")]
    assert len(again.rows) == len(old) == 3 + 3 + 3
    for a, b in zip(sorted(again.rows, key=lambda r: (r["case"], r["solver"], r["target_index"])),
                    sorted(old, key=lambda r: (r["case"], r["solver"], r["target_index"]))):
        assert {k: a[k] for k in noise.ROWS.fields} == {k: b[k] for k in noise.ROWS.fields}


def test_a_finished_run_resumes_without_solving_again(tmp_path):
    kw = dict(cases=("sigma_0.5",), solvers=("ours",), n=2, seed=3, out_dir=tmp_path)
    first = noise.noise_experiment(("baxter",), **kw)
    again = noise.noise_experiment(("baxter",), resume=True, **kw)
    assert again.resumed == again.solves == 2 and again.summary == first.summary


def test_a_run_killed_within_a_drift_sequence_resumes_to_the_same_files(tmp_path):
    args = ["experiment", "noise", "--quick", "--arms", "planar", "--solvers", "ours", "--cases", "sigma_0.5,drift",
            "--quiet"]
    assert cli(*args, "--out", tmp_path / "ref").returncode == 0
    killed = cli(*args, "--out", tmp_path / "out", crash_after=4)  # 3 of sigma_0.5, 1 of the drift sequence
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    assert cli(*args, "--out", tmp_path / "out", "--resume").returncode == 0
    for suffix in (".csv", ".json"):
        assert (tmp_path / "out" / f"noise{suffix}").read_bytes() == (tmp_path / "ref" / f"noise{suffix}").read_bytes()


def test_the_report_section_and_the_figure_render_from_the_files(run_dir):
    pytest.importorskip("matplotlib")
    assert main(["plot", str(run_dir), "--quiet"]) == 0
    assert (run_dir / "noise_error.png").is_file()
    report = (run_dir / "report.md").read_text()
    assert "## Beyond the paper: real sensing (noisy, glitching and drifting tips)" in report
    assert "| planar | 0.5 | 0 | 1 | ours | " in report and "| baxter | 0.5 | 0 | 0.1 | CMA-ES | " in report
    assert "**Drift.**" in report and "| continuum_3x40 | 0.1 | ours | 3 |" in report
    assert "![true error and samples against sigma](noise_error.png)" in report


def test_the_experiment_is_registered_with_its_command_step_section_and_figure():
    exp = registry.by_kind("noise")
    assert exp is noise.EXPERIMENT and [c.name for c in exp.commands] == ["noise"]
    assert exp.section == "noise" and exp.figure("error").file("noise") == "noise_error.png"
    from marl_ik_cpp import reproduce as rp

    assert "noise" in rp.reproduction_names(quick=True) and "noise" in rp.reproduction_names()


@pytest.mark.parametrize(("flags", "message"), [
    (["--arms", "mars"], "--arms: unknown arm 'mars'"),
    (["--cases", "sigma_7"], "--cases: unknown case 'sigma_7'"),
    (["--solvers", "newton"], "--solvers: unknown solver 'newton'"),
    (["--solvers", ","], "--solvers: none given"),
    (["--n", "0"], "argument --n: must be >= 1, got 0"),
    (["--drift-n", "x"], "argument --drift-n: expected an integer"),
])
def test_bad_flags_are_refused_naming_the_flag(flags, message, tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["experiment", "noise", "--quick", "--out", str(tmp_path / "out"), *flags])
    assert e.value.code == 2 and message in capsys.readouterr().err
    assert not (tmp_path / "out" / "noise.csv").exists()


def test_the_benchmark_prints_the_checks_from_the_experiments_rows():
    p = subprocess.run([sys.executable, str(BENCH), "--n", "2", "--arms", "planar", "--cases", "sigma_0,sigma_0.5"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "| planar | sigma_0 | 0 | 0 | 1 | ours | " in p.stdout
    assert any(line.startswith("| planar | sigma_0.5 | 0.5 |") and ("pass" in line or "FAIL" in line)
               for line in p.stdout.splitlines())
