"""One simulation case from flat inputs (the command line's flag names) to a flat summary.

The command line, the sweeps and their CSV files all go through :func:`run_case`, so a row of
a sweep is exactly the ``--json`` output of the same command.
"""

from __future__ import annotations

from dataclasses import fields

from .params import (
    DoublePendulum,
    ParameterError,
    ResistanceCoefficients,
    SinglePendulum,
    check_flag,
    check_number,
    check_positive,
)

__all__ = ["INPUTS", "COEFFICIENTS", "METHODS", "defaults", "run_case", "validate_case",
           "check_inputs", "summary_keys", "model_version", "is_fixed_step", "case_summary"]

#: Coefficient inputs: name (also the record field) -> help.
COEFFICIENTS = {
    "beta": "drag coefficient beta of Eq. (1)-(2) (kg/m^3)",
    "eta_h": "horizontal static coefficient eta_h of Eq. (3)",
    "eta_v_plunge": "eta_v of Eq. (4) while plunging",
    "lambda_plunge": "lambda of Eq. (4) while plunging",
    "eta_v_withdraw": "eta_v of Eq. (4) while withdrawing",
    "lambda_withdraw": "lambda of Eq. (4) while withdrawing",
}

#: Per model: input name -> (default, help).  Names are the flags without dashes (``d_c`` is
#: ``--dc``, ``t_max`` is ``--t-max``).
INPUTS = {
    "single": {
        "q0": (30.0, "impact angle (deg)"),
        "dq0": (-3.0, "impact angular velocity (rad/s)"),
        "m": (SinglePendulum.m, "mass (kg)"),
        "L": (SinglePendulum.L, "length (m)"),
        "d_c": (SinglePendulum.d_c, "diameter (m)"),
        "rho": (SinglePendulum.rho, "bed density (kg/m^3)"),
        "g": (SinglePendulum.g, "gravity (m/s^2)"),
        "step": (2e-5, "fixed step of the euler method (s)"),
        "t_max": (2.0, "time limit (s)"),
    },
    "double": {
        "q10": (75.0, "impact angle of link 1 (deg)"),
        "q20": (45.0, "impact angle of link 2 (deg)"),
        "dq10": (-5.0, "impact angular velocity of link 1 (rad/s)"),
        "dq20": (-5.0, "impact angular velocity of link 2 (rad/s)"),
        "m1": (DoublePendulum.m1, "mass of link 1 (kg)"),
        "m2": (DoublePendulum.m2, "mass of link 2 (kg)"),
        "L1": (DoublePendulum.L1, "length of link 1 (m)"),
        "L2": (DoublePendulum.L2, "length of link 2 (m)"),
        "d_c": (DoublePendulum.d_c, "diameter of link 2 (m)"),
        "rho": (DoublePendulum.rho, "bed density (kg/m^3)"),
        "g": (DoublePendulum.g, "gravity (m/s^2)"),
        "step": (1e-6, "fixed step of the rk4 and heun methods (s)"),
        "t_max": (1.0, "time limit (s)"),
        "threshold": (2e-3, "stop when |q1'| and |q2'| are below this (rad/s)"),
    },
}
_C = ResistanceCoefficients()
for _kind in INPUTS:
    INPUTS[_kind].update({n: (getattr(_C, n), h) for n, h in COEFFICIENTS.items()})


def _methods():
    # the models' own lists: a method added to a model is at once a method of the command line,
    # the sweeps and the notebooks
    from .double import METHODS as double_methods
    from .single import METHODS as single_methods

    return {"single": tuple(single_methods), "double": tuple(double_methods)}


#: Per model: the methods of ``granlib.single.METHODS`` / ``granlib.double.METHODS``.
METHODS = _methods()


def is_fixed_step(method: str) -> bool:
    """Whether ``method`` is a fixed-step method (one that uses the ``step`` input): every
    method but the event-driven ``events``."""
    return method != "events"


#: The keys of a summary, in order, per model; :func:`summary_keys` picks those of a method.
_SUMMARY_KEYS = {
    "single": ("model", "method", "status", "message", "stopping_time", "steps", "phases",
               "q_min_deg", "q_max_deg", "dq_min", "dq_max", "z_tip_max", "stop_kind"),
    "double": ("model", "method", "status", "message", "stopping_time", "steps", "regimes",
               "q1_min_deg", "q1_max_deg", "q2_min_deg", "q2_max_deg", "dq1_min", "dq1_max",
               "dq2_min", "dq2_max", "z_tip_max"),
}
_DOUBLE_EVENTS_KEYS = ("switches", "stop_kind")
_DOUBLE_FIXED_KEYS = ("sign_flips_x", "sign_flips_z")
_REST_KEYS = {"single": ("rest_time", "rest_q_deg", "final_status"),
              "double": ("rest_time", "rest_q1_deg", "rest_q2_deg", "final_status")}


def summary_keys(kind: str, method: str, until_rest: bool) -> tuple:
    """The keys every summary of ``run_case(kind, ..., method, until_rest)`` has, in order
    (a value is None when it does not apply, e.g. ``stop_kind`` without a stopping time), so
    that every row of a sweep has the same columns whatever its outcome."""
    keys = _SUMMARY_KEYS[kind]
    if kind == "double":
        keys += _DOUBLE_FIXED_KEYS if is_fixed_step(method) else _DOUBLE_EVENTS_KEYS
    if until_rest:
        keys += _REST_KEYS[kind]
    return keys


#: The modules whose code decides a case's result (see :func:`model_version`).
_MODEL_MODULES = ("_generated", "forces", "kernels", "integrators", "single", "double",
                  "params", "cases")
