"""Reliability: bad input gets a clear reason everywhere, runs are bounded and end with a status,
never a NaN, and re-runs are byte-identical.

Every bad-input class of the reliability issue is tried on the library (ParameterError, a
ValueError naming the parameter and the value), on the command line (exit code 2, one line on
stderr, no traceback) and on the notebook validation (``chapter_params.validate``; the
papermill run itself is in tests/test_notebooks.py).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time

import numpy as np
import pytest

from granlib.chapters import chapter_params
from granlib.cli import main
from granlib.models.double import simulate_double
from granlib.models.single import simulate_single
from granlib.params import (
    MAX_FIXED_STEPS,
    DoublePendulum,
    ParameterError,
    ResistanceCoefficients,
    SinglePendulum,
)
from granlib.solvers.integrators import REST_MESSAGES, STATUS_MESSAGES
from granlib.studies import sweep
from granlib.studies.cases import run_case

NAN, INF = math.nan, math.inf


def validate_model_chapter(kind, values):
    """The check of a model chapter's parameters (``"single"`` or ``"double"``)."""
    return chapter_params.validate(f"{kind}_pendulum", values)


def raises_naming(func, name, value=None, **kwargs):
    """Call ``func(**kwargs)``; assert a ParameterError whose message names ``name`` (and
    ``value`` when given)."""
    with pytest.raises(ParameterError) as info:
        func(**kwargs)
    message = str(info.value)
    assert isinstance(info.value, ValueError)
    assert name in message, message
    if value is not None:
        assert repr(value) in message or str(value) in message, message
    return message


# -- library: the two models ---------------------------------------------------------------

SINGLE_BAD = [
    # (kwargs, name named, value named)
    (dict(q0_deg=0.0), "q0", 0.0),
    (dict(q0_deg=90.0), "q0", 90.0),
    (dict(q0_deg=-10.0), "q0", -10.0),
    (dict(q0_deg=NAN), "q0", None),
    (dict(q0_deg="30"), "q0", "'30'"),
    (dict(dq0=0.5), "dq0", 0.5),
    (dict(dq0=INF), "dq0", None),
    (dict(dq0=-2000.0), "dq0", -2000.0),
    (dict(dq0=[-3.0]), "dq0", None),
    (dict(t_max=0.0), "t_max", 0.0),
    (dict(t_max=-1.0), "t_max", -1.0),
    (dict(t_max=NAN), "t_max", None),
    (dict(t_max=1e3), "t_max", 1000.0),
    (dict(method="euler", step=0.0), "step", 0.0),
    (dict(method="euler", step=-1e-5), "step", -1e-05),
    (dict(method="euler", step=INF), "step", None),
    (dict(method="euler", step=2e-3), "step", 0.002),        # coarser than the sane bound
    (dict(method="euler", step=1e-12), "step", 1e-12),       # more than MAX_FIXED_STEPS
    (dict(method="euler", step="1e-5"), "step", None),
    (dict(method="rk4"), "method", "'rk4'"),
    (dict(method="euler", record_every=0), "record_every", 0),
    (dict(method="euler", step=1e-7, t_max=1.0, record_every=1), "record_every", 1),
    (dict(record_every=2.5), "record_every", 2.5),
    (dict(until_rest="yes"), "until_rest", "'yes'"),
    (dict(max_switches=0), "max_switches", 0),
    (dict(model=DoublePendulum()), "SinglePendulum", None),
    (dict(q0_deg=10**400), "q0", None),                     # beyond the float range
    (dict(dq0=-(10**400)), "dq0", None),
    (dict(method="euler", record_every=10**30), "record_every", None),  # beyond int64
    (dict(method="euler", step="abc"), "step", "'abc'"),
]


@pytest.mark.parametrize("kwargs,name,value", SINGLE_BAD)
def test_simulate_single_rejects(kwargs, name, value):
    raises_naming(simulate_single, name, value, **kwargs)


