"""Command line: ``python -m granlib {single,double,chain,reproduce,sweep,uq,rerun} ...``.

Every physical parameter and coefficient has a flag (see :data:`granlib.studies.cases.INPUTS`).  Bad
input ends with exit code 2 and one line on stderr naming the parameter and its allowed range;
``--json`` prints one JSON object.  ``sweep`` takes each input as a value, a comma list or
``START:STOP:N`` and writes one CSV row per case.  ``--law rft`` (``single``, ``double``,
``chain``) runs the distributed law of :mod:`granlib.models.rft` on the chain's fixed-step
engine, and ``chain --base free`` drops a chain with a free base; sweeps and ``uq`` run the
point law on a pinned base only.

Signals.  A compiled loop cannot be interrupted from inside: a signal is handled when the
compiled call returns.  So a run that can last (``reproduce``, ``sweep``, ``uq``, a fixed-step
run of many steps, an until-rest run with a long ``--t-max``) runs on a worker process
(:class:`granlib.runtime.workers.WorkerPool`) that the signal handler kills at once, even
``sweep --jobs 1``.  A ``single``, ``double`` or ``chain`` run predicted (``predicted_seconds``) to
compute for at most ``IN_PROCESS_SECONDS`` runs in this process: every ``--method
events`` run (an until-rest one up to five times the default ``--t-max``) and the single
pendulum's Euler at its default step; a run under the distributed law or with a free base
always goes to a worker.  That saves the worker's start (about a second: a new
interpreter that imports numpy and numba and loads the compiled code again); the output is the
same.  On SIGINT or SIGTERM the workers are killed at once, a temporary file being written is
removed, one line is printed and the exit code is 130 (SIGINT) or 143 (SIGTERM); in this
process that happens as soon as the running compiled call returns, within about
``IN_PROCESS_SECONDS``.
"""

from __future__ import annotations

import argparse
import errno
import json
import math
import os
import signal
import sys

_SIGNAL_NAMES = {signal.SIGINT: "SIGINT", signal.SIGTERM: "SIGTERM"}


def _on_signal(signum, _frame):
    """Kill the workers, remove a temporary file, say so in one line, exit 128 + signum."""
    sweep = sys.modules.get("granlib.studies.sweep")  # not imported yet: no file
    workers = sys.modules.get("granlib.runtime.workers")  # not imported yet: no worker
    written = []
    try:
        getattr(workers, "kill_workers", lambda: None)()
        written = getattr(sweep, "written_files", list)()  # before the temporary files go
        getattr(sweep, "remove_temp_files", lambda: None)()
    finally:
        _say_and_exit(signum, written)


def _say_and_exit(signum, written=()):
    # a signal after the file was renamed into place (as the command ends) must not deny it
    done = (f"{written[-1]} was written, complete" if written else
            "no output file was written")
    try:
        os.write(2, f"granlib: interrupted by {_SIGNAL_NAMES.get(signum, signum)}; "
                    f"{done}\n".encode())
    finally:
        os._exit(128 + signum)


def _install_signal_handlers():
    try:
        return {sig: signal.signal(sig, _on_signal) for sig in _SIGNAL_NAMES}
    except ValueError:  # not the main thread: leave the signals alone
        return {}


def _running_as_program():
    main_module = sys.modules.get("__main__")
    return getattr(getattr(main_module, "__spec__", None), "name", None) == "granlib.__main__"


# ``python -m granlib``: handle the signals before the heavy imports below (numpy, numba), so
# that even a Ctrl-C during start-up ends with one line and 130.  numpy is imported with the
# signals blocked: the threads its BLAS starts then block them too, and a signal for the
# process always goes to this thread (else one could land on a BLAS thread while the main
# one ignores SIGINT to start a worker, and be lost); one that comes meanwhile is handled
# right after that import (a few tenths of a second).
if _running_as_program():
    _install_signal_handlers()
    if hasattr(signal, "pthread_sigmask") and "numpy" not in sys.modules:
        _held = signal.pthread_sigmask(signal.SIG_BLOCK, set(_SIGNAL_NAMES))
        try:
            import numpy  # noqa: F401
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, _held)

from .params import ParameterError  # noqa: E402
from .runtime.cluster import ClusterError  # noqa: E402
from .studies.cases import (  # noqa: E402
    CALIBRATIONS,
    CHAIN_DEFAULTS_TEXT,
    CHAIN_INPUTS,
    CHAIN_LISTS,
    CHAIN_MAX_LINKS,
    INPUTS,
    LAW_INPUTS,
    LAWS,
    METHODS,
    case_seconds,
    case_summary,
    chain_entry_names,
    flag,
    is_fixed_step,
    pendulum_as_chain,
    validate_case,
)

__all__ = ["main", "build_parser"]

EXIT_USAGE = 2
EXIT_FAILURE = 1
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143
#: The reader of stdout went away (``| head``): 128 + SIGPIPE, what a shell shows for a Unix
#: tool that SIGPIPE ended, with no message (Python ignores SIGPIPE, so it is done by hand).
EXIT_PIPE = 141

#: A ``single``/``double``/``chain`` run predicted (``predicted_seconds``) to compute for at
#: most this long (s) runs in this process; a longer one on a worker process that a signal
#: kills at once.  In this process a signal waits for the compiled call that runs: this bounds
#: the wait, while a worker would add about a second to every run.
IN_PROCESS_SECONDS = 0.1

#: Above this estimated run time (s) a sweep needs ``--yes``.
CONFIRM_SECONDS = 600.0
#: Above this estimated run time (s) a sweep prints its estimate before it starts.
ANNOUNCE_SECONDS = 30.0


