"""The Examples of granlib's docstrings (shown in the book's API reference) run and print what
they say (doctest), and the main entry points have one."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import granlib

MODULES = sorted(m.name for m in pkgutil.walk_packages(granlib.__path__, "granlib.")
                 if not any(part.startswith("_") for part in m.name.split(".")))

#: The entry points a reader meets first: each must show an example.
WITH_EXAMPLES = {
    "granlib.params": ["SinglePendulum", "ResistanceCoefficients"],
    "granlib.models.single": ["simulate_single"],
    "granlib.models.double": ["simulate_double"],
    "granlib.models.forces": ["immersed_volume"],
    "granlib.studies.energy": ["audit_single"],
    "granlib.studies.sensitivity": ["coefficient_sensitivity"],
    "granlib.studies.cases": ["run_case"],
}


@pytest.mark.parametrize("module", MODULES)
def test_docstring_examples_run(module):
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS,
                             report=False)
    assert result.failed == 0, f"{module}: {result.failed} of {result.attempted} examples fail"


@pytest.mark.parametrize("module", sorted(WITH_EXAMPLES))
def test_entry_points_have_examples(module):
    mod = importlib.import_module(module)
    finder = doctest.DocTestFinder()
    for name in WITH_EXAMPLES[module]:
        tests = finder.find(getattr(mod, name), f"{module}.{name}")
        assert any(t.examples for t in tests), f"{module}.{name}: no example in its docstring"
