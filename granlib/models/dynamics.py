r"""Kinematics and dynamics of a chain of n links, compiled for each n from the generated terms.

The generated equations (:func:`granlib.symbolic.derivation.derive_chain`,
``granlib/symbolic/_generated_chain.py``) read

.. math::

    M(q)\,\ddot q = f(q, \dot q) + J_E(q)^T F,

    F = (F_x, F_z),

M the n x n mass matrix, J_E = dV_E/dq' the 2 x n Jacobian of the velocity of the material
point of the last link at E, and F the resistance of Eq. (1)-(4) at E; under the distributed
law (:mod:`granlib.models.rft`) the generalized force is :math:`J_E^T F + e_n T`, F and the
moment T about E summed over the immersed length.  M q'' is solved by Cholesky (M is
symmetric positive definite).

:func:`kernels` compiles, once per n and cached on disk, the functions every method needs:
the sign-law rate and the distributed law's rate (the fixed-step methods), each also with
the regime of a step's start held (a free base's steps), the regime terms and right-hand side
of :mod:`granlib.solvers.events`, the kinematics of the tip and of E, the joints' depths and
the energies.  Each calls the generated ``chain{n}_terms`` directly, so that n is a
compile-time constant and nothing is copied between them.

Packed parameters ``p`` (:meth:`granlib.models.chain.Chain.pack`): ``n, d_c, rho, g, on`` and
the six coefficients (:class:`granlib.params.ResistanceCoefficients`), then the masses, the
lengths and the impact angles (rad) of the n links; under the distributed law, then
:meth:`granlib.models.rft.RFTLaw.pack`.

A chain with a free base (``kernels(n, base="free")``: O not pinned, Marghitu & Lee's free
link) has the same functions on the generated ``free{n}_terms``
(``granlib/symbolic/_generated_free.py``, from ``derive_chain(n, base="free")``), whose
outputs have the pinned layout over N = n + 2 coordinates ``(x_O, z_O, q_1 ... q_n)``; the
packed parameters are the same (``n`` the number of links), the state ``(x_O, z_O, q, x_O',
z_O', q')``.  Only the tip's rate differs: the generated ``free{n}_tip_rate`` (dz_T/dt), the
free base's stopping criterion.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np
from numba.extending import register_jitable

from ..solvers import events
from ..solvers.compile_cache import jit
from ..symbolic import _generated_chain as gen_chain
from ..symbolic import _generated_free as gen_free
from . import forces, rft

__all__ = ["kernels", "Kernels", "terms_size", "chain_terms", "free_terms", "free_tip_rate",
           "coordinates", "MAX_LINKS", "MAX_FREE_LINKS", "BASES"]

#: The most links the generated terms cover (granlib.symbolic.codegen generates n = 1 ... MAX_LINKS;
#: read from the generated module, so that no sympy is imported to run a chain).
MAX_LINKS = max(n for n in range(1, 100) if hasattr(gen_chain, f"chain{n}_terms"))

#: The most links of a chain with a free base (``free{n}_terms``, read from its module alike).
MAX_FREE_LINKS = max(n for n in range(1, 100) if hasattr(gen_free, f"free{n}_terms"))

#: The bases of a chain: O pinned (coordinates q_1 ... q_n), or free (x_O, z_O, q_1 ... q_n).
BASES = ("pinned", "free")

# Packed layout: n, d_c, rho, g, on, six coefficients, then m (n), L (n), q0 (n).
_N, _DC, _RHO, _G, _ON, _BETA, _ETAH, _ETAVP, _LAMP, _ETAVW, _LAMW = range(11)
HEAD = 11


def chain_terms(n):
    """The generated function ``chain{n}_terms`` (plain Python; register_jitable)."""
    return getattr(gen_chain, f"chain{n}_terms")


def terms_size(n, base="pinned"):
    """Number of outputs of ``chain{n}_terms`` (``free{n}_terms`` for ``base="free"``)."""
    return gen_chain.chain_terms_size(n) if base == "pinned" else gen_free.free_terms_size(n)


def free_terms(n):
    """The generated function ``free{n}_terms`` (the chain with a free base)."""
    return getattr(gen_free, f"free{n}_terms")


def free_tip_rate(n):
    """The generated function ``free{n}_tip_rate``: dz_T/dt of the chain with a free base."""
    return getattr(gen_free, f"free{n}_tip_rate")


def coordinates(n, base="pinned"):
    """The number of generalised coordinates of an n-link chain: n (pinned), n + 2 (free)."""
    return n if base == "pinned" else n + 2


class Kernels(NamedTuple):
    """The compiled functions of an n-link chain (each takes the packed parameters ``p``).

    For compiled callers (plain register_jitable functions):

    - ``rate_into(y, p, out, M, b, held)``: dy/dt with Sign[V_E] at ``y`` into ``out``
      (``M``, ``b`` work arrays (N, N), (N,); ``held`` unused: the signature of the held
      rates), returning ``(z_tip, deepest joint depth, mechanical energy)`` at ``y``;
      ``rft_rate_into``: the same under the distributed law
      (:func:`granlib.models.rft.distributed_force`);
    - ``held_rate_into``, ``rft_held_rate_into`` (same signature): the rate in the regime
      ``held`` of a step's start y0 (``regime_of(y0, p, held)``: the signs of V_E, the last
      link's angle and rate, V_E), the point law with those signs, the distributed law with
      every element's direction of motion held
      (:func:`granlib.models.rft.held_distributed_force`): a free base's held steps
      (:mod:`granlib.models.fixed_step`);
    - ``info_of`` (``state_info``), ``joint_depth_of``, ``regime_terms_of``, ``tip_rate_of``.

    Compiled entry points: ``regime_terms(y, p, mode_x, mode_z)`` and ``regime_rhs(t, y, p,
    mode_x, mode_z)`` (:mod:`granlib.solvers.events`), ``terms(y, p)``: the generated outputs
    as an array.  Python functions on ``terms``: ``kinematics(y, p) -> (z_tip, V_Ex, V_Ez)``,
    ``tip_rate(y, p) -> dz_tip/dt``, ``state_info(y, p) -> (z_tip, deepest joint depth,
    energy)``, ``joint_depths(y, p)``.
    """

    n: int
    rate_into: object
    regime_terms: object
    regime_rhs: object
    kinematics: object
    tip_rate: object
    state_info: object
    joint_depths: object
    terms: object
    info_of: object
    joint_depth_of: object
    regime_terms_of: object
    tip_rate_of: object
    rft_rate_into: object
    held_rate_into: object
    rft_held_rate_into: object
    regime_of: object


def _tag(n, base="pinned"):
    """The prefix of the compiled names of an n-link chain: ``chain{n}`` or ``free{n}``."""
    return f"chain{n}" if base == "pinned" else f"free{n}"


def _entry(n, func, base="pinned"):
    """``func`` compiled and cached on disk under a name of its own for this n and base (numba
    names its cache files after the qualified name)."""
    func.__qualname__ = func.__name__ = f"{_tag(n, base)}_{func.__name__}"
    return jit(func)

def _impl_for(n, base="pinned"):
    """register_jitable under a name of its own for this n and base: compiled functions are
    linked by their qualified name, and one loaded from the disk cache must not meet another
    chain's function of the same name in the same process."""
    def wrap(func):
        func.__qualname__ = func.__name__ = f"{_tag(n, base)}_{func.__name__}_impl"
        return register_jitable(func)
    return wrap