class UsageError(Exception):
    """Raised instead of argparse's print-usage-and-exit, so errors stay on one line."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise UsageError(message)


def _number(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if math.isinf(value) and "inf" not in text.lower():
        # a literal beyond the float range (999...9) is not "inf": say what was given
        shown = text if len(text) <= 24 else f"{text[:12]}...{text[-6:]} ({len(text)} characters)"
        raise argparse.ArgumentTypeError(f"{shown} is beyond the range of floating-point "
                                         f"numbers (|x| < 1.8e308)")
    return value


def _jobs(text):
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"jobs must be an integer in [1, 64] (got "
                                         f"{text!r})") from None


class _Axis(argparse.Action):
    """Store a sweep axis and remember the order in which the axes were given."""

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, values)
        order = list(getattr(namespace, "axis_order", None) or [])
        if self.dest not in order:
            order.append(self.dest)
        namespace.axis_order = order


def _add_case_flags(parser, kind, as_axes, laws=False):
    for name, (default, help_) in INPUTS[kind].items():
        if as_axes:
            parser.add_argument(flag(name), dest=name, default=None, action=_Axis,
                                help=f"{help_}: a value, a comma list or START:STOP:N "
                                     f"[default: {default}]")
        else:
            parser.add_argument(flag(name), dest=name, type=_number, default=default,
                                help=f"{help_} [default: %(default)s]")
    if laws:
        # the distributed law runs the pendulum as a chain of its links (fixed step only)
        choices = tuple(dict.fromkeys(METHODS[kind] + METHODS["chain"][1:]))
        parser.add_argument("--method", choices=choices, default=None,
                            help=f"{', '.join(METHODS[kind])} under the point law, euler, "
                                 f"heun, rk4 under --law rft [default: events; rk4 with --law "
                                 f"rft]")
    else:
        parser.add_argument("--method", choices=METHODS[kind], default="events")
    parser.add_argument("--until-rest", dest="until_rest", action="store_true",
                        help="continue past the paper's stopping time until the chain sticks")
    if laws:
        _add_law_flags(parser)


def _number_list(text):
    try:
        return tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a comma list of 1 to {CHAIN_MAX_LINKS} "
                                         f"numbers, one per link, got {text!r}") from None


_CHAIN_TEXT = (
    "A chain of n = 1 ... 6 uniform links from the pivot O, its last link's tip striking the "
    "bed (granlib.models.chain.simulate_chain).  Lists hold one value per link, from the "
    "pivot; n is --n, or the length of the lists given, or 2.  " + CHAIN_DEFAULTS_TEXT + "  One "
    "link pinned at O under the point law takes the single pendulum's methods (events, euler) "
    "only.")
_CHAIN_DESCRIPTION = _CHAIN_TEXT + (
    "  O is pinned, or free with --base free: then --v0 is O's velocity at impact, the methods "
    "are euler, heun and rk4, and the run stops when the tip stops sinking (dz_T/dt = 0).")

_CHAIN_SWEEP_DESCRIPTION = (
    _CHAIN_TEXT + "  O is pinned.  Axes: a scalar flag (--n, --beta, --t-max ...) takes a value, a "
    "comma list or START:STOP:N; a list flag takes one list (--q0 80,60,45) or several "
    "separated by ';' (--q0 '80,60,45;70,50,40'); --q0-I, --dq0-I, --m-I, --L-I (I = 1 ... "
    f"{CHAIN_MAX_LINKS}) sweep link I's entry alone (a value, a comma list or START:STOP:N) in "
    "the list given or the default one (--dq0-2 -8:-1:8).  Columns: n, q0-1 ... L-6 (empty "
    "beyond n), the scalars, method, until_rest, the --json outputs (lists as JSON text), "
    "model_version.")


#: The chain's bases (:data:`granlib.models.chain.BASES`, not imported here: the command line
#: starts without numba).
BASES = ("pinned", "free")


def _pair(text):
    """``VX,VZ``: two numbers (a free base's velocity at impact)."""
    values = _number_list(text)
    if len(values) != 2:
        raise argparse.ArgumentTypeError(f"expected two numbers VX,VZ (m/s), got {text!r}")
    return values


def _add_chain_flags(parser, as_axes, laws=False):
    lists = "n numbers, comma-separated" + ("; several such lists separated by ';'"
                                             if as_axes else "")
    if as_axes:
        parser.add_argument("--n", dest="n", default=None, action=_Axis,
                            help=CHAIN_INPUTS["n"][1] + ": a value, a comma list or "
                                 "START:STOP:N")
    else:
        parser.add_argument("--n", dest="n", type=_number, default=None,
                            help=CHAIN_INPUTS["n"][1])
    for name, help_ in CHAIN_LISTS.items():
        text = f"{help_}: {lists}"
        if as_axes:
            parser.add_argument(flag(name), dest=name, default=None, action=_Axis, help=text)
        else:
            parser.add_argument(flag(name), dest=name, type=_number_list, default=None,
                                help=text)
    if as_axes:
        for name in chain_entry_names():  # documented in the description: 24 of them
            parser.add_argument(flag(name), dest=name, default=None, action=_Axis,
                                help=argparse.SUPPRESS)
    for name, (default, help_) in CHAIN_INPUTS.items():
        if name == "n":
            continue
        if as_axes:
            parser.add_argument(flag(name), dest=name, default=None, action=_Axis,
                                help=f"{help_}: a value, a comma list or START:STOP:N "
                                     f"[default: {default}]")
        else:
            parser.add_argument(flag(name), dest=name, type=_number, default=None,
                                help=f"{help_} [default: {default}]")
    # the chain command's default method follows its law (events, or rk4 with --law rft)
    parser.add_argument("--method", choices=METHODS["chain"], default=None if laws
                        else "events",
                        help="[default: events; rk4 with --law rft]" if laws else None)
    parser.add_argument("--until-rest", dest="until_rest", action="store_true",
                        help="continue past the paper's stopping time until the chain sticks "
                             "(events only)")
    if laws:
        _add_law_flags(parser)
        parser.add_argument("--base", choices=BASES, default="pinned",
                            help="link 1 pinned at O (the paper's chains), or O free: a link "
                                 "(or chain) dropped onto the bed, Marghitu & Lee's free link, "
                                 "stopping when the tip's vertical velocity is zero; euler, "
                                 "heun, rk4 (default rk4), impact angles in [0, 90) deg, --dq0 "
                                 "default 0 [default: pinned]")
        parser.add_argument("--v0", dest="v0", type=_pair, default=None,
                            help="--base free: O's velocity at impact VX,VZ (m/s, z down), "
                                 "each in [-50, 50] [default: 0,0]")


def _add_law_flags(parser):
    parser.add_argument("--law", choices=LAWS, default="point",
                        help="resistance: the paper's point force at E (Eq. 1-4), or "
                             "distributed RFT over the immersed part of the last link "
                             "(fixed-step methods, on the chain's engine) [default: point]")
    parser.add_argument("--calibration", choices=CALIBRATIONS, default=None,
                        help="--law rft: the rule that sets zeta when --zeta is not given: "
                             "RFT's force on a vertical rod moved sideways equal to "
                             "Eq. (3)'s, or its work on a vertical plunge to "
                             "--calibration-depth equal to Eq. (4)'s [default: sideways]")
    for name, (default, help_) in LAW_INPUTS.items():
        parser.add_argument(flag(name), dest=name, type=_number, default=None,
                            help=f"--law rft: {help_}"
                                 + (f" [default: {default}]" if default is not None else ""))


def build_parser(rerun: bool = True) -> argparse.ArgumentParser:
    """The parser of ``python -m granlib``: the commands ``single``, ``double``, ``chain``,
    ``reproduce``, ``sweep``, ``uq`` and ``rerun`` with a flag for every input (``--help``
    lists them); ``rerun=False`` gives ``rerun`` its name and help line only."""
    parser = _Parser(prog="python -m granlib",
                     description="A kinematic chain plunging into granular matter.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for kind in ("single", "double"):
        p = sub.add_parser(kind, help=f"simulate the {kind} pendulum")
        _add_case_flags(p, kind, as_axes=False, laws=True)
        p.add_argument("--json", action="store_true", help="print one JSON object")
    p = sub.add_parser("chain", help="simulate a chain of 1 to 6 links",
                       description=_CHAIN_DESCRIPTION)
    _add_chain_flags(p, as_axes=False, laws=True)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    sub.add_parser("reproduce", help="the paper's six stopping times, reproduced")
    sweep = sub.add_parser("sweep", help="run a grid of cases into a CSV file")
    models = sweep.add_subparsers(dest="model", required=True, parser_class=_Parser)
    for kind in ("single", "double", "chain"):
        if kind == "chain":
            p = models.add_parser(kind, help="sweep the chain of 1 to 6 links",
                                  description=_CHAIN_SWEEP_DESCRIPTION)
            _add_chain_flags(p, as_axes=True)
        else:
            p = models.add_parser(kind, help=f"sweep the {kind} pendulum")
            _add_case_flags(p, kind, as_axes=True)
        p.add_argument("--csv", required=True,
                       help="output file (written atomically; a symbolic link is followed, a "
                            "device or pipe refused)")
        p.add_argument("--jobs", type=_jobs, default=None,
                       help="worker processes, in [1, 64] [all cores]")
        p.add_argument("--resume", action="store_true",
                       help="reuse the rows of an earlier file of this granlib with the same "
                            "inputs, method, --until-rest and model version")
        p.add_argument("--progress", choices=("auto", "bar", "lines", "none"), default="auto",
                       help="a bar, one line per percent on stderr, or nothing [auto: a bar "
                            "on a terminal, lines otherwise]")
        p.add_argument("--yes", action="store_true",
                       help=f"run a sweep estimated at more than {CONFIRM_SECONDS / 60:g} "
                            f"minutes")
        _add_scheduler_flag(p)
    _add_uq_parser(sub)
    if rerun:
        # granlib.chapters.rerun: papermill + Sphinx
        from .chapters.rerun import add_parser as add_rerun_parser

        add_rerun_parser(sub, _RERUN_HELP)
    else:
        # a command that is not rerun needs only its name in the list (importing
        # granlib.chapters.rerun and granlib.chapters.chapter_params, for the chapters' names in
        # its help, cost ~50 ms of a short command)
        sub.add_parser("rerun", help=_RERUN_HELP)
    return parser


_RERUN_HELP = "execute a chapter with other parameters and render it as a page"


def _add_scheduler_flag(p):
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run the cases on the workers of this Dask scheduler "
                        "(tcp://HOST:PORT) instead of local processes; the CSV is the same")


def _n_base(text):
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"n-base must be a power of two in [8, 16384] (got "
                                         f"{text!r})") from None


