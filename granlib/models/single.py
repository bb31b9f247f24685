r"""The single pendulum striking the bed (Eq. 5 of the paper) and its two solution methods.

State ``y = (q, q')`` (rad, rad/s).  The right-hand side is built from the generated Eq. (5),

.. math::  I_O \ddot q = \tau_g(q) + \ell_x(q) F_x + \ell_z(q) F_z,

with :math:`(F_x, F_z)` the resistance of :func:`granlib.models.forces.resistance_force` at E.

The methods (``method=``):

``events`` (default)
    Each smooth phase is integrated adaptively (DOP853, rtol 1e-11: the compiled one of
    :mod:`granlib.solvers.dopri`, :data:`COMPILED_SOLVER`, scipy's method step for step) with
    the signs of V_E frozen, and the end of the phase -- V_Ez = 0 -- is located by the
    solver's event location: the paper's ``EventLocator`` procedure without its
    discretisation error.
``euler``
    The paper's own method: fixed-step explicit Euler in each phase, the event located by linear
    interpolation between the two steps that bracket it (Mathematica's
    ``"EventLocationMethod" -> "LinearInterpolation"``).

Both follow the paper's two phases: plunging (``data1``: sgnV_h = -1, sgnV_v = +1) until
V_Ez = 0 (the rod passes the vertical), then withdrawing (``data2``: sgnV_h = -1, sgnV_v = -1)
until V_Ez = 0 again (q' = 0), whose time is the *stopping time*.  With ``until_rest``,
``events`` follows the further swings (the general sign logic) until the static resistance
holds the rod (``rest_time``), the tip leaves the bed or ``t_max`` comes.
"""

from __future__ import annotations

import math

import numpy as np

from ..params import (
    MAX_SWITCHES,
    ParameterError,
    SinglePendulum,
    check_angle_deg,
    check_count,
    check_flag,
    check_number,
    check_positive,
    check_record_every,
    check_step,
)
from ..solvers.compile_cache import jit
from ..solvers.integrators import (
    ENERGY_CHECK_EVERY,
    REST_MESSAGES,
    SURFACE_TOL,
    CountedRHS,
    Phase,
    PiecewiseSolution,
    SimulationResult,
    guarded_solve_ivp,
    instability_tolerance,
    make_euler_step,
    put_column,
    scan_piece,
    track_extremes,
    trimmed,
)
from ..solvers.integrators import event as _event
from . import forces
from . import kernels as K

__all__ = ["pack", "rhs", "simulate_single", "tip_state", "resistance_along", "METHODS",
           "PAPER_PHASES", "COMPILED_SOLVER"]

#: The methods of :func:`simulate_single`: exact event-driven, or the paper's explicit Euler.
METHODS = ("events", "euler")

#: The paper's phases: (regime, sgnV_h, sgnV_v, direction in which V_Ez crosses 0 at its end)
PAPER_PHASES = (("plunging", -1.0, 1.0, -1.0), ("withdrawing", -1.0, -1.0, 1.0))

# Packed parameter layout: SinglePendulum.as_array() then q0 (rad).
_M, _L, _DC, _RHO, _G, _ON, _BETA, _ETAH, _ETAVP, _LAMP, _ETAVW, _LAMW, _Q0 = range(13)

RTOL, ATOL = 1e-11, 1e-12


#: The paper's ``Chop[dq0, 10^-6]``: a rate below this ends its While loop (rad/s).
PAPER_RATE_ZERO = 1e-6


def pack(model: SinglePendulum, q0: float) -> np.ndarray:
    """Packed float array of the model and the impact angle ``q0`` (rad) for the kernels."""
    return np.concatenate([model.as_array(), [q0]])


@jit
def force_at(q, dq, p, sgn_x, sgn_z):
    """Resistance (F_x, F_z) (N) at E for the state (q, dq) and the given signs."""
    z, _, vx, vz = K.single_kinematics(q, dq, p[_L], p[_Q0])
    if p[_ON] == 0.0:
        return 0.0, 0.0
    return K.resistance_force(sgn_x, sgn_z, vx, vz, z, math.tan(q), math.cos(q), p[_DC],
                              p[_RHO], p[_G], p[_BETA], p[_ETAH], p[_ETAVP], p[_LAMP],
                              p[_ETAVW], p[_LAMW])


