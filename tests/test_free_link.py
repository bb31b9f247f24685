"""Tests of the free base (``base="free"``): a chain whose upper end O moves, the free link of
Marghitu & Lee (2013) dropped onto the bed.

* The derivation: the free link's mass matrix is the hand-written one; the generated J_E is a
  finite difference of r_E (geometry written here by hand); with O held the free chain's
  equations are the pinned chain's.
* Without resistance the flight is ballistic (O's path for a link that does not turn, the
  centre of mass's otherwise) and the energy is conserved to the method's order.
* With resistance: the linear momentum changes by gravity's and the resistance's impulses
  (both laws), the mechanical energy never rises, the stopping time converges (rk4 at h and
  h/2, and euler, heun, rk4 to one answer), and faster impacts stop sooner.
* The held step's distributed law (the regime a re-taken step holds) is the law until an
  element turns back, and the plunging stress after.
* Bad input names the parameter; the event-driven method refuses the free base; the command
  line (``granlib chain --base free --v0 VX,VZ``) runs what the engine runs and refuses bad
  input in one line with exit code 2.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from derivations import assert_matches_mechanics, mechanics_chain, named_terms

from granlib.models import forces
from granlib.models import rft as rft_mod
from granlib.models.chain import (
    V0_MAX,
    Chain,
    check_arguments,
    kinematics,
    simulate_chain,
    state_info,
    tip_rate,
)
from granlib.models.dynamics import HEAD, MAX_FREE_LINKS, chain_terms, free_terms
from granlib.models.rft import calibrate
from granlib.params import ParameterError

RNG = np.random.default_rng(20261224)

#: A plausible free link (a guess, not Marghitu & Lee's measured one): 0.3 m, 0.3 kg, the
#: paper's rod diameter and bed.
LINK = Chain(m=(0.3,), L=(0.3,))
RFT = calibrate(LINK.d_c, LINK.rho)


def terms(n, qs, dqs, m, L, q0, g=9.8):
    """The outputs of ``free{n}_terms`` by name (n + 2 coordinates, n joint depths)."""
    out = free_terms(n)(np.asarray(qs, float), np.asarray(dqs, float), np.asarray(m, float),
                        np.asarray(L, float), np.asarray(q0, float), g)
    return named_terms(out, n + 2, n)


def pinned_terms(n, q, dq, m, L, q0, g=9.8):
    out = np.array(chain_terms(n)(q, dq, m, L, q0, g), dtype=float)
    nn = n * n
    return {"M": out[:nn].reshape(n, n), "f": out[nn:nn + n],
            "J": np.vstack([out[nn + n:nn + 2 * n], out[nn + 2 * n:nn + 3 * n]]),
            "z_tip": out[nn + 3 * n + 2], "z_joints": out[nn + 3 * n + 6:nn + 4 * n + 5],
            "energy": out[nn + 4 * n + 5:]}


def random_state(n):
    m = RNG.uniform(0.1, 2.0, n)
    L = RNG.uniform(0.1, 0.6, n)
    q0 = RNG.uniform(0.0, 1.4, n)
    q = q0 + RNG.uniform(-0.15, 0.15, n)
    qs = np.concatenate([RNG.uniform(-0.05, 0.05, 2), q])
    dqs = RNG.uniform(-3.0, 3.0, n + 2)
    return qs, dqs, m, L, q0


def test_free_link_mass_matrix_is_the_hand_written_one():
    # centre C = O + (L/2)(sin q, cos q) (z down): v_C = (x' + (L/2) cos q q', z' - (L/2)
    # sin q q'), so T = m/2 |v_C|^2 + m L^2/24 q'^2 and M is
    for _ in range(20):
        qs, dqs, m, L, q0 = random_state(1)
        M = terms(1, qs, dqs, m, L, q0)["M"]
        q, mm, LL = qs[2], m[0], L[0]
        hand = np.array([[mm, 0.0, mm * LL / 2 * math.cos(q)],
                         [0.0, mm, -mm * LL / 2 * math.sin(q)],
                         [mm * LL / 2 * math.cos(q), -mm * LL / 2 * math.sin(q),
                          mm * LL**2 / 3]])
        np.testing.assert_allclose(M, hand, rtol=1e-14, atol=1e-15)


def _r_E(qs, m, L, q0, L_E):
    """E by hand: O at (x_O, z_O), the joints along the links, E at L_E along the last."""
    n = len(L)
    point = np.array([qs[0], qs[1]])
    for i in range(n - 1):
        point = point + L[i] * np.array([math.sin(qs[2 + i]), math.cos(qs[2 + i])])
    q = qs[-1]
    return point + L_E * np.array([math.sin(q), math.cos(q)])


@pytest.mark.parametrize("n", [1, 2, 3])
def test_jacobian_of_E_is_a_finite_difference_of_r_E_and_the_pinned_chain_is_O_held(n):
    for _ in range(10):
        qs, dqs, m, L, q0 = random_state(n)
        c = terms(n, qs, dqs, m, L, q0)
        L_E = c["L_E"][0]       # E's distance along the link frozen: the material point
        eps = 1e-6
        fd = np.column_stack([
            (_r_E(qs + eps * e, m, L, q0, L_E) - _r_E(qs - eps * e, m, L, q0, L_E)) / (2 * eps)
            for e in np.eye(n + 2)])
        np.testing.assert_allclose(c["J"], fd, rtol=0, atol=1e-8)
        np.testing.assert_allclose(c["V_E"], c["J"] @ dqs, rtol=1e-12, atol=1e-14)
        # the tip's depth: z_O + sum L_i cos q_i - sum L_i cos q_i0
        assert c["z_tip"][0] == pytest.approx(qs[1] + np.sum(L * np.cos(qs[2:]))
                                              - np.sum(L * np.cos(q0)), abs=1e-14)
        np.testing.assert_allclose(c["M"], c["M"].T, rtol=1e-13, atol=0.0)
        assert np.linalg.eigvalsh(c["M"]).min() > 0.0
        # O held at its impact position, at rest: the pinned chain's M, f, J_E, depths, T, V
        held, still = qs.copy(), dqs.copy()
        held[:2] = 0.0
        still[:2] = 0.0
        c = terms(n, held, still, m, L, q0)
        p = pinned_terms(n, held[2:], still[2:], m, L, q0)
        np.testing.assert_allclose(c["M"][2:, 2:], p["M"], rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(c["f"][2:], p["f"], rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(c["J"][:, 2:], p["J"], rtol=1e-12, atol=1e-14)
        assert c["z_tip"][0] == pytest.approx(p["z_tip"], abs=1e-15)
        np.testing.assert_allclose(c["z_joints"][1:], p["z_joints"], rtol=0, atol=1e-15)
        np.testing.assert_allclose(c["energy"], p["energy"], rtol=1e-12, atol=1e-14)
        # O's depth is where it is, below the surface through the tip at impact
        assert c["z_joints"][0] == pytest.approx(-np.sum(L * np.cos(q0)), abs=1e-15)


def test_the_free_base_reaches_as_many_links_as_the_pinned_chain():
    from granlib.models.dynamics import MAX_LINKS
    assert MAX_FREE_LINKS == MAX_LINKS


@pytest.mark.parametrize("method", ["euler", "heun", "rk4"])
def test_without_resistance_a_link_that_does_not_turn_flies_ballistically(method):
    chain = Chain(m=(0.3,), L=(0.3,), resistance=False)
    v0 = (0.4, 2.0)
    r = simulate_chain((32.0,), (0.0,), chain, method=method, step=1e-5, t_max=0.05,
                       record_every=100, base="free", v0=v0)
    assert r.status == 1  # nothing stops the tip
    t = r.t
    g = chain.g
    # a quadratic in t: Heun and RK4 are exact; Euler's z is the Riemann sum g h sum k
    tol = 1e-12 if method != "euler" else g * 1e-5 * t.max() / 2 + 1e-12
    np.testing.assert_allclose(r.y[0], v0[0] * t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.y[1], v0[1] * t + g * t**2 / 2, rtol=0, atol=tol)
    np.testing.assert_allclose(r.y[2], math.radians(32.0), rtol=0, atol=1e-13)
    np.testing.assert_allclose(r.y[3], v0[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.y[4], v0[1] + g * t, rtol=0, atol=1e-11)
    np.testing.assert_allclose(r.y[5], 0.0, rtol=0, atol=1e-12)
    assert r.extras["base_velocity"] == pytest.approx([v0[0], v0[1] + g * 0.05], abs=1e-10)


def _centre_of_mass(chain, y):
    """(x_G, z_G, v_Gx, v_Gz) of a free chain's state y, by hand."""
    n = chain.n
    N = n + 2
    m, L = np.array(chain.m), np.array(chain.L)
    pos = np.array([y[0], y[1]])
    vel = np.array([y[N], y[N + 1]])
    G = np.zeros(2)
    VG = np.zeros(2)
    for i in range(n):
        q, dq = y[2 + i], y[N + 2 + i]
        axis = np.array([math.sin(q), math.cos(q)])
        normal = np.array([math.cos(q), -math.sin(q)])
        G += m[i] * (pos + L[i] / 2 * axis)
        VG += m[i] * (vel + L[i] / 2 * dq * normal)
        pos = pos + L[i] * axis
        vel = vel + L[i] * dq * normal
    return np.concatenate([G, VG]) / m.sum()


