"""One simulation case from flat inputs (the command line's flag names) to a flat summary.

The command line's ``single``, ``double`` and pinned ``chain`` runs, the sweeps and their CSV
files and the uncertainty studies all go through :func:`run_case`, so a row of a sweep is
exactly the ``--json`` output of the same command.  This module holds what they share:

* the inputs, their defaults and their checks: :data:`INPUTS` and :data:`COEFFICIENTS` of the
  two pendulums, :data:`CHAIN_INPUTS` and :data:`CHAIN_LISTS` of the chain, made whole by
  :func:`resolve_chain`, and :data:`LAW_INPUTS` of the distributed law (:func:`resolve_law`;
  a pendulum runs under it as a chain, :func:`pendulum_as_chain`); :func:`validate_case`;
* the run and its summary (:func:`run_case`, :func:`case_summary`, :func:`summary_keys`) and
  the version of the model code every summary is computed by (:func:`model_version`);
* the cost of a case (:func:`estimate_seconds`, :func:`case_seconds`), and
  :func:`compile_kernels`, one short run of every model and method (``make compiled``).

A chain's base is an argument of :func:`validate_case` and :func:`run_case` (``base="free"``,
``v0``: Marghitu & Lee's free link, ``chain --base free``), not an input: sweeps and
uncertainty studies run pinned chains only.
"""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np

from ..params import (
    PHYSICAL_RANGE,
    DoublePendulum,
    ParameterError,
    ResistanceCoefficients,
    SinglePendulum,
    check_angle_deg,
    check_count,
    check_flag,
    check_number,
    check_positive,
    check_range,
    check_sequence,
)

__all__ = ["INPUTS", "COEFFICIENTS", "METHODS", "defaults", "run_case", "validate_case",
           "check_inputs", "summary_keys", "model_version", "is_fixed_step", "case_summary",
           "CHAIN_INPUTS", "CHAIN_LISTS", "CHAIN_MAX_LINKS", "chain_defaults", "resolve_chain",
           "chain_cells", "chain_input_names", "chain_entry_names", "CHAIN_DEFAULTS_TEXT",
           "estimate_seconds", "case_seconds", "WARM_CASES", "compile_kernels", "LAW_INPUTS",
           "LAWS", "CALIBRATIONS", "resolve_law", "pendulum_as_chain"]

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
    from ..models.double import METHODS as double_methods
    from ..models.single import METHODS as single_methods

    return {"single": tuple(single_methods), "double": tuple(double_methods)}


#: Per model: the methods of ``granlib.models.single.METHODS`` / ``granlib.models.double.METHODS``.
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
    "chain": ("model", "method", "status", "message", "stopping_time", "steps", "regimes",
              "n_links", "q_min_deg", "q_max_deg", "dq_min", "dq_max", "z_tip_max",
              "joint_in_bed", "stop_kind"),
}
_DOUBLE_EVENTS_KEYS = ("switches", "stop_kind")
_DOUBLE_FIXED_KEYS = ("sign_flips_x", "sign_flips_z")
_CHAIN_EVENTS_KEYS = ("switches", "tip_rest_time", "tip_held_to_end", "residual_energy")
_REST_KEYS = {"single": ("rest_time", "rest_q_deg", "final_status"),
              "double": ("rest_time", "rest_q1_deg", "rest_q2_deg", "final_status"),
              "chain": ("rest_time", "final_status")}


def summary_keys(kind: str, method: str, until_rest: bool) -> tuple:
    """The keys every summary of ``run_case(kind, ..., method, until_rest)`` has, in order
    (a value is None when it does not apply, e.g. ``stop_kind`` without a stopping time), so
    that every row of a sweep has the same columns whatever its outcome."""
    keys = _SUMMARY_KEYS[kind]
    if kind == "double":
        keys += _DOUBLE_FIXED_KEYS if is_fixed_step(method) else _DOUBLE_EVENTS_KEYS
    if kind == "chain" and not is_fixed_step(method):
        keys += _CHAIN_EVENTS_KEYS
    if until_rest:
        keys += _REST_KEYS[kind]
    return keys


#: The modules whose code decides a case's result (see :func:`model_version`): these and every
#: granlib module they import, found from their source (:func:`granlib.reached_modules`), so
#: that a module the engine gains, in any subpackage, counts at once.
_MODEL_ROOTS = ("models.single", "models.double", "models.chain", "studies.cases")
_MODEL_VERSION = []


