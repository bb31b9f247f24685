r"""A compiled DOP853 integrator with dense output and event location (numba).

The same method as scipy's ``solve_ivp(method="DOP853", dense_output=True, events=...)``,
step for step, but with every step, stage, interpolant and event search in compiled code:
the explicit Runge-Kutta pair of order 8(5,3) of Dormand and Prince with its 7th-order
continuous extension (Hairer, Nørsett & Wanner, *Solving Ordinary Differential Equations I*,
2nd ed., Springer 1993, Sec. II.10, code DOP853), as scipy implements it in
``scipy/integrate/_ivp/rk.py`` (class ``DOP853``), ``common.py`` (``select_initial_step``,
the RMS norm) and ``ivp.py`` (``find_active_events``, ``handle_events``).  The tableau is
scipy's own (read from ``scipy/integrate/_ivp/dop853_coefficients.py``); the algorithm is
written out here:

* 12 stages per step attempt, the step's end state from the 8th-order weights, and one more
  evaluation there (the first stage of the next step, FSAL);
* the error norm that combines the embedded 5th- and 3rd-order estimates,
  :math:`\|e\| = |h|\,\|e_5\|^2 / \sqrt{N D}`, :math:`D = \|e_5\|^2 + 0.01\|e_3\|^2`, with
  the componentwise scale :math:`\mathrm{atol} + \mathrm{rtol}\max(|y_n|, |y_{n+1}|)`;
* the step-size control: factor :math:`0.9\,\|e\|^{-1/8}`, at most 10 after an accepted step
  (at most 1 right after a rejection), at least 0.2 after a rejected one, the step clipped to
  ``max_step`` and to the end of the interval, failure once it falls below 10 spacings of the
  floating-point numbers at ``t``;
* the initial step of Hairer, Nørsett & Wanner (Sec. II.4) as scipy chooses it;
* a 7th-order interpolant per accepted step from three extra stages, stored as scipy's seven
  coefficient rows :math:`F_0 \dots F_6` and evaluated as scipy's ``Dop853DenseOutput`` does;
* events: after each accepted step every event function is evaluated at the step's end; a sign
  change in the event's direction is located on the interpolant with Brent's method (the
  algorithm of scipy's C ``brentq``, xtol = rtol = 4 eps, at most 100 iterations); a terminal
  event ends the integration at the earliest located terminal root of the step.

Agreement with scipy
--------------------
The arithmetic is scipy's operation for operation except for one thing: scipy forms the stage
combinations, the error estimates and the norms with BLAS (``np.dot``, ``np.linalg.norm``),
whose order of summation depends on the BLAS kernel and the CPU; here they are summed in
index order.  Against scipy with its sums in index order the results are identical bit for
bit (steps, nfev, states, interpolants, event times; ``tests/test_dopri.py``).  Against the
installed scipy they differ by the rounding of those sums: the error estimate is a strongly
cancelling combination of the stages (about 1e-11 of their size at rtol 1e-11, and nothing but
rounding where the local error is at round-off level), so its relative rounding noise is large
and the step times differ by up to ~1e-4 relatively, while the number of steps, nfev, the
solution (~1e-13) and the event times (~1e-14 s) agree -- as scipy's own results differ
between two BLAS builds.

Compilation and call cost: :func:`integrate` is compiled once (about 8 s of CPU on a fresh
install, cached on disk; it does not depend on the functions passed), each right-hand side and
event function separately and cached by its own module.  A call costs ~20 us plus the steps.

Interface
---------
The right-hand side and the event functions are numba-compiled functions of one signature,
:data:`FUNC_SIG`, ``f(t, y, args, out) -> None``: they write into ``out`` (no allocation per
call, the fastest form): ``out[:] = dy/dt`` for the right-hand side, ``out[:] = (g_0, ...,
g_{k-1})`` -- all event values at once -- for the events.  ``args`` is a float64 array of
parameters (pack integer modes as floats).  They are passed to the compiled integrator as
first-class functions: :func:`integrate` is compiled once, for all of them, and cached on
disk (numba cannot cache a function specialised on dispatcher arguments: it recompiled the
integrator in every process).  Any ``@numba.njit`` function that accepts these argument types
will do (it is compiled for :data:`FUNC_SIG` on first use; ``cache=True`` keeps it).
:func:`compiled` wraps it in a :class:`CompiledFunction` once; passing a bare dispatcher
works too but costs ~40 us per function and call.

:func:`solve` is the Python entry point (argument checks, a scipy-like result with an
:class:`OdeSolution`-like dense solution); :func:`integrate` is the compiled kernel itself.

Status codes: 0 end of the interval reached, 1 a terminal event, -1 step size too small or a
non-finite step/state, -2 the budget of right-hand-side evaluations ``max_nfev`` is used up,
-3 an event could not be located (NaN event value, no sign change on the interpolant, or no
convergence: the cases in which scipy's brentq raises).

Differences from ``solve_ivp``: forward integration only (``t_end > t0``), no ``t_eval``, the
events are one function with all values, an event that never occurred has ``y_events`` of
shape (0, n) (scipy: (0,)), and the failures scipy raises for (-3) or that run until a budget
stops them (a NaN initial step) end with a status.  Among events located at exactly the same
time in one step the order is the events' order (scipy's argsort leaves it unspecified).
"""

from __future__ import annotations

import importlib.util
import math
import sys
import warnings

import numba
import numpy as np
from numba import types
from numba.experimental import function_type as _function_type
from numba.extending import typeof_impl


