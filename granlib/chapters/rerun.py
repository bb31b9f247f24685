"""Re-run a chapter of the book with other parameters and read it as a page of the book.

``python -m granlib rerun single_pendulum -y "impact_velocities: [-2.0]"`` (or ``make rerun
NB=single_pendulum PARAMS="impact_velocities: [-2.0]"``):

1. the values are read (``-y`` YAML, ``-p NAME VALUE`` as papermill reads them, ``-f`` a YAML
   file) and checked with the chapter's rules (:func:`granlib.chapters.chapter_params.validate`)
   before anything starts: a bad value ends with one line naming the parameter and its range;
2. the notebook ``notebooks/<chapter>.ipynb`` is executed by papermill with them, on the
   kernel ``python3`` of this Python (as ``make book`` runs it), in a working folder of the
   run's own (``work/``: what the chapter writes beside itself, its data files, lands there
   and not over the book's);
3. the executed notebook is rendered by Sphinx with the book's own configuration (``_config.yml``:
   sphinx-book-theme, MathJax served locally, the book's style sheet, myst-nb's glue) as a
   one-page book whose first lines state the parameters of the run.

Both are kept in ``_build/rerun/<chapter>-<digest>/``: the executed ``<chapter>.ipynb`` and
``html/``, the digest being that of the parameters changed (the same values, the same folder;
other values, another folder).  A cross-reference to another chapter, an equation or a figure
of another page cannot resolve in a one-page build: it becomes the target's title or number as
plain text (the number as the built book has it, when it is built), without a warning.

A notebook that fails during its execution ends the command with one line naming the cell and
the error, and the partial notebook is kept.  Ctrl-C or SIGTERM stop the kernel, say so in one
line and exit with 130 or 143.
"""

from __future__ import annotations

import copy
import hashlib
import json
import os
import re
import shutil
import signal
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..params import ParameterError

__all__ = ["ROOT", "RerunError", "RerunResult", "rerunnable", "read_parameters",
           "notebook_defaults", "parse_value", "output_folder", "rerun", "execute", "render",
           "add_parser", "run", "setup"]

#: The repository: the notebooks, ``_config.yml`` and ``_build`` are found from here.
ROOT = Path(__file__).resolve().parents[2]

#: Exit codes: bad input, a failed notebook or page, interrupted by SIGINT / SIGTERM.
EXIT_USAGE, EXIT_FAILURE, EXIT_INTERRUPTED, EXIT_TERMINATED = 2, 1, 130, 143

#: A cell may run this long (s): the book's ``execute.timeout``.
CELL_TIMEOUT = 600


class RerunError(Exception):
    """A re-run that cannot go on: one line for the user, and the exit code."""

    def __init__(self, message: str, code: int = EXIT_FAILURE):
        super().__init__(message)
        self.code = code


class _Terminated(BaseException):
    """SIGTERM, raised in the main thread like KeyboardInterrupt is for SIGINT."""


@dataclass
class RerunResult:
    """What :func:`rerun` made.

    Attributes
    ----------
    chapter : str
        The chapter (its notebook's name).
    changed : dict
        The parameters given, normalised (the others have the book's values).
    values : dict
        Every parameter of the run, normalised.
    folder, notebook, html : Path
        The run's folder, the executed notebook in it, the HTML page (None without render).
    seconds : dict
        Wall time of ``"execute"`` and ``"render"`` (s).
    warnings : list of str
        Sphinx's warnings while rendering (none expected).
    """

    chapter: str
    changed: dict
    values: dict
    folder: Path
    notebook: Path
    html: Path | None = None
    seconds: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)


# -- the values -------------------------------------------------------------------------------

def rerunnable(root: Path = ROOT) -> list[str]:
    """The chapters that can be re-run: those of :mod:`granlib.chapters.chapter_params` whose
    notebook is in ``root/notebooks``."""
    from .chapter_params import CHAPTER_NAMES

    return sorted(n for n in CHAPTER_NAMES if (root / "notebooks" / f"{n}.ipynb").is_file())