def model_version() -> str:
    """granlib's version and a digest of the source of the modules that compute a case.

    A sweep's CSV records it in every row, and ``--resume`` reuses a row only when it matches:
    any change in the numerics (a fix, a new summary key) invalidates the rows computed before.
    """
    if not _MODEL_VERSION:
        import hashlib
        from pathlib import Path

        from .. import __version__, reached_modules

        digest = hashlib.sha256()
        folder = Path(__file__).resolve().parents[1]  # the package folder
        for relative in reached_modules(_MODEL_ROOTS, folder):
            digest.update(relative.encode() + b"\0" + (folder / relative).read_bytes())
        _MODEL_VERSION.append(f"{__version__}+{digest.hexdigest()[:12]}")
    return _MODEL_VERSION[0]


def flag(name: str) -> str:
    """The command-line flag of an input name."""
    return {"d_c": "--dc"}.get(name, "--" + name.replace("_", "-"))


def defaults(kind: str) -> dict:
    """The default of every input of the ``kind`` pendulum (``"single"`` or ``"double"``): the
    paper's values, by input name (SI units, angles in degrees)."""
    return {n: d for n, (d, _) in INPUTS[kind].items()}


def check_inputs(kind: str, inputs: dict) -> None:
    """Raise if ``inputs`` holds a name that is not an input of the ``kind`` pendulum."""
    for name in ("method", "until_rest"):
        if name in inputs:
            raise ParameterError(f"{name} is an argument of its own, not an input (got "
                                 f"{name}={inputs[name]!r} in the inputs)")
    if kind == "chain":
        known = {*CHAIN_INPUTS, *CHAIN_LISTS, *chain_entry_names()}
        unknown = sorted(set(inputs) - known, key=str)
        if unknown:
            raise ParameterError(f"unknown parameter {unknown[0]!r} for the chain")
        return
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


def _check_pendulum_inputs(kind, inputs):
    """The model's name and its inputs' names and types (single or double pendulum)."""
    if not isinstance(kind, str) or kind not in INPUTS:
        raise ParameterError(f"model must be 'single' or 'double' (got {kind!r})")
    if not isinstance(inputs, dict):
        raise ParameterError(f"inputs must be a dict of parameter name -> number (got "
                             f"{inputs!r})")
    check_inputs(kind, inputs)


def validate_case(kind: str, inputs: dict, method: str = "events", until_rest: bool = False,
                  law: dict | None = None, base: str = "pinned", v0=None):
    """Check one case's inputs without simulating.

    Raises :class:`~granlib.params.ParameterError` naming the first bad input and its range.
    For ``kind="chain"`` the inputs returned are :func:`resolve_chain`'s and the model is a
    :class:`granlib.models.chain.Chain`; ``law`` is :func:`resolve_law`'s input (a pendulum
    under the distributed law is checked as the chain of its links, :func:`pendulum_as_chain`);
    ``base`` and ``v0`` (the chain's only) are :func:`granlib.models.chain.check_base`'s: a
    free base's angles and rates are checked by the engine's ranges (a free link may strike
    vertically), its rates default to 0 and ``n`` to the length of the angles given.
    """
    if kind == "chain":
        return _validate_chain(inputs, method, until_rest, law, base, v0)[:2]
    _pinned_only(base, v0)
    if _distributed(law):
        return _validate_chain(pendulum_as_chain(kind, inputs), method, until_rest, law)[:2]
    if law is not None:
        resolve_law(law, None)  # the point law: refuses a parameter of the distributed one
    _check_pendulum_inputs(kind, inputs)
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
        from ..models.single import check_arguments

        check_arguments(v["q0"], v["dq0"], model, method, v["step"], v["t_max"], until_rest,
                        200)
    else:
        from ..models.double import check_arguments

        check_arguments(v["q10"], v["q20"], v["dq10"], v["dq20"], model, method, v["step"],
                        v["t_max"], v["threshold"])
    return v, model


