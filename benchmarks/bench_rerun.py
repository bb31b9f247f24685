"""Time of a papermill re-run of a chapter with new parameters (warm compiled cache).

Issue 20 (item 6) target: ``papermill notebooks/single_pendulum.ipynb out.ipynb -y
"impact_velocities: [-2.0]"`` (the README's example) in at most 4 s of wall time.  Also timed:
``python -m granlib rerun single_pendulum -y ...``, which validates, executes and renders the
page (``_build/rerun/``).  Medians of ``--runs`` runs, interleaved; the CPU time (user +
system of the child and its kernel, ``resource.getrusage(RUSAGE_CHILDREN)``) beside the wall
time.  The kernel is the venv's (run it as the Makefile's NB_ENV does: ``make`` sets PATH and
JUPYTER_PATH; ``python benchmarks/bench_rerun.py`` from the checkout with the venv's Python
sets them itself).

Run: ``python benchmarks/bench_rerun.py`` (``--runs N``, default 5; ``--chapter NAME`` and
``--params YAML`` for another re-run).
"""

import argparse
import os
import statistics
import sys
import tempfile
from pathlib import Path

from timing import child_time

ROOT = Path(__file__).resolve().parents[1]
TARGET = 4.0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--chapter", default="single_pendulum")
    parser.add_argument("--params", default="impact_velocities: [-2.0]")
    args = parser.parse_args(argv)
    bindir = Path(sys.executable).parent
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    env["PATH"] = f"{bindir}{os.pathsep}{env.get('PATH', '')}"
    env["JUPYTER_PATH"] = str(bindir.parent / "share" / "jupyter")
    with tempfile.TemporaryDirectory(prefix="granlib-rerun-") as tmp:
        runs = {
            "papermill": [str(bindir / "papermill"), "--cwd", "notebooks", "-k", "python3",
                          "--no-progress-bar", f"notebooks/{args.chapter}.ipynb",
                          str(Path(tmp) / "out.ipynb"), "-y", args.params],
            "granlib rerun": [sys.executable, "-m", "granlib", "rerun", args.chapter, "-y",
                              args.params, "--out", str(Path(tmp) / "page")],
        }
        child_time(runs["papermill"], ROOT, env)  # warm-up: compiled cache, kernel imports
        times = {name: [] for name in runs}
        for _ in range(args.runs):
            for name, cmd in runs.items():
                times[name].append(child_time(cmd, ROOT, env))
    print(f"{'command':<16} {'wall [s]':>9} {'CPU [s]':>8}   (medians of {args.runs})")
    for name, values in times.items():
        wall = statistics.median(w for w, _ in values)
        cpu = statistics.median(c for _, c in values)
        print(f"{name:<16} {wall:>9.2f} {cpu:>8.2f}")
    wall = statistics.median(w for w, _ in times["papermill"])
    verdict = "meets" if wall <= TARGET else "misses"
    print(f"papermill re-run of {args.chapter}: {wall:.2f} s, {verdict} the {TARGET:g} s target")
    return 0


if __name__ == "__main__":
    sys.exit(main())
