r"""Kinematics and dynamics of a chain of n links, compiled for each n from the generated terms.

The generated equations (:func:`granlib.derivation.derive_chain`,
``granlib/_generated_chain.py``) read

.. math::  M(q)\,\ddot q = f(q, \dot q) + J_E(q)^T F, \qquad F = (F_x, F_z),

M the n x n mass matrix, J_E = dV_E/dq' the 2 x n Jacobian of the velocity of the material
point of the last link at E, and F the resistance of Eq. (1)-(4) at E.  M q'' is solved by
Cholesky (M is symmetric positive definite).

:func:`kernels` compiles, once per n and cached on disk, the functions every method needs:
the sign-law rate (the fixed-step methods), the regime terms and right-hand side of
:mod:`granlib.events`, the kinematics of the tip and of E, the joints' depths and the
energies.  Each calls the generated ``chain{n}_terms`` directly, so that n is a compile-time
constant and nothing is copied between them.

Packed parameters ``p`` (:meth:`granlib.chain.Chain.pack`): ``n, d_c, rho, g, on`` and the
six coefficients (:meth:`granlib.params.ResistanceCoefficients`), then the masses, the
lengths and the impact angles (rad) of the n links.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np
from numba.extending import register_jitable

from . import _generated_chain as gen_chain
from . import forces
from .integrators import jit

__all__ = ["kernels", "Kernels", "terms_size", "chain_terms"]

# Packed layout: n, d_c, rho, g, on, six coefficients, then m (n), L (n), q0 (n).
_N, _DC, _RHO, _G, _ON, _BETA, _ETAH, _ETAVP, _LAMP, _ETAVW, _LAMW = range(11)
HEAD = 11


def chain_terms(n):
    """The generated function ``chain{n}_terms`` (plain Python; register_jitable)."""
    return getattr(gen_chain, f"chain{n}_terms")


def terms_size(n):
    """Number of outputs of ``chain{n}_terms``."""
    return gen_chain.chain_terms_size(n)


class Kernels(NamedTuple):
    """The compiled functions of an n-link chain (each takes the packed parameters ``p``).

    ``rate_into(y, p, out, M, b)``: dy/dt with Sign[V_E] at ``y`` into ``out`` (``M``, ``b``
    work arrays (n, n), (n,)), returning ``(z_tip, deepest joint depth, mechanical energy)``
    at ``y``; ``regime_terms(y, p, mode_x, mode_z)`` and ``regime_rhs(t, y, p, mode_x,
    mode_z)`` (:mod:`granlib.events`); ``kinematics(y, p) -> (z_tip, V_Ex, V_Ez)``;
    ``tip_rate(y, p) -> dz_tip/dt``; ``state_info(y, p) -> (z_tip, deepest joint depth,
    energy)``; ``joint_depths(y, p)``; ``terms(y, p)``: the generated outputs as an array.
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


def _jit_for(n):
    def wrap(func):
        # numba names its cache files after the qualified name: one entry per n
        func.__qualname__ = func.__name__ = f"chain{n}_{func.__name__}"
        return jit(func)
    return wrap


@register_jitable(inline="always")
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


