"""Every code block of ``README.md`` and ``book/rerun.md`` runs as it is written.

The blocks are read from the pages' source (fenced blocks; a MyST directive's fence is not a
code block).  What each kind of block is put through:

* ``python``: run as a script (``python file.py``, in a fresh folder) and in a kernel
  (nbclient, kernel ``python3``), both without an error, a traceback or a line printed twice
  (a sweep's worker processes must not run the script again);
* ``sh``, one command at a time, in order, in a fresh folder per page:

  - ``.venv/bin/python -m granlib ...``: *run* when it is cheap (``single``, ``double``,
    ``chain``, ``reproduce``, a ``sweep`` of at most :data:`MAX_RUN_CASES` cases, ``--help``),
    else a *dry run* that parses the command line and checks the values the way the command
    does before it computes (``sweep``: the grid and every case; ``uq``: the case and the
    study's inputs; ``rerun``: the chapter's values; ``--scheduler``: parsed only, no cluster
    is started) -- :func:`dry_run` says which check each gets;
  - ``.venv/bin/papermill IN OUT ...``: ``--prepare-only`` (the parameters injected, nothing
    executed) -- a re-run is tested for real in ``tests/test_rerun.py``;
  - ``make TARGET ...``: ``make -n`` (the recipe expands, nothing runs);
  - ``.venv/bin/dask SUBCOMMAND ...``: ``--help`` of that subcommand (nothing is started);

* ``text`` blocks that show a granlib command (``$ python -m granlib ...``) and its output:
  the command is run and prints exactly that output.
"""

from __future__ import annotations

import math
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = ("README.md", "book/rerun.md")

#: Largest sweep (cases) the test runs for real; larger ones get a dry run.
MAX_RUN_CASES = 300

FENCE = re.compile(r"^```([^\s`{][^\s`]*)?[^\n]*\n(.*?)^```\s*$", re.M | re.S)


def blocks(page: str) -> list[tuple[str, str]]:
    """``(language, text)`` of every fenced code block of the page (directives excluded)."""
    text = (ROOT / page).read_text(encoding="utf-8")
    return [(m.group(1) or "", m.group(2)) for m in FENCE.finditer(text)]


def commands(text: str) -> list[str]:
    """The commands of a shell block: continuation lines joined, comments and blank lines
    dropped."""
    joined = re.sub(r"\\\n\s*", " ", text)
    return [line.strip() for line in joined.splitlines()
            if line.strip() and not line.strip().startswith("#")]


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.pop("MPLBACKEND", None)
    return env


def test_the_pages_have_blocks():
    for page in PAGES:
        kinds = {lang for lang, _ in blocks(page)}
        assert "sh" in kinds, f"{page}: no sh block found (the parser is broken)"
    assert any(lang == "python" for lang, _ in blocks("book/rerun.md"))


# -- python blocks ------------------------------------------------------------------------------

PYTHON = [(page, i, text) for page in PAGES
          for i, (lang, text) in enumerate(blocks(page)) if lang == "python"]


def _no_repeats(out: str):
    lines = [line for line in out.splitlines() if line.strip()]
    assert len(lines) == len(set(lines)) or len(lines) < 2, (
        f"lines printed twice (a worker ran the script again?):\n{out}")


@pytest.mark.parametrize("page, index, text", PYTHON,
                         ids=[f"{p}-{i}" for p, i, _ in PYTHON])
def test_python_block_as_a_script(page, index, text, tmp_path):
    script = tmp_path / "example.py"
    script.write_text(text, encoding="utf-8")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          cwd=tmp_path, env=_env(), timeout=900)
    assert done.returncode == 0, f"{page} block {index}:\n{done.stderr[-3000:]}"
    assert "Traceback" not in done.stderr and "Error" not in done.stderr, done.stderr[-3000:]
    assert "-2" not in re.findall(r"'status': (-?\d+)", done.stdout)
    _no_repeats(done.stdout)


@pytest.mark.parametrize("page, index, text", PYTHON,
                         ids=[f"{p}-{i}" for p, i, _ in PYTHON])
def test_python_block_in_a_kernel(page, index, text, tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(text)]
    env = _env()
    saved = dict(os.environ)
    os.environ.update(env)  # the kernel starts with this process's environment
    try:
        nbclient.NotebookClient(nb, kernel_name="python3", timeout=900,
                                resources={"metadata": {"path": str(tmp_path)}}).execute()
    finally:
        os.environ.clear()
        os.environ.update(saved)
    errors = [o for o in nb.cells[0].outputs if o.output_type == "error"]
    assert not errors, errors
    out = "".join(o.get("text", "") for o in nb.cells[0].outputs if o.output_type == "stream")
    _no_repeats(out)


# -- shell blocks -------------------------------------------------------------------------------

def _grid_size(argv) -> int:
    """Cases of a ``sweep`` command line (its axes multiplied), from granlib's own parser."""
    from granlib.cli import _join_negative_values, build_parser
    from granlib.studies.sweep import parse_axis, parse_list_axis

    args = build_parser().parse_args(_join_negative_values(argv))
    size = 1
    for name in getattr(args, "axis_order", None) or []:
        value = getattr(args, name)
        if args.model == "chain" and name in ("q0", "dq0", "m", "L"):
            size *= len(parse_list_axis(name, value))
        else:
            size *= len(parse_axis(name, value))
    return size


def is_cheap(argv) -> bool:
    """Whether the test runs this granlib command line for real."""
    if "--help" in argv or "--scheduler" in argv:
        return "--help" in argv
    command = argv[0]
    if command in ("single", "double", "chain", "reproduce"):
        return True
    if command == "sweep":
        return _grid_size(argv) <= MAX_RUN_CASES
    return False  # uq (thousands of runs), rerun (a notebook: tests/test_rerun.py)