DOUBLE_BAD = [
    (dict(q10_deg=0.0), "q10", 0.0),
    (dict(q20_deg=95.0), "q20", 95.0),
    (dict(q20_deg=NAN), "q20", None),
    (dict(dq10=5.0, dq20=5.0), "dq10, dq20", None),          # moves the tip away from the bed
    (dict(dq10=0.0, dq20=0.0), "dq10, dq20", None),          # does not move it into the bed
    (dict(dq10=-1e4), "dq10", -10000.0),
    (dict(dq20="fast"), "dq20", "'fast'"),
    (dict(t_max=0.0), "t_max", 0.0),
    (dict(threshold=0.0), "threshold", 0.0),
    (dict(threshold=NAN), "threshold", None),
    (dict(method="rk4", step=0.0), "step", 0.0),
    (dict(method="rk4", step=1e-3), "step", 0.001),          # coarser than the sane bound
    (dict(method="rk4", step=1e-10), "step", 1e-10),         # more than MAX_FIXED_STEPS
    (dict(method="euler"), "method", "'euler'"),
    (dict(method="rk4", record_every=0), "record_every", 0),
    (dict(until_rest=1), "until_rest", 1),
    (dict(max_switches=True), "max_switches", True),
    (dict(model=SinglePendulum()), "DoublePendulum", None),
]


@pytest.mark.parametrize("kwargs,name,value", DOUBLE_BAD)
def test_simulate_double_rejects(kwargs, name, value):
    raises_naming(simulate_double, name, value, **kwargs)


MODEL_FIELDS = {"single": ("m", "L", "d_c", "rho", "g"),
                "double": ("m1", "m2", "L1", "L2", "d_c", "rho", "g")}


@pytest.mark.parametrize("record", [SinglePendulum, DoublePendulum])
@pytest.mark.parametrize("value", [0.0, -1.0, NAN, INF, -INF, 1e30, "1", None, [1.0]])
def test_model_records_reject(record, value):
    names = MODEL_FIELDS["single" if record is SinglePendulum else "double"]
    for name in names:
        message = raises_naming(record, name, **{name: value})
        assert message.startswith(f"{name} must")
        assert repr(value) in message


@pytest.mark.parametrize("name", ["beta", "eta_h", "eta_v_plunge", "lambda_plunge",
                                  "eta_v_withdraw", "lambda_withdraw"])
@pytest.mark.parametrize("value", [0.0, -0.5, NAN, INF, "2"])
def test_coefficients_reject(name, value):
    message = raises_naming(ResistanceCoefficients, name, **{name: value})
    assert repr(value) in message


def test_step_bound_message_names_the_range():
    message = raises_naming(simulate_single, "step", method="euler", step=1e-9, t_max=1.0)
    assert f"{MAX_FIXED_STEPS:.0e}" in message and "[1e-08, 0.001]" in message


# -- library: cases, sweeps, sensitivity ------------------------------------------------------

CASE_BAD = [
    ("single", dict(q0=95.0), "events", "q0"),
    ("single", dict(dq0=1.0), "events", "dq0"),
    ("single", dict(m=-1.0), "events", "m"),
    ("single", dict(rho=NAN), "events", "rho"),
    ("single", dict(beta=0.0), "events", "beta"),
    ("single", dict(g="9.8"), "events", "g"),
    ("single", dict(step=-1.0), "events", "step"),           # ignored by events, still wrong
    ("single", dict(step=NAN), "events", "step"),
    ("single", dict(step=5e-3), "euler", "step"),
    ("single", dict(mass=3.0), "events", "mass"),            # unknown name
    ("single", dict(q0=30.0), "rk4", "method"),
    ("double", dict(dq10=3.0, dq20=3.0), "events", "dq10"),
    ("double", dict(m2=0.0), "events", "m2"),
    ("double", dict(L1=INF), "events", "L1"),
    ("double", dict(lambda_withdraw=-1.0), "events", "lambda_withdraw"),
    ("double", dict(step=1e-3), "rk4", "step"),
    ("double", dict(threshold=2.0), "events", "threshold"),
    ("double", dict(q0=30.0), "events", "q0"),               # a single-pendulum name
    ("triple", {}, "events", "model"),
    ("single", {"method": "banana"}, "events", "method"),     # not an input: not ignored
    ("single", {"until_rest": "maybe"}, "events", "until_rest"),
    ("single", {"m": 5e-324}, "events", "m"),
    ("single", {"L": 1e-300}, "events", "L"),
    ("double", {"m2": 5e-324}, "events", "m2"),
    ("single", {"beta": 1e50}, "events", "beta"),
]


