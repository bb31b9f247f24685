"""The fixed-step methods for a chain of n links: explicit Euler, Heun and classical RK4.

The signs of V_E are evaluated by ``sign()`` at every stage (Mathematica's ``FixedStep`` with
``Sign``, as in the paper's double-pendulum listing), and a run stops at the first step end
where every ``|q_i'|`` is below the threshold.  Tableaux: explicit Euler (Euler, 1768),
Heun's explicit trapezoid (Heun, 1900), classical RK4 (Kutta, 1901); Hairer, Norsett &
Wanner, *Solving ODEs I*, II.1.  :func:`runner` compiles the loop once per n and law on the
chain's :func:`granlib.models.dynamics.kernels`: the paper's point force, or the distributed law
of :mod:`granlib.models.rft`, whose direction of every element's velocity is likewise evaluated
at every stage.

A chain with a free base (``base="free"``: O moves, Marghitu & Lee's free link) runs the same
loop on its n + 2 coordinates with Marghitu & Lee's stopping criterion instead: the first step
end where the tip's vertical velocity dz_T/dt is at or below zero, the crossing then located
inside that step by bisection on the length of a re-taken last step (the method's own step
from the previous step end, so the stopping time is as accurate as the method's states, not
as a linear interpolation of dz_T/dt between the two step ends).  Each step of a free base is
first taken in the regime of its start (the point law's signs of V_E held in every stage,
the distributed law's direction of every element's motion,
:func:`granlib.models.rft.held_distributed_force`): if the tip stops in it, the stop is in
this step and is located in that regime.  A link that strikes vertically without turning
stops as E (and every element) does, and the run's own step, whose stages take the direction
of motion afresh, would take the withdrawing coefficients in a stage past the stop: it may
end moving down still, and the stop would be found a step late (an O(h) error).  Cost:
about twice the run's rate evaluations.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba.extending import register_jitable

from ..solvers.compile_cache import jit
from ..solvers.integrators import (
    ENERGY_CHECK_EVERY,
    JOINT_IN_BED,
    put_column,
    track_extremes,
)
from .dynamics import BASES, _tag, coordinates, kernels

__all__ = ["SCHEMES", "LAWS", "runner", "JOINT_IN_BED"]

#: The fixed-step methods and the code of their step in the compiled loop.
SCHEMES = {"euler": 0, "heun": 1, "rk4": 2}


#: The resistance laws a fixed-step loop runs on: the paper's point force at E, and the
#: distributed law of :mod:`granlib.models.rft`.
LAWS = ("point", "rft")


#: Most halvings of the re-taken last step that locate a free base's stop (the bisection
#: ends sooner, once the bracket is down to a few ulps of the time).
BISECTIONS = 80


def _stages(rate, size, name):
    """``finish(scheme, y, h, p, w, M, b, held)``: the stages of a step from ``y`` after the
    first, whose rate is already in ``w[0]``, on ``rate`` (a chain's rate with the signature
    of :class:`granlib.models.dynamics.Kernels`' ``rate_into``); the new state goes to
    ``w[5]`` (w: k1 ... k4, stage state, result).  Euler (scheme 0), Heun (1), RK4 (2).  A
    plain (register_jitable) function named ``name`` (:func:`granlib.models.dynamics._impl_for`)."""
    def finish(scheme, y, h, p, w, M, b, held):
        k1, k2, k3, k4, ys, out = w[0], w[1], w[2], w[3], w[4], w[5]
        if scheme == 0:
            for j in range(size):
                out[j] = y[j] + h * k1[j]
            return
        if scheme == 1:
            for j in range(size):
                ys[j] = y[j] + h * k1[j]
            rate(ys, p, k2, M, b, held)
            u = h * 0.5
            for j in range(size):
                out[j] = y[j] + u * k1[j] + u * k2[j]
            return
        for j in range(size):
            ys[j] = y[j] + 0.5 * h * k1[j]
        rate(ys, p, k2, M, b, held)
        for j in range(size):
            ys[j] = y[j] + 0.5 * h * k2[j]
        rate(ys, p, k3, M, b, held)
        for j in range(size):
            ys[j] = y[j] + h * k3[j]
        rate(ys, p, k4, M, b, held)
        for j in range(size):
            out[j] = y[j] + h * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]) / 6.0

    finish.__qualname__ = finish.__name__ = name
    return register_jitable(finish)


@functools.cache
def runner(n: int, law: str = "point", base: str = "pinned"):
    """The compiled fixed-step loop of a chain of ``n`` links under ``law`` (:data:`LAWS`):
    ``run(y0, h, t_max, p, threshold, record_every, scheme, energy_tol)`` returning
    ``(status, t_end, ts, ys, n_steps, joint, extremes)``.

    Status 0 criterion met, 1 t_max, 2 tip left the bed, 5 step too coarse (a non-finite
    state, or the mechanical energy risen more than ``energy_tol`` (J) above its running
    minimum), 7 joint ``joint`` at or below the surface.  ``extremes`` (2N, 4N + 1): the
    states of smallest and largest coordinate and rate and of the deepest tip over every
    step.  The last step is shortened to end at t_max.

    ``base="pinned"`` (N = n coordinates, the angles): the criterion is every ``|q_i'|``
    below ``threshold`` at a step end; joints are numbered 1 ... n - 1.  ``base="free"`` (N =
    n + 2: x_O, z_O, the angles): the criterion is dz_T/dt <= 0 (``threshold`` unused), the
    stop located inside its step by bisection on a re-taken last step (``t_end`` and the
    last recorded state are the crossing's); joint 0 is O, joints 1 ... n - 1 the inner ones.
    """
    if law not in LAWS:
        raise ValueError(f"law must be one of {', '.join(LAWS)} (got {law!r})")
    if base not in BASES:
        raise ValueError(f"base must be one of {', '.join(BASES)} (got {base!r})")
    k = kernels(n, base)
    # plain (register_jitable) functions only in the closures: see granlib.models.dynamics
    rate_into = k.rate_into if law == "point" else k.rft_rate_into
    state_info = k.info_of
    tag = "" if law == "point" else f"{law}_"
    joint_depth = k.joint_depth_of
    tip_rate = k.tip_rate_of
    held_rate = k.held_rate_into if law == "point" else k.rft_held_rate_into
    regime_of = k.regime_of
    free = base == "free"
    N = coordinates(n, base)
    nj = n - 1 if base == "pinned" else n     # joint depths (O's first for the free base)
    first = 1 if base == "pinned" else 0      # the number of the first of them
    bisections = BISECTIONS
    name = _tag(n, base)
    size = 2 * N

    # one step's stages after the first, on the run's own rate (the regime read off each
    # stage) and on the held rate (the regime of the step's start in every stage: when the
    # tip stops as E does, a link striking vertically without turning, a stage past the stop
    # would otherwise take the withdrawing coefficients, and the stop would be located to
    # O(h) only)
    finish_step = _stages(rate_into, size, f"{name}_{tag}finish_step_impl")
    finish_held_step = _stages(held_rate, size, f"{name}_{tag}finish_held_step_impl")

    def run(y0, h, t_max, p, threshold, record_every, scheme, energy_tol):
        n_last = max(1, int(math.ceil(t_max / h * (1.0 - 1e-12))))
        n_rec = n_last // record_every + 3
        ts = np.empty(n_rec)
        ys = np.empty((size, n_rec))
        ts[0] = 0.0
        put_column(ys, 0, y0)
        kk = 1
        ext = np.empty((size, 2 * size + 1))
        for j in range(2 * size + 1):
            put_column(ext, j, y0)
        z_best = 0.0
        y = y0.copy()
        w = np.empty((6, size))
        M = np.empty((N, N))
        b = np.empty(N)
        y_new = w[5]
        y_prev = np.empty(size)
        e_min = state_info(y0, p)[2]
        status = 1
        joint = 0
        i = 0
        # The first stage of a step evaluates the generated terms at its initial state, so
        # the checks on the end of step i (tip, joints, energy) are made from stage 1 of step
        # i + 1: no extra evaluation per step.
        held = np.empty(6)
        rate_into(y, p, w[0], M, b, held)
        held_stop = False
        while i < n_last:
            h_i = t_max - (n_last - 1) * h if i == n_last - 1 else h
            if free:
                # the step in the regime of its start first (its k1 is the run's, w[0]): if
                # the tip stops in it, the stop is inside this step (a step whose stages
                # straddle the stop of a link striking vertically without turning takes the
                # withdrawing coefficients in its last stage, and may end moving down still)
                regime_of(y, p, held)
                finish_held_step(scheme, y, h_i, p, w, M, b, held)
                held_stop = tip_rate(y_new, p) <= 0.0
                if not held_stop:
                    finish_step(scheme, y, h_i, p, w, M, b, held)
            else:
                finish_step(scheme, y, h_i, p, w, M, b, held)
            t_new = t_max if i == n_last - 1 else (i + 1) * h
            finite = True
            for j in range(size):
                finite = finite and math.isfinite(y_new[j])
            if not finite:
                status = 5
                break
            # (copies as loops: a slice assignment compiles slowly, ~0.4 s each, and a call of
            # a helper at every step costs run time)
            for j in range(size):
                y_prev[j] = y[j]
                y[j] = y_new[j]
            i += 1
            z, deepest, e = rate_into(y, p, w[0], M, b, held)  # stage 1 of the next step
            if (i % ENERGY_CHECK_EVERY == 1 or i == n_last) and e > e_min + energy_tol:
                status = 5  # end at the last state before the energy rose
                for j in range(size):
                    y[j] = y_prev[j]
                i -= 1
                break
            e_min = min(e_min, e)
            z_best = track_extremes(y, z, ext, z_best)
            if deepest >= 0.0:
                status = JOINT_IN_BED
                for j in range(nj):
                    if joint_depth(y, p, j) >= 0.0:
                        joint = j + first
                        break
            elif z < 0.0:
                status = 2
            elif free:
                if tip_rate(y, p) <= 0.0:
                    # the tip stopped inside this step: the shortest re-taken step from y_prev
                    # whose end has dz_T/dt <= 0 (bisection on its length; at length 0 the
                    # rate is y_prev's, positive, or the run would have stopped there), in
                    # the regime of y_prev if the tip stopped in it, else as the run steps
                    # (the regime changed inside the step, and the tip stopped after)
                    status = 0
                    t_prev = (i - 1) * h
                    lo = 0.0
                    hi = h_i
                    regime_of(y_prev, p, held)
                    rate_into(y_prev, p, w[0], M, b, held)  # k1 of every re-taken step
                    for _ in range(bisections):
                        mid = 0.5 * (lo + hi)
                        if mid <= lo or mid >= hi or hi - lo <= 4e-16 * (t_prev + hi):
                            break
                        if held_stop:
                            finish_held_step(scheme, y_prev, mid, p, w, M, b, held)
                        else:
                            finish_step(scheme, y_prev, mid, p, w, M, b, held)
                        if tip_rate(y_new, p) > 0.0:
                            lo = mid
                        else:
                            hi = mid
                    # the stop's state: the re-taken step of length hi
                    if held_stop:
                        finish_held_step(scheme, y_prev, hi, p, w, M, b, held)
                    else:
                        finish_step(scheme, y_prev, hi, p, w, M, b, held)
                    for j in range(size):
                        y[j] = y_new[j]
                    t_new = t_prev + hi
            else:
                still = True
                for j in range(N):
                    still = still and abs(y[N + j]) < threshold
                if still:
                    status = 0
            if status != 1 or i % record_every == 0 or i == n_last:
                ts[kk] = t_new
                put_column(ys, kk, y)
                kk += 1
            if status != 1:
                break
        if status != 1 and status != 5 and state_info(y, p)[2] > e_min + energy_tol:
            status = 5  # a run away between two energy checks is not a stop or an exit
        if status == 5:
            t_end = t_max if i == n_last else i * h
            if ts[kk - 1] != t_end:
                ts[kk] = t_end
                put_column(ys, kk, y)
                kk += 1
        else:
            t_end = ts[kk - 1]
        return status, t_end, ts[:kk], ys[:, :kk], i, joint, ext

    run.__qualname__ = run.__name__ = f"{name}_{tag}fixed_step_run"
    return jit(run)
