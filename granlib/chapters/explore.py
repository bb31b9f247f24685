r"""Data and JavaScript for the book's interactive chapter ("Explore", ``notebooks/explore``).

The chapter runs in the static HTML, offline.  Everything it shows comes from here:

* :func:`single_grid` and :func:`double_grid` run granlib's exact ``events`` method on grids of
  impact cases (a process pool over ``jobs`` workers) and keep the stopping time, how the run
  ended and, for the double pendulum, the regime timeline and the four curves sampled at
  ``samples`` evenly spaced instants (stored to 16 bits of each curve's range and compressed,
  :func:`pack_curves`);
* :func:`single_model_js` and :func:`double_model_js` write both models' equations into
  JavaScript with sympy's JavaScript printer: the kinematics, Eq. (5) and Eq. (6)-(7) and the
  Jacobian of E from :mod:`granlib.symbolic.derivation` (the expressions
  :mod:`granlib.symbolic.codegen` turns into ``granlib/symbolic/_generated.py``) and the force
  law of :func:`granlib.models.forces.resistance_force` called on sympy symbols, so that the page
  can simulate *any* impact case, not only the grid's (``book/_static/explore.js`` runs granlib's
  two methods -- the single pendulum's two phases, the double pendulum's event-driven regimes
  with their complementarity problem at each switch -- integrating each smooth piece with
  classical RK4 and locating its end by re-stepping);
* :func:`page_html` is the notebook's HTML output: the controls, the data (one JSON block, read
  once) and the scripts, all served from the book's own files (``_static/``
  :data:`PLOTLY_SCRIPT` is plotly.js's cartesian bundle, pinned in
  ``book/plotly/package-lock.json``, which Sphinx copies into the build).

Nothing here integrates anything itself; the numbers are granlib's.  For print (the PDF, where
no script runs) and for a browser without JavaScript, :func:`map_figure` and :func:`case_figure`
draw the same grid with matplotlib: the map of stopping times and one of its cases.
"""

from __future__ import annotations

import base64
import gzip
import json
import os

import numpy as np
import sympy as sp
from sympy.printing.jscode import JavascriptCodePrinter

from ..models import forces
from ..models.double import simulate_double
from ..models.double import validate_impact as validate_double_impact
from ..models.single import simulate_single
from ..models.single import validate_impact as validate_single_impact
from ..params import DoublePendulum, ParameterError, SinglePendulum, check_count, check_number
from ..runtime.workers import map_in_order
from ..solvers.integrators import JOINT_IN_BED
from ..symbolic.codegen import double_joint_depth, plain_symbols
from ..symbolic.derivation import derive_double, derive_single, linear_form, t

__all__ = ["single_grid", "double_grid", "single_curves", "quantize", "dequantize",
           "pack_curves", "unpack_curves",
           "single_model_js", "double_model_js", "model_js", "page_html", "section_html",
           "for_page",
           "paper_cases", "SECTIONS", "map_figure", "case_figure", "REGIME_COLOURS",
           "axis_values", "STOP_KINDS", "REGIME_CODES", "PAGE_STEP", "PAGE_T_MAX",
           "PAGE_Q10_RANGE", "PAGE_Q20_RANGE", "PAGE_RATE_RANGE", "SINGLE_Q0_RANGE",
           "SINGLE_RATE_RANGE", "MAX_SINGLE_ANGLES", "MAX_SINGLE_RATES", "MAX_DOUBLE_RATES",
           "MAX_SAMPLES", "AXES", "check_parameters", "check_combination", "stop_count",
           "stop_words", "on_grid", "PLOTLY_SCRIPT"]

#: The page's plotting library in the book's ``_static``: plotly.js's cartesian bundle (its
#: scatter and heatmap are the only traces the page draws), the same plotly.js release as the
#: pinned Python package's full bundle at a third of its size (npm's
#: ``plotly.js-cartesian-dist-min``, pinned in ``book/plotly/package-lock.json``).
PLOTLY_SCRIPT = "plotly-cartesian.min.js"

#: How a run ended, as the page names it: code -> words.  Codes 0/1 are the paper's stop
#: (status 0) with the stop kind of the library's ``stop_kind``.
STOP_KINDS = {0: "turning point", 1: "rest", 2: "tip left the bed", 3: "t_max reached",
              4: "no stop (other)", 5: "joint reached the bed"}

#: Regimes of the double pendulum's events method, as codes for the page's timeline.
REGIME_CODES = {"free": 0, "sliding z": 1, "sliding x": 2, "stick": 3}

#: The regimes' colours in the page's timeline (``explore.js``) and in :func:`case_figure`.
REGIME_COLOURS = {"free": "#d9d9d9", "sliding z": "#f28e2b", "sliding x": "#af7aa1",
                  "stick": "#4e4e4e"}

