"""Tests of the built PDF (``make pdf``: ``_build/latex/granlib.pdf``).

The PDF is read back with poppler's tools (``pdftotext``, ``pdfimages``, ``pdfinfo``) and its
LaTeX log is read for what TeX reports:

* it is a proper document: a title page, a table of contents, every chapter of ``_toc.yml``
  by its title, the bibliography, the index;
* the front page (the toc's root) opens the book under its own title, on the first page
  after the contents, and runs under it; from there on no running header or footer names
  the contents ("CONTENTS", the mark ``\\tableofcontents`` leaves);
* the chapters whose figures are interactive in the HTML (Animation, Explore) embed still
  images in print;
* the numbers the book computes are in it (the stopping times glued by the two model
  chapters, six decimals) and the equations carry the HTML's numbers (1) ... (N), N the
  number of labelled equations of the sources;
* every figure the pages show is embedded (as many images as the HTML's pages show figures,
  and as the LaTeX source includes);
* the code of the cells the HTML folds (tag ``hide-input``) is left out, visible code stays;
* TeX reported no error, no undefined reference or citation (the internal links resolve) and
  no overfull line: no text, table or equation runs into the margin;
* page images (``pdftoppm``, 40 dpi) are saved to ``_build/latex/pages/`` for review.

The build directory is ``_build`` unless ``GRANLIB_BOOK_HTML`` names a private build's HTML
directory (its parent holds ``latex/``), as for the browser test.  A PDF not built yet skips
in a plain ``pytest`` run and fails with ``GRANLIB_BUILT_TEST=1`` (``make test``, ``make
pdf-test``).
"""

from __future__ import annotations

import json
import os
import re
import subprocess
from functools import cache

import pytest
from test_book import BUILD, EXECUTED, ROOT, _toc_pages, expected_figures, glued

pytestmark = pytest.mark.built

LATEX = BUILD / "latex"
PDF = LATEX / "granlib.pdf"
LOG = LATEX / "granlib.log"
TEX = LATEX / "granlib.tex"
TOC = LATEX / "granlib.toc"
PAGE_IMAGES = LATEX / "pages"
REQUIRED = os.environ.get("GRANLIB_BUILT_TEST", "") not in ("", "0")


@pytest.fixture(scope="module", autouse=True)
def built_pdf():
    if not PDF.exists():
        if REQUIRED:
            pytest.fail(f"{PDF} is missing: run `make pdf`")
        pytest.skip(f"{PDF} not built (make pdf)")


def run(*command: str) -> str:
    return subprocess.run(command, check=True, capture_output=True, text=True).stdout


def normalise(text: str) -> str:
    """Text compared case-blind with typography undone: quotes, dashes, ligatures, hyphens
    broken over lines, runs of white space."""
    text = text.replace("\u00ad", "").replace("\ufb01", "fi").replace("\ufb02", "fl")
    text = re.sub(r"[\u2018\u2019]", "'", text)
    text = re.sub(r"[\u201c\u201d]", '"', text)
    text = re.sub(r"[\u2013\u2014\u2212]", "-", text)
    text = re.sub(r"-\n(?=\w)", "", text)
    return re.sub(r"\s+", " ", text).casefold()


@cache
def pdf_text(layout: bool = False) -> str:
    return run("pdftotext", *(["-layout"] if layout else []), str(PDF), "-")


@cache
def page_count() -> int:
    return int(re.search(r"^Pages:\s+(\d+)", run("pdfinfo", str(PDF)), re.M).group(1))


def page_text(first: int, last: int) -> str:
    return run("pdftotext", "-f", str(first), "-l", str(last), str(PDF), "-")


@cache
def pages() -> list[str]:
    """Each page's text (``pdftotext -layout``, which ends every page with a form feed)."""
    return pdf_text(layout=True).split("\f")[:page_count()]


def running_lines(page: str) -> tuple[str, str]:
    """A page's first and last lines of text: its running header (on a chapter's opening
    page, which has none, its first line) and its running footer; ``("", "")`` for a blank
    page."""
    lines = [line.strip() for line in page.splitlines() if line.strip()]
    return (lines[0], lines[-1]) if lines else ("", "")


def footer_number(footer: str) -> str | None:
    """The page number a footer prints (``2   Chapter 1. ...``, ``... 3``, ``iv``)."""
    match = (re.match(r"([ivxlc]+|\d+)(?=\s|$)", footer)
             or re.search(r"(?<=\s)([ivxlc]+|\d+)$", footer))
    return match.group(1) if match else None


