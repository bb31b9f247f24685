"""The package's layers: a subpackage imports only itself and the layers below it.

From the bottom: ``symbolic`` (the sympy derivation and the code generated from it) and
``solvers`` (the methods) import nothing else of granlib; ``runtime`` (worker processes, Dask)
only ``params``' error type; ``models`` the symbolic layer and the methods; ``studies`` the
models, the methods and the runtime; ``chapters`` (the book's helpers) everything below.  The
top-level modules are the foundation every layer may use (``params``: records and checks;
``reference``: the paper's printed numbers) and the command line, which nothing imports.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "granlib"

#: subpackage -> the granlib packages its modules may import (besides itself).
ALLOWED = {"symbolic": set(), "runtime": {"params"}, "solvers": set(),
           "models": {"params", "symbolic", "solvers"},
           "studies": {"params", "reference", "symbolic", "solvers", "models", "runtime"},
           "chapters": {"params", "reference", "symbolic", "solvers", "models", "runtime",
                        "studies"}}


def granlib_imports(path: Path, package: str) -> set:
    """The granlib modules ``path`` (a module of ``granlib.<package>``) imports, absolute."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "granlib"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: from the module's own package upwards
                base = ["granlib", package][: max(0, 2 - (node.level - 1))]
            elif node.module and node.module.split(".")[0] == "granlib":
                base = []
            else:
                continue
            if node.module:
                found.add(".".join(base + [node.module]))
            else:  # from .. import a, b: each name a module or an attribute of the package
                found |= {".".join(base + [a.name]) for a in node.names}
    return found


def _is_module(name: str) -> bool:
    """Whether ``granlib.x.y`` is a module or package of granlib (not an attribute)."""
    path = PACKAGE.joinpath(*name.split(".")[1:])
    return path.with_suffix(".py").exists() or path.is_dir()


def _allowed(name: str, allowed: set) -> bool:
    if any(name == a or name.startswith(a + ".") for a in allowed):
        return True
    # an attribute of the package itself (granlib.__version__, granlib.reached_modules)
    parent, _, _ = name.rpartition(".")
    return parent == "granlib" and not _is_module(name)


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_a_layer_imports_nothing_above_it(package):
    allowed = {f"granlib.{package}"} | {f"granlib.{p}" for p in ALLOWED[package]}
    modules = sorted((PACKAGE / package).glob("*.py"))
    assert modules, f"granlib/{package}/ has no modules"
    wrong = {f"{m.name}: {name}" for m in modules for name in granlib_imports(m, package)
             if not _allowed(name, allowed)}
    assert not wrong, f"granlib.{package} imports from above its layer: {sorted(wrong)}"


def test_the_import_scan_sees_relative_and_absolute_imports(tmp_path):
    module = tmp_path / "m.py"
    module.write_text("from . import _generated\nfrom .derivation import t\n"
                      "from .. import forces\nfrom ..params import ParameterError\n"
                      "import granlib.cli\nimport numpy\n")
    assert granlib_imports(module, "symbolic") == {
        "granlib.symbolic._generated", "granlib.symbolic.derivation", "granlib.forces",
        "granlib.params", "granlib.cli"}
    assert not _allowed("granlib.cli", set()) and not _allowed("granlib.models", set())
    assert _allowed("granlib.__version__", set())
    assert _allowed("granlib.models.single", {"granlib.models"})


def test_every_subpackage_has_its_rule():
    packages = {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists()}
    assert packages == set(ALLOWED), f"subpackages without a rule here: {packages - set(ALLOWED)}"