def _seed(text):
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"seed must be an integer in [0, 2^32) (got "
                                         f"{text!r})") from None


def _resamples(text):
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"resamples must be an integer in [10, 10000] (got "
                                         f"{text!r})") from None


def _add_uq_parser(sub):
    from .studies.uncertainty import DEFAULT_RANGE, DISTRIBUTIONS, MAX_RANGE, MIN_RANGE

    uq = sub.add_parser("uq", help="uncertainty of the stopping time: Sobol indices and Monte "
                                   "Carlo over the coefficients' distributions")
    models = uq.add_subparsers(dest="model", required=True, parser_class=_Parser)
    for kind in ("single", "double", "chain"):
        p = models.add_parser(
            kind, help=f"uncertainty study of the {kind}" + (" pendulum" if kind != "chain"
                                                             else " of 1 to 6 links"),
            description="Draws every input of --vary at once (Saltelli's sample on a "
                        "scrambled Sobol' sequence, n-base * (k + 2) runs for k inputs), "
                        "runs the exact solution of the case at each draw and prints the "
                        "stopping time's distribution and each input's Sobol indices S1, ST "
                        "with bootstrap confidence intervals (granlib.studies.uncertainty).  "
                        "The case is set by the other flags, as for the " + kind + " command.")
        if kind == "chain":
            _add_chain_flags(p, as_axes=False)
        else:
            _add_case_flags(p, kind, as_axes=False)
        p.add_argument("--n-base", dest="n_base", type=_n_base, default=1024,
                       help="base samples, a power of two in [8, 16384] [default: 1024]")
        p.add_argument("--vary", default=None,
                       help="the inputs to vary, comma-separated: the coefficients, rho and "
                            "the impact conditions [default: the six coefficients]")
        p.add_argument("--range", dest="rel_range", type=_number, default=DEFAULT_RANGE,
                       help=f"relative range r in [{MIN_RANGE:g}, {MAX_RANGE:g}] [default: "
                            f"{DEFAULT_RANGE:g}]")
        p.add_argument("--distribution", choices=DISTRIBUTIONS, default="uniform",
                       help="uniform on 1 +- r, normal (1 +- r at 2 sd) or lognormal "
                            "(x/÷ 1 + r at 2 sd), around each value [default: uniform]")
        p.add_argument("--seed", type=_seed, default=0,
                       help="seed of the scrambled Sobol' sequence [default: 0]")
        p.add_argument("--resamples", type=_resamples, default=500,
                       help="bootstrap resamples of the confidence intervals, in [10, "
                            "10000] [default: 500]")
        p.add_argument("--csv", default=None,
                       help="write every run (inputs and outputs, one row each) to this file "
                            "atomically, as a sweep does")
        p.add_argument("--resume", action="store_true",
                       help="reuse the rows of an earlier --csv file of this granlib (the "
                            "same draws: same --seed, --vary, --range, --distribution)")
        p.add_argument("--jobs", type=_jobs, default=None,
                       help="worker processes, in [1, 64] [all cores]")
        p.add_argument("--progress", choices=("auto", "bar", "lines", "none"), default="auto",
                       help="a bar, one line per percent on stderr, or nothing [auto: a bar "
                            "on a terminal, lines otherwise]")
        p.add_argument("--yes", action="store_true",
                       help=f"run a study estimated at more than {CONFIRM_SECONDS / 60:g} "
                            f"minutes")
        p.add_argument("--json", action="store_true", help="print one JSON object")
        _add_scheduler_flag(p)


