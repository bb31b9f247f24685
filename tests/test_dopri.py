"""granlib.solvers.dopri (compiled DOP853 with events) against scipy's solve_ivp(method="DOP853").

Two comparisons:

* **exact** -- scipy with its BLAS sums replaced by sums in index order (``np.dot`` and
  ``np.linalg.norm`` in scipy's ``rk.py`` and ``common.py``, through :class:`_IndexOrderNumpy`),
  everything else scipy's own code: the step control, initial step, interpolant, event logic
  and brentq.  Same arithmetic, so the accepted steps, the dense output and the event times
  must agree to round-off (they agree bit for bit).
* **real** -- scipy as installed.  BLAS sums the stage combinations in another order; the
  error estimate is a heavily cancelling combination of the stages (its size is ~1e-11 of
  theirs at rtol 1e-11), so the rounding differences change the estimated error by ~1e-6
  relative and the step sizes by ~1e-8 relative.  The solution and the events then agree to
  the solver's accuracy, not to round-off -- bounds below.

The right-hand sides and event functions are numba functions; scipy calls the same compiled
functions (through :func:`_py`), so they are the same arithmetic on both sides.
"""

import math
import warnings

import numba
import numpy as np
import pytest
import scipy.integrate._ivp.common as ivp_common
import scipy.integrate._ivp.rk as ivp_rk
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis_profile import FUNCTION_FIXTURE
from scipy.integrate import solve_ivp

from granlib.models import single
from granlib.params import SinglePendulum
from granlib.solvers import dopri
from granlib.solvers.integrators import SURFACE_TOL

TOLERANCES = [(1e-11, 1e-12), (1e-6, 1e-8)]


# --- scipy with sums in index order ---------------------------------------------------------

class _IndexOrderLinalg:
    def __getattr__(self, name):
        return getattr(np.linalg, name)

    @staticmethod
    def norm(x):
        x = np.asarray(x, dtype=float).ravel()
        s = 0.0
        for v in x:
            s = s + v * v
        return math.sqrt(s)


class _IndexOrderNumpy:
    """numpy, except that ``dot`` and ``linalg.norm`` add their terms in index order."""

    linalg = _IndexOrderLinalg()

    def __getattr__(self, name):
        return getattr(np, name)

    @staticmethod
    def dot(a, b):
        a = np.asarray(a)
        b = np.asarray(b)
        if a.ndim == 2 and b.ndim == 1:  # (n, s) @ (s,)
            acc = np.zeros(a.shape[0])
            for j in range(a.shape[1]):
                acc = acc + a[:, j] * b[j]
            return acc
        if a.ndim == 2 and b.ndim == 2:  # (r, s) @ (s, n)
            acc = np.zeros((a.shape[0], b.shape[1]))
            for j in range(a.shape[1]):
                acc = acc + a[:, j, None] * b[j][None, :]
            return acc
        return np.dot(a, b)


@pytest.fixture
def index_order(monkeypatch):
    shim = _IndexOrderNumpy()
    monkeypatch.setattr(ivp_rk, "np", shim)
    monkeypatch.setattr(ivp_common, "np", shim)


# --- problems ------------------------------------------------------------------------------

@numba.njit
def linear_rhs(t, y, a, out):
    # y' = M y, M the 3 x 3 matrix in a (row major)
    for i in range(3):
        s = 0.0
        for j in range(3):
            s += a[3 * i + j] * y[j]
        out[i] = s


@numba.njit
def oscillator_rhs(t, y, a, out):
    # y'' + 2 zeta w y' + w^2 y = F cos(W t); a = (w, zeta, F, W)
    out[0] = y[1]
    out[1] = -2.0 * a[1] * a[0] * y[1] - a[0] * a[0] * y[0] + a[2] * math.cos(a[3] * t)


@numba.njit
def pendulum_rhs(t, y, a, out):
    # q'' = -(g / L) sin q - c q'; a = (g / L, c)
    out[0] = y[1]
    out[1] = -a[0] * math.sin(y[0]) - a[1] * y[1]


@numba.njit
def single_rhs(t, y, a, out):
    # granlib's single pendulum, Eq. (5), signs frozen: a = (packed parameters, sgn_x, sgn_z)
    n = a.size
    r = single.rhs(t, y, a[:n - 2], a[n - 2], a[n - 1])
    out[0] = r[0]
    out[1] = r[1]