@jit
def rhs(t, y, p, sgn_x, sgn_z):
    """Right-hand side of Eq. (5) with the signs of V_Ex, V_Ez frozen to ``sgn_x, sgn_z``."""
    q = y[0]
    dq = y[1]
    inertia, torque_g, lever_x, lever_z = K.single_dynamics(q, dq, p[_M], p[_L], p[_Q0], p[_G])
    fx, fz = force_at(q, dq, p, sgn_x, sgn_z)
    out = np.empty(2)
    out[0] = dq
    out[1] = (torque_g + lever_x * fx + lever_z * fz) / inertia
    return out


@jit
def _vez(y, p):
    return K.single_kinematics(y[0], y[1], p[_L], p[_Q0])[3]


@jit
def _ztip(y, p):
    return K.single_kinematics(y[0], y[1], p[_L], p[_Q0])[0]


_euler_step = make_euler_step(rhs)


@jit
def _energy(y, p):
    kinetic, potential = K.single_energy(y[0], y[1], p[_M], p[_L], p[_Q0], p[_G])
    return kinetic + potential


def energy_tolerance(y0, p):
    """:func:`granlib.solvers.integrators.instability_tolerance` for the rod struck at ``y0``."""
    return instability_tolerance(_energy(np.asarray(y0, dtype=float), p),
                                 _energy(np.zeros(2), p))


@jit
def _euler_phase(y0, t0, h, t_max, p, sgn_x, sgn_z, direction, record_every, energy):
    """Explicit Euler from (t0, y0) until V_Ez crosses zero in ``direction``.

    Returns ``(status, t_end, y_end, ts, ys, n_steps, extremes)`` with status 0 = event,
    1 = t_max, 2 = tip left the bed, 5 = the step is too coarse for stability: the next step
    would be non-finite, or the mechanical energy rose by more than ``energy[1]`` above its
    running minimum ``energy[0]`` (carried from phase to phase; ``t_end, y_end`` are then the
    last state before).  ``extremes`` (2, 5) holds the states of smallest and largest q and q'
    and of deepest tip over *every* step (not only the recorded ones).  The last step is
    shortened to end at ``t_max`` exactly.  The event is placed by linear interpolation
    between the bracketing steps.  The crossing must start from the side the phase assumes
    (V_Ez * direction < 0), so a value of V_Ez at the start that is zero up to round-off does
    not end the phase at once.
    """
    n_max = max(1, int(math.ceil((t_max - t0) / h * (1.0 - 1e-12))))
    n_rec = n_max // record_every + 3
    ts = np.empty(n_rec)
    ys = np.empty((2, n_rec))
    ts[0] = t0
    put_column(ys, 0, y0)
    k = 1
    y = y0.copy()
    t = t0
    g = _vez(y, p)
    armed = g * direction < 0.0
    ext = np.empty((2, 5))
    for j in range(5):
        put_column(ext, j, y0)
    z_best = _ztip(y0, p)
    for i in range(n_max):
        last = i == n_max - 1
        h_i = t_max - t if last else h
        y_new = _euler_step(t, y, h_i, p, sgn_x, sgn_z)
        t_new = t_max if last else t0 + (i + 1) * h
        unstable = not (math.isfinite(y_new[0]) and math.isfinite(y_new[1]))
        if not unstable and (i % ENERGY_CHECK_EVERY == 0 or last):
            e = _energy(y_new, p)
            unstable = e > energy[0] + energy[1]
            energy[0] = min(energy[0], e)
        if unstable:
            ts[k] = t
            put_column(ys, k, y)
            return 5, t, y, ts[: k + 1], ys[:, : k + 1], i, ext
        z_new, _, _, g_new = K.single_kinematics(y_new[0], y_new[1], p[_L], p[_Q0])
        if armed and g_new * direction >= 0.0:
            theta = g / (g - g_new)
            y_e = y + theta * (y_new - y)
            t_e = t + theta * h_i
            ts[k] = t_e
            put_column(ys, k, y_e)
            z_best = track_extremes(y_e, _ztip(y_e, p), ext, z_best)
            e = _energy(y_e, p)
            if e > energy[0] + energy[1]:
                ts[k] = t
                put_column(ys, k, y)
                return 5, t, y, ts[: k + 1], ys[:, : k + 1], i, ext
            energy[0] = min(energy[0], e)
            return 0, t_e, y_e, ts[: k + 1], ys[:, : k + 1], i + 1, ext
        z_best = track_extremes(y_new, z_new, ext, z_best)
        if z_new < 0.0:
            if _energy(y_new, p) > energy[0] + energy[1]:
                ts[k] = t
                put_column(ys, k, y)
                return 5, t, y, ts[: k + 1], ys[:, : k + 1], i, ext
            ts[k] = t_new
            put_column(ys, k, y_new)
            return 2, t_new, y_new, ts[: k + 1], ys[:, : k + 1], i + 1, ext
        if g_new * direction < 0.0:
            armed = True
        y = y_new
        t = t_new
        g = g_new
        if (i + 1) % record_every == 0:
            ts[k] = t
            put_column(ys, k, y)
            k += 1
    if n_max % record_every != 0:  # else the last step is recorded already
        ts[k] = t
        put_column(ys, k, y)
        k += 1
    return 1, t, y, ts[:k], ys[:, :k], n_max, ext


