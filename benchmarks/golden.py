"""Golden record of granlib's results, bit for bit (a guard for performance work).

Every float is printed with ``float.hex``: the stopping time, status, final time and final state
of the single pendulum (q0 30 deg; dq0 -3, -1.5, -0.1; events with and without until_rest,
euler h = 2e-5 s), the double pendulum (75, 45 deg; rates (-5, -5), (-3, -3), (-1, -1); events
with and without until_rest, heun and rk4 at h = 1e-6 s) and the chains of 1 to 4 links
(events, with and without until_rest), plus a digest of each case's ``--json`` summary (JSON
floats are written with ``repr``, which round-trips exactly).

Run: ``python benchmarks/golden.py --write FILE`` once before a change, then
``python benchmarks/golden.py --check FILE`` after it (exit code 1 and the differing lines
when a bit changed).  Without an option the record is printed.
"""

import argparse
import hashlib
import json
import sys

SINGLE_RATES = (-3.0, -1.5, -0.1)
DOUBLE_RATES = (-5.0, -3.0, -1.0)


def cases():
    """``(label, kind, inputs, method, until_rest)`` of every recorded case."""
    out = []
    for dq0 in SINGLE_RATES:
        inputs = {"q0": 30.0, "dq0": dq0}
        out.append((f"single dq0={dq0:g} events", "single", inputs, "events", False))
        out.append((f"single dq0={dq0:g} events until_rest", "single", inputs, "events", True))
        out.append((f"single dq0={dq0:g} euler h=2e-5", "single", {**inputs, "step": 2e-5},
                    "euler", False))
    for dq in DOUBLE_RATES:
        inputs = {"q10": 75.0, "q20": 45.0, "dq10": dq, "dq20": dq}
        out.append((f"double dq={dq:g} events", "double", inputs, "events", False))
        out.append((f"double dq={dq:g} events until_rest", "double", inputs, "events", True))
        for method in ("heun", "rk4"):
            out.append((f"double dq={dq:g} {method} h=1e-6", "double", {**inputs, "step": 1e-6},
                        method, False))
    for n in range(1, 5):
        out.append((f"chain n={n} events", "chain", {"n": n}, "events", False))
        out.append((f"chain n={n} events until_rest", "chain", {"n": n}, "events", True))
    return out


def _hex(x):
    return "None" if x is None else float(x).hex()


def record():
    """The record's lines, one per case."""
    from granlib.cases import run_case

    lines = []
    for label, kind, inputs, method, until_rest in cases():
        result, summary = run_case(kind, dict(inputs), method=method, until_rest=until_rest)
        digest = hashlib.sha256(json.dumps(summary, sort_keys=True).encode()).hexdigest()[:16]
        final = " ".join(_hex(v) for v in result.y[:, -1])
        lines.append(f"{label}: status {result.status} t_stop {_hex(result.stopping_time)} "
                     f"t_end {_hex(result.t[-1])} steps {int(result.steps)} y_end [{final}] "
                     f"summary {digest}")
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