@numba.njit
def state_events(t, y, a, out):
    # y_0, y_1 and y_0 - 0.5
    out[0] = y[0]
    out[1] = y[1]
    out[2] = y[0] - 0.5


@numba.njit
def single_events(t, y, a, out):
    # the events of granlib.models.single._events_phase for the plunging phase (sgn_x -1, sgn_z +1)
    n = a.size
    p = a[:n - 2]
    out[0] = y[1]
    out[1] = y[0]
    out[2] = single._ztip(y, p) + SURFACE_TOL * p[1]
    out[3] = single.rhs(t, y, p, a[n - 2], a[n - 1])[1]


def _single_args(q0_deg=30.0):
    p = single.pack(SinglePendulum(), math.radians(q0_deg))
    return np.concatenate([p, [-1.0, 1.0]])


PROBLEMS = {
    "linear": (linear_rhs, (0.0, 5.0), [1.0, -0.5, 0.25],
               [-0.3, 1.0, 0.2, -1.0, -0.3, 0.1, 0.05, 0.2, -0.8]),
    "oscillator": (oscillator_rhs, (0.0, 12.0), [1.0, 0.0], [3.0, 0.05, 0.7, 1.3]),
    "pendulum": (pendulum_rhs, (0.0, 10.0), [2.5, 0.0], [9.81, 0.1]),
    "single": (single_rhs, (0.0, 0.3), [math.radians(30.0), -3.0], list(_single_args())),
}


def _py(func, n_out):
    """A Python callable of the numba function ``func(t, y, args, out)`` for scipy."""
    def call(t, y, a):
        out = np.empty(n_out)
        func(t, np.ascontiguousarray(y, dtype=float), a, out)
        return out
    return call


def scipy_solve(rhs, t_span, y0, args, events=None, directions=(), terminal=(), **options):
    """solve_ivp(DOP853, dense output) on the numba functions, events split into scipy's."""
    n = len(y0)
    args = np.asarray(args, dtype=float)
    fun = _py(rhs, n)
    ev_list = None
    if events is not None:
        k = len(directions)
        values = _py(events, k)
        ev_list = []
        for i in range(k):
            def ev(t, y, a, i=i):
                return values(t, y, a)[i]
            ev.direction = directions[i]
            ev.terminal = terminal[i]
            ev_list.append(ev)
    with np.errstate(all="ignore"):
        return solve_ivp(fun, t_span, np.asarray(y0, dtype=float), method="DOP853",
                         dense_output=True, events=ev_list, args=(args,), **options)


def both(rhs, t_span, y0, args, events=None, directions=(), terminal=(), **options):
    ref = scipy_solve(rhs, t_span, y0, args, events, directions, terminal, **options)
    kw = {}
    if events is not None:
        kw = dict(events=events, directions=directions, terminal=terminal)
    got = dopri.solve(rhs, t_span, y0, args, **kw, **options)
    return ref, got


def rel(a, b):
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300), initial=0.0))


def assert_same_events(ref, got, tol=0.0):
    """Same event times and states (scipy's empty y_events have shape (0,), ours (0, n))."""
    assert len(got.t_events) == len(ref.t_events)
    for e in range(len(ref.t_events)):
        assert got.t_events[e].shape == ref.t_events[e].shape
        assert np.max(np.abs(got.t_events[e] - ref.t_events[e]), initial=0.0) <= tol
        assert got.y_events[e].shape[0] == ref.t_events[e].size
        if ref.t_events[e].size:
            assert np.max(np.abs(got.y_events[e] - ref.y_events[e])) <= max(tol, 1e-15)


def check_exact(ref, got, span):
    assert got.status == ref.status
    assert got.t.shape == ref.t.shape
    assert rel(got.t[1:], ref.t[1:]) <= 1e-12
    assert got.nfev == ref.nfev
    assert np.max(np.abs(got.y - ref.y)) <= 1e-13 * max(1.0, np.max(np.abs(ref.y)))
    tt = np.linspace(span[0], ref.t[-1], 2001)
    assert np.max(np.abs(got.sol(tt) - ref.sol(tt))) <= 1e-13 * max(1.0, np.max(np.abs(ref.y)))