def _scipy_tableau():
    """scipy's module ``scipy.integrate._ivp.dop853_coefficients``, without ``scipy.integrate``.

    Importing it by name would import the package ``scipy.integrate`` first (solve_ivp, the
    quadratures, scipy.optimize, scipy.special: about 0.3 s, a third of a short command's
    run), none of which this integrator uses; the file itself imports only numpy.
    """
    name = "scipy.integrate._ivp.dop853_coefficients"
    if name in sys.modules:
        return sys.modules[name]
    try:
        scipy_dir = importlib.util.find_spec("scipy").submodule_search_locations[0]
        spec = importlib.util.spec_from_file_location(
            "granlib._dop853_coefficients",
            f"{scipy_dir}/integrate/_ivp/dop853_coefficients.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    except (AttributeError, ImportError, OSError, TypeError):  # an unusual install
        return importlib.import_module(name)
    return module


_coefficients = _scipy_tableau()

__all__ = ["FUNC_SIG", "solve", "integrate", "compiled", "CompiledFunction", "no_events",
           "DopriResult", "DenseSolution", "STATUS_MESSAGES", "EPS"]

#: Machine epsilon of float64 (scipy's ``EPS``): the root finder's tolerances are 4 EPS and the
#: smallest rtol is 100 EPS.
EPS = float(np.finfo(float).eps)

#: Signature of the right-hand side and of the event functions: ``f(t, y, args, out)``.
FUNC_SIG = types.void(types.float64, types.float64[::1], types.float64[::1],
                      types.float64[::1])
_FUNC = types.FunctionType(FUNC_SIG)

#: scipy's step-size controller constants (rk.py).
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
_ERROR_EXPONENT = -1.0 / 8.0  # -1 / (error estimator order 7 + 1)
_INITIAL_EXPONENT = 1.0 / 8.0

_N_STAGES = _coefficients.N_STAGES  # 12
_N_EXTENDED = _coefficients.N_STAGES_EXTENDED  # 16
_N_POLY = _coefficients.INTERPOLATOR_POWER  # 7
_A = np.array(_coefficients.A, dtype=np.float64)  # a copy
_B = np.array(_coefficients.B, dtype=np.float64)  # a copy
_C = np.array(_coefficients.C, dtype=np.float64)  # a copy
_E3 = np.array(_coefficients.E3, dtype=np.float64)  # a copy
_E5 = np.array(_coefficients.E5, dtype=np.float64)  # a copy
_D = np.array(_coefficients.D, dtype=np.float64)  # a copy

_BRENT_TOL = 4.0 * EPS  # scipy's solve_event_equation: xtol = rtol = 4 eps
_BRENT_ITER = 100  # brentq's default maxiter

#: The status codes of :func:`integrate` and :func:`solve` in words.
STATUS_MESSAGES = {
    0: "The solver successfully reached the end of the integration interval.",
    1: "A termination event occurred.",
    -1: "Required step size is less than spacing between numbers (or the step or the state "
        "is not finite).",
    -2: "The budget of right-hand-side evaluations is used up.",
    -3: "An event could not be located (NaN event value, no sign change on the interpolant, "
        "or no convergence of the root finder).",
}

# error_model "numpy": a division by zero gives inf or nan as in scipy (numba would raise)
_NOPYTHON = dict(cache=True, nogil=True, error_model="numpy")


class CompiledFunction:
    """A numba function ``f(t, y, args, out)`` prepared as a first-class argument of
    :func:`integrate`.

    numba converts a dispatcher passed where a first-class function is expected by looking
    up its compiled addresses at every call, about 40 us per argument; this holder looks them
    up once.  The compiled code calls the function through its native entry point, so an
    exception it raises (a ``ZeroDivisionError`` under numba's default error model)
    propagates out of :func:`integrate` as it would out of solve_ivp.  Get one with
    :func:`compiled` (which memoises).

    Parameters
    ----------
    dispatcher : numba dispatcher
        The function; it is compiled for :data:`FUNC_SIG` here if it is not yet.
    """

    __slots__ = ("dispatcher", "_address", "_jit_address")

    def __init__(self, dispatcher):
        if not isinstance(dispatcher, numba.core.registry.CPUDispatcher):
            raise TypeError(f"expected a numba.njit function f(t, y, args, out), got "
                            f"{dispatcher!r}")
        self.dispatcher = dispatcher
        self._address = _function_type._get_wrapper_address(dispatcher, FUNC_SIG)
        self._jit_address = _numba_jit_address(dispatcher, FUNC_SIG)

    def __wrapper_address__(self):
        return self._address

    def __repr__(self):
        return f"CompiledFunction({self.dispatcher!r})"


@typeof_impl.register(CompiledFunction)
def _typeof_compiled(val, c):
    return _FUNC


# numba unboxes a first-class function argument by calling, by name, this module-level
# function of numba.experimental.function_type for its native entry point; it knows only
# dispatchers and would give a CompiledFunction none (calls would then go through the C
# wrapper, which prints and swallows exceptions).  Extend it to CompiledFunction.
_numba_jit_address = _function_type._get_jit_address


def _jit_address(func, sig):
    if type(func) is CompiledFunction:
        return func._jit_address
    return _numba_jit_address(func, sig)


_function_type._get_jit_address = _jit_address


_COMPILED = {}  # id(dispatcher) -> CompiledFunction (which keeps the dispatcher alive)


def compiled(func):
    """The :class:`CompiledFunction` of a numba function (memoised per function)."""
    if type(func) is CompiledFunction:
        return func
    # by id: hashing a dispatcher costs ~10 us; the entry holds the dispatcher, so the id
    # cannot be reused while it is in the table
    result = _COMPILED.get(id(func))
    if result is None or result.dispatcher is not func:
        result = _COMPILED[id(func)] = CompiledFunction(func)
    return result


@numba.njit(FUNC_SIG, **_NOPYTHON)
def no_events(t, y, args, out):
    """The event function of a run without events (``out`` has length 0)."""
    return


# --- small helpers with Python's / NumPy's semantics -------------------------------------

@numba.njit(**_NOPYTHON)
def _py_min(a, b):
    """Python's ``min(a, b)``: ``a`` unless ``b < a`` (NaN handling included)."""
    return b if b < a else a


@numba.njit(**_NOPYTHON)
def _py_max(a, b):
    """Python's ``max(a, b)``: ``a`` unless ``b > a``."""
    return b if b > a else a


@numba.njit(**_NOPYTHON)
def _np_maximum(a, b):
    """``np.maximum``: NaN if either is NaN."""
    if a != a:
        return a
    return a if a >= b else b


@numba.njit(**_NOPYTHON)
def _sqnorm(x):
    """Squared Euclidean norm as ``np.linalg.norm(x) ** 2`` (sqrt, then squared)."""
    s = 0.0
    for i in range(x.size):
        s += x[i] * x[i]
    r = math.sqrt(s)
    return r * r


@numba.njit(**_NOPYTHON)
def _rms(x):
    """scipy's RMS norm ``np.linalg.norm(x) / sqrt(x.size)``."""
    s = 0.0
    for i in range(x.size):
        s += x[i] * x[i]
    return math.sqrt(s) / math.sqrt(x.size)


@numba.njit(**_NOPYTHON)
def _all_finite(x):
    for i in range(x.size):
        if not math.isfinite(x[i]):
            return False
    return True


# (array copies are loops: numba compiles a slice assignment slowly, ~1 s each)

@numba.njit(**_NOPYTHON)
def _copy(src, dst):
    for i in range(src.size):
        dst[i] = src[i]


@numba.njit(**_NOPYTHON)
def _grow1(a, size):
    b = np.empty(size, a.dtype)
    for i in range(a.shape[0]):
        b[i] = a[i]
    return b


@numba.njit(**_NOPYTHON)
def _grow2(a, size):
    b = np.empty((size, a.shape[1]), a.dtype)
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            b[i, j] = a[i, j]
    return b


@numba.njit(**_NOPYTHON)
def _grow3(a, size):
    b = np.empty((size, a.shape[1], a.shape[2]), a.dtype)
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            for k in range(a.shape[2]):
                b[i, j, k] = a[i, j, k]
    return b


# --- the method ---------------------------------------------------------------------------

@numba.njit(**_NOPYTHON)
def _initial_step(rhs, t0, y0, f0, args, t_bound, max_step, rtol, atol, scale, work, f1):
    """scipy's ``select_initial_step`` (Hairer, Nørsett & Wanner, Sec. II.4) for order 7 of
    the error estimator, integrating forward; evaluates the right-hand side once (s)."""
    n = y0.size
    interval = abs(t_bound - t0)
    for i in range(n):
        scale[i] = atol[i] + abs(y0[i]) * rtol[i]
    for i in range(n):
        work[i] = y0[i] / scale[i]
    d0 = _rms(work)
    for i in range(n):
        work[i] = f0[i] / scale[i]
    d1 = _rms(work)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = _py_min(h0, interval)
    for i in range(n):
        work[i] = y0[i] + h0 * f0[i]
    rhs(t0 + h0, work, args, f1)
    for i in range(n):
        work[i] = (f1[i] - f0[i]) / scale[i]
    d2 = _rms(work) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = _py_max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / _py_max(d1, d2)) ** _INITIAL_EXPONENT
    h = 100 * h0
    h = _py_min(h, h1)
    h = _py_min(h, interval)
    return _py_min(h, max_step)