def _chapter_name(name: str, root: Path) -> str:
    """``single_pendulum``, ``single_pendulum.ipynb`` or ``notebooks/single_pendulum.ipynb``
    -> ``single_pendulum``, if it can be re-run; else one line naming those that can."""
    stem = Path(str(name)).name
    stem = stem[:-len(".ipynb")] if stem.endswith(".ipynb") else stem
    if not (root / "notebooks").is_dir():
        raise ParameterError(f"no notebooks folder in {root}: rerun needs a checkout of "
                             f"granlib's repository (its notebooks and _config.yml)")
    known = rerunnable(root)
    if stem not in known:
        raise ParameterError(f"chapter must be one of {', '.join(known)} (got {name!r}; the "
                             f"other chapters have no parameters to change)")
    return stem


def parse_value(text: str):
    """A ``-p NAME VALUE`` value as papermill reads it: ``True``, ``False``, ``None``, an int,
    a float, else the string -- except that a value starting with ``[`` or ``{`` is read as
    YAML (a list or a dict; papermill would pass the string, which no chapter takes)."""
    stripped = text.strip()
    if stripped[:1] in ("[", "{"):
        return _yaml_mapping(f"{{value: {stripped}}}", f"-p value {text!r}")["value"]
    if text in ("True", "False", "None"):
        return {"True": True, "False": False, "None": None}[text]
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _yaml_mapping(text: str, where: str) -> dict:
    import yaml

    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ParameterError(f"{where} is not valid YAML ({problem})") from None
    if data is None:
        return {}
    if not isinstance(data, dict) or not all(isinstance(k, str) for k in data):
        raise ParameterError(f"{where} must be a YAML mapping of parameter name -> value "
                             f"(got {text!r})")
    return data


def read_parameters(yaml_texts=(), pairs=(), files=()) -> dict:
    """The values a re-run changes, from ``-f`` files, then ``-y`` texts, then ``-p`` pairs
    (a later one overrides an earlier one, as in papermill)."""
    values = {}
    for path in files:
        try:
            text = Path(path).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ParameterError(f"-f {path}: cannot be read ({exc.__class__.__name__})") \
                from None
        values.update(_yaml_mapping(text, f"-f {path}"))
    for text in yaml_texts:
        values.update(_yaml_mapping(text, f"-y {text!r}"))
    for name, text in pairs:
        values[name] = parse_value(text)
    return values


def notebook_defaults(path: Path) -> dict:
    """The values of a notebook's ``parameters`` cell (its assignments of literals), in order:
    what papermill leaves in place for every name a re-run does not give."""
    import ast

    import nbformat

    nb = nbformat.read(str(path), 4)
    cells = [c for c in nb.cells if "parameters" in c.get("metadata", {}).get("tags", [])]
    if len(cells) != 1:
        raise RerunError(f"{path.name} has {len(cells)} cells tagged 'parameters' (one is "
                         f"needed)")
    values = {}
    for statement in ast.parse(cells[0].source).body:
        if isinstance(statement, ast.Assign) and len(statement.targets) == 1 \
                and isinstance(statement.targets[0], ast.Name):
            try:
                values[statement.targets[0].id] = ast.literal_eval(statement.value)
            except ValueError:
                raise RerunError(f"{path.name}: parameter {statement.targets[0].id!r} is not "
                                 f"a literal value") from None
    return values


def _digest(changed: dict) -> str:
    text = json.dumps(changed, sort_keys=True, default=repr, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:10]


def output_folder(chapter: str, changed: dict, root: Path = ROOT) -> Path:
    """``root/_build/rerun/<chapter>-<digest of the changed values>``."""
    return root / "_build" / "rerun" / f"{chapter}-{_digest(changed)}"


def _check(chapter, overrides, root):
    """``(chapter, book's values, values of the run, changed values)``, all normalised."""
    from .chapter_params import validate

    chapter = _chapter_name(chapter, root)
    if not isinstance(overrides, dict):
        raise ParameterError(f"parameters must be a dict of name -> value (got {overrides!r})")
    book = notebook_defaults(root / "notebooks" / f"{chapter}.ipynb")
    values = validate(chapter, {**book, **overrides})
    return chapter, book, values, {k: values[k] for k in overrides}


