"""The packages import each other only the way data flows (DEVELOPERS.md, "Pipeline and layout").

Read from the source with ``ast`` (every import, deferred ones inside functions included), so a
new import against the flow fails here rather than in review.
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx

REPO = Path(__file__).resolve().parents[2]
PACKAGES = ("gaitkeeper", "compiler", "synthesis", "psp", "sim")
#: Which of our packages each package may import; ``gaitkeeper.errors``, ``gaitkeeper.fileio``,
#: ``gaitkeeper.interrupt``, ``gaitkeeper.usage`` and ``gaitkeeper.resources`` are leaf modules
#: everyone may use.
ALLOWED = {
    "compiler": set(),
    "synthesis": {"compiler"},
    "psp": set(),
    "sim": {"compiler", "synthesis", "psp"},
    "gaitkeeper": set(PACKAGES),
}
LEAVES = {"gaitkeeper.errors", "gaitkeeper.fileio", "gaitkeeper.interrupt", "gaitkeeper.usage",
          "gaitkeeper.resources"}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: inside the same package
                continue
            for alias in node.names:  # "from a import b": the module a.b when it is one, else a
                full = f"{node.module}.{alias.name}"
                base = REPO.joinpath(*full.split("."))
                found.add(full if base.with_suffix(".py").is_file() or base.is_dir() else node.module)
    return found


def _edges():
    for package in PACKAGES:
        for path in sorted((REPO / package).rglob("*.py")):
            module = ".".join(path.relative_to(REPO).with_suffix("").parts)
            for target in _imports(path):
                yield package, module, target


def test_packages_import_only_along_the_data_flow():
    bad = []
    for package, module, target in _edges():
        top = target.split(".")[0]
        if top not in PACKAGES or top == package or target in LEAVES:
            continue
        if package == "gaitkeeper" and module in LEAVES:
            bad.append(f"{module} imports {target} (a leaf module imports nothing of ours)")
        elif top not in ALLOWED[package]:
            bad.append(f"{module} imports {target}")
    assert not bad, "imports against the data flow:\n" + "\n".join(bad)


def test_no_import_cycles_between_packages():
    graph = nx.DiGraph()
    for package, module, target in _edges():
        top = target.split(".")[0]
        if top in PACKAGES and top != package and target not in LEAVES:
            graph.add_edge(package, top)
    assert nx.is_directed_acyclic_graph(graph), list(nx.simple_cycles(graph))


def test_the_old_homes_of_the_synthesis_stage_are_gone():
    assert not (REPO / "compiler" / "automata").exists()
    assert not (REPO / "compiler" / "synth.py").exists()
    assert not (REPO / "compiler" / "slugsin_reader.py").exists()
