"""Why model-free (issue 13): perturbed ("true") arms, the model-based reference solvers,
and the miscalibration experiment: its rows, resume, the command line, the figure and the
report section (Ray == threads is in test_ray.py, on its cluster). Every run is small (a
few targets)."""

from __future__ import annotations

import json
import pickle
import signal

import numpy as np
import pytest

import marl_ik_cpp as mik
from _cli import cli, script
from marl_ik_cpp import experiment as ex
from marl_ik_cpp import reproduce as rp
from marl_ik_cpp.specs import robot_from_spec, robot_spec
from marl_ik_cpp.experiment import miscalibration as mc
from marl_ik_cpp.report.miscalibration import leaves_radius, miscalibration_section

SMALL = {"perturbations": (0.01, 0.1), "n": 2, "draws": 1, "progress": False}


@pytest.fixture(scope="module")
def cmaes_installed():
    """Skips a test that runs the experiment's CMA-ES solver when cmaes is missing; the
    perturbed arms and the model-based solvers are tested without it."""
    pytest.importorskip("cmaes", reason="needs cmaes, the peers extra (in [test]): pip install 'marl_ik_cpp[peers]'")


@pytest.fixture(scope="module")
def small_run(tmp_path_factory, cmaes_installed):
    """Both arms, two errors, two targets each, every solver, written to a directory."""
    out = tmp_path_factory.mktemp("miscal")
    return mc.miscalibration(**SMALL, threads=2, out_dir=out), out


# --------------------------------------------------------------------------- true arms


def test_a_perturbed_spec_rebuilds_the_perturbed_robot_and_pickles():
    spec = robot_spec("perturbed:0.05:1:baxter")
    assert spec == {"kind": "perturbed", "nominal": {"kind": "baxter_left_arm"}, "perturbation": 0.05, "seed": 1}
    arm = robot_from_spec(spec)
    assert arm.fingerprint == mik.perturbed_robot(mik.Robot.baxter_left_arm(), 0.05, 1).fingerprint
    again = pickle.loads(pickle.dumps(arm))
    assert again.fingerprint == arm.fingerprint
    q = np.full(7, 0.3)
    assert np.array_equal(again.fk(q), arm.fk(q))
    assert mc.true_arm_spec("continuum", 0.1, 2) == {"kind": "perturbed", "perturbation": 0.1, "seed": 2,
                                                    "nominal": {"kind": "continuum", "preset": "stiff_flop"}}


def test_perturbed_robot_refuses_a_bad_error_and_a_function_arm():
    with pytest.raises(ValueError, match=r"perturbation must be in \[0, 0.5\]"):
        mik.perturbed_robot(mik.Robot.baxter_left_arm(), 0.7, 0)
    f = mik.Robot.from_function(lambda q: np.array([q[0], 0.0, 0.0]), [-1.0], [1.0], origin=[0, 0, 0], reach=1.0)
    with pytest.raises(ValueError, match="has a 'function' model"):
        mik.perturbed_robot(f, 0.1, 0)
    with pytest.raises(ValueError, match="robot 'perturbed:0.1:baxter': a perturbed arm is perturbed:E:SEED:ROBOT"):
        robot_spec("perturbed:0.1:baxter")


def test_continuum_length_scale_and_phi_offset_from_python():
    arm = mik.Robot.continuum(sections=2, length_scale=[1.1, 0.9], phi_offset=[0.2, -0.1])
    p = arm.continuum_params
    assert p["length_scale"] == [1.1, 0.9] and p["phi_offset"] == [0.2, -0.1]
    assert mik.Robot.continuum(**p).fingerprint == arm.fingerprint
    assert mik.Robot.continuum(sections=2).continuum_params["phi_offset"] == []
    with pytest.raises(ValueError, match="phi_offset must have size 2, got 1"):
        mik.Robot.continuum(sections=2, phi_offset=[0.1])
    with pytest.raises(ValueError, match=r"length_scale\[0\] must be finite and > 0, got -1"):
        mik.Robot.continuum(sections=2, length_scale=[-1.0, 1.0])


# --------------------------------------------------------------------------- model-based solvers