@cache
def first_body_page() -> int:
    """The physical number of the page numbered 1 (arabic): the first after the contents,
    which are numbered i, ii, ..."""
    for number, page in enumerate(pages(), start=1):
        if footer_number(running_lines(page)[1]) == "1":
            return number
    raise AssertionError("no page of the PDF is numbered 1")


def chapter_pages(title: str) -> range:
    """The physical pages of the chapter titled ``title``, from the contents (``.toc``): from
    its first page to the page before the next chapter or part."""
    entries = re.findall(r"^\\contentsline \{(part|chapter)\}\{(.*)\}\{(\d+)\}\{[^}]*\}%?$",
                         TOC.read_text(), re.M)
    offset = first_body_page() - 1
    starts = [(normalise(re.sub(r"\\numberline \{[^}]*\}|\\[a-zA-Z]+ ?(\{\})?", "", text)),
               int(page) + offset) for _, text, page in entries]
    for k, (text, start) in enumerate(starts):
        if text == normalise(title):
            end = starts[k + 1][1] if k + 1 < len(starts) else page_count() + 1
            return range(start, end)
    raise AssertionError(f"chapter {title!r} not in {TOC}")


def source_title(docname: str) -> str:
    """A page's title as its source writes it: the first ``# `` heading, markup removed."""
    path = ROOT / f"{docname}.md"
    if path.exists():
        lines = path.read_text().splitlines()
    else:
        nb = json.loads((ROOT / f"{docname}.ipynb").read_text())
        lines = [line for cell in nb["cells"] if cell["cell_type"] == "markdown"
                 for line in "".join(cell["source"]).splitlines()]
    title = next(line[2:] for line in lines if line.startswith("# "))
    return re.sub(r"[`*]|\{[a-z]+\}", "", title).strip()


def labelled_equations() -> int:
    """Labelled display equations of the book's pages (``:label:`` of ``{math}``, ``$$ ... $$
    (label)``): the HTML numbers them 1 ... N through the book."""
    total = 0
    for docname in _toc_pages():
        path = ROOT / f"{docname}.md"
        if path.exists():
            texts = [path.read_text()]
        else:
            nb = json.loads((ROOT / f"{docname}.ipynb").read_text())
            texts = ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown"]
        for text in texts:
            total += len(re.findall(r"^:label:", text, re.M))
            total += len(re.findall(r"^\$\$\s*\([\w-]+\)\s*$", text, re.M))
    return total


def equation_tags(layout_text: str) -> tuple[set[int], list[str]]:
    """Equation numbers at the ends of lines of ``pdftotext -layout``: ``(5)`` -> 5; and the
    per-chapter ones (``(4.5)``), which the HTML never shows."""
    tags = {int(n) for n in re.findall(r"\((\d+)\)[ \t]*$", layout_text, re.M)}
    return tags, re.findall(r"\(\d+\.\d+\)(?=[ \t]*$)", layout_text, re.M)


def tex_problems(log: str) -> dict[str, list]:
    """What TeX's log reports against the PDF: errors, unresolved references or citations,
    and overfull lines ``(width in pt, where)``."""
    return {
        "errors": re.findall(r"^! .*", log, re.M),
        "unresolved": re.findall(r"^LaTeX Warning: (?:Reference|Citation|Hyper reference)"
                                 r" .*|^LaTeX Warning: There were undefined references.*",
                                 log, re.M),
        "overfull": [(float(w), where) for w, where in re.findall(
            r"^Overfull \\hbox \((.*?)pt too wide\) (.*)$", log, re.M)],
    }


def test_title_page_and_contents():
    first = normalise(page_text(1, 1))
    assert "granlib: a kinematic chain plunging into granular matter" in first, first[:200]
    front = normalise(page_text(1, 6))
    assert "contents" in front, "no table of contents in the first pages"
    assert page_count() > 50, f"only {page_count()} pages"


@pytest.mark.parametrize("docname", _toc_pages()[1:])
def test_every_chapter_by_its_title(docname):
    title = normalise(source_title(docname))
    assert title in normalise(pdf_text()), f"{docname}: title {title!r} not in the PDF"


