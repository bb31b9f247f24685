r"""The double pendulum striking the bed (Eq. 6-7 of the paper) and its three solution methods.

State ``y = (q1, q2, q1', q2')`` (rad, rad/s).  The generated Eq. (6)-(7) read

.. math::

    A(q)\,\ddot q = b(q, \dot q) + B(q)\,F,

    F = (F_x, F_z),

with A the (symmetric) mass matrix and :math:`B = J^T`, J the Jacobian of the velocity of the
material point of link 2 at E, :math:`V_E = J \dot q`.  The 2x2 systems are solved in closed
form (Cramer's rule) inside the compiled code.

The methods (``method=``):

``events`` (default)
    Event-driven: the motion is split into smooth *regimes* ``(mode_x, mode_z)``, each mode in
    {+1, -1, 0}.  A mode of +-1 says the component of V_E has that sign and the force component
    follows the sign law, Eq. (1)-(4); a mode of 0 says the component is *held* at zero -- the
    Filippov sliding mode that the 20-fold jump of the vertical static coefficient between
    plunging and withdrawing creates -- and the force component is the equivalent control that
    keeps it at zero, which must lie within the static bounds.  Each regime is integrated with
    DOP853 (rtol 1e-11) with the regime frozen -- the compiled one of
    :mod:`granlib.solvers.dopri` (:data:`COMPILED_SOLVER`), scipy's method step for step --
    and its end (a velocity component reaching zero, an equivalent force reaching a bound, the
    tip leaving the bed, a joint reaching the surface, the stopping criterion) is located by
    the solver's events.  At a switch, the new modes are the unique solution of a small
    box-constrained mixed linear complementarity problem (MLCP) on the components whose
    velocity is zero.  The engine is :mod:`granlib.solvers.events`, shared with the chain.
``heun``
    The loop of ``rk4`` (below) with Heun's second-order step: the method whose stopping
    times match every digit the paper prints for the double pendulum at h = 1e-6 s, although
    the paper names RK4.
``rk4``
    The paper's method as it names it: classical RK4 with a fixed step (1e-6 s) on the whole
    interval, the signs of V_E evaluated by ``sign()`` at every stage (Mathematica's
    ``FixedStep`` with
    ``Sign``), stopping at the first step end where ``|q1'|`` and ``|q2'|`` are both below the
    threshold (2e-3 rad/s): the paper's ``EventLocator`` on ``If[... < 2 10^-3 && ..., 0, 1]``
    with ``LinearInterpolation``, whose root between a step with value 1 and one with value 0
    is the end of that step.  Where the exact solution slides (V_Ez held at 0) this method
    chatters inside the steps (the stages straddle V_Ez = 0); at the step ends V_Ez stays a
    few 1e-5 m/s on the withdrawing side (q10' = q20' = -5, -3 rad/s: one sign change of V_Ez
    in the whole run) or changes sign every few tens of steps (-1 rad/s).  That error is O(h):
    the stopping time converges to the ``events`` one at first order.

Stopping time (every method): the first time at which ``max(|q1'|, |q2'|)`` falls below the
threshold.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba.extending import register_jitable

from ..params import (
    DoublePendulum,
    ParameterError,
    check_angle_deg,
    check_number,
    check_run_options,
)
from ..solvers import events
from ..solvers.compile_cache import jit
from ..solvers.events import REGIME_NAMES, RegimeModel
from ..solvers.integrators import (
    ENERGY_CHECK_EVERY,
    JOINT_IN_BED,
    REST_MESSAGES,
    Phase,
    PiecewiseSolution,
    SimulationResult,
    instability_tolerance,
    make_rk4_step,
    put_column,
    track_extremes,
)
from ..symbolic import _generated as gen
from . import kernels as K
from .forces import immersed_volume

__all__ = ["pack", "rhs", "rhs_sign", "rk4_step_reference", "rk4_steps", "regime_rhs",
           "regime_terms", "simulate_double",
           "force_along", "tip_velocity", "METHODS", "RK4_MAX_STEP", "REGIME_NAMES",
           "COMPILED_SOLVER", "regime_model"]

#: The methods of :func:`simulate_double`: exact event-driven, RK4 (the method the paper's
#: code names) or Heun (the paper's method: it reproduces every printed digit).
METHODS = ("events", "rk4", "heun")

#: The fixed-step methods and the code of their step in the compiled loop.
FIXED_STEP_SCHEMES = {"rk4": 0, "heun": 1}

#: Largest fixed step (RK4 or Heun) accepted (s).
RK4_MAX_STEP = 1e-4

#: Largest |impact angular velocity| accepted (rad/s).
DQ_MAX = 1000.0

# Packed parameter layout: DoublePendulum.as_array() then q10, q20 (rad).
(_M1, _M2, _L1, _L2, _DC, _RHO, _G, _ON, _BETA, _ETAH, _ETAVP, _LAMP, _ETAVW, _LAMW,
 _Q10, _Q20) = range(16)

RTOL, ATOL = events.RTOL, events.ATOL

#: Whether ``events`` integrates its regimes with the compiled DOP853 of
#: :mod:`granlib.solvers.dopri` (True) or with scipy's ``solve_ivp`` (False): the same method.
COMPILED_SOLVER = True


def pack(model: DoublePendulum, q10: float, q20: float) -> np.ndarray:
    """Packed float array of the model and the impact angles ``q10, q20`` (rad)."""
    return np.concatenate([model.as_array(), [q10, q20]])


# --------------------------------------------------------------------------------------------
# compiled model
# --------------------------------------------------------------------------------------------

# The small functions of the step are inlined where they are called, as numba IR before type
# inference (``njit(inline="always")``), not as typed overloads (``register_jitable(inline=
# "always")``): the typed inliner runs numba's untyped passes again and retypes the caller at
# every call site, nested ones included, which took 5 s of CPU to compile one RK4 step on a
# fresh install.  The machine code is the same.
_inline = numba.njit(inline="always")

@_inline
def _solve2(a11, a12, a21, a22, r1, r2):
    """(x1, x2) solving [[a11, a12], [a21, a22]] x = r by Cramer's rule."""
    det = a11 * a22 - a12 * a21
    return (r1 * a22 - a12 * r2) / det, (a11 * r2 - a21 * r1) / det


