"""What the tests of sweeps, resumes and signals share: ``python -m granlib`` started as a
process, its workers waited for, its exit after a signal checked; a command line interrupted
inside its final write; a sweep written once (the ``swept`` fixture of tests/conftest.py) and
a sweep file with one cell edited.

Imported by the tests as ``runners`` (``tests/`` is on ``sys.path`` through its conftest.py).
"""

from __future__ import annotations

import csv
import io
import subprocess
import sys
import textwrap
import time

import procs


def start(argv, cwd, **popen):
    """``python -m granlib`` with ``argv`` started in ``cwd``, stdout and stderr piped (bytes
    unless ``text=True`` is passed)."""
    popen.setdefault("stdout", subprocess.PIPE)
    popen.setdefault("stderr", subprocess.PIPE)
    return subprocess.Popen([sys.executable, "-m", "granlib", *argv], cwd=cwd, **popen)


def wait_for_workers(proc, count=1, timeout=30.0, poll=0.1):
    """The worker processes of ``proc`` (:func:`procs.workers`) once there are ``count`` of
    them, or those there are when ``timeout`` s have passed or ``proc`` has ended."""
    end = time.monotonic() + timeout
    workers = []
    while time.monotonic() < end and len(workers) < count and proc.poll() is None:
        time.sleep(poll)
        workers = procs.workers(proc.pid)
    return workers


def assert_interrupted(proc, sig, err, took):
    """``proc`` ended by ``sig`` as granlib ends: exit 128 + sig within 1 s of the signal
    (``took``), nothing on stderr (``err``, bytes) but ``granlib:`` lines, the last
    ``granlib: interrupted by ...``."""
    assert proc.returncode == 128 + sig, err
    assert took < 1.0, f"{took:.2f} s from the signal to the exit"
    lines = err.decode().splitlines()
    assert lines[-1].startswith("granlib: interrupted by"), err
    assert not [ln for ln in lines if not ln.startswith("granlib:")], err


def assert_interrupted_without_file(proc, sig, err=None):
    """``proc`` (finished) ended by ``sig`` with granlib's one line for a run that wrote
    nothing: exit 128 + sig, stderr (``err``, else the captured ``proc.stderr``) the one line
    ``granlib: interrupted by SIG...; no output file was written``."""
    err = proc.stderr if err is None else err
    err = err if isinstance(err, str) else err.decode()
    assert proc.returncode == 128 + sig, err
    assert err.splitlines() == [f"granlib: interrupted by {sig.name}; no output file was "
                                f"written"], err


def run_script(script, cwd, timeout=60, **placeholders):
    """``python -c script`` in ``cwd``, each placeholder of ``script`` (a keyword's name)
    replaced by its value; the finished ``subprocess.CompletedProcess`` (bytes captured)."""
    for name, value in placeholders.items():
        script = script.replace(name, value)
    return subprocess.run([sys.executable, "-c", script], cwd=cwd, capture_output=True,
                          timeout=timeout)


def patched_granlib(cwd, prologue, argv, timeout=120):
    """``python -m granlib`` with ``argv`` in ``cwd`` (its ``__main__``, exit path and all),
    the code ``prologue`` (a patch) run first; the finished ``subprocess.CompletedProcess``,
    its output as text."""
    script = textwrap.dedent(prologue) + textwrap.dedent(f"""
        import runpy, sys
        sys.argv = ["granlib", *{argv!r}]
        runpy.run_module("granlib", run_name="__main__", alter_sys=True)
    """)
    return subprocess.run([sys.executable, "-c", script], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout)


def signal_during_final_write(cwd, argv, sig, timeout=60):
    """Run ``python -m granlib`` with ``argv`` in ``cwd``, the signal ``sig`` raised from
    inside its final write (as the temporary file is synced, before it replaces the earlier
    file): the real handler must act.  Returns the finished ``subprocess.CompletedProcess``."""
    script = textwrap.dedent(f"""
        import os, signal, sys
        real = os.fsync
        def fsync(fd):
            os.kill(os.getpid(), signal.{sig.name})
            real(fd)
        os.fsync = fsync
        from granlib.cli import main
        sys.exit(main({argv!r}))
    """)
    return subprocess.run([sys.executable, "-c", script], cwd=cwd, capture_output=True,
                          timeout=timeout)


def assert_refused_untouched(path, text, run, match):
    """``text`` written to ``path``: ``run()`` raises the ParameterError ``match`` says and
    leaves the file as it was."""
    import pytest

    from granlib.params import ParameterError

    path.write_text(text)
    with pytest.raises(ParameterError, match=match):
        run()
    assert path.read_text() == text


def corrupt_cell(text, column, value, row=1):
    """The CSV ``text`` with the cell of ``column`` in data row ``row`` (1 = the first after
    the header) replaced by ``value``."""
    rows = list(csv.reader(io.StringIO(text)))
    rows[row][rows[0].index(column)] = value
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(rows)
    return buf.getvalue()


class Swept:
    """Sweep files written once: ``swept(kind, axes, **options)`` is the bytes of
    ``run_sweep(kind, axes, path, jobs=1, **options)``, computed at the first call of the
    session (under ``folder``) and kept (a sweep is deterministic: a fresh run gives the same
    bytes).  The ``swept`` fixture of tests/conftest.py."""

    def __init__(self, folder):
        self.folder, self.files = folder, {}

    def __call__(self, kind, axes, **options) -> bytes:
        from granlib.studies import sweep

        key = repr((kind, sorted(axes.items()), sorted(options.items())))
        if key not in self.files:
            out = self.folder / f"{len(self.files)}.csv"
            sweep.run_sweep(kind, axes, out, jobs=1, **options)
            self.files[key] = out.read_bytes()
        return self.files[key]