def test_model_based_solvers_solve_the_model_and_the_corrected_one_the_true_arm():
    nominal = mik.Robot.baxter_left_arm()
    arm = mik.perturbed_robot(nominal, 0.05, 3)
    target = arm.fk(np.array([0.3, -0.4, 0.2, 1.0, 0.1, 0.5, 0.0]))
    r = mik.model_ik_solve(nominal, target)
    assert r.status == mik.ModelIkStatus.converged and r.error <= 1e-5 and r.observations == 0
    assert np.linalg.norm(arm.fk(r.q) - target) > 0.001  # the model is wrong by more than 1 mm
    c = mik.model_ik_corrected(nominal, arm, target, correction=mik.CorrectionSettings(radius=0.001))
    assert c.status == mik.ModelIkStatus.converged and c.error <= 0.001
    assert c.observations >= 2 and np.linalg.norm(arm.fk(c.q) - target) == pytest.approx(c.error, abs=1e-15)
    cc = mik.Robot.continuum_preset("stiff_flop")
    t = cc.fk(np.full(9, 0.05) + np.linspace(-0.008, 0.008, 9))
    d = mik.dls_solve(cc, t, mik.ModelIkSettings(restarts=5, seed=1))
    assert d.status == mik.ModelIkStatus.converged and d.model_evaluations > 0
    assert "ModelIkResult(status=converged" in repr(d)


def test_model_based_errors_are_value_errors_naming_the_argument():
    baxter = mik.Robot.baxter_left_arm()
    with pytest.raises(ValueError, match="tolerance must be > 0, got 0"):
        mik.ModelIkSettings(tolerance=0.0)
    with pytest.raises(ValueError, match="max_observations must be >= 1, got 0"):
        mik.CorrectionSettings(max_observations=0)
    with pytest.raises(ValueError, match="target must have size 3, got 4"):
        mik.model_ik_solve(baxter, [0.1, 0.2, 0.3, 0.4])
    with pytest.raises(ValueError, match="start must have size 7, got 2"):
        mik.kdl_lma_solve(baxter, [0.5, 0.2, 0.1], start=[0.0, 0.0])
    with pytest.raises(ValueError, match="kdl_lma_solve needs a KDL chain"):
        mik.kdl_lma_solve(mik.Robot.continuum_preset("3x40"), [0.0, 0.0, 0.1])
    with pytest.raises(ValueError, match="must have the joints of model"):
        mik.model_ik_corrected(baxter, mik.Robot.planar(), [0.5, 0.2, 0.1])
    assert mik.ModelIkSettings().to_dict()["restarts"] == 20


# --------------------------------------------------------------------------- the experiment


def test_rows_have_the_issues_columns_and_the_error_is_on_the_true_arm(small_run):
    res, out = small_run
    rows = res.rows
    assert len(rows) == 2 * 2 * len(mc.SOLVERS) * 2  # arms x e x solvers (six) x targets
    for col in ("arm", "perturbation", "solver", "error", "fk_evaluations", "joint_travel", "run", "target_index"):
        assert all(col in r for r in rows), col
    assert {r["arm"] for r in rows} == {"baxter", "continuum"}
    assert {r["solver"] for r in rows} == set(mc.SOLVERS)
    header = (out / "miscalibration.csv").read_text().splitlines()[0].split(",")
    assert header[:6] == ["experiment", "arm", "perturbation", "draw", "solver", "run"]
    assert len(ex.read_rows(out / "miscalibration.csv")) == len(rows)
    for r in rows:
        arm = robot_from_spec(r["robot"])
        assert r["robot"]["kind"] == "perturbed" and r["robot"]["perturbation"] == r["perturbation"]
        assert np.linalg.norm(arm.fk(r["q"]) - np.array(r["target"])) == pytest.approx(r["error"], abs=1e-12)
        assert r["within_1mm"] == (r["error"] <= 0.001) and r["within_8mm"] == (r["error"] <= 0.008)
        if r["solver"] == "model_based":
            assert r["fk_evaluations"] == 0 and r["model_evaluations"] > 0
        elif r["solver"] == "model_based_corrected":
            assert r["fk_evaluations"] >= 1 and r["model_evaluations"] > 0
        else:
            assert r["fk_evaluations"] > 0 and r["model_evaluations"] == 0


def test_a_ten_percent_error_puts_the_blind_model_based_answer_beyond_8mm_but_not_ours(small_run):
    rows = small_run[0].rows
    blind = [r for r in rows if r["solver"] == "model_based" and r["perturbation"] == 0.1]
    assert blind and all(r["error"] > 0.008 for r in blind if r["arm"] == "baxter")
    assert all(r["error"] > 0.001 for r in blind)
    ours = [r for r in rows if r["solver"] == "marl_ik"]
    assert all(r["within_1mm"] for r in ours)
    cases = small_run[0].summary["cases"]
    assert leaves_radius(cases, "baxter", [0.01, 0.1], "within_1mm") == 0.01