# -- executing --------------------------------------------------------------------------------

def _kernel_environment():
    """The kernel's environment as ``make book`` sets it (NB_ENV): this Python's ``bin`` first
    on PATH, its kernelspecs first on JUPYTER_PATH (kernel ``python3`` is this Python), no
    inherited MPLBACKEND (it would hide the inline figures).  PYTHONPATH is passed on, so the
    kernel imports the granlib this process imports."""
    env = dict(os.environ)
    env.pop("MPLBACKEND", None)
    prefix = Path(sys.prefix)
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env["JUPYTER_PATH"] = os.pathsep.join(
        p for p in (str(prefix / "share" / "jupyter"), env.get("JUPYTER_PATH")) if p)
    package_parent = str(Path(__file__).resolve().parents[2])
    paths = env.get("PYTHONPATH", "").split(os.pathsep) if env.get("PYTHONPATH") else []
    if package_parent not in paths:
        # the kernel imports this granlib, not another installed one
        env["PYTHONPATH"] = os.pathsep.join([package_parent, *paths])
    return env


class _Signals:
    """In the main thread, SIGINT raises KeyboardInterrupt and SIGTERM :class:`_Terminated`
    while a re-run lasts (the command line's handlers would end the process at once and leave
    the kernel running); the previous handlers come back afterwards."""

    def __enter__(self):
        self.previous = {}
        if threading.current_thread() is threading.main_thread():
            self.previous[signal.SIGINT] = signal.signal(signal.SIGINT, signal.default_int_handler)
            self.previous[signal.SIGTERM] = signal.signal(signal.SIGTERM, self._terminate)
        return self

    @staticmethod
    def _terminate(signum, frame):
        raise _Terminated()

    def __exit__(self, *exc):
        for sig, handler in self.previous.items():
            signal.signal(sig, handler)
        return False


def execute(source: Path, output: Path, parameters: dict, cwd: Path) -> None:
    """Execute ``source`` with papermill into ``output`` (written after every cell).

    papermill runs in a thread of its own and the kernel is this function's: on
    KeyboardInterrupt or :class:`_Terminated` in the main thread the kernel is shut down at
    once before the exception goes on, so no kernel outlives the command.

    Raises
    ------
    RerunError
        If a cell fails: one line naming the cell, the error and where the partial notebook is
        (exit code 2 when the notebook refused a parameter, 1 otherwise).
    """
    import tempfile

    import papermill
    from jupyter_client.manager import KernelManager

    outcome = {}

    def work():
        try:
            papermill.execute_notebook(
                str(source), str(output), parameters=parameters, kernel_name="python3",
                cwd=str(cwd), progress_bar=False, log_output=False,
                execution_timeout=CELL_TIMEOUT, km=km)
        except BaseException as exc:  # noqa: BLE001 -- handed to the main thread
            outcome["error"] = exc

    # the kernel is started with this process's environment, and the kernel manager finds the
    # kernelspec on its JUPYTER_PATH: both set for the run, restored afterwards
    saved = dict(os.environ)
    os.environ.clear()
    os.environ.update(_kernel_environment())
    # the kernel on local sockets (IPC), in a folder of its own: no TCP port, and no warning
    # from the kernel that its TCP traffic is unencrypted
    sockets = tempfile.mkdtemp(prefix="granlib-kernel-")
    km = KernelManager(kernel_name="python3", transport="ipc", ip=str(Path(sockets) / "k"))
    thread = threading.Thread(target=work, name="granlib-rerun-papermill", daemon=True)
    try:
        thread.start()
        while thread.is_alive():
            thread.join(0.2)
    except BaseException:
        _stop_kernel(km)
        thread.join(10.0)
        raise
    finally:
        os.environ.clear()
        os.environ.update(saved)
        _stop_kernel(km)
        shutil.rmtree(sockets, ignore_errors=True)
    error = outcome.get("error")
    if error is not None:
        raise _failure(error, output) from None