def run_case(kind: str, inputs: dict, method: str = "events", until_rest: bool = False,
             law: dict | None = None, base: str = "pinned", v0=None):
    """Run one case; return ``(result, summary)`` with ``summary`` the ``--json`` object.

    ``inputs`` maps input names (see :data:`INPUTS`) to values; missing ones take the defaults.
    ``kind="chain"``: the inputs of :data:`CHAIN_INPUTS`, :data:`CHAIN_LISTS` and the per-link
    entries (:func:`resolve_chain`), and its ``base`` and ``v0`` (:func:`validate_case`; a free
    base's summary also holds ``base``, and its parameters ``base`` and ``v0``).

    Examples
    --------
    >>> from granlib.studies.cases import run_case
    >>> result, summary = run_case("single", {"dq0": -3.0})
    >>> print(summary["method"], summary["status"], f"{summary['stopping_time']:.6f}")
    events 0 0.430262
    """
    if kind == "chain":
        return _run_chain(inputs, method, until_rest, law, base, v0)
    _pinned_only(base, v0)
    if _distributed(law):
        # the distributed law runs on the chain's engine: the pendulum as a chain of its links
        return _run_chain(pendulum_as_chain(kind, inputs), method, until_rest, law)
    v, model = validate_case(kind, inputs, method, until_rest, law)
    if kind == "single":
        from ..models.single import simulate_single

        result = simulate_single(v["q0"], v["dq0"], model, method=method, step=v["step"],
                                 t_max=v["t_max"], until_rest=until_rest)
        regimes_key = "phases"
    else:
        from ..models.double import simulate_double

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
        from ..solvers.integrators import REST_MESSAGES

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
    """``run_case(*job)``'s summary alone (picklable: what a worker process sends back);
    ``job`` is ``(kind, inputs, method, until_rest)``, or with a fifth item, the law, and a
    sixth and seventh, the chain's base and v0."""
    kind, inputs, method, until_rest, *more = job
    law, base, v0 = [*more, *(None, "pinned", None)[len(more):]]
    return run_case(kind, inputs, method=method, until_rest=until_rest, law=law, base=base,
                    v0=v0)[1]


# -- the chain of n links (granlib.models.chain)
# -----------------------------------------------------
#
# A chain case is flat too: the scalars of CHAIN_INPUTS, the per-link lists of CHAIN_LISTS
# (sequences of n numbers) and per-link entries "q0_2", "L_3", ... (link 2's impact angle,
# link 3's length), which set one entry of their list.  Missing lists take the defaults of
# chain_defaults(n); n is given, or the length of the lists given, or 2.

#: Most links of a chain (:data:`granlib.symbolic.codegen.MAX_LINKS`, not imported: sympy is slow).
CHAIN_MAX_LINKS = 6

#: The chain's methods (:data:`granlib.models.chain.ALL_METHODS`, not imported here for speed).
METHODS["chain"] = ("events", "euler", "heun", "rk4")

#: The chain's per-link inputs: name -> help (one value per link, links 1 ... n from the pivot).
CHAIN_LISTS = {
    "q0": "impact angles from the vertical (deg), each in (0, 90)",
    "dq0": "impact angular velocities (rad/s), each in [-1000, 1000]",
    "m": "masses (kg), each in [{:g}, {:g}]".format(*PHYSICAL_RANGE["m"]),
    "L": "lengths (m), each in [{:g}, {:g}]".format(*PHYSICAL_RANGE["L"]),
}

#: The chain's scalar inputs: name -> (default, help); ``n`` defaults to the lists' length.
CHAIN_INPUTS = {
    "n": (None, f"number of links, an integer in [1, {CHAIN_MAX_LINKS}] (default: the length "
                f"of the lists given, else 2)"),
    "d_c": (INPUTS["double"]["d_c"][0], "diameter of the last link (m)"),
    "rho": (INPUTS["double"]["rho"][0], "bed density (kg/m^3)"),
    "g": (INPUTS["double"]["g"][0], "gravity (m/s^2)"),
    "step": (1e-6, "fixed step of the euler, heun and rk4 methods (s)"),
    "t_max": (1.0, "time limit (s)"),
    "threshold": (2e-3, "stop when every |q_i'| is below this (rad/s; two links or more)"),
}
CHAIN_INPUTS.update({n: (getattr(_C, n), h) for n, h in COEFFICIENTS.items()})