@numba.njit(**_NOPYTHON)
def _rk_step(rhs, t, y, h, args, K, ystage, y_new):
    """One step attempt: stages 1..11 into ``K[1:12]`` (``K[0]`` holds f(t, y)), the
    8th-order end state into ``y_new`` and f(t + h, y_new) into ``K[12]``."""
    n = y.size
    for s in range(1, _N_STAGES):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * _A[s, j]
            ystage[i] = y[i] + acc * h
        rhs(t + _C[s] * h, ystage, args, K[s])
    for i in range(n):
        acc = 0.0
        for j in range(_N_STAGES):
            acc += K[j, i] * _B[j]
        y_new[i] = y[i] + h * acc
    rhs(t + h, y_new, args, K[_N_STAGES])


@numba.njit(**_NOPYTHON)
def _error_norm(K, h, y, y_new, rtol, atol, e5, e3):
    """scipy's DOP853 error norm (the 5th-order estimate corrected by the 3rd-order one)."""
    n = y.size
    for i in range(n):
        scale = atol[i] + _np_maximum(abs(y[i]), abs(y_new[i])) * rtol[i]
        a5 = 0.0
        a3 = 0.0
        for j in range(_N_STAGES + 1):
            a5 += K[j, i] * _E5[j]
            a3 += K[j, i] * _E3[j]
        e5[i] = a5 / scale
        e3[i] = a3 / scale
    n5 = _sqnorm(e5)
    n3 = _sqnorm(e3)
    if n5 == 0 and n3 == 0:
        return 0.0
    denom = n5 + 0.01 * n3
    return abs(h) * n5 / math.sqrt(denom * n)