@pytest.mark.parametrize("n", [1, 2])
def test_without_resistance_the_centre_of_mass_flies_ballistically_and_energy_is_kept(n):
    chain = Chain(m=(0.3,) * n, L=(0.3 / n,) * n, resistance=False)
    q0 = (32.0,) if n == 1 else (40.0, 20.0)
    dq0 = (3.0,) if n == 1 else (3.0, -2.0)
    v0 = (0.4, 2.0)
    T = 0.05
    runs = {h: simulate_chain(q0, dq0, chain, method="rk4", step=h, t_max=T,
                              record_every=int(round(T / h / 50)), base="free", v0=v0)
            for h in (1e-5, 5e-6)}
    r = runs[1e-5]
    g0 = _centre_of_mass(chain, r.y[:, 0])
    for k, t in enumerate(r.t):
        gk = _centre_of_mass(chain, r.y[:, k])
        expected = [g0[0] + g0[2] * t, g0[1] + g0[3] * t + chain.g * t**2 / 2, g0[2],
                    g0[3] + chain.g * t]
        np.testing.assert_allclose(gk, expected, rtol=0, atol=1e-11)
    if n == 1:  # a rigid body: its rate does not change
        np.testing.assert_allclose(r.y[5], dq0[0], rtol=0, atol=1e-11)
    p = chain.pack(np.radians(q0))
    errors = []
    for run in runs.values():
        e = np.array([state_info(np.ascontiguousarray(s), p, "free")[2] for s in run.y.T])
        errors.append(np.abs(e - e[0]).max())
        assert errors[-1] <= 1e-9 * abs(e[0])
    # and Euler's energy error is of first order (halving h halves it)
    eul = []
    for h in (2e-5, 1e-5):
        run = simulate_chain(q0, dq0, chain, method="euler", step=h, t_max=T,
                             record_every=int(round(T / h / 50)), base="free", v0=v0)
        e = np.array([state_info(np.ascontiguousarray(s), p, "free")[2] for s in run.y.T])
        eul.append(abs(e[-1] - e[0]))
    assert 1.8 < eul[0] / eul[1] < 2.2, eul


