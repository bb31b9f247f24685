"""Start-up cost of a short command: ``python -m granlib single ...`` against ``import numpy,
scipy``.

Issue 20 (item 6) target: with a warm compiled cache, ``python -m granlib single --q0 30 --dq0
-3`` takes at most 3 times as long as ``python -c "import numpy, scipy"`` (wall time, medians,
both measured in this run, their runs interleaved so that a busy machine slows both alike).
The CPU time (user + system of the child, ``resource.getrusage(RUSAGE_CHILDREN)``) is printed
too: it is less sensitive to other processes on a shared machine.

Run: ``python benchmarks/bench_cli.py`` (``--runs N``, default 11; ``--all`` also times
``double``, ``chain --n 3`` and ``single --method euler``; ``--also DIR`` also times the
command with the granlib of the folder DIR, e.g. a checkout of an earlier version, in the same
interleaved runs; ``--floor`` also times ``import numba`` and the first call of a trivial
numba function loaded from its cache, what any numba-compiled answer pays before granlib's
own work).  ``python -m granlib`` imports the granlib of the current folder first:
run it from the checkout to measure.
"""

import argparse
import os
import statistics
import sys
import tempfile

from timing import child_time

TARGET = 3.0
BASELINE = [sys.executable, "-c", "import numpy, scipy"]
SINGLE = [sys.executable, "-m", "granlib", "single", "--q0", "30", "--dq0", "-3"]
MORE = {
    "double": [sys.executable, "-m", "granlib", "double"],
    "chain --n 3": [sys.executable, "-m", "granlib", "chain", "--n", "3"],
    "single --method euler": [sys.executable, "-m", "granlib", "single", "--method", "euler"],
}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=11, help="runs of each command [11]")
    parser.add_argument("--all", action="store_true", help="time more commands")
    parser.add_argument("--also", metavar="DIR", help="also time single with DIR's granlib")
    parser.add_argument("--floor", action="store_true",
                        help="also time import numba and a trivial cached numba function")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        return _run(args, tmp)


def _run(args, tmp):
    commands = {"import numpy, scipy": (BASELINE, None), "single --q0 30 --dq0 -3": (SINGLE, None)}
    if args.also:
        commands[f"single, {args.also}"] = (SINGLE, args.also)
    if args.all:
        commands.update({name: (cmd, None) for name, cmd in MORE.items()})
    if args.floor:
        with open(os.path.join(tmp, "trivial.py"), "w") as fh:
            fh.write("import numba\n\n\n@numba.njit(cache=True)\ndef f(x):\n    return x + 1.0\n")
        commands["import numba"] = ([sys.executable, "-c", "import numba"], tmp)
        commands["trivial cached numba call"] = (
            [sys.executable, "-c", "import trivial; trivial.f(1.0)"], tmp)
    for cmd, cwd in commands.values():  # warm-up: the numba cache filled, the files in memory
        child_time(cmd, cwd)
    times = {name: [] for name in commands}
    for _ in range(args.runs):
        for name, (cmd, cwd) in commands.items():
            times[name].append(child_time(cmd, cwd))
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