def _factor_signs(sgn_x, sgn_z):
    """Signs of q' and q that give V_E the signs ``(sgn_x, sgn_z)``.

    The generated kinematics read V_Ex = q' L_E cos q and V_Ez = -q' L_E sin q, with L_E >= L/2
    > 0 and cos q > 0 for |q| < 90 deg, so sign(V_Ex) = sign(q') and sign(V_Ez) =
    -sign(q') sign(q) (``tests/test_single.py`` checks the factorisation).
    """
    return sgn_x, -sgn_z * sgn_x


def _sign_checks(sgn_x, sgn_z):
    """:func:`granlib.solvers.integrators.missed_crossing` checks that a state keeps q' and q on the
    sides the frozen signs of V_E assume."""
    s_rate, s_angle = _factor_signs(sgn_x, sgn_z)
    return [(lambda y: s_rate * y[1], "q' = 0"), (lambda y: s_angle * y[0], "q = 0")]


def _events_phase(y0, t0, t_max, p, sgn_x, sgn_z, fun=None):
    """One phase with solve_ivp; returns ``(status, t_end, y_end, OdeResult, reason)``.

    The phase ends where V_Ez = 0, which is where one of its two factors vanishes (see
    :func:`_factor_signs`): q' = 0 (the rod stops) or q = 0 (the rod passes the vertical).
    Each factor is its own event.  On their product a single event would miss the two roots of
    a rod that passes the vertical slowly and turns back within one solver step -- the phase
    would then run on with the wrong force law -- so a scan of the dense output
    (:func:`granlib.solvers.integrators.missed_crossing`) also checks both factors, and the height
    of the tip, between the solver's steps.

    ``fun`` is the run's :class:`~granlib.solvers.integrators.CountedRHS` (its evaluation budget is
    shared by all phases); status 4 (budget used up) or 6 (solver failure) ends the phase where
    it began.  A non-terminal event marks where q' is extreme (q'' = 0); z_tip is extreme where
    dz_tip/dt = -L sin(q) q' vanishes, i.e. at the phase's own ends, so the summaries are exact
    whatever the output sampling.  ``reason`` is ``"q' = 0"``, ``"q = 0"``, ``"leave"`` or
    None.
    """
    s_rate, s_angle = _factor_signs(sgn_x, sgn_z)
    fun = CountedRHS(rhs) if fun is None else fun
    y0 = np.asarray(y0, dtype=float)
    if COMPILED_SOLVER:
        sol, failed, args = _compiled_phase(y0, t0, t_max, p, sgn_x, sgn_z, s_rate, s_angle,
                                            fun)
    else:
        args = None
        # a factor leaves its side: q' s_rate goes from + to -, q s_angle likewise
        turn = _event(lambda t, y, p, sx, sz: y[1], -s_rate)
        vertical = _event(lambda t, y, p, sx, sz: y[0], -s_angle)
        # the tip leaves once it is above the surface by more than round-off: at impact it is
        # on the surface (z_tip = 0), and a run too short to move the state must not count as
        # an exit
        leave = _event(lambda t, y, p, sx, sz: _ztip(y, p) + SURFACE_TOL * p[_L], -1.0)
        ddq_zero = _event(lambda t, y, p, sx, sz: rhs(t, y, p, sx, sz)[1], 0.0, terminal=False)
        sol, failed = guarded_solve_ivp(fun, (t0, t_max), y0, [turn, vertical, leave, ddq_zero],
                                        (p, sgn_x, sgn_z), method="DOP853", rtol=RTOL,
                                        atol=ATOL)
    if failed is not None:
        return failed, float(t0), y0, sol, None
    labels = ("q' = 0", "q = 0", "leave")
    hits = [(sol.t_events[i][0], i) for i in range(3) if sol.t_events[i].size]
    if hits:
        t_end, which = min(hits)
        y_end, reason = sol.y_events[which][0], labels[which]
    else:
        t_end, y_end, reason = sol.t[-1], sol.y[:, -1], None
    missed = _missed(sol, t0, t_end, p, sgn_x, sgn_z, args)
    if missed is not None:
        t_end, y_end, reason = missed
    if reason == "leave":
        return 2, t_end, y_end, sol, reason
    return (1 if reason is None else 0), t_end, _on_boundary(y_end, reason), sol, reason


