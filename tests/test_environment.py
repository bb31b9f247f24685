"""The environment the tests run in: the locked Python packages and the Debian packages.

* ``requirements.txt`` is the human list of direct pins; ``requirements.lock`` (``make lock``:
  a fresh venv built from requirements.txt, then ``pip freeze --all``) locks the whole
  environment, and ``make`` installs the venv from it.  Here: the lock covers every
  requirement at the same version, and the running venv holds exactly the locked versions,
  nothing more and nothing less.
* ``make system-deps`` installs the Debian packages the tests need (``SYSTEM_DEPS`` in the
  Makefile: ``binary:package``).  Here: every system binary the test suite and the Makefile
  call is listed there, each is installed, and without root the target fails with one line
  naming the packages and the command.
"""

from __future__ import annotations

import ast
import importlib.metadata
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REQUIREMENTS = ROOT / "requirements.txt"
LOCK = ROOT / "requirements.lock"
MAKEFILE = ROOT / "Makefile"

#: The project itself, installed editable by `make` from the work tree, not from the lock.
PROJECT = "granlib"


def canonical(name: str) -> str:
    """A distribution name as PEP 503 compares them."""
    return re.sub(r"[-_.]+", "-", name).lower()


def pins(path: Path) -> dict[str, str]:
    """``{name: version}`` of a requirements file of ``name==version`` lines; any other
    requirement line is an error (a lock pins everything exactly)."""
    found = {}
    for number, line in enumerate(path.read_text().splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        match = re.fullmatch(r"([A-Za-z0-9][A-Za-z0-9._-]*)(\[[^\]]*\])?\s*==\s*([^\s;]+)", line)
        assert match, f"{path.name}:{number}: not an exact pin `name==version`: {line!r}"
        name = canonical(match.group(1))
        assert name not in found, f"{path.name}:{number}: {name} pinned twice"
        found[name] = match.group(3)
    return found


def installed() -> dict[str, list[str]]:
    """``{name: [versions]}`` of the distributions importable by this Python."""
    found: dict[str, list[str]] = {}
    for dist in importlib.metadata.distributions():
        name = dist.metadata["Name"]
        if name:
            found.setdefault(canonical(name), []).append(dist.version)
    return found


# -- Python packages ------------------------------------------------------------------------

def test_lock_covers_requirements():
    direct, locked = pins(REQUIREMENTS), pins(LOCK)
    missing = sorted(f"{n}=={v}" for n, v in direct.items() if n not in locked)
    differ = sorted(f"{n}: requirements.txt {v}, lock {locked[n]}"
                    for n, v in direct.items() if n in locked and locked[n] != v)
    assert not missing and not differ, (
        f"requirements.lock is stale, run `make lock`: not locked {missing}; "
        f"other versions {differ}")


def test_venv_has_exactly_the_locked_versions():
    locked, present = pins(LOCK), installed()
    present.pop(PROJECT, None)
    twice = sorted(f"{n} {v}" for n, v in present.items() if len(v) > 1)
    wrong = sorted(f"{n}: {present[n][0]} installed, {v} locked"
                   for n, v in locked.items() if n in present and present[n] != [v])
    absent = sorted(f"{n}=={v}" for n, v in locked.items() if n not in present)
    extra = sorted(f"{n}=={v[0]}" for n, v in present.items() if n not in locked)
    assert not (twice or wrong or absent or extra), (
        f"{sys.prefix} is not the locked environment (run `make`; after a change to "
        f"requirements.txt, `make lock`): installed twice {twice}; other versions {wrong}; "
        f"locked but not installed {absent}; installed but not locked {extra}")


def test_locked_requirements_are_consistent():
    """Every installed package's own requirements are met (the lock is a resolution)."""
    proc = subprocess.run([sys.executable, "-m", "pip", "check"], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, f"pip check: {proc.stdout.strip()} {proc.stderr.strip()}"


def test_pins_parser_rejects_a_range(tmp_path):
    path = tmp_path / "requirements.txt"
    path.write_text("numpy==2.4.6  # ok\nscipy>=1.17\n")
    with pytest.raises(AssertionError, match="not an exact pin"):
        pins(path)


# -- Debian packages ------------------------------------------------------------------------

def make(*args: str, **env: str) -> subprocess.CompletedProcess:
    """``make -s ARGS`` in the repository, with none of an outer make's flags or overrides."""
    outer = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    return subprocess.run(["make", "--no-print-directory", "-s", "-C", str(ROOT), *args],
                          capture_output=True, text=True, timeout=120, env={**outer, **env})


def system_deps() -> dict[str, str]:
    """``{binary: Debian package}`` from the Makefile's ``SYSTEM_DEPS``, as make reads it."""
    proc = make("--eval", "print-system-deps: ; @echo $(SYSTEM_DEPS)", "print-system-deps")
    assert proc.returncode == 0, proc.stderr
    deps = {}
    for entry in proc.stdout.split():
        binary, sep, package = entry.partition(":")
        assert sep and binary and package, f"SYSTEM_DEPS entry {entry!r} is not binary:package"
        deps[binary] = package
    assert deps, "SYSTEM_DEPS is empty"
    return deps


#: Commands that are not the test suite's system dependencies: the shell, its builtins and
#: Debian's essential tools, make and Python themselves, and apt/dpkg that install the rest.
BASE_COMMANDS = {
    "sh", "bash", "env", "make", "python", "python3", "git", "apt-get", "dpkg-query", "id",
    "echo", "printf", "exit", "if", "then", "else", "elif", "fi", "for", "do", "done", "while",
    "case", "esac", "set", "trap", "export", "unset", "cd", "command", "test", "[", "true",
    "false", "mv", "cp", "rm", "ln", "touch", "mkdir", "mktemp", "cat", "grep", "sed", "head",
    "tail", "sort", "wc", "tr", "cut", "find", "xargs", "sleep", "kill", "date", "tee", "ls",
    "chmod", "basename", "dirname", "uniq", "diff", "{", "}",
}

#: System tools the suite may call from a command string or a variable, where the AST scan
#: cannot see them: a string constant equal to one of these names counts as a call.
KNOWN_TOOLS = {
    "chromium", "chromium-browser", "google-chrome", "pdftotext", "pdfinfo", "pdfimages",
    "pdftoppm", "pdffonts", "latexmk", "pdflatex", "xelatex", "lualatex", "kpsewhich", "bibtex",
    "biber", "dvipng", "dvisvgm", "gs", "ffmpeg", "convert", "magick", "inkscape",
    "rsvg-convert", "pandoc", "node", "npm", "xvfb-run", "tesseract",
}

_SUBPROCESS_CALLS = {"run", "Popen", "call", "check_call", "check_output"}
_BIN_PATH = re.compile(r"^/(?:usr/)?(?:local/)?s?bin/([\w.+-]+)$")


def binaries_in_python(source: str) -> set[str]:
    """System binaries a Python test file calls: ``shutil.which("x")``, the first word of a
    ``subprocess`` command given as a literal, ``executable_path="..."``, any ``/usr/bin/x``
    path, and any string that is exactly a known tool's name."""
    found = set()

    def command_word(node) -> str | None:
        if isinstance(node, (ast.List, ast.Tuple)) and node.elts:
            node = node.elts[0]
            if isinstance(node, ast.Constant) and isinstance(node.value, str):
                return Path(node.value).name
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value:
            return Path(shlex.split(node.value)[0]).name
        return None

    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Call):
            func = node.func
            name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
            if name == "which" and node.args:
                word = command_word(ast.List(elts=[node.args[0]]))
                found |= {word} if word else set()
            if name in _SUBPROCESS_CALLS and node.args:
                word = command_word(node.args[0])
                found |= {word} if word else set()
            for kw in node.keywords:
                if kw.arg == "executable_path":
                    word = command_word(ast.List(elts=[kw.value]))
                    found |= {word} if word else set()
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            match = _BIN_PATH.match(node.value)
            if match:
                found.add(match.group(1))
            elif node.value in KNOWN_TOOLS:
                found.add(node.value)
    return found - BASE_COMMANDS


def binaries_in_makefile(text: str) -> set[str]:
    """The command words of a Makefile's recipes (the first word of each shell command:
    after ``;``, ``&&``, ``||``, ``|``, parentheses), less make variables, assignments,
    redirections and the base commands."""
    found = set()
    text = re.sub(r"\\\n", " ", text)
    for line in text.splitlines():
        if not line.startswith("\t"):
            continue
        line = line.lstrip("\t@-+").replace("$$(", " ( ")
        while re.search(r"\$[({][^(){}]*[)}]", line):  # make's $(VAR), innermost first
            line = re.sub(r"\$[({][^(){}]*[)}]", "$V", line)
        lexer = shlex.shlex(line.replace("$$", "$"), posix=True, punctuation_chars=True)
        lexer.commenters = "#"
        try:
            tokens = list(lexer)
        except ValueError:  # unbalanced quotes: leave the line to the reader
            continue
        at_start, skip_next = True, False
        for token in tokens:
            if set(token) <= set("();|&<>"):
                # a redirection's target comes next; any other operator starts a command
                skip_next = any(c in token for c in "<>")
                at_start = at_start or not skip_next
                continue
            if skip_next:  # > file, >&2, 2>/dev/null, env -u NAME
                skip_next = False
                continue
            if not at_start:
                continue
            if token == "-u":
                skip_next = True
                continue
            if (re.match(r"^[A-Za-z_][A-Za-z0-9_]*=", token) or token.startswith("-")
                    or token in ("env", "exec", "sudo", "!", "if", "then", "else", "elif",
                                 "do", "while", "until", "{", "time")):
                continue
            at_start = False
            if token.startswith("$") or not re.fullmatch(r"[\w./+-]+", token):
                continue
            found.add(Path(token).name)
    return found - BASE_COMMANDS


def suite_binaries() -> dict[str, set[str]]:
    """``{binary: {files that call it}}`` over tests/*.py and the Makefile."""
    calls: dict[str, set[str]] = {}
    for path in sorted((ROOT / "tests").glob("*.py")):
        if path.name == Path(__file__).name:  # this file names tools as data
            continue
        for binary in binaries_in_python(path.read_text()):
            calls.setdefault(binary, set()).add(f"tests/{path.name}")
    for binary in binaries_in_makefile(MAKEFILE.read_text()):
        calls.setdefault(binary, set()).add("Makefile")
    return calls


def test_system_deps_name_every_binary_the_suite_calls():
    deps, calls = system_deps(), suite_binaries()
    assert "chromium" in calls, "the scan does not see the browser test's Chromium"
    unlisted = {b: sorted(files) for b, files in calls.items() if b not in deps}
    assert not unlisted, (
        "system binaries called by the test suite but not in the Makefile's SYSTEM_DEPS "
        f"(add `binary:debian-package`): {unlisted}")


def test_system_binaries_installed():
    missing = {b: p for b, p in system_deps().items() if shutil.which(b) is None}
    assert not missing, (f"not on PATH: {sorted(missing)}; run `make system-deps` (as root) "
                         f"or: sudo apt-get install -y {' '.join(sorted(set(missing.values())))}")


def test_system_deps_target_as_a_user():
    """Without root, ``make system-deps`` installs nothing: it succeeds when every package is
    there and otherwise fails with one line naming the packages and the command."""
    present = make("system-deps", USER_ID="1000")
    assert present.returncode == 0, f"make system-deps: {present.stderr.strip()}"
    absent = make("system-deps", "SYSTEM_DEPS=chromium:chromium "
                  "granlib-no-such-tool:granlib-no-such-package", USER_ID="1000")
    assert absent.returncode != 0
    lines = [line for line in absent.stderr.splitlines() if not line.startswith("make:")]
    assert lines == ["make system-deps: missing Debian packages: granlib-no-such-package; "
                     "install them with: sudo apt-get install -y granlib-no-such-package"], lines


def test_binary_scan_finds_calls():
    source = '''
import shutil, subprocess
CHROME = "/usr/bin/chromium"
def f(pdf):
    subprocess.run(["pdftotext", "-layout", pdf, "-"], check=True)
    subprocess.check_output("latexmk -pdf book.tex", shell=True)
    shutil.which("ffmpeg")
    launch(executable_path="/usr/local/bin/inkscape")
    tool = "pdfimages"
    subprocess.run([sys.executable, "-m", "granlib"])
    subprocess.run(["make", "-s"])
'''
    assert binaries_in_python(source) == {"chromium", "pdftotext", "latexmk", "ffmpeg",
                                          "inkscape", "pdfimages"}
    makefile = ("x:\n\t$(PY) -m pytest\n\t@cd out && latexmk -pdf granlib.tex | tee log\n"
                "\tgs -q -o out.png in.pdf \\\n\t  && dot -Tsvg a.dot\n"
                "\tenv -u MPLBACKEND PATH=x pdftotext a.pdf - ; rm -f a\n"
                "\t\"$$tmp/venv/bin/python\" -m pip freeze\n"
                "\t$(PY) -m pip install \"$$(grep -i '^pip==' $(LOCK))\" && $(foo $(bar)) x\n")
    assert binaries_in_makefile(makefile) == {"latexmk", "pdftotext", "gs", "dot"}


def test_numba_cache_folder_follows_the_sources(tmp_path):
    # numba keys a cached function on its own file only; granlib keys the whole cache on a
    # hash of the compiled modules' sources, so an edit of one module cannot leave another's
    # stale code (tests/test_compiled_cache.py checks which modules the hash covers)
    import os
    import subprocess
    import sys
    from pathlib import Path

    import granlib

    code = "import os, granlib; print(os.environ['NUMBA_CACHE_DIR'])"
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.strip()
    assert Path(out).name == f"numba-{granlib.numba_cache_key()}"
    mine = str(tmp_path / "cache")
    out = subprocess.run([sys.executable, "-c", code], env=dict(env, NUMBA_CACHE_DIR=mine),
                         capture_output=True, text=True, check=True).stdout.strip()
    assert out == mine