@_inline
def _kinematics(y, p):
    """(z_tip, L_E, V_Ex, V_Ez) for the state ``y``."""
    return K.double_kinematics(y[0], y[1], y[2], y[3], p[_L1], p[_L2], p[_Q10], p[_Q20])


@_inline
def _law(sgn_x, sgn_z, z, vx, vz, q2, p):
    """Resistance (F_x, F_z) (N) of Eq. (1)-(4) at E with the given signs (0 if switched off)."""
    if p[_ON] == 0.0:
        return 0.0, 0.0
    return K.resistance_force(sgn_x, sgn_z, vx, vz, z, math.tan(q2), math.cos(q2), p[_DC],
                              p[_RHO], p[_G], p[_BETA], p[_ETAH], p[_ETAVP], p[_LAMP],
                              p[_ETAVW], p[_LAMW])


@_inline
def _accel_at(q1, q2, dq1, dq2, p, sgn_x, sgn_z, z, vx, vz):
    """(q1'', q2'') of Eq. (6)-(7), the sign law evaluated at the given signs, tip depth z and
    velocity (vx, vz) of E."""
    a11, a12, a21, a22, b1, b2, B11, B12, B21, B22 = K.double_dynamics(
        q1, q2, dq1, dq2, p[_M1], p[_M2], p[_L1], p[_L2], p[_Q10], p[_Q20], p[_G])
    fx, fz = _law(sgn_x, sgn_z, z, vx, vz, q2, p)
    return _solve2(a11, a12, a21, a22, b1 + B11 * fx + B12 * fz, b2 + B21 * fx + B22 * fz)


@_inline
def _accel(q1, q2, dq1, dq2, p, sgn_x, sgn_z):
    """(q1'', q2'') of Eq. (6)-(7) with the sign law evaluated at the given signs."""
    z, _, vx, vz = K.double_kinematics(q1, q2, dq1, dq2, p[_L1], p[_L2], p[_Q10], p[_Q20])
    return _accel_at(q1, q2, dq1, dq2, p, sgn_x, sgn_z, z, vx, vz)


@_inline
def _accel_sign(q1, q2, dq1, dq2, p):
    """(q1'', q2'') with the signs of V_E evaluated at this state, ``Sign[V_E]``."""
    z, _, vx, vz = K.double_kinematics(q1, q2, dq1, dq2, p[_L1], p[_L2], p[_Q10], p[_Q20])
    return _accel_at(q1, q2, dq1, dq2, p, K.sign(vx), K.sign(vz), z, vx, vz)


@_inline
def _rate(y, dd1, dd2):
    """dy/dt = (q1', q2', q1'', q2'') from the state and the two accelerations."""
    out = np.empty(4)
    out[0] = y[2]
    out[1] = y[3]
    out[2] = dd1
    out[3] = dd2
    return out


@jit
def rhs(t, y, p, sgn_x, sgn_z):
    """Eq. (6)-(7) as a first-order system, the signs of V_Ex, V_Ez frozen to ``sgn_x, sgn_z``.

    A sign of 0 follows the paper's listing (no force in that direction, eta_v = 0).
    """
    dd1, dd2 = _accel(y[0], y[1], y[2], y[3], p, sgn_x, sgn_z)
    return _rate(y, dd1, dd2)