_MODEL_VERSION = []


def model_version() -> str:
    """granlib's version and a digest of the source of the modules that compute a case.

    A sweep's CSV records it in every row, and ``--resume`` reuses a row only when it matches:
    any change in the numerics (a fix, a new summary key) invalidates the rows computed before.
    """
    if not _MODEL_VERSION:
        import hashlib
        from pathlib import Path

        from . import __version__

        digest = hashlib.sha256()
        folder = Path(__file__).resolve().parent
        for name in _MODEL_MODULES:
            digest.update(name.encode() + b"\0" + (folder / f"{name}.py").read_bytes())
        _MODEL_VERSION.append(f"{__version__}+{digest.hexdigest()[:12]}")
    return _MODEL_VERSION[0]


def flag(name: str) -> str:
    """The command-line flag of an input name."""
    return {"d_c": "--dc"}.get(name, "--" + name.replace("_", "-"))


def defaults(kind: str) -> dict:
    return {n: d for n, (d, _) in INPUTS[kind].items()}


def check_inputs(kind: str, inputs: dict) -> None:
    """Raise if ``inputs`` holds a name that is not an input of the ``kind`` pendulum."""
    for name in ("method", "until_rest"):
        if name in inputs:
            raise ParameterError(f"{name} is an argument of its own, not an input (got "
                                 f"{name}={inputs[name]!r} in the inputs)")
    unknown = sorted(set(inputs) - set(INPUTS[kind]), key=str)
    if unknown:
        raise ParameterError(f"unknown parameter {unknown[0]!r} for the {kind} pendulum")


def _model(kind, v):
    coeffs = ResistanceCoefficients(**{n: v[n] for n in COEFFICIENTS})
    record = SinglePendulum if kind == "single" else DoublePendulum
    names = [f.name for f in fields(record) if f.name not in ("coefficients", "resistance")]
    return record(**{n: v[n] for n in names}, coefficients=coeffs)


def _num(x):
    return None if x is None else float(x)


def validate_case(kind: str, inputs: dict, method: str = "events", until_rest: bool = False):
    """Check one case's inputs without simulating.

    Raises :class:`~granlib.params.ParameterError` naming the first bad input and its range.
    """
    if not isinstance(kind, str) or kind not in INPUTS:
        raise ParameterError(f"model must be 'single' or 'double' (got {kind!r})")
    if not isinstance(inputs, dict):
        raise ParameterError(f"inputs must be a dict of parameter name -> number (got "
                             f"{inputs!r})")
    check_inputs(kind, inputs)
    if not isinstance(method, str) or method not in METHODS[kind]:
        raise ParameterError(f"method must be one of {METHODS[kind]} (got {method!r})")
    check_flag("until_rest", until_rest)
    for name in INPUTS[kind]:
        if name in inputs:
            # a wrong type or a non-finite value, even of an input this method ignores
            check_number(name, inputs[name])
    v = defaults(kind) | dict(inputs)
    # the step is ignored by the events method, but a non-positive one is still a mistake
    check_positive("step", v["step"])
    model = _model(kind, v)
    if kind == "single":
        from .single import check_arguments

        check_arguments(v["q0"], v["dq0"], model, method, v["step"], v["t_max"], until_rest,
                        200)
    else:
        from .double import check_arguments

        check_arguments(v["q10"], v["q20"], v["dq10"], v["dq20"], model, method, v["step"],
                        v["t_max"], v["threshold"])
    return v, model


def run_case(kind: str, inputs: dict, method: str = "events", until_rest: bool = False):
    """Run one case; return ``(result, summary)`` with ``summary`` the ``--json`` object.

    ``inputs`` maps input names (see :data:`INPUTS`) to values; missing ones take the defaults.
    """
    v, model = validate_case(kind, inputs, method, until_rest)
    if kind == "single":
        from .single import simulate_single

        result = simulate_single(v["q0"], v["dq0"], model, method=method, step=v["step"],
                                 t_max=v["t_max"], until_rest=until_rest)
        regimes_key = "phases"
    else:
        from .double import simulate_double

        result = simulate_double(v["q10"], v["q20"], v["dq10"], v["dq20"], model,
                                 method=method, step=v["step"], t_max=v["t_max"],
                                 threshold=v["threshold"], until_rest=until_rest)
        regimes_key = "regimes"
    raw = {"model": kind, "method": result.method, "status": result.status,
           "message": result.message, "stopping_time": _num(result.stopping_time),
           "steps": int(result.steps),
           regimes_key: [ph.to_dict() for ph in result.phases]}
    raw.update({k: (_num(val) if isinstance(val, float) else val)
                for k, val in result.extras.items()})
    if until_rest and raw.get("final_status") is None:
        # the run ended before the stopping time (e.g. the tip left the bed): it never came to
        # rest, and says why, as the double pendulum does
        from .integrators import REST_MESSAGES

        raw["final_status"] = REST_MESSAGES.get(result.status, result.message)
    keys = summary_keys(kind, method, until_rest)
    summary = {k: raw.get(k) for k in keys}
    summary.update({k: val for k, val in raw.items() if k not in summary})
    used = dict(v)
    if not is_fixed_step(method):
        used["step"] = None
    summary["parameters"] = {**used, "method": method, "until_rest": until_rest}
    return result, summary


def case_summary(job):
    """``run_case(*job)``'s summary alone (picklable: what a worker process sends back)."""
    kind, inputs, method, until_rest = job
    return run_case(kind, inputs, method=method, until_rest=until_rest)[1]