@numba.njit(**_NOPYTHON)
def _dense_coefficients(rhs, t_old, y_old, y_new, h, args, K, ystage, F):
    """The three extra stages (into ``K[13:16]``) and the interpolant's coefficient rows
    ``F[0:7]`` of the step of size ``h`` from ``(t_old, y_old)`` to ``y_new``."""
    n = y_old.size
    for s in range(_N_STAGES + 1, _N_EXTENDED):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * _A[s, j]
            ystage[i] = y_old[i] + acc * h
        rhs(t_old + _C[s] * h, ystage, args, K[s])
    for i in range(n):
        delta = y_new[i] - y_old[i]
        F[0, i] = delta
        F[1, i] = h * K[0, i] - delta
        F[2, i] = 2 * delta - h * (K[_N_STAGES, i] + K[0, i])
    for r in range(_N_POLY - 3):
        for i in range(n):
            acc = 0.0
            for j in range(_N_EXTENDED):
                acc += _D[r, j] * K[j, i]
            F[3 + r, i] = h * acc


@numba.njit(**_NOPYTHON)
def _dense_at(t, t_old, h, y_old, F, out):
    """The interpolant at ``t`` into ``out``, with the operations of scipy's
    ``Dop853DenseOutput`` (alternating factors x and 1 - x)."""
    x = (t - t_old) / h
    n = y_old.size
    for i in range(n):
        out[i] = 0.0
    for k in range(_N_POLY):
        row = _N_POLY - 1 - k
        fac = x if k % 2 == 0 else 1 - x
        for i in range(n):
            out[i] += F[row, i]
            out[i] *= fac
    for i in range(n):
        out[i] += y_old[i]


@numba.njit(**_NOPYTHON)
def dense_value(ts, ys, hs, F, t):
    """The interpolant of a solution (:class:`DenseSolution`'s arrays) at one finite time
    ``t``: the segment as ``numpy.searchsorted`` finds it (clipped to the first and last),
    then :func:`_dense_at` -- the operations of the array path, so the same bits."""
    seg = np.searchsorted(ts, t) - 1
    if seg < 0:
        seg = 0
    elif seg > hs.size - 1:
        seg = hs.size - 1
    out = np.empty(ys.shape[1])
    _dense_at(t, ts[seg], hs[seg], ys[seg], F[seg], out)
    return out


@numba.njit(**_NOPYTHON)
def _event_value(events, which, t, t_old, h, y_old, F, args, ywork, gwork):
    _dense_at(t, t_old, h, y_old, F, ywork)
    events(t, ywork, args, gwork)
    return gwork[which]


# The samples of granlib.solvers.integrators.missed_crossing_compiled: at module level with its
# signature, so that numba caches it on disk once (a function compiled inside another is a
# new closure in every process: compiled again each time, some 2 s per process).
_SCAN_SIGNATURE = types.Tuple((types.int64,) * 4 + (types.float64,) * 2)(
    _FUNC, types.float64[::1], types.float64[:, ::1], types.float64[::1],
    types.float64[:, :, ::1], types.float64, types.float64, types.int64, types.float64[::1],
    types.int64[::1], types.float64[::1], types.float64[::1], types.float64, types.int64,
    types.int64, types.int64, types.int64)


@numba.njit(_SCAN_SIGNATURE, **_NOPYTHON)
def scan_checks(events_fn, ts, ys, hs, F, t0, t_end, samples, args, idx, sign, offset,
                tol, seg0, j0, c0, n_events):
    """The first sample (``samples`` per step, as np.linspace places them) on (t0, t_end]
    of a dense solution (``ts, ys, hs, F`` of :class:`DenseSolution`) at which some check
    ``g = sign * event[idx] - offset`` is below ``-tol``, from the position (seg0, j0, c0)
    on: ``(found, seg, j, c, t_prev, t_sample)``."""
    y = np.empty(ys.shape[1])
    out = np.empty(n_events)
    seg = seg0
    while True:
        a = ts[seg]
        if a >= t_end:
            return 0, seg, 0, 0, 0.0, 0.0
        b = ts[seg + 1] if seg + 1 < ts.size and ts[seg + 1] < t_end else t_end
        step = (b - a) / samples
        start = j0 if seg == seg0 else 1
        if start > 1:
            prev = (start - 1) * step + a
        else:
            prev = a if seg > 0 else t0
        for j in range(start, samples + 1):
            t = b if j == samples else j * step + a
            _dense_at(t, ts[seg], hs[seg], ys[seg], F[seg], y)
            events_fn(t, y, args, out)
            first = c0 if (seg == seg0 and j == start) else 0
            for c in range(first, idx.size):
                if sign[c] * out[idx[c]] - offset[c] < -tol:
                    return 1, seg, j, c, prev, t
            prev = t
        if b >= t_end:
            return 0, seg, 0, 0, 0.0, 0.0
        seg += 1