def _resistance(chain, y, p, law):
    """(F_x, F_z) at E (N, z down) on the free link's state y, from the laws' own functions."""
    z, vx, vz = kinematics(np.ascontiguousarray(y), p, "free")
    q = y[2 + chain.n - 1]
    dq = y[2 * (chain.n + 2) - 1]
    if z <= 0.0:
        return 0.0, 0.0
    if law is None:
        c = chain.coefficients
        return forces.resistance_force(forces.sign(vx), forces.sign(vz), vx, vz, z,
                                       math.tan(q), math.cos(q), chain.d_c, chain.rho,
                                       chain.g, c.beta, c.eta_h, c.eta_v_plunge,
                                       c.lambda_plunge, c.eta_v_withdraw, c.lambda_withdraw)
    fx, fz, _ = rft_mod.distributed_force(q, dq, vx, vz, z, chain.d_c, chain.rho, p,
                                          HEAD + 3 * chain.n)
    return fx, fz


@pytest.mark.parametrize("law", [None, RFT], ids=["point", "rft"])
@pytest.mark.parametrize("q0", [0.0, 32.0, 55.0])
def test_momentum_changes_by_the_impulses_of_gravity_and_the_resistance(law, q0):
    # m (V_G(t) - V_G(0)) = (0, m g) t + int F dt, F the resistance at E (the distributed
    # law's resultant), V_G from the recorded states by hand; the impulse by the trapezoid
    # rule on every step (h = 1e-5 s): its error, O(h^2) where F is smooth and O(h F) at a
    # switch of the point law's signs, is below 1e-6 of the impact momentum
    chain = LINK
    v0 = (0.0, 2.06)
    r = simulate_chain((q0,), (0.0,), chain, method="rk4", step=1e-5, record_every=1,
                       base="free", v0=v0, law=law)
    assert r.status == 0
    p = chain.pack(np.radians([q0]))
    if law is not None:
        p = np.concatenate([p, law.pack()])
    F = np.array([_resistance(chain, s, p, law) for s in r.y.T])
    # the last state is the stop, where V_E's vertical sign may be a round-off's (the law
    # there is the withdrawing one): the last, shortened, step by the rule of its start
    F[-1] = F[-2]
    impulse = np.concatenate([[[0.0, 0.0]], np.cumsum(
        0.5 * (F[1:] + F[:-1]) * np.diff(r.t)[:, None], axis=0)])
    m = sum(chain.m)
    VG = np.array([_centre_of_mass(chain, s)[2:] for s in r.y.T])
    balance = m * (VG - VG[0]) - impulse - np.outer(r.t, [0.0, m * chain.g])
    scale = m * math.hypot(*v0)
    # (the last step, re-taken to end at the stop, holds the regime of its start: else, for
    # a link striking vertically without turning, E and every element stop with the tip,
    # and the stages past the stop would take the withdrawing law, an O(h) error there)
    assert np.abs(balance).max() <= 1e-6 * scale, np.abs(balance).max() / scale
    # the resistance did slow it: its impulse is of the order of the momentum
    assert -impulse[-1, 1] > 0.2 * scale


