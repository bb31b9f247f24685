r"""A planar chain of n uniform links striking the bed: the paper's model for any n.

State ``y = (q_1 ... q_n, q_1' ... q_n')`` (rad, rad/s).  The generated equations
(:func:`granlib.derivation.derive_chain`, ``granlib/_generated_chain.py``) read

.. math::  M(q)\,\ddot q = f(q, \dot q) + J_E(q)^T F, \qquad F = (F_x, F_z),

M the n x n mass matrix, J_E = dV_E/dq' the 2 x n Jacobian of the velocity of the material
point of the last link at E, and F the resistance of Eq. (1)-(4) at E.  M q'' is solved
numerically (LU, numpy's ``solve`` inside the compiled code).

Methods (this module, for every n = 1 ... 6)
--------------------------------------------
``euler``, ``heun``, ``rk4``
    Fixed step, the signs of V_E evaluated by ``sign()`` at every stage (Mathematica's
    ``FixedStep`` with ``Sign``, as the paper's double-pendulum listing), stopping at the first
    step end where every ``|q_i'|`` is below the threshold.  Tableaux: explicit Euler (Euler,
    1768), Heun's explicit trapezoid (Heun, 1900), classical RK4 (Kutta, 1901); Hairer,
    Norsett & Wanner, *Solving ODEs I*, II.1.

A run also ends, with status 7, when a joint above the tip reaches the bed's surface: the
resistance law acts on the last link's immersed part only, so the model does not cover a
joint dipping in (the message names the joint).  The event-driven exact method of the double
pendulum is not yet generalised to n links; for n = 1 and 2 :mod:`granlib.single` and
:mod:`granlib.double` remain the models the book uses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _generated_chain as gen_chain
from . import events, forces
from .codegen import MAX_LINKS
from .events import JOINT_IN_BED, RegimeModel
from .integrators import (
    ENERGY_CHECK_EVERY,
    REST_MESSAGES,
    Phase,
    PiecewiseSolution,
    SimulationResult,
    instability_tolerance,
    jit,
    track_extremes,
)
from .params import (
    MAX_SWITCHES,
    PHYSICAL_RANGE,
    ParameterError,
    ResistanceCoefficients,
    SinglePendulum,
    _ChainRecord,
    check_angle_deg,
    check_count,
    check_flag,
    check_number,
    check_positive,
    check_range,
    check_record_every,
    check_step,
)

__all__ = ["Chain", "simulate_chain", "fixed_step_run", "state_info", "joint_depths",
           "METHODS", "MAX_LINKS", "chain_terms", "JOINT_IN_BED"]

#: Fixed-step methods and the code of their step in the compiled loop.
METHODS = {"euler": 0, "heun": 1, "rk4": 2}

#: Every method, the exact one first (the default).
ALL_METHODS = ("events", "euler", "heun", "rk4")

#: The methods of one link: the single pendulum's (:mod:`granlib.single`).
ONE_LINK_METHODS = ("events", "euler")

#: Largest fixed step accepted (s).
MAX_STEP = 1e-4

#: Largest |impact angular velocity| accepted (rad/s).
DQ_MAX = 1000.0

# Packed layout: n, d_c, rho, g, on, six coefficients, then m (n), L (n), q0 (n).
_N, _DC, _RHO, _G, _ON, _BETA, _ETAH, _ETAVP, _LAMP, _ETAVW, _LAMW = range(11)
_HEAD = 11



@dataclass(frozen=True)
class Chain(_ChainRecord):
    """A chain of n uniform links pinned at O, its last link's tip striking the bed.

    Parameters
    ----------
    m, L : tuple of float
        Masses (kg) and lengths (m) of links 1 ... n (1 <= n <= 6), from the pivot.
    d_c, rho, g, coefficients, resistance
        As for :class:`granlib.params.DoublePendulum`: the last link's diameter (m), the bed's
        density (kg/m^3), gravity (m/s^2), the resistance coefficients, and whether the bed
        resists at all.
    """

    m: tuple = (1.0, 1.0)
    L: tuple = (0.3, 0.5)
    d_c: float = 0.0254
    rho: float = 2460.0
    g: float = 9.8
    coefficients: ResistanceCoefficients = field(default_factory=ResistanceCoefficients)
    resistance: bool = True

    _PHYSICAL = ("d_c", "rho", "g")  # checked by _ChainRecord, with the coefficients

    def __post_init__(self):
        for name in ("m", "L"):
            value = getattr(self, name)
            if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
                raise ParameterError(f"{name} must be a list of 1 to {MAX_LINKS} numbers, one "
                                     f"per link (got {value!r})")
            lower, upper = PHYSICAL_RANGE[name]
            unit = "kg" if name == "m" else "m"
            object.__setattr__(self, name, tuple(
                check_range(f"{name}[{i}]", v, lower, upper, unit) for i, v in enumerate(value)))
        n = len(self.m)
        if not 1 <= n <= MAX_LINKS:
            raise ParameterError(f"m must hold 1 to {MAX_LINKS} masses, one per link (got {n})")
        if len(self.L) != n:
            raise ParameterError(f"L must hold one length per link: {n} (got {len(self.L)})")
        super().__post_init__()

    @property
    def n(self) -> int:
        return len(self.m)

    def pack(self, q0) -> np.ndarray:
        """Packed float array of the chain and the impact angles ``q0`` (rad)."""
        return np.concatenate([[self.n], self.as_array(), self.m, self.L, q0])


# --------------------------------------------------------------------------------------------
# compiled pieces: one set for every n (n is read from the packed parameters)
# --------------------------------------------------------------------------------------------

_terms_into = gen_chain.chain_terms_into  # register_jitable: inlined into the kernels below
_terms_size = gen_chain.chain_terms_size


def chain_terms(n):
    """The generated function ``chain{n}_terms`` (plain Python)."""
    return getattr(gen_chain, f"chain{n}_terms")


# offsets into the generated outputs (see granlib.codegen.chain_source)
@jit
def _offsets(n):
    """(f, J_x, J_z, z_tip, V_Ex, V_Ez, first joint depth, kinetic)."""
    nn = n * n
    return nn, nn + n, nn + 2 * n, nn + 3 * n + 2, nn + 3 * n + 4, nn + 3 * n + 5, \
        nn + 3 * n + 6, nn + 4 * n + 5


@jit
def _unpack_into(y, p, out):
    n = int(p[_N])
    _terms_into(n, y[:n], y[n:], p[_HEAD:_HEAD + n], p[_HEAD + n:_HEAD + 2 * n],
                p[_HEAD + 2 * n:_HEAD + 3 * n], p[_G], out)


@jit
def _cholesky(M, n):
    """M = C C^T (M symmetric positive definite): C into the lower triangle of M."""
    for j in range(n):
        d = M[j, j]
        for k in range(j):
            d -= M[j, k] * M[j, k]
        d = math.sqrt(d)
        M[j, j] = d
        for i in range(j + 1, n):
            v = M[i, j]
            for k in range(j):
                v -= M[i, k] * M[j, k]
            M[i, j] = v / d


@jit
def _cholesky_solve(C, b, n):
    """b := M^{-1} b, M = C C^T from :func:`_cholesky` (the two triangular solves)."""
    for i in range(n):
        v = b[i]
        for k in range(i):
            v -= C[i, k] * b[k]
        b[i] = v / C[i, i]
    for i in range(n - 1, -1, -1):
        v = b[i]
        for k in range(i + 1, n):
            v -= C[k, i] * b[k]
        b[i] = v / C[i, i]


@jit
def _rate_into(y, p, out, M, b, o):
    """dy/dt into ``out`` with Sign[V_E] at this state (``M``, ``b``, ``o`` are work arrays):
    M q'' = f + J_E^T F solved by Cholesky, M being symmetric positive definite."""
    n = int(p[_N])
    _unpack_into(y, p, o)
    of, ojx, ojz, oz, ovx, ovz, _, _ = _offsets(n)
    for i in range(n):
        for j in range(n):
            M[i, j] = o[i * n + j]
        b[i] = o[of + i]
    z, vx, vz = o[oz], o[ovx], o[ovz]
    if p[_ON] != 0.0 and z > 0.0:
        qn = y[n - 1]
        fx, fz = forces.resistance_force(
            forces.sign(vx), forces.sign(vz), vx, vz, z, math.tan(qn), math.cos(qn),
            p[_DC], p[_RHO], p[_G], p[_BETA], p[_ETAH], p[_ETAVP], p[_LAMP], p[_ETAVW],
            p[_LAMW])
        for i in range(n):
            b[i] += o[ojx + i] * fx + o[ojz + i] * fz
    _cholesky(M, n)
    _cholesky_solve(M, b, n)
    for i in range(n):
        out[i] = y[n + i]
        out[n + i] = b[i]


@jit
def regime_terms(y, p, mode_x, mode_z):
    """The regime terms of :mod:`granlib.events` at state ``y`` in the regime
    ``(mode_x, mode_z)`` (a mode of 0 holds that component of V_E at zero): offsets
    :func:`granlib.events.layout` (n)."""
    n = int(p[_N])
    o = np.empty(_terms_size(n))
    _unpack_into(y, p, o)
    of, ojx, ojz, oz, ovx, ovz, _, _ = _offsets(n)
    M = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            M[i, j] = o[i * n + j]
    _cholesky(M, n)
    u = np.empty(n)
    gx = np.empty(n)
    gz = np.empty(n)
    for i in range(n):
        u[i] = o[of + i]
        gx[i] = o[ojx + i]
        gz[i] = o[ojz + i]
    _cholesky_solve(M, u, n)
    _cholesky_solve(M, gx, n)
    _cholesky_solve(M, gz, n)
    a0x = o[oz - 2]
    a0z = o[oz - 1]
    w11 = w12 = w21 = w22 = 0.0
    for i in range(n):
        a0x += o[ojx + i] * u[i]
        a0z += o[ojz + i] * u[i]
        w11 += o[ojx + i] * gx[i]
        w12 += o[ojx + i] * gz[i]
        w21 += o[ojz + i] * gx[i]
        w22 += o[ojz + i] * gz[i]
    z, vx, vz = o[oz], o[ovx], o[ovz]
    qn = y[n - 1]
    fx = fz = 0.0
    sx = sp = sw = 0.0
    if p[_ON] != 0.0 and z > 0.0:
        # a held component gets sign 0: the law then gives it no force (no drag at V = 0)
        fx, fz = forces.resistance_force(
            mode_x, mode_z, vx, vz, z, math.tan(qn), math.cos(qn), p[_DC], p[_RHO], p[_G],
            p[_BETA], p[_ETAH], p[_ETAVP], p[_LAMP], p[_ETAVW], p[_LAMW])
        sx = forces.static_horizontal_bound(z, p[_DC], p[_RHO], p[_G], p[_ETAH])
        volume = forces.immersed_volume(z, p[_DC], math.cos(qn))
        sp = forces.static_vertical_bound(z, volume, p[_DC], p[_RHO], p[_G], p[_ETAVP],
                                          p[_LAMP])
        sw = forces.static_vertical_bound(z, volume, p[_DC], p[_RHO], p[_G], p[_ETAVW],
                                          p[_LAMW])
    if mode_x == 0.0 and mode_z == 0.0:
        det = w11 * w22 - w12 * w21
        fx = (-a0x * w22 + w12 * a0z) / det
        fz = (-w11 * a0z + w21 * a0x) / det
    elif mode_x == 0.0:
        fx = -(a0x + w12 * fz) / w11
    elif mode_z == 0.0:
        fz = -(a0z + w21 * fx) / w22
    out = np.empty(3 * n + 14)
    for i in range(n):
        out[i] = u[i]
        out[n + 2 * i] = gx[i]
        out[n + 2 * i + 1] = gz[i]
    k = 3 * n
    out[k] = a0x
    out[k + 1] = a0z
    out[k + 2] = w11
    out[k + 3] = w12
    out[k + 4] = w21
    out[k + 5] = w22
    out[k + 6] = fx
    out[k + 7] = fz
    out[k + 8] = sx
    out[k + 9] = sp
    out[k + 10] = sw
    out[k + 11] = vx
    out[k + 12] = vz
    out[k + 13] = z
    return out


@jit
def regime_rhs(t, y, p, mode_x, mode_z):
    """dy/dt in the regime ``(mode_x, mode_z)`` (:func:`regime_terms`)."""
    n = int(p[_N])
    r = regime_terms(y, p, mode_x, mode_z)
    fx, fz = r[3 * n + 6], r[3 * n + 7]
    out = np.empty(2 * n)
    for i in range(n):
        out[i] = y[n + i]
        out[n + i] = r[i] + r[n + 2 * i] * fx + r[n + 2 * i + 1] * fz
    return out


@jit
def kinematics(y, p):
    """(z_tip (m), V_Ex, V_Ez (m/s)) at state ``y``."""
    n = int(p[_N])
    o = np.empty(_terms_size(n))
    _unpack_into(y, p, o)
    _, _, _, oz, ovx, ovz, _, _ = _offsets(n)
    return o[oz], o[ovx], o[ovz]


@jit
def tip_rate_of(y, p):
    """dz_tip/dt (m/s) at state ``y``: the generated V_Ez with the surface put through the
    tip (q0 := q), where E is the tip itself."""
    n = int(p[_N])
    o = np.empty(_terms_size(n))
    q = y[:n]
    _terms_into(n, q, y[n:], p[_HEAD:_HEAD + n], p[_HEAD + n:_HEAD + 2 * n], q, p[_G], o)
    return o[_offsets(n)[5]]


def mass_jacobian(y, p):
    """(M, J_E) at state ``y``: the n x n mass matrix and the 2 x n Jacobian of V_E."""
    n = int(p[_N])
    o = np.empty(gen_chain.chain_terms_size(n))
    _unpack_into(np.ascontiguousarray(y, dtype=float), p, o)
    nn = n * n
    return o[:nn].reshape(n, n).copy(), np.vstack([o[nn + n:nn + 2 * n], o[nn + 2 * n:nn + 3 * n]])


def regime_model(p) -> RegimeModel:
    """The chain (packed parameters ``p``) as :mod:`granlib.events` sees it."""
    n = int(p[_N])
    return RegimeModel(n=n, regime_terms=regime_terms, regime_rhs=regime_rhs,
                       kinematics=kinematics, tip_rate=tip_rate_of,
                       mass_jacobian=mass_jacobian,
                       length=float(np.sum(p[_HEAD + n:_HEAD + 2 * n])),
                       joint_depths=joint_depths if n >= 2 else None)


@jit
def state_info(y, p):
    """(z_tip (m), depth of the deepest joint above the tip (m, -inf for one link), mechanical
    energy (J)) at state ``y``."""
    n = int(p[_N])
    o = np.empty(_terms_size(n))
    _unpack_into(y, p, o)
    _, _, _, oz, _, _, oj, ok = _offsets(n)
    deepest = -np.inf
    for i in range(n - 1):
        deepest = max(deepest, o[oj + i])
    return o[oz], deepest, o[ok] + o[ok + 1]


@jit
def joint_depths(y, p):
    """Depths below the surface (m) of joints 1 ... n-1 at state ``y`` (negative above)."""
    n = int(p[_N])
    o = np.empty(_terms_size(n))
    _unpack_into(y, p, o)
    oj = _offsets(n)[6]
    return o[oj:oj + n - 1].copy()


@jit
def _finish_step(scheme, y, h, p, w, M, b, o):
    """The stages after the first of one step of ``scheme`` (0 Euler, 1 Heun, 2 RK4) from
    ``y``, whose rate is already in ``w[0]``; the new state goes to ``w[5]``.  ``w`` is the
    (6, 2n) work array (k1 ... k4, stage state, result), ``M``, ``b``, ``o`` the solver's."""
    m = y.size
    k1, k2, k3, k4, ys, out = w[0], w[1], w[2], w[3], w[4], w[5]
    if scheme == 0:
        for j in range(m):
            out[j] = y[j] + h * k1[j]
        return
    if scheme == 1:
        for j in range(m):
            ys[j] = y[j] + h * k1[j]
        _rate_into(ys, p, k2, M, b, o)
        u = h * 0.5
        for j in range(m):
            out[j] = y[j] + u * k1[j] + u * k2[j]
        return
    for j in range(m):
        ys[j] = y[j] + 0.5 * h * k1[j]
    _rate_into(ys, p, k2, M, b, o)
    for j in range(m):
        ys[j] = y[j] + 0.5 * h * k2[j]
    _rate_into(ys, p, k3, M, b, o)
    for j in range(m):
        ys[j] = y[j] + h * k3[j]
    _rate_into(ys, p, k4, M, b, o)
    for j in range(m):
        out[j] = y[j] + h * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]) / 6.0


