"""The package's layers: a subpackage imports only itself and the layers below it.

``granlib/symbolic/`` (the sympy derivation and the code generated from it) is the bottom
layer: no module there imports another part of granlib, so the models, methods, studies and
book helpers depend on it and never the other way round.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "granlib"

#: subpackage -> the granlib packages its modules may import (besides itself).
ALLOWED = {"symbolic": set(), "runtime": {"params"}, "solvers": set()}


def granlib_imports(path: Path, package: str) -> set:
    """The granlib modules ``path`` (a module of ``granlib.<package>``) imports, absolute."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "granlib"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: from the module's own package upwards
                base = ["granlib", package][: max(0, 2 - (node.level - 1))]
                name = ".".join(base + ([node.module] if node.module else []))
                found.add(name)
            elif node.module and node.module.split(".")[0] == "granlib":
                found.add(node.module)
    return found


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_a_layer_imports_nothing_above_it(package):
    allowed = {f"granlib.{package}"} | {f"granlib.{p}" for p in ALLOWED[package]}
    modules = sorted((PACKAGE / package).glob("*.py"))
    assert modules, f"granlib/{package}/ has no modules"
    wrong = {f"{m.name}: {name}" for m in modules for name in granlib_imports(m, package)
             if not any(name == a or name.startswith(a + ".") for a in allowed)}
    assert not wrong, f"granlib.{package} imports from above its layer: {sorted(wrong)}"


def test_the_import_scan_sees_relative_and_absolute_imports(tmp_path):
    module = tmp_path / "m.py"
    module.write_text("from . import _generated\nfrom .derivation import t\n"
                      "from .. import forces\nfrom ..params import ParameterError\n"
                      "import granlib.cli\nimport numpy\n")
    assert granlib_imports(module, "symbolic") == {
        "granlib.symbolic", "granlib.symbolic.derivation", "granlib", "granlib.params",
        "granlib.cli"}