@jit
def rhs_sign(t, y, p, s1, s2):
    """Eq. (6)-(7) with ``Sign[V_E]`` evaluated at every call (the paper's FixedStep method).

    ``s1, s2`` are ignored (they exist for the common step signature).
    """
    dd1, dd2 = _accel_sign(y[0], y[1], y[2], y[3], p)
    return _rate(y, dd1, dd2)


@jit
def regime_terms(y, p, mode_x, mode_z):
    r"""Everything a regime needs at state ``y``, as a float array of 20 entries.

    With :math:`\dot V_E = a_0 + W F` (:math:`W = J A^{-1} B`, :math:`a_0 = J A^{-1} b +
    \dot J \dot q`) and the force split into the sign-law part of the non-held components and
    the equivalent control of the held ones (mode 0), the entries are

    ``0-1`` :math:`A^{-1} b`; ``2-5`` :math:`M = A^{-1} B` (row major); ``6-7`` :math:`a_0`
    (m/s^2); ``8-11`` W (row major, 1/kg); ``12-13`` the force F actually applied in this
    regime (N), the held components' equivalent control included; ``14`` S_x, the horizontal
    static bound; ``15`` S_p, ``16`` S_w, the vertical static bounds for plunging and
    withdrawing (N); ``17-18`` V_E (m/s); ``19`` z_tip (m).
    """
    q1, q2, dq1, dq2 = y[0], y[1], y[2], y[3]
    a11, a12, a21, a22, b1, b2, B11, B12, B21, B22 = K.double_dynamics(
        q1, q2, dq1, dq2, p[_M1], p[_M2], p[_L1], p[_L2], p[_Q10], p[_Q20], p[_G])
    J11, J12, J21, J22, jdx, jdz = K.double_velocity_jacobian(
        q1, q2, dq1, dq2, p[_L1], p[_L2], p[_Q10], p[_Q20])
    z, _, vx, vz = K.double_kinematics(q1, q2, dq1, dq2, p[_L1], p[_L2], p[_Q10], p[_Q20])
    u1, u2 = _solve2(a11, a12, a21, a22, b1, b2)
    m11, m21 = _solve2(a11, a12, a21, a22, B11, B21)
    m12, m22 = _solve2(a11, a12, a21, a22, B12, B22)
    a0x = J11 * u1 + J12 * u2 + jdx
    a0z = J21 * u1 + J22 * u2 + jdz
    w11 = J11 * m11 + J12 * m21
    w12 = J11 * m12 + J12 * m22
    w21 = J21 * m11 + J22 * m21
    w22 = J21 * m12 + J22 * m22
    # a held component gets sign 0: the law then gives it no force (no drag at V = 0, eta_v = 0)
    fx, fz = _law(mode_x, mode_z, z, vx, vz, q2, p)
    if mode_x == 0.0 and mode_z == 0.0:
        fx, fz = _solve2(w11, w12, w21, w22, -a0x, -a0z)
    elif mode_x == 0.0:
        fx = -(a0x + w12 * fz) / w11
    elif mode_z == 0.0:
        fz = -(a0z + w21 * fx) / w22
    sx = sp = sw = 0.0
    if p[_ON] != 0.0 and z > 0.0:
        sx = K.static_horizontal_bound(z, p[_DC], p[_RHO], p[_G], p[_ETAH])
        volume = immersed_volume(z, p[_DC], math.cos(q2))
        sp = K.static_vertical_bound(z, volume, p[_DC], p[_RHO], p[_G], p[_ETAVP], p[_LAMP])
        sw = K.static_vertical_bound(z, volume, p[_DC], p[_RHO], p[_G], p[_ETAVW], p[_LAMW])
    out = np.empty(20)
    out[0] = u1
    out[1] = u2
    out[2] = m11
    out[3] = m12
    out[4] = m21
    out[5] = m22
    out[6] = a0x
    out[7] = a0z
    out[8] = w11
    out[9] = w12
    out[10] = w21
    out[11] = w22
    out[12] = fx
    out[13] = fz
    out[14] = sx
    out[15] = sp
    out[16] = sw
    out[17] = vx
    out[18] = vz
    out[19] = z
    return out


@jit
def regime_rhs(t, y, p, mode_x, mode_z):
    """Right-hand side in the regime ``(mode_x, mode_z)`` (mode 0 = component held at zero)."""
    r = regime_terms(y, p, mode_x, mode_z)
    out = np.empty(4)
    out[0] = y[2]
    out[1] = y[3]
    # (the terms have the layout of granlib.solvers.events.layout(2): one q'' formula)
    out[2] = events.regime_acceleration(r, 2, 0)
    out[3] = events.regime_acceleration(r, 2, 1)
    return out


@_inline
def _joint_depth(y, p):
    """Depth of the joint A below the bed's surface (m; negative above it)."""
    return K.double_joint_depth(y[0], p[_L1], p[_L2], p[_Q10], p[_Q20])[0]