def test_front_page_text_opens_the_book():
    """The root page's text opens the book, before Part I (under its own title: see
    :func:`test_front_page_opens_under_its_own_title`)."""
    root = _toc_pages()[0]
    first = next(p for p in (ROOT / f"{root}.md").read_text().split("\n\n")[1:]
                 if p.strip() and not p.startswith(("#", "`", ":", "|")))
    opening = normalise(first)[:60]
    text = normalise(pdf_text())
    assert opening in text, f"{root}: {opening!r} not in the PDF"
    assert "how to cite" in text and "@software{granlib," in text


def test_front_page_opens_under_its_own_title():
    """The first page after the contents starts with the root page's title, which the
    contents list too (Sphinx's writer takes it for the document's title and drops it;
    book/_ext/granlib_book.py sets it as an unnumbered chapter)."""
    title = normalise(source_title(_toc_pages()[0]))
    first = first_body_page()
    opening = normalise(pages()[first - 1]).strip()
    assert opening.startswith(title), (
        f"page {first}, the first after the contents, opens with {opening[:80]!r}, "
        f"not the front page's title {title!r}")
    assert title in normalise(page_text(1, first - 1)), "the contents do not list the front page"


def test_running_marks_after_the_contents_name_the_chapter():
    """No page after the contents runs under the contents' mark; the front page's own pages
    run under its title."""
    first = first_body_page()
    under_contents = [number for number, page in enumerate(pages(), start=1)
                      if number >= first and any(
                          re.search(r"\bcontents\b", line, re.I) for line in running_lines(page))]
    assert not under_contents, (
        f"pages after the contents (from page {first}) with 'CONTENTS' in their running "
        f"header or footer: {under_contents}")
    title = normalise(source_title(_toc_pages()[0]))
    footer = running_lines(pages()[first])[1]  # the front page's second page
    assert title in normalise(footer), f"page {first + 1}: footer {footer!r} names not {title!r}"


@pytest.mark.parametrize("docname", ["notebooks/animation", "notebooks/explore"])
def test_interactive_chapters_embed_still_images(docname):
    """The chapters whose figures are interactive in the HTML show still images in print:
    as many as the page pastes (the frame strips; the map and one case)."""
    expected = expected_figures(docname)
    assert expected >= 2, f"{docname}: {expected} figures pasted, still figures expected"
    span = chapter_pages(source_title(docname))
    rows = [line.split() for line in run("pdfimages", "-list", str(PDF)).splitlines()[2:]]
    images = sum(1 for row in rows if len(row) > 2 and row[2] == "image" and int(row[0]) in span)
    assert images == expected, (
        f"{docname} (pages {span.start}-{span.stop - 1}): {images} images, {expected} pasted")


def test_bibliography_and_indices():
    text = normalise(pdf_text())
    for heading in ("bibliography", "python module index", "index"):
        assert heading in text, f"no {heading!r} in the PDF"
    assert "impact of a planar kinematic chain with granular matter" in text
    assert "granlib.models.forces" in text and "resistance_force" in text  # the API reference


@pytest.mark.parametrize("notebook", ["single_pendulum", "double_pendulum"])
def test_glued_stopping_times_printed(notebook):
    values = glued(notebook)
    times = [t for t in values.get("stopping_times", []) if t is not None]
    assert times, f"{notebook}: no glued stopping_times in {EXECUTED}"
    text = pdf_text()
    missing = [f"{t:.6f}" for t in times if f"{t:.6f}" not in text]
    assert not missing, f"{notebook}: stopping times not in the PDF: {missing}"
    for key in ("t_stop_fast", "t_stop_slow"):  # the front page's table
        assert f"{values[key]:.6f}" in text, f"{notebook}::{key} not in the PDF"


def test_equations_numbered_as_in_the_html():
    expected = labelled_equations()
    assert expected >= 7, f"only {expected} labelled equations in the sources"
    tags, per_chapter = equation_tags(pdf_text(layout=True))
    missing = sorted(set(range(1, expected + 1)) - tags)
    assert not missing, f"equation numbers not in the PDF: {missing}"
    assert not per_chapter, f"equations numbered per chapter, not as in the HTML: {per_chapter}"


