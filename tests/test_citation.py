"""How to cite the book: ``CITATION.cff`` is valid, agrees with the package, the licence and the
book's bibliography, and the front page's citation is generated from it.

No validator of the Citation File Format is installed (``cffconvert`` is not a dependency, and
its schema would have to be fetched), so the rules of CFF 1.2.0 that matter here are checked
directly: the required keys, the allowed top-level keys, the shape of persons and entities, an
ISO date, SPDX licence identifiers, and the reference to the paper the book reproduces.
"""

from __future__ import annotations

import datetime
import importlib.util
import re
import tomllib
from pathlib import Path

import pytest
import yaml
from pybtex.database import parse_file
from pybtex.database.input.bibtex import Parser as BibParser

import granlib

ROOT = Path(__file__).resolve().parents[1]
CFF = ROOT / "CITATION.cff"

#: Top-level keys of CFF 1.2.0 (the schema's "properties"); the first four are required.
REQUIRED = ("cff-version", "message", "title", "authors")
ALLOWED = set(REQUIRED) | {
    "abstract", "commit", "contact", "date-released", "doi", "identifiers", "keywords",
    "license", "license-url", "preferred-citation", "references", "repository",
    "repository-artifact", "repository-code", "type", "url", "version"}
#: Licences the book uses (SPDX identifiers): the code's and the text's.
LICENCES = {"BSD-3-Clause", "CC-BY-4.0"}
#: The book's bibliography key of the paper it reproduces.
PAPER_KEY = "lee_marghitu_kinematic_chain"


@pytest.fixture(scope="module")
def cff() -> dict:
    # yaml's safe loader reads an unquoted 2026-12-14 as a date, as CFF means it
    return yaml.safe_load(CFF.read_text(encoding="utf-8"))


def person_or_entity_problems(author) -> list[str]:
    """What makes ``author`` neither a CFF person (``family-names``/``given-names``) nor an
    entity (``name``)."""
    if not isinstance(author, dict) or not author:
        return [f"{author!r} is not a mapping"]
    if "name" in author:
        return [] if isinstance(author["name"], str) and author["name"].strip() else [
            f"{author!r}: empty name"]
    if not any(isinstance(author.get(k), str) and author[k].strip()
               for k in ("family-names", "given-names")):
        return [f"{author!r}: no family-names or given-names"]
    return []


def test_required_and_allowed_keys(cff):
    missing = [k for k in REQUIRED if k not in cff]
    assert not missing, f"CITATION.cff lacks {missing}"
    unknown = sorted(set(cff) - ALLOWED)
    assert not unknown, f"CITATION.cff: keys CFF 1.2.0 does not define: {unknown}"
    assert cff["cff-version"] == "1.2.0"
    assert cff["type"] in ("software", "dataset")
    assert isinstance(cff["message"], str) and "cite" in cff["message"]


def test_authors(cff):
    assert isinstance(cff["authors"], list) and cff["authors"]
    problems = [p for a in cff["authors"] for p in person_or_entity_problems(a)]
    assert not problems, problems


def test_version_and_date_agree_with_the_package(cff):
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert str(cff["version"]) == granlib.__version__ == project["version"]
    assert isinstance(cff["date-released"], datetime.date), (
        f"date-released {cff['date-released']!r} is not an ISO date (YYYY-MM-DD)")


def test_licences_are_those_of_the_licence_file(cff):
    licences = cff["license"] if isinstance(cff["license"], list) else [cff["license"]]
    assert set(licences) == LICENCES, licences
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("BSD 3-Clause License")
    assert "Creative Commons Attribution 4.0 International" in text
    readme = (ROOT / "README.md").read_text()
    assert "BSD 3-Clause" in readme and "CC BY 4.0" in readme, "README: no word on the licences"


def test_the_reproduced_paper_is_the_first_reference(cff):
    """The paper as the book's bibliography has it: title, journal, year, authors."""
    paper = cff["references"][0]
    entry = parse_file(str(ROOT / "book" / "references.bib")).entries[PAPER_KEY]
    assert paper["type"] == "article"
    assert paper["title"] == entry.fields["title"]
    assert paper["journal"] == entry.fields["journal"]
    assert str(paper["year"]) == entry.fields["year"]
    assert [a["family-names"] for a in paper["authors"]] == [
        " ".join(p.last_names) for p in entry.persons["author"]]
    assert [a["given-names"] for a in paper["authors"]] == [
        " ".join(p.first_names + p.middle_names) for p in entry.persons["author"]]
    problems = [p for a in paper["authors"] for p in person_or_entity_problems(a)]
    assert not problems, problems
    assert re.match(r"https://", paper["url"])


def test_person_check_catches_bad_authors():
    assert person_or_entity_problems({"name": "granlib contributors"}) == []
    assert person_or_entity_problems({"family-names": "Lee", "given-names": "Seunghun"}) == []
    assert person_or_entity_problems({"orcid": "x"})
    assert person_or_entity_problems("Lee")
    assert person_or_entity_problems({"name": " "})


# -- the front page's citation, generated from CITATION.cff ---------------------------------

def book_extension():
    spec = importlib.util.spec_from_file_location(
        "granlib_book", ROOT / "book" / "_ext" / "granlib_book.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_front_page_cites_from_the_file():
    assert re.search(r"^```\{citation-cff\}\s*$", (ROOT / "book" / "intro.md").read_text(), re.M)


def test_bibtex_entry_from_the_file(cff):
    ext = book_extension()
    bibtex = ext.book_bibtex(cff, ext.released_year(cff))
    assert bibtex.startswith("@software{granlib,")
    assert f"{{{cff['title']}}}" in bibtex and f"{{{cff['version']}}}" in bibtex
    assert f"{{{cff['date-released'].year}}}" in bibtex
    assert "BSD-3-Clause, CC-BY-4.0" in bibtex
    parsed = list(BibParser().parse_string(bibtex).entries.values())[0]  # BibTeX that parses
    assert parsed.fields["title"].strip("{}") == cff["title"]
    line = ext.reference_text(cff["references"][0])
    assert line.startswith("Seunghun Lee, Dan B. Marghitu (2011). Impact of a Planar")