@numba.njit(**_NOPYTHON)
def _brentq(events, which, xa, xb, t_old, h, y_old, F, args, ywork, gwork):
    """Root of event ``which`` on the interpolant in [xa, xb]: the algorithm of scipy's C
    ``brentq`` (Brent 1973, via Harris's implementation) with xtol = rtol = 4 eps and 100
    iterations.  Returns ``(root, flag)``: flag 0 converged, 1 NaN value, 2 no sign change,
    3 no convergence (the cases in which scipy raises)."""
    xtol = _BRENT_TOL
    rtol = _BRENT_TOL
    xpre = xa
    xcur = xb
    xblk = 0.0
    fblk = 0.0
    spre = 0.0
    scur = 0.0
    fpre = _event_value(events, which, xpre, t_old, h, y_old, F, args, ywork, gwork)
    if fpre != fpre:
        return xpre, 1
    fcur = _event_value(events, which, xcur, t_old, h, y_old, F, args, ywork, gwork)
    if fcur != fcur:
        return xcur, 1
    if fpre * fcur > 0:
        return 0.0, 2
    if fpre == 0:
        return xpre, 0
    if fcur == 0:
        return xcur, 0
    for _ in range(_BRENT_ITER):
        if fpre != 0 and fcur != 0 and (np.signbit(fpre) != np.signbit(fcur)):
            xblk = xpre
            fblk = fpre
            spre = xcur - xpre
            scur = spre
        if abs(fblk) < abs(fcur):
            xpre = xcur
            xcur = xblk
            xblk = xpre
            fpre = fcur
            fcur = fblk
            fblk = fpre
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return xcur, 0
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                # secant through the two latest points
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                # inverse quadratic interpolation through the three points
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            limit = abs(spre)
            other = 3 * abs(sbis) - delta
            if other < limit:
                limit = other
            if 2 * abs(stry) < limit:
                spre = scur
                scur = stry
            else:
                spre = sbis
                scur = sbis
        else:
            spre = sbis
            scur = sbis
        xpre = xcur
        fpre = fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur = _event_value(events, which, xcur, t_old, h, y_old, F, args, ywork, gwork)
        if fcur != fcur:
            return xcur, 1
    return xcur, 3


@numba.njit((_FUNC, _FUNC, types.float64, types.float64, types.float64[::1],
             types.float64[::1], types.float64[::1], types.float64[::1], types.float64,
             types.float64, types.float64[::1], types.int64[::1], types.int64), **_NOPYTHON)