def _stop_kernel(km) -> None:
    try:
        if km.has_kernel:
            km.shutdown_kernel(now=True)
    except Exception:  # noqa: BLE001 -- already gone
        pass
    try:
        km.cleanup_resources()
    except Exception:  # noqa: BLE001
        pass


def _failure(error, output: Path) -> RerunError:
    from papermill.exceptions import PapermillExecutionError

    if isinstance(error, PapermillExecutionError):
        first = ""
        try:
            import nbformat

            nb = nbformat.read(str(output), 4)
            lines = nb.cells[error.cell_index].source.strip().splitlines()
            first = f" ({lines[0][:60]!r})" if lines else ""
        except Exception:  # noqa: BLE001 -- the line is only a help
            pass
        value = " ".join(str(error.evalue).split())
        if error.ename == "ParameterError":
            return RerunError(f"{value} (refused by the notebook's cell {error.cell_index}"
                              f"{first}; the partial notebook is {output})", EXIT_USAGE)
        return RerunError(f"the notebook failed in cell {error.cell_index}{first}: "
                          f"{error.ename}: {value}; the partial notebook is {output}")
    name = type(error).__name__
    return RerunError(f"the notebook could not be executed: {name}: "
                      f"{' '.join(str(error).split())}; the partial notebook (if any) is "
                      f"{output}")


# -- rendering --------------------------------------------------------------------------------

def _shown(value) -> str:
    from .chapter_params import _shown as shown

    return shown(value)


def _note(chapter, book, values, changed) -> str:
    """The MyST admonition at the top of the page: the run and its parameters."""
    from ..studies.cases import model_version
    from .chapter_params import chapter as record

    units = {p.name: p.unit for p in record(chapter).parameters}
    when = time.strftime("%Y-%m-%d %H:%M")
    lines = [":::{admonition} A re-run with other parameters", ":class: important", "",
             f"This page is chapter `{chapter}` executed again on {when} by `python -m granlib "
             f"rerun` (granlib model {model_version()}), not the book's page. "
             + ("The parameters of this run:" if changed else
                "Every parameter has the book's value:"), "",
             "| parameter | this run | the book's | unit |", "|---|---|---|---|"]
    for name, value in values.items():
        mark = "**" if name in changed else ""
        lines.append(f"| {mark}`{name}`{mark} | {mark}`{_shown(value)}`{mark} | "
                     f"`{_shown(book.get(name))}` | {units.get(name) or '–'} |")
    lines += ["", "In bold: the values this run changed. The executed notebook, "
              f"`{chapter}.ipynb`, is kept beside this page's `html` folder.", ":::", ""]
    return "\n".join(lines)


def _with_note(nb, note: str, cites: bool):
    """A copy of the executed notebook with the note after the first heading and, when the
    page cites, its bibliography at the end (the book has it on a page of its own)."""
    import nbformat

    nb = copy.deepcopy(nb)
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            match = re.search(r"^# .*$", cell.source, flags=re.M)
            at = match.end() if match else 0
            cell.source = cell.source[:at] + "\n\n" + note + "\n" + cell.source[at:].lstrip("\n")
            break
    if cites:
        nb.cells.append(nbformat.v4.new_markdown_cell(
            "## References\n\n```{bibliography}\n:filter: docname in docnames\n```\n"))
    return nb


def _titles(root: Path) -> dict:
    """docname -> title (its first heading) of every page of the book's ``_toc.yml``."""
    import yaml

    toc = yaml.safe_load((root / "_toc.yml").read_text(encoding="utf-8"))
    files = []

    def walk(node):
        if isinstance(node, dict):
            if "file" in node:
                files.append(node["file"])
            if "root" in node:
                files.append(node["root"])
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(toc)
    titles = {}
    for name in files:
        for suffix in (".md", ".ipynb"):
            path = root / f"{name}{suffix}"
            if path.is_file():
                text = path.read_text(encoding="utf-8")
                if suffix == ".ipynb":
                    text = "\n".join("".join(c.get("source", "")) for c in
                                     json.loads(text)["cells"] if c["cell_type"] == "markdown")
                match = re.search(r"^# (.+)$", text, flags=re.M)
                if match:
                    titles[name] = match.group(1).strip()
    return titles


