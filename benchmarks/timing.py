"""Shared timing helpers of the benchmark scripts."""

import resource
import statistics
import subprocess
import time


def median_time(fun, repeats):
    """Median wall time (s) of ``fun()`` over ``repeats`` calls, after one warm-up call (numba
    loads its cache, solve_ivp and the worker processes start)."""
    fun()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fun()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def child_time(cmd, cwd=None, env=None):
    """``(wall, CPU)`` seconds of one run of the command ``cmd`` (a list), CPU being the user +
    system time of the child and of the processes it waited for (``RUSAGE_CHILDREN``: a
    worker or a kernel counts too); exits with the command's stderr if it fails."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=cwd, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(map(str, cmd))} failed ({done.returncode}): "
                         f"{done.stderr[-3000:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