def _run_uq(args):
    from .studies.sweep import _check_jobs, estimate_seconds, format_duration
    from .studies.uncertainty import (
        IndicesUndefined,
        check_n_base,
        factors,
        resolve_chain,
        run_study,
    )

    kind = args.model
    case = _chain_inputs(args) if kind == "chain" else _inputs(args, kind)
    if args.csv is None and args.resume:
        raise ParameterError("resume needs --csv (the file whose rows are reused)")
    if args.until_rest:
        raise ParameterError("until-rest does not apply to uq, which studies the paper's "
                             "stopping time")
    validate_case(kind, case, args.method, False)
    n_base = check_n_base(args.n_base)
    links = resolve_chain(case)["n"] if kind == "chain" else 2
    from .studies.cases import COEFFICIENTS

    facs = factors(kind, args.vary if args.vary is not None else tuple(COEFFICIENTS),
                   args.rel_range, args.distribution, links)
    if not 10 <= args.resamples <= 10000:
        raise ParameterError(f"resamples must be an integer in [10, 10000] (got "
                             f"{args.resamples})")
    jobs = _check_jobs(args.jobs)
    # everything run_study would refuse, refused before the estimate is printed
    from .studies.sweep import _target
    from .studies.uncertainty import _check_seed

    _check_seed(args.seed)
    if args.csv is not None:
        _target(args.csv)
    runs = n_base * (len(facs) + 2)
    if args.scheduler is not None:
        from .runtime.cluster import check_address

        args.scheduler = check_address(args.scheduler)
    else:
        seconds = estimate_seconds(kind, [case] * runs, args.method, jobs)
        if seconds > CONFIRM_SECONDS and not args.yes:
            raise ParameterError(f"this study is estimated at {format_duration(seconds)} on "
                                 f"{jobs} process{'es' if jobs > 1 else ''} ({runs} runs); "
                                 f"add --yes to run it, or lower --n-base")
        if seconds > ANNOUNCE_SECONDS:
            print(f"granlib: {runs} runs, estimated at {format_duration(seconds)} on {jobs} "
                  f"process{'es' if jobs > 1 else ''}", file=sys.stderr, flush=True)
    progress = None if args.progress == "auto" else args.progress
    study = run_study(kind, case, [f.name for f in facs], args.rel_range, args.distribution,
                      n_base, args.seed, args.method, jobs, args.csv, args.resume, progress,
                      isolate=True, scheduler=args.scheduler)
    stats = study.summary(0)
    try:
        indices, reason = study.sobol(0, num_resamples=args.resamples, seed=args.seed), None
    except IndicesUndefined as exc:
        indices, reason = None, str(exc)
    if args.json:
        out = {"model": kind, "method": args.method, "n_base": n_base, "runs": study.runs,
               "seed": args.seed, "inputs": {f.name: {"distribution": f.distribution,
                                                      "range": f.range} for f in facs},
               "stopping_time": stats,
               "indices": None if indices is None else {i.name: i.to_dict() for i in indices},
               "indices_undefined": reason, "conf_level": 0.95,
               "case": {k: (list(v) if isinstance(v, tuple) else v) for k, v in case.items()}}
        print(json.dumps(out, indent=2, allow_nan=False))
    else:
        _print_uq(kind, case, facs, study, stats, indices, reason)
    if args.csv is not None:
        from .studies.sweep import resume_note

        print(f"wrote {args.csv}: {study.runs} runs ({study.computed} computed, "
              f"{study.reused} reused){resume_note(study.resumed)}", file=sys.stderr)
    return 0


