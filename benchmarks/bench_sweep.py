"""Benchmark of sweeps on all cores (medians over repeats, after a warm-up).

Targets on the project's 2-core machine (issue 14): 10 000 single-pendulum cases <= 10 s and
10 000 double-pendulum ``events`` cases <= 30 s, on both cores.  ``--quick`` times 200 of each
(targets 2 s and 10 s, the earlier ones) instead.
Run: ``python benchmarks/bench_sweep.py [--quick]``.
"""

import os
import sys

from timing import median_time

from granlib.studies.sweep import sweep_rows


def main():
    jobs = os.cpu_count()
    quick = "--quick" in sys.argv
    repeats = 3 if quick else 1
    single_axes = {"dq0": "-3:-0.1:200"} if quick else {"q0": "20:60:50", "dq0": "-3:-0.1:200"}
    double_axes = ({"dq10": "-5:-1:20", "dq20": "-5:-1:10"} if quick
                   else {"dq10": "-5:-1:100", "dq20": "-5:-1:100"})
    n_single = 200 if quick else 10_000
    n_double = 200 if quick else 10_000
    target_single, target_double = (2.0, 10.0) if quick else (10.0, 30.0)
    single = median_time(lambda: sweep_rows("single", single_axes, jobs=jobs), repeats)
    print(f"{n_single} single-pendulum cases (events, {jobs} processes): {single:.2f} s "
          f"(target <= {target_single:g} s)")
    double = median_time(lambda: sweep_rows("double", double_axes, jobs=jobs), repeats)
    print(f"{n_double} double-pendulum cases (events, {jobs} processes): {double:.2f} s "
          f"(target <= {target_double:g} s)")


if __name__ == "__main__":
    main()