@pytest.mark.parametrize("law", [None, RFT], ids=["point", "rft"])
@pytest.mark.parametrize("q0", [0.0, 32.0, 55.0])
@pytest.mark.parametrize("v", [1.3, 2.5])
def test_the_resistance_never_gives_energy(law, q0, v):
    r = simulate_chain((q0,), (0.0,), LINK, method="rk4", step=1e-5, record_every=1,
                       base="free", v0=(0.0, v), law=law)
    assert r.status == 0
    p = LINK.pack(np.radians([q0]))
    if law is not None:
        p = np.concatenate([p, law.pack()])
    e = np.array([state_info(np.ascontiguousarray(s), p, "free")[2] for s in r.y.T])
    scale = np.abs(e).max()
    # Sign[] at every stage: a stage straddling a sign change of V_E can add O(h^2) of
    # energy per step (as for the pinned chain); 1e-9 of the energy scale bounds it here
    assert np.diff(e).max() <= 1e-9 * scale
    assert e[-1] < e[0]


@pytest.mark.parametrize("law", [None, RFT], ids=["point", "rft"])
@pytest.mark.parametrize("q0", [0.0, 32.0, 55.0])
def test_the_stopping_time_converges(law, q0):
    def stop(method, h):
        r = simulate_chain((q0,), (0.0,), LINK, method=method, step=h, base="free",
                           v0=(0.0, 2.06), law=law)
        assert r.status == 0 and abs(r.extras["tip_rate_end"]) < 1e-12
        return r.stopping_time

    ref = stop("rk4", 1e-6)
    # rk4 at h and h/2: the stop is located in the regime of its step's start, to round-off
    # (1e-15 s measured; 1e-12 s for the distributed law on a vertical link, whose side
    # stresses are round-off's, not zero)
    tol = 1e-11 if (law is not None and q0 == 0.0) else 1e-12
    assert abs(stop("rk4", 1e-5) - stop("rk4", 5e-6)) <= tol
    assert abs(stop("rk4", 5e-6) - ref) <= tol
    assert abs(stop("heun", 1e-6) - ref) <= max(tol, 1e-9)
    # euler: first order, halving the step halves the error
    errors = [abs(stop("euler", h) - ref) for h in (2e-6, 1e-6)]
    assert errors[1] <= 1e-5 * ref
    assert 1.6 < errors[0] / errors[1] < 2.4, errors