def _print_uq(kind, case, facs, study, stats, indices, reason):
    shown = ", ".join(f"{k} = {v:g}" for k, v in case.items()
                      if k in ("q0", "dq0", "q10", "q20", "dq10", "dq20") and v is not None)
    print(f"uncertainty of the stopping time, {kind}" + (" pendulum" if kind != "chain" else "")
          + (f" ({shown})" if shown else "") + f", method {study.method}")
    kinds = sorted({f.describe() for f in facs})
    print(f"  inputs: {', '.join(f.name for f in facs)}; {'; '.join(kinds)} around their "
          f"values; {study.n_base} base samples, {study.runs} runs, seed {study.seed}")
    if "mean" in stats:
        stopped = stats["draws"] - stats["without_stopping_time"]
        over = (f"{stats['draws']} independent draws" if stopped == stats["draws"] else
                f"the {stopped} of {stats['draws']} independent draws that have one")
        print(f"  stopping time over {over}: mean {stats['mean']:.6f} s, sd {stats['sd']:.6f} "
              f"s, 5-95 %: {stats['q05']:.6f} to {stats['q95']:.6f} s")
    if stats["without_stopping_time"]:
        print(f"  {stats['without_stopping_time']} of {stats['draws']} draws have no stopping "
              f"time: " + "; ".join(f"{m} ({k} runs)" for m, k in study.messages[0].items()))
    if indices is None:
        print(f"  no Sobol indices: {reason}")
        return
    print("  Sobol indices, 95 % bootstrap intervals:")
    print(f"    {'input':<16} {'S1 (first order)':>18} {'ST (total)':>18}")
    for i in indices:
        print(f"    {i.name:<16} {i.S1:>9.4f} ± {i.S1_conf:<6.4f} {i.ST:>9.4f} ± {i.ST_conf:<6.4f}")


def _inputs(args, kind):
    return {name: getattr(args, name) for name in INPUTS[kind]}


def _print_summary(kind, s):
    par = s["parameters"]
    if kind == "single":
        print(f"single pendulum, q0 = {par['q0']:g} deg, dq0 = {par['dq0']:g} rad/s, "
              f"method {s['method']}")
    else:
        print(f"double pendulum, q10 = {par['q10']:g} deg, q20 = {par['q20']:g} deg, "
              f"dq10 = {par['dq10']:g}, dq20 = {par['dq20']:g} rad/s, method {s['method']}")
    ts = s["stopping_time"]
    print(f"  {s['message']}" + (f": stopping time {ts:.6f} s" if ts is not None else ""))
    regimes = s.get("phases", s.get("regimes", []))
    for ph in regimes[:12]:
        print(f"  {ph['regime']:<12s} {ph['start']:.6f} -> {ph['end']:.6f} s  "
              f"(ended by {ph['end_reason']})")
    if len(regimes) > 12:
        print(f"  ... {len(regimes) - 12} more regimes (see --json)")
    if s.get("stop_kind") is not None:  # None: no stopping time, nothing to say of it
        print(f"  at the stopping time: {s['stop_kind']}")
    if s.get("rest_time") is not None:
        print(f"  at rest from {s['rest_time']:.6f} s")
    elif par.get("until_rest"):
        print(f"  not at rest: {s.get('final_status', s['message'])}")
    if kind == "single":
        print(f"  q from {s['q_max_deg']:.2f} to {s['q_min_deg']:.2f} deg, q' down to "
              f"{s['dq_min']:.3f} rad/s, tip depth up to {s['z_tip_max'] * 1e3:.2f} mm")
    else:
        print(f"  q1 in [{s['q1_min_deg']:.2f}, {s['q1_max_deg']:.2f}] deg, q2 in "
              f"[{s['q2_min_deg']:.2f}, {s['q2_max_deg']:.2f}] deg, tip depth up to "
              f"{s['z_tip_max'] * 1e3:.2f} mm")


#: The predicted compute time (s) of one event-driven run to its stopping time: its work grows
#: with the regimes it follows (at most ``max_switches``), not with the time simulated; 1 to 6
#: ms measured on the project's 2-core machine (the single and double pendulum, chains of 1 to
#: 6 links, with until-rest to a 100 s limit), three times the slowest here.
EVENTS_SECONDS = 0.02