def _numbers(root: Path) -> dict:
    """label -> its number in the built book (``(3)`` of an equation, ``Fig. 4`` of a
    figure), read from ``_build/html`` when the book is built; else empty."""
    numbers = {}
    html = root / "_build" / "html"
    if not html.is_dir():
        return numbers
    for page in html.rglob("*.html"):
        if "_static" in page.parts or "rerun" in page.parts:
            continue
        text = page.read_text(encoding="utf-8", errors="replace")
        # an equation's number is the text of the book's links to it
        for label, number in re.findall(
                r'href="[^"]*#equation-([\w-]+)"[^>]*>\s*(\(\d+\))\s*</a>', text):
            numbers.setdefault(label, number)
        for label, number in re.findall(
                r'<figure[^>]*id="([\w-]+)"[^>]*>.*?<span class="caption-number">([^<]*)</span>',
                text, flags=re.S):
            numbers.setdefault(label, number.strip())
    return numbers


def _project(root: Path, src: Path, chapter: str, page_nb) -> None:
    """The one-page Sphinx project in ``src``: the book's ``_config.yml`` with execution off
    and its paths made absolute, a table of contents of one page, the page."""
    import nbformat
    import yaml

    config = yaml.safe_load((root / "_config.yml").read_text(encoding="utf-8"))
    config["title"] = f"{config.get('title', 'granlib')} — re-run of {chapter}"
    config.setdefault("execute", {})["execute_notebooks"] = "off"
    config["only_build_toc_files"] = True

    def absolute(path):
        return str((root / path).resolve())

    if config.get("bibtex_bibfiles"):
        config["bibtex_bibfiles"] = [absolute(p) for p in config["bibtex_bibfiles"]]
    html = config.setdefault("html", {})
    if html.get("favicon"):
        html["favicon"] = absolute(html["favicon"])
    sphinx = config.setdefault("sphinx", {})
    sphinx["local_extensions"] = {k: absolute(v) for k, v in
                                  (sphinx.get("local_extensions") or {}).items()}
    conf = sphinx.setdefault("config", {})
    for key in ("html_static_path", "templates_path", "latex_additional_files"):
        if key in conf:
            conf[key] = [absolute(p) for p in conf[key]]
    conf["extensions"] = [*conf.get("extensions", []), "granlib.chapters.rerun"]
    conf["granlib_rerun_titles"] = _titles(root)
    conf["granlib_rerun_numbers"] = _numbers(root)
    (src / "_config.yml").write_text(yaml.safe_dump(config, sort_keys=False,
                                                    allow_unicode=True), encoding="utf-8")
    (src / "_toc.yml").write_text(f"format: jb-book\nroot: notebooks/{chapter}\n",
                                  encoding="utf-8")
    (src / "notebooks").mkdir()
    nbformat.write(page_nb, str(src / "notebooks" / f"{chapter}.ipynb"))
    # the CITATION.cff of the book's extension, read relative to the source folder
    if (root / "CITATION.cff").is_file():
        shutil.copy2(root / "CITATION.cff", src / "CITATION.cff")


