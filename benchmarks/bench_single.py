"""Benchmark of the single-pendulum methods (medians over repeats, after warm-up).

Targets on the project's 2-core machine: ``events`` <= 2 ms per case (issue 14; its phases
integrated by the compiled DOP853 of granlib.solvers.dopri, and, for the comparison, by scipy's
solve_ivp as before); ``euler`` at h = 1e-6 s (about 5e5 steps) <= 0.1 s per case.
Run: ``python benchmarks/bench_single.py``.
"""

import statistics

from timing import median_time

import granlib.models.single
from granlib import reference
from granlib.models.single import simulate_single

EVENTS_TARGET = 0.002  # s per case


def main():
    print(f"{'case (rad/s)':>12} {'events [ms]':>12} {'solve_ivp [ms]':>15} "
          f"{'euler h=1e-6 [ms]':>18}")
    ev, eu, sc = [], [], []
    for dq0 in reference.SINGLE_STOPPING_TIMES:
        a = median_time(lambda dq0=dq0: simulate_single(30.0, dq0), 21)
        granlib.models.single.COMPILED_SOLVER = False
        c = median_time(lambda dq0=dq0: simulate_single(30.0, dq0), 11)
        granlib.models.single.COMPILED_SOLVER = True
        sc.append(c)
        b = median_time(lambda dq0=dq0: simulate_single(30.0, dq0, method="euler", step=1e-6),
                        7)
        ev.append(a)
        eu.append(b)
        print(f"{dq0:>12g} {a * 1e3:>12.2f} {c * 1e3:>15.2f} {b * 1e3:>18.1f}")
    print(f"median events: {statistics.median(ev) * 1e3:.2f} ms per case "
          f"(target <= {EVENTS_TARGET * 1e3:.0f} ms; with solve_ivp "
          f"{statistics.median(sc) * 1e3:.2f} ms)")
    print(f"median euler at 1e-6 s: {statistics.median(eu) * 1e3:.1f} ms per case "
          f"(target <= 100 ms)")


if __name__ == "__main__":
    main()