@jit
def _joint_depths(y, p):
    """:func:`_joint_depth` as the one-entry array :class:`granlib.solvers.events.RegimeModel`
    takes."""
    out = np.empty(1)
    out[0] = _joint_depth(y, p)
    return out


@jit
def _tip_rate(y, p):
    # dz_tip/dt: the velocity of E when the surface passes through the tip (q10, q20 := q1, q2
    # make z_tip = 0 and E the tip), so the generated kinematics give it without a new formula
    return K.double_kinematics(y[0], y[1], y[2], y[3], p[_L1], p[_L2], y[0], y[1])[3]


def tip_velocity(q1, q2, dq1, dq2, L1, L2):
    """Velocity (x, z) of the tip of link 2 (m/s), from the generated kinematics (Python)."""
    _, _, vx, vz = gen.double_kinematics(q1, q2, dq1, dq2, L1, L2, q1, q2)
    return vx, vz


# --------------------------------------------------------------------------------------------
# rk4: the paper's fixed-step method
# --------------------------------------------------------------------------------------------

#: The generic compiled RK4 step on ``rhs_sign`` (arrays); the loop below uses the fused
#: scalar step, which is the same arithmetic (tested bit for bit against this one).
rk4_step_reference = make_rk4_step(rhs_sign)


@register_jitable
def _rk4_step(q1, q2, dq1, dq2, h, p):
    """One classical RK4 step of the ``rhs_sign`` system on scalars.

    The operations are those of :func:`granlib.solvers.integrators.make_rk4_step`, in the same
    order, without its small temporary arrays (allocating them took 60 % of the run time).  Returns
    the new state and, for free, ``(z_tip, V_Ex, V_Ez)`` at the *initial* state (stage 1).
    """
    z, _, vx, vz = K.double_kinematics(q1, q2, dq1, dq2, p[_L1], p[_L2], p[_Q10], p[_Q20])
    a1, a2 = _accel_at(q1, q2, dq1, dq2, p, K.sign(vx), K.sign(vz), z, vx, vz)
    u = 0.5 * h
    # stage 2 at y + h/2 k1, k1 = (dq1, dq2, a1, a2)
    s1, s2, s3, s4 = q1 + u * dq1, q2 + u * dq2, dq1 + u * a1, dq2 + u * a2
    b1, b2 = _accel_sign(s1, s2, s3, s4, p)
    k2 = (s3, s4, b1, b2)
    # stage 3 at y + h/2 k2
    s1, s2, s3, s4 = q1 + u * k2[0], q2 + u * k2[1], dq1 + u * b1, dq2 + u * b2
    c1, c2 = _accel_sign(s1, s2, s3, s4, p)
    k3 = (s3, s4, c1, c2)
    # stage 4 at y + h k3
    s1, s2, s3, s4 = q1 + h * k3[0], q2 + h * k3[1], dq1 + h * c1, dq2 + h * c2
    e1, e2 = _accel_sign(s1, s2, s3, s4, p)
    k4 = (s3, s4, e1, e2)
    return (q1 + h * (dq1 + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]) / 6.0,
            q2 + h * (dq2 + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]) / 6.0,
            dq1 + h * (a1 + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]) / 6.0,
            dq2 + h * (a2 + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]) / 6.0, z, vx, vz)


@jit
def rk4_steps(y0, h, n, p):
    """``n`` fused RK4 steps from ``y0`` (for tests and benchmarks); returns the state."""
    q1, q2, dq1, dq2 = y0[0], y0[1], y0[2], y0[3]
    for _ in range(n):
        q1, q2, dq1, dq2, _, _, _ = _rk4_step(q1, q2, dq1, dq2, h, p)
    return np.array([q1, q2, dq1, dq2])


@register_jitable
def _heun_step(q1, q2, dq1, dq2, h, p):
    """One Heun (explicit trapezoid) step of the ``rhs_sign`` system on scalars.

    Tableau ``c = (0, 1), a21 = 1, b = (1/2, 1/2)`` (Heun, 1900; Hairer, Norsett & Wanner,
    *Solving ODEs I*, II.1), with ``sign()`` at both stages.  The arithmetic is that of the
    generic tableau loop of :mod:`granlib.studies.interpretations` -- ``y + (h b1) k1 + (h b2) k2``
    -- so the two agree bit for bit.  Returns the new state and ``(z_tip, V_Ex, V_Ez)`` at the
    initial state, like :func:`_rk4_step`.
    """
    z, _, vx, vz = K.double_kinematics(q1, q2, dq1, dq2, p[_L1], p[_L2], p[_Q10], p[_Q20])
    a1, a2 = _accel_at(q1, q2, dq1, dq2, p, K.sign(vx), K.sign(vz), z, vx, vz)
    s1, s2, s3, s4 = q1 + h * dq1, q2 + h * dq2, dq1 + h * a1, dq2 + h * a2
    b1, b2 = _accel_sign(s1, s2, s3, s4, p)
    u = h * 0.5
    return (q1 + u * dq1 + u * s3, q2 + u * dq2 + u * s4,
            dq1 + u * a1 + u * b1, dq2 + u * a2 + u * b2, z, vx, vz)


