"""Cases on a Dask distributed cluster: the executor behind ``--scheduler ADDRESS``.

A sweep (:mod:`granlib.sweep`) or an uncertainty study (:mod:`granlib.uncertainty`) normally
runs its cases on local worker processes.  Given the address of a Dask scheduler
(``tcp://host:8786``) it sends them to the cluster's workers instead:

* cases go in batches (about eight per worker, at most :data:`MAX_BATCH` cases each), so the
  scheduler's overhead per task stays small next to the cases' own cost;
* a batch's results are put back at their place: the rows come back in the order of the cases
  and the file written from them is the same, byte for byte, as a local run's;
* a worker that dies takes no case with it: the scheduler gives its unfinished batches to the
  other workers (up to Dask's ``allowed-failures`` deaths per batch, then the run stops with an
  error and writes no file);
* every worker must run the same granlib model (:func:`granlib.cases.model_version`) as this
  process: a batch computed by another version is refused, since its rows would be labelled
  with this version.

The workers need granlib installed (``pip install -e .`` on each machine); this process only
connects to the scheduler (it starts nothing: no scheduler, no worker, no dashboard).
"""

from __future__ import annotations

import math
import re

from .params import ParameterError

__all__ = ["run_on_cluster", "check_address", "MAX_BATCH", "CONNECT_TIMEOUT",
           "WORKER_TIMEOUT"]

#: Most cases in one task sent to a worker.
MAX_BATCH = 256
#: Seconds to wait for the scheduler to answer.
CONNECT_TIMEOUT = 10.0
#: Seconds to wait for a first worker to join a scheduler that has none.
WORKER_TIMEOUT = 60.0

_ADDRESS = re.compile(r"^(?:(tcp|tls|inproc)://)?(\[[0-9a-fA-F:]+\]|[A-Za-z0-9_.-]+)(?::(\d{1,5}))?$")


def check_address(address) -> str:
    """``address`` as Dask writes it (``tcp://host:port``; a bare ``host:port`` gets
    ``tcp://``); raises :class:`~granlib.params.ParameterError` unless it is one."""
    allowed = "scheduler must be a Dask scheduler's address, tcp://HOST:PORT"
    if not isinstance(address, str):
        raise ParameterError(f"{allowed} (got {address!r})")
    match = _ADDRESS.match(address.strip())
    if not match or match.group(3) is None or not 1 <= int(match.group(3)) <= 65535:
        raise ParameterError(f"{allowed}, PORT in [1, 65535] (got {address!r})")
    scheme = match.group(1) or "tcp"
    return f"{scheme}://{match.group(2)}:{int(match.group(3))}"


def _check_listening(address):
    """Refuse at once a ``tcp://`` address where nothing listens (Dask would retry until its
    timeout)."""
    import socket

    scheme, rest = address.split("://", 1)
    if scheme != "tcp":
        return
    host, port = rest.rsplit(":", 1)
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=CONNECT_TIMEOUT).close()
    except OSError as exc:
        raise ParameterError(f"scheduler: cannot reach the Dask scheduler at {address} "
                             f"({exc.strerror or exc}); start one with 'dask scheduler' or "
                             f"check --scheduler") from None


def _run_batch(func, start, items):
    """On a worker: ``func`` on each item; the worker's model version comes back too."""
    from .cases import model_version

    return start, model_version(), [func(item) for item in items]


def batch_size(cases: int, workers: int) -> int:
    """Cases per task: about eight tasks per worker, at most :data:`MAX_BATCH` cases."""
    return max(1, min(MAX_BATCH, math.ceil(cases / (8 * max(1, workers)))))


def run_on_cluster(address: str, func, work: list, done=None) -> list:
    """``[func(w) for w in work]`` computed on the workers of the Dask scheduler at
    ``address``, in the order of ``work``; ``done()`` is called once per case finished (a
    progress bar's update).

    ``func`` must be importable on the workers (a module-level function of granlib) and
    should not raise (``granlib.sweep._row`` turns an exception into a row).  Raises
    :class:`~granlib.params.ParameterError` when the scheduler cannot be reached, has no
    worker or a worker runs another granlib model, and RuntimeError when a batch is lost for
    good.
    """
    address = check_address(address)
    if not work:
        return []
    try:
        from distributed import Client, as_completed
    except ImportError:  # pragma: no cover - pinned in requirements.txt
        raise ParameterError("scheduler: the 'distributed' package is not installed (pip "
                             "install distributed)") from None
    import dask
    from distributed.utils import TimeoutError as DaskTimeout

    from .cases import model_version

    version = model_version()
    _check_listening(address)
    with dask.config.set({"distributed.comm.timeouts.connect": f"{CONNECT_TIMEOUT:g}s"}):
        try:
            client = Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
        except (OSError, DaskTimeout) as exc:
            raise ParameterError(f"scheduler: cannot reach the Dask scheduler at {address} "
                                 f"({type(exc).__name__}: {exc}); start one with "
                                 f"'dask scheduler' or check --scheduler") from None
    try:
        try:
            client.wait_for_workers(1, timeout=WORKER_TIMEOUT)
        except (DaskTimeout, TimeoutError):
            raise ParameterError(f"scheduler: no worker joined the Dask scheduler at {address} "
                                 f"within {WORKER_TIMEOUT:g} s; start some with 'dask worker "
                                 f"{address}'") from None
        workers = len(client.scheduler_info().get("workers", {}))
        size = batch_size(len(work), workers)
        futures = [client.submit(_run_batch, func, start, work[start:start + size],
                                 pure=False, retries=0)
                   for start in range(0, len(work), size)]
        results = [None] * len(work)
        for future in as_completed(futures, loop=client.loop):
            try:
                start, theirs, rows = future.result()
            except Exception as exc:  # KilledWorker: the batch killed worker after worker
                raise RuntimeError(f"the Dask cluster could not compute a batch of cases "
                                   f"({type(exc).__name__}: {exc})") from None
            if theirs != version:
                raise ParameterError(f"scheduler: a Dask worker runs granlib model {theirs}, "
                                     f"this process {version}: install this granlib on every "
                                     f"worker and restart them")
            results[start:start + len(rows)] = rows
            if done is not None:
                for _ in rows:
                    done()
            future.release()
        return results
    finally:
        client.close(timeout=CONNECT_TIMEOUT)