@jit
def fixed_step_run(y0, h, t_max, p, threshold, record_every, scheme, energy_tol):
    """Fixed-step run; returns ``(status, t_end, ts, ys, n_steps, joint, extremes)``.

    Status 0 criterion met (every |q_i'| below ``threshold`` at a step end), 1 t_max, 2 tip
    left the bed, 5 step too coarse (a non-finite state, or the mechanical energy risen more
    than ``energy_tol`` above its running minimum), 7 joint ``joint`` (1-based) at or below
    the surface.  ``extremes`` (2n, 4n + 1): the states of smallest and largest q_i, q_i' and
    of the deepest tip over every step.  The last step is shortened to end at t_max.
    """
    n = int(p[_N])
    n_last = max(1, int(math.ceil(t_max / h * (1.0 - 1e-12))))
    n_rec = n_last // record_every + 3
    ts = np.empty(n_rec)
    ys = np.empty((2 * n, n_rec))
    ts[0] = 0.0
    ys[:, 0] = y0
    k = 1
    ext = np.empty((2 * n, 4 * n + 1))
    for j in range(4 * n + 1):
        ext[:, j] = y0
    z_best = 0.0
    y = y0.copy()
    w = np.empty((6, 2 * n))
    M = np.empty((n, n))
    b = np.empty(n)
    o = np.empty(_terms_size(n))
    y_new = w[5]
    y_prev = np.empty(2 * n)
    _, _, _, oz, _, _, oj, ok = _offsets(n)
    e_min = state_info(y0, p)[2]
    status = 1
    joint = 0
    i = 0
    # The first stage of a step evaluates the generated terms at its initial state, so the
    # checks on the end of step i (tip, joints, energy) are made from stage 1 of step i + 1:
    # no extra evaluation per step.
    _rate_into(y, p, w[0], M, b, o)
    while i < n_last:
        h_i = t_max - (n_last - 1) * h if i == n_last - 1 else h
        _finish_step(scheme, y, h_i, p, w, M, b, o)
        t_new = t_max if i == n_last - 1 else (i + 1) * h
        finite = True
        for j in range(2 * n):
            finite = finite and math.isfinite(y_new[j])
        if not finite:
            status = 5
            break
        y_prev[:] = y
        y[:] = y_new
        i += 1
        _rate_into(y, p, w[0], M, b, o)  # stage 1 of the next step; o now describes y
        z = o[oz]
        deepest = -np.inf
        for j in range(n - 1):
            deepest = max(deepest, o[oj + j])
        e = o[ok] + o[ok + 1]
        if (i % ENERGY_CHECK_EVERY == 1 or i == n_last) and e > e_min + energy_tol:
            status = 5  # end at the last state before the energy rose
            y[:] = y_prev
            i -= 1
            break
        e_min = min(e_min, e)
        z_best = track_extremes(y, z, ext, z_best)
        if deepest >= 0.0:
            status = JOINT_IN_BED
            for j in range(n - 1):
                if o[oj + j] >= 0.0:
                    joint = j + 1
                    break
        elif z < 0.0:
            status = 2
        else:
            still = True
            for j in range(n):
                still = still and abs(y[n + j]) < threshold
            if still:
                status = 0
        if status != 1 or i % record_every == 0 or i == n_last:
            ts[k] = t_new
            ys[:, k] = y
            k += 1
        if status != 1:
            break
    if status != 1 and status != 5 and state_info(y, p)[2] > e_min + energy_tol:
        status = 5  # a run away between two energy checks is not a stop or an exit
    if status == 5:
        t_end = t_max if i == n_last else i * h
        if ts[k - 1] != t_end:
            ts[k] = t_end
            ys[:, k] = y
            k += 1
    else:
        t_end = ts[k - 1]
    return status, t_end, ts[:k], ys[:, :k], i, joint, ext