def integrate(rhs, events, t0, t_end, y0, args, rtol, atol, max_step, first_step,
              directions, terminal, max_nfev):
    """Integrate ``y' = rhs(t, y)`` from ``t0`` to ``t_end`` (> t0) with DOP853 and events.

    The compiled kernel behind :func:`solve`; it checks no arguments (do that first, as
    :func:`solve` does) and can be called from other compiled code.

    Parameters
    ----------
    rhs, events : first-class functions of signature :data:`FUNC_SIG`
        ``rhs(t, y, args, out)`` writes dy/dt into ``out``; ``events(t, y, args, out)``
        writes the values of all ``k = directions.size`` event functions into ``out``.
    t0, t_end : float
        Start and end of the interval (s), ``t_end > t0``.
    y0 : ndarray, shape (n,)
        Initial state (finite).
    args : ndarray
        Parameters passed unchanged to ``rhs`` and ``events``.
    rtol, atol : ndarray, shape (n,)
        Relative and absolute tolerances per component (rtol >= 100 eps, atol >= 0).
    max_step : float
        Largest step (s), ``inf`` for none.
    first_step : float
        Initial step (s); 0 to choose it as scipy does.
    directions : ndarray, shape (k,)
        Direction of each event: +1 (g rises through 0), -1 (falls), 0 (either).
    terminal : ndarray of int64, shape (k,)
        0 for a non-terminal event, m >= 1 to stop at its m-th occurrence (scipy's
        ``terminal`` attribute: True is 1).
    max_nfev : int
        Budget of right-hand-side evaluations; status -2 once a step would exceed it.

    Returns
    -------
    status : int
        See the module's status codes.
    nfev : int
        Right-hand-side evaluations (counted as scipy counts them, the dense output's three
        extra stages per step included).
    ts : ndarray, shape (m + 1,)
        ``t0``, the accepted step ends and, after a terminal event, the event time (s).
    ys : ndarray, shape (m + 1, n)
        The states at ``ts``.
    hs : ndarray, shape (m,)
        Size of the step (s) whose interpolant covers ``[ts[i], ts[i + 1]]`` (the last one
        is longer than the segment after a terminal event).
    F : ndarray, shape (m, 7, n)
        The interpolants' coefficient rows (see :class:`DenseSolution`).
    ev_which : ndarray of int64, shape (e,)
        Index of the event of each recorded occurrence, in the order scipy records them.
    ev_t : ndarray, shape (e,)
        Times of the occurrences (s).
    ev_y : ndarray, shape (e, n)
        States at the occurrences (from the interpolant).
    """
    n = y0.size
    n_ev = directions.size
    t_bound = t_end

    K = np.empty((_N_EXTENDED, n))
    ystage = np.empty(n)
    y = y0.copy()
    y_new = np.empty(n)
    e5 = np.empty(n)
    e3 = np.empty(n)
    scale = np.empty(n)
    f1 = np.empty(n)
    Fstep = np.empty((_N_POLY, n))
    ywork = np.empty(n)
    g = np.empty(n_ev)
    g_new = np.empty(n_ev)
    gwork = np.empty(n_ev)
    count = np.zeros(n_ev, np.int64)
    active = np.empty(n_ev, np.int64)
    roots = np.empty(n_ev)

    cap = 64
    ts = np.empty(cap)
    ys = np.empty((cap, n))
    hs = np.empty(cap)
    Fs = np.empty((cap, _N_POLY, n))
    n_pts = 1
    ts[0] = t0
    _copy(y0, ys[0])
    ev_cap = 16
    ev_which = np.empty(ev_cap, np.int64)
    ev_t = np.empty(ev_cap)
    ev_y = np.empty((ev_cap, n))
    n_rec = 0

    status = 2  # running
    nfev = 0
    h_abs = 0.0
    if max_nfev < 2:
        status = -2
    else:
        rhs(t0, y, args, K[0])
        nfev += 1
        if first_step > 0:
            h_abs = first_step
        else:
            h_abs = _initial_step(rhs, t0, y, K[0], args, t_bound, max_step, rtol, atol,
                                  scale, ywork, f1)
            nfev += 1
        if n_ev > 0:
            events(t0, y0, args, g)

    t = t0
    while status == 2:
        # ---- one accepted step (scipy's RungeKutta._step_impl)
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_try = max_step
        elif h_abs < min_step:
            h_try = min_step
        else:
            h_try = h_abs
        accepted = False
        rejected = False
        h = 0.0
        t_new = t
        while not accepted:
            if h_try < min_step or not math.isfinite(h_try):
                status = -1
                break
            t_new = t + h_try
            if t_new - t_bound > 0:
                t_new = t_bound
            h = t_new - t
            h_try = abs(h)
            if nfev + _N_STAGES > max_nfev:
                status = -2
                break
            _rk_step(rhs, t, y, h, args, K, ystage, y_new)
            nfev += _N_STAGES
            err = _error_norm(K, h, y, y_new, rtol, atol, e5, e3)
            if err < 1:
                if err == 0:
                    factor = MAX_FACTOR
                else:
                    factor = _py_min(MAX_FACTOR, SAFETY * err ** _ERROR_EXPONENT)
                if rejected:
                    factor = _py_min(1.0, factor)
                h_try *= factor
                accepted = True
            else:
                h_try *= _py_max(MIN_FACTOR, SAFETY * err ** _ERROR_EXPONENT)
                rejected = True
        if not accepted:
            break
        if not _all_finite(y_new):
            status = -1
            break
        if nfev + 3 > max_nfev:
            status = -2
            break
        t_old = t
        # interpolant of the step: needs y_old = y, f_old = K[0], f_new = K[12]
        _dense_coefficients(rhs, t_old, y, y_new, h, args, K, ystage, Fstep)
        nfev += 3
        t = t_new
        h_abs = h_try
        if t - t_bound >= 0:
            status = 0
        t_out = t
        terminate = False
        # ---- events (scipy's find_active_events and handle_events)
        if n_ev > 0:
            events(t, y_new, args, g_new)
            n_act = 0
            for e in range(n_ev):
                up = g[e] <= 0 and g_new[e] >= 0
                down = g[e] >= 0 and g_new[e] <= 0
                d = directions[e]
                if (up and d > 0) or (down and d < 0) or ((up or down) and d == 0):
                    active[n_act] = e
                    n_act += 1
            if n_act > 0:
                failed = False
                for a in range(n_act):
                    e = active[a]
                    count[e] += 1
                    root, flag = _brentq(events, e, t_old, t, t_old, h, y, Fstep, args,
                                         ywork, gwork)
                    if flag != 0:
                        failed = True
                        break
                    roots[a] = root
                if failed:
                    status = -3
                    break
                for a in range(n_act):
                    e = active[a]
                    if terminal[e] > 0 and count[e] >= terminal[e]:
                        terminate = True
                if terminate:
                    # by time (stable: ties keep the event order), cut after the first
                    # terminal one
                    for a in range(1, n_act):
                        ka = active[a]
                        ra = roots[a]
                        b = a - 1
                        while b >= 0 and roots[b] > ra:
                            active[b + 1] = active[b]
                            roots[b + 1] = roots[b]
                            b -= 1
                        active[b + 1] = ka
                        roots[b + 1] = ra
                    for a in range(n_act):
                        e = active[a]
                        if terminal[e] > 0 and count[e] >= terminal[e]:
                            n_act = a + 1
                            break
                for a in range(n_act):
                    if n_rec == ev_cap:
                        ev_cap *= 2
                        ev_which = _grow1(ev_which, ev_cap)
                        ev_t = _grow1(ev_t, ev_cap)
                        ev_y = _grow2(ev_y, ev_cap)
                    ev_which[n_rec] = active[a]
                    ev_t[n_rec] = roots[a]
                    _dense_at(roots[a], t_old, h, y, Fstep, ev_y[n_rec])
                    n_rec += 1
                if terminate:
                    status = 1
                    t_out = roots[n_act - 1]
            for e in range(n_ev):
                g[e] = g_new[e]
        # ---- output: the point and the step's interpolant
        if n_pts > 1 and ts[n_pts - 1] == t_out:
            # scipy drops a terminal point equal to the last one, and its interpolant
            _copy(y_new, y)
            continue
        if n_pts == cap:
            cap *= 2
            ts = _grow1(ts, cap)
            ys = _grow2(ys, cap)
            hs = _grow1(hs, cap)
            Fs = _grow3(Fs, cap)
        hs[n_pts - 1] = h
        for r in range(_N_POLY):
            _copy(Fstep[r], Fs[n_pts - 1, r])
        ts[n_pts] = t_out
        if terminate:
            _dense_at(t_out, t_old, h, y, Fstep, ys[n_pts])
        else:
            _copy(y_new, ys[n_pts])
        n_pts += 1
        _copy(y_new, y)
        _copy(K[_N_STAGES], K[0])  # FSAL: f(t_new, y_new) is the next step's first stage
    return (status, nfev, ts[:n_pts], ys[:n_pts], hs[:n_pts - 1], Fs[:n_pts - 1],
            ev_which[:n_rec], ev_t[:n_rec], ev_y[:n_rec])