def render(executed: Path, html_dir: Path, chapter: str, note: str, root: Path = ROOT,
           files: Path | None = None):
    """Render the executed notebook as a one-page book in ``html_dir``.

    ``files`` is the folder the notebook ran in: what it wrote there (the data files its page
    offers for download) is laid beside the page.  Returns ``(path of the page, Sphinx's
    warnings)``; raises :class:`RerunError` when Sphinx fails (its messages are in
    ``html_dir/../sphinx.log``).
    """
    import io
    import tempfile

    import nbformat

    nb = nbformat.read(str(executed), 4)
    text = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    page = _with_note(nb, note, cites="{cite" in text)
    log = html_dir.parent / "sphinx.log"
    with tempfile.TemporaryDirectory(prefix="granlib-rerun-") as tmp:
        src = Path(tmp) / "src"
        src.mkdir()
        _project(root, src, chapter, page)
        if files is not None and files.is_dir():
            shutil.copytree(files, src / "notebooks", dirs_exist_ok=True)
        status, warnings = io.StringIO(), io.StringIO()
        try:
            code = _sphinx_build(src, html_dir, Path(tmp) / "doctrees", status, warnings)
        except Exception as exc:  # noqa: BLE001 -- Sphinx's errors, told in one line
            log.write_text(status.getvalue() + warnings.getvalue(), encoding="utf-8")
            raise RerunError(f"the page could not be built: {type(exc).__name__}: "
                             f"{' '.join(str(exc).split())[:300]} (see {log})") from None
        log.write_text(status.getvalue() + warnings.getvalue(), encoding="utf-8")
        # myst-nb's copies of the outputs, beside the output folder: the page has its own
        shutil.rmtree(html_dir.parent / "jupyter_execute", ignore_errors=True)
    found = [w for w in warnings.getvalue().splitlines() if "WARNING" in w or "ERROR" in w]
    target = html_dir / "notebooks" / f"{chapter}.html"
    if code != 0 or not target.is_file():
        raise RerunError(f"the page could not be built (Sphinx exit code {code}; see {log})")
    return target, found


def _sphinx_build(src: Path, out: Path, doctrees: Path, status, warning) -> int:
    """Jupyter Book's Sphinx build (``jupyter_book.sphinx.build_sphinx``), with its
    messages written to ``status`` and ``warning`` instead of the terminal."""
    from jupyter_book.config import get_final_config
    from sphinx.application import Sphinx
    from sphinx.util.docutils import docutils_namespace, patch_docutils

    config, _ = get_final_config(user_yaml=src / "_config.yml",
                                 cli_config={"latex_individualpages": False},
                                 sourcedir=src, use_external_toc=True)
    with patch_docutils(str(src)), docutils_namespace():
        app = Sphinx(srcdir=str(src), confdir=None, outdir=str(out), doctreedir=str(doctrees),
                     buildername="html", confoverrides=config, status=status, warning=warning,
                     freshenv=True, warningiserror=False, keep_going=True)
        app.build(force_all=True)
        return app.statuscode


# -- the Sphinx extension of the one-page build -----------------------------------------------

def _unresolved_as_text(app, env, node, contnode):
    """A reference to another page of the book becomes plain text: a page's title, an
    equation's or figure's number in the built book, else the reference's own text."""
    from docutils import nodes

    target = node.get("reftarget", "")
    kind = node.get("reftype", "")
    if node.get("refdomain") == "py":
        return None  # granlib's API: Sphinx itself shows it as code, without a warning
    text = contnode.astext() if contnode is not None else target
    if kind == "doc" and not node.get("refexplicit"):
        base = _docname(node.get("refdoc", ""), target)
        text = app.config.granlib_rerun_titles.get(base, text)
    elif kind in ("eq", "numref", "ref") or node.get("refdomain") == "math":
        number = app.config.granlib_rerun_numbers.get(target)
        words = re.sub(r"^(eq|fig)-", "", target).replace("-", " ")
        if kind == "eq":
            text = f"Eq. {number}" if number else f"the book's equation “{words}”"
        elif kind == "numref" and not node.get("refexplicit"):
            text = number or f"the book's figure “{words}”"
    return nodes.inline(text, text, classes=["granlib-unresolved"])


def _docname(refdoc: str, target: str) -> str:
    """The docname a relative ``{doc}`` target names from the page ``refdoc``."""
    import posixpath

    if target.startswith("/"):
        return target.lstrip("/")
    return posixpath.normpath(posixpath.join(posixpath.dirname(refdoc), target))


def setup(app):
    """Sphinx extension of the one-page build (added by :func:`render`)."""
    app.add_config_value("granlib_rerun_titles", {}, "env")
    app.add_config_value("granlib_rerun_numbers", {}, "env")
    # before the domains' own "not found" handling and myst's warning
    app.connect("missing-reference", _unresolved_as_text, priority=100)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "1"}


# -- the whole re-run -------------------------------------------------------------------------