#: What the defaults of the lists are (the command line's --help says it in these words).
CHAIN_DEFAULTS_TEXT = (
    "Omitted lists: --m and --L the paper's double pendulum for n = 2 (1, 1 kg; 0.3, 0.5 m), "
    "otherwise n equal links of total mass 2 kg and total length 0.8 m (the double "
    "pendulum's totals); --q0 n angles evenly spaced from 75 to 45 deg (60 for one link; "
    "75, 45 for two, the paper's); --dq0 -5 rad/s for every link.")


def chain_entry_names() -> list[str]:
    """Every per-link entry input: ``q0_1`` ... ``L_6``."""
    return [f"{name}_{i}" for name in CHAIN_LISTS for i in range(1, CHAIN_MAX_LINKS + 1)]


def chain_defaults(n: int) -> dict:
    """The lists of an n-link chain when they are not given (see :data:`CHAIN_DEFAULTS_TEXT`)."""
    n = check_count("n", n, 1, CHAIN_MAX_LINKS)
    if n == 2:
        m, L = (1.0, 1.0), (0.3, 0.5)
    else:
        m, L = (2.0 / n,) * n, (0.8 / n,) * n
    q0 = (60.0,) if n == 1 else tuple(75.0 - 30.0 * i / (n - 1) for i in range(n))
    return {"q0": q0, "dq0": (-5.0,) * n, "m": m, "L": L}


def _check_links(value):
    """``n`` as an int in [1, CHAIN_MAX_LINKS] (an integral float such as 3.0 is accepted)."""
    allowed = f"n must be an integer in [1, {CHAIN_MAX_LINKS}]"
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f"{allowed} (got {value!r})")
    if not (math.isfinite(value) and value == int(value) and 1 <= value <= CHAIN_MAX_LINKS):
        raise ParameterError(f"{allowed} (got {value!r})")
    return int(value)


def _check_list(name, value):
    """A per-link list as a tuple of 1 ... CHAIN_MAX_LINKS finite floats."""
    allowed = f"{name} must be a list of 1 to {CHAIN_MAX_LINKS} numbers, one per link"
    value = check_sequence(name, value, allowed + ", in order from the pivot")
    if not 1 <= len(value) <= CHAIN_MAX_LINKS:
        raise ParameterError(f"{allowed} (got {len(value)} numbers)")
    return tuple(check_number(f"{name}_{i}", v) for i, v in enumerate(value, start=1))


def _check_entry(name, value):
    """One link's value, with the range the engine checks, named ``q0_2`` (link 2, from 1)."""
    base = name.rsplit("_", 1)[0]
    if base == "q0":
        return check_angle_deg(name, value)
    if base == "dq0":
        value = check_number(name, value)
        if abs(value) > 1000.0:
            raise ParameterError(f"{name} must be in [-1000, 1000] rad/s (got {value!r})")
        return value
    lower, upper = PHYSICAL_RANGE[base]
    return check_range(name, value, lower, upper, "kg" if base == "m" else "m")


def _chain_links(inputs):
    """n from the inputs: ``n``, else the length of the first list given, else 2."""
    if inputs.get("n") is not None:
        return _check_links(inputs["n"])
    for name in CHAIN_LISTS:
        if inputs.get(name) is not None:
            return len(_check_list(name, inputs[name]))
    return 2


def resolve_chain(inputs: dict) -> dict:
    """A chain case's inputs made whole: ``n`` (int), the four lists (tuples of n numbers,
    entries applied, each in its range) and every scalar (defaults filled in).

    Raises :class:`~granlib.params.ParameterError` naming the first bad input: a list of the
    wrong length, an entry of a link the chain does not have, a value out of its range.
    """
    check_inputs("chain", inputs)
    for name in CHAIN_INPUTS:
        if name != "n" and inputs.get(name) is not None:
            check_number(name, inputs[name])
    n = _chain_links(inputs)
    lists = chain_defaults(n)
    for name in CHAIN_LISTS:
        if inputs.get(name) is not None:
            given = _check_list(name, inputs[name])
            if len(given) != n:
                raise ParameterError(f"{name} must hold one value per link, n = {n} (got "
                                     f"{len(given)}: {', '.join(f'{v:g}' for v in given)})")
            lists[name] = given
    for entry in chain_entry_names():
        if inputs.get(entry) is not None:
            name, link = entry.rsplit("_", 1)
            value = check_number(entry, inputs[entry])
            if int(link) > n:
                raise ParameterError(f"{entry} sets link {link}, but the chain has n = {n} "
                                     f"links ({entry} must name a link in [1, {n}])")
            lists[name] = lists[name][:int(link) - 1] + (value,) + lists[name][int(link):]
    for name, values in lists.items():
        lists[name] = tuple(_check_entry(f"{name}_{i}", v) for i, v in enumerate(values, 1))
    v = {"n": n, **lists}
    v.update({k: (d if inputs.get(k) is None else float(inputs[k]))
              for k, (d, _) in CHAIN_INPUTS.items() if k != "n"})
    return v