#: RK4 step (s) of the simulations run in the page.  Their stopping times agree with granlib's
#: exact ones to about 1e-10 s on the default grids and to 6e-8 s or better over the sliders'
#: whole extent (200 random double-pendulum cases; 5e-4 s left 6e-6 s at q10 = 82 deg), against
#: the 1e-6 s the browser test requires; a double-pendulum case takes some 50 ms.
PAGE_STEP = 1e-4
#: The single pendulum's time limit (s), ``simulate_single``'s default, so the page and the
#: build's grid end alike (the double pendulum's is ``simulate_double``'s, 1 s).
PAGE_T_MAX = 2.0
#: Extents of the double pendulum's sliders: impact angles q10, q20 (degrees) and rates
#: (rad/s), the region over which the page's simulation was checked against granlib.
PAGE_Q10_RANGE, PAGE_Q20_RANGE, PAGE_RATE_RANGE = (30.0, 85.0), (10.0, 80.0), (-10.0, 5.0)

#: Largest grid sizes the page accepts (points per axis): the data stays a few 100 kB.
MAX_SINGLE_ANGLES, MAX_SINGLE_RATES, MAX_DOUBLE_RATES, MAX_SAMPLES = 30, 200, 60, 400


# ------------------------------------------------------------------------------------------
# grids
# ------------------------------------------------------------------------------------------

#: Extents of the single pendulum's grid the chapter accepts: impact angles q0 (degrees) and
#: impact rates q0' (rad/s).
SINGLE_Q0_RANGE, SINGLE_RATE_RANGE = (1.0, 89.0), (-20.0, -0.01)

#: The grid axes among the chapter's parameters: ``[start, stop]`` parameter -> its count's.
AXES = {"single_q0_range": "single_q0_count", "single_rate_range": "single_rate_count",
        "double_rate_range": "double_rate_count"}


def check_parameters(values: dict) -> dict:
    """Validate the chapter's papermill parameters; return them normalised (floats, ints).

    The parameters, their types and ranges are those of the chapter's entry in
    :mod:`granlib.chapters.chapter_params` (the one schema of every chapter); this is
    ``chapter_params.validate("explore", values)``, which checks each value alone and then
    calls :func:`check_combination`.  Raises :class:`~granlib.params.ParameterError` with one
    line naming the first bad parameter and its allowed range.
    """
    from .chapter_params import validate

    return validate("explore", values)


def check_combination(values: dict) -> dict:
    """The checks of the chapter's parameters beyond each value alone, on values already
    checked one by one: every axis ``[start, stop]`` with ``start < stop``; ``jobs`` capped at
    the machine's processor count."""
    for name in AXES:
        start, stop = values[name]
        if not start < stop:
            raise ParameterError(f"{name} must be [start, stop] with start < stop (got "
                                 f"{values[name]!r})")
    return dict(values, jobs=min(values["jobs"], os.cpu_count() or 1))


def axis_values(start: float, stop: float, count: int) -> np.ndarray:
    """``count`` evenly spaced values from ``start`` to ``stop``, rounded to 12 significant
    digits so that a value the reader types (``-3`` rad/s) is a grid value exactly."""
    return np.array([float(f"{v:.12g}") for v in np.linspace(start, stop, count)])


