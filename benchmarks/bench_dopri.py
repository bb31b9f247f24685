"""Benchmark of granlib.solvers.dopri (compiled DOP853 with events) against scipy's solve_ivp.

One regime of each model, integrated with events at rtol 1e-11, atol 1e-12 (granlib's
``events`` settings), the right-hand side granlib's own compiled one:

* single pendulum (1 degree of freedom): the plunging phase from 30 deg, -3 rad/s, with
  granlib's four events (q' = 0, q = 0, the tip leaving the bed, q'' = 0);
* double pendulum (2 degrees of freedom): the first regime from 75 deg, 45 deg, -5 rad/s,
  0 with the events of a regime (V_Ex = 0, V_Ez = 0, leaving, the four threshold levels of
  q_i', and the extremes q_i' = 0, q_i'' = 0, dz_tip/dt = 0: 11 in all).

Medians per call (after warm-up) of ``solve_ivp(..., method="DOP853", dense_output=True,
events=...)``, of :func:`granlib.solvers.dopri.solve` and of the kernel
:func:`granlib.solvers.dopri.integrate` alone.  Target: dopri >= 10x faster than solve_ivp per
regime. Run: ``python benchmarks/bench_dopri.py``.
"""

import math

import numba
import numpy as np
from scipy.integrate import solve_ivp
from timing import median_time

from granlib.models import double, single
from granlib.params import DoublePendulum, SinglePendulum
from granlib.solvers import dopri
from granlib.solvers.integrators import SURFACE_TOL

RTOL, ATOL = 1e-11, 1e-12


# --- single pendulum -----------------------------------------------------------------------

@numba.njit(cache=True)
def single_rhs(t, y, a, out):
    n = a.size
    r = single.rhs(t, y, a[:n - 2], a[n - 2], a[n - 1])
    out[0] = r[0]
    out[1] = r[1]


@numba.njit(cache=True)
def single_events(t, y, a, out):
    n = a.size
    p = a[:n - 2]
    out[0] = y[1]
    out[1] = y[0]
    out[2] = single._ztip(y, p) + SURFACE_TOL * p[1]
    out[3] = single.rhs(t, y, p, a[n - 2], a[n - 1])[1]


def single_case():
    model = SinglePendulum()
    q0 = math.radians(30.0)
    p = single.pack(model, q0)
    sx, sz = -1.0, 1.0
    y0 = np.array([q0, -3.0])
    s_rate, s_angle = sx, -sz * sx
    scipy_events = []
    for fun, direction, terminal in (
            (lambda t, y, p, sx, sz: y[1], -s_rate, True),
            (lambda t, y, p, sx, sz: y[0], -s_angle, True),
            (lambda t, y, p, sx, sz: single._ztip(y, p) + SURFACE_TOL * model.L, -1.0, True),
            (lambda t, y, p, sx, sz: single.rhs(t, y, p, sx, sz)[1], 0.0, False)):
        fun.direction, fun.terminal = direction, terminal
        scipy_events.append(fun)
    directions = np.array([ev.direction for ev in scipy_events])
    terminal = np.array([int(ev.terminal) for ev in scipy_events])

    def with_scipy():
        return solve_ivp(single.rhs, (0.0, 2.0), y0, method="DOP853", rtol=RTOL, atol=ATOL,
                         dense_output=True, events=scipy_events, args=(p, sx, sz))

    args = np.concatenate([p, [sx, sz]])

    def with_dopri():
        return dopri.solve(single_rhs, (0.0, 2.0), y0, args, events=single_events,
                           directions=directions, terminal=terminal, rtol=RTOL, atol=ATOL)

    return with_scipy, with_dopri, (single_rhs, single_events, y0, args, directions, terminal)


# --- double pendulum -----------------------------------------------------------------------

@numba.njit(cache=True)
def double_rhs(t, y, a, out):
    n = a.size
    r = double.regime_rhs(t, y, a[:n - 4], a[n - 4], a[n - 3])
    for i in range(4):
        out[i] = r[i]


@numba.njit(cache=True)
def double_events(t, y, a, out):
    # a = (packed parameters, mode_x, mode_z, threshold, L1 + L2); both modes non-zero
    n = a.size
    p = a[:n - 4]
    mx, mz, threshold, length = a[n - 4], a[n - 3], a[n - 2], a[n - 1]
    r = double.regime_terms(y, p, mx, mz)
    f = double.regime_rhs(t, y, p, mx, mz)
    out[0] = mx * r[17]
    out[1] = mz * r[18]
    out[2] = r[19] + SURFACE_TOL * length
    out[3] = y[2] - threshold
    out[4] = y[2] + threshold
    out[5] = y[3] - threshold
    out[6] = y[3] + threshold
    out[7] = y[2]
    out[8] = y[3]
    out[9] = f[2]
    out[10] = f[3]
    out[11] = double._tip_rate(y, p)