class DenseSolution:
    """The continuous solution over all steps, like scipy's ``OdeSolution``.

    ``sol(t)`` returns the state at ``t`` (s): shape (n,) for a scalar, (n, len(t)) for an
    array.  The step ``i`` covers ``[ts[i], ts[i + 1]]`` (a time on a boundary belongs to the
    earlier step; times outside ``[ts[0], ts[-1]]`` are extrapolated from the first or last
    step, as scipy does), where with ``x = (t - ts[i]) / hs[i]``

    .. math::

        \\begin{aligned}
        y(t) &= y_i + x(F_0 + (1-x)(F_1 \\\\
             &\\quad + x(F_2 + (1-x)(F_3 \\\\
             &\\quad + x(F_4 + (1-x)(F_5 \\\\
             &\\quad + x F_6)))))),
        \\end{aligned}

    evaluated in that nesting (scipy's ``Dop853DenseOutput``).

    Parameters
    ----------
    ts : ndarray, shape (m + 1,)
        Output times (s).
    ys : ndarray, shape (m + 1, n)
        States at ``ts``.
    hs : ndarray, shape (m,)
        Size of each step (s).
    F : ndarray, shape (m, 7, n)
        Coefficient rows of each step's interpolant.
    """

    def __init__(self, ts, ys, hs, F):
        self.ts = ts
        self.ys = ys
        self.hs = hs
        self.F = F
        self.n_segments = hs.size
        self.t_min = ts[0]
        self.t_max = ts[-1]

    def __call__(self, t):
        if type(t) is float and self.n_segments and math.isfinite(t):
            # one instant (a root finder's probe): compiled, some 40 times quicker
            return dense_value(self.ts, self.ys, self.hs, self.F, t)
        t = np.asarray(t, dtype=float)
        if t.ndim > 1:
            raise ValueError("`t` must be a float or a 1-D array.")
        scalar = t.ndim == 0
        tt = np.atleast_1d(t)
        if self.n_segments == 0:
            out = np.repeat(self.ys[0][:, None], tt.size, axis=1)
            return out[:, 0] if scalar else out
        seg = np.searchsorted(self.ts, tt, side="left") - 1
        np.clip(seg, 0, self.n_segments - 1, out=seg)
        x = ((tt - self.ts[seg]) / self.hs[seg])[:, None]
        F = self.F[seg]
        y = np.zeros((tt.size, self.ys.shape[1]))
        for k in range(_N_POLY):
            y += F[:, _N_POLY - 1 - k]
            y *= x if k % 2 == 0 else 1 - x
        y += self.ys[seg]
        return y[0] if scalar else y.T


class DopriResult:
    """Outcome of :func:`solve`, shaped like scipy's ``OdeResult``.

    Attributes
    ----------
    t : ndarray, shape (m + 1,)
        ``t0``, the accepted step ends and, after a terminal event, the event time (s).
    y : ndarray, shape (n, m + 1)
        States at ``t``.
    sol : DenseSolution
        The continuous solution.
    t_events : list of ndarray
        Times (s) of each event's recorded occurrences.
    y_events : list of ndarray, shape (count, n)
        States at them.
    nfev : int
        Right-hand-side evaluations.
    status : int
        0, 1, -1, -2 or -3 (see :data:`STATUS_MESSAGES`).
    message : str
        The status in words.
    success : bool
        ``status >= 0``.
    """

    __slots__ = ("t", "y", "sol", "t_events", "y_events", "nfev", "njev", "nlu", "status",
                 "message", "success")

    def __init__(self, t, y, sol, t_events, y_events, nfev, status):
        self.t = t
        self.y = y
        self.sol = sol
        self.t_events = t_events
        self.y_events = y_events
        self.nfev = nfev
        self.njev = 0
        self.nlu = 0
        self.status = status
        self.message = STATUS_MESSAGES[status]
        self.success = status >= 0

    def __repr__(self):
        return (f"DopriResult(status={self.status}, nfev={self.nfev}, "
                f"steps={self.t.size - 1}, t_end={self.t[-1]!r})")


def _tolerance(value, name, n):
    if type(value) is float or type(value) is int:
        if not math.isfinite(value):
            raise ValueError(f"`{name}` must be finite, got {value!r}.")
        return np.full(n, float(value))
    arr = np.asarray(value, dtype=float)
    if arr.ndim > 1 or (arr.ndim == 1 and arr.shape != (n,)):
        raise ValueError(f"`{name}` has wrong shape: expected a scalar or shape ({n},).")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"`{name}` must be finite, got {value!r}.")
    return np.array(np.broadcast_to(arr, (n,)), dtype=np.float64)