def predicted_seconds(kind: str, inputs: dict, method: str, until_rest: bool) -> float:
    """The predicted compute time (s) of one ``single``, ``double`` or ``chain`` run.

    Parameters
    ----------
    kind : {"single", "double", "chain"}
        The model.
    inputs : dict
        The run's inputs by name (missing ones take their defaults).
    method : str
        The method.
    until_rest : bool
        Whether the run goes on to rest.

    Returns
    -------
    float
        A fixed-step run: :func:`granlib.studies.cases.case_seconds` (its steps up to ``t_max``
        times a step's measured cost, no start-up).  An event-driven run:
        :data:`EVENTS_SECONDS`, an until-rest run's scaled by ``t_max`` over its default (it
        follows the swings up to ``t_max``).
    """
    if is_fixed_step(method):
        return case_seconds(kind, inputs, method, until_rest)
    seconds = EVENTS_SECONDS
    if until_rest:
        default = (CHAIN_INPUTS if kind == "chain" else INPUTS[kind])["t_max"][0]
        t_max = inputs.get("t_max")
        seconds *= max(1.0, (default if t_max is None else t_max) / default)
    return seconds


def _compute(kind, inputs, method, until_rest, law=None, base="pinned", v0=None):
    """The run's summary, computed here when it is short, else on a worker process (always,
    for the distributed law, whose step costs a quadrature, and for a free base: the estimate
    knows neither)."""
    odd = law is not None or base != "pinned"
    job = (kind, inputs, method, until_rest, law, base, v0) if odd else (kind, inputs, method,
                                                                         until_rest)
    if odd or predicted_seconds(kind, inputs, method, until_rest) > IN_PROCESS_SECONDS:
        return _in_worker(case_summary, job)
    try:
        return case_summary(job)
    except ParameterError:
        raise
    except Exception as exc:  # as the worker path reports it (one line, exit code 1)
        raise _Failure(f"{type(exc).__name__}: {exc}") from None


def _run_model(args):
    kind = args.command
    inputs = _inputs(args, kind)
    law = _chain_law(args)
    if law is not None and law["law"] == "rft":
        # the pendulum as a chain of its links, the one engine that carries the distributed law
        inputs = pendulum_as_chain(kind, inputs)
        kind = "chain"
    method = args.method or ("rk4" if args.law == "rft" else "events")
    if kind != "chain" and method not in METHODS[kind]:
        # offered by the parser for --law rft only
        raise ParameterError(f"argument --method: {method!r} is a method of the distributed "
                             f"law (--law rft); the {kind} pendulum's under the point law are "
                             f"{', '.join(METHODS[kind])}")
    validate_case(kind, inputs, method, args.until_rest, law)
    summary = _compute(kind, inputs, method, args.until_rest, law)
    if args.json:
        print(json.dumps(summary, indent=2, allow_nan=False))
    elif kind == "chain":
        _print_chain_summary(summary)
    else:
        _print_summary(kind, summary)
    return 0


def _chain_inputs(args):
    names = ("n", *CHAIN_LISTS, *(k for k in CHAIN_INPUTS if k != "n"))
    return {name: getattr(args, name) for name in names if getattr(args, name) is not None}


def _print_chain_summary(s):
    par = s["parameters"]
    free = par.get("base") == "free"

    def joined(values):
        return ", ".join(f"{v:g}" for v in values)

    base = " with a free base" if free else ""
    v0 = f", v0 = ({joined(par['v0'])}) m/s" if free else ""
    print(f"chain of {par['n']} link{'s' if par['n'] > 1 else ''}{base}, q0 = "
          f"{joined(par['q0'])} deg, dq0 = {joined(par['dq0'])} rad/s{v0}, method "
          f"{s['method']}")
    if par.get("law") == "rft":
        print(f"  resistance: distributed (RFT) over the immersed part, zeta = "
              f"{par['zeta']:.6g}, lambda = {par['rft_lambda']:.6g}, {par['rft_nodes']} nodes")
    ts = s["stopping_time"]
    regimes = s["regimes"]
    if free:  # Marghitu & Lee's stop, and the regimes of a fixed-step run are one
        print(f"  {s['message']}" + (f": the tip stops (dz_T/dt = 0) at {ts:.6f} s"
                                     if ts is not None else f" ({regimes[-1]['end_reason']})"))
    else:
        print(f"  {s['message']}" + (f": stopping time {ts:.6f} s" if ts is not None else ""))
        for ph in regimes[:12]:
            print(f"  {ph['regime']:<12s} {ph['start']:.6f} -> {ph['end']:.6f} s  "
                  f"(ended by {ph['end_reason']})")
        if len(regimes) > 12:
            print(f"  ... {len(regimes) - 12} more regimes (see --json)")
    if s.get("stop_kind") is not None:
        print(f"  at the stopping time: {s['stop_kind']}")
    if s.get("tip_rest_time") is not None:
        held = ", held to the end" if s.get("tip_held_to_end") else ""
        print(f"  tip held by the sand from {s['tip_rest_time']:.6f} s{held}")
    if s.get("rest_time") is not None:
        print(f"  at rest from {s['rest_time']:.6f} s")
    elif par.get("until_rest"):
        print(f"  not at rest: {s.get('final_status') or s['message']}")
    ranges = ", ".join(f"q{i + 1} in [{lo:.2f}, {hi:.2f}] deg"
                       for i, (lo, hi) in enumerate(zip(s["q_min_deg"], s["q_max_deg"],
                                                        strict=True)))
    print(f"  {ranges}, tip depth up to {s['z_tip_max'] * 1e3:.2f} mm")
    if free:
        dx, dz = s["base_displacement"]
        vx, vz = s["base_velocity"]
        print(f"  O at the end: moved ({dx * 1e3:.2f}, {dz * 1e3:.2f}) mm, velocity "
              f"({vx:.4f}, {vz:.4f}) m/s")


