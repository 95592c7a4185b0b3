"""No import cycles in the package: none between modules, none between its subpackages
(haac.run, haac.link, ...), counting the imports inside functions too (a lazy import is still a
dependency) but not those under ``if TYPE_CHECKING:`` (annotations only)."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "host" / "haac"


def _module_name(root, f):
    parts = list(f.relative_to(root.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _type_checking(node):
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or \
        (isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def import_graph(root):
    """{module: modules of the package it imports} for the package at `root` (a directory).
    ``from P import x`` depends on P.x where that is a module, else on P."""
    files = {_module_name(root, f): f for f in root.rglob("*.py")}
    graph = {}
    for mod, f in files.items():
        is_pkg = f.name == "__init__.py"
        found = set()

        def visit(node):
            for child in ast.iter_child_nodes(node):
                if isinstance(child, ast.If) and _type_checking(child):
                    for c in child.orelse:
                        visit_one(c)
                    continue
                visit_one(child)

        def visit_one(node):
            if isinstance(node, ast.Import):
                found.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = mod.split(".") if is_pkg else mod.split(".")[:-1]
                    base = base[:len(base) - node.level + 1]
                    src = ".".join(base + ([node.module] if node.module else []))
                else:
                    src = node.module
                for a in node.names:
                    found.add(f"{src}.{a.name}" if f"{src}.{a.name}" in files else src)
            visit(node)

        visit(ast.parse(f.read_text(), str(f)))
        deps = set()
        for name in found:
            while name and name not in files:
                name = name.rpartition(".")[0]
            if name and name != mod:
                deps.add(name)
        graph[mod] = deps
    return graph


def cycles(graph):
    """The strongly connected components of more than one node (Tarjan), each sorted."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def strong(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                strong(w)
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
            strong(v)
    return sorted(out)


def subpackage_graph(graph):
    """The graph between the package's first-level parts (haac.run, haac.errors, ...)."""
    def part(m):
        return ".".join(m.split(".")[:2])

    out = {}
    for m, deps in graph.items():
        out.setdefault(part(m), set()).update(part(d) for d in deps if part(d) != part(m))
    return out


def test_no_cycle_between_modules():
    assert cycles(import_graph(PACKAGE)) == []


def test_no_cycle_between_subpackages():
    assert cycles(subpackage_graph(import_graph(PACKAGE))) == []


def test_the_check_sees_a_cycle(tmp_path):
    """A lazy import back (run/fast.py <-> run/runner.py, as it was), a cycle through two
    subpackages (link -> run -> link), and what is not one: an import under TYPE_CHECKING, a
    module that imports a sibling through its package."""
    pkg = tmp_path / "haac"
    files = {
        "__init__.py": "",
        "run/__init__.py": "",
        "run/runner.py": "from haac.link import base\n\ndef run():\n    from haac.run import fast\n",
        "run/fast.py": "from haac.run.runner import run\n",
        "link/__init__.py": "from haac.link.base import Link\n",
        "link/base.py": "class Link: pass\n",
        "link/faults.py": "def go():\n    from haac.run import runner\n",
        "plant/__init__.py": "from haac.plant.rig import Rig\n",
        "plant/rig.py": "from typing import TYPE_CHECKING\nfrom haac.plant import rk4\n"
                        "if TYPE_CHECKING:\n    from haac.run.runner import run\nclass Rig: pass\n",
        "plant/rk4.py": "",
    }
    for rel, text in files.items():
        (pkg / rel).parent.mkdir(parents=True, exist_ok=True)
        (pkg / rel).write_text(text)
    g = import_graph(pkg)
    assert cycles(g) == [["haac.run.fast", "haac.run.runner"]]
    assert cycles(subpackage_graph(g)) == [["haac.link", "haac.run"]]
    assert "haac.run.runner" not in g["haac.plant.rig"] and "haac.plant" not in g["haac.plant.rig"]


HELP_PROBE = """
import runpy, sys
sys.argv = ["haac", *sys.argv[1:], "--help"]
try:
    runpy.run_module("haac", run_name="__main__")
except SystemExit:
    pass
print(" ".join(sorted({m.split(".")[0] for m in sys.modules} & {"matplotlib", "numba", "scipy"})))
"""


@pytest.mark.parametrize("command", ["sim", "paper", "sweep", "rig", "hil", "bench", "vib"])
def test_help_loads_no_plotting_or_compiler(command):
    """``haac X --help`` imports neither matplotlib nor numba nor scipy (the commands import them
    where they run)."""
    r = subprocess.run([sys.executable, "-c", HELP_PROBE, command], capture_output=True, text=True, check=True)
    assert r.stdout.splitlines()[-1] == ""