@pytest.mark.parametrize("kind,inputs,method,name", CASE_BAD)
def test_run_case_rejects(kind, inputs, method, name):
    raises_naming(run_case, name, kind=kind, inputs=inputs, method=method)


def test_run_case_rejects_non_dict_and_non_bool():
    raises_naming(run_case, "inputs", kind="single", inputs=[("q0", 30.0)])
    raises_naming(run_case, "until_rest", kind="single", inputs={}, until_rest="no")


SWEEP_BAD = [
    ("single", {"dq0": "-3:-1:0"}, "dq0"),                   # N < 1
    ("single", {"dq0": "-3:-1:-4"}, "dq0"),
    ("single", {"dq0": "-3:-1"}, "dq0"),                     # malformed START:STOP:N
    ("single", {"dq0": "-3:-1:2:4"}, "dq0"),
    ("single", {"dq0": "a:-1:3"}, "dq0"),
    ("single", {"dq0": "-3:-1:x"}, "dq0"),
    ("single", {"dq0": "-3,,-1"}, "dq0"),
    ("single", {"dq0": "nan"}, "dq0"),
    ("single", {"dq0": ["-3", "-1"]}, "dq0[0]"),             # strings in a list
    ("single", {"dq0": [True]}, "dq0[0]"),
    ("single", {"dq0": {"a": 1}}, "dq0"),
    ("single", {"dq0": "-1:1:3"}, "dq0"),                    # a case moving away from the bed
    ("single", {"m": "-1,1"}, "m"),
    ("single", {"mass": "1,2"}, "mass"),                     # unknown name
    ("double", {"q10": "0:45:3"}, "q10"),
    ("double", {"rho": "0"}, "rho"),
    ("triple", {"q0": "30"}, "model"),
]


@pytest.mark.parametrize("kind,axes,name", SWEEP_BAD)
def test_run_sweep_and_sweep_rows_reject(tmp_path, kind, axes, name):
    out = tmp_path / "s.csv"
    raises_naming(sweep.run_sweep, name, kind=kind, axes=axes, out=out, jobs=1)
    raises_naming(sweep.sweep_rows, name, kind=kind, axes=axes, jobs=1)
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("jobs", [0, -1, 65, 1.5, "2", True])
def test_sweep_rejects_bad_jobs(tmp_path, jobs):
    raises_naming(sweep.run_sweep, "jobs", kind="single", axes={"dq0": "-1"},
                  out=tmp_path / "s.csv", jobs=jobs)
    raises_naming(sweep.sweep_rows, "jobs", kind="single", axes={"dq0": "-1"}, jobs=jobs)


def test_sweep_rejects_bad_output(tmp_path):
    raises_naming(sweep.run_sweep, "csv", kind="single", axes={}, out=tmp_path, jobs=1)
    raises_naming(sweep.run_sweep, "csv", kind="single", axes={},
                  out=tmp_path / "missing" / "s.csv", jobs=1)
    raises_naming(sweep.run_sweep, "csv", kind="single", axes={}, out=3.0, jobs=1)
    raises_naming(sweep.run_sweep, "axes", kind="single", axes="dq0=-1",
                  out=tmp_path / "s.csv", jobs=1)


@pytest.mark.parametrize("kwargs,name", [
    (dict(spread=0.0), "spread"),
    (dict(spread=1.5), "spread"),
    (dict(rel_step=NAN), "rel_step"),
    (dict(inputs={"dq0": 1.0}), "dq0"),
    (dict(inputs={"mass": 1.0}), "mass"),
    (dict(names=("beta", "gamma")), "gamma"),
])
def test_coefficient_sensitivity_rejects(kwargs, name):
    from granlib.studies.sensitivity import coefficient_sensitivity

    raises_naming(coefficient_sensitivity, name, kind="single", **kwargs)