#: Whether ``events`` integrates its phases with the compiled DOP853 of :mod:`granlib.solvers.dopri`
#: (True) or with scipy's ``solve_ivp`` (False): the same method.
COMPILED_SOLVER = True


@jit
def _phase_rhs_c(t, y, args, out):
    # rhs for granlib.solvers.dopri: args = p, sgn_x, sgn_z, surface
    k = args.size
    d = rhs(t, y, args, args[k - 3], args[k - 2])
    out[0] = d[0]
    out[1] = d[1]


@jit
def _phase_events_c(t, y, args, out):
    # the phase's events for granlib.solvers.dopri: q', q, the tip's height above the surface
    # tolerance, and q'' (the extremum of q', non-terminal)
    k = args.size
    out[0] = y[1]
    out[1] = y[0]
    out[2] = _ztip(y, args) + args[k - 1]
    out[3] = rhs(t, y, args, args[k - 3], args[k - 2])[1]


def _compiled_phase(y0, t0, t_max, p, sgn_x, sgn_z, s_rate, s_angle, fun):
    """One phase by the compiled DOP853: ``(sol, failure, args)``, the evaluations counted on
    ``fun``'s budget (failure 4 when it is used up, 6 when the solver fails)."""
    from ..solvers.integrators import guarded_solve_compiled

    args = np.concatenate([p, [sgn_x, sgn_z, SURFACE_TOL * p[_L]]])
    sol, failure, nfev = guarded_solve_compiled(
        _phase_rhs_c, (t0, t_max), y0, args, _phase_events_c,
        np.array([-s_rate, -s_angle, -1.0, 0.0]), np.array([1, 1, 1, 0]), RTOL, ATOL,
        fun.budget - fun.calls)
    fun.calls += nfev
    return sol, failure, args


def _on_boundary(y, reason):
    """The state at a phase's end put exactly on the zero its event located (round-off leaves
    it a few 1e-18 to either side, and the wrong side would start the next phase with the
    wrong force law)."""
    y = np.array(y, dtype=float)
    if reason == "q' = 0":
        y[1] = 0.0
    elif reason == "q = 0":
        y[0] = 0.0
    return y


