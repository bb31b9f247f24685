"""Calibration of the run-time estimate of sweeps and studies
(``granlib.studies.cases.estimate_seconds``).

Measures, on one process of this machine, what the estimate's table holds
(``granlib.studies.cases._CASE_COST``, ``_STEP_COST``, ``_START_COST``, ``_PARENT_COST``):

* the mean wall time of one ``events`` case of each model (a grid of impact conditions around
  the paper's cases, as a sweep or an uncertainty study runs them), to the stopping time and
  until rest;
* the marginal wall time of one fixed step of each fixed-step method (single Euler, double
  Heun and RK4, the chain's per link);
* the start of a worker process (spawn, numba's cache loaded, a first case);
* the serial work of the sweep's own process per case, from a real sweep of 2000 cases.

and prints the table as Python to paste into ``granlib/studies/cases.py``, with the estimate of the
table now in force next to each measurement.  Run on a quiet machine:
``python benchmarks/calibrate_estimate.py [--quick]``.
"""

import sys
import time

from granlib.studies.cases import _CASE_COST, _PARENT_COST, _START_COST, _STEP_COST, case_summary
from granlib.studies.sweep import WorkerPool, grid

QUICK = "--quick" in sys.argv

#: Per model: the grid of events cases timed (the spread of impact conditions of the book).
EVENTS_GRIDS = {
    "single": {"q0": "20:60:5", "dq0": "-5:-0.5:10" if not QUICK else "-5:-0.5:4"},
    "double": {"dq10": "-6:-1:6" if not QUICK else "-6:-1:3", "dq20": "-6:-1:5"},
    "chain": {"n": "2,3", "dq0_1": "-6:-2:5" if not QUICK else "-6:-2:2"},
}
#: Per fixed-step method: (model, inputs) timed, 2e5 and 1e6 steps (fewer if it stops).
FIXED = {
    ("single", "euler"): {"step": 1e-6},
    ("double", "heun"): {"step": 1e-6, "t_max": 0.2},
    ("double", "rk4"): {"step": 1e-6, "t_max": 0.2},
    ("chain", "euler"): {"n": 3, "step": 1e-6, "t_max": 0.2},
    ("chain", "heun"): {"n": 3, "step": 1e-6, "t_max": 0.2},
    ("chain", "rk4"): {"n": 3, "step": 1e-6, "t_max": 0.2},
}


def _links(kind, case):
    return int(case.get("n", 2)) if kind == "chain" else 1


def events_cost(kind, until_rest):
    """Mean seconds of one events case over the grid of ``kind``."""
    cases = grid(kind, EVENTS_GRIDS[kind])
    for case in cases:  # every path compiled or loaded from numba's cache first
        case_summary((kind, case, "events", until_rest))
    return _least(lambda: [case_summary((kind, c, "events", until_rest)) for c in cases]) \
        / len(cases)


def _least(fun, repeats=3):
    """The least wall time of ``repeats`` calls: the machine's other load only adds."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fun()
        times.append(time.perf_counter() - t0)
    return min(times)


def step_cost(kind, method, inputs):
    """Seconds per fixed step (per link for the chain): the marginal cost, from a run and one
    with a step five times finer (a run's fixed overhead cancels)."""
    runs = []
    for scale in (1.0, 0.2):
        case = dict(inputs, step=inputs["step"] * scale)
        summary = case_summary((kind, case, method, False))
        runs.append((_least(lambda case=case: case_summary((kind, case, method, False))),
                     summary["steps"]))
    (t1, n1), (t2, n2) = runs
    return (t2 - t1) / (n2 - n1) / _links(kind, inputs)


def start_cost():
    """Seconds to start a worker process and have its first case back."""
    def start():
        with WorkerPool(1) as pool:
            list(pool.imap(case_summary, [("single", {}, "events", False)]))

    return _least(start)


def parent_cost(case_cost, start):
    """Seconds per case of this process's own serial work in a sweep (validating the grid,
    receiving the rows, the CSV and its digests), from a real sweep on every core: its wall
    time less the start and the cases' work shared among the workers."""
    import os
    import tempfile

    from granlib.studies.sweep import run_sweep

    axes = {"q0": "20:60:10", "dq0": "-5:-0.1:200" if not QUICK else "-5:-0.1:50"}
    n = 10 * (200 if not QUICK else 50)
    jobs = os.cpu_count() or 1
    with tempfile.TemporaryDirectory() as folder:
        took = _least(lambda: run_sweep("single", axes, os.path.join(folder, "s.csv"),
                                        jobs=jobs, isolate=True), repeats=2)
    return max(0.0, (took - start - n * case_cost / min(jobs, n)) / n)


def main():
    events = {f"{kind}/{'rest' if rest else 'stop'}": events_cost(kind, rest)
              for kind in EVENTS_GRIDS for rest in (False, True)}
    steps = {}
    for (kind, method), inputs in FIXED.items():
        steps[f"{kind}/{method}"] = step_cost(kind, method, inputs)
    start = start_cost()
    parent = parent_cost(events["single/stop"], start)
    print("# measured by benchmarks/calibrate_estimate.py (table in force in brackets)")
    print("_CASE_COST = {" + ", ".join(f'"{k}": {v:.2g}' for k, v in events.items()) + "}"
          f"  # [{_CASE_COST}]")
    print("_STEP_COST = {" + ", ".join(f'"{k}": {v:.2g}' for k, v in steps.items()) + "}"
          f"  # [{_STEP_COST}]")
    print(f"_START_COST = {start:.2g}  # [{_START_COST}]")
    print(f"_PARENT_COST = {parent:.2g}  # [{_PARENT_COST}]")


if __name__ == "__main__":
    main()