@pytest.mark.parametrize("q0", [0.0, 32.0])
def test_faster_impacts_stop_sooner(q0):
    times = [simulate_chain((q0,), (0.0,), LINK, method="rk4", step=1e-5, base="free",
                            v0=(0.0, v)).stopping_time for v in (1.3, 1.6, 1.9, 2.2, 2.5)]
    assert all(np.diff(times) < 0.0), times
    assert 0.01 < times[-1] < times[0] < 0.1


@pytest.mark.parametrize("law", [None, RFT], ids=["point", "rft"])
def test_a_vertical_link_stays_vertical(law):
    # q = 0: the point law's vertical area d_c z |tan q| is zero (no vertical drag), its
    # volume finite; the distributed law's angles fold to a vertical plate; no side force
    r = simulate_chain((0.0,), (0.0,), LINK, method="rk4", step=1e-5, base="free",
                       v0=(0.0, 2.0), law=law)
    assert r.status == 0
    assert np.abs(r.y[0]).max() < 1e-12 and np.abs(r.y[2]).max() < 1e-12
    assert r.extras["base_displacement"][1] == pytest.approx(r.extras["z_tip_max"],
                                                             rel=1e-12)


def test_a_short_link_dropped_fast_is_buried_and_O_is_named():
    chain = Chain(m=(0.05,), L=(0.03,))
    r = simulate_chain((0.0,), (0.0,), chain, method="rk4", step=1e-6, base="free",
                       v0=(0.0, 20.0))
    assert r.status == 7 and r.extras["joint_in_bed"] == 0
    assert "O reached" in r.phases[-1].end_reason


@pytest.mark.parametrize("n", [2, 3])
def test_the_free_base_runs_longer_chains_too(n):
    chain = Chain(m=(0.3 / n,) * n, L=(0.3 / n,) * n)
    r = simulate_chain((30.0,) * n, (0.0,) * n, chain, method="rk4", step=1e-5,
                       base="free", v0=(0.0, 2.0))
    assert r.status == 0 and abs(r.extras["tip_rate_end"]) < 1e-12
    assert len(r.extras["q_min_deg"]) == n and r.y.shape[0] == 2 * (n + 2)
    p = chain.pack(np.radians((30.0,) * n))
    e = np.array([state_info(np.ascontiguousarray(s), p, "free")[2] for s in r.y.T])
    assert np.diff(e).max() <= 1e-9 * np.abs(e).max()


@pytest.mark.parametrize("kwargs,name", [
    (dict(base="floating"), "base"),
    (dict(base=None), "base"),
    (dict(v0=(0.0, 2.0)), "v0"),                    # with the pinned base
    (dict(base="free", v0=2.0), "v0"),
    (dict(base="free", v0=(1.0, 2.0, 3.0)), "v0"),
    (dict(base="free", v0={0.0, 2.0}), "v0"),
    (dict(base="free", v0=(0.0, float("nan"))), "v0\\[1\\]"),
    (dict(base="free", v0=(math.inf, 2.0)), "v0\\[0\\]"),
    (dict(base="free", v0=(0.0, 2 * V0_MAX)), "v0\\[1\\]"),
    (dict(base="free", v0=(0.0, "2")), "v0\\[1\\]"),
    (dict(base="free", v0=(0.0, 2.0), method="events"), "method"),
    (dict(base="free", v0=(0.0, -2.0)), "v0 and dq0"),     # moving up: not into the bed
    (dict(base="free", v0=(0.0, 0.0)), "v0 and dq0"),      # at rest
    (dict(base="free", v0=(0.0, 2.0), q0_deg=(-1.0,)), "q0\\[0\\]"),
    (dict(base="free", v0=(0.0, 2.0), q0_deg=(90.0,)), "q0\\[0\\]"),
    (dict(base="free", v0=(0.0, 2.0), dq0=(2000.0,)), "dq0\\[0\\]"),
])
def test_bad_input_names_the_parameter(kwargs, name):
    args = dict(q0_deg=(32.0,), dq0=(0.0,), chain=LINK, method="rk4", step=1e-5)
    args.update(kwargs)
    with pytest.raises(ParameterError, match=name):
        simulate_chain(**args)