def _map(function, cases, jobs):
    # forked workers (granlib.runtime.workers): they inherit the compiled kernels of the parent
    jobs = check_count("jobs", jobs, 1, max(1, os.cpu_count() or 1))
    return map_in_order(function, cases, jobs, chunk=max(1, len(cases) // (8 * jobs)))


def _stop_code(result) -> int:
    if result.status == 0:
        return 1 if result.extras.get("stop_kind") == "rest" else 0
    return {2: 2, 1: 3, JOINT_IN_BED: 5}.get(result.status, 4)


def _single_case(case):
    q0_deg, dq0 = case
    r = simulate_single(q0_deg, dq0)
    return r.stopping_time, _stop_code(r)


def single_grid(q0_values, dq0_values, jobs: int = 2) -> dict:
    """The single pendulum's exact stopping times on the grid ``q0_values x dq0_values``.

    Parameters
    ----------
    q0_values : sequence of float
        Impact angles q0 (degrees, in (0, 90)).
    dq0_values : sequence of float
        Impact rates q0' (rad/s, in [-1000, 0]).
    jobs : int
        Worker processes.

    Returns
    -------
    dict
        ``q0`` and ``dq0`` (the axes), ``t_stop`` (s; a list per angle, one value per rate,
        None where the run has no stopping time) and ``stop`` (codes of :data:`STOP_KINDS`),
        all from :func:`granlib.models.single.simulate_single` (method ``events``).
    """
    q0_values = [validate_single_impact(q, -1.0)[0] for q in q0_values]
    dq0_values = [validate_single_impact(30.0, v)[1] for v in dq0_values]
    cases = [(q, v) for q in q0_values for v in dq0_values]
    out = _map(_single_case, cases, jobs)
    n = len(dq0_values)
    return {"q0": q0_values, "dq0": dq0_values,
            "t_stop": [[out[i * n + j][0] for j in range(n)] for i in range(len(q0_values))],
            "stop": [[out[i * n + j][1] for j in range(n)] for i in range(len(q0_values))]}


def _rounded(value: float, significant: int) -> float:
    """``value`` to ``significant`` digits (17 keeps every bit of a float)."""
    return float(f"{value:.{significant}g}")


def single_curves(cases, samples: int = 200, significant: int = 17) -> list[dict]:
    """q(t) (degrees) and q'(t) (rad/s) of single-pendulum cases, sampled at ``samples``
    evenly spaced instants from impact to the stopping time (or the run's end), from the dense
    output of :func:`granlib.models.single.simulate_single`.

    ``cases`` is a sequence of ``(q0_deg, dq0)``; each entry of the result holds ``q0``,
    ``dq0``, ``t_stop``, ``stop``, ``t`` (s), ``q`` and ``dq``.  The sampled curves ``t``,
    ``q`` and ``dq`` are rounded to ``significant`` digits (1 to 17; 17 keeps every bit; a
    page that only draws them needs far fewer, and each digit dropped saves a byte a value);
    ``t_stop`` is never rounded.
    """
    samples = check_count("samples", samples, 2, 10_000)
    significant = check_count("significant", significant, 1, 17)

    def rounded(values):
        return [_rounded(v, significant) for v in values]

    out = []
    for q0_deg, dq0 in cases:
        r = simulate_single(q0_deg, dq0)
        end = r.stopping_time if r.stopping_time is not None else float(r.t[-1])
        ts = np.linspace(0.0, end, samples)
        y = r.sol(ts)
        out.append({"q0": float(q0_deg), "dq0": float(dq0), "t_stop": r.stopping_time,
                    "stop": _stop_code(r), "t": rounded(ts),
                    "q": rounded(np.degrees(y[0])), "dq": rounded(y[1])})
    return out


def _double_case(case):
    q10_deg, q20_deg, dq10, dq20, samples = case
    try:
        validate_double_impact(q10_deg, q20_deg, dq10, dq20, DoublePendulum())
    except ParameterError as exc:  # the pair moves the tip out of the bed: no impact
        return None, None, None, None, str(exc)
    r = simulate_double(q10_deg, q20_deg, dq10, dq20)
    end = r.stopping_time if r.stopping_time is not None else float(r.t[-1])
    ts = np.linspace(0.0, end, samples)
    y = r.sol(ts)
    curves = np.vstack([np.degrees(y[0]), np.degrees(y[1]), y[2], y[3]])
    phases = [(float(p.end), REGIME_CODES[p.regime]) for p in r.phases]
    return r.stopping_time, _stop_code(r), phases, curves, None


def quantize(values: np.ndarray) -> tuple[float, float, str]:
    """``(low, high, data)``: ``values`` stored as unsigned 16-bit integers on [low, high]
    (little-endian, base64), so that :func:`dequantize` restores each value to within
    ``(high - low) / 131070``."""
    values = np.asarray(values, dtype=float)
    low, high = float(values.min()), float(values.max())
    span = high - low
    codes = (np.zeros(values.shape) if span == 0.0
             else np.rint((values - low) / span * 65535.0))
    data = base64.b64encode(codes.astype("<u2").tobytes()).decode("ascii")
    return low, high, data


def dequantize(low: float, high: float, data: str) -> np.ndarray:
    """Inverse of :func:`quantize` (what the page does in JavaScript)."""
    codes = np.frombuffer(base64.b64decode(data), dtype="<u2").astype(float)
    return low + codes / 65535.0 * (high - low)


def pack_curves(curves) -> str:
    """Curves of many cases as one compressed block (base64 of gzip).

    ``curves`` is a sequence of arrays of shape (k, samples), one per case.  Each row is stored
    to 16 bits of its range (:func:`quantize`) as second differences of its codes (modulo
    2^16: small numbers for a smooth curve), their low bytes then their high bytes, which gzip
    packs tightly.  The block holds every row's low and high end (float64), then the low and the
    high bytes, little-endian.  :func:`unpack_curves` (and the page, with the browser's own
    ``DecompressionStream``) reverses it.
    """
    rows = [np.asarray(row, dtype=float) for c in curves for row in np.asarray(c, dtype=float)]
    if not rows:
        return base64.b64encode(gzip.compress(b"", mtime=0)).decode("ascii")
    rows = np.array(rows)
    lows, highs = rows.min(axis=1), rows.max(axis=1)
    span = np.where(highs > lows, highs - lows, 1.0)
    codes = np.rint((rows - lows[:, None]) / span[:, None] * 65535.0).astype(np.int64)
    second = np.diff(np.diff(codes, axis=1, prepend=0), axis=1, prepend=0) % 65536
    planes = second.astype("<u2").view(np.uint8).reshape(-1, 2).T
    body = (lows.astype("<f8").tobytes() + highs.astype("<f8").tobytes()
            + planes[0].tobytes() + planes[1].tobytes())
    return base64.b64encode(gzip.compress(body, compresslevel=9, mtime=0)).decode("ascii")


def unpack_curves(block: str, cases: int, rows: int, samples: int) -> np.ndarray:
    """Inverse of :func:`pack_curves`: an array (cases, rows, samples), each value within
    ``(high - low) / 131070`` of the one packed."""
    body = gzip.decompress(base64.b64decode(block))
    n = cases * rows
    lows = np.frombuffer(body[: 8 * n], dtype="<f8")
    highs = np.frombuffer(body[8 * n: 16 * n], dtype="<f8")
    size = n * samples
    low_bytes = np.frombuffer(body[16 * n: 16 * n + size], dtype=np.uint8).astype(np.int64)
    high_bytes = np.frombuffer(body[16 * n + size:], dtype=np.uint8).astype(np.int64)
    second = (low_bytes | high_bytes << 8).reshape(n, samples)
    codes = np.cumsum(np.cumsum(second, axis=1) % 65536, axis=1) % 65536
    values = lows[:, None] + codes / 65535.0 * (highs - lows)[:, None]
    return values.reshape(cases, rows, samples)


def double_grid(dq10_values, dq20_values, q10_deg: float = 75.0, q20_deg: float = 45.0,
                samples: int = 120, jobs: int = 2) -> dict:
    """The double pendulum's exact solutions on the grid ``dq10_values x dq20_values``.

    Parameters
    ----------
    dq10_values, dq20_values : sequence of float
        Impact rates of links 1 and 2 (rad/s).  A pair that does not drive the tip into the
        bed is kept as a cell with no impact (``t_stop`` and ``stop`` None).
    q10_deg, q20_deg : float
        Impact angles (degrees).
    samples : int
        Instants, evenly spaced from impact to the stopping time (or the run's end), at which
        the curves are sampled from the solution's dense output.
    jobs : int
        Worker processes.

    Returns
    -------
    dict
        ``dq10``, ``dq20`` (axes), ``q10``, ``q20``, ``L1``, ``L2`` (m), ``samples``; per
        cell (row i = dq20, column j = dq10, as a heat map draws them): ``t_stop`` (s or
        None), ``stop`` (code of :data:`STOP_KINDS`), ``phases`` (list of ``[end time (s),
        regime code]``), ``no_impact`` (bool) and ``curve`` (the cell's index in
        ``curves``, or None); ``curves``, the curves q1, q2 (degrees), q1', q2' (rad/s) of
        every cell with an impact, in one block (:func:`pack_curves`).  All from
        :func:`granlib.models.double.simulate_double` (method ``events``).
    """
    q10_deg, q20_deg = (check_number(n, v) for n, v in (("q10", q10_deg), ("q20", q20_deg)))
    samples = check_count("samples", samples, 2, MAX_SAMPLES)
    dq10_values = [check_number("dq10", v) for v in dq10_values]
    dq20_values = [check_number("dq20", v) for v in dq20_values]
    cases = [(q10_deg, q20_deg, a, b, samples) for b in dq20_values for a in dq10_values]
    out = _map(_double_case, cases, jobs)
    n = len(dq10_values)
    model = DoublePendulum()
    grid = {"dq10": dq10_values, "dq20": dq20_values, "q10": q10_deg, "q20": q20_deg,
            "L1": model.L1, "L2": model.L2, "samples": samples, "t_stop": [], "stop": [],
            "phases": [], "curve": [], "no_impact": []}
    packed = []
    for i in range(len(dq20_values)):
        rows = [out[i * n + j] for j in range(n)]
        grid["t_stop"].append([r[0] for r in rows])
        grid["stop"].append([r[1] for r in rows])
        grid["phases"].append([r[2] for r in rows])
        grid["no_impact"].append([r[4] is not None for r in rows])
        indices = []
        for r in rows:
            indices.append(None if r[3] is None else len(packed))
            if r[3] is not None:
                packed.append(r[3])
        grid["curve"].append(indices)
    grid["curves"] = pack_curves(packed)
    grid["curve_count"] = len(packed)
    return grid


# ------------------------------------------------------------------------------------------
# the single pendulum's equations in JavaScript
# ------------------------------------------------------------------------------------------

def _js_function(name: str, args: list[str], outputs: list[tuple[str, sp.Expr]]) -> str:
    """A JavaScript function returning the array of ``outputs``, common subexpressions
    eliminated (as :mod:`granlib.symbolic.codegen` does for Python)."""
    printer = JavascriptCodePrinter()
    names = [n for n, _ in outputs]
    # a float constant (pi/4 of the immersed volume) is printed as Python's shortest exact
    # repr (the printer would round it to 15 digits)
    exprs = [sp.sympify(e) for _, e in outputs]
    exprs = [e.xreplace({f: sp.Symbol(repr(float(f))) for f in e.atoms(sp.Float)})
             for e in exprs]
    replacements, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"),
                                   optimizations="basic")
    lines = [f"  {name}: function ({', '.join(args)}) {{",
             f"    // returns [{', '.join(names)}]"]
    lines += [f"    const {s} = {printer.doprint(e)};" for s, e in replacements]
    lines.append(f"    return [{', '.join(printer.doprint(e) for e in reduced)}];")
    lines.append("  },")
    return "\n".join(lines)


def _single_equations():
    """The generated single-pendulum functions as (name, args, outputs), from the derivation
    exactly as :func:`granlib.symbolic.codegen.single_sources` reads them."""
    d = derive_single()
    s = d.symbols
    q = d.q
    A, B, b = linear_form([d.eq5], [q.diff(t, 2)], (s["F_x"], s["F_z"]))
    kin = plain_symbols([d.z_T, d.L_E, d.V_E[0], d.V_E[2]], [(q, "q")], s)
    dyn = plain_symbols([A[0, 0], b[0], B[0, 0], B[0, 1]], [(q, "q")], s)
    return [("kinematics", ["q", "dq", "L", "q0"],
             list(zip(["z_tip", "L_E", "V_Ex", "V_Ez"], kin, strict=True))),
            ("dynamics", ["q", "dq", "m", "L", "q0", "g"],
             list(zip(["inertia", "torque_gravity", "lever_x", "lever_z"], dyn, strict=True)))]


def _double_equations():
    """The generated double-pendulum functions as (name, args, outputs), from the derivation
    exactly as :func:`granlib.symbolic.codegen.double_sources` reads them."""
    d = derive_double()
    s = d.symbols
    q1, q2 = d.q1, d.q2
    A, B, b = linear_form([d.eq6, d.eq7], [q1.diff(t, 2), q2.diff(t, 2)], (s["F_x"], s["F_z"]))
    dq = [q1.diff(t), q2.diff(t)]
    VE = sp.Matrix([d.V_E[0], d.V_E[2]])
    J = VE.jacobian(dq)
    drift = VE.diff(t).subs({q1.diff(t, 2): 0, q2.diff(t, 2): 0})
    fns = [(q1, "q1"), (q2, "q2")]
    state = ["q1", "q2", "dq1", "dq2"]
    lengths = ["L1", "L2", "q10", "q20"]
    kin = plain_symbols([d.z_T, d.L_E, VE[0], VE[1]], fns, s)
    dyn = plain_symbols([A[0, 0], A[0, 1], A[1, 0], A[1, 1], b[0], b[1],
                         B[0, 0], B[0, 1], B[1, 0], B[1, 1]], fns, s)
    jac = plain_symbols([J[0, 0], J[0, 1], J[1, 0], J[1, 1], drift[0], drift[1]], fns, s)
    joint = plain_symbols([double_joint_depth(d)], fns, s)
    return [("kinematics", state + lengths,
             list(zip(["z_tip", "L_E", "V_Ex", "V_Ez"], kin, strict=True))),
            ("dynamics", state + ["m1", "m2", "L1", "L2", "q10", "q20", "g"],
             list(zip(["A11", "A12", "A21", "A22", "b1", "b2", "B11", "B12", "B21", "B22"], dyn,
                      strict=True))),
            ("velocity_jacobian", state + lengths,
             list(zip(["J11", "J12", "J21", "J22", "Jdot_x", "Jdot_z"], jac, strict=True))),
            ("joint_depth", ["q1", "L1", "L2", "q10", "q20"], [("z_joint", joint[0])])]


def double_model_js(model: DoublePendulum | None = None) -> str:
    """JavaScript source defining ``window.GranlibDoubleModel``: the double pendulum's
    generated kinematics, Eq. (6)-(7) as ``A q'' = b + B F`` and the velocity Jacobian of E,
    plus ``params`` (SI units; the stopping criterion's threshold and the time limit are
    ``simulate_double``'s defaults).  The force law is the single model's (the same
    functions of :mod:`granlib.models.forces`)."""
    import inspect

    model = DoublePendulum() if model is None else model
    if not isinstance(model, DoublePendulum):
        raise ParameterError("model must be a DoublePendulum record")
    c = model.coefficients
    defaults = inspect.signature(simulate_double).parameters
    from ..solvers.events import MLCP_TOL, VELOCITY_TOL
    params = {"m1": model.m1, "m2": model.m2, "L1": model.L1, "L2": model.L2, "d_c": model.d_c,
              "rho": model.rho, "g": model.g, "resistance": bool(model.resistance),
              "beta": c.beta, "eta_h": c.eta_h, "eta_vp": c.eta_v_plunge,
              "lam_p": c.lambda_plunge, "eta_vw": c.eta_v_withdraw, "lam_w": c.lambda_withdraw,
              "surface_tol": _surface_tol(), "threshold": defaults["threshold"].default,
              "t_max": defaults["t_max"].default, "max_switches": defaults["max_switches"].default,
              "mlcp_tol": MLCP_TOL, "velocity_tol": VELOCITY_TOL, "step": PAGE_STEP,
              "q10_range": PAGE_Q10_RANGE, "q20_range": PAGE_Q20_RANGE,
              "rate_range": PAGE_RATE_RANGE}
    body = "\n".join(_js_function(*f) for f in _double_equations())
    return ("// Generated by granlib.chapters.explore.double_model_js from\n"
            "// granlib/symbolic/derivation.py (sympy's JavaScript printer) -- do not edit.\n"
            "window.GranlibDoubleModel = {\n"
            f"  params: {json.dumps(params)},\n{body}\n}};\n")


_FORCE_ARGS = ["sgn_x", "v_x", "v_z", "z_tip", "tan_q", "cos_q", "d_c", "rho", "g", "beta",
               "eta_h", "eta_vp", "lam_p", "eta_vw", "lam_w"]


def _force_equations():
    """Eq. (1)-(4) for a tip below the surface, from :func:`granlib.models.forces.resistance_force`
    called on sympy symbols, once per sign of V_Ez (+1 plunging, -1 withdrawing, 0 level):
    the sign selects the coefficients inside the library's own function."""
    sym = {n: sp.Symbol(n, real=True) for n in _FORCE_ARGS}
    sym["z_tip"] = sp.Symbol("z_tip", positive=True)  # below the surface: z_tip <= 0 is False
    out = []
    for name, sgn_z in (("force_plunging", 1), ("force_withdrawing", -1), ("force_level", 0)):
        a = dict(sym)
        f_x, f_z = forces.resistance_force(a["sgn_x"], sp.Integer(sgn_z), a["v_x"], a["v_z"],
                                           a["z_tip"], a["tan_q"], a["cos_q"], a["d_c"],
                                           a["rho"], a["g"], a["beta"], a["eta_h"],
                                           a["eta_vp"], a["lam_p"], a["eta_vw"], a["lam_w"])
        out.append((name, _FORCE_ARGS, [("F_x", sp.sympify(f_x)), ("F_z", sp.sympify(f_z))]))
    z, d_c, rho, g, eta_h, eta_v, lam, cos_q = (
        sp.Symbol(n, real=True) for n in ("z_tip", "d_c", "rho", "g", "eta_h", "eta_v", "lam",
                                          "cos_q"))
    volume = forces.immersed_volume(z, d_c, cos_q)
    out.append(("static_bounds", ["z_tip", "cos_q", "d_c", "rho", "g", "eta_h", "eta_v", "lam"],
                [("S_h", forces.static_horizontal_bound(z, d_c, rho, g, eta_h)),
                 ("S_v", forces.static_vertical_bound(z, volume, d_c, rho, g, eta_v, lam))]))
    return out


def single_model_js(model: SinglePendulum | None = None) -> str:
    """JavaScript source defining ``window.GranlibSingleModel``: the single pendulum's
    generated kinematics and dynamics (Eq. 5), the force law (Eq. 1-4) and the static bounds,
    plus ``params``, the model's parameters (SI units) under the names the functions take.
    """
    model = SinglePendulum() if model is None else model
    if not isinstance(model, SinglePendulum):
        raise ParameterError("model must be a SinglePendulum record")
    c = model.coefficients
    params = {"m": model.m, "L": model.L, "d_c": model.d_c, "rho": model.rho, "g": model.g,
              "resistance": bool(model.resistance), "beta": c.beta, "eta_h": c.eta_h,
              "eta_vp": c.eta_v_plunge, "lam_p": c.lambda_plunge, "eta_vw": c.eta_v_withdraw,
              "lam_w": c.lambda_withdraw, "surface_tol": _surface_tol(),
              "rate_zero": _paper_rate_zero(), "step": PAGE_STEP, "t_max": PAGE_T_MAX}
    body = "\n".join(_js_function(*f) for f in _single_equations() + _force_equations())
    return ("// Generated by granlib.chapters.explore.single_model_js from\n"
            "// granlib/symbolic/derivation.py and granlib/models/forces.py (sympy's JavaScript\n"
            "// printer) -- do not edit.\n"
            "window.GranlibSingleModel = {\n"
            f"  params: {json.dumps(params)},\n{body}\n}};\n")


def _surface_tol():
    from ..solvers.integrators import SURFACE_TOL
    return SURFACE_TOL


def _paper_rate_zero():
    from ..models.single import PAPER_RATE_ZERO
    return PAPER_RATE_ZERO


def model_js() -> str:
    """The models the page simulates: :func:`single_model_js` then :func:`double_model_js`
    (the paper's parameters)."""
    return single_model_js() + double_model_js()


# ------------------------------------------------------------------------------------------
# the page
# ------------------------------------------------------------------------------------------

def _json_for_html(data) -> str:
    """JSON safe inside ``<script type="application/json">`` (no ``</`` can end it)."""
    return json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")


#: The page's sections, filled by ``explore.js``: id -> what the reader finds there.
SECTIONS = {"single": "the single pendulum", "double": "the double pendulum",
            "map": "the map of stopping times"}


def section_html(name: str) -> str:
    """The empty box ``explore.js`` fills with the controls and figures of section ``name``
    (one of :data:`SECTIONS`); without JavaScript it says so."""
    if name not in SECTIONS:
        raise ParameterError(f"name must be one of {sorted(SECTIONS)} (got {name!r})")
    return (f'<div id="explore-{name}" class="granlib-explore" data-status="loading">'
            f'<p class="explore-noscript">The interactive figures of {SECTIONS[name]} need '
            f'JavaScript.</p></div>\n')


def for_page(grid: dict, significant: int = 7) -> dict:
    """A copy of a :func:`double_grid` for the page, its phase ends rounded to ``significant``
    digits (1 to 17).  The page reads them only as the time axis of the grid's curves (the
    last phase's end, sampled ``samples`` times): seven digits place a point to a fraction of
    a microsecond, far below a pixel, and save a tenth of the page's data.  The stopping times,
    which the page prints to nine decimals, are kept whole."""
    significant = check_count("significant", significant, 1, 17)
    phases = [[None if cell is None else [[_rounded(t, significant), code] for t, code in cell]
               for cell in row] for row in grid["phases"]]
    return {**grid, "phases": phases}


def page_html(data: dict, model_js: str, static: str = "../_static") -> str:
    """The data and the scripts of the chapter, as one HTML fragment (a notebook's
    ``text/html`` output; the sections' boxes, :func:`section_html`, may come before or after
    it: ``explore.js`` starts once the whole page is parsed).

    Parameters
    ----------
    data : dict
        What the page shows: ``single`` (:func:`single_grid`), ``paper_single``
        (:func:`single_curves` of the paper's cases), ``double`` (:func:`double_grid`) and
        ``paper_double`` (the paper's double-pendulum rate pairs).
    model_js : str
        The generated models, :func:`model_js`.
    static : str
        URL of the book's ``_static`` folder relative to the page.

    Returns
    -------
    str
        The style sheet link, the data as one JSON block, and the scripts:
        :data:`PLOTLY_SCRIPT` and ``explore.js`` from ``static``, the generated model inline.
        No URL names another host.
    """
    text = _json_for_html(data)
    return (f'<link rel="stylesheet" href="{static}/explore.css">\n'
            f'<script type="application/json" id="granlib-explore-data">{text}</script>\n'
            f'<script>{model_js}</script>\n'
            f'<script src="{static}/{PLOTLY_SCRIPT}"></script>\n'
            f'<script src="{static}/explore.js"></script>\n')


def paper_cases() -> dict:
    """The paper's impact cases (the keys of :mod:`granlib.reference`'s tables): single
    pendulum ``(q0 (deg), q0' (rad/s))`` and double pendulum ``(q10', q20')`` pairs."""
    from .. import reference
    return {"single": [(30.0, v) for v in sorted(reference.SINGLE_STOPPING_TIMES)],
            "double": [(v, v) for v in sorted(reference.DOUBLE_STOPPING_TIMES)]}


# ------------------------------------------------------------------------------------------
# still figures (matplotlib): the grid for print
# ------------------------------------------------------------------------------------------

def _grid_cell(grid: dict, dq10: float, dq20: float) -> tuple[int, int]:
    """``(i, j)`` of the cell ``dq20 = grid["dq20"][i]``, ``dq10 = grid["dq10"][j]``."""
    def index(axis, value, name):
        hits = [k for k, v in enumerate(grid[axis]) if abs(v - value) < 1e-9]
        if not hits:
            raise ParameterError(f"{name} = {value!r} rad/s is not a rate of the grid "
                                 f"({grid[axis][0]:g} to {grid[axis][-1]:g})")
        return hits[0]

    return index("dq20", dq20, "dq20"), index("dq10", dq10, "dq10")


def map_figure(grid: dict, mark=None, paper=None):
    """The page's map as a still figure: the double pendulum's exact stopping time over the
    rates of a :func:`double_grid` (blank where a case has none), a square on the cell
    ``mark = (dq10, dq20)`` and stars on the ``paper`` rate pairs that are cells of the grid.

    Returns the matplotlib figure.
    """
    import matplotlib.pyplot as plt

    t_stop = np.array([[np.nan if v is None else v for v in row] for row in grid["t_stop"]])
    fig, ax = plt.subplots(figsize=(7.0, 4.8), layout="constrained")
    if np.isfinite(t_stop).any():
        mesh = ax.pcolormesh(grid["dq10"], grid["dq20"], t_stop, shading="nearest",
                             cmap="viridis")
        fig.colorbar(mesh, ax=ax, label="stopping time, exact [s]")
    on_grid = []
    for a, b in paper or []:
        try:
            _grid_cell(grid, a, b)
        except ParameterError:
            continue
        on_grid.append((a, b))
    if on_grid:
        ax.plot(*zip(*on_grid, strict=True), "*", color="#D55E00", mec="k", ms=13, ls="none",
                label="the paper's cases")
    if mark is not None:
        i, j = _grid_cell(grid, *mark)
        ax.plot([grid["dq10"][j]], [grid["dq20"][i]], "s", mfc="none", mec="white", mew=2,
                ms=13, ls="none", label="the case drawn below")
    if on_grid or mark is not None:
        legend = ax.legend(frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.12),
                           ncols=2)
        if mark is not None:  # the white square, outlined on the white page
            legend.legend_handles[-1].set_markeredgecolor("k")
    ax.set_xlabel(r"$\dot q_{10}$ [rad/s]")
    ax.set_ylabel(r"$\dot q_{20}$ [rad/s]")
    ax.set_title(f"q10 = {grid['q10']:g} deg, q20 = {grid['q20']:g} deg", fontsize=10)
    return fig


