"""Signals: Ctrl-C or SIGTERM stops any command within a second, with one line, exit 130/143,
no file and no process left; workers die with a SIGKILLed parent (issue 10 §1-§2).  A long run
computes on a worker; a short one in the command's process, where a signal inside a compiled
call is handled as the call returns (issue 20, item 6).

Real signals are sent to real ``python -m granlib`` processes at random moments of long
compiled loops (explicit Euler / RK4 at a 2e-8 s step).  The moments start 0.3 s after the
process: the interpreter's own first milliseconds, before granlib's code runs, are Python's.
"""

from __future__ import annotations

import os
import random
import signal
import sys
import textwrap
import time

import procs
import pytest
from runners import (
    assert_interrupted,
    assert_interrupted_without_file,
    run_script,
    signal_during_final_write,
    start,
    wait_for_workers,
)

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="reads /proc to find the worker processes")

LONG = {
    "single": ["single", "--method", "euler", "--step", "2e-8", "--beta", "1e12",
               "--t-max", "1"],
    "double": ["double", "--method", "rk4", "--step", "2e-8", "--t-max", "1"],
    "sweep1": ["sweep", "single", "--method", "euler", "--step", "2e-8", "--t-max", "1",
               "--dq0", "-3:-1:4", "--csv", "out.csv", "--jobs", "1"],
    "sweep2": ["sweep", "double", "--method", "rk4", "--step", "2e-8", "--t-max", "1",
               "--dq10", "-5:-3:4", "--csv", "out.csv", "--jobs", "2"],
}


# 12 signals at random moments: every command, both signals (seeded: a failure re-runs alike)
_RNG = random.Random(20261214)
TRIES = [(cmd, sig, round(_RNG.uniform(0.3, 2.5), 2))
         for cmd in LONG for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGINT)]


@pytest.mark.parametrize("command,sig,delay", TRIES)
def test_a_signal_at_a_random_moment_stops_at_once(tmp_path, command, sig, delay):
    proc = start(LONG[command], tmp_path)
    time.sleep(delay)
    assert proc.poll() is None, "the run ended before the signal"
    workers = procs.children(proc.pid)
    sent = time.monotonic()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=10)
    assert_interrupted(proc, sig, err, time.monotonic() - sent)
    assert b"Traceback" not in err and b"Segmentation" not in err
    assert os.listdir(tmp_path) == []                  # no CSV, no hidden temporary file
    assert procs.wait_gone(workers, 2.0) == []              # no worker left behind


def test_workers_die_with_a_sigkilled_parent(tmp_path):
    proc = start(LONG["sweep2"], tmp_path)
    workers = wait_for_workers(proc, 2, timeout=15, poll=0.2)
    assert len(workers) >= 2, "the sweep started no two workers"
    time.sleep(1.0)                                    # inside the compiled loops now
    proc.kill()
    proc.wait(timeout=5)
    assert procs.wait_gone(workers, 3.0) == [], "workers outlived their parent"
    assert [f for f in os.listdir(tmp_path) if f.endswith(".tmp")] == []


def test_sigterm_during_the_final_write_leaves_no_temporary_file(tmp_path):
    # the handler must remove the temporary file and exit 143
    proc = signal_during_final_write(tmp_path, [
        "sweep", "single", "--dq0", "-3:-2:2", "--csv", "out.csv", "--jobs", "1",
        "--progress", "none"], signal.SIGTERM)
    assert proc.returncode == 143, proc.stderr
    assert proc.stderr.decode().splitlines()[-1].startswith("granlib: interrupted by SIGTERM")
    assert os.listdir(tmp_path) == []


def test_sigterm_during_the_final_write_keeps_an_earlier_file(tmp_path):
    (tmp_path / "out.csv").write_text("earlier\n")
    proc = signal_during_final_write(tmp_path, [
        "sweep", "single", "--dq0", "-3", "--csv", "out.csv", "--jobs", "1"], signal.SIGTERM)
    assert proc.returncode == 143, proc.stderr
    assert os.listdir(tmp_path) == ["out.csv"]
    assert (tmp_path / "out.csv").read_text() == "earlier\n"


