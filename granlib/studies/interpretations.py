"""The evidence for granlib's reading of what the paper leaves unsaid: the omitted
single-pendulum code, and the Runge-Kutta method of its double-pendulum run.

The paper's text lacks the listings of ``r_E``, ``V_E`` and the immersed volume ``U`` of the
single pendulum.  granlib reads them as in the paper's double-pendulum listing: ``V_E`` is the
velocity of the rod's material point at E (``omega x r_E``) and ``U = pi d_c^2/4 z_T/cos q``.
:func:`stopping_time_under` re-solves the single pendulum exactly (the paper's two phases,
events located by root finding) under each alternative reading (:data:`READINGS`), so the book
can show which one reproduces the printed stopping times.  It is a check, not a hot path: the
velocity of E is lambdified from the same sympy derivation and the right-hand side runs in
plain Python.

The paper names RK4 for the double pendulum, but its printed digits are matched by Heun's
method: :func:`double_stopping_time_with` runs the paper's double-pendulum case at a fixed step
with each explicit Runge-Kutta tableau of :data:`TABLEAUX` (a compiled loop, Sign[] at every
stage).
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from ..models import forces
from ..models.single import PAPER_PHASES, PAPER_RATE_ZERO
from ..params import SinglePendulum
from ..solvers.integrators import RK4_TABLEAU, event
from ..symbolic import _generated as gen
from ..symbolic.codegen import plain_symbols
from ..symbolic.derivation import derive_single, t

__all__ = ["READINGS", "TABLEAUX", "stopping_time_under", "double_stopping_time_with"]

#: reading -> (velocity of E, immersed volume): "material" = omega x r_E, "moving" = d r_E/dt
#: (E slides along the rod as the depth changes); "slanted" = z_T / cos q of cylinder axis
#: below the surface, "vertical" = z_T.
READINGS = {
    "granlib (material point, slanted volume)": ("material", "slanted"),
    "V_E = d r_E/dt": ("moving", "slanted"),
    "U without 1/cos q": ("material", "vertical"),
    "both alternatives": ("moving", "vertical"),
}


def _velocity_of_E():
    d = derive_single()
    material = [d.V_E[0], d.V_E[2]]
    moving = [d.r_E.diff(t)[0], d.r_E.diff(t)[2]]
    out = {}
    for name, exprs in (("material", material), ("moving", moving)):
        plain = plain_symbols(exprs, [(d.q, "q")], d.symbols)
        out[name] = sp.lambdify(sp.symbols("q dq L q0"), plain, modules="math")
    return out


_VELOCITY = None


def stopping_time_under(reading: str, dq0: float, q0_deg: float = 30.0,
                        model: SinglePendulum | None = None) -> float | None:
    """Exact stopping time (s) of the single pendulum under one reading of the omitted code.

    Parameters
    ----------
    reading : str
        A key of :data:`READINGS`.
    dq0 : float
        Impact angular velocity (rad/s).
    q0_deg : float
        Impact angle (deg).
    model : SinglePendulum, optional
        Parameters (the paper's by default).
    """
    global _VELOCITY
    if _VELOCITY is None:
        _VELOCITY = _velocity_of_E()
    velocity, volume = READINGS[reading]
    vel = _VELOCITY[velocity]
    model = SinglePendulum() if model is None else model
    c = model.coefficients
    q0 = math.radians(q0_deg)

    def rhs(t, y, sx, sz):
        q, dq = y
        z = gen.single_kinematics(q, dq, model.L, q0)[0]
        vx, vz = vel(q, dq, model.L, q0)
        inertia, torque_g, lever_x, lever_z = gen.single_dynamics(q, dq, model.m, model.L, q0,
                                                                  model.g)
        cos_for_volume = math.cos(q) if volume == "slanted" else 1.0
        fx, fz = forces.resistance_force(sx, sz, vx, vz, z, math.tan(q), cos_for_volume,
                                         model.d_c, model.rho, model.g, c.beta, c.eta_h,
                                         c.eta_v_plunge, c.lambda_plunge, c.eta_v_withdraw,
                                         c.lambda_withdraw)
        return [dq, (torque_g + lever_x * fx + lever_z * fz) / inertia]

    y = np.array([q0, dq0])
    t0 = 0.0
    for _, sx, sz, direction in PAPER_PHASES:
        vez = event(lambda t, y, sx, sz: vel(y[0], y[1], model.L, q0)[1], direction)
        sol = solve_ivp(rhs, (t0, 10.0), y, method="DOP853", rtol=1e-11, atol=1e-12,
                        events=[vez], args=(sx, sz))
        if not sol.t_events[0].size:
            return None
        t0, y = sol.t_events[0][0], sol.y_events[0][0]
        if abs(y[1]) < PAPER_RATE_ZERO:
            return float(t0)
    return float(t0)


# --------------------------------------------------------------------------------------------
# Which explicit Runge-Kutta method did the paper's FixedStep run use?
# --------------------------------------------------------------------------------------------

def _tableau(A, b):
    A = np.array(A, dtype=float)
    return A, np.array(b, dtype=float), A.sum(axis=1)


#: Explicit Runge-Kutta tableaux ``(A, b, c)`` tried against the paper's double-pendulum digits
#: (Hairer, Norsett & Wanner, *Solving ODEs I*, section II.1).
TABLEAUX = {
    "Euler (order 1)": _tableau([[0.0]], [1.0]),
    "Heun / explicit trapezoid (order 2)": _tableau([[0, 0], [1, 0]], [0.5, 0.5]),
    "explicit midpoint (order 2)": _tableau([[0, 0], [0.5, 0]], [0, 1]),
    "Ralston (order 2)": _tableau([[0, 0], [2 / 3, 0]], [0.25, 0.75]),
    "Kutta (order 3)": _tableau([[0, 0, 0], [0.5, 0, 0], [-1, 2, 0]], [1 / 6, 2 / 3, 1 / 6]),
    # the tableau granlib's compiled rk4 step implements (tests check they agree bit for bit)
    "classical RK4 (order 4)": RK4_TABLEAU,
    "3/8 rule (order 4)": _tableau([[0, 0, 0, 0], [1 / 3, 0, 0, 0], [-1 / 3, 1, 0, 0],
                                    [1, -1, 1, 0]], [1 / 8, 3 / 8, 3 / 8, 1 / 8]),
}


def _make_tableau_run():
    from ..models.double import rhs_sign
    from ..solvers.compile_cache import jit

    @jit
    def run(y0, h, t_max, p, threshold, A, b):
        """Fixed-step explicit RK with tableau (A, b), Sign[] at every stage, until both
        |q'| < threshold at a step end; returns that time, or -1.0 if t_max is reached."""
        s = b.size
        k = np.empty((s, 4))
        y = y0.copy()
        n_max = int(math.ceil(t_max / h * (1.0 - 1e-12)))
        for n in range(n_max):
            for i in range(s):
                yi = y.copy()
                for j in range(i):
                    if A[i, j] != 0.0:
                        yi += h * A[i, j] * k[j]
                k[i] = rhs_sign(0.0, yi, p, 0.0, 0.0)
            for i in range(s):
                y += h * b[i] * k[i]
            if abs(y[2]) < threshold and abs(y[3]) < threshold:
                return (n + 1) * h
        return -1.0

    return run


_TABLEAU_RUN = None


def double_stopping_time_with(tableau: str, dq: float, step: float = 1e-6,
                              t_max: float = 1.0) -> float | None:
    """The paper's double-pendulum fixed-step run (q10 = 75, q20 = 45 deg, q10' = q20' = dq)
    with the explicit Runge-Kutta method ``tableau`` (a key of :data:`TABLEAUX`)."""
    global _TABLEAU_RUN
    from ..models.double import pack
    from ..params import DoublePendulum

    if _TABLEAU_RUN is None:
        _TABLEAU_RUN = _make_tableau_run()
    A, b, _ = TABLEAUX[tableau]
    q10, q20 = math.radians(75.0), math.radians(45.0)
    p = pack(DoublePendulum(), q10, q20)
    t_stop = _TABLEAU_RUN(np.array([q10, q20, dq, dq]), step, t_max, p, 2e-3, A, b)
    return None if t_stop < 0 else float(t_stop)