def _chain_law(args):
    """The ``law`` of a chain case from the flags: None for the point law (and no RFT flag)."""
    given = {name: getattr(args, name) for name in ("calibration", *LAW_INPUTS)
             if getattr(args, name) is not None}
    if args.law == "point" and not given:
        return None
    return {"law": args.law, **given}


def _run_chain(args):
    """``granlib chain``: pinned at O or with a free base (``--base free``, ``--v0``); the
    inputs checked here (:func:`granlib.studies.cases.validate_case`), the run in this
    process when it is short, else on a worker that a signal can stop at once (always for the
    distributed law and a free base, :func:`_compute`)."""
    inputs = _chain_inputs(args)
    law = _chain_law(args)
    method = args.method or ("rk4" if args.law == "rft" or args.base == "free" else "events")
    validate_case("chain", inputs, method, args.until_rest, law, args.base, args.v0)
    summary = _compute("chain", inputs, method, args.until_rest, law, args.base, args.v0)
    if args.json:
        print(json.dumps(summary, indent=2, allow_nan=False))
    else:
        _print_chain_summary(summary)
    return 0


class _Failure(Exception):
    """A computation failed (a defect of granlib, not of the input)."""


def _in_worker(func, arg):
    """``func(arg)`` computed on a worker process that a signal can kill at once."""
    from .runtime.workers import WorkerPool

    with WorkerPool(1) as pool:
        for _, ok, value in pool.imap(func, [arg]):
            if ok:
                return value
            name, message = value
            if name == "ParameterError":
                raise ParameterError(message)
            raise _Failure(f"{name}: {message}")
    raise _Failure("the worker process sent no result")


def reproduction_rows():
    """Rows (model, impact rate, paper, label of the paper's method, its value, exact value)."""
    from . import reference
    from .models.double import simulate_double
    from .models.single import simulate_single

    rows = []
    for dq0, paper in reference.SINGLE_STOPPING_TIMES.items():
        euler = simulate_single(30.0, dq0, method="euler", step=2e-5).stopping_time
        exact = simulate_single(30.0, dq0, method="events").stopping_time
        rows.append(("single", dq0, paper, "euler h=2e-5", euler, exact))
    for dq, paper in reference.DOUBLE_STOPPING_TIMES.items():
        exact = simulate_double(75.0, 45.0, dq, dq, method="events").stopping_time
        # Heun reproduces every printed digit (the book's "paper's method"); RK4 is the method
        # the paper's code names
        for method in ("heun", "rk4"):
            fixed = simulate_double(75.0, 45.0, dq, dq, method=method, step=1e-6).stopping_time
            rows.append(("double", dq, paper, f"{method} h=1e-6", fixed, exact))
    return rows


def _reproduction_job(_):
    return reproduction_rows()


def _run_reproduce(_args):
    rows = _in_worker(_reproduction_job, None)
    print("Stopping times (s): the paper's printed value, the paper's method as granlib runs "
          "it (double pendulum: Heun, which reproduces every printed digit, and RK4, which the "
          "paper's code names), the exact (event-driven) solution")
    head = (f"{'model':<7} {'rate':>6} {'paper':>10} {'method':<13} {'paper method':>13} "
            f"{'delta':>10} {'exact':>13} {'delta':>10}")
    print(head)
    print("-" * len(head))
    for model, rate, paper, label, fixed, exact in rows:
        print(f"{model:<7} {rate:>6g} {paper:>10.6f} {label:<13} {fixed:>13.9f} "
              f"{fixed - paper:>+10.2e} {exact:>13.9f} {exact - paper:>+10.2e}")
    return 0


def _run_rerun(args):
    from .chapters.rerun import run

    return run(args)


def _run_sweep(args):
    from .studies.sweep import (
        _check_jobs,
        checked_grid,
        estimate_seconds,
        format_duration,
        resume_note,
        run_sweep,
    )

    kind = args.model
    order = getattr(args, "axis_order", None) or []
    axes = {name: getattr(args, name) for name in order}  # in the order given
    cases, reasons = checked_grid(kind, axes, args.method, args.until_rest)
    jobs = _check_jobs(args.jobs)
    valid = [c for c, r in zip(cases, reasons, strict=True) if r is None]
    seconds = estimate_seconds(kind, valid, args.method, jobs, args.until_rest)
    if args.scheduler is not None:
        from .runtime.cluster import check_address

        args.scheduler = check_address(args.scheduler)
        seconds = 0.0  # the cluster's size is not known here: no estimate, no --yes
    if seconds > CONFIRM_SECONDS and not args.yes:
        raise ParameterError(f"this sweep is estimated at {format_duration(seconds)} on {jobs} "
                             f"process{'es' if jobs > 1 else ''} ({len(valid)} cases); add "
                             f"--yes to run it")
    if seconds > ANNOUNCE_SECONDS:
        print(f"granlib: {len(valid)} cases, estimated at {format_duration(seconds)} on {jobs} "
              f"process{'es' if jobs > 1 else ''}", file=sys.stderr, flush=True)
    progress = None if args.progress == "auto" else args.progress
    counts = run_sweep(kind, axes, args.csv, method=args.method, until_rest=args.until_rest,
                       jobs=jobs, resume=args.resume, progress=progress, isolate=True,
                       scheduler=args.scheduler)
    invalid = f", {counts['invalid']} invalid (status -1)" if counts["invalid"] else ""
    print(f"wrote {args.csv}: {counts['cases']} cases ({counts['computed']} computed, "
          f"{counts['reused']} reused{invalid}){resume_note(counts)}", file=sys.stderr)
    return 0