def test_the_experiment_checks_its_arguments():
    with pytest.raises(ValueError, match="arms must be some of baxter, continuum, got"):
        mc.miscalibration(["puma"], **SMALL)
    with pytest.raises(ValueError, match=r"perturbations must be relative errors in \[0, 0.5\]"):
        mc.miscalibration(**{**SMALL, "perturbations": (0.6,)})
    with pytest.raises(ValueError, match="n must be >= 1, got 0"):
        mc.miscalibration(**{**SMALL, "n": 0})
    with pytest.raises(ValueError, match="draws must be >= 1, got 0"):
        mc.miscalibration(**{**SMALL, "draws": 0})
    with pytest.raises(ValueError, match="radius must be > 0, got 0"):
        mc.miscalibration(**SMALL, radius=0.0)
    with pytest.raises(ValueError, match="solvers must be some of marl_ik, model_based"):
        mc.miscalibration(**SMALL, solvers=["lma"])
    with pytest.raises(ValueError, match="unknown solver 'lma'"):
        mc.solve_rows(mc.true_arm_spec("baxter", 0.0, 0), {"solver": "lma", "settings": {}}, [[0.5, 0.2, 0.1]], 0)


_SCRIPT = """
import sys
from marl_ik_cpp.experiment import miscalibration as mc
mc.miscalibration(["baxter"], perturbations=(0.05,), n=3, draws=2, threads=2, progress=False, out_dir=sys.argv[1],
                  resume=sys.argv[2] == "resume")
"""


@pytest.mark.usefixtures("cmaes_installed")
def test_an_interrupted_run_resumes_to_the_files_of_an_uninterrupted_one(tmp_path):
    assert script(_SCRIPT, tmp_path / "ref", "fresh").returncode == 0
    r = script(_SCRIPT, tmp_path / "out", "fresh", crash_after=9)
    assert r.returncode == -signal.SIGKILL, r.stderr
    assert len((tmp_path / "out" / "miscalibration.csv").read_text().splitlines()) == 1 + 9
    r = script(_SCRIPT, tmp_path / "out", "resume")
    assert r.returncode == 0, r.stderr
    for suffix in (".csv", ".json"):
        ref = (tmp_path / "ref" / f"miscalibration{suffix}").read_bytes()
        assert (tmp_path / "out" / f"miscalibration{suffix}").read_bytes() == ref, suffix


@pytest.mark.usefixtures("cmaes_installed")
def test_the_command_line_runs_it_and_names_bad_arguments(tmp_path):
    r = cli("experiment", "miscalibration", "--quick", "--arms", "continuum", "--perturbations", "0.05",
            "--quiet", "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "miscalibration.json").read_text())
    assert doc["kind"] == "miscalibration" and len(doc["rows"]) == len(mc.SOLVERS) * mc.QUICK["n"]
    r = cli("experiment", "miscalibration", "--arms", "puma", "--out", tmp_path / "x")
    assert r.returncode == 2 and "error: arms must be some of baxter, continuum" in r.stderr, r.stderr
    r = cli("experiment", "miscalibration", "--perturbations", "a,b", "--out", tmp_path / "x")
    assert r.returncode == 2 and "expected a comma-separated list" in r.stderr, r.stderr


def test_the_report_section_and_the_figure(small_run, tmp_path):
    res, out = small_run
    lines = miscalibration_section(out, {})
    text = "\n".join(lines)
    assert "## Beyond the paper: why model-free" in text
    assert "| e | ours | model-based | model-based, corrected | Broyden | least squares | CMA-ES |" in text
    assert "leaves the 1 mm radius already at the smallest e, e = 0.01" in text
    assert "### A soft rod without a model: PyElastica" in text and "examples/04_soft_rod_pyelastica.py" in text
    assert miscalibration_section(tmp_path, {}) == []  # no experiment, no section
    pytest.importorskip("matplotlib")
    from marl_ik_cpp import plots

    written = plots.make_all(out)
    assert str(out / "miscalibration_error.png") in written
    from marl_ik_cpp import report

    assert "why model-free" in report.build_report(out)


@pytest.mark.usefixtures("cmaes_installed")
def test_the_reproduction_runs_the_quick_version(tmp_path):
    res = mc.reproduce_miscalibration(tmp_path, quick=True, seed=0, run={"threads": 2, "progress": False},
                                      say=lambda text: None)
    assert res.solves == 2 * len(mc.PERTURBATIONS) * len(mc.SOLVERS) * mc.QUICK["n"] * mc.QUICK["draws"]
    assert (tmp_path / "miscalibration.json").is_file()
    assert "miscalibration" in rp.REPRODUCE_NAMES
