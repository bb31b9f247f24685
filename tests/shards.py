"""The unit tests in parts that take about as long as each other: ``pytest --shard K/N``.

``make test`` runs the unit tests as several make jobs beside the book's tests and nbval, so
that its two job slots stay busy until the end (one job of 11 minutes beside two of 4 and 6
left one core idle for minutes).  A part is a set of whole test files (module fixtures are
built once, tests that share a file stay in order), chosen by the longest-first rule: files
from the longest down, each to the part with the least time so far.  The times are the
seconds each file took, as recorded in ``tests/durations.json`` by ``make durations``; a file
it does not name counts as its tests' number times the median seconds per test.  A stale
record makes the parts less even, never loses or repeats a test: every collected file is in
exactly one part by construction (tests/test_shards.py).

Imported by ``tests/conftest.py`` (``tests/`` is on ``sys.path``).
"""

from __future__ import annotations

import json
from pathlib import Path

#: Seconds per test file, written by ``make durations`` (``pytest --record-durations``).
DURATIONS = Path(__file__).resolve().parent / "durations.json"


def parse(spec: str) -> tuple[int, int]:
    """``"K/N"`` -> ``(K, N)`` with ``1 <= K <= N``; ValueError naming the option otherwise."""
    try:
        k, n = (int(part) for part in spec.split("/"))
    except ValueError:
        raise ValueError(f"--shard must be K/N with integers 1 <= K <= N (got {spec!r})") \
            from None
    if not 1 <= k <= n:
        raise ValueError(f"--shard must be K/N with integers 1 <= K <= N (got {spec!r})")
    return k, n


def recorded() -> dict:
    """file -> seconds from :data:`DURATIONS` (empty if it is missing or unreadable)."""
    try:
        data = json.loads(DURATIONS.read_text())
    except (OSError, ValueError):
        return {}
    if not isinstance(data, dict):
        return {}
    return {str(k): float(v) for k, v in data.items() if isinstance(v, (int, float))}


def weights(counts: dict, seconds: dict) -> dict:
    """file -> expected seconds: the recorded time, or the file's number of tests times the
    median recorded seconds per test (0.1 s with no record)."""
    per_test = sorted(seconds[f] / counts[f] for f in counts if f in seconds and counts[f])
    typical = per_test[len(per_test) // 2] if per_test else 0.1
    return {f: seconds[f] if f in seconds else counts[f] * typical for f in counts}


def assign(weight: dict, n: int) -> dict:
    """file -> part (1..n): longest first, each to the part with the least time so far (the
    lowest-numbered on a tie); files of equal time in name order, so every process that
    collects the same files makes the same parts."""
    load = [0.0] * n
    part = {}
    for f in sorted(weight, key=lambda f: (-weight[f], f)):
        i = min(range(n), key=lambda j: (load[j], j))
        part[f] = i + 1
        load[i] += weight[f]
    return part