def _missed(sol, t0, t_end, p, sgn_x, sgn_z, args=None):
    """A crossing that solve_ivp's events cannot see within one solver step
    (:func:`granlib.solvers.integrators.missed_crossing`): the tip rising through the surface and
    back, or q' or q leaving the side the phase's frozen signs assume and coming back.  Returns
    ``(t, y, reason)`` or None."""
    checks = [(lambda y: _ztip(y, p), "leave")] + _sign_checks(sgn_x, sgn_z)
    # each as its slot of the phase's compiled event values (tip + tolerance, q', q)
    s_rate, s_angle = _factor_signs(sgn_x, sgn_z)
    offset = 0.0 if args is None else args[-1]
    spec = [(2, 1.0, offset), (0, s_rate, 0.0), (1, s_angle, 0.0)]
    return scan_piece(sol, t0, t_end,
                      [(*sp, g, label) for sp, (g, label) in zip(spec, checks, strict=True)],
                      None if args is None else (_phase_events_c, args, 4), tol=1e-12 * p[_L])


def _linear(ts, ys):
    return lambda t: np.vstack([np.interp(t, ts, ys[0]), np.interp(t, ts, ys[1])])


def holding_torque_range(y, p):
    """Torque range (N m) the static resistance can exert about O with the rod at rest at ``y``.

    At rest the drag vanishes and each static component may take any value between its bounds:
    F_x in [-S_h, S_h] (Eq. 3) and F_z in [-S_p, S_w] (Eq. 4 with the plunging and the
    withdrawing coefficients: an upward force holds the rod against sinking, a downward one
    against rising).  Returns ``(torque_gravity, lowest, highest)``.
    """
    q = float(y[0])
    z, _, _, _ = K.single_kinematics(q, 0.0, p[_L], p[_Q0])
    _, torque_g, lever_x, lever_z = K.single_dynamics(q, 0.0, p[_M], p[_L], p[_Q0], p[_G])
    if z <= 0.0 or p[_ON] == 0.0:
        return torque_g, 0.0, 0.0
    s_h = forces.static_horizontal_bound(z, p[_DC], p[_RHO], p[_G], p[_ETAH])
    volume = forces.immersed_volume(z, p[_DC], math.cos(q))
    # a lambda of hundreds on a tip deeper than the rod is wide: (z / d_c) ** lambda exceeds
    # every float.  inf is then the true bound (the sand holds whatever is asked of it), so
    # the overflow is no error to warn about (numpy's RuntimeWarning leaked onto stderr)
    with np.errstate(over="ignore"):
        s_p = forces.static_vertical_bound(z, volume, p[_DC], p[_RHO], p[_G], p[_ETAVP],
                                           p[_LAMP])
        s_w = forces.static_vertical_bound(z, volume, p[_DC], p[_RHO], p[_G], p[_ETAVW],
                                           p[_LAMW])

    def torque(lever, force):  # a lever of 0 carries no torque, even of an infinite bound
        return 0.0 if lever == 0.0 else lever * force

    ends_z = (torque(lever_z, -s_p), torque(lever_z, s_w))
    lowest = -abs(lever_x) * s_h + min(ends_z)
    highest = abs(lever_x) * s_h + max(ends_z)
    return torque_g, lowest, highest


def stop_kind(y, p):
    """``"rest"`` if the static resistance can hold the rod at rest at ``y`` against gravity,
    else ``"turning point"`` (the rod swings back), with the direction it then moves (+1/-1)."""
    torque_g, lowest, highest = holding_torque_range(y, p)
    if lowest <= -torque_g <= highest:
        return "rest", 0.0
    return "turning point", 1.0 if torque_g + (highest if torque_g < 0 else lowest) > 0 else -1.0


