"""The runs of the study chapters, as those chapters need them.

The studies themselves are :mod:`granlib.studies`'; what is here is how a chapter calls them:
a grid that may hold combinations granlib rejects (the sweeps), and an uncertainty study whose
runs are kept in a folder beside the book for its next execution.  Each function is one
chapter's, so it lives with the chapters rather than with the studies.
"""

from __future__ import annotations

from pathlib import Path

from ..params import ParameterError
from ..studies.sweep import INVALID, sweep_rows
from ..studies.uncertainty import run_study

__all__ = ["sweep_grid", "study_file", "cached_study"]


def sweep_grid(kind: str, axes: dict) -> tuple[list, list]:
    """Run a grid of cases, the combinations granlib rejects set apart.

    ``strict=False`` (:func:`granlib.studies.sweep.sweep_rows`): a value no case can use is
    part of the map, not a typo.

    Parameters
    ----------
    kind : {"single", "double"}
        The model.
    axes : dict
        The grid's axes and fixed inputs, as :func:`granlib.studies.sweep.sweep_rows` reads
        them.

    Returns
    -------
    (list, list)
        ``(case, summary)`` of the valid cases in grid order, and ``(case, reason)`` of each
        case granlib rejects.
    """
    done = sweep_rows(kind, axes, strict=False)
    return ([(c, s) for c, s in done if s["status"] != INVALID],
            [(c, s["message"]) for c, s in done if s["status"] == INVALID])


def study_file(cache_dir, kind: str, n_base: int, rel_range: float, distribution: str,
               seed: int) -> Path | None:
    """Where a study's runs are kept: a CSV file in ``cache_dir`` named after the study's kind,
    ``n_base``, ``rel_range``, ``distribution`` and ``seed``, such as
    ``single-n64-r0.1-uniform-s7.csv``.

    The folder is made if need be; None when ``cache_dir`` is None or cannot be made.
    """
    if cache_dir is None:
        return None
    try:
        Path(cache_dir).mkdir(parents=True, exist_ok=True)
    except OSError:  # no folder to keep the runs in: computed without one
        return None
    return Path(cache_dir) / f"{kind}-n{n_base}-r{rel_range:g}-{distribution}-s{seed}.csv"


def cached_study(kind: str, cases, cache_dir, *, rel_range: float, distribution: str,
                 n_base: int, seed: int, jobs: int | None):
    """An uncertainty study (:func:`granlib.studies.uncertainty.run_study`) whose runs are kept
    in ``cache_dir`` and reused at the next execution for the same inputs and model code.

    A kept file that is not a study's (damaged, or another file) is removed and the study
    computed afresh; ``cache_dir=None`` always computes.
    """
    csv = study_file(cache_dir, kind, n_base, rel_range, distribution, seed)
    options = dict(rel_range=rel_range, distribution=distribution, n_base=n_base, seed=seed,
                   jobs=jobs, csv=csv)
    try:
        return run_study(kind, cases, resume=True, **options)
    except ParameterError as exc:
        if csv is None or not str(exc).startswith("csv:"):
            raise
        csv.unlink()
        return run_study(kind, cases, **options)