def chain_cells(inputs: dict) -> dict:
    """Input name (``n``, ``q0_1`` ... ``L_6``, the scalars) -> value or None: what a sweep's
    row shows of a chain case, the case made whole when it is valid, as given otherwise
    (never raises)."""
    try:
        v = resolve_chain(inputs)
    except ParameterError:
        v = None
    if v is None:  # an invalid combination: what was given, the defaults where they apply
        v = {k: inputs.get(k, d) for k, (d, _) in CHAIN_INPUTS.items()}
        try:
            n = _chain_links(inputs)
            defaults_ = chain_defaults(n)
        except ParameterError:
            n, defaults_ = inputs.get("n"), {}
        v["n"] = n
        for name in CHAIN_LISTS:
            given = inputs.get(name)
            values = list(given if given is not None else defaults_.get(name, ()))
            for i in range(1, CHAIN_MAX_LINKS + 1):
                if inputs.get(f"{name}_{i}") is not None and i <= len(values):
                    values[i - 1] = inputs[f"{name}_{i}"]
                elif inputs.get(f"{name}_{i}") is not None and i == len(values) + 1:
                    values.append(inputs[f"{name}_{i}"])
            v[name] = tuple(values)
    cells = {"n": v["n"]}
    for name in CHAIN_LISTS:
        values = tuple(v[name])[:CHAIN_MAX_LINKS]
        for i in range(1, CHAIN_MAX_LINKS + 1):
            cells[f"{name}_{i}"] = values[i - 1] if i <= len(values) else None
    cells.update({k: v[k] for k in CHAIN_INPUTS if k != "n"})
    return cells


def chain_input_names() -> list[str]:
    """The chain's inputs as a sweep's columns hold them: n, q0_1 ... L_6, the scalars."""
    return ["n", *chain_entry_names(), *(k for k in CHAIN_INPUTS if k != "n")]


#: The distributed law's inputs (``law={"law": "rft", ...}``, ``--law rft``): name ->
#: (default, help).  ``zeta`` and ``rft_lambda`` left out take the book's calibration
#: (:func:`granlib.models.rft.calibrate`) for the chain's last link and bed.
LAW_INPUTS = {
    "zeta": (None, "scale factor of the medium's RFT stresses (1: Li et al.'s generic medium; "
                   "default: by the --calibration rule)"),
    "rft_lambda": (None, "inertial coefficient of dynamic RFT (default: calibrated, beta/rho)"),
    "rft_nodes": (16, "Gauss-Legendre nodes over the immersed length, an integer in [1, 64]"),
    "calibration_depth": (0.05, "depth (m) at which the 'plunge' calibration makes RFT's "
                                "static work on a vertical plunge equal to Eq. (4)'s"),
}

#: The calibration rules of zeta when it is not given (:data:`granlib.models.rft.CALIBRATIONS`,
#: not imported here for speed: the command line reads this list before any numba import).
CALIBRATIONS = ("sideways", "plunge")

#: The resistance laws: the paper's point force at E, and distributed RFT.
LAWS = ("point", "rft")


def _distributed(law) -> bool:
    return isinstance(law, dict) and law.get("law", "point") != "point"


#: How the single and double pendulum's inputs name the links' lists of a chain.
_LINK_INPUTS = {"single": {"q0": ("q0",), "dq0": ("dq0",), "m": ("m",), "L": ("L",)},
                "double": {"q0": ("q10", "q20"), "dq0": ("dq10", "dq20"), "m": ("m1", "m2"),
                           "L": ("L1", "L2")}}


