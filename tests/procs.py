"""Processes as Linux shows them in /proc: what the tests of signals and workers look at.

Imported by the tests as ``procs`` (``tests/`` is on ``sys.path`` through its conftest.py).
"""

from __future__ import annotations

import signal
import time
from pathlib import Path


def _stat_fields(pid):
    # the fields after the command name, which is in parentheses and may hold spaces
    return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()


def children(pid) -> list:
    """Pids whose parent is ``pid``."""
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = _stat_fields(entry.name)
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry.name))
    return out


def cmdline(pid) -> bytes:
    """The command line of ``pid`` (empty once it is gone)."""
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return b""


def workers(pid) -> list:
    """The children of ``pid`` but multiprocessing's resource tracker."""
    return [p for p in children(pid) if b"resource_tracker" not in cmdline(p)]


def alive(pid) -> bool:
    """True if ``pid`` runs (a zombie waiting for its reaper counts as dead)."""
    try:
        state = _stat_fields(pid)[0]
    except OSError:
        return False
    return state not in ("Z", "X")


def exists(pid) -> bool:
    """True if ``pid`` is in /proc at all (a zombie not yet reaped counts)."""
    return Path(f"/proc/{pid}").exists()


def ignored_signals(pid) -> set:
    """Which of SIGINT and SIGTERM ``pid`` ignores (its SigIgn mask in /proc/PID/status)."""
    line = next(ln for ln in Path(f"/proc/{pid}/status").read_text().splitlines()
                if ln.startswith("SigIgn:"))
    mask = int(line.split()[1], 16)
    return {s for s in (signal.SIGINT, signal.SIGTERM) if mask & (1 << (s - 1))}


def wait_gone(pids, timeout) -> list:
    """Wait up to ``timeout`` s for ``pids`` to end; those still running."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if not any(alive(p) for p in pids):
            return []
        time.sleep(0.05)
    return [p for p in pids if alive(p)]