def test_every_figure_embedded():
    expected = sum(expected_figures(doc) for doc in _toc_pages() if doc.startswith("notebooks/"))
    assert expected > 0, f"no figures found in the executed notebooks of {EXECUTED}"
    included = len(re.findall(r"\\sphinxincludegraphics", TEX.read_text()))
    # one row per image drawn; its soft mask (alpha channel) is a row of type "smask"
    rows = [line.split() for line in run("pdfimages", "-list", str(PDF)).splitlines()[2:]]
    images = sum(1 for row in rows if len(row) > 2 and row[2] == "image")
    assert included == expected, f"the LaTeX includes {included} images, the pages show {expected}"
    assert images == expected, f"the PDF embeds {images} images, the pages show {expected}"


def test_folded_code_left_out_and_visible_code_kept():
    nb = json.loads((ROOT / "notebooks" / "single_pendulum.ipynb").read_text())
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    folded = [c for c in code if "hide-input" in c["metadata"].get("tags", [])]
    shown = [c for c in code if not {"hide-input", "remove-input", "remove-cell"}
             & set(c["metadata"].get("tags", []))]
    assert folded and shown
    text = normalise(pdf_text())

    def longest_line(cell) -> str:
        return normalise(max("".join(cell["source"]).splitlines(), key=len))

    leaked = [longest_line(c) for c in folded if longest_line(c) in text]
    assert not leaked, f"folded code printed: {leaked[:2]}"
    kept = [longest_line(c) for c in shown if longest_line(c) in text]
    assert kept, "no visible code cell of the single-pendulum chapter is in the PDF"


def test_tex_log_clean():
    problems = tex_problems(LOG.read_text(errors="replace"))
    assert not problems["errors"], f"TeX errors: {problems['errors'][:3]}"
    assert not problems["unresolved"], f"unresolved links: {problems['unresolved'][:5]}"


def test_nothing_runs_into_the_margin():
    overfull = tex_problems(LOG.read_text(errors="replace"))["overfull"]
    assert not overfull, (f"{len(overfull)} overfull lines in {LOG}, the widest "
                          f"{max(overfull)[0]} pt ({max(overfull)[1]})")


def test_page_images_for_review():
    PAGE_IMAGES.mkdir(exist_ok=True)
    for old in PAGE_IMAGES.glob("page-*.png"):
        old.unlink()
    run("pdftoppm", "-r", "40", "-png", str(PDF), str(PAGE_IMAGES / "page"))
    saved = sorted(PAGE_IMAGES.glob("page-*.png"))
    assert len(saved) == page_count(), f"{len(saved)} page images for {page_count()} pages"


# -- the checks themselves can fail ---------------------------------------------------------

def test_normalise_undoes_typography():
    assert normalise("The paper\u2019s \u201cmethod\u201d \u2013 re\u00adrun") == (
        "the paper's \"method\" - rerun")


def test_equation_tags_found_and_per_chapter_numbers_caught():
    text = "  F = ma ,                (5)\n see Eq. (3) in the text\n  x = 1    (4.5)  \n"
    assert equation_tags(text) == ({5}, ["(4.5)"])


def test_tex_problems_caught():
    log = ("! Undefined control sequence.\n"
           "LaTeX Warning: Reference `book/model:eq-x' on page 3 undefined on input line 9.\n"
           "Overfull \\hbox (24.45496pt too wide) in alignment at lines 4098--4126\n"
           "Underfull \\hbox (badness 10000) in paragraph at lines 1--2\n")
    problems = tex_problems(log)
    assert problems["errors"] == ["! Undefined control sequence."]
    assert len(problems["unresolved"]) == 1
    assert problems["overfull"] == [(24.45496, "in alignment at lines 4098--4126")]
    assert tex_problems("Overfull \\vbox (1pt too high)\n") == {
        "errors": [], "unresolved": [], "overfull": []}


def test_running_lines_and_page_numbers_read():
    page = ("granlib: a kinematic chain\n\n  text\n  2          Chapter 1. The bed\n")
    assert running_lines(page) == ("granlib: a kinematic chain", "2          Chapter 1. The bed")
    assert running_lines("\n  \n") == ("", "")
    assert footer_number("2          Chapter 1. The bed") == "2"
    assert footer_number("1.2. Symbols and units          7") == "7"
    assert footer_number("iv") == "iv"
    assert footer_number("CONTENTS                 i") == "i"
    assert footer_number("Dec 19, 2026") == "2026"
    assert footer_number("A kinematic chain plunging into sand") is None


def test_source_titles_read():
    assert source_title("book/intro") == "A kinematic chain plunging into sand"
    assert all(source_title(doc) for doc in _toc_pages())