def case_figure(grid: dict, dq10: float, dq20: float):
    """One case of a :func:`double_grid` as a still figure: the angles and the rates against
    time (the curves the grid stores, :func:`unpack_curves`, on the instants the page gives
    them) and the regime timeline, in the page's colours (:data:`REGIME_COLOURS`).

    Raises :class:`~granlib.params.ParameterError` if ``(dq10, dq20)`` is not a cell of the
    grid or a cell without an impact.  Returns the matplotlib figure.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    i, j = _grid_cell(grid, dq10, dq20)
    index = grid["curve"][i][j]
    if index is None:
        raise ParameterError(f"the cell dq10 = {dq10!r}, dq20 = {dq20!r} rad/s has no impact")
    curves = unpack_curves(grid["curves"], grid["curve_count"], 4, grid["samples"])[index]
    phases = grid["phases"][i][j]
    end = phases[-1][0]  # the curves' last instant: the run's end, as in the page
    t = np.linspace(0.0, end, grid["samples"])
    fig = plt.figure(figsize=(7.5, 4.2), layout="constrained")
    spec = fig.add_gridspec(2, 2, height_ratios=[5, 1])
    ax_q = fig.add_subplot(spec[0, 0])
    ax_dq = fig.add_subplot(spec[0, 1], sharex=ax_q)
    ax_regime = fig.add_subplot(spec[1, :], sharex=ax_q)
    for k, (name, style) in enumerate((("1", "-"), ("2", "--"))):
        ax_q.plot(t, curves[k], style, color="C0", label=f"$q_{name}$")
        ax_dq.plot(t, curves[2 + k], style, color="C3", label=rf"$\dot q_{name}$")
    ax_q.set_ylabel("angle [deg]")
    ax_dq.set_ylabel("angular velocity [rad/s]")
    for ax in (ax_q, ax_dq):
        ax.legend(frameon=False)
        ax.set_xlabel("t [s]")
    names = {code: name for name, code in REGIME_CODES.items()}
    start = 0.0
    for stop, code in phases:
        ax_regime.broken_barh([(start, stop - start)], (0, 1),
                              color=REGIME_COLOURS[names[code]])
        start = stop
    ax_regime.set_yticks([])
    ax_regime.set_xlabel("t [s]")
    ax_regime.set_xlim(0.0, end)
    seen = [names[c] for c in dict.fromkeys(code for _, code in phases)]
    ax_regime.legend(handles=[Patch(color=REGIME_COLOURS[n], label=n) for n in seen],
                     frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.9),
                     ncols=len(seen))
    t_stop = grid["t_stop"][i][j]
    stopped = "no stopping time" if t_stop is None else f"stopping time {t_stop:.6f} s"
    fig.suptitle(f"q10 = {grid['q10']:g} deg, q20 = {grid['q20']:g} deg, "
                 f"q10' = {dq10:g}, q20' = {dq20:g} rad/s: {stopped} "
                 f"({STOP_KINDS[grid['stop'][i][j]]})", fontsize=10)
    return fig


def stop_count(grid: dict, code: int) -> int:
    """How many cases of a grid (:func:`single_grid`, :func:`double_grid`) ended with the stop
    kind ``code`` (a key of :data:`STOP_KINDS`)."""
    return sum(c == code for row in grid["stop"] for c in row)


def stop_words(grid: dict) -> str:
    """A grid's cases by how they ended, in words: ``"310 turning point, 2 rest"`` (the kinds
    of :data:`STOP_KINDS` that occur, in its order)."""
    counts = {k: stop_count(grid, k) for k in STOP_KINDS}
    return ", ".join(f"{counts[k]} {w}" for k, w in STOP_KINDS.items() if counts[k])


def on_grid(grid: dict, case) -> bool:
    """Whether a double pendulum's case ``(dq10, dq20)`` is a cell of the grid
    (:func:`double_grid`), to 1e-9 rad/s."""
    a, b = case
    return (any(abs(a - v) < 1e-9 for v in grid["dq10"])
            and any(abs(b - v) < 1e-9 for v in grid["dq20"]))
