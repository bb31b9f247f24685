"""granlib: a single and a double pendulum plunging into granular matter.

A reproduction, and extension, of Lee & Marghitu, *Impact of a Planar Kinematic Chain with
Granular Matter* (The Mathematica Journal): the resistance force of Eq. (1)-(4), the equations of
motion of both models derived with sympy, the paper's fixed-step methods and exact event-driven
solutions.
"""

__all__ = ["DoublePendulum", "ParameterError", "ResistanceCoefficients", "SinglePendulum",
           "simulate_single", "simulate_double", "simulate_chain", "Chain"]
__version__ = "0.1.0"


def _numba_cache_dir():
    """Point numba's disk cache at a folder named after a hash of granlib's sources.

    numba keys a cached function on its own file only: a function of ``double.py`` that
    calls one of ``events.py`` keeps its old machine code after ``events.py`` changes (a
    ``git pull`` that edits one module would run stale code).  One folder per version of the
    sources makes any change a fresh cache; the folders of other versions are removed once
    unused for an hour.  A
    ``NUMBA_CACHE_DIR`` set by the user is left alone.
    """
    import hashlib
    import os
    import shutil
    import sys
    import time
    from pathlib import Path

    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for source in sorted(here.glob("*.py")):
        digest.update(source.name.encode())
        digest.update(source.read_bytes())
    base = here / "__pycache__"
    if not os.access(base if base.exists() else here, os.W_OK):
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "granlib"
    folder = base / f"numba-{digest.hexdigest()[:16]}"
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
        from .single import simulate_single
        return simulate_single
    if name == "simulate_double":
        from .double import simulate_double
        return simulate_double
    if name in ("simulate_chain", "Chain"):
        from . import chain
        return getattr(chain, name)
    raise AttributeError(f"module 'granlib' has no attribute {name!r}")
