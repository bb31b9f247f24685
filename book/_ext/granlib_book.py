"""The book's Sphinx extension: its citation, constants as prose, the PDF's long tables, the
tables of the chapters' parameters.

``CITATION.cff`` at the repository root is the one record of how to cite granlib and the paper
it reproduces; the directive ``citation-cff`` turns it into the front page's text (the book's
citation, a BibTeX entry for it and the reproduced paper), so the two can never disagree.
The page is rebuilt when the file changes.

granlib documents its constants with ``#:`` comments in prose ("Per model: name -> help.");
napoleon reads the first line of a constant's docstring as ``type: description`` (Google
style), which turns such prose into a broken type reference.  The docstrings of module-level
data are therefore handed to autodoc as written (napoleon still formats functions and classes).

In the PDF, a table of more than 30 rows is a ``longtable`` whose columns Sphinx sets at the
width of their widest cell, headers included, without wrapping: a wide one runs into the
margin.  Such tables get column widths from their body cells (headers wrap above them).
sphinx-jupyterbook-latex numbers figures and equations per chapter in a book with parts
("(4.5)"); the HTML numbers them through the book ("(5)"), and so does the PDF again.
The directive ``chapter-parameters NAME`` is the table of a re-runnable chapter's parameters,
generated from ``granlib.chapter_params`` (the records the notebooks and ``python -m granlib
rerun`` check the values with), so the page on re-running cannot fall behind the notebooks.
An output that only a browser can show (an animation, an interactive plot: IPython's ``HTML``
object) falls back in print on its text form, ``<IPython.core.display.HTML object>``; the PDF
says instead that the output is in the HTML edition.
"""

from __future__ import annotations

import re
from pathlib import Path

import yaml
from docutils import nodes
from sphinx.application import Sphinx
from sphinx.transforms.post_transforms import SphinxPostTransform
from sphinx.util.docutils import SphinxDirective

CITATION_FILE = "CITATION.cff"


def load_citation(path: Path) -> dict:
    """The parsed ``CITATION.cff`` (a mapping of the Citation File Format 1.2.0)."""
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    if not isinstance(data, dict):
        raise ValueError(f"{path}: not a YAML mapping")
    return data


def person(author: dict) -> str:
    """``Given Family`` for a person, the name for an entity."""
    if "name" in author:
        return str(author["name"])
    return " ".join(str(author[k]) for k in ("given-names", "family-names") if k in author)


def bibtex_person(author: dict) -> str:
    """``Family, Given`` for a person, ``{Name}`` (kept as one) for an entity."""
    if "name" in author:
        return "{" + str(author["name"]) + "}"
    return ", ".join(str(author[k]) for k in ("family-names", "given-names") if k in author)


def released_year(data: dict) -> int:
    """The year of ``date-released`` (a YAML date or an ISO ``YYYY-MM-DD`` string)."""
    released = data["date-released"]
    return int(getattr(released, "year", None) or str(released)[:4])


def book_bibtex(data: dict, year: int) -> str:
    """A BibTeX ``@software`` entry for the book, from ``CITATION.cff``."""
    licences = data.get("license", [])
    licences = [licences] if isinstance(licences, str) else licences
    fields = [
        ("author", " and ".join(bibtex_person(a) for a in data["authors"])),
        ("title", "{" + str(data["title"]) + "}"),
        ("version", str(data.get("version", ""))),
        ("year", str(year)),
        ("license", ", ".join(licences)),
        ("note", "An executable book reproducing "
                 + data["references"][0]["title"]),
    ]
    body = ",\n".join(f"  {key:<8}= {{{value}}}" for key, value in fields if value)
    return "@software{granlib,\n" + body + "\n}"


def reference_text(ref: dict) -> str:
    """One line for a reference of ``CITATION.cff``: authors (year). Title. Journal."""
    authors = ", ".join(person(a) for a in ref.get("authors", []))
    parts = [f"{authors} ({ref['year']})." if "year" in ref else f"{authors}.",
             f"{ref['title']}."]
    if "journal" in ref:
        parts.append(f"{ref['journal']}.")
    return " ".join(parts)