def rerun(chapter: str, overrides: dict | None = None, folder: Path | None = None,
          html: bool = True, root: Path = ROOT, say=None) -> RerunResult:
    """Re-run a chapter with other parameters and render it.

    Parameters
    ----------
    chapter : str
        The notebook's name (``"single_pendulum"``); :func:`rerunnable` lists them.
    overrides : dict, optional
        The parameters to change; the others keep the values of the notebook's
        ``parameters`` cell.
    folder : Path, optional
        Where to keep the run; default :func:`output_folder` (``_build/rerun/...``).
    html : bool
        Also render the page (``False``: execute only).
    root : Path
        The repository (its ``notebooks/``, ``_config.yml``, ``_toc.yml``).
    say : callable, optional
        Called with a line of progress (``print`` to stderr in the command line).

    Returns
    -------
    RerunResult

    Raises
    ------
    ParameterError
        Before anything runs, for an unknown chapter or a bad value (one line).
    RerunError
        If the notebook fails or the page cannot be built (one line).
    """
    say = say or (lambda line: None)
    overrides = {} if overrides is None else overrides
    chapter, book, values, changed = _check(chapter, overrides, root)
    folder = Path(folder) if folder is not None else output_folder(chapter, changed, root)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParameterError(f"out: the folder {folder} cannot be created "
                             f"({exc.strerror or exc})") from None
    notebook = folder / f"{chapter}.ipynb"
    # the kernel's working folder: what a chapter writes beside itself (its data files,
    # notebooks/_data in the book; the uncertainty study's kept runs, ../_build) goes into the
    # run's folder, never over the book's
    work = folder / "work"
    work.mkdir(exist_ok=True)
    result = RerunResult(chapter, changed, values, folder, notebook)
    say(f"executing notebooks/{chapter}.ipynb"
        + (f" with {', '.join(f'{k} = {_shown(v)}' for k, v in changed.items())}" if changed
           else " with the book's parameters"))
    start = time.perf_counter()
    execute(root / "notebooks" / f"{chapter}.ipynb", notebook, overrides, work)
    result.seconds["execute"] = time.perf_counter() - start
    if html:
        say("rendering the page")
        start = time.perf_counter()
        building = folder / f"html.building-{os.getpid()}"
        shutil.rmtree(building, ignore_errors=True)
        try:
            page, result.warnings = render(notebook, building, chapter,
                                           _note(chapter, book, values, changed), root, work)
            final = folder / "html"
            # an earlier page of the same values is replaced whole, never mixed with this one
            old = folder / f"html.old-{os.getpid()}"
            if final.exists():
                final.rename(old)
            building.rename(final)
            shutil.rmtree(old, ignore_errors=True)
        finally:
            shutil.rmtree(building, ignore_errors=True)
        result.html = final / page.relative_to(building)
        result.seconds["render"] = time.perf_counter() - start
    return result


# -- the command line ---------------------------------------------------------------------------

_DESCRIPTION = (
    "Execute a chapter of the book with other parameters (papermill, kernel python3 of this "
    "Python) and render it as a page of the book (the book's theme, style and "
    "glue), its parameters stated at its top.  The values are checked before anything starts, "
    "with the chapter's own rules (granlib.chapters.chapter_params): a bad one ends with one line "
    "naming it and its range, exit code 2.  The executed notebook and the page are kept in "
    "_build/rerun/CHAPTER-DIGEST/ (DIGEST: of the values changed); the page's path is "
    "printed.  A failing cell ends with one line naming it (the partial notebook is kept), "
    "exit code 1; Ctrl-C stops the kernel, exit code 130.")

_EPILOG = (
    "examples:\n"
    "  python -m granlib rerun single_pendulum -y \"impact_velocities: [-2.0]\"\n"
    "  python -m granlib rerun single_pendulum -p q0_deg 45 -p method euler\n"
    "  python -m granlib rerun double_pendulum -y \"impact_velocities: [[-4.0, -2.0]]\"\n"
    "  python -m granlib rerun energy --list     # the chapter's parameters and ranges\n"
    "values: -y takes YAML (lists, dicts: impact_velocities: [-2.0]); -p NAME VALUE reads "
    "VALUE as papermill does (True/False/None, an int, a float, else text), and a VALUE in "
    "[...] or {...} as YAML; -f FILE a YAML file.  Later ones override earlier ones.")