@pytest.mark.parametrize("kwargs,name", [
    (dict(q0_deg="30"), "q0_deg"),
    (dict(q0_deg=90.0), "q0_deg"),
    (dict(impact_velocities=-2.0), "impact_velocities"),
    (dict(impact_velocities=[]), "impact_velocities"),
    (dict(impact_velocities=[-1.0, "x"]), "impact_velocities[1]"),
    (dict(impact_velocities=[1.0]), "impact_velocities[0]"),
    (dict(impact_velocities=[-5000.0]), "impact_velocities[0]"),
    (dict(m=0.0), "m"),
    (dict(rho=NAN), "rho"),
    (dict(method="rk4"), "method"),
    (dict(mass=3.0), "mass"),
    (dict(L=1e-300), "L"),                         # once a ZeroDivisionError in the notebook
    (dict(beta=1.0), "beta"),                      # not a parameter of the notebook
    (dict(step=1e-2), "step"),                     # the notebook runs euler with it anyway
    (dict(t_max=0.0), "t_max"),
    (dict(step=1e-9, t_max=2.0), "step"),          # more than 1e8 steps
])
def test_single_notebook_parameters_rejected(kwargs, name):
    base = dict(q0_deg=30.0, impact_velocities=[-3.0], m=10.0, L=0.5, d_c=0.0254, rho=2460.0,
                g=9.8, method="events", step=2e-5, t_max=2.0)
    raises_naming(validate_model_chapter, name, kind="single", values=base | kwargs)


@pytest.mark.parametrize("kwargs,name", [
    (dict(q20_deg=0.0), "q20_deg"),
    (dict(impact_velocities=[-5.0, -5.0]), "impact_velocities[0]"),   # numbers, not pairs
    (dict(impact_velocities=[[-5.0]]), "impact_velocities[0]"),
    (dict(impact_velocities=[[5.0, 5.0]]), "impact_velocities[0]"),  # away from the bed
    (dict(step=1e-3), "step"),
    (dict(step=0.0), "step"),
    (dict(L2=-0.5), "L2"),
    (dict(method="euler"), "method"),
    (dict(method="rk4", step=1e-9), "step"),       # more than 1e8 steps: the library says no
    (dict(step=1e-9), "step"),                     # the notebook runs rk4 with it anyway
    (dict(L1=1e-300), "L1"),
    (dict(m2=5e-324), "m2"),
    (dict(t_max=1e3), "t_max"),
    (dict(t_max="1"), "t_max"),
])
def test_double_notebook_parameters_rejected(kwargs, name):
    base = dict(q10_deg=75.0, q20_deg=45.0, impact_velocities=[[-5.0, -5.0]], m1=1.0, m2=1.0,
                L1=0.3, L2=0.5, d_c=0.0254, rho=2460.0, g=9.8, method="events", step=1e-6,
                t_max=1.0)
    raises_naming(validate_model_chapter, name, kind="double", values=base | kwargs)


# -- command line ---------------------------------------------------------------------------