def pendulum_as_chain(kind: str, inputs: dict) -> dict:
    """The inputs of the ``single`` or ``double`` pendulum case ``inputs`` as those of a chain
    of one or two links (:data:`CHAIN_INPUTS`, :data:`CHAIN_LISTS`): the per-link values in
    lists, the pendulum's defaults for the ones not given, the scalars unchanged.  This is how
    a pendulum runs under the distributed law, which only the chain's engine carries.

    Examples
    --------
    >>> from granlib.studies.cases import pendulum_as_chain
    >>> c = pendulum_as_chain("single", {"dq0": -4.0})
    >>> c["n"], c["q0"], c["dq0"], c["m"], c["L"]
    (1, (30.0,), (-4.0,), (10.0,), (0.5,))
    """
    _check_pendulum_inputs(kind, inputs)
    v = defaults(kind) | dict(inputs)
    links = _LINK_INPUTS[kind]
    out = {"n": len(links["q0"])}
    out.update({name: tuple(v[k] for k in keys) for name, keys in links.items()})
    per_link = {k for keys in links.values() for k in keys}
    out.update({k: v[k] for k in v if k not in per_link and k in CHAIN_INPUTS})
    return out


def resolve_law(law: dict | None, chain):
    """The law of a chain case: None for the paper's point force (``law`` None or
    ``{"law": "point"}``), else the :class:`granlib.models.rft.RFTLaw` that ``law`` (the
    names of :data:`LAW_INPUTS` and ``"law": "rft"``) gives for ``chain``."""
    if law is None:
        return None
    if not isinstance(law, dict):
        raise ParameterError(f"law must be a dict such as {{'law': 'rft', 'zeta': 2.0}} (got "
                             f"{law!r})")
    name = law.get("law", "point")
    if name not in LAWS:
        raise ParameterError(f"law must be one of {', '.join(LAWS)} (got {name!r})")
    unknown = sorted(set(law) - {"law", "calibration", *LAW_INPUTS}, key=str)
    if unknown:
        raise ParameterError(f"unknown parameter {unknown[0]!r} of the law (known: "
                             f"{', '.join(LAW_INPUTS)})")
    rule = law.get("calibration") or "sideways"     # checked by calibrate
    if name == "point":
        given = [k for k in ("calibration", *LAW_INPUTS) if law.get(k) is not None]
        if given:
            raise ParameterError(f"{given[0]} is a parameter of the distributed law: give "
                                 f"--law rft with it")
        return None
    from ..models.rft import RFTLaw, calibrate

    v = {k: (d if law.get(k) is None else law[k]) for k, (d, _) in LAW_INPUTS.items()}
    nodes = v["rft_nodes"]
    if isinstance(nodes, float) and nodes.is_integer():
        nodes = int(nodes)
    nodes = check_count("rft_nodes", nodes, 1, 64)
    depth = check_range("calibration_depth", v["calibration_depth"], 1e-4, 10.0, "m")
    calibrated = calibrate(chain.d_c, chain.rho, chain.g, chain.coefficients, depth, nodes,
                           rule=rule)
    zeta = calibrated.zeta if v["zeta"] is None else v["zeta"]
    inertial = calibrated.inertial if v["rft_lambda"] is None else v["rft_lambda"]
    return RFTLaw(zeta=zeta, inertial=inertial, nodes=nodes)


def _pinned_only(base, v0):
    if base != "pinned" or v0 is not None:
        raise ParameterError("base and v0 are a chain's (kind 'chain'): a pendulum is pinned "
                             "at O")


