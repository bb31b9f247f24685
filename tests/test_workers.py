"""granlib.runtime.workers: the one pool behind the sweeps (spawned workers) and the notebooks'
studies (forked workers, map_in_order)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap

import procs
import pytest
from runners import wait_for_workers

from granlib.params import ParameterError
from granlib.runtime.workers import WorkerDied, WorkerPool, map_in_order

linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")


def square(x):
    return x * x


def refuse(x):
    if x == 3:
        raise ParameterError("x must not be 3 (got 3)")
    return x


def crash(x):
    if x == 2:
        os._exit(7)  # as a crash inside compiled code would
    return x


def fail(x):
    if x == 1:
        raise ZeroDivisionError("a defect")
    return x


@pytest.mark.parametrize("start", ["fork", "spawn"])
@pytest.mark.parametrize("chunk", [1, 3])
def test_results_come_in_the_items_order(start, chunk):
    items = list(range(11))
    assert map_in_order(square, items, 2, start=start, chunk=chunk) == [x * x for x in items]


def test_one_job_or_one_item_runs_here():
    pid = os.getpid()
    assert map_in_order(lambda _: os.getpid(), [0, 1], 1) == [pid, pid]  # a lambda: no pickle
    assert map_in_order(lambda _: os.getpid(), [0], 2) == [pid]


def test_a_bad_input_is_the_one_line_error_it_was():
    with pytest.raises(ParameterError, match=r"^x must not be 3 \(got 3\)$"):
        map_in_order(refuse, range(6), 2)


def test_a_defect_and_a_dead_worker_name_their_item():
    with pytest.raises(RuntimeError, match="fail of item 1: ZeroDivisionError: a defect"):
        map_in_order(fail, range(4), 2)
    with pytest.raises(WorkerDied, match="crash of item 2"):
        map_in_order(crash, range(5), 2)


def test_a_bad_start_method_is_refused():
    with pytest.raises(ValueError, match="start must be 'spawn' or 'fork'"):
        WorkerPool(1, start="forkserver")


@linux
def test_an_interrupted_map_leaves_no_worker(tmp_path):
    """Ctrl-C in the parent (a notebook's interrupt) while forked workers compute: the
    KeyboardInterrupt propagates and no worker outlives the map."""
    script = tmp_path / "interrupt.py"
    script.write_text(textwrap.dedent("""
        import signal, sys, time
        from granlib.runtime.workers import map_in_order

        # Ctrl-C raises KeyboardInterrupt even when the test runs as a background job (which
        # starts every process with SIGINT ignored, and Python then installs no handler)
        signal.signal(signal.SIGINT, signal.default_int_handler)

        def slow(x):
            time.sleep(60)

        try:
            map_in_order(slow, range(4), 2)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(0)
    """))
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, cwd=tmp_path)
    workers = wait_for_workers(proc, 2)
    assert len(workers) == 2, "the workers did not start"
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=20)
    assert proc.returncode == 0 and out.decode().strip() == "interrupted", err.decode()
    assert procs.wait_gone(workers, 3.0) == [], "a worker outlived the map"
    assert b"Traceback" not in err, err.decode()  # the workers ignore SIGINT


# A Ctrl-C while a forked worker is being started, in a script with a thread that does not
# block SIGINT (a BLAS thread of numpy, here a plain one): the kernel may hand the signal to
# that thread; while the parent ignored SIGINT for the start (the shield a spawned worker
# needs), it was discarded there and the map ran to its end (a fresh-clone run of the test
# above).  Forked workers start with SIGINT blocked instead, which loses nothing.
_DURING_FORK = textwrap.dedent("""
    import os, signal, sys, threading, time
    import multiprocessing.popen_fork as popen_fork
    from granlib.runtime.workers import map_in_order

    signal.signal(signal.SIGINT, signal.default_int_handler)   # even in a background job
    threading.Thread(target=time.sleep, args=(30,), daemon=True).start()
    real = popen_fork.Popen._launch

    def launch(self, process_obj):
        real(self, process_obj)                  # the child never returns from it
        os.kill(os.getpid(), signal.SIGINT)      # the parent, in the start window ...
        time.sleep(0.2)                          # ... long enough for the other thread

    popen_fork.Popen._launch = launch

    def slow(x):
        time.sleep(20)

    try:
        map_in_order(slow, range(2), 2)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
        sys.exit(0)
    print("the signal was lost", flush=True)
""")


def test_a_ctrl_c_while_a_forked_worker_starts_is_not_lost(tmp_path):
    proc = subprocess.run([sys.executable, "-c", _DURING_FORK], capture_output=True,
                          timeout=60, cwd=tmp_path)
    assert proc.stdout.decode().strip() == "interrupted", proc.stderr.decode()[-2000:]