CLI_BAD = [
    (["single", "--q0", "90"], "q0"),
    (["single", "--q0", "-5"], "q0"),
    (["single", "--dq0", "0.1"], "dq0"),
    (["single", "--m", "0"], "m"),
    (["single", "--L", "-1"], "L"),
    (["single", "--dc", "inf"], "d_c"),
    (["single", "--rho", "nan"], "rho"),
    (["single", "--g", "-9.8"], "g"),
    (["single", "--beta", "0"], "beta"),
    (["single", "--lambda-withdraw", "nan"], "lambda_withdraw"),
    (["single", "--t-max", "0"], "t_max"),
    (["single", "--step", "-1"], "step"),
    (["single", "--method", "euler", "--step", "0.01"], "step"),
    (["single", "--method", "euler", "--step", "1e-12"], "step"),
    (["single", "--m", "ten"], "--m"),
    (["single", "--mass", "3"], "--mass"),
    (["single", "--method", "rk4"], "--method"),
    (["double", "--q10", "0"], "q10"),
    (["double", "--q20", "90"], "q20"),
    (["double", "--dq10", "5", "--dq20", "5"], "dq10"),
    (["double", "--m2", "-1"], "m2"),
    (["double", "--L1", "inf"], "L1"),
    (["double", "--threshold", "0"], "threshold"),
    (["double", "--method", "rk4", "--step", "0.001"], "step"),
    (["double", "--eta-h", "-2"], "eta_h"),
    (["double", "--frobnicate"], "--frobnicate"),
    (["double", "--dq10", "x"], "--dq10"),
    (["sweep", "single", "--dq0", "-3:-1:0", "--csv", "x.csv"], "dq0"),
    (["sweep", "single", "--dq0", "-3::4", "--csv", "x.csv"], "dq0"),
    (["sweep", "single", "--dq0", "-3:-1", "--csv", "x.csv"], "dq0"),
    (["sweep", "single", "--dq0", "-1:1:3", "--csv", "x.csv"], "dq0"),
    (["sweep", "single", "--m", "0,1", "--csv", "x.csv"], "m"),
    (["sweep", "single", "--mass", "1", "--csv", "x.csv"], "--mass"),
    (["sweep", "single", "--dq0", "-1", "--csv", "x.csv", "--jobs", "0"], "jobs"),
    (["sweep", "single", "--dq0", "-1", "--csv", "x.csv", "--jobs", "two"], "--jobs"),
    (["sweep", "single", "--dq0", "-1", "--csv", "."], "csv"),
    (["sweep", "double", "--dq10", "1:2:3", "--dq20", "1", "--csv", "x.csv"], "dq10"),
    (["sweep", "double", "--rho", "nan", "--csv", "x.csv"], "rho"),
    (["sweep", "double", "--step", "1e-3", "--method", "rk4", "--csv", "x.csv"], "step"),
    (["sweep", "triple", "--csv", "x.csv"], "triple"),
    (["nonsense"], "nonsense"),
    (["single", "--dq0", "-inf"], "dq0 must be a finite"),   # not "expected one argument"
    (["single", "--t-max", "-nan"], "t_max must be a finite"),
    (["sweep", "single", "--dq0", "-inf", "--csv", "x.csv"], "dq0 must hold finite"),
    (["sweep", "single", "--dq0", "-1", "--csv", "x.csv", "--jobs", "2.5"], "[1, 64]"),
    (["single", "--m", "5e-324"], "m must be in [1e-06, 1e+06] kg"),
    (["single", "--L", "1e-300"], "L must be in [0.0001, 100] m"),
    (["double", "--m2", "5e-324"], "m2 must be in [1e-06, 1e+06] kg"),
    (["single", "--beta", "1e50"], "beta must be in [1e-12, 1e+12]"),
]


@pytest.mark.parametrize("argv,name", CLI_BAD)
def test_cli_bad_input_one_line_exit_2(tmp_path, monkeypatch, capsys, argv, name):
    monkeypatch.chdir(tmp_path)
    code = main(argv)
    captured = capsys.readouterr()
    assert code == 2
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("granlib: error: ") and name in lines[0], lines[0]
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("argv", [
    ["single", "--q0", "95"],
    ["double", "--dq10", "4", "--dq20", "4", "--json"],
    ["sweep", "double", "--q10", "10:100:4", "--csv", "x.csv"],
])
def test_cli_bad_input_in_a_subprocess(tmp_path, argv):
    proc = subprocess.run([sys.executable, "-m", "granlib", *argv], capture_output=True,
                          text=True, cwd=tmp_path, check=False)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith("granlib: error: ")


# -- bounded and honest runs ----------------------------------------------------------------

def _finite_json(result_summary):
    # the CLI prints with allow_nan=False: a NaN anywhere would be a traceback
    return json.dumps(result_summary, allow_nan=False)


def test_every_status_has_a_message():
    assert set(STATUS_MESSAGES) == {0, 1, 2, 3, 4, 5, 6, 7}
    assert {4, 6, 7} <= set(REST_MESSAGES)