def _continue_until_rest(t, y, p, t_max, max_switches, fun=None):
    """From a turning point, follow the general sign logic until the rod sticks.

    Regimes change where V_Ez or V_Ex changes sign, i.e. where one of the factors q, q' of
    :func:`_factor_signs` vanishes: at q = 0 (V_Ez; the rod passes the vertical) and at q' = 0
    (both; there :func:`stop_kind` decides between rest and a new swing).  The side of the
    vertical the rod is on is carried from regime to regime (a state on q = 0 has none of its
    own).  Returns ``(status, phases, pieces, ts, ys, steps, rest_time)``.
    """
    phases, pieces, ts_all, ys_all = [], [], [], []
    steps = 0
    fun = CountedRHS(rhs) if fun is None else fun
    kind, direction = stop_kind(y, p)
    side = 1.0 if y[0] >= 0.0 else -1.0
    reasons = {"q' = 0": "q' = 0", "q = 0": "V_Ez = 0 (vertical)", "leave": "tip left the bed",
               None: "t_max"}
    for _ in range(max_switches):
        if kind == "rest":
            return 0, phases, pieces, ts_all, ys_all, steps, t
        # sign(V_Ex) = sign(q'), sign(V_Ez) = -sign(q') sign(q)
        sx, sz = direction, -direction * side
        status, t_end, y_end, sol, reason = _events_phase(y, t, t_max, p, sx, sz, fun)
        if status in (4, 6):
            return status, phases, pieces, ts_all, ys_all, steps, None
        steps += sol.t.size - 1
        ts, ys = trimmed(sol, t_end, y_end)
        ts_all.append(ts[1:])
        ys_all.append(ys[:, 1:])
        pieces.append((t, t_end, sol.sol))
        phases.append(Phase(t, float(t_end), "plunging" if sz > 0 else "withdrawing", sx, sz,
                            reasons[reason]))
        t, y = float(t_end), np.asarray(y_end, dtype=float)
        if status == 2:
            return 2, phases, pieces, ts_all, ys_all, steps, None
        if status == 1:
            return 1, phases, pieces, ts_all, ys_all, steps, None
        if reason == "q = 0":
            side = direction  # the rod moves on through the vertical
        else:
            kind, direction = stop_kind(y, p)
            if y[0] != 0.0:
                side = 1.0 if y[0] > 0.0 else -1.0
    return 3, phases, pieces, ts_all, ys_all, steps, None


def validate_impact(q0_deg, dq0):
    """Checked (q0 in degrees, dq0 in rad/s): 0 < q0 < 90 and dq0 <= 0 (towards the bed)."""
    q0_deg = check_angle_deg("q0", q0_deg)
    dq0 = check_number("dq0", dq0)
    if dq0 > 0.0:
        raise ParameterError(f"dq0 must be <= 0 rad/s: a positive rate moves the tip away from "
                             f"the bed (got {dq0!r})")
    if dq0 < -1000.0:
        raise ParameterError(f"dq0 must be in [-1000, 0] rad/s (got {dq0!r})")
    return q0_deg, dq0


#: Largest explicit-Euler step accepted (s): above it the first phase holds only a few steps.
EULER_MAX_STEP = 1e-3


def check_arguments(q0_deg, dq0, model, method, step, t_max, until_rest, max_switches,
                    record_every=None):
    """Validate the arguments of :func:`simulate_single` without simulating.

    Returns ``(q0_deg, dq0, model, t_max, step)`` normalised; raises :class:`ParameterError`
    naming the first bad argument and its allowed range.
    """
    q0_deg, dq0 = validate_impact(q0_deg, dq0)
    model = SinglePendulum() if model is None else model
    if not isinstance(model, SinglePendulum):
        raise ParameterError("model must be a SinglePendulum record")
    if method not in METHODS:
        raise ParameterError(f"method must be one of {METHODS} (got {method!r})")
    t_max = check_positive("t_max", t_max, 100.0)
    if method == "euler":
        step = check_step("step", step, t_max, EULER_MAX_STEP)
        check_record_every(record_every, math.ceil(t_max / step))
    else:
        # events ignores the step, but a value that euler would refuse is refused here too
        step = check_positive("step", step, EULER_MAX_STEP)
        if record_every is not None:
            check_record_every(record_every, 1)
    until_rest = check_flag("until_rest", until_rest)
    if until_rest and method != "events":
        raise ParameterError("until_rest needs method 'events' (the general sign logic is "
                             "event-driven)")
    check_count("max_switches", max_switches, 1, MAX_SWITCHES)
    return q0_deg, dq0, model, t_max, step


