"""The compiled switch problem (granlib.solvers.events.mlcp_modes) against the problem as stated.

At a switch the engine picks, for each velocity component of E that is zero, one of: moving
in + against the lower static bound, moving in - against the upper one, or held by a force
within the bounds (the box-constrained mixed LCP of :func:`granlib.solvers.events.mlcp`).  The
compiled version solves the 1 x 1 and 2 x 2 systems in closed form; the oracle below states the
problem with numpy's linear algebra, choice by choice, and both must pick the same modes.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from granlib.solvers.events import MLCP_TOL, layout, mlcp_modes

N = 2
LAY = layout(N)


def oracle(r, zero, modes):
    """The MLCP on regime terms ``r`` with numpy: the least-violating choice, ties to the
    first tried (+1, -1, 0 per zero component, the first component outermost)."""
    a0 = r[LAY.a0:LAY.a0 + 2]
    W = r[LAY.w:LAY.w + 4].reshape(2, 2)
    lo = np.array([-r[LAY.s_x], -r[LAY.s_p]])
    hi = np.array([r[LAY.s_x], r[LAY.s_w]])
    known = np.array([0.0 if c in zero else r[LAY.force + c] for c in range(2)])
    acc_known = a0 + W @ known
    span = np.maximum(np.abs(hi - lo), 1e-300)
    best, best_violation = None, math.inf
    for choice in itertools.product((1.0, -1.0, 0.0), repeat=len(zero)):
        F = known.copy()
        fixed = [c for c, m in zip(zero, choice, strict=True) if m != 0.0]
        held = [c for c, m in zip(zero, choice, strict=True) if m == 0.0]
        for c in fixed:
            F[c] = lo[c] if choice[zero.index(c)] > 0.0 else hi[c]
        if held:
            W_hh = W[np.ix_(held, held)]
            if not np.linalg.det(W_hh) or np.linalg.cond(W_hh) > 1e10:
                continue
            F[held] = np.linalg.solve(W_hh, -(acc_known[held] + W[np.ix_(held, fixed)] @ F[fixed]))
        acc = acc_known + W[:, zero] @ F[zero]
        scale = np.abs(a0) + np.abs(W) @ np.abs(F) + 1e-300
        violation = 0.0
        for c, m in zip(zero, choice, strict=True):
            if m > 0.0:
                violation = max(violation, -acc[c] / scale[c])
            elif m < 0.0:
                violation = max(violation, acc[c] / scale[c])
            else:
                violation = max(violation, (lo[c] - F[c]) / span[c], (F[c] - hi[c]) / span[c])
        if violation < best_violation - MLCP_TOL:
            best, best_violation = choice, violation
    out = list(modes)
    for c, m in zip(zero, best, strict=True):
        out[c] = m
    return tuple(out), best_violation


def _terms(rng, singular=False):
    r = np.zeros(LAY.size)
    if singular:  # two links aligned: E moves only normal to them, W has rank 1
        v = rng.normal(size=2)
        W = np.outer(v, v) * rng.uniform(0.1, 10.0)
    else:
        B = rng.normal(size=(2, 2))
        W = B @ B.T + rng.uniform(1e-3, 1.0) * np.eye(2)
    r[LAY.w:LAY.w + 4] = W.ravel()
    r[LAY.a0:LAY.a0 + 2] = rng.normal(scale=rng.choice([1e-2, 1.0, 50.0]), size=2)
    r[LAY.s_x] = rng.uniform(0.0, 5.0)
    r[LAY.s_p] = rng.uniform(0.0, 5.0)
    r[LAY.s_w] = rng.uniform(0.0, 100.0) * rng.choice([1.0, 1e9])  # huge withdrawing bounds too
    r[LAY.force:LAY.force + 2] = rng.normal(scale=3.0, size=2)
    return r


@pytest.mark.parametrize("zero", [[0], [1], [0, 1]])
@pytest.mark.parametrize("singular", [False, True])
def test_compiled_mlcp_picks_what_the_stated_problem_picks(zero, singular):
    rng = np.random.default_rng(7 + 3 * len(zero) + zero[0] + 10 * singular)
    for _ in range(3000):
        r = _terms(rng, singular)
        modes = (rng.choice([1.0, -1.0]), rng.choice([1.0, -1.0]))
        modes = tuple(0.0 if c in zero else m for c, m in enumerate(modes))
        expected, violation = oracle(r, zero, modes)
        found, mx, mz = mlcp_modes(r, N, 0 in zero, 1 in zero, modes[0], modes[1], MLCP_TOL)
        assert found
        if (mx, mz) != expected:
            # only a tie within round-off may go either way: the choice taken must then be as
            # consistent as the oracle's, to the tie tolerance
            _, alt = oracle_violation(r, zero, modes, (mx, mz))
            assert alt <= violation + 2 * MLCP_TOL, (r, zero, modes, expected, (mx, mz))


def oracle_violation(r, zero, modes, chosen):
    """The oracle's violation of the choice ``chosen`` (modes of both components)."""
    sub = [chosen[c] for c in zero]
    a0 = r[LAY.a0:LAY.a0 + 2]
    W = r[LAY.w:LAY.w + 4].reshape(2, 2)
    lo = np.array([-r[LAY.s_x], -r[LAY.s_p]])
    hi = np.array([r[LAY.s_x], r[LAY.s_w]])
    known = np.array([0.0 if c in zero else r[LAY.force + c] for c in range(2)])
    F = known.copy()
    held = [c for c, m in zip(zero, sub, strict=True) if m == 0.0]
    fixed = [c for c, m in zip(zero, sub, strict=True) if m != 0.0]
    for c in fixed:
        F[c] = lo[c] if chosen[c] > 0.0 else hi[c]
    acc_known = a0 + W @ known
    if held:
        F[held] = np.linalg.solve(W[np.ix_(held, held)],
                                  -(acc_known[held] + W[np.ix_(held, fixed)] @ F[fixed]))
    acc = acc_known + W[:, zero] @ F[zero]
    scale = np.abs(a0) + np.abs(W) @ np.abs(F) + 1e-300
    span = np.maximum(np.abs(hi - lo), 1e-300)
    v = 0.0
    for c in zero:
        m = chosen[c]
        v = max(v, -acc[c] / scale[c] if m > 0 else acc[c] / scale[c] if m < 0
                else max((lo[c] - F[c]) / span[c], (F[c] - hi[c]) / span[c]))
    return chosen, v


def test_non_finite_terms_are_reported_not_guessed():
    r = np.full(LAY.size, np.nan)
    found, _, _ = mlcp_modes(r, N, True, True, 0.0, 0.0, MLCP_TOL)
    assert not found


def test_a_held_component_whose_force_fits_stays_held():
    # gravity-free, no drive: a0 = 0, both components at rest and the static bounds wide
    r = np.zeros(LAY.size)
    r[LAY.w:LAY.w + 4] = [2.0, 0.5, 0.5, 1.0]
    r[LAY.s_x] = r[LAY.s_p] = r[LAY.s_w] = 1.0
    assert mlcp_modes(r, N, True, True, 0.0, 0.0, MLCP_TOL) == (True, 0.0, 0.0)
    # a push beyond the horizontal bound: component x moves in the push's direction
    r[LAY.a0] = 10.0
    found, mx, mz = mlcp_modes(r, N, True, True, 0.0, 0.0, MLCP_TOL)
    assert found and mx == 1.0