def test_euler_too_coarse_reports_status_5_without_nan():
    # (z/l)^1000 overflows within a step of 1e-3 s: the Euler state becomes non-finite
    coeffs = ResistanceCoefficients(lambda_plunge=1e3, lambda_withdraw=1e3)
    model = SinglePendulum(coefficients=coeffs)
    r = simulate_single(30.0, -500.0, model, method="euler", step=1e-3)
    assert r.status == 5 and "too coarse" in r.message and r.stopping_time is None
    assert np.all(np.isfinite(r.y)) and np.all(np.isfinite(r.t))
    assert all(math.isfinite(v) for v in r.extras.values() if isinstance(v, float))
    assert r.phases[-1].end_reason in ("non-finite state", "step too coarse (unstable)")
    _, summary = run_case("single", {"dq0": -500.0, "lambda_plunge": 1e3,
                                     "lambda_withdraw": 1e3, "step": 1e-3}, method="euler")
    assert summary["status"] == 5 and summary["stopping_time"] is None
    _finite_json(summary)


#: A 1.6 m second link on a 2.3 mm first one: struck at 500 rad/s, RK4 at 1e-4 s is unstable.
UNSTABLE = dict(m1=2.6, m2=0.17, L1=0.0023, L2=1.6, d_c=0.23, rho=570.0, g=13.0)


def test_rk4_too_coarse_reports_status_5_without_nan():
    model = DoublePendulum(**UNSTABLE)
    r = simulate_double(43.0, 17.0, -500.0, -500.0, model, method="rk4", step=1e-4)
    assert r.status == 5 and r.stopping_time is None
    assert np.all(np.isfinite(r.y)) and r.t[-1] == pytest.approx(r.steps * 1e-4)
    assert all(math.isfinite(v) for v in r.extras.values() if isinstance(v, float))
    # a fine enough step is stable
    fine = simulate_double(43.0, 17.0, -500.0, -500.0, model, method="rk4", step=1e-6)
    assert fine.status == 0


def test_cli_json_of_an_unstable_run_is_valid(capsys):
    code = main(["double", "--q10", "43", "--q20", "17", "--dq10", "-500", "--dq20", "-500",
                 *(f"--{k.replace('d_c', 'dc')}={v}" for k, v in UNSTABLE.items()),
                 "--method", "rk4", "--step", "1e-4", "--json"])
    out = capsys.readouterr().out
    assert code == 0
    data = json.loads(out)
    assert data["status"] == 5 and data["stopping_time"] is None
    assert "NaN" not in out and "Infinity" not in out


@pytest.mark.parametrize("dq", [-50.0, -500.0, -1000.0])
@pytest.mark.parametrize("kind,method,step", [("single", "euler", 1e-3),
                                              ("single", "events", None),
                                              ("double", "rk4", 1e-4),
                                              ("double", "events", None)])
def test_fast_impacts_at_the_largest_steps_end_with_a_status(kind, method, step, dq):
    inputs = {"dq0": dq} if kind == "single" else {"dq10": dq, "dq20": dq}
    if step is not None:
        inputs["step"] = step
    result, summary = run_case(kind, inputs, method=method)
    assert summary["status"] in STATUS_MESSAGES
    ts = summary["stopping_time"]
    assert (ts is None) == (summary["status"] != 0)
    assert ts is None or (math.isfinite(ts) and ts > 0)
    assert np.all(np.isfinite(result.y))
    _finite_json(summary)


EXTREME_SINGLE = [dict(m=1e-6), dict(m=1e6), dict(rho=1e5), dict(L=1e-3), dict(d_c=10.0),
                  dict(m=1e-6, rho=1e5, d_c=1.0), dict(g=1e3), dict(beta=1e9)]
EXTREME_DOUBLE = [dict(m1=1e-6, m2=1e-6), dict(m1=1e6, m2=1e6), dict(rho=1e5), dict(m2=1e-6),
                  dict(L1=1e-3, L2=1e-3), dict(d_c=10.0), dict(beta=1e9)]


