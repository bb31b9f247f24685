"""Parameter sweeps: a grid of cases, run on worker processes, written atomically to CSV.

A grid axis is a single value, a comma list (``30,45,60``) or ``START:STOP:N`` (N evenly
spaced values from START to STOP inclusive).  Cases are the Cartesian product of the axes, in
the order the axes are given, the last varying fastest.  Each CSV row holds every input under
its flag's name, ``method``, ``until_rest``, the case's ``--json`` outputs (nested lists as JSON
text), ``model_version`` (:func:`granlib.studies.cases.model_version`) and ``row_digest``
(:func:`row_digest`, a checksum of the other cells); every row has the same columns
(:func:`granlib.studies.cases.summary_keys`), empty where a value does not apply.

The chain (``kind="chain"``, :mod:`granlib.models.chain`).  An axis over ``n`` or a scalar is as
above; an axis over a list (``q0``, ``dq0``, ``m``, ``L``: one value per link) is one comma list or
several separated by ``;`` (``"80,60,45;70,50,40"``, from Python a list of lists); an axis over
one link's entry (``q0_2``, ``L_3``, ...; flags ``--q0-2``, ``--L-3``) is a value, a comma list or
``START:STOP:N`` and sets that entry of the list given or of the default one.  The CSV's input
columns are ``n``, ``q0-1`` ... ``L-6`` (empty beyond n) and the scalars, each case made whole
(:func:`granlib.studies.cases.resolve_chain`), which is also the key ``resume`` matches.

Invalid cases.  Every case is validated before anything runs.  A value that is invalid in
every case that holds it (a mass of 0, ``dq0 > 0``) is a mistake: the sweep stops with the
usual one-line error.  A combination that is invalid although each of its values is valid in
some case (``dq10``, ``dq20`` pairs that move the tip out of the bed) becomes a row with
``status`` = :data:`INVALID` and the reason in ``message``; the valid cases are computed.  A
case whose computation raises (a defect of granlib) becomes a row with ``status`` =
:data:`FAILED` and the exception in ``message``; the other rows are kept.

Processes.  The cases run on the spawned worker processes of
:class:`granlib.runtime.workers.WorkerPool` (re-exported here): a worker ignores SIGINT from
its first instruction (the parent decides), dies with its parent and can be killed at once,
even inside a compiled loop, which a thread in the same process cannot be.
:func:`~granlib.runtime.workers.kill_workers` and :func:`remove_temp_files` are what the
command line's signal handler calls.  Given ``scheduler`` (the address of a Dask scheduler,
``--scheduler``), the cases run on that cluster's workers instead
(:func:`granlib.runtime.cluster.run_on_cluster`), and the file is the same byte for byte.

Files.  The file is written to a temporary file in the target's folder and renamed into place,
so an interrupted sweep leaves no partial file.  A new file gets the permissions of the umask
(as ``open`` would), an existing one keeps its mode; a symbolic link is followed (the file it
points to is replaced, the link stays); a target that is not a regular file (``/dev/null``, a
pipe) is refused.  ``resume=True`` reuses the rows of an earlier file written by this granlib
(same inputs, method, ``until_rest`` and model version) that are exactly what it wrote: each
checked as strictly as a fresh result, and its ``row_digest`` matching its cells.  A file that
is not such a sweep is refused and left untouched; a well-formed row whose digest does not
match (an edited value) is computed again and counted (see ``_reusable_rows`` for why
it is not refused).  A resumed file is byte-identical to a fresh run of the same sweep.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import os
import stat
import sys
from pathlib import Path

from ..params import ParameterError, check_count, check_flag, check_number

# the pool's names as this module always exported them (granlib.runtime.workers documents them)
from ..runtime.workers import WorkerDied, WorkerPool, kill_workers, signals_held  # noqa: F401
from .cases import (
    CHAIN_INPUTS,
    CHAIN_LISTS,
    CHAIN_MAX_LINKS,
    INPUTS,
    METHODS,
    case_summary,
    chain_cells,
    chain_entry_names,
    chain_input_names,
    estimate_seconds,
    flag,
    model_version,
    summary_keys,
    validate_case,
)

__all__ = ["parse_axis", "grid", "run_sweep", "sweep_rows", "read_rows", "MAX_CASES",
           "INVALID", "FAILED", "estimate_seconds", "remove_temp_files", "PROGRESS_MODES",
           "write_cases", "row_digest", "resume_note", "written_files", "refusals"]

#: Most cases one sweep may hold (the product of its axes' lengths).
MAX_CASES = 100_000

#: ``status`` of a row whose inputs form an invalid combination (the reason in ``message``).
INVALID = -1
#: ``status`` of a row whose computation raised (a defect; the exception in ``message``).
FAILED = -2

#: ``progress``: a bar (tqdm), one line per percent on stderr, nothing; None picks the bar on
#: a terminal and the lines otherwise.
PROGRESS_MODES = ("bar", "lines", "none")


def parse_axis(name: str, text) -> list[float]:
    """Values of one grid axis from ``"v"``, ``"a,b,c"`` or ``"START:STOP:N"``."""
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        values = [check_number(name, text)]
    elif isinstance(text, (list, tuple)):
        values = [check_number(f"{name}[{i}]", v) for i, v in enumerate(text)]
    elif not isinstance(text, str):
        raise ParameterError(f"{name} must be a number, a comma list or START:STOP:N "
                             f"(got {text!r})")
    elif ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise ParameterError(f"{name} must be START:STOP:N (got {text!r})")
        try:
            start, stop = float(parts[0]), float(parts[1])
        except ValueError:
            raise ParameterError(f"{name}: START and STOP must be numbers (got {text!r})") from None
        try:
            n = int(parts[2])
        except ValueError:
            raise ParameterError(f"{name}: N must be an integer >= 1 (got {text!r})") from None
        if n < 1:
            raise ParameterError(f"{name}: N must be an integer >= 1 (got {text!r})")
        if n > MAX_CASES:
            raise ParameterError(f"{name}: N must be <= {MAX_CASES} (got {n})")
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise ParameterError(f"{name} must hold finite numbers (got {text!r})")
        if n == 1:
            if start != stop:
                raise ParameterError(f"{name}: with N = 1, START and STOP must be equal "
                                     f"(got {text!r})")
            values = [start]
        else:
            values = [start + (stop - start) * i / (n - 1) for i in range(n)]
    else:
        try:
            values = [float(v) for v in text.split(",")]
        except ValueError:
            raise ParameterError(f"{name} must be a number, a comma list or START:STOP:N "
                                 f"(got {text!r})") from None
    if not values or not all(math.isfinite(v) for v in values):
        raise ParameterError(f"{name} must hold finite numbers (got {text!r})")
    return values


def grid(kind: str, axes: dict) -> list[dict]:
    """All cases (dicts of input name -> value) of the product of ``axes``, in the order of
    ``axes`` (the last varying fastest)."""
    if kind == "chain":
        return _chain_grid(axes)
    if not isinstance(kind, str) or kind not in INPUTS:
        raise ParameterError(f"model must be 'single' or 'double' (got {kind!r})")
    if not isinstance(axes, dict):
        raise ParameterError(f"axes must be a dict of parameter name -> value, comma list or "
                             f"START:STOP:N (got {axes!r})")
    for name in axes:
        if name not in INPUTS[kind]:
            raise ParameterError(f"unknown parameter {name!r} for the {kind} pendulum")
    names = list(axes)
    values = [parse_axis(n, axes[n]) for n in names]
    return _product(names, values)


def _product(names, values):
    total = math.prod(len(v) for v in values)
    if total > MAX_CASES:
        raise ParameterError(f"the grid has {total} cases; at most {MAX_CASES} are allowed")
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*values)]


def _shown(case):
    return ", ".join(f"{_column(k)}={_shown_value(v)}" for k, v in case.items())


def _shown_value(v):
    if isinstance(v, tuple):  # a chain's list
        return ",".join(f"{x:g}" for x in v)
    return f"{v:g}"


# -- the chain's axes -------------------------------------------------------------------------

def parse_list_axis(name: str, text) -> list[tuple]:
    """Values of a chain's list axis: per-link lists (``"80,60,45"``), alternatives separated
    by ``;`` (``"80,60,45;70,50,40"``), or from Python a list of lists (or one list of
    numbers)."""
    allowed = (f"{name} must be a comma list of 1 to {CHAIN_MAX_LINKS} numbers, one per "
               f"link, or several such lists separated by ';'")
    if isinstance(text, (list, tuple)) and text and all(
            isinstance(v, (list, tuple)) for v in text):
        alternatives = [list(v) for v in text]
    elif isinstance(text, (list, tuple)):
        alternatives = [list(text)]
    elif isinstance(text, str):
        alternatives = [a.split(",") for a in text.split(";")]
    else:
        raise ParameterError(f"{allowed} (got {text!r})")
    values = []
    for alt in alternatives:
        if not 1 <= len(alt) <= CHAIN_MAX_LINKS:
            raise ParameterError(f"{allowed} (got {text!r})")
        try:
            numbers = tuple(float(v) if isinstance(v, str) else check_number(name, v)
                            for v in alt)
        except (ValueError, ParameterError):
            raise ParameterError(f"{allowed} (got {text!r})") from None
        if not all(math.isfinite(v) for v in numbers):
            raise ParameterError(f"{name} must hold finite numbers (got {text!r})")
        values.append(numbers)
    return values


def _chain_grid(axes):
    if not isinstance(axes, dict):
        raise ParameterError(f"axes must be a dict of parameter name -> value, comma list or "
                             f"START:STOP:N (got {axes!r})")
    known = {*CHAIN_INPUTS, *CHAIN_LISTS, *chain_entry_names()}
    for name in axes:
        if name not in known:
            raise ParameterError(f"unknown parameter {name!r} for the chain")
    names = list(axes)
    values = [parse_list_axis(n, axes[n]) if n in CHAIN_LISTS else parse_axis(n, axes[n])
              for n in names]
    return _product(names, values)


def checked_grid(kind, axes, method, until_rest, strict=True):
    """The grid's cases and, for each, None or the reason it is invalid.

    Raises :class:`ParameterError` (before anything runs) for a value that is invalid in every
    case holding it (see the module's notes), unless ``strict`` is false: a map that is meant
    to reach past where the model applies then keeps every case, each with its reason.
    """
    cases = grid(kind, axes)
    if not isinstance(method, str) or method not in METHODS[kind]:
        raise ParameterError(f"method must be one of {METHODS[kind]} (got {method!r})")
    check_flag("until_rest", until_rest)
    check_flag("strict", strict)
    reasons = refusals(kind, cases, method, until_rest)
    if strict and any(r is not None for r in reasons):
        # a value of an axis that no case can use is a typo, not part of a map
        valid_somewhere = {(n, c[n]) for c, r in zip(cases, reasons, strict=True) if r is None
                           for n in c}
        for case, reason in zip(cases, reasons, strict=True):
            if reason is not None and any((n, v) not in valid_somewhere for n, v in case.items()):
                raise ParameterError(f"{reason} (in the case {_shown(case)})")
        if not cases[0]:  # no axes: the one case is the defaults
            raise ParameterError(reasons[0])
    return cases, reasons


def refusals(kind, cases, method, until_rest) -> list:
    """For each case, None if :func:`~granlib.studies.cases.validate_case` accepts it, else
    its one-line message (the row of a case that cannot run says why)."""
    reasons = []
    for case in cases:
        try:
            validate_case(kind, case, method, until_rest)
            reasons.append(None)
        except ParameterError as exc:
            reasons.append(str(exc))
    return reasons


def _column(name: str) -> str:
    return flag(name)[2:]


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, dict)):
        return json.dumps(value, sort_keys=True, allow_nan=False)
    return str(value)


def _row(job):
    """A case's summary without the inputs (they are the row's input columns); a case that
    raises becomes a FAILED row."""
    kind, inputs, method, until_rest = job
    try:
        summary = case_summary(job)
    except Exception as exc:  # a defect of granlib: one row says so, the others are kept
        return _status_row(kind, method, until_rest, FAILED,
                           f"the computation failed: {type(exc).__name__}: {exc}")
    summary.pop("parameters", None)
    summary.pop("model", None)
    return summary


def _status_row(kind, method, until_rest, status, message):
    keys = [k for k in summary_keys(kind, method, until_rest) if k != "model"]
    row = dict.fromkeys(keys)
    row.update(method=method, status=status, message=message)
    return row


# -- columns, and the strict reading of an earlier file ---------------------------------------

_META = ("method", "until_rest")
_VERSION_COLUMN = "model_version"
#: The last column: :func:`row_digest` of the row's other cells (``--resume`` reuses a row
#: only if it matches).
_DIGEST_COLUMN = "row_digest"
#: Hex digits of a row digest: 64 bits, far beyond any accidental match.
_DIGEST_LENGTH = 16
_INT_COLUMNS = {"status", "steps", "switches", "sign_flips_x", "sign_flips_z"}
_TEXT_COLUMNS = {"message", "stop_kind", "final_status"}
_JSON_COLUMNS = {"phases", "regimes"}


def _input_columns(kind):
    if kind == "chain":
        return [_column(n) for n in chain_input_names()]
    return [_column(n) for n in INPUTS[kind]]


def _output_keys(kind, method, until_rest):
    return [k for k in summary_keys(kind, method, until_rest) if k not in ("model", "method")]


def columns(kind: str, method: str, until_rest: bool, extra=()) -> list[str]:
    """The header of a sweep file: inputs, method, until_rest, outputs, (extra outputs,
    sorted), model_version, row_digest."""
    return (_input_columns(kind) + list(_META) + _output_keys(kind, method, until_rest)
            + sorted(extra) + [_VERSION_COLUMN, _DIGEST_COLUMN])


def row_digest(header, cells) -> str:
    """The ``row_digest`` cell of a row: the first 16 hex digits of a SHA-256 of the header
    and of the row's cells (``model_version`` among them), all but the digest's own.

    Any edit of a cell, two cells swapped (within a row, or between rows: the inputs are
    cells too), or a row moved to another file's header changes it.  It is a checksum, not a
    signature: it catches edits and damage, not someone who recomputes it on purpose.
    """
    import hashlib

    if len(cells) != len(header) - 1 or header[-1] != _DIGEST_COLUMN:
        raise ValueError("row_digest needs a sweep header and the row's other cells")
    # the unit and record separators cannot occur in a cell granlib writes, so the encoding
    # is one-to-one: "a,b" + "c" and "a" + "b,c" differ
    text = "\x1f".join(header[:-1]) + "\x1e" + "\x1f".join(cells)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:_DIGEST_LENGTH]


def _row_cells(kind, key_cells, method, until_rest, summary, out_keys):
    return (list(key_cells) + [method, _cell(until_rest)]
            + [_cell(summary.get(k)) for k in out_keys] + [model_version()])


class _BadCell(ValueError):
    pass


def _check_float(cell, nullable=True):
    if cell == "" and nullable:
        return None
    try:
        value = float(cell)
    except ValueError:
        raise _BadCell(f"{cell!r} is not a number") from None
    if not math.isfinite(value):
        raise _BadCell(f"{cell!r} is not a finite number")
    if repr(value) != cell:
        raise _BadCell(f"{cell!r} is not written as granlib writes numbers")
    return value


def _check_int(cell, nullable=True):
    if cell == "" and nullable:
        return None
    if not (cell.isdigit() or (cell[:1] == "-" and cell[1:].isdigit())) or str(int(cell)) != cell:
        raise _BadCell(f"{cell!r} is not an integer")
    return int(cell)


def _reject_constant(name):
    raise _BadCell(f"{name} in a JSON cell")


def _json_cell(cell, fits, what):
    """The JSON list in ``cell`` (None for an empty cell) if ``fits(value)`` and it is written
    exactly as granlib writes JSON; else :class:`_BadCell` saying it is not ``what``."""
    if cell == "":
        return None
    try:
        value = json.loads(cell, parse_constant=_reject_constant)
    except json.JSONDecodeError:
        raise _BadCell(f"{cell[:40]!r} is not JSON") from None
    if not isinstance(value, list) or not fits(value):
        raise _BadCell(f"{cell[:40]!r} is not {what}")
    if json.dumps(value, sort_keys=True, allow_nan=False) != cell:
        raise _BadCell(f"{cell[:40]!r} is not written as granlib writes JSON")
    return value


def _check_json(cell):
    return _json_cell(cell, lambda v: all(isinstance(x, dict) for x in v), "a list of regimes")


def _check_row(kind, row, out_keys, extra):
    """Raise :class:`_BadCell` unless ``row`` (column -> cell) could have been written by a
    fresh run: numbers finite and written as granlib writes them, status and message
    consistent.  Returns the row's status."""
    from ..solvers.integrators import STATUS_MESSAGES

    def checked(col, check, *args):
        try:
            return check(row[col], *args)
        except _BadCell as exc:
            raise _BadCell(f"column {col}: {exc}") from None

    if kind == "chain":
        _check_chain_inputs(row, checked)
    else:
        for col in _input_columns(kind):
            checked(col, _check_float, False)
    if row["method"] not in METHODS[kind]:
        raise _BadCell(f"column method: {row['method']!r} is not a method of the {kind} "
                       f"pendulum")
    if row["until_rest"] not in ("true", "false"):
        raise _BadCell(f"column until_rest: {row['until_rest']!r} is not true or false")
    status = checked("status", _check_int, False)
    not_run = status in (INVALID, FAILED)
    for col in out_keys:
        if col in ("status", "message"):
            continue
        if not_run and row[col] != "":
            raise _BadCell(f"column {col}: a row with status {status} holds no results")
        if kind == "chain" and col in _CHAIN_COLUMNS:
            checked(col, _CHAIN_COLUMNS[col])
        elif col in _INT_COLUMNS:
            checked(col, _check_int, col != "steps" or not_run)
        elif col in _JSON_COLUMNS:
            checked(col, _check_json)
        elif col not in _TEXT_COLUMNS:
            checked(col, _check_float)
    for col in extra:  # a column of a later granlib: a number in it must still be clean
        try:
            float(row[col])
        except ValueError:
            continue
        checked(col, _check_float)
    if row[_VERSION_COLUMN] == "":
        raise _BadCell(f"column {_VERSION_COLUMN} is empty")
    if not_run:
        return status
    if kind == "chain":
        links = int(row["n"])
        for name in CHAIN_LISTS:
            given = sum(row[_column(f"{name}_{i}")] != "" for i in range(1, CHAIN_MAX_LINKS + 1))
            if given < links:
                raise _BadCell(f"column {_column(f'{name}_{given + 1}')} is empty, but n = "
                               f"{links}")
            if given > links:
                raise _BadCell(f"column {_column(f'{name}_{links + 1}')} holds a value beyond "
                               f"n = {links} links")
    if status not in STATUS_MESSAGES or row["message"] != STATUS_MESSAGES[status]:
        raise _BadCell(f"status {row['status']!r} and message {row['message']!r} do not agree")
    if (row["stopping_time"] == "") != (status != 0):
        raise _BadCell(f"column stopping_time: {row['stopping_time']!r} with status {status} "
                       f"(a stopping time is given exactly when status is 0)")
    phases = "phases" if kind == "single" else "regimes"
    if row[phases] == "":
        raise _BadCell(f"column {phases} is empty")
    return status