@register_jitable
def _fixed_step(scheme, q1, q2, dq1, dq2, h, p):
    """The step of :data:`FIXED_STEP_SCHEMES` ``scheme`` (0 = RK4, 1 = Heun)."""
    if scheme == 1:
        return _heun_step(q1, q2, dq1, dq2, h, p)
    return _rk4_step(q1, q2, dq1, dq2, h, p)


@jit
def _energy(y, p):
    kinetic, potential = K.double_energy(y[0], y[1], y[2], y[3], p[_M1], p[_M2], p[_L1],
                                         p[_L2], p[_Q10], p[_Q20], p[_G])
    return kinetic + potential


def energy_tolerance(y0, p):
    """:func:`granlib.solvers.integrators.instability_tolerance` for the chain struck at ``y0``."""
    return instability_tolerance(_energy(np.asarray(y0, dtype=float), p),
                                 _energy(np.zeros(4), p))


@jit
def _rk4_run(y0, h, t_max, p, threshold, record_every, scheme=0, energy_tol=np.inf):
    """Fixed-step RK4 (``scheme`` 0) or Heun (1) from (0, y0) until the stopping criterion,
    the tip leaving or t_max.

    Returns ``(status, t_end, y_end, ts, ys, n_steps, extremes, flips_x, flips_z)``: status 0 =
    criterion met at the end of step ``n_steps``, 1 = t_max, 2 = tip left the bed (z_tip < 0
    at the end of step ``n_steps``), 5 = the step is too coarse for stability: step
    ``n_steps + 1`` would be non-finite, or would raise the mechanical energy by more than
    ``energy_tol`` (J) above its running minimum (the run ends at the last state before);
    ``extremes`` (4, 9) holds the states of smallest and largest q1, q2, q1', q2' and of the
    deepest tip over *every* step; ``flips_x, flips_z`` count the steps at whose end the sign
    of V_Ex, V_Ez differs from that at the previous one.  The last step is shortened to end
    at ``t_max`` exactly.
    """
    # t_max / h is an integer up to round-off for the usual inputs: do not add a spurious step
    n_last = max(1, int(math.ceil(t_max / h * (1.0 - 1e-12))))
    n_max = n_last
    n_rec = n_max // record_every + 3
    ts = np.empty(n_rec)
    ys = np.empty((4, n_rec))
    ts[0] = 0.0
    put_column(ys, 0, y0)
    k = 1
    y = y0.copy()
    y_new = y0.copy()
    ext = np.empty((4, 9))
    for j in range(9):
        put_column(ext, j, y0)
    z_best, _, vx, vz = _kinematics(y0, p)
    sx_old = K.sign(vx)
    sz_old = K.sign(vz)
    flips_x = 0
    flips_z = 0
    e_min = _energy(y0, p)
    n = 0
    status = 1
    # The step returns the kinematics of its initial state, so the checks on the end of step i
    # (tip depth, signs) are made at the start of step i + 1 -- no extra evaluation per step.
    # The rate criterion needs no kinematics and is checked at once.
    while True:
        if n == n_max:
            z, _, vx, vz = _kinematics(y, p)
        else:
            h_n = t_max - (n_last - 1) * h if n == n_last - 1 else h
            y_new[0], y_new[1], y_new[2], y_new[3], z, vx, vz = _fixed_step(
                scheme, y[0], y[1], y[2], y[3], h_n, p)
        t_n = t_max if n == n_last else n * h
        if n > 0:
            # (z, vx, vz) belong to y, the end of step n
            z_best = track_extremes(y, z, ext, z_best)
            sx = K.sign(vx)
            sz = K.sign(vz)
            flips_x += sx != sx_old
            flips_z += sz != sz_old
            sx_old = sx
            sz_old = sz
            if _joint_depth(y, p) >= 0.0:
                status = JOINT_IN_BED
            elif z < 0.0:
                status = 2
            elif abs(y[2]) < threshold and abs(y[3]) < threshold:
                status = 0
            if (status != 1 or n == n_max) and _energy(y, p) > e_min + energy_tol:
                # a run away between two energy checks (an unstable step grows the state by
                # orders of magnitude in a few steps) must not end as a stop or an exit
                status = 5
            if status != 1 or n % record_every == 0 or n == n_max:
                ts[k] = t_n
                put_column(ys, k, y)
                k += 1
            if status != 1 or n == n_max:
                break
        unstable = not (math.isfinite(y_new[0]) and math.isfinite(y_new[1])
                        and math.isfinite(y_new[2]) and math.isfinite(y_new[3]))
        if not unstable and (n % ENERGY_CHECK_EVERY == 0 or n == n_last - 1):
            e = _energy(y_new, p)
            unstable = e > e_min + energy_tol
            e_min = min(e_min, e)
        if unstable:
            # the step is too coarse for stability: end at y, the last stable state
            if n > 0 and n % record_every != 0:
                ts[k] = t_n
                put_column(ys, k, y)
                k += 1
            status = 5
            break
        if abs(y_new[2]) < threshold and abs(y_new[3]) < threshold:
            # criterion at the end of step n + 1: finish it now (its kinematics are needed for
            # the tip check and the counts) rather than take one more step
            for r in range(4):
                y[r] = y_new[r]
            n += 1
            n_max = n
            continue
        # (copies as loops here and below: a slice assignment compiles slowly, and a call of
        # a helper at every step costs run time)
        for r in range(4):
            y[r] = y_new[r]
        n += 1
    t_end = t_max if n == n_last else n * h
    return status, t_end, y, ts[:k], ys[:, :k], n, ext, flips_x, flips_z