@pytest.mark.parametrize("extreme", EXTREME_SINGLE)
@pytest.mark.parametrize("method,step", [("events", None), ("euler", 1e-3), ("euler", 1e-5)])
def test_extreme_single_parameters_end_with_a_status(extreme, method, step):
    inputs = dict(extreme, q0=85.0, dq0=-50.0)
    if step is not None:
        inputs["step"] = step
    start = time.perf_counter()
    result, summary = run_case("single", inputs, method=method)
    assert time.perf_counter() - start < 15.0   # bounded: the evaluation budget, t_max
    assert summary["status"] in STATUS_MESSAGES
    assert (summary["stopping_time"] is None) == (summary["status"] != 0)
    assert np.all(np.isfinite(result.y))
    _finite_json(summary)


@pytest.mark.parametrize("extreme", EXTREME_DOUBLE)
@pytest.mark.parametrize("method,step", [("events", None), ("rk4", 1e-4)])
def test_extreme_double_parameters_end_with_a_status(extreme, method, step):
    inputs = dict(extreme, q10=89.0, q20=89.0, dq10=-50.0, dq20=-50.0)
    if step is not None:
        inputs["step"] = step
    start = time.perf_counter()
    result, summary = run_case("double", inputs, method=method)
    assert time.perf_counter() - start < 15.0
    assert summary["status"] in STATUS_MESSAGES
    assert (summary["stopping_time"] is None) == (summary["status"] != 0)
    assert np.all(np.isfinite(result.y))
    _finite_json(summary)


def test_stiff_events_run_hits_the_evaluation_budget():
    # beta 1e12 near the horizontal: the adaptive solver would crawl for tens of seconds
    model = SinglePendulum(coefficients=ResistanceCoefficients(beta=1e12))
    start = time.perf_counter()
    r = simulate_single(89.9, -50.0, model)
    assert time.perf_counter() - start < 15.0
    assert r.status == 4 and r.stopping_time is None
    assert r.phases[-1].end_reason == "step limit"


def test_events_solver_failure_is_a_status():
    # the withdrawing exponent at the top of its range: on the fast impact the withdrawing
    # bound (z/l)^1000 overflows at a switch, so no regime can be chosen -- status 6, not a
    # traceback, for the double pendulum and for the same chain of two links
    from dataclasses import replace

    from granlib.models.chain import Chain, simulate_chain
    from granlib.params import ResistanceCoefficients

    coefficients = replace(ResistanceCoefficients(), lambda_withdraw=1e3)
    r = simulate_double(75.0, 45.0, -5.0, -5.0, DoublePendulum(coefficients=coefficients))
    assert r.status == 6 and r.stopping_time is None
    assert r.phases[-1].end_reason == "solver failure"
    assert np.all(np.isfinite(r.y))
    chain = simulate_chain((75.0, 45.0), (-5.0, -5.0), Chain(coefficients=coefficients))
    assert chain.status == 6 and abs(chain.phases[-1].end - r.phases[-1].end) < 1e-12
    _, summary = run_case("double", {"lambda_withdraw": 1e3})
    assert summary["status"] == 6
    _finite_json(summary)


# -- byte-identical re-runs -------------------------------------------------------------------

@pytest.mark.parametrize("argv", [
    ["single", "--dq0", "-1.5", "--json"],
    ["single", "--dq0", "-3", "--method", "euler", "--step", "1e-4", "--json"],
    ["double", "--dq10", "-3", "--dq20", "-3", "--json"],
    ["double", "--method", "rk4", "--step", "1e-5", "--json"],
])
def test_json_is_byte_identical_across_processes(argv):
    runs = [subprocess.run([sys.executable, "-m", "granlib", *argv], capture_output=True,
                           check=True).stdout for _ in range(2)]
    assert runs[0] == runs[1] and runs[0].startswith(b"{")


@pytest.mark.parametrize("kind,axes", [
    ("single", ["--dq0", "-3:-0.5:6", "--q0", "25,35"]),
    ("double", ["--dq10", "-5,-3", "--dq20", "-5:-3:3"]),
])
def test_sweep_csv_is_byte_identical_across_jobs(tmp_path, kind, axes):
    files = []
    for jobs in ("1", "2"):
        out = tmp_path / f"{kind}-{jobs}.csv"
        subprocess.run([sys.executable, "-m", "granlib", "sweep", kind, *axes, "--csv",
                        str(out), "--jobs", jobs], capture_output=True, check=True)
        files.append(out.read_bytes())
    assert files[0] == files[1]
    assert files[0].count(b"\n") == (13 if kind == "single" else 7)  # header + cases


