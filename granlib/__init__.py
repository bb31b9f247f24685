"""granlib: a kinematic chain plunging into granular matter.

A reproduction, and extension, of Lee & Marghitu, *Impact of a Planar Kinematic Chain with
Granular Matter* (The Mathematica Journal): the resistance force of Eq. (1)-(4), the equations of
motion derived with sympy and the numerics generated from them, the paper's fixed-step methods
and exact event-driven solutions for the single and the double pendulum; beyond the paper, a
chain of n links (pinned at O or with a free base), a second resistance law (resistive force
theory over the immersed part) and the studies of the later chapters.

``import granlib`` is cheap (no numpy, no numba): the names of ``__all__`` are loaded on first
use.  The package points numba's disk cache at a folder named after a digest of the compiled
modules' sources (``granlib.numba_cache_key``), so that an edit of compiled code is never
answered with the machine code of before.
"""

__all__ = ["DoublePendulum", "ParameterError", "ResistanceCoefficients", "SinglePendulum",
           "simulate_single", "simulate_double", "simulate_chain", "Chain"]
__version__ = "0.1.0"

import re  # noqa: E402  (the cache key below; cheap, unlike numpy)

# -- the compiled modules and the numba cache folder -------------------------------------------
#
# Read as text (a regular expression per line, a few milliseconds for the whole package: this
# runs at every ``import granlib``, before the command line handles its first signal).

# (each pattern starts with a literal, which the regular expression engine searches fast)
_NUMBA_IMPORT = re.compile(r"(?:import|from)[ \t]+numba\b")
_FROM_IMPORT = re.compile(r"from[ \t]+(\.+[\w.]*|granlib\b[\w.]*)[ \t]+import[ \t]+"
                          r"(\([^)]*\)|[^\n]*)")
_PLAIN_IMPORT = re.compile(r"import[ \t]+(granlib\.[\w.]+)")
_TOP_LEVEL = re.compile(r"\n(?=[^\s#)\]}])")  # a line that starts a top-level statement
_COMPILING = ("numba.", "njit", "register_jitable", "cfunc", "generated_jit")
# docstrings and comments, which name numba freely (removed before a body is read)
_PROSE = re.compile(r'"""[\s\S]*?"""|\'\'\'[\s\S]*?\'\'\'|#[^\n]*')


def _at_line_start(text, match):
    start = text.rfind("\n", 0, match.start()) + 1
    return not text[start:match.start()].strip()


def _module_name(path, root):
    return ".".join(("granlib", *path.relative_to(root).with_suffix("").parts)).removesuffix(
        ".__init__")


def _imports(text, name, is_package, modules):
    """``(module, imported names)`` of each granlib import in ``text`` (module ``name``)."""
    out = []
    for match in _FROM_IMPORT.finditer(text):
        if not _at_line_start(text, match):
            continue
        source, names = match.groups()
        if source.startswith("."):
            level = len(source) - len(source.lstrip("."))
            package = name.split(".") if is_package else name.split(".")[:-1]
            base = package[:len(package) - level + 1]
            target = ".".join(base + ([source.lstrip(".")] if source.lstrip(".") else []))
        else:
            target = source
        imported = [n.split(" as ")[0].strip() for n in "".join(
            line.split("#")[0] for line in names.strip("()").splitlines(True)).split(",")]
        submodules = [f"{target}.{n}" for n in imported if f"{target}.{n}" in modules]
        if len(submodules) < len(imported):  # not only modules (``from . import forces``)
            out.append((target, imported))
        out.extend((m, []) for m in submodules)
    out.extend((m.group(1), []) for m in _PLAIN_IMPORT.finditer(text) if _at_line_start(text, m))
    return [(t, n) for t, n in out if t in modules]


def _helpers(text, imported=()):
    """Top-level functions of a numba module that compile what they are given (``jit``,
    ``make_euler_step`` ...): their code (not their docstring or comments) calls numba, or
    another such function, or one of ``imported`` (such functions of other modules that this
    one imports); the imported ones are this module's helpers too (a re-export)."""
    calls = {}
    for chunk in _TOP_LEVEL.split(text):
        if chunk.startswith("def "):
            calls[chunk[4:chunk.find("(")].strip()] = [chunk, None]

    def says(entry, words):
        if not any(w in entry[0] for w in words):  # fast: most bodies name none of them
            return False
        if entry[1] is None:
            entry[1] = _PROSE.sub("", entry[0])
        return any(w in entry[1] for w in words)

    found, grown = set(imported), True
    while grown:
        grown = False
        for name, entry in calls.items():
            if name not in found and (says(entry, _COMPILING)
                                      or says(entry, [f"{h}(" for h in found])):
                found.add(name)
                grown = True
    return found


