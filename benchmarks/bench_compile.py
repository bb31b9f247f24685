"""CPU time of the first answer after a fresh install (an empty numba cache), per model/method.

Issue 20 (item 6) target: each of ``python -m granlib single --method events|euler`` and
``python -m granlib double --method events|heun|rk4`` answers within 30 s of CPU from an empty
compiled cache.  Each command runs as a child process with ``NUMBA_CACHE_DIR`` a fresh
temporary folder; its CPU time is the user + system time of the child and of the processes it
started and waited for (``resource.getrusage(RUSAGE_CHILDREN)``, so a worker process the CLI
spawns counts too).  The wall time is printed for information (the machine may be shared).

``--sequence`` runs the five commands one after the other into one shared empty cache, as a
user does after a fresh install, and prints each one's CPU time and their sum (what is
compiled once, e.g. the DOP853 integrator of both events methods, counts once).

Run: ``python benchmarks/bench_compile.py`` (``--only double/events`` for one line; ``--warm``
also times each command a second time in the same cache, the warm start; ``--sequence`` as
above).
"""

import argparse
import os
import sys
import tempfile

from timing import child_time

TARGET = 30.0  # s of CPU per first answer
RUNS = (("single", "events"), ("single", "euler"), ("double", "events"), ("double", "heun"),
        ("double", "rk4"))


def _sequence(runs):
    total = 0.0
    print(f"{'run (shared cache)':<20} {'CPU [s]':>8} {'wall [s]':>9}")
    with tempfile.TemporaryDirectory(prefix="granlib-numba-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for model, method in runs:
            cmd = [sys.executable, "-m", "granlib", model, "--method", method, "--json"]
            wall, cpu = child_time(cmd, env=env)
            total += cpu
            print(f"{model + '/' + method:<20} {cpu:>8.1f} {wall:>9.1f}", flush=True)
    print(f"all {len(runs)} after a fresh install: {total:.1f} s of CPU")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", metavar="MODEL/METHOD", action="append",
                        help="time only this run (repeatable), e.g. double/rk4")
    parser.add_argument("--warm", action="store_true",
                        help="also time a second run in the same (now filled) cache")
    parser.add_argument("--sequence", action="store_true",
                        help="the commands one after the other in one shared empty cache")
    args = parser.parse_args(argv)
    runs = RUNS if not args.only else [tuple(o.split("/")) for o in args.only]
    if args.sequence:
        return _sequence(runs)
    print(f"{'run':<16} {'CPU [s]':>8} {'wall [s]':>9}" + (f" {'warm CPU [s]':>13}"
                                                             if args.warm else "")
          + f"   (target: <= {TARGET:g} s of CPU each)")
    worst = 0.0
    for model, method in runs:
        with tempfile.TemporaryDirectory(prefix="granlib-numba-") as cache:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            cmd = [sys.executable, "-m", "granlib", model, "--method", method, "--json"]
            wall, cpu = child_time(cmd, env=env)
            line = f"{model + '/' + method:<16} {cpu:>8.1f} {wall:>9.1f}"
            if args.warm:
                line += f" {child_time(cmd, env=env)[1]:>13.2f}"
        worst = max(worst, cpu)
        print(line, flush=True)
    print(f"worst: {worst:.1f} s of CPU ({'within' if worst <= TARGET else 'above'} the target)")


if __name__ == "__main__":
    main()