# --- exact agreement ------------------------------------------------------------------------

@pytest.mark.parametrize("rtol, atol", TOLERANCES)
@pytest.mark.parametrize("name", list(PROBLEMS))
def test_steps_agree_exactly(index_order, name, rtol, atol):
    rhs, span, y0, args = PROBLEMS[name]
    ref, got = both(rhs, span, y0, args, rtol=rtol, atol=atol)
    assert ref.status == 0 and ref.t.size > 5
    check_exact(ref, got, span)


def test_max_step_and_first_step(index_order):
    rhs, span, y0, args = PROBLEMS["oscillator"]
    for options in (dict(max_step=0.05), dict(first_step=1e-3), dict(max_step=0.3,
                                                                     first_step=0.2)):
        ref, got = both(rhs, span, y0, args, rtol=1e-9, atol=1e-10, **options)
        check_exact(ref, got, span)


def test_events_all_directions(index_order):
    # y0 = cos-like swing: y_0 and y_1 cross zero many times, in both directions
    rhs, span, y0, args = PROBLEMS["oscillator"]
    for directions in ([0.0, 1.0, -1.0], [1.0, -1.0, 0.0], [-1.0, 0.0, 1.0]):
        ref, got = both(rhs, span, y0, args, state_events, directions, [0, 0, 0],
                        rtol=1e-11, atol=1e-12)
        check_exact(ref, got, span)
        for e in range(3):
            assert got.t_events[e].size == ref.t_events[e].size > 0
            assert np.max(np.abs(got.t_events[e] - ref.t_events[e])) <= 1e-13
            assert np.max(np.abs(got.y_events[e] - ref.y_events[e])) <= 1e-13


@pytest.mark.parametrize("terminal", [[1, 0, 0], [0, 2, 0], [0, 0, 1], [3, 0, 1]])
def test_terminal_events(index_order, terminal):
    rhs, span, y0, args = PROBLEMS["pendulum"]
    ref, got = both(rhs, span, [1.0, 0.0], args, state_events, [0.0, -1.0, 1.0], terminal,
                    rtol=1e-11, atol=1e-12)
    assert ref.status == 1
    check_exact(ref, got, span)
    assert got.t[-1] == ref.t[-1]
    for e in range(3):
        assert got.t_events[e].size == ref.t_events[e].size
        assert np.max(np.abs(got.t_events[e] - ref.t_events[e]), initial=0.0) <= 1e-13


def test_event_zero_at_start(index_order):
    # y_1 = 0 at t0 and decreasing: direction -1 records t0 itself, as scipy does; terminal
    # the run stops at t0 after one step (scipy keeps that point)
    rhs, span, y0, args = PROBLEMS["oscillator"]
    for terminal in ([0, 0, 0], [0, 1, 0]):
        ref, got = both(rhs, span, y0, args, state_events, [0.0, -1.0, 0.0], terminal,
                        rtol=1e-11, atol=1e-12)
        assert ref.t_events[1][0] == 0.0
        check_exact(ref, got, span)
        assert got.t_events[1][0] == 0.0
        assert np.array_equal(got.t_events[1], ref.t_events[1])


def test_two_events_in_one_step(index_order):
    # y_0 - 0.5 (direction -1) and then y_0 cross zero within the same (long) step
    rhs, span, y0, args = PROBLEMS["oscillator"]
    options = dict(rtol=1e-4, atol=1e-6, max_step=2.0)
    # the later one terminal: the earlier one is recorded too
    ref, got = both(rhs, span, y0, args, state_events, [0.0, 0.0, -1.0], [1, 0, 0], **options)
    step = np.searchsorted(ref.t, [ref.t_events[2][0], ref.t_events[0][0]])
    assert step[0] == step[1] and ref.t_events[2][0] < ref.t_events[0][0]
    check_exact(ref, got, span)
    assert_same_events(ref, got)
    # the earlier one terminal: the later one in the same step is not recorded
    ref, got = both(rhs, span, y0, args, state_events, [0.0, 0.0, -1.0], [0, 0, 1], **options)
    assert ref.t_events[0].size == 0
    check_exact(ref, got, span)
    assert_same_events(ref, got)


