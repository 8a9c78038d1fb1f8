"""The package's layers: every module imports only its own layer and the layers below it.

    algebra < models < kinematics < dynamics < reports < thesis < app (catalog, generate, cli)
    codegen: algebra only (printers and the IR know nothing of robots)

Read from the source with ``ast`` (nothing is imported): a module may not import a layer above
its own, a private name (``_x``) of another module, the package face ``derive`` itself (its
re-exports are for users), or a test module.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "derive"

RANK = {"algebra": 0, "models": 1, "kinematics": 2, "dynamics": 3, "codegen": 4, "reports": 5, "thesis": 6, "app": 7}
# what each layer may import besides itself: everything below, except that codegen sees algebra alone
ALLOWED = {layer: {other for other, r in RANK.items() if r < rank} for layer, rank in RANK.items()}
ALLOWED["codegen"] = {"algebra"}
APP = {"catalog", "generate", "cli", "moved", "__main__", "__init__"}


def layer_of(module: str) -> str:
    """``derive.dynamics.mass_matrix`` → ``dynamics``; the top-level modules are the app layer."""
    parts = module.split(".")
    if parts[0] != "derive":
        raise ValueError(module)
    if len(parts) == 1 or parts[1] in APP:
        return "app"
    if parts[1] not in RANK:
        raise KeyError(f"{module}: in no layer (add its folder to RANK in {Path(__file__).name})")
    return parts[1]


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def is_package(module: str) -> bool:
    return (ROOT / Path(*module.split(".")) / "__init__.py").is_file()


def imports(source: str, module: str, is_pkg: bool = False):
    """(line, imported module, names or None) for every import of ``source``, relative ones resolved."""
    tree = ast.parse(source)
    package = module if is_pkg else module.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name, None
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            yield node.lineno, target, [a.name for a in node.names]


def violations(source: str, module: str, is_pkg: bool = False, package_names=None) -> list[str]:
    """What is wrong with the imports of one module of the package (empty: nothing)."""
    own = layer_of(module)
    found = []
    for line, target, names in imports(source, module, is_pkg):
        where = f"{module}:{line}"
        top = target.split(".")[0]
        if top.startswith("test_") or top in ("conftest", "reference"):
            found.append(f"{where} imports the test module {target}")
            continue
        if top != "derive":
            continue
        targets = [target]
        if names is not None:
            for name in names:
                if name.startswith("_") and not name.startswith("__"):
                    found.append(f"{where} imports the private name {name} of {target}")
            # `from derive.x import y`: y may be a module of its own layer
            sub = [f"{target}.{n}" for n in names if package_names is None or f"{target}.{n}" in package_names]
            if sub:
                targets = sub
            elif target == "derive" and module != "derive":
                found.append(f"{where} imports {', '.join(names)} from the package face derive/__init__.py")
                continue
        for t in targets:
            if t == "derive":
                continue
            theirs = layer_of(t)
            if theirs != own and theirs not in ALLOWED[own]:
                found.append(f"{where} ({own}) imports {t} ({theirs}), a layer it may not see")
    return found


def package_modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py")) if "templates" not in p.parts}


def test_every_module_imports_only_downward_and_nothing_private():
    modules = package_modules()
    names = set(modules)
    found = []
    for module, path in modules.items():
        found += violations(path.read_text(encoding="utf-8"), module, path.name == "__init__.py", names)
    assert not found, "\n".join(found)


def test_every_module_is_in_a_layer():
    for module in package_modules():
        layer_of(module)  # raises for a folder that no layer holds


def test_no_test_module_imports_another_test_module():
    found = []
    for path in sorted((ROOT / "tests").rglob("*.py")):
        for line, target, _ in imports(path.read_text(encoding="utf-8"), "tests." + path.stem):
            if target.split(".")[0].startswith("test_"):
                found.append(f"{path.relative_to(ROOT)}:{line} imports {target}")
    assert not found, "\n".join(found)


@pytest.mark.parametrize("module, source, expected", [
    ("derive.kinematics.forward", "from derive.dynamics.mass_matrix import tau", "a layer it may not see"),
    ("derive.algebra.trig", "from derive.models import model", "a layer it may not see"),
    ("derive.codegen.emit", "from derive.kinematics.forward import fk", "a layer it may not see"),
    ("derive.reports.ops", "from derive.catalog import functions", "a layer it may not see"),
    ("derive.models.urdf", "from derive.models.loader import _psd", "private name _psd"),
    ("derive.thesis.outputs", "from ..dynamics.terms import _unit", "private name _unit"),
    ("derive.dynamics.mass_matrix", "from derive import load", "package face"),
    ("derive.dynamics.mass_matrix", "from test_dynamics_reference import rnea_np", "test module"),
    ("derive.reports.ops", "import derive.thesis.check", "a layer it may not see"),
])
def test_the_checker_finds_each_kind_of_violation(module, source, expected):
    found = violations(source, module, package_names=set(package_modules()))
    assert any(expected in f for f in found), found


@pytest.mark.parametrize("module, source", [
    ("derive.dynamics.mass_matrix", "from derive.kinematics.forward import local_transforms"),
    ("derive.dynamics.mass_matrix", "from derive.algebra import spatial"),
    ("derive.codegen.passes", "from derive.algebra.program import internal_symbol"),
    ("derive.cli", "from derive import catalog"),
    ("derive.thesis.sections_32", "from derive.dynamics import lagrange"),
])
def test_the_checker_accepts_downward_imports(module, source):
    assert violations(source, module, package_names=set(package_modules())) == []


def module_level_caches(source: str, module: str) -> list[str]:
    """Functions of a module memoised for the whole process (functools.cache, lru_cache): hidden state.

    A derivation that several users share belongs in an explicit object they pass on (a
    ``cached_property`` of it is fine: it lives and dies with that object).
    """
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for d in node.decorator_list:
                target = d.func if isinstance(d, ast.Call) else d
                name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
                if name in ("cache", "lru_cache"):
                    found.append(f"{module}:{node.lineno} {node.name} is memoised for the whole process")
    return found


def test_no_function_is_memoised_for_the_whole_process():
    found = []
    for module, path in package_modules().items():
        found += module_level_caches(path.read_text(encoding="utf-8"), module)
    assert not found, "\n".join(found)


@pytest.mark.parametrize("source", ["from functools import cache\n@cache\ndef f():\n    return 1\n",
                                    "import functools\n@functools.lru_cache(maxsize=4)\ndef f(x):\n    return x\n"])
def test_the_cache_finder_finds_both_spellings(source):
    assert module_level_caches(source, "derive.x")