@register_jitable(inline="always")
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
def kernels(n: int) -> Kernels:
    """The compiled :class:`Kernels` of a chain of ``n`` links (compiled on first use)."""
    generated = chain_terms(n)
    nn = n * n
    # offsets into the generated outputs (granlib.codegen.chain_source)
    of, ojx, ojz = nn, nn + n, nn + 2 * n
    ojd = nn + 3 * n            # Jdot_x, Jdot_z
    oz = nn + 3 * n + 2         # z_tip (then L_E)
    ovx, ovz = oz + 2, oz + 3   # V_Ex, V_Ez
    oj = oz + 4                 # joint depths (n - 1)
    ok = nn + 4 * n + 5         # kinetic, potential
    size = terms_size(n)
    lay_k = 3 * n               # regime terms: a0, W, F, bounds, V, z from here
    nj = _jit_for(n)

    @register_jitable(inline="always")
    def terms_of(y, p):
        h = HEAD
        return generated(y[:n], y[n:2 * n], p[h:h + n], p[h + n:h + 2 * n],
                         p[h + 2 * n:h + 3 * n], p[_G])

    @nj
    def terms(y, p):
        r = terms_of(y, p)
        out = np.empty(size)
        for i in range(size):
            out[i] = r[i]
        return out

    @nj
    def rate_into(y, p, out, M, b):
        r = terms_of(y, p)
        for i in range(n):
            for j in range(n):
                M[i, j] = r[i * n + j]
            b[i] = r[of + i]
        z, vx, vz = r[oz], r[ovx], r[ovz]
        if p[_ON] != 0.0 and z > 0.0:
            qn = y[n - 1]
            fx, fz = forces.resistance_force(
                forces.sign(vx), forces.sign(vz), vx, vz, z, math.tan(qn), math.cos(qn),
                p[_DC], p[_RHO], p[_G], p[_BETA], p[_ETAH], p[_ETAVP], p[_LAMP], p[_ETAVW],
                p[_LAMW])
            for i in range(n):
                b[i] += r[ojx + i] * fx + r[ojz + i] * fz
        _cholesky(M, n)
        _cholesky_solve(M, b, n)
        for i in range(n):
            out[i] = y[n + i]
            out[n + i] = b[i]
        deepest = -np.inf
        for i in range(n - 1):
            deepest = max(deepest, r[oj + i])
        return z, deepest, r[ok] + r[ok + 1]

    @nj
    def regime_terms(y, p, mode_x, mode_z):
        r = terms_of(y, p)
        M = np.empty((n, n))
        for i in range(n):
            for j in range(n):
                M[i, j] = r[i * n + j]
        _cholesky(M, n)
        u = np.empty(n)
        gx = np.empty(n)
        gz = np.empty(n)
        for i in range(n):
            u[i] = r[of + i]
            gx[i] = r[ojx + i]
            gz[i] = r[ojz + i]
        _cholesky_solve(M, u, n)
        _cholesky_solve(M, gx, n)
        _cholesky_solve(M, gz, n)
        a0x = r[ojd]
        a0z = r[ojd + 1]
        w11 = w12 = w21 = w22 = 0.0
        for i in range(n):
            a0x += r[ojx + i] * u[i]
            a0z += r[ojz + i] * u[i]
            w11 += r[ojx + i] * gx[i]
            w12 += r[ojx + i] * gz[i]
            w21 += r[ojz + i] * gx[i]
            w22 += r[ojz + i] * gz[i]
        z, vx, vz = r[oz], r[ovx], r[ovz]
        qn = y[n - 1]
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
        out = np.empty(3 * n + 14)
        for i in range(n):
            out[i] = u[i]
            out[n + 2 * i] = gx[i]
            out[n + 2 * i + 1] = gz[i]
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

    @nj
    def regime_rhs(t, y, p, mode_x, mode_z):
        r = regime_terms(y, p, mode_x, mode_z)
        fx, fz = r[lay_k + 6], r[lay_k + 7]
        out = np.empty(2 * n)
        for i in range(n):
            out[i] = y[n + i]
            out[n + i] = r[i] + r[n + 2 * i] * fx + r[n + 2 * i + 1] * fz
        return out

    @nj
    def kinematics(y, p):
        r = terms_of(y, p)
        return r[oz], r[ovx], r[ovz]

    @nj
    def tip_rate(y, p):
        # the generated V_Ez with the surface put through the tip (q0 := q): E is the tip
        h = HEAD
        q = y[:n]
        r = generated(q, y[n:2 * n], p[h:h + n], p[h + n:h + 2 * n], q, p[_G])
        return r[ovz]

    @nj
    def state_info(y, p):
        r = terms_of(y, p)
        deepest = -np.inf
        for i in range(n - 1):
            deepest = max(deepest, r[oj + i])
        return r[oz], deepest, r[ok] + r[ok + 1]

    @nj
    def joint_depths(y, p):
        r = terms_of(y, p)
        out = np.empty(n - 1)
        for i in range(n - 1):
            out[i] = r[oj + i]
        return out

    return Kernels(n, rate_into, regime_terms, regime_rhs, kinematics, tip_rate, state_info,
                   joint_depths, terms)


def offsets(n):
    """Offsets of (f, J_x, J_z, z_tip, V_Ex, V_Ez, first joint depth, kinetic energy) in the
    generated outputs of ``chain{n}_terms``."""
    nn = n * n
    return (nn, nn + n, nn + 2 * n, nn + 3 * n + 2, nn + 3 * n + 4, nn + 3 * n + 5,
            nn + 3 * n + 6, nn + 4 * n + 5)
