"""Cases on a Dask distributed cluster: the executor behind ``--scheduler ADDRESS``.

A sweep (:mod:`granlib.studies.sweep`) or an uncertainty study
(:mod:`granlib.studies.uncertainty`) normally runs its cases on local worker processes.  Given
the address of a Dask scheduler (``tcp://host:8786``) it sends them to the cluster's workers
instead:

* cases go in batches (about eight batches per worker, at most :data:`MAX_BATCH` cases each),
  so the scheduler's overhead per task stays small next to the cases' own cost;
* a batch's results are put back at their place: the rows come back in the order of the cases
  and the file written from them is the same, byte for byte, as a local run's;
* a worker that dies takes no case with it: the scheduler gives its unfinished batches to the
  other workers (up to Dask's ``allowed-failures`` deaths per batch, then the run stops with an
  error and writes no file);
* every worker must run the same granlib model (:func:`granlib.studies.cases.model_version`) as this
  process: a batch computed by another version is refused, since its rows would be labelled
  with this version.

The workers need granlib installed (``pip install -e .`` on each machine); this process only
connects to the scheduler (it starts nothing: no scheduler, no worker, no dashboard).
"""

from __future__ import annotations

import math
import re

from ..params import ParameterError

__all__ = ["run_on_cluster", "check_address", "MAX_BATCH", "CONNECT_TIMEOUT",
           "WORKER_TIMEOUT", "ClusterError"]

#: Most cases in one task sent to a worker.
MAX_BATCH = 256
#: Seconds to wait for the scheduler to answer.
CONNECT_TIMEOUT = 10.0
#: Seconds to wait for a first worker to join a scheduler that has none.
WORKER_TIMEOUT = 60.0

_ADDRESS = re.compile(r"^(?:(tcp)://)?(\[[0-9a-fA-F:]+\]|[A-Za-z0-9_.-]+)(?::(\d{1,5}))?$")


class ClusterError(RuntimeError):
    """The cluster failed the run (the scheduler went away mid-run): neither a mistake of
    the input nor a defect of granlib; the command line says it in one line, exit code 1."""


def check_address(address) -> str:
    """``address`` as Dask writes it (``tcp://host:port``; a bare ``host:port`` gets
    ``tcp://``); raises :class:`~granlib.params.ParameterError` unless it is one.

    Only ``tcp://`` is accepted: ``tls://`` needs certificates (a ``Security`` object) that
    granlib does not configure, and ``inproc://`` reaches only a scheduler inside this very
    process, which granlib never starts.
    """
    allowed = "scheduler must be a Dask scheduler's address, tcp://HOST:PORT"
    if not isinstance(address, str):
        raise ParameterError(f"{allowed} (got {address!r})")
    scheme = address.strip().split("://", 1)[0] if "://" in address else None
    if scheme in ("tls", "inproc"):
        why = ("needs TLS certificates, which granlib does not configure" if scheme == "tls"
               else "reaches only a scheduler inside this process")
        raise ParameterError(f"{allowed}: {scheme}:// {why} (got {address!r})")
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


def _probe(address):
    """Ask the server at ``address`` who it is, within :data:`CONNECT_TIMEOUT` seconds in
    all; raise :class:`~granlib.params.ParameterError` unless a Dask scheduler answers.

    Dask's own connection waits for the peer's handshake without a time limit (a server that
    accepts and stays silent hangs the ``Client`` for good) and decodes whatever bytes come
    (a server that sends garbage makes it try to allocate exabytes).  The probe runs on a
    thread of its own with its own event loop (a notebook's thread already runs one) and
    gives up at the deadline.
    """
    import asyncio
    import threading

    from distributed.comm import connect

    async def ask():
        comm = await connect(address, timeout=CONNECT_TIMEOUT)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    outcome = {}

    def run():
        try:
            outcome["reply"] = asyncio.run(asyncio.wait_for(ask(), CONNECT_TIMEOUT))
        except BaseException as exc:  # whatever the bytes make the decoder raise
            outcome["error"] = exc

    from .workers import signals_held

    thread = threading.Thread(target=run, name="granlib-dask-probe", daemon=True)
    with signals_held():  # the process's signals stay the main thread's
        thread.start()
    thread.join(CONNECT_TIMEOUT + 5.0)  # the wait_for above ends it first
    error, reply = outcome.get("error"), outcome.get("reply")
    not_dask = (f"scheduler: the server at {address} accepted the connection but did not "
                f"answer as a Dask scheduler")
    if thread.is_alive() or isinstance(error, (asyncio.TimeoutError, TimeoutError)):
        raise ParameterError(f"{not_dask} within {CONNECT_TIMEOUT:g} s; check --scheduler")
    if error is not None:
        raise ParameterError(f"{not_dask} ({type(error).__name__}: {str(error)[:80]}); check "
                             f"--scheduler")
    if not isinstance(reply, dict) or reply.get("type") != "Scheduler":
        kind = reply.get("type") if isinstance(reply, dict) else type(reply).__name__
        raise ParameterError(f"scheduler: the server at {address} is not a Dask scheduler "
                             f"(it answered as {kind!r}); check --scheduler")