@numba.njit
def tangent_events(t, y, a, out):
    # (y_0 - 0.999)... touches zero twice within one step near the maximum of y_0 = cos t
    out[0] = y[0] - a[4]


def test_double_root_in_one_step_is_missed_like_scipy(index_order):
    rhs, span, y0, args = PROBLEMS["oscillator"]
    args = list(args[:4]) + [0.0]
    ref0 = scipy_solve(rhs, span, y0, args, rtol=1e-6, atol=1e-8)
    # a level just below the first maximum of y_0 after t = 1: both crossings in one step
    tt = np.linspace(1.0, 3.0, 20001)
    y_0 = ref0.sol(tt)[0]
    i = int(np.argmax(y_0))
    args[4] = y_0[i] - 1e-7
    ref, got = both(rhs, span, y0, args, tangent_events, [0.0], [0], rtol=1e-6, atol=1e-8)
    check_exact(ref, got, span)
    assert np.array_equal(got.t_events[0], ref.t_events[0])
    # scipy does not see the two roots near tt[i]
    assert not np.any(np.abs(ref.t_events[0] - tt[i]) < 0.05)


def test_single_pendulum_phase_events(index_order):
    # the plunging phase of granlib's single pendulum with granlib's four events
    rhs, span, y0, args = PROBLEMS["single"]
    directions = [1.0, 1.0, -1.0, 0.0]  # -s_rate, -s_angle with s_rate = -1, s_angle = -1
    ref, got = both(rhs, (0.0, 2.0), y0, args, single_events, directions, [1, 1, 1, 0],
                    rtol=1e-11, atol=1e-12)
    assert ref.status == 1
    check_exact(ref, got, (0.0, 2.0))
    assert_same_events(ref, got)


@settings(FUNCTION_FIXTURE, max_examples=20)  # index_order: one shim for every example
@given(w=st.floats(0.3, 20.0), zeta=st.floats(0.0, 0.5), force=st.floats(0.0, 2.0),
       freq=st.floats(0.1, 5.0), q0=st.floats(-2.0, 2.0), v0=st.floats(-5.0, 5.0),
       tol=st.sampled_from(TOLERANCES), direction=st.sampled_from([-1.0, 0.0, 1.0]))
def test_random_oscillators(index_order, w, zeta, force, freq, q0, v0, tol, direction):
    rhs = PROBLEMS["oscillator"][0]
    span = (0.0, 6.0)
    ref, got = both(rhs, span, [q0, v0], [w, zeta, force, freq], state_events,
                    [direction, -direction, 0.0], [0, 0, 0], rtol=tol[0], atol=tol[1])
    check_exact(ref, got, span)
    for e in range(3):
        assert got.t_events[e].size == ref.t_events[e].size
        assert np.max(np.abs(got.t_events[e] - ref.t_events[e]), initial=0.0) <= 1e-13


# --- scipy as installed ---------------------------------------------------------------------

@pytest.mark.parametrize("name", list(PROBLEMS))
def test_agrees_with_installed_scipy(name):
    rhs, span, y0, args = PROBLEMS[name]
    ref, got = both(rhs, span, y0, args, rtol=1e-11, atol=1e-12)
    assert got.status == ref.status == 0
    # the step sequence is the same up to the rounding noise of the error estimate (module
    # doc): where the local error is at round-off level (the first steps) that noise is the
    # whole estimate, so the step times are not compared here
    assert abs(got.t.size - ref.t.size) <= 2
    scale = max(1.0, np.max(np.abs(ref.y)))
    assert np.max(np.abs(got.y[:, -1] - ref.y[:, -1])) <= 1e-9 * scale
    tt = np.linspace(*span, 2001)
    assert np.max(np.abs(got.sol(tt) - ref.sol(tt))) <= 1e-9 * scale


def test_single_phase_events_agree_with_installed_scipy():
    rhs, span, y0, args = PROBLEMS["single"]
    ref, got = both(rhs, (0.0, 2.0), y0, args, single_events, [1.0, 1.0, -1.0, 0.0],
                    [1, 1, 1, 0], rtol=1e-11, atol=1e-12)
    assert got.status == ref.status == 1
    assert abs(got.t[-1] - ref.t[-1]) <= 1e-12
    for e in range(4):
        assert got.t_events[e].size == ref.t_events[e].size
        assert np.max(np.abs(got.t_events[e] - ref.t_events[e]), initial=0.0) <= 1e-12