def compiled_modules(root=None) -> list:
    """The source files (paths relative to ``root``, the package folder) of granlib's compiled
    code: every module, at any depth, that imports numba or compiles its functions with such a
    module's helpers (``@jit``, ``make_euler_step`` ...), and every granlib module that these
    import (the functions and constants compiled code reaches: the generated modules, the
    force law ...).

    An edit of any other module (the command line, the sweeps, a study, a docstring there)
    cannot change compiled machine code, so it keeps the compiled cache
    (:func:`numba_cache_key`).
    """
    root, files, texts, imports = _sources(root)
    numba_modules = {n for n, t in texts.items() if "numba" in t and any(
        _NUMBA_IMPORT.match(line.lstrip()) for line in t.splitlines() if "numba" in line)}
    helpers = {n: _helpers(texts[n]) for n in numba_modules}
    seeds = {n: set() for n in numba_modules}
    grown = True
    while grown:  # helpers imported from another numba module (compile_cache.jit ...) count
        grown = False
        for n in numba_modules:
            imported = {i for target, names in imports[n] for i in names
                        if i in helpers.get(target, ())}
            if imported != seeds[n]:  # a module is read again only when it gains a seed
                seeds[n], helpers[n], grown = imported, _helpers(texts[n], imported), True
    compiled = set(numba_modules)
    grown = True
    while grown:  # a module using a helper of a compiled module (through an import)
        grown = False
        for name in set(files) - compiled:
            if any(set(names) & helpers.get(target, set()) for target, names in imports[name]):
                compiled.add(name)
                grown = True
    compiled = _closure(compiled, imports)  # and what compiled code imports, transitively
    return sorted(files[n].relative_to(root).as_posix() for n in compiled)


def _sources(root=None):
    """``(root, files, texts, imports)`` of the package in ``root`` (this one by default):
    module name -> path, -> source, -> :func:`_imports`, at every depth of subpackages."""
    from pathlib import Path

    root = Path(__file__).resolve().parent if root is None else Path(root)
    files = {_module_name(p, root): p for p in sorted(root.rglob("*.py"))
             if "__pycache__" not in p.parts and ".ipynb_checkpoints" not in p.parts}
    texts = {n: p.read_text(encoding="utf-8", errors="replace") for n, p in files.items()}
    imports = {n: _imports(t, n, files[n].name == "__init__.py", files)
               for n, t in texts.items()}
    return root, files, texts, imports


def _closure(names, imports) -> set:
    """``names`` and every granlib module they import (at any depth of their code),
    transitively."""
    reached, todo = set(names), list(names)
    while todo:
        for target, _ in imports[todo.pop()]:
            if target not in reached:
                reached.add(target)
                todo.append(target)
    return reached


def reached_modules(roots, root=None) -> list:
    """The source files (relative to the package folder ``root``) of the modules ``roots``
    (dotted names inside the package, e.g. ``"single"`` or ``"models.chain"``) and of every
    granlib module they import, transitively, subpackages included; the package's own
    ``__init__.py`` is left out (it holds no numerics)."""
    root, files, _, imports = _sources(root)
    reached = _closure([f"granlib.{r}" for r in roots], imports)
    while True:  # importing granlib.a.b runs granlib/a/__init__.py (and what it imports)
        parents = {n.rsplit(".", 1)[0] for n in reached if "." in n} & set(files) - {"granlib"}
        if parents <= reached:
            break
        reached = _closure(reached | parents, imports)
    reached -= {"granlib"}
    return sorted(files[n].relative_to(root).as_posix() for n in reached)


def numba_cache_key(root=None) -> str:
    """A digest of the compiled modules' sources (:func:`compiled_modules`): the name of the
    numba cache folder."""
    import hashlib
    from pathlib import Path

    root = Path(__file__).resolve().parent if root is None else Path(root)
    digest = hashlib.sha256()
    for relative in compiled_modules(root):
        digest.update(relative.encode() + b"\0")
        digest.update((root / relative).read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def _numba_cache_dir():
    """Point numba's disk cache at a folder named after a hash of the compiled modules.

    numba keys a cached function on its own file only: a function of ``double.py`` that
    calls one of ``events.py`` keeps its old machine code after ``events.py`` changes (a
    ``git pull`` that edits one module would run stale code).  One folder per version of the
    compiled modules' sources (:func:`numba_cache_key`) makes any change there a fresh cache,
    while an edit elsewhere (the command line, a sweep, a notebook) keeps it; the folders of
    other versions are removed once unused for an hour.  A ``NUMBA_CACHE_DIR`` set by the user
    is left alone.
    """
    import os
    import shutil
    import sys
    import time
    from pathlib import Path

    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    here = Path(__file__).resolve().parent
    base = here / "__pycache__"
    if not os.access(base if base.exists() else here, os.W_OK):
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "granlib"
    folder = base / f"numba-{numba_cache_key(here)}"
    for old in base.glob("numba-*") if base.exists() else ():
        # another version's folder, unused for an hour (a process of it may still run)
        try:
            stale = old != folder and time.time() - old.stat().st_mtime > 3600
        except OSError:
            continue
        if stale:
            shutil.rmtree(old, ignore_errors=True)
    os.environ["NUMBA_CACHE_DIR"] = str(folder)  # this process and the processes it starts
    if "numba" in sys.modules:  # numba read its configuration already
        sys.modules["numba"].config.CACHE_DIR = str(folder)


_numba_cache_dir()


def __getattr__(name):
    # Lazy: importing granlib stays cheap (no numpy, no numba) until something is used, so that
    # ``python -m granlib`` handles signals from its first milliseconds (granlib.cli).
    if name in ("DoublePendulum", "ParameterError", "ResistanceCoefficients", "SinglePendulum"):
        from . import params
        return getattr(params, name)
    if name == "simulate_single":
        from .models.single import simulate_single
        return simulate_single
    if name == "simulate_double":
        from .models.double import simulate_double
        return simulate_double
    if name in ("simulate_chain", "Chain"):
        from .models import chain
        return getattr(chain, name)
    raise AttributeError(f"module 'granlib' has no attribute {name!r}")