def _check_bool(cell):
    if cell not in ("", "true", "false"):
        raise _BadCell(f"{cell!r} is not true or false")
    return None if cell == "" else cell == "true"


def _check_numbers(cell):
    """A JSON list of finite numbers (a chain's per-link extrema), as granlib writes it."""
    return _json_cell(cell, lambda v: bool(v) and all(
        isinstance(x, float) and math.isfinite(x) for x in v), "a list of numbers, one per link")


#: The chain's output columns that are not plain numbers, and their checks.
_CHAIN_COLUMNS = {"n_links": _check_int, "joint_in_bed": _check_int,
                  "tip_held_to_end": _check_bool, "q_min_deg": _check_numbers,
                  "q_max_deg": _check_numbers, "dq_min": _check_numbers,
                  "dq_max": _check_numbers}


def _check_chain_inputs(row, checked):
    """A chain row's inputs: n an integer in [1, 6]; each list's cells finite numbers, the
    first ones given and the rest empty; the scalars finite numbers."""
    links = checked("n", _check_int, False)
    if not 1 <= links <= CHAIN_MAX_LINKS:
        raise _BadCell(f"column n: {row['n']!r} is not a number of links in [1, "
                       f"{CHAIN_MAX_LINKS}]")
    for name in CHAIN_LISTS:
        cells = [_column(f"{name}_{i}") for i in range(1, CHAIN_MAX_LINKS + 1)]
        values = [checked(col, _check_float) for col in cells]
        if None in values and any(v is not None for v in values[values.index(None):]):
            after = next(c for c, v in zip(cells[values.index(None):],
                                           values[values.index(None):], strict=True)
                         if v is not None)
            raise _BadCell(f"column {after}: a value after the empty "
                           f"{cells[values.index(None)]}")
    for name in CHAIN_INPUTS:
        if name != "n":
            checked(_column(name), _check_float, False)


