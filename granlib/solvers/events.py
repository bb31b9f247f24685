r"""The exact, event-driven method for a chain of n >= 2 links (the double pendulum and longer).

A model is described to this module by a :class:`RegimeModel`: its compiled *regime terms*
(below), its right-hand side, its kinematics and, for the projection at a switch, its mass
matrix and the Jacobian of E.  :mod:`granlib.models.double` (closed-form 2 x 2 terms) and
:mod:`granlib.models.chain` (terms generated for any n) both run on this one engine, under
the paper's point force and with O pinned (the distributed law and the free base have the
fixed-step methods only).

The motion is split into smooth *regimes* ``(mode_x, mode_z)``, each mode in {+1, -1, 0}.
A mode of +-1 says the component of V_E has that sign and the force component follows the
sign law, Eq. (1)-(4); a mode of 0 says the component is *held* at zero -- the Filippov
sliding mode that the 20-fold jump of the vertical static coefficient between plunging and
withdrawing creates -- and the force component is the equivalent control that keeps it at
zero, which must lie within the static bounds.  With

.. math::

    \begin{aligned}
    \dot V_E &= a_0 + W F, \\
    W &= J_E M^{-1} J_E^T, \\
    a_0 &= J_E M^{-1} f + \dot J_E \dot q,
    \end{aligned}

the held components' force solves the 1 x 1 or 2 x 2 system :math:`(a_0 + W F)_h = 0`.  Each
regime is integrated with DOP853 (rtol 1e-11) with the regime frozen: the compiled one of
:mod:`granlib.solvers.dopri` when the model hands in its compiled right-hand side and events
(``RegimeModel.compiled``, as both models do), else scipy's ``solve_ivp``, the same method.
Its end (a velocity component reaching zero, an equivalent force reaching a bound, the tip
leaving the bed, a joint reaching the surface, the stopping criterion) is located by the
solver's events.
At a switch the new modes are the unique solution of a small box-constrained mixed linear
complementarity problem (MLCP) on the components whose velocity is zero (:func:`mlcp`).

For two links, both components held means q' = 0 (J_E is regular off q1 = q2): a permanent
rest.  For three links or more the links above a held tip still form a linkage with
n - 2 degrees of freedom that nothing damps; the regime ``"stick"`` is then integrated like
the others, with the equivalent control as the force, until that force reaches a static
bound.

Regime terms
------------
``regime_terms(y, p, mode_x, mode_z)`` returns a float array, :func:`layout` giving the
offsets: ``u = M^{-1} f`` (n); ``M^{-1} J_E^T`` (n x 2, row major); ``a_0`` (2, m/s^2);
``W`` (2 x 2 row major, 1/kg); the force F applied in the regime (2, N), the held components'
equivalent control included; ``S_x``, the horizontal static bound, and ``S_p``, ``S_w``, the
vertical ones for plunging and withdrawing (N); ``V_E`` (2, m/s); ``z_tip`` (m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba.extending import register_jitable

from .compile_cache import jit
from .integrators import (
    JOINT_IN_BED,
    MAX_RHS_EVALUATIONS,
    SURFACE_TOL,
    CountedRHS,
    Phase,
    guarded_solve_compiled,
    guarded_solve_ivp,
    scan_piece,
    trimmed,
)
from .integrators import event as _event

__all__ = ["RegimeModel", "Layout", "layout", "mlcp", "project", "run_regimes", "regime_name",
           "REGIME_NAMES", "RTOL", "ATOL", "MLCP_TOL", "JOINT_IN_BED",
           "VELOCITY_TOL", "regime_args", "compiled_events_layout", "fill_regime_events",
           "regime_acceleration", "mlcp_modes"]

#: Relative and absolute tolerances of the adaptive integration of each regime (DOP853).
RTOL, ATOL = 1e-11, 1e-12

#: Relative tolerance of the MLCP's complementarity tests (accelerations, forces).
MLCP_TOL = 1e-9

#: A velocity component's zero is located this far (m/s) on its far side, so that a regime
#: starting on it (up to the round-off of the switch) is not ended at its start.  It must
#: stand clear of the round-off of the event function itself: V_E of a few m/s carries about
#: 1e-15 m/s, and a start value within that noise let the root finder return the regime's
#: start (a run that switched 200 times at one instant, found in the uncertainty study).  The
#: located instant moves by ``VELOCITY_TOL / abs(dV/dt)``: about 1e-13 s at the paper's
#: accelerations of some 10 m/s^2.
VELOCITY_TOL = 1e-12

#: Regime name for (mode_x held, mode_z held).
REGIME_NAMES = {(False, False): "free", (False, True): "sliding z", (True, False): "sliding x",
                (True, True): "stick"}

_COMPONENT = ("x", "z")


@dataclass(frozen=True)
class Layout:
    """Offsets into the regime terms of a model with ``n`` degrees of freedom."""

    n: int

    @property
    def u(self):
        return 0

    @property
    def minv_jt(self):
        return self.n

    @property
    def a0(self):
        return 3 * self.n

    @property
    def w(self):
        return 3 * self.n + 2

    @property
    def force(self):
        return 3 * self.n + 6

    @property
    def s_x(self):
        return 3 * self.n + 8

    @property
    def s_p(self):
        return 3 * self.n + 9

    @property
    def s_w(self):
        return 3 * self.n + 10

    @property
    def v(self):
        return 3 * self.n + 11

    @property
    def z(self):
        return 3 * self.n + 13

    @property
    def size(self):
        return 3 * self.n + 14


def layout(n: int) -> Layout:
    """The :class:`Layout` of the regime terms for ``n`` degrees of freedom."""
    return Layout(n)


@dataclass(frozen=True)
class RegimeModel:
    """What the engine needs of a model with ``n`` degrees of freedom.

    Attributes
    ----------
    n : int
        Degrees of freedom (links); the state is ``(q_1 ... q_n, q_1' ... q_n')``.
    regime_terms : callable
        Compiled ``(y, p, mode_x, mode_z) -> array`` (the module's *regime terms*).
    regime_rhs : callable
        Compiled ``(t, y, p, mode_x, mode_z) -> dy/dt`` in that regime.
    kinematics : callable
        ``(y, p) -> (z_tip, V_Ex, V_Ez)`` (m, m/s).
    tip_rate : callable
        ``(y, p) -> dz_tip/dt`` (m/s), the velocity of the tip itself (not of E).
    mass_jacobian : callable
        ``(y, p) -> (M, J)``: the n x n mass matrix and the 2 x n Jacobian of V_E (numpy).
    length : float
        The chain's length (m): scales the tolerance past which the tip has left the bed.
    joint_depths : callable or None
        ``(y, p) -> depths (m)`` of the joints above the tip (positive below the surface);
        each reaching 0 ends the run with status
        :data:`~granlib.solvers.integrators.JOINT_IN_BED`.
    compiled : tuple or None
        ``(rhs, events)``: the regime's right-hand side and all its event functions
        (:func:`compiled_events_layout`) as compiled functions ``f(t, y, args, out)`` for
        :func:`granlib.solvers.dopri.solve`, ``args`` being ``p`` followed by ``mode_x, mode_z,
        threshold, surface`` (:func:`regime_args`).  With them each regime is integrated by
        the compiled DOP853 of :mod:`granlib.solvers.dopri` (the same method as scipy's, step for
        step); without, by scipy's ``solve_ivp``.
    """

    n: int
    regime_terms: object
    regime_rhs: object
    kinematics: object
    tip_rate: object
    mass_jacobian: object
    length: float
    joint_depths: object = None
    compiled: object = None

    @property
    def layout(self) -> Layout:
        return Layout(self.n)

    @property
    def permanent_stick(self) -> bool:
        """Whether holding both components of V_E holds the whole chain (n <= 2)."""
        return self.n <= 2


def regime_name(modes) -> str:
    """``"free"``, ``"sliding x"``, ``"sliding z"`` or ``"stick"`` for ``(mode_x, mode_z)``."""
    return REGIME_NAMES[(modes[0] == 0.0, modes[1] == 0.0)]


def bounds(r, lay: Layout):
    """(lower, upper) bounds (N) of F_x and F_z from regime terms ``r``."""
    return (np.array([-r[lay.s_x], -r[lay.s_p]]), np.array([r[lay.s_x], r[lay.s_w]]))


#: The choices of a zero component in the MLCP, in the order they are tried: moving in +,
#: moving in -, held (ties between choices keep the earlier one).
_CHOICES = (1.0, -1.0, 0.0)


@jit
def mlcp_modes(r, n, zero_x, zero_z, mode_x, mode_z, tol):
    """The MLCP of :func:`mlcp` on the regime terms ``r`` (:func:`layout`, ``n`` degrees of
    freedom; evaluated with the zero components' modes set to +1): ``(found, mode_x,
    mode_z)``, the modes of the zero components replaced by the consistent choice.  ``found``
    is False only if no choice can be assessed (non-finite terms).  Compiled: the 1 x 1 and
    2 x 2 systems are solved in closed form."""
    for i in range(3 * n, 3 * n + 11):
        if not math.isfinite(r[i]):
            return False, mode_x, mode_z
    a0 = (r[3 * n], r[3 * n + 1])
    w = ((r[3 * n + 2], r[3 * n + 3]), (r[3 * n + 4], r[3 * n + 5]))
    lo = (-r[3 * n + 8], -r[3 * n + 9])
    hi = (r[3 * n + 8], r[3 * n + 10])
    zero = (zero_x, zero_z)
    known = (0.0 if zero_x else r[3 * n + 6], 0.0 if zero_z else r[3 * n + 7])
    acc_known = (a0[0] + w[0][0] * known[0] + w[0][1] * known[1],
                 a0[1] + w[1][0] * known[0] + w[1][1] * known[1])
    # violations are measured per component against the size of the terms that make them up
    # (the round-off they can carry): one scale for both would let a huge bound of one (a
    # withdrawing bound of 1e11 N at a large exponent lambda) swamp the other
    span = (max(abs(hi[0] - lo[0]), 1e-300), max(abs(hi[1] - lo[1]), 1e-300))
    both = zero_x and zero_z
    first = 0 if zero_x else 1              # the only zero component when one is zero
    best_x, best_z = mode_x, mode_z
    best_violation = math.inf
    found = False
    choice = np.zeros(2)
    force = np.zeros(2)
    for index in range(9 if both else 3):
        if both:
            choice[0] = _CHOICES[index // 3]
            choice[1] = _CHOICES[index % 3]
        else:
            choice[first] = _CHOICES[index]
        for c in range(2):
            force[c] = known[c]
            if zero[c] and choice[c] != 0.0:
                # moving in + is opposed by the lower bound, in - by the upper one
                force[c] = lo[c] if choice[c] > 0.0 else hi[c]
        held_x = zero_x and choice[0] == 0.0
        held_z = zero_z and choice[1] == 0.0
        if held_x and held_z:
            det = w[0][0] * w[1][1] - w[0][1] * w[1][0]
            squares = w[0][0] ** 2 + w[0][1] ** 2 + w[1][0] ** 2 + w[1][1] ** 2
            root = math.sqrt(max(squares * squares - 4.0 * det * det, 0.0))
            # the 2-norm condition number s_max / s_min = s_max^2 / |det|
            if det == 0.0 or 0.5 * (squares + root) / abs(det) > 1e10:
                continue
            b0, b1 = -acc_known[0], -acc_known[1]
            force[0] = (b0 * w[1][1] - w[0][1] * b1) / det
            force[1] = (w[0][0] * b1 - w[1][0] * b0) / det
        elif held_x or held_z:
            h = 0 if held_x else 1
            o = 1 - h
            if w[h][h] == 0.0:
                continue
            rhs = acc_known[h] + (w[h][o] * force[o] if zero[o] else 0.0)
            force[h] = -rhs / w[h][h]
        violation = 0.0
        for c in range(2):
            if not zero[c]:
                continue
            acc = acc_known[c]
            for j in range(2):
                if zero[j]:
                    acc += w[c][j] * force[j]
            scale = abs(a0[c]) + abs(w[c][0]) * abs(force[0]) + abs(w[c][1]) * abs(force[1]) \
                + 1e-300
            if choice[c] > 0.0:
                violation = max(violation, -acc / scale)
            elif choice[c] < 0.0:
                violation = max(violation, acc / scale)
            else:
                violation = max(violation, (lo[c] - force[c]) / span[c],
                                (force[c] - hi[c]) / span[c])
        if violation < best_violation - tol:
            found = True
            best_violation = violation
            best_x = choice[0] if zero_x else mode_x
            best_z = choice[1] if zero_z else mode_z
    return found, best_x, best_z


def mlcp(model: RegimeModel, y, p, modes, zero):
    """New modes for the components in ``zero`` (velocity 0 at state ``y``), the other
    component's mode and sign-law force kept.

    Box-constrained mixed LCP: for each zero component c either ``F_c = lower`` and
    ``a_c >= 0`` (it moves in +), ``F_c = upper`` and ``a_c <= 0`` (moves in -), or
    ``lower <= F_c <= upper`` and ``a_c = 0`` (held), with ``a = a0 + W F``.  W is symmetric
    positive definite where J_E has rank 2, so exactly one combination is consistent; the
    <= 9 combinations are enumerated (:func:`mlcp_modes`, compiled) and the one violating the
    conditions least is taken (ties from round-off: the first tried).  Where W is singular (two
    links aligned: E can only move normal to them) holding both components is undetermined
    and is skipped; the others remain well posed.
    """
    zero_x, zero_z = 0 in zero, 1 in zero
    # modes of the zero components do not matter for a0, W and the bounds; +1 avoids the
    # both-held equivalent control, which is singular where W is
    probe = (1.0 if zero_x else modes[0], 1.0 if zero_z else modes[1])
    r = model.regime_terms(y, p, *probe)
    found, mode_x, mode_z = mlcp_modes(r, model.n, zero_x, zero_z, float(modes[0]),
                                       float(modes[1]), MLCP_TOL)
    if not found:
        raise FloatingPointError("the switch's complementarity problem has non-finite terms")
    return (mode_x, mode_z)


def project(model: RegimeModel, y, p, modes):
    """Set the held velocity components exactly to zero (smallest change in the kinetic-energy
    metric): removes the O(tolerance) velocity the event location leaves at a switch."""
    held = [c for c in range(2) if modes[c] == 0.0]
    if not held:
        return y
    n = model.n
    M, J = model.mass_jacobian(y, p)
    J = np.asarray(J)[held]
    dq = np.asarray(y[n:], dtype=float)
    MinvJt = np.linalg.solve(M, J.T)
    correction = MinvJt @ np.linalg.solve(J @ MinvJt, J @ dq)
    out = np.array(y, dtype=float)
    out[n:] = dq - correction
    return out


def _regime_events(model: RegimeModel, modes, threshold):
    """(events, labels) for solve_ivp in the regime ``modes``.

    Labels are ``("velocity", c)``, ``("exit", c, bound)`` (bound -1 lower, +1 upper),
    ``("leave",)``, ``("joint", j)`` (terminal) and ``("level",)``, ``("extremum",)`` (not
    terminal).
    """
    lay, n, terms = model.layout, model.n, model.regime_terms
    events, labels = [], []
    for c in range(2):
        m = modes[c]
        if m != 0.0:
            # m * V_c decreases through 0: the component's velocity reaches zero.  A regime
            # often starts with V_c = 0 (it began where another component's velocity did, or
            # this one's left its bound); a function exactly 0 at the start would count as a
            # root there whenever the first solver step ends on the wrong side (V_c moving
            # away and back within one step), and end the regime before it has begun: the
            # zero is moved VELOCITY_TOL (m/s) past round-off instead.
            events.append(_event(lambda t, y, p, mx, mz, i=lay.v + c, m=m:
                                 m * terms(y, p, mx, mz)[i] + VELOCITY_TOL, -1.0))
            labels.append(("velocity", c))
        else:
            lo_index = lay.s_x if c == 0 else lay.s_p
            hi_index = lay.s_x if c == 0 else lay.s_w
            # the equivalent force reaches its lower / upper static bound
            events.append(_event(lambda t, y, p, mx, mz, f=lay.force + c, i=lo_index:
                                 (lambda r: r[f] + r[i])(terms(y, p, mx, mz)), -1.0))
            labels.append(("exit", c, -1))
            events.append(_event(lambda t, y, p, mx, mz, f=lay.force + c, i=hi_index:
                                 (lambda r: r[i] - r[f])(terms(y, p, mx, mz)), -1.0))
            labels.append(("exit", c, +1))
    # the tip leaves once it is above the surface by more than round-off (at impact it is on
    # the surface, and a run too short to move the state must not count as an exit)
    surface = SURFACE_TOL * model.length
    kin = model.kinematics
    events.append(_event(lambda t, y, p, mx, mz: kin(y, p)[0] + surface, -1.0))
    labels.append(("leave",))
    if model.joint_depths is not None:
        depths = model.joint_depths
        for j in range(n - 1):
            events.append(_event(lambda t, y, p, mx, mz, j=j: depths(y, p)[j], 1.0))
            labels.append(("joint", j + 1))
    # The stopping criterion max_i |q_i'| < threshold is not one event function: that one
    # dips below zero and back within a single step when q' passes through the small box
    # (it does, at the end of the motion), so solve_ivp would miss it.  The levels
    # q_i' = +-threshold are crossed transversally; the criterion is checked at each crossing.
    nonterminal = [lambda t, y, p, mx, mz, j=j, s=s: y[j] - s * threshold
                   for j in range(n, 2 * n) for s in (1.0, -1.0)]
    labels += [("level",)] * (2 * n)
    # where each q_i (q_i' = 0), each q_i' (q_i'' = 0) and z_tip (dz_tip/dt = 0) are extreme,
    # so that the summaries are exact whatever the output sampling
    rhs, tip_rate = model.regime_rhs, model.tip_rate
    nonterminal += [lambda t, y, p, mx, mz, j=j: y[j] for j in range(n, 2 * n)]
    nonterminal += [lambda t, y, p, mx, mz, j=j: rhs(t, y, p, mx, mz)[j]
                    for j in range(n, 2 * n)]
    nonterminal += [lambda t, y, p, mx, mz: tip_rate(y, p)]
    labels += [("extremum",)] * (2 * n + 1)
    for f in nonterminal:
        f.terminal = False
        events.append(f)
    return events, labels


def regime_args(p, modes, threshold, length):
    """The ``args`` of the compiled regime functions: ``p``, then ``mode_x, mode_z,
    threshold, surface`` (the height above the surface past which the tip has left, m)."""
    return np.concatenate([p, [modes[0], modes[1], threshold, SURFACE_TOL * length]])


def compiled_events_layout(n, modes):
    """(labels, directions, terminal) of the compiled event function of a regime.

    The event function writes ``5n + 5`` values: for each component c of V_E two slots --
    ``m V_c + VELOCITY_TOL`` and the constant 1 (never zero) when its mode m is +-1; its
    equivalent force above the lower bound and below the upper one when it is held -- then
    the tip's depth plus the surface tolerance, the n - 1 joints' depths, the 2n levels
    ``q_i' -+ threshold``, and the 2n + 1 extremum functions ``q_i'``, ``q_i''``,
    ``dz_tip/dt``: the functions the solve_ivp path builds (``_regime_events``), in its
    order.
    """
    labels, directions, terminal = [], [], []
    for c in range(2):
        if modes[c] != 0.0:
            labels += [("velocity", c), ("never",)]
        else:
            labels += [("exit", c, -1), ("exit", c, +1)]
        directions += [-1.0, -1.0]
        terminal += [1, 1]
    labels.append(("leave",))
    directions.append(-1.0)
    terminal.append(1)
    labels += [("joint", j + 1) for j in range(n - 1)]
    directions += [1.0] * (n - 1)
    terminal += [1] * (n - 1)
    labels += [("level",)] * (2 * n) + [("extremum",)] * (2 * n + 1)
    directions += [0.0] * (4 * n + 1)
    terminal += [0] * (4 * n + 1)
    return labels, np.array(directions), np.array(terminal)


@register_jitable
def regime_acceleration(r, n, i):
    """q_i'' (rad/s^2) from the regime terms ``r`` (:func:`layout`):
    ``u_i + (M^{-1} J_E^T F)_i``.  For compiled callers."""
    k = 3 * n + 6
    return r[i] + r[n + 2 * i] * r[k] + r[n + 2 * i + 1] * r[k + 1]


@register_jitable
def fill_regime_events(out, n, y, r, tip_rate, depths, args):
    """The compiled event values of :func:`compiled_events_layout` into ``out``, from the
    state ``y``, the regime terms ``r`` (:func:`layout`), ``dz_tip/dt``, the joints' depths
    (n - 1; an empty array for a model without joint events) and the regime's ``args``
    (:func:`regime_args`).  For compiled callers."""
    k = args.size
    threshold, surface = args[k - 2], args[k - 1]
    v, force = 3 * n + 11, 3 * n + 6
    for c in range(2):
        m = args[k - 4 + c]
        if m != 0.0:
            out[2 * c] = m * r[v + c] + VELOCITY_TOL
            out[2 * c + 1] = 1.0
        else:
            lo = 3 * n + 8 if c == 0 else 3 * n + 9
            hi = 3 * n + 8 if c == 0 else 3 * n + 10
            out[2 * c] = r[force + c] + r[lo]
            out[2 * c + 1] = r[hi] - r[force + c]
    out[4] = r[3 * n + 13] + surface
    i = 5
    for j in range(n - 1):
        out[i] = depths[j] if depths.size else -1.0
        i += 1
    for j in range(n, 2 * n):
        out[i] = y[j] - threshold
        out[i + 1] = y[j] + threshold
        i += 2
    for j in range(n, 2 * n):
        out[i] = y[j]
        i += 1
    for j in range(n):
        out[i] = regime_acceleration(r, n, j)
        i += 1
    out[i] = tip_rate


def _compiled_solve(model, t_span, y, p, modes, threshold, budget):
    """One regime by the compiled DOP853: ``(sol, labels, failure, nfev)``."""
    rhs, events_fn = model.compiled
    labels, directions, terminal = compiled_events_layout(model.n, modes)
    args = regime_args(p, modes, threshold, model.length)
    sol, failure, nfev = guarded_solve_compiled(rhs, t_span, y, args, events_fn, directions,
                                                terminal, RTOL, ATOL, budget)
    return sol, labels, failure, nfev


def _first_inside(n, sol, labels, threshold, t0, y0, t_end):
    """First time in [t0, t_end] at which every ``|q_i'|`` is below ``threshold``, with the
    state there; (None, None) if there is none."""
    crossings = [(t0, y0)] + [(tk, yk) for i, lab in enumerate(labels) if lab[0] == "level"
                              for tk, yk in zip(sol.t_events[i], sol.y_events[i], strict=True)
                              if tk <= t_end]
    # at a crossing one rate is at the threshold up to the root finder's round-off
    limit = threshold * (1.0 + 1e-9)
    for tk, yk in sorted(crossings, key=lambda item: item[0]):
        if np.max(np.abs(yk[n:])) <= limit:
            return float(tk), np.asarray(yk, dtype=float)
    return None, None


def _end_reason(label):
    kind = label[0]
    if kind == "velocity":
        return f"V_E{_COMPONENT[label[1]]} = 0"
    if kind == "exit":
        c, bound = label[1], label[2]
        name = ("S_x", "S_x") if c == 0 else ("S_p", "S_w")
        return f"F_{_COMPONENT[c]} reached {'-' if bound < 0 else '+'}{name[bound > 0]}"
    if kind == "joint":
        return f"joint {label[1]} reached the bed"
    return {"leave": "tip left the bed", "criterion": "stopping criterion", "t_max": "t_max"}[kind]


def initial_modes(model: RegimeModel, y, p):
    """The regime at state ``y``: the signs of V_E, and the MLCP for a zero component."""
    _, vx, vz = model.kinematics(y, p)
    modes = (float(np.sign(vx)), float(np.sign(vz)))
    zero = [c for c in range(2) if modes[c] == 0.0]
    return mlcp(model, y, p, modes, zero) if zero else modes


def _missed_crossing(model: RegimeModel, sol, t0, t_end, modes, p, args):
    """A velocity component the regime assumes signed (mode +-1), the tip's depth or a
    joint's leaving its side within one solver step
    (:func:`granlib.solvers.integrators.missed_crossing`): at a switch the component starts at zero
    up to round-off, so a quick reversal is a double crossing.  Returns ``(t, y, fired)`` or
    None.  On the compiled solver the samples are scanned with the regime's event function
    (:func:`granlib.solvers.integrators.missed_crossing_compiled`): each check is also given as its
    slot of :func:`compiled_events_layout`, ``(index, sign, offset)``."""
    kin = model.kinematics
    checks = [(2 * c, 1.0, VELOCITY_TOL, lambda y, c=c, m=m: m * kin(y, p)[1 + c],
               ("velocity", c)) for c, m in enumerate(modes) if m != 0.0]
    checks.append((4, 1.0, args[-1], lambda y: kin(y, p)[0], ("leave",)))
    if model.joint_depths is not None:
        depths = model.joint_depths
        checks += [(5 + j, -1.0, 0.0, lambda y, j=j: -depths(y, p)[j], ("joint", j + 1))
                   for j in range(model.n - 1)]
    found = scan_piece(sol, t0, t_end, checks, None if model.compiled is None else (
        model.compiled[1], args, 5 * model.n + 5))
    return None if found is None else (found[0], found[1], [found[2]])


def _switch(model: RegimeModel, y, p, modes, fired):
    """New modes after the terminal events ``fired`` at state ``y``."""
    modes = list(modes)
    zero = set()
    for lab in fired:
        if lab[0] == "velocity":
            c = lab[1]
            modes[c] = 0.0
            zero.add(c)
        elif lab[0] == "exit":
            # the held component leaves on the side whose bound its force reached: the upper
            # bound resists motion in -, the lower one motion in +
            modes[lab[1]] = -1.0 if lab[2] > 0 else 1.0
    # the components still held take part in the complementarity problem as well
    zero |= {c for c in range(2) if modes[c] == 0.0}
    if not zero:
        return tuple(modes)
    return mlcp(model, y, p, tuple(modes), zero)


def run_regimes(model: RegimeModel, y0, p, t_max, threshold, max_switches, until_rest):
    """Integrate regime after regime from ``(0, y0)``.

    Returns a dict: ``t``, ``y`` (the solver's output points), ``status`` (0 criterion met,
    1 t_max, 2 tip left, 3 switch limit, 4 step limit, 6 solver failure, 7 a joint reached
    the bed; 0 whenever the criterion was met), ``ended`` (what ended the run, the same codes,
    0 only for the criterion or a permanent rest), ``stopping_time`` (the first instant
    every ``|q_i'|`` is below ``threshold``, or None), ``phases``, ``steps``, ``pieces`` (for a
    :class:`~granlib.solvers.integrators.PiecewiseSolution`), ``candidates`` (states at which the
    extremes of q, q' and z_tip are attained), ``switches``, ``failure`` and ``joint`` (the
    joint in the bed, or None).  With ``until_rest`` the run goes on past the criterion to a
    permanent rest (two links) or t_max.
    """
    n = model.n
    t = 0.0
    y = np.asarray(y0, dtype=float)
    modes = initial_modes(model, y, p)
    phases, pieces, ts_all, ys_all = [], [], [np.array([0.0])], [y[:, None]]
    candidates = [y.copy()]
    steps = 0
    stopping_time = None
    status = None
    failure = None
    joint = None
    switches = 0
    fun = CountedRHS(model.regime_rhs)  # one budget of evaluations for the whole run
    budget = MAX_RHS_EVALUATIONS  # the same budget, for the compiled solver
    while status is None:
        if modes == (0.0, 0.0) and model.permanent_stick:
            # both components held: V_E = 0, so q' = 0 (J is regular off q1 = q2) and, the
            # state being frozen, the force stays within its bounds for good -- a permanent rest
            phases.append(Phase(t, t_max, "stick", 0.0, 0.0, "rest"))
            frozen = y.copy()
            pieces.append((t, t_max, lambda s, frozen=frozen: np.repeat(
                frozen[:, None], np.size(s), axis=1)))
            # the criterion holds at rest (q' = 0); it was met on reaching it at the latest
            stopping_time = t if stopping_time is None else stopping_time
            status = 0
            break
        if switches >= max_switches:
            status = 3
            break
        y = project(model, y, p, modes)
        if model.compiled is not None:
            sol, labels, failure, used = _compiled_solve(model, (t, t_max), y, p, modes,
                                                         threshold, budget)
            budget -= used
        else:
            events, labels = _regime_events(model, modes, threshold)
            sol, failure = guarded_solve_ivp(fun, (t, t_max), y, events, (p, *modes),
                                             method="DOP853", rtol=RTOL, atol=ATOL)
        if failure is not None:
            # step budget used up (4) or solver failure (6): the regime ends where it began
            phases.append(Phase(t, t, regime_name(modes), modes[0], modes[1],
                                {4: "step limit", 6: "solver failure"}[failure]))
            status = failure
            break
        steps += sol.t.size - 1
        hits = [(sol.t_events[i][0], i) for i, lab in enumerate(labels)
                if lab[0] not in ("level", "extremum", "never") and sol.t_events[i].size]
        if hits:
            t_end = min(h[0] for h in hits)
            fired = [labels[i] for tt, i in hits if tt == t_end]
            y_end = sol.y_events[min(i for tt, i in hits if tt == t_end)][0]
        else:
            t_end, fired, y_end = sol.t[-1], [("t_max",)], sol.y[:, -1]
        missed = _missed_crossing(model, sol, t, t_end, modes, p,
                                  regime_args(p, modes, threshold, model.length))
        if missed is not None:
            t_end, y_end, fired = missed
        if stopping_time is None:
            t_star, y_star = _first_inside(n, sol, labels, threshold, t, y, t_end)
            if t_star is not None:
                stopping_time = t_star
                if not until_rest:
                    t_end, y_end, fired = t_star, y_star, [("criterion",)]
        candidates.extend(yk for i, lab in enumerate(labels) if lab[0] == "extremum"
                          for tk, yk in zip(sol.t_events[i], sol.y_events[i], strict=True)
                          if tk <= t_end)
        ts, ys = trimmed(sol, t_end, y_end)
        ts_all.append(ts[1:])
        ys_all.append(ys[:, 1:])
        pieces.append((t, t_end, sol.sol))
        candidates.append(np.array(y_end, dtype=float))
        phases.append(Phase(t, float(t_end), regime_name(modes), modes[0], modes[1],
                            _end_reason(fired[0])))
        t, y = float(t_end), np.asarray(y_end, dtype=float)
        kinds = {lab[0] for lab in fired}
        if "criterion" in kinds:
            status = 0
            break
        if "joint" in kinds:
            joint = next(lab[1] for lab in fired if lab[0] == "joint")
            status = JOINT_IN_BED
            break
        if "leave" in kinds:
            status = 2
            break
        if "t_max" in kinds:
            status = 1  # 0 below if the criterion was met on the way
            break
        switches += 1
        try:
            modes = _switch(model, y, p, modes, fired)
        except FloatingPointError:
            # the terms of the switch overflowed (an exponent lambda of hundreds on a deep
            # tip): no regime can be chosen, which is a failure of the solution, not a stop
            phases.append(Phase(t, t, regime_name(modes), modes[0], modes[1],
                                "solver failure"))
            failure = status = 6
            break
    # what ended the run, kept apart from ``status``: with until_rest a run that met the
    # criterion has status 0 however it went on, and its final status must still say why it
    # ended (the switch limit is not t_max)
    ended = status
    if stopping_time is not None:
        status = 0
    return dict(t=np.concatenate(ts_all), y=np.concatenate(ys_all, axis=1), status=status,
                stopping_time=stopping_time, phases=phases, steps=steps, pieces=pieces,
                candidates=np.array(candidates).T, switches=switches, failure=failure,
                joint=joint, ended=ended)
