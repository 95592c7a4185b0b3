"""Docstrings on the public API: every public module, class and function of the
package has one; in the subpackages and modules NUMPYDOC names (all of them: the drive and
protocol modules users script against, the subcommands and runs, the plants, simulations,
vibration analysis, identification, links, sweeps, monitor, web page, HIL runs, the rig
calibration, firmware images and updates, the engine and the package's small modules) they
are numpydoc-style: a function of two or more parameters has a Parameters section, and a
Parameters section names exactly the function's parameters (a public class's, its
__init__'s)."""

import ast
import re
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "host" / "haac"
NUMPYDOC = ("drive", "proto", "commands", "run", "plant", "sim", "vib", "ident", "link", "sweep", "monitor",
            "web", "hil", "__init__.py", "__main__.py", "calibration.py", "cli.py", "engine.py", "errors.py",
            "flash.py", "flash_canopen.py", "image.py", "jitable.py", "outdir.py", "progress.py")


def public_definitions(tree):
    """(qualified name, node) of the module and its public classes, functions and methods."""
    yield "<module>", tree
    for n in tree.body:
        if isinstance(n, (ast.FunctionDef, ast.ClassDef)) and not n.name.startswith("_"):
            yield n.name, n
            if isinstance(n, ast.ClassDef):
                for m in n.body:
                    if isinstance(m, ast.FunctionDef) and not m.name.startswith("_"):
                        yield f"{n.name}.{m.name}", m


def modules():
    for f in sorted(PACKAGE.rglob("*.py")):
        rel = f.relative_to(PACKAGE).as_posix()
        yield rel, ast.parse(f.read_text())


def test_every_public_definition_has_a_docstring():
    missing = [f"{rel}: {name}" for rel, tree in modules() for name, node in public_definitions(tree)
               if not ast.get_docstring(node)]
    assert missing == []


def parameters(fn):
    a = fn.args
    names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs if x.arg not in ("self", "cls")]
    if a.vararg:
        names.append("*" + a.vararg.arg)
    if a.kwarg:
        names.append("**" + a.kwarg.arg)
    return names


def documented(doc):
    m = re.search(r"^Parameters\n-+\n(.*?)(?:\n\n[A-Z][a-z]+\n-+\n|\Z)", doc, re.S | re.M)
    if m is None:
        return None
    names = []
    for line in m.group(1).splitlines():
        if line and not line.startswith(" "):
            names += [n.strip() for n in line.split(":")[0].split(",")]
    return names


def test_numpydoc_names_every_subpackage_and_module():
    """A subpackage or module added later is checked too: NUMPYDOC must name it."""
    entries = {p.name for p in PACKAGE.iterdir()
               if p.suffix == ".py" or (p.is_dir() and (p / "__init__.py").is_file())}
    assert sorted(entries - set(NUMPYDOC)) == []


def test_numpydoc_parameters_in_the_drive_and_protocol_modules():
    problems = []
    for rel, tree in modules():
        if rel.split("/")[0] not in NUMPYDOC:
            continue
        for name, node in public_definitions(tree):
            if not isinstance(node, ast.FunctionDef):
                continue
            doc = ast.get_docstring(node) or ""
            want = parameters(node)
            got = documented(doc)
            if got is None and len(want) >= 2:
                problems.append(f"{rel}: {name}: no Parameters section for {want}")
            elif got is not None and sorted(got) != sorted(want):
                problems.append(f"{rel}: {name}: Parameters {got} != signature {want}")
        for cls in (n for n in tree.body if isinstance(n, ast.ClassDef) and not n.name.startswith("_")):
            init = next((m for m in cls.body if isinstance(m, ast.FunctionDef) and m.name == "__init__"), None)
            if init is not None and len(parameters(init)) >= 2:
                got = documented(ast.get_docstring(cls) or "")
                if got is None or sorted(got) != sorted(parameters(init)):
                    problems.append(f"{rel}: {cls.name}: class Parameters {got} != __init__ {parameters(init)}")
    assert problems == []