class CitationCff(SphinxDirective):
    """``citation-cff``: how to cite the book, from ``CITATION.cff`` (no arguments)."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        path = Path(self.env.srcdir) / CITATION_FILE
        self.env.note_dependency(str(path))
        data = load_citation(path)
        year = released_year(data)
        authors = ", ".join(person(a) for a in data["authors"])
        cite = nodes.paragraph()
        cite += nodes.Text(f"{authors} ({year}). ")
        cite += nodes.emphasis(text=str(data["title"]))
        cite += nodes.Text(f", version {data['version']}." if "version" in data else ".")
        bibtex = book_bibtex(data, year)
        block = nodes.literal_block(bibtex, bibtex, language="bibtex")
        paper = data["references"][0]
        also = nodes.paragraph()
        also += nodes.Text("and the paper it reproduces: ")
        also += nodes.Text(reference_text(paper) + " ")
        if "url" in paper:
            also += nodes.reference(text=paper["url"], refuri=paper["url"])
        return [cite, block, also]


class ChapterParameters(SphinxDirective):
    """``chapter-parameters NAME``: the table of a chapter's parameters (name, type, default,
    allowed range, unit, meaning), generated from :mod:`granlib.chapter_params` -- the records
    the notebook's validation cell and ``python -m granlib rerun`` check the values with."""

    required_arguments = 1
    has_content = False

    def run(self) -> list[nodes.Node]:
        import granlib.chapter_params as schema

        self.env.note_dependency(schema.__file__)
        try:
            rows = schema.table_rows(self.arguments[0])
        except schema.ParameterError as exc:
            raise self.error(f"chapter-parameters: {exc}") from None
        header = ["name", "type", "default", "allowed", "unit", "meaning"]
        assert len(header) == len(schema.TABLE_COLUMNS)
        table = nodes.table(classes=["granlib-parameters"])
        group = nodes.tgroup(cols=len(header))
        table += group
        for _ in header:
            group += nodes.colspec(colwidth=1)
        head = nodes.thead()
        group += head
        head += self._row(header, code=())
        body = nodes.tbody()
        group += body
        for row in rows:
            # name and default as code (what a reader types); the others as text
            body += self._row(row, code=(0, 2))
        return [table]

    @staticmethod
    def _row(cells, code) -> nodes.row:
        row = nodes.row()
        for i, text in enumerate(cells):
            entry = nodes.entry()
            para = nodes.paragraph()
            para += nodes.literal(text, text) if i in code else nodes.Text(text)
            entry += para
            row += entry
        return row


#: Sphinx's LaTeX writer sets a table of more rows than this as a longtable.
LONGTABLE_ROWS = 30


class LongTableColumns(SphinxPostTransform):
    """LaTeX only: a long table's columns as wide as their longest body cell (in characters,
    at least 4 and at most 40), given to the writer as explicit widths so that cells wrap."""

    default_priority = 400
    builders = ("latex",)

    def run(self, **kwargs) -> None:
        for table in self.document.findall(nodes.table):
            if "colwidths-given" in table["classes"]:
                continue
            tgroup = next(iter(table.findall(nodes.tgroup)), None)
            body = next(iter(table.findall(nodes.tbody)), None)
            if tgroup is None or body is None:
                continue
            rows = [row for row in body.children if isinstance(row, nodes.row)]
            if len(rows) <= LONGTABLE_ROWS and "longtable" not in table["classes"]:
                continue
            colspecs = [c for c in tgroup.children if isinstance(c, nodes.colspec)]
            widths = [4] * len(colspecs)
            for row in rows:
                for i, entry in enumerate(row.children[:len(widths)]):
                    widths[i] = max(widths[i], min(40, len(entry.astext())))
            for colspec, width in zip(colspecs, widths, strict=True):
                colspec["colwidth"] = width
            table["classes"].append("colwidths-given")


#: The text form of an output only a browser shows (IPython's display objects).
BROWSER_ONLY_OUTPUT = re.compile(r"<IPython\.core\.display\.(HTML|Javascript|IFrame) object>")


class BrowserOnlyOutputs(SphinxPostTransform):
    """LaTeX only: a cell output whose text is ``<IPython.core.display.HTML object>`` becomes
    a sentence naming the HTML edition, where the output is."""

    default_priority = 400
    builders = ("latex",)

    def run(self, **kwargs) -> None:
        for block in list(self.document.findall(nodes.literal_block)):
            if BROWSER_ONLY_OUTPUT.fullmatch(block.astext().strip()):
                note = nodes.paragraph(classes=["granlib-browser-only"])
                note += nodes.emphasis(text="This output is interactive; it is shown in the "
                                            "HTML edition of the book.")
                block.replace_self(note)


_PROSE = "granlib_prose_docstring"


def _keep_data_docstring(app, what, name, obj, options, lines):
    """Before napoleon: remember the docstring of a module-level constant."""
    if what == "data":
        app.env.temp_data[_PROSE] = (name, list(lines))


def _restore_data_docstring(app, what, name, obj, options, lines):
    """After napoleon: put the constant's docstring back as written."""
    kept = app.env.temp_data.pop(_PROSE, None)
    if what == "data" and kept and kept[0] == name:
        lines[:] = kept[1]


def _number_through_the_book(app: Sphinx) -> None:
    """LaTeX: undo sphinx-jupyterbook-latex's ``numfig_secnum_depth = 2`` (after its handler);
    the environment, and so the HTML's numbers, were made with the book's own value, 0."""
    if app.builder.format == "latex":
        app.config.numfig_secnum_depth = 0


def setup(app: Sphinx) -> dict:
    app.connect("builder-inited", _number_through_the_book, priority=900)
    # napoleon's handler has the default priority (500)
    app.connect("autodoc-process-docstring", _keep_data_docstring, priority=400)
    app.connect("autodoc-process-docstring", _restore_data_docstring, priority=600)
    app.add_directive("citation-cff", CitationCff)
    app.add_directive("chapter-parameters", ChapterParameters)
    app.add_post_transform(LongTableColumns)
    app.add_post_transform(BrowserOnlyOutputs)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "1"}