def dry_run(argv) -> str:
    """Check a granlib command line without computing it: parse it, then check the values as
    the command does before it starts.  Returns what was checked."""
    from granlib.cli import _chain_inputs, _inputs, _join_negative_values, build_parser
    from granlib.studies.cases import validate_case

    args = build_parser().parse_args(_join_negative_values(argv))
    if args.command == "sweep":
        if args.scheduler is not None:
            return "parsed (a Dask cluster is not started)"
        from granlib.studies.sweep import checked_grid

        order = getattr(args, "axis_order", None) or []
        cases, _ = checked_grid(args.model, {n: getattr(args, n) for n in order}, args.method,
                                args.until_rest)
        return f"parsed, the {len(cases)} cases checked"
    if args.command == "uq":
        from granlib.studies.cases import COEFFICIENTS
        from granlib.studies.uncertainty import check_n_base, factors

        case = _chain_inputs(args) if args.model == "chain" else _inputs(args, args.model)
        validate_case(args.model, case, args.method, False)
        check_n_base(args.n_base)
        if args.model == "chain":
            from granlib.studies.uncertainty import resolve_chain

            links = resolve_chain(case)["n"]
        else:
            links = 2
        factors(args.model, args.vary if args.vary is not None else tuple(COEFFICIENTS),
                args.rel_range, args.distribution, links)
        return "parsed, the case and the study's inputs checked"
    if args.command == "rerun":
        from granlib.chapters import rerun

        values = rerun.read_parameters(args.yaml, args.pairs, args.files)
        rerun._check(args.chapter, values, ROOT)
        return "parsed, the chapter's values checked"
    return "parsed"


SHELL = [(page, line) for page in PAGES for lang, text in blocks(page) if lang == "sh"
         for line in commands(text)]


def _run(cmd, cwd, timeout=900):
    return subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, env=_env(),
                          timeout=timeout)


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    """One working folder per page: a block's commands may use the files of earlier ones
    (``--resume`` reads the CSV the line above wrote)."""
    return {page: tmp_path_factory.mktemp(page.replace("/", "_")) for page in PAGES}


@pytest.mark.parametrize("page, line", SHELL, ids=[f"{p}:{line[:70]}" for p, line in SHELL])
def test_shell_command(page, line, folders):
    cwd = folders[page]
    argv = shlex.split(line, comments=True)
    background = argv[-1] == "&"
    argv = argv[:-1] if background else argv
    program = argv[0]
    if program == ".venv/bin/python" and argv[1:3] == ["-m", "granlib"]:
        rest = argv[3:]
        if is_cheap(rest):
            done = _run([sys.executable, "-m", "granlib", *rest], cwd)
            assert done.returncode == 0, f"{line}\n{done.stderr[-2000:]}"
            assert "Traceback" not in done.stderr
        else:
            assert dry_run(rest)
    elif program == ".venv/bin/papermill":
        source, output, *more = argv[1:]
        done = _run([str(ROOT / program), str(ROOT / source), str(cwd / output), *more,
                     "--prepare-only"], ROOT)
        assert done.returncode == 0, f"{line}\n{done.stderr[-2000:]}"
        assert "unknown parameter" not in done.stderr.lower(), done.stderr
    elif program == "make":
        done = _run(["make", "-n", "-o", ".venv/.installed", *argv[1:]], ROOT, timeout=120)
        assert done.returncode == 0, f"{line}\n{done.stderr[-2000:]}"
    elif program == ".venv/bin/dask":
        done = _run([str(ROOT / program), argv[1], "--help"], ROOT, timeout=120)
        assert done.returncode == 0, f"{line}\n{done.stderr[-2000:]}"
    else:
        pytest.fail(f"{page}: a command this test does not know how to check: {line}")


# -- text blocks showing a command and its output -----------------------------------------------

SHOWN = [(page, text) for page in PAGES for lang, text in blocks(page)
         if lang == "text" and text.startswith("$ python -m granlib")]


@pytest.mark.parametrize("page, text", SHOWN, ids=[p for p, _ in SHOWN])
def test_shown_output_is_what_the_command_prints(page, text, tmp_path):
    first, *shown = text.rstrip("\n").splitlines()
    argv = shlex.split(first[len("$ python -m granlib"):])
    done = _run([sys.executable, "-m", "granlib", *argv], tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.rstrip("\n").splitlines() == shown


# -- the sweep from a script without a __main__ guard (the known failure) -----------------------

def test_sweep_from_an_unguarded_script(tmp_path):
    script = tmp_path / "unguarded.py"
    script.write_text("from granlib.studies.sweep import sweep_rows\n"
                      "print('start')\n"
                      "rows = sweep_rows('single', {'dq0': '-3:-1:5'}, jobs=2)\n"
                      "print([summary['status'] for _, summary in rows])\n", encoding="utf-8")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          cwd=tmp_path, env=_env(), timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.splitlines() == ["start", "[0, 0, 0, 0, 0]"], done.stdout
    assert "RuntimeError" not in done.stderr and "bootstrapping" not in done.stderr


def test_is_cheap_classifies():
    assert is_cheap(["single", "--dq0", "-2"])
    assert not is_cheap(["sweep", "single", "--dq0", "-5:0:400", "--csv", "x.csv"])
    assert is_cheap(["sweep", "double", "--dq10", "-6:-1:12", "--dq20", "-6:0:12", "--csv",
                     "x.csv"])
    assert not is_cheap(["uq", "single", "--n-base", "8"])
    assert math.prod([2, 3]) == _grid_size(["sweep", "chain", "--n", "2,3", "--dq0-1",
                                            "-6:-2:3", "--csv", "c.csv"])