def add_parser(subparsers, help_text: str) -> None:
    """Add the ``rerun`` command to the command line's subparsers (``help_text``: its line in
    ``python -m granlib --help``, the command line's own)."""
    import argparse
    import textwrap

    epilog = "\n".join(line if line.startswith("  ") else textwrap.fill(line, 79)
                       for line in _EPILOG.splitlines())
    p = subparsers.add_parser(
        "rerun", help=help_text,
        description=textwrap.fill(_DESCRIPTION, 79), epilog=epilog,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    from .chapter_params import CHAPTER_NAMES

    # a value such as -5:0:20 (a sweep's axis) or -2 is a value, not an option: this parser
    # has no option that starts with a dash and a digit (argparse itself takes only plain
    # negative numbers for values)
    p._negative_number_matcher = re.compile(r"^-\.?\d")
    p.add_argument("chapter", metavar="CHAPTER",
                   help="the chapter's notebook: " + ", ".join(sorted(CHAPTER_NAMES)))
    p.add_argument("-y", "--parameters-yaml", dest="yaml", action="append", default=[],
                   metavar="YAML", help="parameters as YAML, e.g. \"impact_velocities: [-2.0]\"")
    p.add_argument("-p", "--parameter", dest="pairs", action="append", nargs=2, default=[],
                   metavar=("NAME", "VALUE"), help="one parameter (repeatable)")
    p.add_argument("-f", "--parameters-file", dest="files", action="append", default=[],
                   metavar="FILE", help="parameters from a YAML file")
    p.add_argument("--out", default=None, metavar="FOLDER",
                   help="keep the run here instead of _build/rerun/CHAPTER-DIGEST")
    p.add_argument("--no-html", dest="html", action="store_false",
                   help="execute only: keep the notebook, render no page")
    p.add_argument("--list", action="store_true",
                   help="print the chapter's parameters (type, default, range, unit) and exit")


def _print_list(chapter: str) -> None:
    from .chapter_params import TABLE_COLUMNS, table_rows

    rows = [list(TABLE_COLUMNS), *table_rows(chapter)]
    widths = [max(len(r[i]) for r in rows) for i in range(len(TABLE_COLUMNS) - 1)]
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r[:-1], widths, strict=True)) + "  " + r[-1])


def run(args) -> int:
    """The ``rerun`` command: returns the exit code (a bad value raises ParameterError, which
    the command line prints in one line with exit code 2)."""
    def say(line):
        print(f"granlib: {line}", file=sys.stderr, flush=True)

    chapter = _chapter_name(args.chapter, ROOT)
    if args.list:
        _print_list(chapter)
        return 0
    overrides = read_parameters(args.yaml, args.pairs, args.files)
    where = None
    with _Signals():
        try:
            folder = Path(args.out) if args.out else None
            chapter, _, _, changed = _check(chapter, overrides, ROOT)
            where = folder or output_folder(chapter, changed, ROOT)
            result = rerun(chapter, overrides, folder, html=args.html, root=ROOT, say=say)
        except RerunError as exc:
            print(f"granlib: error: {exc}", file=sys.stderr)
            return exc.code
        except (KeyboardInterrupt, _Terminated) as exc:
            name = "SIGTERM" if isinstance(exc, _Terminated) else "SIGINT"
            kept = where / f"{chapter}.ipynb" if where is not None else None
            print(f"granlib: interrupted by {name}; the kernel was stopped"
                  + (f"; the partial notebook is {kept}" if kept is not None and kept.exists()
                     else ""), file=sys.stderr)
            return EXIT_TERMINATED if name == "SIGTERM" else EXIT_INTERRUPTED
    for w in result.warnings:
        say(f"page warning: {w}")
    times = ", ".join(f"{k} {v:.1f} s" for k, v in result.seconds.items())
    say(f"done ({times})")
    print(result.html if result.html is not None else result.notebook)
    return 0