# -- in-range extremes end with a status (issue 10 §4) ---------------------------------------

@pytest.mark.parametrize("kind,name,method,step", [
    ("single", "m", "events", None), ("single", "L", "events", None),
    ("single", "m", "euler", 1e-3), ("single", "L", "euler", 1e-3),
    ("double", "m2", "events", None), ("double", "m2", "rk4", 1e-4),
    ("double", "L1", "rk4", 1e-4),
])
def test_the_lowest_allowed_values_end_with_a_status(kind, name, method, step):
    from granlib.params import PHYSICAL_RANGE

    inputs = {name: PHYSICAL_RANGE[name][0], "t_max": 0.2}
    if step is not None:
        inputs["step"] = step
    result, summary = run_case(kind, inputs, method=method)
    assert summary["status"] in STATUS_MESSAGES
    assert np.all(np.isfinite(result.y))
    _finite_json(summary)


def test_the_largest_allowed_drag_ends_with_a_status():
    _, summary = run_case("single", {"beta": 1e12, "t_max": 0.05})
    assert summary["status"] in STATUS_MESSAGES
    _finite_json(summary)


# -- notebooks accept what the library accepts (issue 9 §2) ----------------------------------

DOUBLE_NOTEBOOK = dict(q10_deg=75.0, q20_deg=45.0, impact_velocities=[[-5.0, -5.0]], m1=1.0,
                       m2=1.0, L1=0.3, L2=0.5, d_c=0.0254, rho=2460.0, g=9.8, method="events",
                       step=1e-6, t_max=1.0)


def test_the_notebook_methods_are_the_librarys(monkeypatch):
    import granlib.models.double

    assert validate_model_chapter("double", DOUBLE_NOTEBOOK | {"method": "heun"})
    # one list of methods: a method added to the model is a method of the notebook
    double = granlib.models.double
    monkeypatch.setattr(double, "METHODS", double.METHODS + ("fancy",))
    monkeypatch.setattr(chapter_params, "_CACHE", {})  # the schema, built again, reads it
    assert validate_model_chapter("double", DOUBLE_NOTEBOOK | {"method": "fancy"})


def test_a_notebook_parameter_is_checked_by_the_library(monkeypatch):
    import functools

    import granlib.models.single

    calls = []
    real = granlib.models.single.check_arguments

    @functools.wraps(real)
    def spy(*args, **kwargs):
        calls.append(kwargs)
        return real(*args, **kwargs)

    monkeypatch.setattr(granlib.models.single, "check_arguments", spy)
    validate_model_chapter("single", dict(q0_deg=30.0, impact_velocities=[-3.0, -1.0],
                                                m=10.0, L=0.5, d_c=0.0254, rho=2460.0, g=9.8,
                                                method="euler", step=2e-5, t_max=0.7))
    assert [c["dq0"] for c in calls] == [-3.0, -1.0]
    assert all(c["method"] == "euler" and c["step"] == 2e-5 and c["t_max"] == 0.7
               for c in calls)


def test_until_rest_json_says_how_a_run_that_left_the_bed_ended(capsys):
    assert main(["single", "--dq0", "-4", "--until-rest", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == 2 and data["rest_time"] is None
    assert data["final_status"] == REST_MESSAGES[2] and "rest_q_deg" in data


def test_a_nan_met_by_an_event_root_finder_is_a_solver_failure():
    # a drag of 1e50 kg/m^3 (beyond the accepted range, forced past the record's check)
    # overflows the force: solve_ivp's event location (brentq) raises ValueError on the NaN,
    # which the guarded call turns into status 6 instead of a traceback
    coeffs = ResistanceCoefficients()
    object.__setattr__(coeffs, "beta", 1e50)
    r = simulate_single(30.0, -3.0, SinglePendulum(coefficients=coeffs))
    assert r.status == 6 and r.stopping_time is None