# --------------------------------------------------------------------------------------------
# driver
# --------------------------------------------------------------------------------------------

def _as_list(name, value, n):
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
        raise ParameterError(f"{name} must be a list of {n} numbers, one per link "
                             f"(got {value!r})")
    if len(value) != n:
        raise ParameterError(f"{name} must hold one value per link: {n} (got {len(value)})")
    return list(value)


def tip_rate(chain: Chain, q0_rad, dq0) -> float:
    """dz_tip/dt (m/s) at impact: positive when the impact drives the tip into the bed.

    At impact the tip is on the surface, so E (the midpoint of the immersed part) is the tip
    and the generated V_Ez is its rate."""
    q0_rad = np.asarray(q0_rad, dtype=float)
    out = chain_terms(chain.n)(q0_rad, np.asarray(dq0, dtype=float), chain.m, chain.L, q0_rad,
                               chain.g)
    n = chain.n
    return float(out[n * n + 3 * n + 5])


def check_arguments(q0_deg, dq0, chain, method, step, t_max, threshold, record_every=None,
                    until_rest=False, max_switches=200):
    """Validate the arguments of :func:`simulate_chain` without simulating.

    Returns ``(q0_deg, dq0, chain, t_max, threshold, step)`` normalised; raises
    :class:`~granlib.params.ParameterError` naming the first bad argument and its range.
    """
    chain = Chain() if chain is None else chain
    if not isinstance(chain, Chain):
        raise ParameterError("chain must be a Chain record")
    n = chain.n
    q0_deg = [check_angle_deg(f"q0[{i}]", v) for i, v in enumerate(_as_list("q0", q0_deg, n))]
    dq0 = [check_number(f"dq0[{i}]", v) for i, v in enumerate(_as_list("dq0", dq0, n))]
    for i, v in enumerate(dq0):
        if abs(v) > DQ_MAX:
            raise ParameterError(f"dq0[{i}] must be in [-{DQ_MAX:g}, {DQ_MAX:g}] rad/s "
                                 f"(got {v!r})")
    rate = tip_rate(chain, np.radians(q0_deg), dq0)
    if not rate > 0.0:
        raise ParameterError(f"dq0 must move the tip into the bed (initial dz_tip/dt > 0); "
                             f"got dz_tip/dt = {rate:.6g} m/s")
    if method not in ALL_METHODS:
        raise ParameterError(f"method must be one of {ALL_METHODS} (got {method!r})")
    if n == 1 and method not in ONE_LINK_METHODS:
        raise ParameterError(f"method must be one of {ONE_LINK_METHODS} for one link, the "
                             f"single pendulum's methods (got {method!r})")
    t_max = check_positive("t_max", t_max, 100.0)
    threshold = check_positive("threshold", threshold, 1.0)
    if method in METHODS:
        step = check_step("step", step, t_max, MAX_STEP)
        check_record_every(record_every, math.ceil(t_max / step))
    else:
        # events ignores the step, but a value the fixed-step methods refuse is refused too
        step = check_positive("step", step, MAX_STEP)
        check_record_every(record_every, 1)
    until_rest = check_flag("until_rest", until_rest)
    check_count("max_switches", max_switches, 1, MAX_SWITCHES)
    if until_rest and method != "events":
        raise ParameterError("until_rest needs method 'events' (the general sign logic is "
                             "event-driven)")
    return q0_deg, dq0, chain, t_max, threshold, step


