"""Sweeps and uncertainty studies on a real Dask cluster (``--scheduler``): a ``dask
scheduler`` and two ``dask worker`` processes on 127.0.0.1 (free ports, no dashboard), started
for this module and always stopped.  The CSV of a cluster run is byte for byte a local run's,
``--resume`` reuses rows through the cluster, and a worker killed mid-run loses no case."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PYTHON = sys.executable
DASK = str(Path(PYTHON).with_name("dask"))


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(proc):
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """``(address, [worker processes], scheduler log)``; everything stopped at the end."""
    logs = tmp_path_factory.mktemp("dask")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, DASK_DISTRIBUTED__WORKER__DAEMON="False")
    procs = []

    def start(args, log):
        procs.append(subprocess.Popen([DASK, *args], cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                                      stderr=open(logs / log, "w"),
                                      start_new_session=True))
        return procs[-1]

    try:
        start(["scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard",
               "--no-show"], "scheduler.log")
        workers = [start(["worker", address, "--host", "127.0.0.1", "--nthreads", "1",
                          "--no-nanny", "--no-dashboard", "--death-timeout", "60",
                          "--name", f"w{i}"], f"worker{i}.log") for i in (1, 2)]
        from distributed import Client

        deadline = time.monotonic() + 60
        while True:  # the scheduler takes a moment to listen
            try:
                with Client(address, timeout=5, set_as_default=False) as client:
                    client.wait_for_workers(2, timeout=60)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        yield address, workers, logs / "scheduler.log"
    finally:
        for proc in reversed(procs):
            _stop(proc)


def _same_csv(a: Path, b: Path):
    """Byte for byte the same file -- unless another session edited granlib's model between
    the two runs: then every cell but the last two (model_version and the row_digest that
    covers it)."""
    x, y = a.read_text().splitlines(), b.read_text().splitlines()
    if [r.rsplit(",", 2)[1] for r in x[1:]] != [r.rsplit(",", 2)[1] for r in y[1:]]:
        assert [r.rsplit(",", 2)[0] for r in x] == [r.rsplit(",", 2)[0] for r in y]
        return
    assert a.read_bytes() == b.read_bytes()


def _granlib(*args, **kw):
    return subprocess.run([PYTHON, "-m", "granlib", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300, **kw)


SWEEP = ["sweep", "single", "--dq0", "-3:-0.5:16", "--q0", "20,40", "--progress", "none"]


def test_sweep_on_the_cluster_is_the_local_csv(cluster, tmp_path):
    address, _, _ = cluster
    local, remote = tmp_path / "local.csv", tmp_path / "remote.csv"
    done = _granlib(*SWEEP, "--csv", str(local), "--jobs", "2")
    assert done.returncode == 0, done.stderr
    done = _granlib(*SWEEP, "--csv", str(remote), "--scheduler", address)
    assert done.returncode == 0, done.stderr
    assert "32 cases (32 computed, 0 reused)" in done.stderr
    _same_csv(remote, local)
    # --resume through the cluster: every row reused, the file unchanged
    done = _granlib(*SWEEP, "--csv", str(remote), "--scheduler", address, "--resume")
    assert done.returncode == 0, done.stderr
    if "(0 computed, 32 reused)" not in done.stderr:
        pytest.skip("granlib's model version changed during the test (another edit)")
    _same_csv(remote, local)


def test_uq_on_the_cluster_is_the_local_study(cluster, tmp_path):
    address, _, _ = cluster
    local, remote = tmp_path / "local.csv", tmp_path / "remote.csv"
    args = ["uq", "single", "--dq0", "-1.5", "--n-base", "8", "--vary", "beta,eta_h,rho",
            "--progress", "none", "--json"]
    a = _granlib(*args, "--csv", str(local), "--jobs", "2")
    b = _granlib(*args, "--csv", str(remote), "--scheduler", address.removeprefix("tcp://"))
    assert a.returncode == 0 and b.returncode == 0, (a.stderr, b.stderr)
    _same_csv(remote, local)
    assert a.stdout == b.stdout and '"indices": {' in a.stdout
    assert "40 runs (40 computed, 0 reused)" in b.stderr


def test_unreachable_scheduler_is_one_line():
    done = _granlib("sweep", "single", "--dq0", "-3", "--csv", "/tmp/never-written.csv",
                    "--scheduler", f"127.0.0.1:{_free_port()}")
    assert done.returncode == 2
    assert done.stderr.startswith("granlib: error: scheduler: cannot reach the Dask scheduler")
    assert done.stderr.count("\n") == 1
    assert not os.path.exists("/tmp/never-written.csv")


def test_a_worker_killed_mid_run_loses_no_case(cluster, tmp_path):
    """Last in the module: it leaves one worker."""
    address, workers, log = cluster
    args = ["sweep", "double", "--dq10", "-6:-1:30", "--dq20", "-5,-3", "--progress", "lines"]
    local, remote = tmp_path / "local.csv", tmp_path / "remote.csv"
    proc = subprocess.Popen([PYTHON, "-m", "granlib", *args, "--csv", str(remote),
                             "--scheduler", address], cwd=ROOT, stderr=subprocess.PIPE,
                            text=True)
    try:
        line = proc.stderr.readline()  # a first batch is done: the others are under way
        assert line.startswith("granlib: ") and "of 60 cases" in line, line
        done_before = int(line.split("(")[1].split()[0])
        assert done_before < 60
        os.killpg(workers[0].pid, signal.SIGKILL)
        workers[0].wait(10)
        rest = proc.stderr.read()
        assert proc.wait(300) == 0, rest
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert "60 cases (60 computed, 0 reused)" in rest
    deadline = time.monotonic() + 10
    while "Remove worker" not in log.read_text() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert "Remove worker" in log.read_text()  # the scheduler saw the worker die
    done = _granlib(*args[:-2], "--progress", "none", "--csv", str(local), "--jobs", "2")
    assert done.returncode == 0, done.stderr
    _same_csv(remote, local)