def _linear(ts, ys):
    return lambda t: np.vstack([np.interp(t, ts, row) for row in ys])


# --------------------------------------------------------------------------------------------
# events: exact, event-driven regimes
# --------------------------------------------------------------------------------------------

@jit
def _kin3(y, p):
    """(z_tip, V_Ex, V_Ez) at state ``y``."""
    z, _, vx, vz = _kinematics(y, p)
    return z, vx, vz


def _mass_jacobian(y, p):
    """(A, J): the mass matrix and the Jacobian of V_E at ``y`` (numpy, for the projection)."""
    q1, q2, dq1, dq2 = y
    J11, J12, J21, J22, _, _ = gen.double_velocity_jacobian(q1, q2, dq1, dq2, p[_L1], p[_L2],
                                                             p[_Q10], p[_Q20])
    a11, a12, a21, a22, *_ = gen.double_dynamics(q1, q2, dq1, dq2, p[_M1], p[_M2], p[_L1],
                                                  p[_L2], p[_Q10], p[_Q20], p[_G])
    return np.array([[a11, a12], [a21, a22]]), np.array([[J11, J12], [J21, J22]])


@jit
def _regime_rhs_c(t, y, args, out):
    # regime_rhs for granlib.solvers.dopri: args = p, mode_x, mode_z, threshold, surface
    k = args.size
    r = regime_rhs(t, y, args, args[k - 4], args[k - 3])
    for i in range(4):
        out[i] = r[i]


@jit
def _regime_events_c(t, y, args, out):
    # every event of the regime for granlib.solvers.dopri (events.compiled_events_layout)
    k = args.size
    mx, mz = args[k - 4], args[k - 3]
    r = regime_terms(y, args, mx, mz)
    events.fill_regime_events(out, 2, y, r, _tip_rate(y, args), _joint_depths(y, args), args)


def regime_model(p) -> RegimeModel:
    """The double pendulum (packed parameters ``p``) as :mod:`granlib.solvers.events` sees it."""
    return RegimeModel(n=2, regime_terms=regime_terms, regime_rhs=regime_rhs, kinematics=_kin3,
                       tip_rate=_tip_rate, mass_jacobian=_mass_jacobian,
                       length=float(p[_L1] + p[_L2]), joint_depths=_joint_depths,
                       compiled=(_regime_rhs_c, _regime_events_c) if COMPILED_SOLVER else None)


def _bounds(r):
    """(lower, upper) bounds (N) of F_x and F_z from ``regime_terms`` output ``r``."""
    return events.bounds(r, events.layout(2))


def _mlcp(y, p, modes, zero):
    """:func:`granlib.solvers.events.mlcp` for the double pendulum."""
    return events.mlcp(regime_model(p), y, p, modes, zero)


# --------------------------------------------------------------------------------------------
# driver
# --------------------------------------------------------------------------------------------

def validate_impact(q10_deg, q20_deg, dq10, dq20, model):
    """Checked impact angles (degrees) and rates (rad/s); the impact must drive the tip down."""
    q10_deg = check_angle_deg("q10", q10_deg)
    q20_deg = check_angle_deg("q20", q20_deg)
    dq10 = check_number("dq10", dq10)
    dq20 = check_number("dq20", dq20)
    for name, value in (("dq10", dq10), ("dq20", dq20)):
        if abs(value) > DQ_MAX:
            raise ParameterError(f"{name} must be in [-{DQ_MAX:g}, {DQ_MAX:g}] rad/s "
                                 f"(got {value!r})")
    _, rate = tip_velocity(math.radians(q10_deg), math.radians(q20_deg), dq10, dq20,
                           model.L1, model.L2)
    if not rate > 0.0:
        raise ParameterError(
            f"dq10, dq20 must move the tip into the bed (initial dz_tip/dt > 0); got dq10="
            f"{dq10!r}, dq20={dq20!r} rad/s, giving dz_tip/dt = {rate:.6g} m/s")
    return q10_deg, q20_deg, dq10, dq20


