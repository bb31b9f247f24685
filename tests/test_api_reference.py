"""The API reference (``book/api/``): every module of granlib has its section, and in the
built book every public name -- ``granlib.__all__`` and each module's ``__all__`` -- has an
entry (the Python objects of the HTML's ``objects.inv``, the index Sphinx builds from the
docstrings).  A name without an entry is a name a reader cannot look up.

The source checks run with the unit tests; the built ones need ``make book`` (marker
``built``; ``GRANLIB_BOOK_HTML`` names a private build, as for the browser test).
"""

from __future__ import annotations

import importlib
import os
import pkgutil
import re
from pathlib import Path

import pytest
import yaml

import granlib

ROOT = Path(__file__).resolve().parents[1]
API = ROOT / "book" / "api"
HTML = Path(os.environ.get("GRANLIB_BOOK_HTML") or ROOT / "_build" / "html")
REQUIRED = os.environ.get("GRANLIB_BUILT_TEST", "") not in ("", "0")
AUTOMODULE = re.compile(r"^\.\. automodule:: (granlib(?:\.\w+)*)\s*$", re.M)


def public_modules() -> list[str]:
    """granlib's modules a user imports, in its subpackages too (and the subpackages
    themselves): every one but the generated code and ``__main__`` (a name starting with _)."""
    return sorted(m.name for m in pkgutil.walk_packages(granlib.__path__, "granlib.")
                  if not any(part.startswith("_") for part in m.name.split(".")))


def documented_modules() -> dict[str, str]:
    """``{module: page}`` for every ``automodule`` of the reference's pages."""
    found = {}
    for page in sorted(API.glob("*.md")):
        for module in AUTOMODULE.findall(page.read_text()):
            found[module] = f"book/api/{page.stem}"
    return found


def test_every_module_has_a_section():
    documented = documented_modules()
    missing = [m for m in public_modules() if m not in documented]
    assert not missing, f"modules without a section in book/api/*.md: {missing}"
    assert "granlib" in documented, "the package itself (granlib.__all__) has no section"


def test_every_reference_page_in_the_toc():
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    listed = set(re.findall(r"book/api/\w+", yaml.safe_dump(toc)))
    pages = {f"book/api/{p.stem}" for p in API.glob("*.md")}
    assert pages <= listed, f"reference pages not in _toc.yml: {sorted(pages - listed)}"


def test_automodule_pattern_finds_sections():
    text = "```{eval-rst}\n.. automodule:: granlib.models.forces\n   :members:\n```\n"
    assert AUTOMODULE.findall(text) == ["granlib.models.forces"]
    text = text.replace("granlib.models.forces", "granlib.symbolic.codegen")
    assert AUTOMODULE.findall(text) == ["granlib.symbolic.codegen"]


def test_public_modules_reach_into_subpackages():
    found = public_modules()
    assert {"granlib.symbolic", "granlib.symbolic.derivation", "granlib.models.forces",
            "granlib.studies", "granlib.chapters.explore"} <= set(found)
    assert not any("._" in m for m in found), found


# -- in the built book -----------------------------------------------------------------------

def inventory() -> dict[str, set[str]]:
    """``{role: {names}}`` of the Python objects in the built HTML's ``objects.inv``."""
    from sphinx.util.inventory import InventoryFile

    path = HTML / "objects.inv"
    if not path.exists():
        if REQUIRED:
            pytest.fail(f"{path} is missing: run `make book`")
        pytest.skip(f"{path}: book not built (make book)")
    with path.open("rb") as stream:
        inv = InventoryFile.load(stream, "", lambda base, uri: uri)
    return {role: set(entries) for role, entries in inv.items() if role.startswith("py:")}


def entries() -> set[str]:
    return set().union(*inventory().values())


@pytest.mark.built
def test_every_module_in_the_module_index():
    modules = inventory().get("py:module", set())
    missing = [m for m in ["granlib", *public_modules()] if m not in modules]
    assert not missing, f"modules not in the built module index: {missing}"


@pytest.mark.built
def test_every_name_of_granlib_all_has_an_entry():
    names = entries()
    missing = []
    for name in granlib.__all__:
        obj = getattr(granlib, name)
        full = f"{obj.__module__}.{obj.__qualname__}"
        if full not in names:
            missing.append(f"granlib.{name} ({full})")
    assert not missing, f"granlib.__all__ names without an entry in the reference: {missing}"


@pytest.mark.built
@pytest.mark.parametrize("module", public_modules())
def test_every_public_name_of_a_module_has_an_entry(module):
    names = entries()
    mod = importlib.import_module(module)
    public = getattr(mod, "__all__", None)
    if public is None:  # no __all__: what autodoc documents, the module's own public names
        public = [n for n, v in vars(mod).items() if not n.startswith("_")
                  and getattr(v, "__module__", None) == module]
    missing = [n for n in public if f"{module}.{n}" not in names
               and not any(f"{home}.{n}" in names for home in homes(mod, n))]
    assert not missing, (f"{module}: public names without an entry in the reference "
                         f"(a docstring or a #: comment is missing?): {missing}")


def homes(mod, name: str) -> list[str]:
    """The other granlib modules that hold the very object ``mod.name`` under that name: a
    name a module re-exports (``from .events import REGIME_NAMES``) is documented at home."""
    obj = getattr(mod, name)
    found = []
    for other in public_modules():
        if other != mod.__name__ and getattr(importlib.import_module(other), name, None) is obj:
            found.append(other)
    return found


def test_homes_of_a_reexported_name():
    import granlib.models.double
    import granlib.solvers.events

    assert "granlib.solvers.events" in homes(granlib.models.double, "REGIME_NAMES")
    assert "granlib.models.double" not in homes(granlib.models.double, "REGIME_NAMES")


@pytest.mark.built
def test_source_pages_link_to_entries_that_exist():
    """The "[docs]" links of the source pages (sphinx.ext.viewcode) land on an entry: a name
    listed in another module's ``__all__`` once made every name of its home module link to
    anchors of that other module, which do not exist."""
    import re

    pages = sorted((HTML / "_modules").rglob("*.html"))
    if not pages:
        pytest.skip(f"{HTML}: book not built (make book)")
    broken, ids = [], {}
    for page in pages:
        text = page.read_text(encoding="utf-8")
        for href, anchor in set(re.findall(r'href="([^"#]*\.html)#([^"]+)"', text)):
            target = (page.parent / href).resolve()
            if target not in ids:
                ids[target] = (set(re.findall(r'id="([^"]+)"', target.read_text(encoding="utf-8")))
                               if target.exists() else set())
            if anchor not in ids[target]:
                broken.append(f"{page.relative_to(HTML)} -> {href}#{anchor}")
    assert not broken, f"{len(broken)} source-page links to no entry: {broken[:5]}"
