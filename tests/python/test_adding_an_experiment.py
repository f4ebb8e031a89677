"""Adding an experiment touches one new module and nothing else (docs/architecture.md,
"Adding an experiment"): a throwaway module, written outside the package and imported at
runtime, declares its record, and the command line, the reproduction, the figures and the
report pick it up from the registry alone."""

from __future__ import annotations

import importlib
import sys
import textwrap

import pytest

from marl_ik_cpp.__main__ import build_parser, main
from marl_ik_cpp.experiment import registry
from marl_ik_cpp.experiment.run import RunOptions

# The whole of the new experiment: a sweep of a few planar targets whose summary counts
# the reached, with its own report section and its own figure.
DEMO = '''
"""A demonstration experiment: a few planar targets, the reached counted."""
from marl_ik_cpp import SolverConfig
from marl_ik_cpp.experiment.registry import Command, Experiment, Figure, Step, register
from marl_ik_cpp.experiment.run import Execution, ExperimentResult, RunOptions, wrote_line
from marl_ik_cpp.experiment.tasks import TaskBlock, TaskList
from marl_ik_cpp.rows import SOLVER_ROWS
from marl_ik_cpp.specs import spec_and_config
from marl_ik_cpp.targets import planar_workspace


def demo(n=3, *, seed=0, name="demo", options=None, **run):
    opts = RunOptions.build(options, run, "demo")
    spec, cfg = spec_and_config("planar", SolverConfig.paper_planar().replace(episodes=20))
    execution = Execution(TaskList([TaskBlock(name, spec, cfg, planar_workspace(n), 1, seed)]), opts, name, "demo")
    reached = []
    execution.run(lambda row: reached.append(bool(row["reached"])))
    return execution.finish(ExperimentResult(name, "demo", None, {"n": n, "reached": sum(reached)}))


def _section(src):
    docs = src.docs_of_kind("demo")
    return [line for doc in docs for line in
            ("## Demonstration", "", f"{doc['experiment']}: reached {doc['summary']['reached']}/{doc['summary']['n']}",
             "", src.figure(doc["experiment"], "demo", "bars", "reached"), "")]


def _draw(doc, path, timings):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.bar(["reached", "missed"], [doc["summary"]["reached"], doc["summary"]["n"] - doc["summary"]["reached"]])
    fig.savefig(path)
    plt.close(fig)
    return str(path)


def _arguments(p):
    p.add_argument("--n", type=int, default=3)
    p.add_argument("--name", default="demo")


def _command(args, cli):
    return demo(args.n, seed=args.seed, name=args.name, options=cli.options)


def _lines(r, args):
    return [f"demo: reached {r.summary['reached']}/{r.summary['n']}", wrote_line(r)]


def _step(plan):
    r = demo(2 if plan.quick else 4, seed=plan.seed, name="demo", options=plan.options)
    plan.say(f"demo: reached {r.summary['reached']}/{r.summary['n']}")
    return r


EXPERIMENT = register(Experiment(
    name="demo", kind="demo", rows=SOLVER_ROWS, section=_section, figures=(Figure("bars", _draw),),
    commands=(Command("demo", "a demonstration experiment", _arguments, _command, _lines),),
    steps=(Step("demo", _step, order=1000),)))
'''


@pytest.fixture
def demo_module(tmp_path, monkeypatch):
    """The demonstration module, imported from a directory outside the package; the registry
    is restored afterwards."""
    monkeypatch.setattr(registry, "_EXPERIMENTS", dict(registry._EXPERIMENTS))
    (tmp_path / "mods").mkdir()
    (tmp_path / "mods" / "demo_experiment.py").write_text(textwrap.dedent(DEMO))
    monkeypatch.syspath_prepend(str(tmp_path / "mods"))
    module = importlib.import_module("demo_experiment")
    yield module
    sys.modules.pop("demo_experiment", None)


def test_the_command_line_runs_a_registered_experiment_and_plot_draws_it_into_the_report(demo_module, tmp_path,
                                                                                         capsys):
    pytest.importorskip("matplotlib")
    assert build_parser().parse_args(["experiment", "demo"]).which == "demo"
    out = tmp_path / "out"
    assert main(["experiment", "demo", "--n", "2", "--out", str(out), "--threads", "2"]) == 0
    said = capsys.readouterr().out
    assert said.startswith("demo: reached ") and f"wrote {out / 'demo.csv'} and {out / 'demo.json'}" in said
    assert main(["plot", str(out), "--quiet"]) == 0
    assert (out / "demo_bars.png").is_file()
    report = (out / "report.md").read_text()
    assert "## Demonstration" in report and "![reached](demo_bars.png)" in report


def test_the_reproduction_runs_a_registered_experiments_step(demo_module, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    from marl_ik_cpp import reproduce as rp

    assert rp.REPRODUCE_NAMES[-1] == "demo"  # after every built-in step (order 1000)
    monkeypatch.setattr(registry, "_EXPERIMENTS", {"demo": demo_module.EXPERIMENT})  # only this one, to be quick
    said = []
    done = rp.reproduce(tmp_path, quick=True, threads=2, progress=False, say=said.append)
    assert set(done.results) == {"demo"} and done.results["demo"].solves == 2
    assert said[0].startswith("demo: reached ") and (tmp_path / "demo.csv").is_file()
    assert done.figures == [str(tmp_path / "demo_bars.png")]
    assert "## Demonstration" in (tmp_path / "report.md").read_text()


def test_a_record_names_what_it_declares_or_is_refused(demo_module):
    exp = demo_module.EXPERIMENT
    assert exp.figure("bars").file("demo") == "demo_bars.png"
    with pytest.raises(KeyError, match="declares no figure 'heatmap'"):
        exp.figure("heatmap")
    with pytest.raises(ValueError, match="command 'grid' belongs to another experiment"):
        registry.register(registry.Experiment("other", "other", exp.rows, "paper", commands=(
            registry.Command("grid", "", lambda p: None, lambda a, c: None, lambda r, a: []),)))
    with pytest.raises(TypeError, match=r"demo\(\) got an unexpected keyword argument 'thread'"):
        demo_module.demo(2, thread=2)
    assert RunOptions.build(None, {"threads": 2}, "demo").threads == 2


def test_every_module_of_the_package_that_declares_a_record_is_registered():
    import marl_ik_cpp.experiment as ex

    names = {e.name for e in registry.experiments()}
    for info in __import__("pkgutil").iter_modules(ex.__path__):
        module = importlib.import_module(f"marl_ik_cpp.experiment.{info.name}")
        if hasattr(module, "EXPERIMENT"):
            assert module.EXPERIMENT.name in names, info.name
    assert {"model_selection", "workspace_sweep", "repeatability", "ablation", "continuum", "miscalibration",
            "trajectory", "many_targets", "many_joints"} <= names
