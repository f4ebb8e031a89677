"""The package's floors (docs/architecture.md): no import circle in python/marl_ik_cpp and no
module importing from a floor above its own, found by walking every import statement (ast)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "python" / "marl_ik_cpp"

#: The floors, lowest first: a module may import its own floor and those below. A name ending
#: in ".*" stands for every module of that package; "x" alone is the package's __init__ or x.py.
LAYERS = [
    ("bindings", ["_core"]),
    ("the package and its helpers", ["__init__", "targets", "peer_goal", "peers", "specs", "display", "rows", "arms", "soft",
                                     "sim", "envs"]),
    ("execution", ["backends"]),
    ("experiments", ["experiment", "experiment.*"]),
    ("output: report and figures", ["report", "report.*", "plots", "plots.*"]),
    ("the reproduction", ["reproduce"]),
    ("the command line", ["__main__"]),
]


def modules(root: Path) -> dict[str, Path]:
    """Every module of the package under `root`, by dotted name relative to it ("" is not used:
    the root's __init__ is "__init__"; a sub-package's __init__ is the sub-package's name)."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__" and len(parts) > 1:
            parts = parts[:-1]
        out[".".join(parts)] = path
    out.setdefault("_core", root / "_core.pyi")  # the compiled bindings
    return out


def _resolve(name: str, level: int, current: str, is_package: bool) -> str | None:
    """The module (dotted, relative to the root) that `from <level dots><name>` refers to, or None
    for a module outside the package."""
    if level == 0:
        if not name.startswith("marl_ik_cpp"):
            return None
        rel = name[len("marl_ik_cpp"):].lstrip(".")
        return rel or "__init__"
    base = [] if current == "__init__" else current.split(".")
    if not is_package:
        base = base[:-1]
    base = base[: len(base) - (level - 1)] if level > 1 else base
    target = ".".join(base + ([name] if name else []))
    return target or "__init__"


def imports(root: Path) -> dict[str, set[str]]:
    """For every module, the package's modules it imports (anywhere in the file, also inside
    functions): ``from X import y`` counts as an import of X.y if that is a module, else of X."""
    mods = modules(root)
    known = set(mods)
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for mod, path in mods.items():
        if path.suffix != ".py":
            continue
        is_package = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [_resolve(a.name, 0, mod, is_package) for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(node.module or "", node.level, mod, is_package)
                if base is not None:
                    for a in node.names:
                        sub = f"{base}.{a.name}" if base != "__init__" else a.name
                        targets.append(sub if sub in known else base)
            graph[mod].update(t for t in targets if t is not None and t in known and t != mod)
    return graph


def layer_of(mod: str, layers=LAYERS) -> int:
    for k, (_, members) in enumerate(layers):
        for m in members:
            if mod == m or (m.endswith(".*") and mod.startswith(m[:-1])):
                return k
    raise AssertionError(f"module {mod!r} is in no layer of this test: add it to LAYERS and docs/architecture.md")


def upward_imports(graph: dict[str, set[str]], layers=LAYERS) -> list[str]:
    return sorted(f"{a} ({layers[layer_of(a, layers)][0]}) imports {b} ({layers[layer_of(b, layers)][0]})"
                  for a, targets in graph.items() for b in targets if layer_of(b, layers) > layer_of(a, layers))


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import circles: every strongly connected set of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_module_imports_from_a_layer_above_its_own():
    assert upward_imports(imports(PACKAGE)) == []


def test_there_is_no_import_circle():
    assert circles(imports(PACKAGE)) == []


def test_every_module_is_in_a_layer_and_the_report_and_plots_read_no_experiment_internals():
    graph = imports(PACKAGE)
    for mod in graph:
        layer_of(mod)
    for mod, targets in graph.items():
        if mod.split(".")[0] in ("report", "plots"):
            # the experiments' records and names only: their statistics, files and runs are theirs
            assert not {t for t in targets if t in ("experiment.stats", "experiment.run", "experiment.resultfile",
                                                     "experiment.tasks", "experiment.output")}, mod


def test_the_walk_finds_a_circle_and_an_upward_import(tmp_path):
    pkg = tmp_path / "marl_ik_cpp"
    (pkg / "experiment").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from . import targets\n")
    (pkg / "targets.py").write_text("def f():\n    from .experiment import sweep\n")  # upward, inside a function
    (pkg / "experiment" / "__init__.py").write_text("from .sweep import x\n")
    (pkg / "experiment" / "sweep.py").write_text("from .run import y\nx = 1\n")
    (pkg / "experiment" / "run.py").write_text("from marl_ik_cpp.experiment.sweep import x\ny = 2\n")
    graph = imports(pkg)
    assert graph["targets"] == {"experiment.sweep"}
    assert upward_imports(graph) == ["targets (the package and its helpers) imports experiment.sweep (experiments)"]
    assert circles(graph) == [["experiment.run", "experiment.sweep"]]


@pytest.mark.parametrize("mod", ["report", "plots", "reproduce", "__main__"])
def test_the_upper_floors_read_the_experiment_records(mod):
    graph = imports(PACKAGE)
    reach, todo = set(), [mod]
    while todo:
        m = todo.pop()
        for t in graph.get(m, ()):
            if t not in reach:
                reach.add(t)
                todo.append(t)
    assert "experiment.registry" in reach