def double_case():
    model = DoublePendulum()
    q10, q20 = math.radians(75.0), math.radians(45.0)
    p = double.pack(model, q10, q20)
    y0 = np.array([q10, q20, -5.0, 0.0])
    r = double.regime_terms(y0, p, 1.0, 1.0)
    mx, mz = float(np.sign(r[17])), float(np.sign(r[18]))
    threshold = 2e-3
    length = model.L1 + model.L2
    args = np.concatenate([p, [mx, mz, threshold, length]])
    directions = np.array([-1.0, -1.0, -1.0] + [0.0] * 9)
    terminal = np.array([1, 1, 1] + [0] * 9)
    k = directions.size
    levels = ((2, 1.0), (2, -1.0), (3, 1.0), (3, -1.0))

    def scipy_event(i):
        # each event its own Python function, as granlib builds them (the compiled model
        # functions called from Python)
        if i < 2:
            def fun(t, y, p, mx, mz):
                return (mx, mz)[i] * double.regime_terms(y, p, mx, mz)[17 + i]
        elif i == 2:
            def fun(t, y, p, mx, mz):
                return double.regime_terms(y, p, mx, mz)[19] + SURFACE_TOL * length
        elif i < 7:
            j, s = levels[i - 3]

            def fun(t, y, p, mx, mz):
                return y[j] - s * threshold
        elif i < 9:
            def fun(t, y, p, mx, mz):
                return y[i - 5]
        elif i < 11:
            def fun(t, y, p, mx, mz):
                return double.regime_rhs(t, y, p, mx, mz)[i - 7]
        else:
            def fun(t, y, p, mx, mz):
                return double._tip_rate(y, p)
        fun.direction, fun.terminal = directions[i], bool(terminal[i])
        return fun

    scipy_events = [scipy_event(i) for i in range(k)]

    def with_scipy():
        return solve_ivp(double.regime_rhs, (0.0, 3.0), y0, method="DOP853", rtol=RTOL,
                         atol=ATOL, dense_output=True, events=scipy_events,
                         args=(p, mx, mz))

    def with_dopri():
        return dopri.solve(double_rhs, (0.0, 3.0), y0, args, events=double_events,
                           directions=directions, terminal=terminal, rtol=RTOL, atol=ATOL)

    return with_scipy, with_dopri, (double_rhs, double_events, y0, args, directions, terminal)


def kernel_call(spec, t_end):
    rhs, events, y0, args, directions, terminal = spec
    rhs, events = dopri.compiled(rhs), dopri.compiled(events)
    tol, atol = np.full(y0.size, RTOL), np.full(y0.size, ATOL)
    terminal = terminal.astype(np.int64)
    return lambda: dopri.integrate(rhs, events, 0.0, t_end, y0, args, tol, atol, np.inf,
                                   0.0, directions, terminal, 2**62)


def main():
    print(f"{'regime':>28} {'steps':>6} {'solve_ivp [ms]':>15} {'dopri.solve [ms]':>17} "
          f"{'integrate [ms]':>15} {'speed-up':>9} {'max |dt_event| [s]':>19}")
    for name, case, t_end in (("single, plunging (1 dof)", single_case, 2.0),
                              ("double, first regime (2 dof)", double_case, 3.0)):
        with_scipy, with_dopri, spec = case()
        a, b = with_scipy(), with_dopri()
        assert a.status == b.status == 1, (a.status, b.status)
        dt = max((float(np.max(np.abs(x - y), initial=0.0))
                  for x, y in zip(a.t_events, b.t_events, strict=True)), default=0.0)
        t_scipy = median_time(with_scipy, 21)
        t_dopri = median_time(with_dopri, 201)
        t_kernel = median_time(kernel_call(spec, t_end), 201)
        print(f"{name:>28} {b.t.size - 1:>6} {t_scipy * 1e3:>15.3f} {t_dopri * 1e3:>17.3f} "
              f"{t_kernel * 1e3:>15.3f} {t_scipy / t_dopri:>8.1f}x {dt:>19.2e}")
    print("target: dopri.solve >= 10x faster than solve_ivp per regime")


if __name__ == "__main__":
    main()