class _QuietDask:
    """Hold back Dask's log records (its ERROR lines on a lost scheduler) while granlib
    reports the failure itself, in one line; the levels are restored on exit."""

    def __enter__(self):
        import logging

        names = ["distributed", "tornado", *(n for n in logging.root.manager.loggerDict
                                             if n.startswith(("distributed.", "tornado.")))]
        self._saved = [(logging.getLogger(n), logging.getLogger(n).level) for n in names]
        for logger, _ in self._saved:
            logger.setLevel(logging.CRITICAL + 1)
        return self

    def __exit__(self, *exc):
        for logger, level in self._saved:
            logger.setLevel(level)


def _lost(client, exc) -> bool:
    """Whether ``exc``, raised by a future's result, means that ``client`` lost its scheduler
    (killed, or the network gone): granlib cancels no future, so a cancelled one was
    cancelled by Dask for that reason ("scheduler-connection-lost")."""
    import asyncio
    import concurrent.futures

    if isinstance(exc, (asyncio.CancelledError, concurrent.futures.CancelledError)) \
            or "Cancelled" in type(exc).__name__:
        return True
    return getattr(client, "status", "running") not in ("running", "newly-created")


def _run_batch(func, version, start, items):
    """On a worker: ``func`` on each item; the worker's ``version()`` comes back too."""
    return start, version(), [func(item) for item in items]


def batch_size(cases: int, workers: int) -> int:
    """Cases per task: about eight tasks per worker, at most :data:`MAX_BATCH` cases."""
    return max(1, min(MAX_BATCH, math.ceil(cases / (8 * max(1, workers)))))


def run_on_cluster(address: str, func, work: list, done=None, version=None) -> list:
    """``[func(w) for w in work]`` computed on the workers of the Dask scheduler at
    ``address``, in the order of ``work``; ``done()`` is called once per case finished (a
    progress bar's update).

    ``func`` must be importable on the workers (a module-level function of granlib) and
    should not raise (``granlib.studies.sweep._row`` turns an exception into a row).  ``version``,
    an importable function of no argument (the sweeps pass
    :func:`granlib.studies.cases.model_version`), is called here and on every worker, and a worker
    whose answer differs stops the run: its rows would come from other model code.  None: no such
    check.  Raises :class:`~granlib.params.ParameterError` when the scheduler cannot be reached,
    does not answer as a Dask scheduler within :data:`CONNECT_TIMEOUT` s (``_probe``), has no
    worker or a worker runs another granlib model; :class:`ClusterError` when the scheduler
    is lost mid-run; and RuntimeError when a batch is lost for good (it killed worker after
    worker).  Dask's own log lines are held back meanwhile: the exception says it all.
    """
    address = check_address(address)
    if not work:
        return []
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - pinned in requirements.txt
        raise ParameterError("scheduler: the 'distributed' package is not installed (pip "
                             "install distributed)") from None
    import dask
    from distributed.utils import TimeoutError as DaskTimeout

    version = _no_version if version is None else version
    mine = version()
    _check_listening(address)
    with _QuietDask():
        _probe(address)
        with dask.config.set({"distributed.comm.timeouts.connect": f"{CONNECT_TIMEOUT:g}s"}):
            from .workers import signals_held

            try:
                with signals_held():  # its event-loop thread must not take the signals
                    client = Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
            except (OSError, DaskTimeout) as exc:
                raise ParameterError(f"scheduler: cannot reach the Dask scheduler at "
                                     f"{address} ({type(exc).__name__}: {exc}); start one with "
                                     f"'dask scheduler' or check --scheduler") from None
        return _run(client, address, func, work, done, version, mine)


def _no_version():
    return None


def _run(client, address, func, work, done, version, mine):
    """:func:`run_on_cluster`'s work on a connected ``client`` (closed at the end)."""
    from distributed import as_completed
    from distributed.utils import TimeoutError as DaskTimeout

    try:
        try:
            client.wait_for_workers(1, timeout=WORKER_TIMEOUT)
        except (DaskTimeout, TimeoutError):
            raise ParameterError(f"scheduler: no worker joined the Dask scheduler at {address} "
                                 f"within {WORKER_TIMEOUT:g} s; start some with 'dask worker "
                                 f"{address}'") from None
        workers = len(client.scheduler_info().get("workers", {}))
        size = batch_size(len(work), workers)
        futures = [client.submit(_run_batch, func, version, start, work[start:start + size],
                                 pure=False, retries=0)
                   for start in range(0, len(work), size)]
        results = [None] * len(work)
        for future in as_completed(futures, loop=client.loop):
            try:
                start, theirs, rows = future.result()
            except Exception as exc:  # KilledWorker: the batch killed worker after worker
                if _lost(client, exc):
                    raise ClusterError(f"scheduler: lost the Dask scheduler at {address} "
                                       f"mid-run ({type(exc).__name__}); no output file was "
                                       f"written") from None
                raise RuntimeError(f"the Dask cluster could not compute a batch of cases "
                                   f"({type(exc).__name__}: {exc})") from None
            if theirs != mine:
                raise ParameterError(f"scheduler: a Dask worker runs granlib model {theirs}, "
                                     f"this process {mine}: install this granlib on every "
                                     f"worker and restart them")
            results[start:start + len(rows)] = rows
            if done is not None:
                for _ in rows:
                    done()
            future.release()
        return results
    finally:
        try:
            client.close(timeout=CONNECT_TIMEOUT)
        except Exception:  # a scheduler already gone: nothing left to close cleanly
            pass