# --- the dense solution ---------------------------------------------------------------------

def test_dense_solution_shapes_and_boundaries(index_order):
    rhs, span, y0, args = PROBLEMS["linear"]
    ref, got = both(rhs, span, y0, args, rtol=1e-8, atol=1e-10)
    assert got.sol(1.0).shape == (3,)
    assert got.sol([1.0]).shape == (3, 1)
    assert got.sol(np.array([0.5, 1.0, 2.0])).shape == (3, 3)
    # at the step ends (each belongs to the earlier step, as in scipy) and outside the span
    points = np.concatenate([ref.t, [-0.1, span[1] + 0.1]])
    assert np.array_equal(got.sol(points), ref.sol(points))
    for t in (ref.t[3], -0.1, 2.345):
        assert np.array_equal(got.sol(t), ref.sol(t))
    # unsorted input
    tt = np.random.default_rng(1).uniform(*span, 50)
    assert np.array_equal(got.sol(tt), ref.sol(tt))
    with pytest.raises(ValueError):
        got.sol(np.zeros((2, 2)))


def test_dense_solution_at_one_instant_is_the_array_path_bit_for_bit(index_order):
    # a Python float takes the compiled path (dopri.dense_value, what a root finder probes):
    # the same bits as the array path and as scipy, at step ends, between them, outside the
    # span and at the ends of the segments' own floats
    rhs, span, y0, args = PROBLEMS["linear"]
    ref, got = both(rhs, span, y0, args, rtol=1e-8, atol=1e-10)
    rng = np.random.default_rng(7)
    ends = ref.t.tolist()
    times = (ends + [np.nextafter(t, -np.inf) for t in ends] + [np.nextafter(t, np.inf)
             for t in ends] + rng.uniform(span[0] - 0.5, span[1] + 0.5, 300).tolist()
             + [-1e300, 1e300, -0.0])
    for t in map(float, times):
        with np.errstate(over="ignore"):  # 1e300 s from the span: inf, on both paths
            one, ref_one = got.sol(t), ref.sol(t)
            array = got.sol(np.array([t]))[:, 0]
        assert one.shape == (3,)
        assert np.array_equal(one, array), t
        assert np.array_equal(one, ref_one), t
    # not finite: the array path's answer (NaN), not an error
    assert np.array_equal(got.sol(math.nan), got.sol(np.array([math.nan]))[:, 0],
                          equal_nan=True)


# --- arguments, failures and the budget ------------------------------------------------------

@pytest.mark.parametrize("kwargs, match", [
    (dict(y0=[np.nan, 0.0]), "finite"),
    (dict(y0=[[1.0, 0.0]]), "1-D"),
    (dict(y0=[1.0 + 1j, 0.0]), "real"),
    (dict(t_span=(1.0, 1.0)), "t_end > t0"),
    (dict(t_span=(1.0, 0.0)), "t_end > t0"),
    (dict(t_span=(0.0, np.inf)), "finite"),
    (dict(atol=-1.0), "non-negative"),
    (dict(rtol=np.nan), "finite"),
    (dict(atol=[1e-6, 1e-6, 1e-6]), "shape"),
    (dict(max_step=0.0), "max_step"),
    (dict(first_step=-1.0), "first_step"),
    (dict(first_step=20.0), "exceeds"),
    (dict(events=state_events), "directions"),
    (dict(events=state_events, directions=[0.0, 1.0], terminal=[1]), "length"),
    (dict(events=state_events, directions=[0.0], terminal=[0.5]), "terminal"),
])
def test_bad_arguments(kwargs, match):
    call = dict(rhs=oscillator_rhs, t_span=(0.0, 10.0), y0=[1.0, 0.0],
                args=[1.0, 0.0, 0.0, 0.0])
    call.update(kwargs)
    with pytest.raises(ValueError, match=match):
        dopri.solve(**call)