@pytest.mark.parametrize("command", ["single", "double"])
def test_a_long_run_computes_on_a_worker(tmp_path, command):
    proc = start(LONG[command], tmp_path)
    try:
        assert wait_for_workers(proc), "a long run started no worker process"
    finally:
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=10)
    assert proc.returncode == 130, err


# A short run computes in the command's own process (granlib.cli.IN_PROCESS_SECONDS): a signal
# that arrives inside one of its compiled calls is handled when the call returns.  The run
# below is a short one to the command line, made long inside (an Euler loop of 3e6 steps, ~1 s
# in one compiled call) by the test; a helper process sends the signal 0.2 s into that call.
_IN_PROCESS = textwrap.dedent("""
    import os, subprocess, sys
    import granlib.models.single as single

    real = single.simulate_single

    def simulate_single(q0, dq0, model, **options):
        real(q0, dq0, model, method="euler", step=1e-5, t_max=0.01)  # compiled and loaded
        subprocess.Popen(["sh", "-c", f"sleep 0.2; kill -SIGNAME {os.getpid()}"])
        result = real(q0, dq0, model, method="euler", step=1e-7, t_max=0.3)
        print("granlib: not interrupted", file=sys.stderr)  # the handler exits before this
        return result

    single.simulate_single = simulate_single
    from granlib.cli import main
    sys.exit(main(["single", "--beta", "1e12", "--json"]))
""")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_inside_a_compiled_call_of_an_in_process_run(tmp_path, sig):
    proc = run_script(_IN_PROCESS, tmp_path, timeout=120, SIGNAME=sig.name[3:])
    assert_interrupted_without_file(proc, sig)
    assert proc.stdout == b""                          # no result printed after the signal
    assert os.listdir(tmp_path) == []


# The first worker's start spawns multiprocessing's resource tracker, which blocks SIGINT and
# SIGTERM while it spawns and unblocks them after: a signal that comes in those milliseconds
# is delivered then.  With SIGINT already ignored for the worker's start it was discarded and
# the command ran to its end (a fresh-clone run of the random-moment test above, at 0.82 s:
# the moment the worker starts).  Here the signal is sent from inside the tracker's spawn.
_DURING_TRACKER_START = textwrap.dedent("""
    import os, signal, sys
    from multiprocessing import util

    from granlib import cli
    from granlib.runtime.workers import WorkerPool

    real = util.spawnv_passfds

    def spawnv_passfds(path, args, passfds):
        if any(b"resource_tracker" in os.fsencode(arg) for arg in args):
            os.kill(os.getpid(), signal.SIGNAME)        # blocked now: delivered on unblocking
        return real(path, args, passfds)

    util.spawnv_passfds = spawnv_passfds
    cli._install_signal_handlers()
    with WorkerPool(1):
        pass
    print("granlib: the signal was lost", file=sys.stderr)
""")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_the_resource_tracker_starts_is_not_lost(tmp_path, sig):
    proc = run_script(_DURING_TRACKER_START, tmp_path, SIGNAME=sig.name)
    assert_interrupted_without_file(proc, sig)


def test_a_signal_stops_a_run_of_the_distributed_law(tmp_path):
    # --law rft always computes on a worker (its step's cost is not in the run-time estimate)
    proc = start(["chain", "--law", "rft", "--step", "2e-8", "--t-max", "1"], tmp_path)
    workers = wait_for_workers(proc)
    assert workers, "the distributed law's run started no worker process"
    time.sleep(0.5)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=10)
    assert time.monotonic() - sent < 1.0
    assert_interrupted_without_file(proc, signal.SIGINT, err)
    assert procs.wait_gone(workers, 2.0) == []