def _validate_chain(inputs, method, until_rest, law=None, base="pinned", v0=None):
    if not isinstance(inputs, dict):
        raise ParameterError(f"inputs must be a dict of parameter name -> value (got "
                             f"{inputs!r})")
    if not isinstance(method, str) or method not in METHODS["chain"]:
        raise ParameterError(f"method must be one of {METHODS['chain']} (got {method!r})")
    check_flag("until_rest", until_rest)
    from ..models.chain import Chain, check_arguments, check_base

    base, v0 = check_base(base, v0)
    if base == "free":
        if until_rest:
            raise ParameterError("until_rest (--until-rest) is the event-driven method's; a "
                                 "free base runs the fixed-step methods euler, heun, rk4")
        # the angles and rates are checked by the engine (a free link may strike vertically,
        # q0 = 0, which the pinned chain's ranges refuse); the rest as for the pinned chain
        inputs = dict(inputs)
        given = {k: _check_list(k, inputs.pop(k)) for k in ("q0", "dq0") if k in inputs}
        if given and not {"n", "m", "L"} & set(inputs):
            inputs["n"] = len(next(iter(given.values())))
        v = resolve_chain(inputs)
        v["q0"] = given.get("q0", v["q0"])
        v["dq0"] = given.get("dq0", (0.0,) * v["n"])
    else:
        v = resolve_chain(inputs)
    check_positive("step", v["step"])  # ignored by events, still a mistake if not positive
    chain = Chain(m=v["m"], L=v["L"], d_c=v["d_c"], rho=v["rho"], g=v["g"],
                  coefficients=ResistanceCoefficients(**{n: v[n] for n in COEFFICIENTS}))
    rft_law = resolve_law(law, chain)
    q0, dq0, *_ = check_arguments(list(v["q0"]), list(v["dq0"]), chain, method, v["step"],
                                  v["t_max"], v["threshold"], None, until_rest, 200, rft_law,
                                  base=base, v0=v0)
    if base == "free":
        v["q0"], v["dq0"], v["base"], v["v0"] = tuple(q0), tuple(dq0), base, v0
    return v, chain, rft_law