_BOOLEAN_FLAGS = {"--json", "--until-rest", "--resume", "--yes", "--help", "-h",
                  "--list", "--no-html"}


def _join_negative_values(argv):
    """``--dq0 -4:0:5`` -> ``--dq0=-4:0:5``: argparse would take a value starting with '-'
    that is not a plain number (``-inf``, ``-nan``, ``-4:0:5``) for an option.  Every option of
    granlib starts with ``--``, so a token with a single dash after an option that takes a
    value is that value."""
    out, i = [], 0
    while i < len(argv):
        tok = argv[i]
        nxt = argv[i + 1] if i + 1 < len(argv) else None
        if (tok.startswith("--") and "=" not in tok and tok not in _BOOLEAN_FLAGS
                and nxt is not None and len(nxt) > 1 and nxt[0] == "-" and nxt[1] != "-"
                and nxt != "-h"):
            out.append(f"{tok}={nxt}")
            i += 2
        else:
            out.append(tok)
            i += 1
    return out


def main(argv=None) -> int:
    """Run the command line on ``argv`` (default: ``sys.argv[1:]``) and return its exit code.

    0 success, 1 a failed computation, 2 invalid input (one line on stderr naming the
    parameter and its range), 130 / 143 interrupted by SIGINT / SIGTERM.
    """
    previous = _install_signal_handlers()
    try:
        return _main(argv)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _stdout_closed() -> bool:
    """Whether stdout is a pipe or socket whose reader has gone (``| head`` has exited)."""
    import select
    import stat

    try:
        fd = sys.__stdout__.fileno()
        if not (stat.S_ISFIFO(os.fstat(fd).st_mode) or stat.S_ISSOCK(os.fstat(fd).st_mode)):
            return False
        poll = select.poll()
        poll.register(fd, select.POLLOUT)
        return any(ev & (select.POLLERR | select.POLLHUP) for _, ev in poll.poll(0))
    except (AttributeError, OSError, ValueError):
        return False


def _silence_stdout() -> None:
    """Point stdout at /dev/null: the unwritable text left in its buffer must not fail again
    at the interpreter's exit."""
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, sys.__stdout__.fileno())
        os.close(null)
    except (AttributeError, OSError, ValueError):
        pass


#: errno of a write that cannot go through (a full disk or /dev/full, a quota, a file too
#: large, an I/O error, a closed pipe).
_OUTPUT_ERRNOS = {getattr(errno, n) for n in ("ENOSPC", "EDQUOT", "EFBIG", "EIO", "EPIPE")
                  if hasattr(errno, n)}


def _output_error(exc) -> int | None:
    """The exit code for ``exc`` if it is stdout's failure (a closed pipe: silently
    :data:`EXIT_PIPE`; a full device: one line, :data:`EXIT_FAILURE`), else None."""
    if exc.errno not in _OUTPUT_ERRNOS or exc.filename is not None:
        return None  # a file's error, not a stream's
    if isinstance(exc, BrokenPipeError) or exc.errno == errno.EPIPE:
        if not _stdout_closed():
            return None  # a worker's pipe, say: not the reader of stdout
        _silence_stdout()
        return EXIT_PIPE
    _silence_stdout()
    try:
        print(f"granlib: error: cannot write the output: {exc.strerror}", file=sys.stderr)
    except OSError:
        pass
    return EXIT_FAILURE


def exit_process(code: int) -> None:
    """End ``python -m granlib`` with ``code``: stdout and stderr flushed (a failure of the
    output said as :func:`_output_error` says it), then ``os._exit``.

    The interpreter's own shutdown is skipped: it resets SIGINT to the default action, so a
    Ctrl-C in its last milliseconds killed the process silently (exit -2, 4 of 50 trials),
    and it flushes stdout once more.  The handlers stay in force to the last instruction;
    the work is done and the pool closed by then.
    """
    try:
        sys.stdout.flush()
    except OSError as exc:
        handled = _output_error(exc)
        if handled is None:
            raise
        code = handled if code == 0 else code
    try:
        sys.stderr.flush()
    except OSError:
        pass
    os._exit(code)


def _main(argv):
    argv = sys.argv[1:] if argv is None else list(argv)
    # the rerun command in full only when it is asked for
    parser = build_parser(rerun=not argv or argv[0] in ("rerun", "-h", "--help"))
    try:
        args = parser.parse_args(_join_negative_values(argv))
        run = {"single": _run_model, "double": _run_model, "reproduce": _run_reproduce,
               "sweep": _run_sweep, "chain": _run_chain, "uq": _run_uq,
               "rerun": _run_rerun}
        code = run[args.command](args)
        sys.stdout.flush()  # a closed pipe or a full disk fails here, not at the exit
        return code
    except OSError as exc:
        handled = _output_error(exc)
        if handled is None:
            raise
        return handled
    except (UsageError, ParameterError) as exc:
        print(f"granlib: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ClusterError as exc:  # the cluster, not granlib nor the input, failed
        print(f"granlib: error: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    except (_Failure, RuntimeError) as exc:
        print(f"granlib: internal error (a defect of granlib, please report it): {exc}",
              file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt:  # only when the handlers could not be installed
        print("granlib: interrupted; no output file was written", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
