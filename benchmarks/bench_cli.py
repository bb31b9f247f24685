"""Start-up cost of a short command: ``python -m granlib single ...`` against ``import numpy,
scipy``.

Issue 20 (item 6) target: with a warm compiled cache, ``python -m granlib single --q0 30 --dq0
-3`` takes at most 3 times as long as ``python -c "import numpy, scipy"`` (wall time, medians,
both measured in this run, their runs interleaved so that a busy machine slows both alike).
The CPU time (user + system of the child, ``resource.getrusage(RUSAGE_CHILDREN)``) is printed
too: it is less sensitive to other processes on a shared machine.

Run: ``python benchmarks/bench_cli.py`` (``--runs N``, default 11; ``--all`` also times
``double``, ``chain --n 3`` and ``single --method euler``).
"""

import argparse
import resource
import statistics
import subprocess
import sys
import time

TARGET = 3.0
BASELINE = [sys.executable, "-c", "import numpy, scipy"]
SINGLE = [sys.executable, "-m", "granlib", "single", "--q0", "30", "--dq0", "-3"]
MORE = {
    "double": [sys.executable, "-m", "granlib", "double"],
    "chain --n 3": [sys.executable, "-m", "granlib", "chain", "--n", "3"],
    "single --method euler": [sys.executable, "-m", "granlib", "single", "--method", "euler"],
}


def _once(cmd):
    """(wall, CPU) seconds of one run of ``cmd``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({done.returncode}): {done.stderr.decode()}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=11, help="runs of each command [11]")
    parser.add_argument("--all", action="store_true", help="time more commands")
    args = parser.parse_args(argv)
    commands = {"import numpy, scipy": BASELINE, "single --q0 30 --dq0 -3": SINGLE}
    if args.all:
        commands.update(MORE)
    for cmd in commands.values():  # warm-up: the numba cache filled, the files in memory
        _once(cmd)
    times = {name: [] for name in commands}
    for _ in range(args.runs):
        for name, cmd in commands.items():
            times[name].append(_once(cmd))
    base_wall = statistics.median(w for w, _ in times["import numpy, scipy"])
    base_cpu = statistics.median(c for _, c in times["import numpy, scipy"])
    print(f"{'command':<26} {'wall [s]':>9} {'CPU [s]':>8} {'wall ratio':>11} {'CPU ratio':>10}"
          f"   (medians of {args.runs} runs)")
    for name in commands:
        wall = statistics.median(w for w, _ in times[name])
        cpu = statistics.median(c for _, c in times[name])
        print(f"{name:<26} {wall:>9.3f} {cpu:>8.3f} {wall / base_wall:>11.2f} "
              f"{cpu / base_cpu:>10.2f}")
    ratio = statistics.median(w for w, _ in times["single --q0 30 --dq0 -3"]) / base_wall
    print(f"single / import numpy, scipy: {ratio:.2f} (target <= {TARGET:g}; "
          f"{'met' if ratio <= TARGET else 'not met'})")


if __name__ == "__main__":
    main()
