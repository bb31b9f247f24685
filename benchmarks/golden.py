"""Golden record of granlib's results, bit for bit (a guard for refactoring and performance work).

Every float is printed with ``float.hex``.  The cases: the single pendulum (q0 30 deg;
dq0 -3, -1.5, -0.1; events and euler at h = 2e-5 s), the double pendulum (75, 45 deg; rates
(-5, -5), (-3, -3), (-1, -1); events, heun and rk4 at h = 1e-6 s) and the chains of 1 to 6
links (events; euler, heun and rk4 at h = 1e-5 s, one link's fixed step euler only); the
event-driven runs also with ``until_rest``.  Per
case: the status, stopping time, final time, number of steps, final state, every smooth phase
(start, end, regime, signs, what ended it) and a digest of the ``--json`` summary.  The
distributed law (RFT, sideways calibration): chains of 1 to 3 links pinned at O (euler, heun,
rk4 at h = 1e-5 s, through :func:`granlib.studies.cases.run_case`), the single and double
pendulum as chains (rk4), and the free base (``base="free"``, v0 = (0.3, 2) m/s, from rest) of
1 to 3 links under both laws and every fixed-step method, through
:func:`granlib.models.chain.simulate_chain` (the engine alone: no summary digest) (JSON floats
are written with ``repr``, which round-trips exactly).  Then the Explore chapter's grids (a
small single and double grid, through :mod:`granlib.chapters.explore`) and one small sweep
(:func:`granlib.studies.sweep.sweep_rows`, in this process), each as a digest of its JSON.

Run: ``python benchmarks/golden.py --write FILE`` once before a change, then
``python benchmarks/golden.py --check FILE`` after it (exit code 1 and the differing lines
when a bit changed).  Without an option the record is printed.  The record holds on the machine
that wrote it: compiled floating point differs in the last bits between CPUs.
"""

import argparse
import hashlib
import json
import sys

SINGLE_RATES = (-3.0, -1.5, -0.1)
DOUBLE_RATES = (-5.0, -3.0, -1.0)


def cases():
    """``(label, kind, inputs, method, until_rest[, law])`` of every case run through
    :func:`granlib.studies.cases.run_case`."""
    out = []
    for until_rest in (False, True):
        rest = " until_rest" if until_rest else ""
        for dq0 in SINGLE_RATES:
            inputs = {"q0": 30.0, "dq0": dq0}
            out.append((f"single dq0={dq0:g} events{rest}", "single", inputs, "events",
                        until_rest))
            if not until_rest:  # (until_rest is the event-driven method's)
                out.append((f"single dq0={dq0:g} euler h=2e-5", "single",
                            {**inputs, "step": 2e-5}, "euler", False))
        for dq in DOUBLE_RATES:
            inputs = {"q10": 75.0, "q20": 45.0, "dq10": dq, "dq20": dq}
            out.append((f"double dq={dq:g} events{rest}", "double", inputs, "events",
                        until_rest))
            for method in () if until_rest else ("heun", "rk4"):
                out.append((f"double dq={dq:g} {method} h=1e-6", "double",
                            {**inputs, "step": 1e-6}, method, False))
        for n in range(1, 7):
            out.append((f"chain n={n} events{rest}", "chain", {"n": n}, "events", until_rest))
            fixed = () if until_rest else ("euler",) if n == 1 else ("euler", "heun", "rk4")
            for method in fixed:
                out.append((f"chain n={n} {method} h=1e-5", "chain",
                            {"n": n, "step": 1e-5}, method, False))
    rft = {"law": "rft"}
    for n in range(1, 4):
        for method in ("euler", "heun", "rk4"):
            out.append((f"chain n={n} rft {method} h=1e-5", "chain", {"n": n, "step": 1e-5},
                        method, False, rft))
    for kind in ("single", "double"):
        out.append((f"{kind} rft rk4 h=1e-5", kind, {"step": 1e-5}, "rk4", False, rft))
    return out


FREE_V0 = (0.3, 2.0)


def free_cases():
    """``(label, n, method, law)`` of the free-base runs (law None: the paper's point law)."""
    return [(f"free n={n} {law or 'point'} {method} h=1e-5", n, method, law)
            for n in range(1, 4) for law in (None, "rft") for method in ("euler", "heun", "rk4")]


def _digest(value):
    return hashlib.sha256(json.dumps(value, sort_keys=True, default=_plain).encode()
                          ).hexdigest()[:16]


def _plain(value):
    import numpy as np

    if isinstance(value, (np.ndarray, np.generic)):
        return value.tolist()  # nested lists of Python floats, or one Python scalar
    raise TypeError(f"not JSON: {type(value).__name__}")


def _phases(result):
    return " ".join(f"({_hex(p.start)} {_hex(p.end)} {p.regime} {p.sgn_x} {p.sgn_z} "
                    f"{p.end_reason})" for p in getattr(result, "phases", None) or ())


def _hex(x):
    return "None" if x is None else float(x).hex()


def _line(label, result):
    final = " ".join(_hex(v) for v in result.y[:, -1])
    return (f"{label}: status {result.status} t_stop {_hex(result.stopping_time)} "
            f"t_end {_hex(result.t[-1])} steps {int(result.steps)} y_end [{final}] "
            f"phases [{_phases(result)}]")


def record():
    """The record's lines, one per case, then the grids and the sweep."""
    from granlib.chapters import explore
    from granlib.models.chain import Chain, simulate_chain
    from granlib.studies.cases import chain_defaults, resolve_law, run_case
    from granlib.studies.sweep import sweep_rows

    lines = []
    for label, kind, inputs, method, until_rest, *law in cases():
        result, summary = run_case(kind, dict(inputs), method=method, until_rest=until_rest,
                                   law=law[0] if law else None)
        lines.append(f"{_line(label, result)} summary {_digest(summary)}")
    for label, n, method, law in free_cases():
        d = chain_defaults(n)
        chain = Chain(m=d["m"], L=d["L"])
        result = simulate_chain(list(d["q0"]), [0.0] * n, chain, method=method, step=1e-5,
                                base="free", v0=FREE_V0,
                                law=resolve_law({"law": law}, chain) if law else None)
        lines.append(_line(label, result))
    single = explore.single_grid([20.0, 30.0, 60.0], [-4.0, -2.0, -0.5], jobs=1)
    lines.append(f"explore single grid 3x3: {_digest(single)}")
    double = explore.double_grid([-5.0, -2.0], [-5.0, -1.0], samples=24, jobs=1)
    lines.append(f"explore double grid 2x2: {_digest(double)}")
    rows = sweep_rows("double", {"dq10": "-5:-1:3", "dq20": "-4,-2"}, jobs=1)
    lines.append(f"sweep double 3x2 events: {_digest(rows)}")
    return lines


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--write", metavar="FILE", help="write the record to FILE")
    group.add_argument("--check", metavar="FILE", help="compare the record with FILE")
    args = parser.parse_args(argv)
    lines = record()
    if args.write:
        with open(args.write, "w") as fh:
            fh.write("\n".join(lines) + "\n")
        print(f"wrote {args.write}: {len(lines)} cases")
        return 0
    if args.check:
        with open(args.check) as fh:
            expected = fh.read().splitlines()
        bad = [(e, g) for e, g in zip(expected, lines, strict=False) if e != g]
        if len(expected) != len(lines):
            print(f"{args.check} has {len(expected)} cases, this run {len(lines)}")
            return 1
        for e, g in bad:
            print(f"- {e}\n+ {g}")
        print(f"{len(lines) - len(bad)} of {len(lines)} cases identical bit for bit")
        return 1 if bad else 0
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