def simulate_single(q0_deg: float = 30.0, dq0: float = -3.0, model: SinglePendulum | None = None,
                    method: str = "events", step: float = 2e-5, t_max: float = 2.0,
                    record_every: int | None = None, until_rest: bool = False,
                    max_switches: int = 200) -> SimulationResult:
    """Simulate the single pendulum from impact to the paper's stopping time.

    Parameters
    ----------
    q0_deg : float
        Impact angle q0 (degrees, in (0, 90)); it also fixes the bed surface.
    dq0 : float
        Impact angular velocity (rad/s, <= 0, i.e. towards the bed).
    model : SinglePendulum, optional
        Physical parameters; the paper's by default.
    method : {"events", "euler"}
        Adaptive integration with exact event location, or the paper's explicit Euler.
    step : float
        Euler step (s), in (0, 1e-3]; ignored by ``events``.  2e-5 s reproduces the paper.
    t_max : float
        Time limit (s), in (0, 100].
    record_every : int, optional
        Euler: keep every k-th step in ``t``/``y`` (default: about 4000 points per phase).
    until_rest : bool
        ``events`` only: after the paper's stopping time, go on through further swings (the
        general sign logic) until the static resistance holds the rod (``rest_time``), the tip
        leaves the bed or ``t_max``.
    max_switches : int
        Bound on the number of regimes followed with ``until_rest``.

    Returns
    -------
    SimulationResult
        ``stopping_time`` (s), ``phases``, dense ``sol`` and ``extras`` with ``q_min_deg``,
        ``q_max_deg``, ``dq_min``, ``dq_max``, ``z_tip_max`` (m) up to the stopping time,
        ``stop_kind`` (``"rest"`` or ``"turning point"``) and, with ``until_rest``,
        ``rest_time`` (s or None), ``rest_q_deg`` and ``final_status``.

    Examples
    --------
    The paper's fastest impact (q0 = 30 deg, q0' = -3 rad/s), solved exactly:

    >>> from granlib.models.single import simulate_single
    >>> result = simulate_single(30.0, -3.0)
    >>> print(f"{result.stopping_time:.6f} s, {result.message}")
    0.430262 s, stopping criterion met
    >>> [phase.regime for phase in result.phases], result.extras["stop_kind"]
    (['plunging', 'withdrawing'], 'turning point')
    """
    q0_deg, dq0, model, t_max, step = check_arguments(q0_deg, dq0, model, method, step, t_max,
                                                      until_rest, max_switches, record_every)
    p = pack(model, math.radians(q0_deg))
    y = np.array([math.radians(q0_deg), dq0])
    t = 0.0
    phases, pieces, ts_all, ys_all = [], [], [], []
    steps = 0
    status = 1
    extremum_states, boundary_states = [], [y.copy()]
    fun = CountedRHS(rhs)  # one budget of evaluations for the whole run
    # Euler: running minimum of the mechanical energy and the rise that marks instability
    energy = np.array([float(_energy(y, p)), energy_tolerance(y, p)])
    for regime, sx, sz, direction in PAPER_PHASES:
        if method == "events":
            status, t_end, y_end, sol, _ = _events_phase(y, t, t_max, p, sx, sz, fun)
            steps += sol.t.size - 1
            extremum_states += [ye.T[:, ts <= t_end] for ye, ts in
                                zip(sol.y_events[3:], sol.t_events[3:], strict=True)
                                if ye.size]
            pieces.append((t, t_end, sol.sol))
            ts, ys = (sol.t, sol.y) if status == 1 else trimmed(sol, t_end, y_end)
        else:
            every = record_every or max(1, int((t_max - t) / step) // 4000)
            status, t_end, y_end, ts, ys, n, extremes = _euler_phase(
                y, t, step, t_max, p, sx, sz, direction, every, energy)
            steps += n
            extremum_states.append(extremes)
            pieces.append((t, t_end, _linear(ts, ys)))
        ts_all.append(ts if not ts_all else ts[1:])
        ys_all.append(ys if not ys_all else ys[:, 1:])
        reason = {0: "V_Ez = 0", 1: "t_max", 2: "tip left the bed", 4: "step limit",
                  5: "step too coarse (unstable)", 6: "solver failure"}[status]
        phases.append(Phase(t, float(t_end), regime, sx, sz, reason))
        t, y = float(t_end), np.asarray(y_end, dtype=float)
        boundary_states.append(y.copy())
        # the paper's While loop goes on only while Chop[q', 10^-6] != 0: a plunge that ends
        # with the rod at rest before the vertical is already the stop
        if status != 0 or abs(y[1]) < PAPER_RATE_ZERO:
            break
    result = SimulationResult(
        t=np.concatenate(ts_all), y=np.concatenate(ys_all, axis=1), status=status,
        stopping_time=t if status == 0 else None, method=method, phases=phases, steps=steps,
        sol=PiecewiseSolution(pieces))
    result.extras = _summaries(np.column_stack([np.array(boundary_states).T] + extremum_states),
                               p)
    if status == 0:
        result.extras["stop_kind"] = stop_kind(y, p)[0]
    if until_rest and status == 0:
        final, more, more_pieces, more_t, more_y, more_steps, rest_time = _continue_until_rest(
            t, np.array([y[0], 0.0]), p, t_max, max_switches, fun)
        result.phases += more
        result.sol = PiecewiseSolution(pieces + more_pieces)
        result.t = np.concatenate([result.t] + more_t)
        result.y = np.concatenate([result.y] + more_y, axis=1)
        result.steps += more_steps
        result.extras["rest_time"] = rest_time
        result.extras["rest_q_deg"] = (math.degrees(result.y[0, -1]) if rest_time is not None
                                       else None)
        result.extras["final_status"] = REST_MESSAGES[final]
    elif until_rest:
        # the paper's stop was never reached, so neither was rest: say why, as the double does
        result.extras.update(rest_time=None, rest_q_deg=None,
                             final_status=REST_MESSAGES.get(status, result.message))
    return result


def _summaries(candidates, p):
    """Extremes of q, q' and z_tip over candidate states (2, n).

    ``events``: the phase boundaries and the states where q'' = 0 or dz_tip/dt = 0 (located by
    events), which is where the extremes lie; ``euler``: every step.
    """
    y = np.asarray(candidates)
    z = tip_state(y, p)[0]
    return {"q_min_deg": math.degrees(y[0].min()), "q_max_deg": math.degrees(y[0].max()),
            "dq_min": float(y[1].min()), "dq_max": float(y[1].max()),
            "z_tip_max": float(max(z.max(), 0.0))}


def tip_state(y, p):
    """Arrays (z_tip, L_E, V_Ex, V_Ez) for states ``y`` of shape (2, n)."""
    y = np.asarray(y, dtype=float).reshape(2, -1)
    out = np.array([K.single_kinematics(a, b, p[_L], p[_Q0]) for a, b in y.T]).T
    return out


def resistance_along(result: SimulationResult, q0_deg: float, model: SinglePendulum | None = None,
                     t=None):
    """Resistance (F_x, F_z) (N) along a solution, with each phase's frozen signs.

    Returns ``(t, F)`` with ``F`` of shape (2, len(t)).
    """
    model = SinglePendulum() if model is None else model
    p = pack(model, math.radians(q0_deg))
    t = result.t if t is None else np.asarray(t, dtype=float)
    y = result.sol(t)
    F = np.zeros((2, t.size))
    for ph in result.phases:
        mask = (t >= ph.start) & (t <= ph.end)
        for i in np.flatnonzero(mask):
            F[:, i] = force_at(y[0, i], y[1, i], p, ph.sgn_x, ph.sgn_z)
    return t, F