def test_a_vertical_impact_is_accepted_for_the_free_base_only():
    check_arguments((0.0,), (0.0,), LINK, "rk4", 1e-5, 1.0, 2e-3, base="free", v0=(0.0, 2.0))
    with pytest.raises(ParameterError, match="q0"):
        check_arguments((0.0, 10.0), (-5.0, -5.0), None, "rk4", 1e-5, 1.0, 2e-3)
    # the tip's rate at impact is O's vertical speed minus the turning's
    assert tip_rate(LINK, np.radians([30.0]), [2.0], "free", (0.0, 1.0)) == pytest.approx(
        1.0 - 0.3 * 2.0 * math.sin(math.radians(30.0)), rel=1e-14)


def test_the_held_distributed_law_is_the_law_until_an_element_turns_back():
    p = np.concatenate([LINK.pack(np.radians([30.0])), RFT.pack()])
    base = HEAD + 3
    for _ in range(20):
        q, dq = RNG.uniform(0.0, 1.2), RNG.uniform(-5.0, 5.0)
        vx, vz, z = RNG.uniform(-2.0, 2.0), RNG.uniform(-2.0, 2.0), RNG.uniform(0.01, 0.1)
        plain = rft_mod.distributed_force(q, dq, vx, vz, z, LINK.d_c, LINK.rho, p, base)
        held = rft_mod.held_distributed_force(q, dq, vx, vz, z, LINK.d_c, LINK.rho, p, base,
                                              q, dq, vx, vz)
        np.testing.assert_allclose(held, plain, rtol=1e-14, atol=1e-12)
    # a vertical link that was plunging and now moves up by a hair: the plunging stress
    # (up: z down negative), not the withdrawing one (down, and weaker)
    up = rft_mod.distributed_force(0.0, 0.0, 0.0, -1e-9, 0.05, LINK.d_c, LINK.rho, p, base)
    down = rft_mod.distributed_force(0.0, 0.0, 0.0, 1e-9, 0.05, LINK.d_c, LINK.rho, p, base)
    held = rft_mod.held_distributed_force(0.0, 0.0, 0.0, -1e-9, 0.05, LINK.d_c, LINK.rho, p,
                                          base, 0.0, 0.0, 0.0, 0.1)
    assert down[1] < 0.0 < up[1] < -down[1]
    assert held[1] == pytest.approx(down[1], rel=1e-6)


# -- the command line: granlib chain --base free ----------------------------------------------

def _cli(capsys, *argv):
    from granlib.cli import main

    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_the_command_line_runs_a_free_link_as_the_engine_does(capsys):
    import json

    code, out, err = _cli(capsys, "chain", "--base", "free", "--q0", "0", "--m", "0.3", "--L",
                          "0.3", "--v0", "0,2.06", "--step", "1e-5", "--json")
    assert code == 0 and err == ""
    summary = json.loads(out)
    r = simulate_chain((0.0,), (0.0,), LINK, method="rk4", step=1e-5, base="free",
                       v0=(0.0, 2.06))
    assert summary["stopping_time"] == r.stopping_time and summary["base"] == "free"
    assert summary["parameters"]["v0"] == [0.0, 2.06] and summary["method"] == "rk4"
    assert summary["base_velocity"] == r.extras["base_velocity"]
    code, out, err = _cli(capsys, "chain", "--base", "free", "--q0", "32", "--m", "0.3",
                          "--L", "0.3", "--v0", "-0.1,2", "--step", "1e-5", "--method", "heun")
    assert code == 0 and "free base" in out and "the tip stops" in out and "O at the end" in out


