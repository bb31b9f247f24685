"""Benchmark of the double-pendulum methods (medians over repeats, after warm-up).

Targets on the project's 2-core machine: ``events`` <= 6 ms per case (issue 14; its regimes
integrated by the compiled DOP853 of granlib.solvers.dopri, and, for the comparison, by scipy's
solve_ivp as before); ``rk4`` at h = 1e-6 s (the paper's step, 4e5 - 5.4e5 steps) <= 0.3 s
per case.
Run: ``python benchmarks/bench_double.py``.
"""

import statistics

from timing import median_time

import granlib.models.double
from granlib import reference
from granlib.models.double import simulate_double

EVENTS_TARGET, RK4_TARGET = 0.006, 0.300  # s per case




def main():
    print(f"{'case (rad/s)':>12} {'events [ms]':>12} {'rk4 h=1e-6 [ms]':>16} "
          f"{'t_stop events [s]':>18} {'t_stop rk4 [s]':>15} {'paper [s]':>10}")
    ev, rk, sc = [], [], []
    for dq, paper in reference.DOUBLE_STOPPING_TIMES.items():
        a = median_time(lambda dq=dq: simulate_double(dq10=dq, dq20=dq), 11)
        granlib.models.double.COMPILED_SOLVER = False
        sc.append(median_time(lambda dq=dq: simulate_double(dq10=dq, dq20=dq), 5))
        granlib.models.double.COMPILED_SOLVER = True
        b = median_time(lambda dq=dq: simulate_double(dq10=dq, dq20=dq, method="rk4",
                                                      step=1e-6), 5)
        t_ev = simulate_double(dq10=dq, dq20=dq).stopping_time
        t_rk = simulate_double(dq10=dq, dq20=dq, method="rk4").stopping_time
        ev.append(a)
        rk.append(b)
        print(f"{dq:>12g} {a * 1e3:>12.2f} {b * 1e3:>16.1f} {t_ev:>18.9f} {t_rk:>15.6f} "
              f"{paper:>10g}")
    print(f"median events: {statistics.median(ev) * 1e3:.2f} ms per case "
          f"(target <= {EVENTS_TARGET * 1e3:.0f} ms; with solve_ivp "
          f"{statistics.median(sc) * 1e3:.2f} ms)")
    print(f"median rk4 at 1e-6 s: {statistics.median(rk) * 1e3:.1f} ms per case "
          f"(target <= {RK4_TARGET * 1e3:.0f} ms)")


if __name__ == "__main__":
    main()