def simulate_chain(q0_deg=(75.0, 45.0), dq0=(-5.0, -5.0), chain: Chain | None = None,
                   method: str = "events", step: float = 1e-6, t_max: float = 1.0,
                   threshold: float = 2e-3, record_every: int | None = None,
                   until_rest: bool = False, max_switches: int = 200) -> SimulationResult:
    """Simulate a chain of n links from impact to the stopping criterion.

    Parameters
    ----------
    q0_deg, dq0 : sequence of float
        Impact angles from the vertical (degrees, each in (0, 90)) and rates (rad/s, each in
        [-1000, 1000]) of links 1 ... n; together they must drive the tip into the bed.
    chain : Chain, optional
        The links and the bed; by default the paper's double pendulum.
    method : {"events", "euler", "heun", "rk4"}
        ``events``: the exact event-driven method (:mod:`granlib.events`; for one link the
        single pendulum's, :func:`granlib.single.simulate_single`).  ``euler``, ``heun``,
        ``rk4``: fixed step, Sign[V_E] at every stage; for one link only ``euler``, the
        paper's single-pendulum method with its two phases.
    step : float
        Fixed step (s), in (0, 1e-4]; ignored by ``events``.
    t_max : float
        Time limit (s), in (0, 100].
    threshold : float
        Stopping criterion for n >= 2: every ``|q_i'|`` below it (rad/s), in (0, 1].
    record_every : int, optional
        Fixed step: keep every k-th step in ``t``/``y`` (default: about 4000 points).
    until_rest : bool
        ``events``: go on past the stopping criterion to a permanent rest or t_max.
    max_switches : int
        ``events``: most regime switches before giving up (status 3).

    Returns
    -------
    SimulationResult
        ``status`` 0 (criterion met), 1 (t_max), 2 (tip left the bed), 3 (switch limit), 4
        (step limit), 5 (step too coarse), 6 (solver failure) or 7 (a joint reached the
        surface: ``extras["joint_in_bed"]`` names it); ``extras`` with per-link angle and rate
        extrema (``q_min_deg`` ... as lists), ``z_tip_max`` (m) and, for ``events``, the
        stop's kinds (:func:`stop_summary`).
    """
    q0_deg, dq0, chain, t_max, threshold, step = check_arguments(
        q0_deg, dq0, chain, method, step, t_max, threshold, record_every, until_rest,
        max_switches)
    n = chain.n
    if n == 1:
        return _one_link(q0_deg[0], dq0[0], chain, method, step, t_max, record_every,
                         until_rest, max_switches)
    q0 = np.radians(q0_deg)
    p = chain.pack(q0)
    y0 = np.concatenate([q0, dq0])
    if method == "events":
        run = events.run_regimes(regime_model(p), y0, p, t_max, threshold, max_switches,
                                 until_rest)
        status = int(run["status"])
        result = ChainResult(t=run["t"], y=run["y"], status=status,
                             stopping_time=run["stopping_time"] if status == 0 else None,
                             method=method, phases=run["phases"], steps=run["steps"],
                             sol=PiecewiseSolution(run["pieces"]))
        result.extras = _summaries(run["candidates"], p)
        result.extras["joint_in_bed"] = run["joint"]
        result.extras["switches"] = run["switches"]
        result.extras.update(stop_summary(result, p, until_rest, run["failure"]))
        return result
    energy_tol = instability_tolerance(state_info(y0, p)[2], state_info(np.zeros(2 * n), p)[2])
    every = record_every or max(1, int(t_max / step) // 4000)
    status, t_end, ts, ys, steps, joint, ext = fixed_step_run(
        y0, step, t_max, p, threshold, every, METHODS[method], energy_tol)
    status = int(status)
    reason = {0: "stopping criterion", 1: "t_max", 2: "tip left the bed",
              5: "step too coarse (unstable)", JOINT_IN_BED: f"joint {joint} reached the bed"}
    phases = [Phase(0.0, float(t_end), "fixed step", None, None, reason[status])]
    result = ChainResult(t=ts, y=ys, status=status,
                         stopping_time=float(t_end) if status == 0 else None, method=method,
                         phases=phases, steps=int(steps), sol=_linear(ts, ys))
    result.extras = _summaries(np.column_stack([y0, ext, ys[:, -1]]), p)
    result.extras["joint_in_bed"] = int(joint) if status == JOINT_IN_BED else None
    return result


def _summaries(candidates, p):
    """Per-link extremes of q (degrees) and q' (rad/s), and the deepest tip (m), over the
    candidate states (2n, k)."""
    n = int(p[_N])
    candidates = np.asarray(candidates, dtype=float)
    z = np.array([state_info(np.ascontiguousarray(s), p)[0] for s in candidates.T])
    return {
        "n_links": n,
        "q_min_deg": [math.degrees(v) for v in candidates[:n].min(axis=1)],
        "q_max_deg": [math.degrees(v) for v in candidates[:n].max(axis=1)],
        "dq_min": [float(v) for v in candidates[n:].min(axis=1)],
        "dq_max": [float(v) for v in candidates[n:].max(axis=1)],
        "z_tip_max": float(max(z.max(), 0.0)),
    }


#: Relative size of the accelerations below which a chain whose tip is held is still.
STILL_TOL = 1e-9


def stop_kind(y, p) -> str:
    """``"rest"`` if the static resistance can hold the whole chain still in the
    configuration of ``y`` (its rates set to zero), else ``"turning point"``.

    The MLCP of :func:`granlib.events.mlcp` decides whether the tip is held; for three links
    or more the links above a held tip must also be in equilibrium (no acceleration), which
    gravity generally denies them.
    """
    n = int(p[_N])
    still = np.concatenate([np.asarray(y[:n], dtype=float), np.zeros(n)])
    modes = events.mlcp(regime_model(p), still, p, (0.0, 0.0), (0, 1))
    if modes != (0.0, 0.0):
        return "turning point"
    if n <= 2:
        return "rest"
    r = regime_terms(still, p, 0.0, 0.0)
    fx, fz = r[3 * n + 6], r[3 * n + 7]
    acc = np.array([r[i] + r[n + 2 * i] * fx + r[n + 2 * i + 1] * fz for i in range(n)])
    scale = np.abs(r[:n]).max() + 1e-300
    return "rest" if np.abs(acc).max() <= STILL_TOL * scale else "turning point"


def stop_summary(result, p, until_rest, failure=None) -> dict:
    """What "the chain stops" means, each reading of it, for an ``events`` run.

    ``stop_kind``
        At the paper's stopping time (every |q_i'| below the threshold): ``"rest"`` or
        ``"turning point"`` (:func:`stop_kind`); None when the criterion was not met.
    ``tip_rest_time``
        The first instant the sand holds the tip still (both components of V_E held, regime
        ``"stick"``), s; None if it never does.
    ``tip_held_to_end``
        Whether the tip stays held from the start of the last ``"stick"`` regime to the end
        of the run.
    ``residual_energy``
        For a tip held to the end, the kinetic energy (J) of the links above it at the start
        of that regime: with the tip held the resistance does no work, so the linkage keeps
        it (zero for two links, whose held tip holds the whole chain).
    ``rest_time``, ``final_status`` (``until_rest`` only)
        The start of a permanent rest (two links: the regime ``"stick"``) or None, and how
        the run ended.
    """
    n = int(p[_N])
    out = {"stop_kind": None, "tip_rest_time": None, "tip_held_to_end": False,
           "residual_energy": None}
    if result.stopping_time is not None:
        out["stop_kind"] = stop_kind(result.sol(result.stopping_time)[:, 0], p)
    sticks = [ph for ph in result.phases if ph.regime == "stick"]
    if sticks:
        out["tip_rest_time"] = sticks[0].start
        last = result.phases[-1]
        if last.regime == "stick":
            out["tip_held_to_end"] = True
            y = np.ascontiguousarray(result.sol(last.start)[:, 0])
            o = np.empty(gen_chain.chain_terms_size(n))
            _unpack_into(y, p, o)
            out["residual_energy"] = float(o[_offsets(n)[7]])
    if until_rest:
        last = result.phases[-1] if result.phases else None
        at_rest = n <= 2 and last is not None and last.regime == "stick"
        out["rest_time"] = last.start if at_rest else None
        if at_rest:
            final = 0
        elif result.extras.get("joint_in_bed"):
            final = JOINT_IN_BED
        else:
            final = failure or (result.status if result.status != 0 else 1)
        out["final_status"] = ({**REST_MESSAGES, JOINT_IN_BED: "a joint reached the bed "
                                "before rest"})[final]
    return out


def _one_link(q0_deg, dq0, chain, method, step, t_max, record_every, until_rest,
              max_switches):
    """One link: the single pendulum's own methods (:mod:`granlib.single`), its results
    given the chain's summaries."""
    from .single import simulate_single

    model = SinglePendulum(m=chain.m[0], L=chain.L[0], d_c=chain.d_c, rho=chain.rho,
                           g=chain.g, coefficients=chain.coefficients,
                           resistance=chain.resistance)
    kwargs = dict(method=method, t_max=t_max, until_rest=until_rest,
                  max_switches=max_switches)
    if method == "euler":
        kwargs["step"] = step
        if record_every is not None:
            kwargs["record_every"] = record_every
    single = simulate_single(q0_deg, dq0, model=model, **kwargs)
    result = ChainResult(t=single.t, y=single.y, status=single.status,
                         stopping_time=single.stopping_time, method=method,
                         phases=single.phases, steps=single.steps, sol=single.sol)
    ex = single.extras
    result.extras = {
        "n_links": 1,
        "q_min_deg": [ex["q_min_deg"]], "q_max_deg": [ex["q_max_deg"]],
        "dq_min": [ex["dq_min"]], "dq_max": [ex["dq_max"]],
        "z_tip_max": ex["z_tip_max"], "joint_in_bed": None,
        "stop_kind": ex.get("stop_kind"),
    }
    for key in ("switches", "rest_time", "final_status"):
        if key in ex:
            result.extras[key] = ex[key]
    return result


CHAIN_STATUS_MESSAGES = {JOINT_IN_BED: "a joint above the tip reached the bed's surface (the "
                                       "model covers the last link's immersed part only)"}


class ChainResult(SimulationResult):
    """A :class:`~granlib.integrators.SimulationResult` that also knows the chain's own
    status 7 (a joint in the bed)."""

    @property
    def message(self) -> str:
        if self.status in CHAIN_STATUS_MESSAGES:
            return CHAIN_STATUS_MESSAGES[self.status]
        return super().message


def _linear(ts, ys):
    return lambda t: np.vstack([np.interp(t, ts, row) for row in ys])