def solve(rhs, t_span, y0, args=None, events=None, directions=None, terminal=None,
          rtol=1e-3, atol=1e-6, max_step=np.inf, first_step=None, max_nfev=2**62):
    """Solve an initial value problem with the compiled DOP853 (scipy's semantics).

    Equivalent to ``scipy.integrate.solve_ivp(fun, t_span, y0, method="DOP853",
    dense_output=True, events=[...], rtol=rtol, atol=atol, max_step=max_step)`` for forward
    integration, with the event functions combined into one.

    Parameters
    ----------
    rhs : numba dispatcher
        ``rhs(t, y, args, out)`` writing dy/dt into ``out`` (signature :data:`FUNC_SIG`).
    t_span : (float, float)
        ``(t0, t_end)`` (s), ``t_end > t0``.
    y0 : array_like, shape (n,)
        Initial state, finite.
    args : array_like of float, optional
        Parameters passed to ``rhs`` and ``events`` (a float64 array; default empty).
    events : numba dispatcher, optional
        ``events(t, y, args, out)`` writing the values of all k event functions into ``out``.
    directions : array_like, shape (k,), optional
        Each event's direction (+1, -1 or 0, scipy's ``direction``); default all 0.  Its
        length is the number of events.
    terminal : array_like of bool or int, shape (k,), optional
        scipy's ``terminal`` per event: False/0 non-terminal, True/1 stop at the first
        occurrence, m stop at the m-th; default all non-terminal.
    rtol, atol : float or array_like, shape (n,)
        Tolerances; an ``rtol`` below 100 eps is raised to it with a warning, as scipy does.
    max_step : float
        Largest step (s), default unbounded.
    first_step : float, optional
        Initial step (s); default chosen as scipy does.
    max_nfev : int
        Budget of right-hand-side evaluations (status -2 once a step would exceed it).

    Returns
    -------
    DopriResult

    Raises
    ------
    ValueError
        Non-finite or non-1-D ``y0``, ``t_end <= t0``, non-finite tolerances or negative
        ``atol``, ``max_step <= 0``, a bad ``first_step``, mismatched event arrays.
    """
    t0, t_end = map(float, t_span)
    if not (math.isfinite(t0) and math.isfinite(t_end)):
        raise ValueError(f"`t_span` must be finite, got {t_span!r}.")
    if not t_end > t0:
        raise ValueError(f"`t_span` must have t_end > t0 (forward integration), got "
                         f"{t_span!r}.")
    y0 = np.asarray(y0)
    if np.iscomplexobj(y0):
        raise ValueError("`y0` must be real.")
    y0 = np.array(y0, dtype=np.float64)
    if y0.ndim != 1 or y0.size == 0:
        raise ValueError(f"`y0` must be a non-empty 1-D array, got shape {y0.shape}.")
    if not math.isfinite(y0.sum()) and not np.all(np.isfinite(y0)):
        raise ValueError(f"`y0` must be finite, got {y0!r}.")
    n = y0.size
    rtol = _tolerance(rtol, "rtol", n)
    atol = _tolerance(atol, "atol", n)
    if atol.min() < 0:
        raise ValueError("`atol` must be non-negative.")
    if rtol.min() < 100 * EPS:
        warnings.warn(f"At least one element of `rtol` is too small. Setting "
                      f"`rtol = np.maximum(rtol, {100 * EPS})`.", stacklevel=2)
        rtol = np.maximum(rtol, 100 * EPS)
    max_step = float(max_step)
    if not max_step > 0:
        raise ValueError("`max_step` must be positive.")
    if first_step is None:
        first_step = 0.0
    else:
        first_step = float(first_step)
        if not first_step > 0:
            raise ValueError("`first_step` must be positive.")
        if first_step > t_end - t0:
            raise ValueError("`first_step` exceeds bounds.")
    args = (np.empty(0) if args is None
            else np.ascontiguousarray(np.asarray(args, dtype=np.float64).ravel()))
    if events is None:
        if directions is not None and np.size(directions) > 0:
            raise ValueError("`directions` given without `events`.")
        events = no_events
        directions = np.empty(0)
        terminal_arr = np.empty(0, np.int64)
    else:
        if directions is None:
            raise ValueError("`directions` is needed with `events` (its length is the "
                             "number of events).")
        directions = np.ascontiguousarray(np.asarray(directions, dtype=np.float64).ravel())
        if not np.all(np.isfinite(directions)):
            raise ValueError("`directions` must be finite.")
        k = directions.size
        terminal = np.zeros(k) if terminal is None else np.asarray(terminal).ravel()
        if terminal.shape != (k,):
            raise ValueError(f"`terminal` must have the length of `directions` ({k}).")
        if np.any(terminal < 0) or np.any(terminal != np.round(terminal)):
            raise ValueError("`terminal` must be booleans or non-negative integers.")
        terminal_arr = np.ascontiguousarray(terminal.astype(np.int64))
    max_nfev = int(max_nfev)
    (status, nfev, ts, ys, hs, F, ev_which, ev_t, ev_y) = integrate(
        compiled(rhs), compiled(events), t0, t_end, y0, args, rtol, atol, max_step,
        first_step, directions, terminal_arr, max_nfev)
    k = directions.size
    if ev_which.size == 0:
        t_events = [ev_t] * k
        y_events = [ev_y] * k
    else:
        order = np.argsort(ev_which, kind="stable")
        ends = np.cumsum(np.bincount(ev_which, minlength=k)).tolist()
        starts = [0] + ends[:-1]
        t_sorted, y_sorted = ev_t[order], ev_y[order]
        t_events = [t_sorted[a:b] for a, b in zip(starts, ends, strict=True)]
        y_events = [y_sorted[a:b] for a, b in zip(starts, ends, strict=True)]
    return DopriResult(ts, ys.T, DenseSolution(ts, ys, hs, F), t_events, y_events, nfev,
                       status)