def check_arguments(q10_deg, q20_deg, dq10, dq20, model, method, step, t_max, threshold,
                    record_every=None, max_switches=200, until_rest=False):
    """Validate the arguments of :func:`simulate_double` without simulating.

    Returns ``(q10_deg, q20_deg, dq10, dq20, model, t_max, threshold, step)`` normalised;
    raises :class:`ParameterError` naming the first bad argument and its allowed range.
    """
    model = DoublePendulum() if model is None else model
    if not isinstance(model, DoublePendulum):
        raise ParameterError("model must be a DoublePendulum record")
    q10_deg, q20_deg, dq10, dq20 = validate_impact(q10_deg, q20_deg, dq10, dq20, model)
    if method not in METHODS:
        raise ParameterError(f"method must be one of {METHODS} (got {method!r})")
    t_max, threshold, step = check_run_options(method, FIXED_STEP_SCHEMES, step, RK4_MAX_STEP,
                                               t_max, threshold, record_every, until_rest,
                                               max_switches)
    return q10_deg, q20_deg, dq10, dq20, model, t_max, threshold, step


def simulate_double(q10_deg: float = 75.0, q20_deg: float = 45.0, dq10: float = -5.0,
                    dq20: float = -5.0, model: DoublePendulum | None = None,
                    method: str = "events", step: float = 1e-6, t_max: float = 1.0,
                    threshold: float = 2e-3, record_every: int | None = None,
                    max_switches: int = 200, until_rest: bool = False) -> SimulationResult:
    """Simulate the double pendulum from impact to the paper's stopping time.

    Parameters
    ----------
    q10_deg, q20_deg : float
        Impact angles of links 1 and 2 from the vertical (degrees, in (0, 90)); they also fix
        the bed surface (the tip's depth at impact).
    dq10, dq20 : float
        Impact angular velocities (rad/s, in [-1000, 1000]); together they must drive the tip
        into the bed.
    model : DoublePendulum, optional
        Physical parameters; the paper's by default.
    method : {"events", "rk4", "heun"}
        Event-driven regimes with exact switching (default); the fixed-step classical RK4 the
        paper names; or the fixed-step Heun method, which reproduces every digit the paper
        prints for this model (the book's chapter on the readings shows the evidence).
    step : float
        Fixed step (s) of ``rk4``/``heun``, in (0, 1e-4]; ignored by ``events``.  The paper
        uses 1e-6 s.
    t_max : float
        Time limit (s), in (0, 100].
    threshold : float
        Stopping criterion: both ``|q1'|`` and ``|q2'|`` below it (rad/s), in (0, 1].
    record_every : int, optional
        RK4: keep every k-th step in ``t``/``y`` (default: about 4000 points).
    max_switches : int
        ``events``: most regime switches before giving up (status 3).
    until_rest : bool
        ``events``: go on past the stopping criterion to a permanent rest (both velocity
        components of E held, regime ``"stick"``) or t_max; ``status`` is then 0 whenever the
        criterion was met, the last phase telling how the run ended.

    Returns
    -------
    SimulationResult
        ``stopping_time`` (s), ``phases``, ``sol`` and ``extras`` with ``q1_min_deg``,
        ``q1_max_deg``, ``q2_min_deg``, ``q2_max_deg`` (degrees), ``dq1_min``, ``dq1_max``,
        ``dq2_min``, ``dq2_max`` (rad/s), ``z_tip_max`` (m) -- exact extremes up to the end,
        whatever the output sampling -- and, for ``rk4``, ``sign_flips_x``, ``sign_flips_z``
        (steps at which the sign of V_Ex, V_Ez changed); for ``events``, ``switches``.

    Examples
    --------
    The paper's fastest impact (q10 = 75 deg, q20 = 45 deg, both rates -5 rad/s), exactly:

    >>> from granlib.models.double import simulate_double
    >>> result = simulate_double(75.0, 45.0, -5.0, -5.0)
    >>> print(f"{result.stopping_time:.6f} s, {result.extras['stop_kind']}")
    0.389608 s, rest
    >>> [phase.regime for phase in result.phases][:3]
    ['free', 'free', 'sliding z']
    """
    q10_deg, q20_deg, dq10, dq20, model, t_max, threshold, step = check_arguments(
        q10_deg, q20_deg, dq10, dq20, model, method, step, t_max, threshold, record_every,
        max_switches, until_rest)
    q10, q20 = math.radians(q10_deg), math.radians(q20_deg)
    p = pack(model, q10, q20)
    y0 = np.array([q10, q20, dq10, dq20])
    if method in FIXED_STEP_SCHEMES:
        every = record_every or max(1, int(t_max / step) // 4000)
        status, t_end, _, ts, ys, n, ext, flips_x, flips_z = _rk4_run(
            y0, step, t_max, p, threshold, every, FIXED_STEP_SCHEMES[method],
            energy_tolerance(y0, p))
        phases = [Phase(0.0, float(t_end), "fixed step", None, None,
                        {0: "stopping criterion", 1: "t_max", 2: "tip left the bed",
                         5: "step too coarse (unstable)",
                         JOINT_IN_BED: "joint 1 reached the bed"}[status])]
        result = SimulationResult(t=ts, y=ys, status=int(status),
                                  stopping_time=float(t_end) if status == 0 else None,
                                  method=method, phases=phases, steps=int(n),
                                  sol=_linear(ts, ys))
        result.extras = _summaries(np.column_stack([y0, ext, ys[:, -1]]), p)
        result.extras.update(sign_flips_x=int(flips_x), sign_flips_z=int(flips_z))
        return result
    run = events.run_regimes(regime_model(p), y0, p, t_max, threshold, max_switches,
                             until_rest)
    result = SimulationResult(t=run["t"], y=run["y"], status=run["status"],
                              stopping_time=run["stopping_time"] if run["status"] == 0 else None,
                              method=method, phases=run["phases"], steps=run["steps"],
                              sol=PiecewiseSolution(run["pieces"]))
    result.extras = _summaries(run["candidates"], p)
    result.extras["switches"] = run["switches"]
    if result.stopping_time is not None:
        result.extras["stop_kind"] = stop_kind(result.sol(result.stopping_time)[:, 0], p)
    if until_rest:
        last = result.phases[-1] if result.phases else None
        at_rest = last is not None and last.regime == "stick"
        result.extras["rest_time"] = last.start if at_rest else None
        rest_state = result.sol(last.start)[:, 0] if at_rest else None
        result.extras["rest_q1_deg"] = math.degrees(rest_state[0]) if at_rest else None
        result.extras["rest_q2_deg"] = math.degrees(rest_state[1]) if at_rest else None
        # what ended the run, not its status (0 once the criterion was met): 200 switches
        # past the stopping time are not "t_max reached"
        final = 0 if at_rest else (run["ended"] or 1)
        result.extras["final_status"] = REST_MESSAGES[final]
    return result


def stop_kind(y, p) -> str:
    """``"rest"`` if the static resistance can hold the chain still in the configuration of
    ``y`` (its rates set to zero), else ``"turning point"``.

    With the velocity of E zero, both components take part in the box-constrained
    complementarity problem of :func:`_mlcp`; the chain sticks when the solution holds both.
    """
    still = np.array([y[0], y[1], 0.0, 0.0])
    modes = _mlcp(still, p, (0.0, 0.0), (0, 1))
    return "rest" if modes == (0.0, 0.0) else "turning point"


def _summaries(candidates, p):
    """Extremes of q1, q2 (degrees), q1', q2' (rad/s) and z_tip (m) over candidate states
    (4, n): for ``events`` the regime boundaries and the located extrema, for ``rk4`` the
    extreme states over every step."""
    y = np.asarray(candidates, dtype=float)
    z = np.array([gen.double_kinematics(*s, p[_L1], p[_L2], p[_Q10], p[_Q20])[0] for s in y.T])
    return {"q1_min_deg": math.degrees(y[0].min()), "q1_max_deg": math.degrees(y[0].max()),
            "q2_min_deg": math.degrees(y[1].min()), "q2_max_deg": math.degrees(y[1].max()),
            "dq1_min": float(y[2].min()), "dq1_max": float(y[2].max()),
            "dq2_min": float(y[3].min()), "dq2_max": float(y[3].max()),
            "z_tip_max": float(max(z.max(), 0.0))}


def force_along(result: SimulationResult, q10_deg: float = 75.0, q20_deg: float = 45.0,
                model: DoublePendulum | None = None, t=None):
    """Force and bounds along an ``events`` solution, with each regime's modes.

    Returns ``(t, F, lower, upper, V)``: ``F`` (2, n) the force at E (N) -- sign law or
    equivalent control --, ``lower``/``upper`` (2, n) its static bounds (N), ``V`` (2, n) the
    velocity of E (m/s).
    """
    model = DoublePendulum() if model is None else model
    p = pack(model, math.radians(q10_deg), math.radians(q20_deg))
    t = result.t if t is None else np.asarray(t, dtype=float)
    y = result.sol(t)
    F, lower, upper, V = (np.full((2, t.size), np.nan) for _ in range(4))
    for ph in result.phases:
        for i in np.flatnonzero((t >= ph.start) & (t <= ph.end)):
            r = regime_terms(y[:, i], p, ph.sgn_x, ph.sgn_z)
            F[:, i] = r[12:14]
            lower[:, i], upper[:, i] = _bounds(r)
            V[:, i] = r[17:19]
    return t, F, lower, upper, V