def _plain(value):
    """numpy scalars and tuples inside a result as JSON's plain values."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_plain(x) for x in value]
    if isinstance(value, dict):
        return {k: _plain(x) for k, x in value.items()}
    return value


def _run_chain(inputs, method, until_rest, law=None, base="pinned", v0=None):
    from ..models.chain import simulate_chain

    v, chain, rft_law = _validate_chain(inputs, method, until_rest, law, base, v0)
    free = v.get("base") == "free"
    result = simulate_chain(list(v["q0"]), list(v["dq0"]), chain, method=method,
                            step=v["step"], t_max=v["t_max"], threshold=v["threshold"],
                            until_rest=until_rest, law=rft_law,
                            **({"base": "free", "v0": v["v0"]} if free else {}))
    raw = {"model": "chain", **({"base": "free"} if free else {}), "method": result.method,
           "status": int(result.status),
           "message": result.message, "stopping_time": _num(result.stopping_time),
           "steps": int(result.steps), "regimes": [ph.to_dict() for ph in result.phases]}
    raw.update(result.extras)
    raw = _plain(raw)
    if until_rest and raw.get("final_status") is None:
        from ..solvers.integrators import REST_MESSAGES

        raw["final_status"] = REST_MESSAGES.get(result.status, result.message)
    summary = {k: raw.get(k) for k in summary_keys("chain", method, until_rest)}
    summary.update({k: val for k, val in raw.items() if k not in summary})
    used = {"n": v["n"], **{k: list(v[k]) for k in CHAIN_LISTS},
            **{k: v[k] for k in CHAIN_INPUTS if k != "n"}}
    if not is_fixed_step(method):
        used["step"] = None
    if free:  # (the pinned chain's summary is the one it always was)
        used.update(v0=list(v["v0"]), base="free")
    summary["parameters"] = {**used, "method": method, "until_rest": until_rest}
    if rft_law is not None:  # (the point law's summary is the one it always was)
        summary["parameters"].update(rft_law.to_dict())
    return result, summary


# -- work estimate ----------------------------------------------------------------------------

# Measured, on one process of the project's 2-core machine, by
# ``python benchmarks/calibrate_estimate.py`` (run it again after a change of the numerics and
# paste its table here).  The uncalibrated guesses before it (0.02 s per single case, 0.1 s per
# double one) put a 131 072-run study at 21.8 min and demanded --yes for a 69 s run.

#: Mean wall time (s) of one event-driven case, to the stopping time and until rest (the
#: chain's for n = 2 and 3: it hardly grows with n).
_CASE_COST = {"single/stop": 0.00065, "single/rest": 0.00083, "double/stop": 0.0033,
              "double/rest": 0.0038, "chain/stop": 0.005, "chain/rest": 0.0053}
#: Marginal wall time (s) of one fixed step, per model and method (the chain's per link).
_STEP_COST = {"single/euler": 2.5e-07, "double/heun": 3.3e-07, "double/rk4": 6.2e-07,
              "chain/euler": 1.5e-07, "chain/heun": 2.9e-07, "chain/rk4": 5.8e-07}
#: Wall time (s) for worker processes to start and send a first result (spawn, imports,
#: numba's cache): paid once, the workers starting side by side.
_START_COST = 1.4
#: Wall time (s) per case of the sweep's own process, which runs beside the workers on the
#: same cores: validating the case, receiving its row, writing it and its digest.
_PARENT_COST = 3.5e-4


def estimate_seconds(kind: str, cases: list, method: str, jobs: int,
                     until_rest: bool = False) -> float:
    """Wall-clock estimate (s) of computing ``cases`` on ``jobs`` worker processes.

    The start of the workers, the cases' work shared among them, each case costing the
    measured mean of its model (``events``) or its number of fixed steps times the measured
    cost of one, and this process's own serial work per case (tables calibrated by
    ``benchmarks/calibrate_estimate.py``).  The cost of an
    events case varies with its inputs (a case that leaves the bed at once is cheap, one
    continued until rest dearer), so the estimate is good to a factor of about two for a grid,
    not for one case.
    """
    if not cases:
        return 0.0
    work = sum(case_seconds(kind, c, method, until_rest) for c in cases)
    return _START_COST + work / max(1, min(jobs, len(cases))) + _PARENT_COST * len(cases)


def case_seconds(kind: str, case: dict, method: str, until_rest: bool = False) -> float:
    """The estimated cost (s) of computing one case on one process, once the process runs
    (no start-up): the measured mean of an events case of its model, or its fixed steps times
    the measured cost of one (tables calibrated by ``benchmarks/calibrate_estimate.py``)."""
    if kind == "chain":
        try:
            links = int(chain_cells(case)["n"])
        except (TypeError, ValueError):
            links = 2
        if not is_fixed_step(method):  # one link runs the single pendulum's solution
            model = "single" if links == 1 else "chain"
            return _CASE_COST[f"{model}/rest" if until_rest else f"{model}/stop"]
        t_max = case.get("t_max", CHAIN_INPUTS["t_max"][0])
        step = case.get("step", CHAIN_INPUTS["step"][0])
        return min(t_max / step, 1e8) * _STEP_COST.get(f"chain/{method}", 3e-7) * links
    if not is_fixed_step(method):
        return _CASE_COST[f"{kind}/rest" if until_rest else f"{kind}/stop"]
    base = defaults(kind)
    steps = min(case.get("t_max", base["t_max"]) / case.get("step", base["step"]), 1e8)
    return steps * _STEP_COST.get(f"{kind}/{method}", 3e-7)



#: What :func:`compile_kernels` runs, one short case of each: every model and method (the
#: events methods also on to rest), chains of 2 to :data:`CHAIN_MAX_LINKS` links (one
#: compiled right-hand side and fixed-step loop per link count; the fixed-step methods share
#: the loop, so ``rk4`` compiles it for ``heun`` and ``euler`` too).
WARM_CASES = ((("single", {}, "events", True), ("single", {}, "euler", False),
               ("double", {}, "events", True), ("double", {}, "heun", False),
               ("double", {}, "rk4", False))
              + tuple(("chain", {"n": n}, method, False) for n in range(2, CHAIN_MAX_LINKS + 1)
                      for method in ("events", "rk4"))
              # the distributed law on the chain's loop: the single and double pendulum's links
              + tuple(("chain", {"n": n}, "rk4", False, {"law": "rft"}) for n in (1, 2)))


def compile_kernels() -> float:
    """Compile the models' code for this machine into numba's disk cache (or load it from
    there): one short run (``t_max`` 0.05 s) of each of :data:`WARM_CASES`, so that the first
    answer of a later process is quick.  ``make book`` calls it beside the build, on its
    other core (64 to 78 s of CPU on an empty cache, 2 s on a full one).  Returns the seconds
    of CPU it took."""
    import time

    start = time.process_time()
    for kind, inputs, method, until_rest, *law in WARM_CASES:
        run_case(kind, {**inputs, "t_max": 0.05}, method=method, until_rest=until_rest,
                 law=law[0] if law else None)
    return time.process_time() - start
