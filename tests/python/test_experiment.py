"""The experiment layer: target sets, the four experiments, rows that re-run alone,
figures and report. Every case is small (a few ms per planar solve)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import marl_ik_cpp as mik
from marl_ik_cpp import experiment as ex
from marl_ik_cpp import plots, report
from marl_ik_cpp.experiment.resultfile import iter_json_rows
from marl_ik_cpp.backends import Task, run_tasks
from marl_ik_cpp.specs import config_from_dict, robot_from_spec, robot_spec
from marl_ik_cpp.targets import load_targets, planar_workspace, random_reachable, save_targets

# A short budget keeps every solve in the millisecond range.
FAST = {"episodes": 60}


@pytest.fixture(scope="module")
def fast_planar():
    return mik.SolverConfig.paper_planar().replace(**FAST)


# --------------------------------------------------------------------------- targets


def test_planar_workspace_is_deterministic_and_fills_the_annulus():
    a, b = planar_workspace(), planar_workspace()
    assert a.shape == (142, 3)
    assert np.array_equal(a, b)
    r = np.linalg.norm(a[:, :2], axis=1)
    assert np.all(a[:, 2] == 0.0)
    assert r.min() >= 0.05 and r.max() <= 0.95
    # equal area per point: the inner half of the annulus' area holds half the points
    mid = np.sqrt((0.05**2 + 0.95**2) / 2)
    assert abs(int((r <= mid).sum()) - 71) <= 1


def test_planar_workspace_scales_with_length_and_checks_arguments():
    assert np.allclose(planar_workspace(10, length=2.0), 2.0 * planar_workspace(10))
    with pytest.raises(ValueError, match="n must be >= 1"):
        planar_workspace(0)
    with pytest.raises(ValueError, match="r_min < r_max"):
        planar_workspace(5, r_min=0.5, r_max=0.4)


def test_every_workspace_target_is_reachable_by_the_planar_arm():
    assert np.linalg.norm(planar_workspace(), axis=1).max() < 1.0


@pytest.mark.parametrize("suffix", [".csv", ".txt", ".npy", ".json"])
def test_target_files_round_trip(tmp_path, suffix):
    t = random_reachable(mik.Robot.baxter_left_arm(), 4, seed=3)
    path = tmp_path / f"targets{suffix}"
    if suffix == ".npy":
        np.save(path, t)
    elif suffix == ".json":
        path.write_text(json.dumps({"targets": t.tolist()}))
    elif suffix == ".txt":
        path.write_text("# x y z\n" + "\n".join(" ".join(repr(float(v)) for v in row) for row in t))
    else:
        save_targets(path, t)
    assert np.array_equal(load_targets(path), t)


def test_two_column_target_files_get_z_zero(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("x,y\n0.1,0.2\n0.3,-0.4\n")
    assert np.array_equal(load_targets(path), [[0.1, 0.2, 0.0], [0.3, -0.4, 0.0]])


def test_bad_target_files_raise_with_the_file_and_line(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("x,y,z\n0.1,0.2,0.3\n0.1,oops,0.3\n")
    with pytest.raises(ValueError, match="bad.csv:3"):
        load_targets(path)
    with pytest.raises(FileNotFoundError):
        load_targets(tmp_path / "missing.csv")


# --------------------------------------------------------------------------- specs, configs, seeds


def test_robot_specs_rebuild_the_robots():
    assert robot_spec("planar") == {"kind": "planar", "n_joints": 6, "length": 1.0}
    assert robot_from_spec(robot_spec("planar:3:0.5")).n_joints == 3
    assert robot_from_spec(robot_spec("baxter")).name == "baxter_left_arm"
    with pytest.raises(ValueError, match="robot must be"):
        robot_spec("no-such-robot")
    with pytest.raises(TypeError, match="robot spec"):
        robot_spec(mik.Robot.planar())


def test_urdf_robot_spec(tmp_path):
    path = tmp_path / "baxter.urdf"
    path.write_text(mik.Robot.baxter_left_arm_urdf())
    spec = robot_spec(str(path), base_link="base", tip_link="left_wrist")
    assert robot_from_spec(spec).tip_link == "left_wrist"
    with pytest.raises(ValueError, match="base_link and tip_link"):
        robot_spec(str(path))


def test_config_dicts_round_trip():
    for cfg in (mik.SolverConfig.paper_planar(), mik.SolverConfig.paper_baxter()):
        assert config_from_dict(cfg.to_dict()).to_dict() == cfg.to_dict()
    with pytest.raises(ValueError, match="trace_mode must be one of"):
        config_from_dict({"trace_mode": "sticky"})
    with pytest.raises(ValueError, match="no field 'nope'"):
        config_from_dict({"nope": 1})


def test_row_seeds_depend_on_run_and_index_only():
    assert ex.row_seed(7, 0, 0) == 7
    assert ex.row_seed(7, 2, 5) == 7 + 2 * ex.SEED_STRIDE + 5


def test_rows_do_not_depend_on_threads_or_batching(fast_planar):
    spec, cfg = robot_spec("planar"), fast_planar.to_dict()
    targets = random_reachable(robot_from_spec(spec), 7, seed=4)
    tasks = [Task(spec, cfg, t.tolist(), 100 + i, {"i": i}) for i, t in enumerate(targets)]
    tasks.append(Task(spec, cfg, targets[0].tolist(), 5, {"i": 7}))  # a seed out of sequence
    a = run_tasks(tasks, threads=1, progress=False, batch_size=1)
    b = run_tasks(tasks, threads=2, progress=False, batch_size=3)
    assert a == b
    solo = mik.Solver(robot_from_spec(spec), fast_planar).solve(targets[3], seed=103)
    assert a[3]["q"] == list(solo.q) and a[3]["actions"] == solo.actions


def test_progress_bar_goes_to_stderr_only_when_asked(capsys, fast_planar):
    spec, cfg = robot_spec("planar"), fast_planar.to_dict()
    tasks = [Task(spec, cfg, [0.4, 0.2, 0.0], 1)]
    run_tasks(tasks, progress=True, desc="bar-test")
    assert "bar-test" in capsys.readouterr().err
    run_tasks(tasks, progress=False, desc="bar-test")
    assert capsys.readouterr().err == ""


def test_run_tasks_checks_its_arguments():
    with pytest.raises(ValueError, match="backend must be one of"):
        run_tasks([], backend="mpi")
    with pytest.raises(ValueError, match="threads must be >= 1"):
        run_tasks([], threads=0)
    with pytest.raises(ValueError, match="ray_address"):
        run_tasks([], ray_address="auto")


# --------------------------------------------------------------------------- experiments


def test_model_selection_grid(tmp_path, fast_planar):
    res = ex.model_selection("planar", config=fast_planar, tilings=(2, 4), alphas=(0.16, 0.05), goals=3, runs=2,
                             progress=False, out_dir=tmp_path, name="grid")
    assert len(res.rows) == 2 * 2 * 3 * 2
    assert [(c["tilings"], c["alpha"]) for c in res.cells] == [(2, 0.16), (2, 0.05), (4, 0.16), (4, 0.05)]
    assert all(c["n"] == 6 for c in res.cells)
    assert (res.best["tilings"], res.best["alpha"]) in [(c["tilings"], c["alpha"]) for c in res.cells]
    assert max(c["reached"] for c in res.cells) == res.best["reached"]
    # the same goal and run share a seed in every cell (common random numbers)
    seeds = {(r["run"], r["target_index"], r["seed"]) for r in res.rows}
    assert len(seeds) == 6
    for r in res.rows:
        assert r["config"]["tilings"] == r["tilings"] and r["config"]["alpha"] == r["alpha"]
    assert (tmp_path / "grid.csv").is_file() and (tmp_path / "grid.json").is_file()
    assert json.loads((tmp_path / "timings.json").read_text())["grid"]["solves"] == 24


def test_workspace_sweep_rows_rerun_alone_from_csv_and_json(tmp_path, fast_planar):
    res = ex.workspace_sweep("planar", n=6, config=fast_planar, seed=11, progress=False, out_dir=tmp_path,
                             name="sweep")
    assert [r["seed"] for r in res.rows] == [11 + i for i in range(6)]
    assert np.array_equal(res.targets, planar_workspace(6))
    assert res.summary["n"] == 6
    from_csv, from_json = ex.read_rows(res.paths["csv"]), ex.read_rows(res.paths["json"])
    assert from_json == res.rows
    for k in (0, 5):
        again = ex.rerun_row(from_csv[k])
        assert ex.rows_match(again, from_csv[k])
        assert ex.rows_match(again, res.rows[k])  # history too
        assert ex.rows_match(ex.rerun_row(from_json[k]), from_json[k])
        assert again["seed"] == from_csv[k]["seed"] and again["experiment"] == "sweep"


def test_rows_match_notices_a_change(fast_planar):
    res = ex.workspace_sweep("planar", n=1, config=fast_planar, progress=False)
    row = dict(res.rows[0])
    row["error"] += 1e-12
    assert not ex.rows_match(ex.rerun_row(res.rows[0]), row)


def test_workspace_sweep_on_a_target_file(tmp_path, fast_planar):
    path = tmp_path / "t.csv"
    save_targets(path, [[0.3, 0.2], [-0.5, 0.1]])
    res = ex.workspace_sweep("planar", targets=str(path), config=fast_planar, progress=False)
    assert [r["target"] for r in res.rows] == [[0.3, 0.2, 0.0], [-0.5, 0.1, 0.0]]


def test_repeatability_run_zero_is_the_sweep(fast_planar):
    sweep = ex.workspace_sweep("planar", n=5, config=fast_planar, seed=3, progress=False)
    rep = ex.repeatability("planar", n=5, runs=3, config=fast_planar, seed=3, progress=False)
    assert len(rep.rows) == 15 and len(rep.per_target) == 5 and len(rep.per_run) == 3
    for a, b in zip(sweep.rows, [r for r in rep.rows if r["run"] == 0]):
        assert ex.rows_match(a, b)
    s = rep.summary
    assert s["reached_all_runs"] == sum(p["reached_runs"] == 3 for p in rep.per_target)
    assert s["reached_per_run"] == [p["reached"] for p in rep.per_run]
    assert isinstance(s["same_targets_every_run"], bool)


def test_ablation_reports_table_2(tmp_path, fast_planar):
    res = ex.ablation("planar", goals=4, runs=2, config=fast_planar, progress=False, out_dir=tmp_path, name="abl")
    assert set(res.variants) == {"reward_guided", "no_reward_guided"}
    for name, v in res.variants.items():
        rows = [r for r in res.rows if r["variant"] == name]
        assert len(rows) == 8
        assert all(r["config"]["reward_guided"] == (name == "reward_guided") for r in rows)
        assert len(v["reached_per_run"]) == 2 and len(v["accumulated_abs_reward_per_goal"]) == 4
        assert v["reached_all_runs"] <= min(v["reached_per_run"])
        curve = v["budget_curve"]
        assert curve["budgets"][-1] == FAST["episodes"]
        assert curve["converged_mean"] == sorted(curve["converged_mean"])
        assert curve["converged_mean"][-1] == np.mean(v["converged_per_run"])
        for r in rows:
            assert r["accumulated_abs_reward"] == sum(abs(x) for x in r["history"]["accumulated_reward"])
    # same goals and seeds for both variants
    key = lambda r: (r["run"], r["target_index"], r["seed"], tuple(r["target"]))  # noqa: E731
    assert ({key(r) for r in res.rows if r["variant"] == "reward_guided"}
            == {key(r) for r in res.rows if r["variant"] == "no_reward_guided"})


def test_ablation_accepts_other_variants(fast_planar):
    res = ex.ablation("planar", goals=2, runs=1, config=fast_planar, progress=False,
                      variants={"acc": {"trace_mode": "accumulating"}})
    assert list(res.variants) == ["acc"]
    assert all(r["config"]["trace_mode"] == "accumulating" for r in res.rows)


def test_baxter_sweep_uses_the_baxter_preset_and_reruns():
    cfg = mik.SolverConfig.paper_baxter().replace(episodes=15)
    res = ex.workspace_sweep("baxter", n=2, config=cfg, progress=False)
    assert np.array_equal(res.targets, random_reachable(mik.Robot.baxter_left_arm(), 2, seed=0))
    assert res.rows[0]["config"]["tiles"] == [30, 6, 20]
    assert ex.rows_match(ex.rerun_row(res.rows[1]), res.rows[1])
    assert ex.default_config({"kind": "baxter_left_arm"}).to_dict() == mik.SolverConfig.paper_baxter().to_dict()


def test_experiments_check_their_arguments(fast_planar):
    with pytest.raises(ValueError, match="runs must be >= 1"):
        ex.repeatability("planar", n=2, runs=0, config=fast_planar, progress=False)
    with pytest.raises(ValueError, match="goals must be >= 1"):
        ex.ablation("planar", goals=0, config=fast_planar, progress=False)
    with pytest.raises(ValueError, match="tilings and alphas"):
        ex.model_selection("planar", tilings=(), config=fast_planar, progress=False)
    with pytest.raises(ValueError, match="shape"):
        ex.workspace_sweep("planar", targets=np.zeros((2, 4)), config=fast_planar, progress=False)
    with pytest.raises(ValueError, match="alpha"):
        ex.workspace_sweep("planar", n=1, config={**fast_planar.to_dict(), "alpha": 3.0}, progress=False)


# --------------------------------------------------------------------------- figures and report


def test_figures_and_report_from_the_files(tmp_path, fast_planar):
    kw = {"config": fast_planar, "progress": False, "out_dir": tmp_path}
    ex.model_selection("planar", tilings=(2, 4), alphas=(0.16,), goals=2, name="planar_grid", history=False, **kw)
    ex.workspace_sweep("planar", n=6, name="planar_sweep", **kw)
    ex.repeatability("planar", n=6, runs=2, name="planar_repeat", **kw)
    ex.ablation("planar", goals=3, runs=2, name="planar_ablation", **kw)
    ex.workspace_sweep("baxter", n=2, config=mik.SolverConfig.paper_baxter().replace(episodes=10),
                       progress=False, out_dir=tmp_path, name="baxter_sweep")
    figs = plots.make_all(tmp_path)
    names = {p.split("/")[-1] for p in figs}
    for expected in ("planar_grid_heatmap.png", "planar_sweep_workspace.png", "planar_sweep_example.png",
                     "planar_ablation_accumulated_reward.png", "planar_ablation_policy.png",
                     "planar_ablation_budget.png", "planar_repeat_workspace.png", "baxter_sweep_example.png",
                     "baxter_sweep_workspace.png", "planar_sweep_error_histogram.png"):
        assert expected in names
    for p in figs:
        with open(p, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    with open(report.write_report(tmp_path)) as f:
        text = f.read()
    assert "| experiment | paper | ours |" in text
    assert "129/142" in text and "9/20" in text and "15/150" in text
    assert "![planar workspace" in text
    assert "## What differs, and why" in text


def test_arm_points_end_at_the_tip():
    planar = {"kind": "planar", "n_joints": 6, "length": 1.0}
    q = [0.3, -0.2, 0.5, 0.1, -0.4, 0.2]
    pts = plots.arm_points(planar, q)
    assert pts.shape == (7, 3)
    assert np.allclose(pts[-1], mik.Robot.planar().fk(q))
    assert np.allclose(np.linalg.norm(np.diff(pts, axis=0), axis=1), 1 / 6)
    baxter = mik.Robot.baxter_left_arm()
    pts = plots.arm_points({"kind": "baxter_left_arm"}, baxter.rest)
    assert np.allclose(pts[-1], baxter.fk(baxter.rest))
    assert np.allclose(pts[1], baxter.origin)


# --------------------------------------------------------------------------- bounded memory


def test_without_keep_rows_an_experiment_holds_no_row_and_writes_the_same_files(tmp_path, fast_planar):
    kept = ex.repeatability("planar", n=5, runs=2, config=fast_planar, progress=False, out_dir=tmp_path / "a")
    streamed = ex.repeatability("planar", n=5, runs=2, config=fast_planar, progress=False, out_dir=tmp_path / "b",
                                keep_rows=False)
    assert streamed.rows is None and streamed.solves == 10 and len(kept.rows) == 10
    assert streamed.summary == kept.summary and streamed.per_target == kept.per_target
    for suffix in (".csv", ".json"):
        assert ((tmp_path / "a" / f"repeatability{suffix}").read_bytes()
                == (tmp_path / "b" / f"repeatability{suffix}").read_bytes())


def test_the_streamed_json_is_what_json_dump_of_the_whole_document_gives(tmp_path, fast_planar):
    res = ex.ablation("planar", goals=3, runs=2, config=fast_planar, progress=False, out_dir=tmp_path)
    doc = {"experiment": "ablation", "kind": "ablation", "marl_ik_cpp": mik.__version__, "summary": res.summary,
           "rows": res.rows}
    assert Path(res.paths["json"]).read_text() == json.dumps(doc, separators=(",", ":"))
    head, rows = iter_json_rows(res.paths["json"])
    assert head["summary"] == res.summary and list(rows) == res.rows


def test_summary_statistics_are_numpys_for_few_values_and_exact_beyond(monkeypatch):
    import math
    from fractions import Fraction

    from marl_ik_cpp.experiment import stats

    rng = np.random.default_rng(7)
    for n in (1, 2, 7, 130, 1000):
        x = rng.random(n) * 9.0
        s = stats.Series(x)
        assert s.mean() == float(x.mean()) and s.sd() == (float(x.std(ddof=1)) if n > 1 else 0.0)
        assert s.max == max(x.tolist()) and s.n == n
    monkeypatch.setattr(stats, "KEEP_VALUES", 64)  # beyond it the values are dropped: exact sums
    x = rng.random(1000) * 9.0
    s = stats.Series(x)
    exact = [Fraction(v) for v in x.tolist()]
    mean = sum(exact) / len(exact)
    assert s.mean() == float(mean)  # exactly rounded
    var = sum((v - mean) ** 2 for v in exact) / (len(exact) - 1)
    assert s.sd() == math.sqrt(float(var))
    assert abs(s.mean() - float(x.mean())) <= 1e-15 * s.mean()
    assert stats.Series().mean() is None and stats.Series().sd() is None
    assert stats.Series([2.0, float("inf")] * 64).mean() == float("inf")
    assert np.isnan(stats.Series([2.0, float("inf")] * 64).sd())


def test_a_task_list_makes_its_tasks_on_demand():
    spec, cfg = robot_spec("planar"), mik.SolverConfig.paper_planar().to_dict()
    big = ex.TaskBlock("sweep", spec, cfg, np.zeros((ex.SEED_STRIDE, 3)), 1, 5)
    small = ex.TaskBlock("sweep", spec, cfg, planar_workspace(3), 2, 0, {"variant": "v"})
    tasks = ex.TaskList([big, small])
    assert len(tasks) == ex.SEED_STRIDE + 6
    assert tasks[ex.SEED_STRIDE - 1].seed == 5 + ex.SEED_STRIDE - 1
    last = tasks[-1]
    assert last.seed == ex.SEED_STRIDE + 2 and last.labels == {"experiment": "sweep", "variant": "v", "run": 1,
                                                               "target_index": 2}
    assert [t.seed for t in tasks.after(ex.SEED_STRIDE + 2)] == [2, ex.SEED_STRIDE, ex.SEED_STRIDE + 1,
                                                                  ex.SEED_STRIDE + 2]
    assert tasks[ex.SEED_STRIDE].robot is spec and tasks[ex.SEED_STRIDE].config is cfg  # shared, not copied
    with pytest.raises(ValueError, match=r"^at most 1000000 targets per run, got 1000001$"):
        ex.TaskBlock("sweep", spec, cfg, np.zeros((ex.SEED_STRIDE + 1, 3)), 1, 0)
    with pytest.raises(ValueError, match=r"^runs must be >= 1, got 0$"):
        ex.TaskBlock("sweep", spec, cfg, planar_workspace(3), 0, 0)


def test_run_tasks_without_keep_rows_returns_none_and_hands_on_every_row(fast_planar):
    spec, cfg = robot_spec("planar"), fast_planar.to_dict()
    tasks = ex.TaskList([ex.TaskBlock("s", spec, cfg, planar_workspace(5), 1, 3)])
    seen = []
    assert run_tasks(tasks, threads=2, progress=False, batch_size=2, keep_rows=False,
                     on_row=lambda i, row: seen.append((i, row["seed"]))) is None
    assert seen == [(i, 3 + i) for i in range(5)]


def test_experiment_names_must_be_file_names(fast_planar, tmp_path):
    with pytest.raises(ValueError, match=r"^name must be a file name \(no path separator\), got 'a/b'$"):
        ex.workspace_sweep("planar", n=1, config=fast_planar, progress=False, out_dir=tmp_path, name="a/b")


def test_csv_cells_are_the_json_of_their_values():
    from marl_ik_cpp.experiment.resultfile import csv_value

    values = [True, False, 0, -7, 2**70, 0.1, -0.0, 5e-324, 1e300, float("nan"), float("inf"), [], [0.1, -2.5],
              [1, 2.0], [float("inf")], [[0.1]], {"b": 1, "a": [0.5]}, None, "text"]
    for v in values:
        expected = v if isinstance(v, str) else json.dumps(v, separators=(",", ":"), sort_keys=isinstance(v, dict))
        assert csv_value(v) == expected, v