# The cache of a compiled closure is keyed on its closure's contents, pickled: a compiled
# function (a numba dispatcher) pickles with a new identifier in every process, so that a
# closure holding one would be compiled again by every process.  The closures below hold
# only plain (register_jitable) functions and numbers; only the entry points returned by
# kernels() are compiled.


@register_jitable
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


@register_jitable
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


@functools.cache
def kernels(n: int, base: str = "pinned") -> Kernels:
    """The compiled :class:`Kernels` of a chain of ``n`` links (compiled on first use).

    ``base="pinned"``: link 1 pinned at O, state ``y = (q, q')`` of 2n numbers.
    ``base="free"``: O free, state ``y = (x_O, z_O, q, x_O', z_O', q')`` of 2N numbers, N = n
    + 2 (:func:`granlib.symbolic.derivation.derive_chain`); the same functions on the generated
    ``free{n}_terms``, whose layout is the pinned one's over N coordinates (the joint depths
    then count O: n of them).  The last link's angle is coordinate N - 1 either way.  The
    regime functions of :mod:`granlib.solvers.events` are built for the free base too but
    never called (the event-driven method refuses it: :func:`granlib.models.chain.check_arguments`).
    """
    if base not in BASES:
        raise ValueError(f"base must be one of {', '.join(BASES)} (got {base!r})")
    generated = chain_terms(n) if base == "pinned" else free_terms(n)
    N = coordinates(n, base)    # generalised coordinates (n for the pinned chain)
    nj = n - 1 if base == "pinned" else n   # joint depths: the inner joints (and O if free)
    NN = N * N
    # offsets into the generated outputs (granlib.symbolic.codegen.chain_source)
    of, ojx, ojz = NN, NN + N, NN + 2 * N
    ojd = NN + 3 * N            # Jdot_x, Jdot_z
    oz = NN + 3 * N + 2         # z_tip (then L_E)
    ovx, ovz = oz + 2, oz + 3   # V_Ex, V_Ez
    oj = oz + 4                 # joint depths (nj)
    ok = oj + nj                # kinetic, potential
    size = terms_size(n, base)
    lay_k = 3 * N               # regime terms: a0, W, F, bounds, V, z from here
    impl = _impl_for(n, base)

    @impl
    def terms_of(y, p):
        h = HEAD
        return generated(y[:N], y[N:2 * N], p[h:h + n], p[h + n:h + 2 * n],
                         p[h + 2 * n:h + 3 * n], p[_G])

    def terms(y, p):
        r = terms_of(y, p)
        out = np.empty(size)
        for i in range(size):
            out[i] = r[i]
        return out

    # The resistance added to b (b += J_E^T F, and the distributed law's moment on the last
    # link), in the regime read off the state, or (hold) in the regime ``held`` of a step's
    # start (regime_of's: the signs of V_E, the last link's angle and rate and V_E) -- one
    # body each, ``hold`` a constant of the compiled closure that removes the other branch.

    @impl
    def point_force(r, y, p, b, held, hold):
        # the paper's law at E, its signs of V_E the state's or held[0:2]
        z, vx, vz = r[oz], r[ovx], r[ovz]
        if p[_ON] != 0.0 and z > 0.0:
            qn = y[N - 1]
            s_x = held[0] if hold else forces.sign(vx)
            s_z = held[1] if hold else forces.sign(vz)
            fx, fz = forces.resistance_force(
                s_x, s_z, vx, vz, z, math.tan(qn), math.cos(qn), p[_DC], p[_RHO], p[_G],
                p[_BETA], p[_ETAH], p[_ETAVP], p[_LAMP], p[_ETAVW], p[_LAMW])
            for i in range(N):
                b[i] += r[ojx + i] * fx + r[ojz + i] * fz

    rft_base = HEAD + 3 * n     # the distributed law's block (granlib.models.rft.RFTLaw.pack)

    @impl
    def distributed_force(r, y, p, b, held, hold):
        # the distributed law over the immersed part, every element's direction of motion
        # its own or held at the start's (held[2:6])
        z, vx, vz = r[oz], r[ovx], r[ovz]
        if p[_ON] != 0.0 and z > 0.0:
            if hold:
                fx, fz, torque = rft.held_distributed_force(
                    y[N - 1], y[2 * N - 1], vx, vz, z, p[_DC], p[_RHO], p, rft_base, held[2],
                    held[3], held[4], held[5])
            else:
                fx, fz, torque = rft.distributed_force(y[N - 1], y[2 * N - 1], vx, vz, z,
                                                       p[_DC], p[_RHO], p, rft_base)
            for i in range(N):
                b[i] += r[ojx + i] * fx + r[ojz + i] * fz
            b[N - 1] += torque

    def rate_for(add_force, hold, tag):
        def rate_into(y, p, out, M, b, held):
            r = terms_of(y, p)
            for i in range(N):
                for j in range(N):
                    M[i, j] = r[i * N + j]
                b[i] = r[of + i]
            add_force(r, y, p, b, held, hold)
            _cholesky(M, N)
            _cholesky_solve(M, b, N)
            for i in range(N):
                out[i] = y[N + i]
                out[N + i] = b[i]
            deepest = -np.inf
            for i in range(nj):
                deepest = max(deepest, r[oj + i])
            return r[oz], deepest, r[ok] + r[ok + 1]

        rate_into.__name__ = f"{tag}rate_into"
        return impl(rate_into)

    rate_into = rate_for(point_force, False, "")
    rft_rate_into = rate_for(distributed_force, False, "rft_")
    held_rate_into = rate_for(point_force, True, "held_")
    rft_held_rate_into = rate_for(distributed_force, True, "rft_held_")

    @impl
    def regime_of(y, p, held):
        # what a held step holds (held, 6 numbers): the signs of V_E (the point law), the
        # last link's angle and rate and V_E (every element's velocity: the distributed law)
        r = terms_of(y, p)
        held[0] = forces.sign(r[ovx])
        held[1] = forces.sign(r[ovz])
        held[2] = y[N - 1]
        held[3] = y[2 * N - 1]
        held[4] = r[ovx]
        held[5] = r[ovz]

    @impl
    def regime_terms(y, p, mode_x, mode_z):
        r = terms_of(y, p)
        M = np.empty((N, N))
        for i in range(N):
            for j in range(N):
                M[i, j] = r[i * N + j]
        _cholesky(M, N)
        u = np.empty(N)
        gx = np.empty(N)
        gz = np.empty(N)
        for i in range(N):
            u[i] = r[of + i]
            gx[i] = r[ojx + i]
            gz[i] = r[ojz + i]
        _cholesky_solve(M, u, N)
        _cholesky_solve(M, gx, N)
        _cholesky_solve(M, gz, N)
        a0x = r[ojd]
        a0z = r[ojd + 1]
        w11 = w12 = w21 = w22 = 0.0
        for i in range(N):
            a0x += r[ojx + i] * u[i]
            a0z += r[ojz + i] * u[i]
            w11 += r[ojx + i] * gx[i]
            w12 += r[ojx + i] * gz[i]
            w21 += r[ojz + i] * gx[i]
            w22 += r[ojz + i] * gz[i]
        z, vx, vz = r[oz], r[ovx], r[ovz]
        qn = y[N - 1]
        fx = fz = 0.0
        sx = sp = sw = 0.0
        if p[_ON] != 0.0 and z > 0.0:
            # a held component gets sign 0: the law then gives it no force (no drag at V = 0)
            fx, fz = forces.resistance_force(
                mode_x, mode_z, vx, vz, z, math.tan(qn), math.cos(qn), p[_DC], p[_RHO],
                p[_G], p[_BETA], p[_ETAH], p[_ETAVP], p[_LAMP], p[_ETAVW], p[_LAMW])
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
        out = np.empty(3 * N + 14)
        for i in range(N):
            out[i] = u[i]
            out[N + 2 * i] = gx[i]
            out[N + 2 * i + 1] = gz[i]
        k = lay_k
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

    def regime_rhs(t, y, p, mode_x, mode_z):
        r = regime_terms(y, p, mode_x, mode_z)
        out = np.empty(2 * N)
        for i in range(N):
            out[i] = y[N + i]
            out[N + i] = events.regime_acceleration(r, N, i)
        return out

    if base == "pinned":
        @impl
        def tip_rate_of(y, p):
            # the generated V_Ez with the surface put through the tip (q0 := q): E is the tip
            q = y[:n]
            return generated(q, y[n:2 * n], p[HEAD:HEAD + n], p[HEAD + n:HEAD + 2 * n], q,
                             p[_G])[ovz]
    else:
        rate_of_tip = free_tip_rate(n)

        @impl
        def tip_rate_of(y, p):
            # the generated dz_T/dt (the free base's surface is where the tip was at impact,
            # so putting it through the tip as above would not do: z_O stays in z_T)
            h = HEAD
            return rate_of_tip(y[:N], y[N:2 * N], p[h:h + n], p[h + n:h + 2 * n],
                               p[h + 2 * n:h + 3 * n], p[_G])[0]

    @impl
    def joint_depth_of(y, p, j):
        return terms_of(y, p)[oj + j]

    @impl
    def info_of(y, p):
        # (z_tip, deepest joint depth, mechanical energy): the fixed-step loop's checks
        r = terms_of(y, p)
        deepest = -np.inf
        for i in range(nj):
            deepest = max(deepest, r[oj + i])
        return r[oz], deepest, r[ok] + r[ok + 1]

    def regime_terms_entry(y, p, mode_x, mode_z):
        return regime_terms(y, p, mode_x, mode_z)

    terms = _entry(n, terms, base)
    regime_terms_entry.__name__ = "regime_terms"
    regime_terms_entry = _entry(n, regime_terms_entry, base)
    regime_rhs = _entry(n, regime_rhs, base)

    # The functions called from Python (solve_ivp's events, the summaries) read the one
    # compiled ``terms``: a kernel each would cost compile time and save nothing, the call
    # itself being most of their time.
    h = HEAD

    if base == "pinned":
        def tip_rate(y, p):
            # the generated V_Ez with the surface put through the tip (q0 := q): E is the tip
            surface = p.copy()
            surface[h + 2 * n:h + 3 * n] = y[:n]
            return terms(y, surface)[ovz]
    else:
        def tip_rate(y, p):
            # the generated dz_T/dt (plain Python: a call from Python, not per step)
            y = np.asarray(y, dtype=float)
            return float(rate_of_tip(y[:N], y[N:2 * N], p[h:h + n], p[h + n:h + 2 * n],
                                     p[h + 2 * n:h + 3 * n], p[_G])[0])

    def kinematics(y, p):
        r = terms(y, p)
        return r[oz], r[ovx], r[ovz]

    def state_info(y, p):
        r = terms(y, p)
        deepest = r[oj:oj + nj].max() if nj > 0 else -np.inf
        return r[oz], deepest, r[ok] + r[ok + 1]

    def joint_depths(y, p):
        return terms(y, p)[oj:oj + nj]

    return Kernels(n, rate_into, regime_terms_entry, regime_rhs, kinematics, tip_rate,
                   state_info, joint_depths, terms, info_of, joint_depth_of, regime_terms,
                   tip_rate_of, rft_rate_into, held_rate_into, rft_held_rate_into, regime_of)


def offsets(n, base="pinned"):
    """Offsets of (f, J_x, J_z, z_tip, V_Ex, V_Ez, first joint depth, kinetic energy) in the
    generated outputs of ``chain{n}_terms`` (``free{n}_terms`` for ``base="free"``, whose
    first joint depth is O's)."""
    N = coordinates(n, base)
    nj = n - 1 if base == "pinned" else n
    NN = N * N
    return (NN, NN + N, NN + 2 * N, NN + 3 * N + 2, NN + 3 * N + 4, NN + 3 * N + 5,
            NN + 3 * N + 6, NN + 3 * N + 6 + nj)