@pytest.mark.parametrize("argv,name", [
    (("--v0", "0,2"), "v0"),                              # the pinned base
    (("--base", "free", "--v0", "1"), "--v0"),
    (("--base", "free", "--v0", "0,x"), "--v0"),
    (("--base", "free", "--v0", "0,99"), "v0\\[1\\]"),
    (("--base", "free", "--v0", "0,-1"), "v0 and dq0"),
    (("--base", "free", "--v0", "0,2", "--method", "events"), "method"),
    (("--base", "free", "--v0", "0,2", "--until-rest"), "until-rest"),
    (("--base", "free", "--v0", "0,2", "--q0", "90"), "q0\\[0\\]"),
    (("--base", "floating"), "--base"),
])
def test_the_command_line_refuses_bad_free_base_input_in_one_line(capsys, argv, name):
    code, out, err = _cli(capsys, "chain", "--q0", "30", "--m", "0.3", "--L", "0.3", *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("granlib: error: ")
    assert re.search(name, err), err


def test_a_case_with_a_free_base_runs_as_the_engine_does():
    # granlib.studies.cases carries the base: one check and one run for every entry point
    from granlib.studies.cases import case_summary, run_case, validate_case

    inputs = {"q0": [32.0], "m": [0.3], "L": [0.3], "step": 1e-5}
    result, summary = run_case("chain", inputs, "heun", base="free", v0=(-0.1, 2.0))
    r = simulate_chain((32.0,), (0.0,), LINK, method="heun", step=1e-5, base="free",
                       v0=(-0.1, 2.0))
    assert result.stopping_time == r.stopping_time and np.array_equal(result.y, r.y)
    assert summary["base"] == "free" and summary["parameters"]["v0"] == [-0.1, 2.0]
    assert summary["parameters"]["dq0"] == [0.0] and summary["parameters"]["n"] == 1
    assert case_summary(("chain", inputs, "heun", False, None, "free", (-0.1, 2.0))) == summary
    pinned = run_case("chain", {"n": 2})[1]
    assert "base" not in pinned and "v0" not in pinned["parameters"]
    # a free link may strike vertically; the pinned chain's range refuses it
    v, chain = validate_case("chain", {"q0": [0.0]}, "rk4", base="free", v0=(0.0, 2.0))
    assert v["q0"] == (0.0,) and chain.n == 1
    with pytest.raises(ParameterError, match="q0"):
        validate_case("chain", {"q0": [0.0]}, "rk4")
    for kwargs, name in [({"base": "free"}, "base and v0"), ({"v0": (0.0, 1.0)}, "base and v0")]:
        with pytest.raises(ParameterError, match=name):
            validate_case("single", {}, "events", **kwargs)
        with pytest.raises(ParameterError, match=name):
            run_case("double", {}, "events", **kwargs)
    with pytest.raises(ParameterError, match="until_rest"):
        validate_case("chain", {}, "rk4", True, base="free")
    with pytest.raises(ParameterError, match="base must be one of"):
        validate_case("chain", {}, "rk4", base="loose")
    with pytest.raises(ParameterError, match="q0 must be a list"):
        validate_case("chain", {"q0": [1.0] * 7}, "rk4", base="free")


def test_the_command_lines_bases_are_the_engines():
    from granlib.cli import BASES as CLI_BASES
    from granlib.models.chain import BASES as ENGINE_BASES

    assert CLI_BASES == ENGINE_BASES


def test_the_derivation_names_its_coordinates_and_refuses_an_unknown_base():
    import sympy as sp

    from granlib.symbolic.derivation import derive_chain, t

    d = derive_chain(1, base="free")
    assert [str(c) for c in d.coordinates] == ["x_O(t)", "z_O(t)", "q_1(t)"]
    J = d.V_E.jacobian([c.diff(t) for c in d.coordinates])
    assert J.shape == (2, 3) and J[:, :2] == sp.eye(2)  # O's translation moves E alike
    assert derive_chain(2).coordinates == derive_chain(2).q
    with pytest.raises(ValueError, match="base"):
        derive_chain(1, base="floating")


@pytest.mark.parametrize("n", [1, 2])
def test_generated_free_chain_matches_an_independent_mechanics_derivation(n):
    # an independent derivation (sympy.physics.mechanics, O a point moving in the plane)
    derived = mechanics_chain(n, base="free")
    for _ in range(10):
        qs, dqs, m, L, q0 = random_state(n)
        assert_matches_mechanics(terms(n, qs, dqs, m, L, q0), derived, qs, dqs, m, L, q0)