def read_rows(path: Path) -> tuple[list[str], list[dict]]:
    """Header and rows of a complete CSV file; raises ParameterError if it is not one."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise ParameterError(f"csv: cannot read {str(path)!r}: {exc.strerror}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise ParameterError(f"csv: {str(path)!r} is not a granlib sweep file (not UTF-8 "
                             f"text); remove it or choose another --csv") from None
    try:
        rows = list(csv.reader(io.StringIO(text, newline="")))
    except csv.Error as exc:
        raise ParameterError(f"csv: {str(path)!r} is not a complete sweep file ({exc})") from None
    if not rows or not text.endswith("\n"):
        raise ParameterError(f"{path} is not a complete sweep file")
    header = rows[0]
    if any(len(r) != len(header) for r in rows[1:]):
        raise ParameterError(f"{path} is not a complete sweep file (ragged rows)")
    return header, [dict(zip(header, r, strict=True)) for r in rows[1:]]


class _Earlier:
    """What ``--resume`` takes from an earlier file: ``rows`` (key -> row) it may reuse,
    the ``extra`` columns of a later granlib, ``edited`` (rows whose digest does not match:
    not reused) and ``legacy`` (a file of a granlib before row digests: nothing reused)."""

    def __init__(self, rows, extra, edited=0, legacy=False):
        self.rows, self.extra, self.edited, self.legacy = rows, extra, edited, legacy


def _reusable_rows(kind, path):
    """The rows of an earlier sweep file of this granlib that ``--resume`` may reuse, by key
    (input cells, method, until_rest, model version), as an :class:`_Earlier`; raises
    ParameterError for a file that is not such a sweep, or holds a row no fresh run could have
    written.

    A row is reused only if its ``row_digest`` matches its cells: exactly what granlib wrote.
    A row that is well formed but fails the check (an edited value, cells swapped between
    rows, a status changed with its message) is computed again rather than the file refused:
    the file is granlib's own sweep (its header and every row's form say so), ``--resume``
    asks for that sweep's correct and complete file, and recomputing the edited rows gives
    it -- byte-identical to a fresh run -- at the cost of those rows only; the count of such
    rows is reported (:func:`write_cases`), so nothing is dropped silently.  Damage to the
    form (a cell granlib cannot have written) still refuses the file untouched: it may not be
    a sweep at all.  Two verified rows with one key but other cells are both recomputed.
    """
    header, rows = read_rows(path)
    refuse = f"csv: {str(path)!r} is not a granlib {kind}-pendulum sweep file"
    other = "double" if kind == "single" else "single"
    if kind == "chain":
        refuse = f"csv: {str(path)!r} is not a granlib chain sweep file"
        other = next((o for o in ("single", "double")
                      if header[:len(_input_columns(o))] == _input_columns(o)), other)
    elif header[:len(_input_columns("chain"))] == _input_columns("chain"):
        raise ParameterError(f"{refuse} (it is a sweep of the chain); remove it or choose "
                             f"another --csv")
    if header[:len(_input_columns(other))] == _input_columns(other):
        raise ParameterError(f"{refuse} (it is a sweep of the {other} pendulum); remove it or "
                             f"choose another --csv")
    # a file of a granlib before row digests ends with model_version: its rows cannot be
    # verified, so none is reused (every case is computed and the file gets its digests)
    legacy = header[-1:] == [_VERSION_COLUMN]
    if not rows or header[:len(_input_columns(kind))] != _input_columns(kind) \
            or header[len(_input_columns(kind)):][:2] != list(_META) \
            or (not legacy and header[-2:] != [_VERSION_COLUMN, _DIGEST_COLUMN]):
        raise ParameterError(f"{refuse} (its header is not a sweep's header); remove it or "
                             f"choose another --csv")
    method, until_rest = rows[0]["method"], rows[0]["until_rest"]
    if method not in METHODS[kind] or until_rest not in ("true", "false"):
        raise ParameterError(f"{refuse} (row 2: method {method!r}, until_rest {until_rest!r})")
    out_keys = _output_keys(kind, method, until_rest == "true")
    base = columns(kind, method, until_rest == "true")
    extra = [c for c in header if c not in base]
    expected = columns(kind, method, until_rest == "true", extra)
    if header != (expected[:-1] if legacy else expected):
        raise ParameterError(f"{refuse} (its columns are not those of a {method} sweep"
                             f"{' until rest' if until_rest == 'true' else ''})")
    reusable, version, edited, clashing = {}, model_version(), 0, set()
    for number, row in enumerate(rows, start=2):
        if (row["method"], row["until_rest"]) != (method, until_rest):
            raise ParameterError(f"{refuse} (row {number}: another method or until_rest than "
                                 f"row 2)")
        try:
            status = _check_row(kind, row, out_keys, extra)
        except _BadCell as exc:
            raise ParameterError(f"{refuse} (row {number}, {exc}); the file is left as it "
                                 f"is: remove it or run without --resume") from None
        if legacy or status in (INVALID, FAILED) or row[_VERSION_COLUMN] != version:
            continue  # never reused (another model's rows are simply out of date)
        if row[_DIGEST_COLUMN] != row_digest(header, [row[c] for c in header[:-1]]):
            edited += 1
            continue
        key = (tuple(row[c] for c in _input_columns(kind)), method, until_rest == "true")
        if key in reusable and reusable[key] != row:
            clashing.add(key)
        reusable[key] = row
    for key in clashing:  # two true rows cannot differ: trust neither
        del reusable[key]
    return _Earlier(reusable, extra, edited + 2 * len(clashing), legacy)


# -- output file ------------------------------------------------------------------------------

def _target(out) -> Path:
    """The file ``out`` names, symbolic links followed; raises unless it can be written.

    Checked before anything is computed, so that a sweep never fails at its end: the name's
    length (and that of the temporary file beside it, which :func:`_create_temp` keeps within
    the limit), a loop of symbolic links, a dangling link (whose own target's folder is named),
    and a probe: a temporary file created and removed in the target's folder.
    """
    import errno

    if not isinstance(out, (str, os.PathLike)) or isinstance(out, bytes):
        raise ParameterError(f"csv must be a file path (got {out!r})")
    given = Path(out)
    shown = _shown_path(out)
    if str(given) == "" or str(out).endswith(os.sep):
        raise ParameterError(f"csv: {shown} is a folder, not a file")
    limit = _name_max(given.parent if given.parent.is_dir() else ".")
    for part in given.parts:
        if len(os.fsencode(part)) > limit:
            raise ParameterError(f"csv: a file name may have at most {limit} bytes here; "
                                 f"{_shown_path(part)} has {len(os.fsencode(part))}")
    try:
        os.stat(given)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise ParameterError(f"csv: {shown} is a loop of symbolic links") from None
        if exc.errno not in (errno.ENOENT, errno.ENOTDIR):
            raise ParameterError(f"csv: cannot use {shown}: {exc.strerror}") from None
    target = Path(os.path.realpath(given))
    if target.is_dir():
        raise ParameterError(f"csv: {shown} is a folder, not a file")
    if not target.parent.is_dir():
        if os.path.islink(given):
            raise ParameterError(f"csv: {shown} is a symbolic link to {_shown_path(target)}, "
                                 f"whose folder {_shown_path(target.parent)} does not exist")
        raise ParameterError(f"csv: folder {_shown_path(given.parent)} does not exist")
    if len(os.fsencode(target.name)) > _name_max(target.parent):
        raise ParameterError(f"csv: {shown} leads to the name {_shown_path(target.name)}, "
                             f"longer than the {_name_max(target.parent)} bytes allowed there")
    if os.path.lexists(target) and not stat.S_ISREG(os.stat(target).st_mode):
        raise ParameterError(f"csv: {shown} is not a regular file (a device, a pipe or a "
                             f"socket); give the path of a file")
    if not os.access(target.parent, os.W_OK):
        raise ParameterError(f"csv: folder {_shown_path(target.parent)} is not writable")
    try:  # the real test: what the final write will do, a temporary file beside the target
        fd, tmp = _create_temp(target)
    except OSError as exc:
        raise ParameterError(f"csv: cannot write in folder {_shown_path(target.parent)}: "
                             f"{exc.strerror}") from None
    os.close(fd)
    try:
        os.unlink(tmp)
    finally:
        _TEMP_FILES.discard(tmp)
    return target


def _shown_path(path) -> str:
    """A path quoted for a one-line message, its middle cut when it is very long."""
    text = repr(str(path))
    return text if len(text) <= 80 else f"{text[:40]}...{text[-30:]}"


def _umask() -> int:
    try:  # Linux: read it without changing it
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: Temporary files being written (removed by the signal handler of the command line).
_TEMP_FILES: set = set()
#: Files this process has written and renamed into place (the signal handler's line names
#: them rather than say that no file was written).
WRITTEN: list = []
#: Temporary file -> the file it is being renamed to.
_RENAMING: dict = {}


def remove_temp_files() -> None:
    """Remove every temporary file a sweep is writing (safe to call from a signal handler)."""
    for tmp in list(_TEMP_FILES):
        try:
            os.unlink(tmp)
        except OSError:
            pass
        _TEMP_FILES.discard(tmp)


def written_files() -> list[str]:
    """The files this process has written and renamed into place, a rename under way
    included if it is done (safe to call from a signal handler, before
    :func:`remove_temp_files`)."""
    done = list(WRITTEN)
    for tmp, path in list(_RENAMING.items()):
        if not os.path.lexists(tmp) and path not in done:  # the rename is atomic
            done.append(path)
    return done


def _name_max(folder) -> int:
    """Longest file name the file system of ``folder`` takes (255 where it does not say)."""
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (AttributeError, OSError, ValueError):
        return 255


def _create_temp(path: Path) -> tuple[int, str]:
    """Create a new hidden temporary file beside ``path`` (``.NAME.XXXXXXXX.tmp``, the name
    cut so that it fits however long NAME is) and return ``(fd, name)``.

    The name is registered for the signal handler *before* the file exists: a signal at any
    moment finds every temporary file that may exist, even when it reaches a thread other
    than the one writing (blocking signals in one thread does not stop the others).
    """
    import secrets

    keep = max(1, _name_max(path.parent) - len(".." + "0" * 8 + ".tmp"))
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    for _ in range(100):
        tmp = str(path.parent / f".{path.name[:keep]}.{secrets.token_hex(4)}.tmp")
        _TEMP_FILES.add(tmp)
        try:
            return os.open(tmp, flags, 0o600), tmp
        except FileExistsError:
            _TEMP_FILES.discard(tmp)
        except BaseException:
            _TEMP_FILES.discard(tmp)
            raise
    raise FileExistsError(f"no free temporary name beside {path}")


def _atomic_write(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file renamed into place; the mode is the
    existing file's, or that of the umask for a new file."""
    try:
        mode = stat.S_IMODE(os.stat(path).st_mode)
    except FileNotFoundError:
        mode = 0o666 & ~_umask()
    fd, tmp = _create_temp(path)
    try:
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fchmod(fh.fileno(), mode)
            os.fsync(fh.fileno())
        # recorded before the rename: a signal handler that finds the temporary file gone
        # knows that ``path`` is in place (written_files)
        _RENAMING[tmp] = str(path)
        os.replace(tmp, path)
        WRITTEN.append(str(path))
        _TEMP_FILES.discard(tmp)
        _RENAMING.pop(tmp, None)
    except BaseException:
        _RENAMING.pop(tmp, None)
        if os.path.exists(tmp):
            os.unlink(tmp)
        _TEMP_FILES.discard(tmp)
        raise


# (the work estimate, estimate_seconds, is granlib.studies.cases': the command line uses it without
# importing this module)


def format_duration(seconds: float) -> str:
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= size:
            return f"{seconds / size:.1f} {unit}"
    return f"{seconds:.0f} s"


# -- progress ---------------------------------------------------------------------------------

def _check_progress(progress):
    if progress is None:
        return "bar" if sys.stderr.isatty() else "lines"
    if progress is True:
        return "bar" if sys.stderr.isatty() else "lines"
    if progress is False:
        return "none"
    if isinstance(progress, str) and progress in PROGRESS_MODES:
        return progress
    raise ParameterError(f"progress must be None, True, False or one of {PROGRESS_MODES} "
                         f"(got {progress!r})")


class _Progress:
    def __init__(self, total, mode):
        self.total, self.mode, self.done, self.shown = total, mode, 0, 0
        self.bar = None
        if mode == "bar":
            from tqdm import tqdm

            with signals_held():  # its monitor thread must not take the process's signals
                self.bar = tqdm(total=total, unit="case", file=sys.stderr)

    def update(self):
        self.done += 1
        if self.bar is not None:
            self.bar.update()
        elif self.mode == "lines":
            percent = self.done * 100 // self.total
            if percent > self.shown:
                self.shown = percent
                print(f"granlib: {percent}% ({self.done} of {self.total} cases)",
                      file=sys.stderr, flush=True)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _run_jobs(work, jobs, progress, isolate=False, scheduler=None):
    """Rows (summaries) of the cases in ``work``, in order, on ``jobs`` processes (in this
    process when ``jobs`` is 1, or the cases are few, unless ``isolate``), or on the Dask
    cluster whose scheduler is at ``scheduler`` (:mod:`granlib.runtime.cluster`)."""
    if not work:
        return []
    bar = _Progress(len(work), progress)
    results = [None] * len(work)
    try:
        if scheduler is not None:
            from ..runtime.cluster import run_on_cluster
            from .cases import model_version

            results = run_on_cluster(scheduler, _row, work, bar.update, model_version)
        elif not isolate and (jobs == 1 or len(work) < 4):  # not worth starting processes
            for i, w in enumerate(work):
                results[i] = _row(w)
                bar.update()
        else:
            chunk = max(1, len(work) // (jobs * 8))
            with WorkerPool(min(jobs, len(work))) as pool:
                for index, ok, value in pool.imap(_row, work, chunk):
                    if not ok:  # a crash: _row itself turns exceptions into rows
                        kind, _, method, until_rest = work[index]
                        value = _status_row(kind, method, until_rest, FAILED,
                                            f"the computation failed: {value[0]}: {value[1]}")
                    results[index] = value
                    bar.update()
    finally:
        bar.close()
    return results


def _rows_of(kind, cases, reasons, method, until_rest, jobs, progress, isolate, reused=None,
             scheduler=None):
    """Every case's row: reused, invalid or computed."""
    reused = reused or {}
    todo = [i for i, r in enumerate(reasons) if r is None and i not in reused]
    work = [(kind, cases[i], method, until_rest) for i in todo]
    computed = dict(zip(todo, _run_jobs(work, jobs, progress, isolate, scheduler),
                        strict=True))
    rows = []
    for i, reason in enumerate(reasons):
        if i in reused:
            rows.append(reused[i])
        elif reason is not None:
            rows.append(_status_row(kind, method, until_rest, INVALID,
                                    f"invalid input: {reason}"))
        else:
            rows.append(computed[i])
    return rows, len(todo)


def _chain_cell(name, value):
    """A chain's input cell: n an integer, the others as granlib writes numbers."""
    if value is None:
        return ""
    if name == "n":
        return str(int(value)) if float(value) == int(value) else _cell(float(value))
    return _cell(float(value))


def run_sweep(kind: str, axes: dict, out: Path, method: str = "events",
              until_rest: bool = False, jobs: int | None = None, resume: bool = False,
              progress=False, isolate: bool = False, scheduler: str | None = None) -> dict:
    """Run the grid and write ``out`` atomically.  Returns counts of the cases, the rows
    computed, reused and invalid, and of the earlier file's rows not reused because their
    ``row_digest`` does not match (``edited``); ``legacy`` is True when the earlier file has
    no digests (an older granlib's: none of its rows is reused).  :func:`resume_note` says
    the last two in words.

    ``progress`` is one of :data:`PROGRESS_MODES`, True (a bar on a terminal, lines
    otherwise), False or None (the same as True).  ``isolate`` runs even ``jobs=1`` on a worker
    process (the command line does, so that a signal can stop any case at once).
    ``scheduler``: the address of a Dask scheduler (``tcp://host:8786``) to run the cases on
    its workers instead (:mod:`granlib.runtime.cluster`; the file is the same byte for byte).
    """
    cases, reasons = checked_grid(kind, axes, method, until_rest)
    return write_cases(kind, cases, reasons, out, method, until_rest, jobs, resume, progress,
                       isolate, scheduler)


def write_cases(kind: str, cases: list, reasons: list, out: Path, method: str = "events",
                until_rest: bool = False, jobs: int | None = None, resume: bool = False,
                progress=False, isolate: bool = False, scheduler: str | None = None) -> dict:
    """:func:`run_sweep` on a list of cases already checked (``reasons[i]``: None, or why
    case ``i`` is invalid, as ``checked_grid`` gives them), in their order: the engine of
    the sweeps and of the uncertainty studies (:mod:`granlib.studies.uncertainty`)."""
    target = _target(out)
    jobs = _check_jobs(jobs)
    check_flag("resume", resume)
    check_flag("isolate", isolate)
    progress = _check_progress(progress)
    if kind == "chain":
        keys = [tuple(_chain_cell(k, v) for k, v in chain_cells(c).items()) for c in cases]
    else:
        defaults = {n: d for n, (d, _) in INPUTS[kind].items()}
        keys = [tuple(_cell(float((defaults | c)[n])) for n in INPUTS[kind]) for c in cases]
    out_keys = _output_keys(kind, method, until_rest)

    reused, earlier = {}, _Earlier({}, [])
    if resume and os.path.lexists(target):
        earlier = _reusable_rows(kind, target)
        for i, key in enumerate(keys):
            old = earlier.rows.get((key, method, until_rest))
            if old is not None and reasons[i] is None:
                reused[i] = old
    rows, n_computed = _rows_of(kind, cases, reasons, method, until_rest, jobs, progress,
                                isolate, {i: None for i in reused}, scheduler)

    extra = set()
    for i, row in enumerate(rows):
        if i in reused:
            extra.update(earlier.extra)
        else:
            extra.update(k for k in row if k not in out_keys and k != "method")
    header = columns(kind, method, until_rest, extra)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    for i, key in enumerate(keys):
        if i in reused:
            cells = [reused[i].get(c, "") for c in header[:-1]]
        else:
            cells = _row_cells(kind, key, method, until_rest, rows[i], out_keys + sorted(extra))
        writer.writerow(cells + [row_digest(header, cells)])
    try:
        _atomic_write(target, buf.getvalue())
    except OSError as exc:
        raise ParameterError(f"csv: cannot write {str(out)!r}: {exc.strerror}") from None
    invalid = sum(r is not None for r in reasons)
    return {"cases": len(keys), "computed": n_computed, "reused": len(reused),
            "invalid": invalid, "edited": earlier.edited, "legacy": earlier.legacy}


def resume_note(counts: dict) -> str:
    """What ``--resume`` did not reuse and why, for the end of the command line's "wrote"
    line: ``""``, or ``"; 1 row of the earlier file was edited (its row_digest does not
    match) and was computed again"`` and the like."""
    if counts.get("legacy"):
        return ("; the earlier file has no row digests (an older granlib wrote it), so none "
                "of its rows was reused")
    n = counts.get("edited", 0)
    if not n:
        return ""
    one = n == 1
    return (f"; {n} row{'' if one else 's'} of the earlier file {'was' if one else 'were'} "
            f"edited (the row_digest does not match) and {'was' if one else 'were'} not "
            f"reused")


def sweep_rows(kind: str, axes: dict, method: str = "events", until_rest: bool = False,
               jobs: int | None = None, progress=False,
               scheduler: str | None = None, strict: bool = True) -> list[tuple[dict, dict]]:
    """Run the grid in memory: ``[(case inputs, --json summary), ...]`` in grid order; an
    invalid combination's summary has ``status`` :data:`INVALID` and the reason in
    ``message``.  A value of an axis that no case can use is refused before anything runs
    (a typo, not part of a map) unless ``strict`` is false (see ``checked_grid``)."""
    cases, reasons = checked_grid(kind, axes, method, until_rest, strict)
    jobs = _check_jobs(jobs)
    progress = _check_progress(progress)
    rows, _ = _rows_of(kind, cases, reasons, method, until_rest, jobs, progress, False,
                       scheduler=scheduler)
    return list(zip(cases, rows, strict=True))


def _check_jobs(jobs):
    """``jobs`` as an integer in [1, 64] (None: every core)."""
    if jobs is None:
        return min(os.cpu_count() or 1, 64)
    return check_count("jobs", jobs, 1, 64)