def test_small_rtol_is_clamped_like_scipy(index_order):
    rhs, span, y0, args = PROBLEMS["oscillator"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ref, got = both(rhs, (0.0, 1.0), y0, args, rtol=1e-20, atol=1e-12)
    assert sum("rtol" in str(w.message) for w in caught) == 2
    check_exact(ref, got, (0.0, 1.0))


@numba.njit
def blowup_rhs(t, y, a, out):
    # y' = y^2: y = 1 / (1 - t) blows up at t = 1
    out[0] = y[0] * y[0]


@numba.njit
def nan_rhs(t, y, a, out):
    out[0] = math.nan if t > a[0] else -y[0]


def test_failures_end_with_a_status(index_order):
    # the step size falls to the spacing of the numbers: scipy's status -1 too
    got = dopri.solve(blowup_rhs, (0.0, 2.0), [1.0], rtol=1e-6, atol=1e-9)
    ref = scipy_solve(blowup_rhs, (0.0, 2.0), [1.0], [], rtol=1e-6, atol=1e-9)
    assert got.status == ref.status == -1
    assert np.array_equal(got.t, ref.t) and got.nfev == ref.nfev
    assert not got.success
    # a NaN derivative from t = 0.5 on: the steps shrink until they are too small, no hang
    got = dopri.solve(nan_rhs, (0.0, 1.0), [1.0], [0.5])
    assert got.status == -1 and 0.4 < got.t[-1] <= 0.5
    assert np.all(np.isfinite(got.y))
    # a NaN from the start (the initial step is NaN)
    got = dopri.solve(nan_rhs, (0.0, 1.0), [1.0], [-1.0])
    assert got.status == -1 and got.t.size == 1


def test_budget_of_evaluations():
    rhs, span, y0, args = PROBLEMS["oscillator"]
    full = dopri.solve(rhs, span, y0, args, rtol=1e-11, atol=1e-12)
    assert full.status == 0
    exact = dopri.solve(rhs, span, y0, args, rtol=1e-11, atol=1e-12, max_nfev=full.nfev)
    assert exact.status == 0 and exact.nfev == full.nfev
    short = dopri.solve(rhs, span, y0, args, rtol=1e-11, atol=1e-12, max_nfev=full.nfev - 1)
    assert short.status == -2 and short.nfev <= full.nfev - 1
    assert short.message == dopri.STATUS_MESSAGES[-2]
    assert np.array_equal(short.t, full.t[:short.t.size])
    none = dopri.solve(rhs, span, y0, args, max_nfev=1)
    assert none.status == -2 and none.t.size == 1 and none.nfev == 0


@numba.njit
def nan_event(t, y, a, out):
    # y_0, but NaN near its zeros: finite at the step ends, NaN where brentq homes in
    out[0] = y[0] if abs(y[0]) > 1e-3 else math.nan


def test_event_failures_are_a_status():
    rhs, span, y0, args = PROBLEMS["oscillator"]
    # scipy's brentq raises ValueError on the NaN; here the run ends with status -3 at the
    # step whose event it could not locate
    with pytest.raises(ValueError, match="NaN"):
        scipy_solve(rhs, span, y0, args, nan_event, [0.0], [0])
    got = dopri.solve(rhs, span, y0, args, events=nan_event, directions=[0.0], terminal=[0])
    assert got.status == -3 and not got.success
    assert 0.0 < got.t[-1] < 1.0


@numba.njit
def raising_rhs(t, y, a, out):
    out[0] = 1.0 / (a[0] - a[0]) if t > 0.25 else -y[0]


def test_an_exception_in_the_rhs_propagates():
    # as out of solve_ivp (numba's default error model raises on a division by zero)
    with pytest.raises(ZeroDivisionError):
        dopri.solve(raising_rhs, (0.0, 1.0), [1.0], [0.5])


def test_compiled_function_wrapper():
    wrapped = dopri.compiled(oscillator_rhs)
    assert dopri.compiled(oscillator_rhs) is wrapped
    assert dopri.compiled(wrapped) is wrapped
    with pytest.raises(TypeError):
        dopri.CompiledFunction(lambda t, y, a, out: None)
    rhs, span, y0, args = PROBLEMS["oscillator"]
    a = dopri.solve(wrapped, span, y0, args)
    b = dopri.solve(oscillator_rhs, span, y0, args)
    assert np.array_equal(a.t, b.t) and np.array_equal(a.y, b.y)
