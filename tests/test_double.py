"""Tests of granlib/models/double.py: the double pendulum, Eq. (6)-(7) of the paper, and its
solvers.

Reference: Lee & Marghitu, *Impact of a Planar Kinematic Chain with Granular Matter*, The
Mathematica Journal, double-pendulum section (q10 = 75 deg, q20 = 45 deg, NDSolve with
ExplicitRungeKutta, FixedStep 1e-6 s, stopped when |q1'| and |q2'| < 2e-3 rad/s).  The
printed stopping times and plot frames are imported from granlib.reference, never retyped.
"""

import math

import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me

from granlib.models import double as D
from granlib.models import forces
from granlib.params import DoublePendulum, ParameterError
from granlib.reference import DOUBLE_FRAMES, DOUBLE_STOPPING_TIMES
from granlib.symbolic import _generated as gen
from granlib.symbolic.derivation import derive_double, linear_form, t

MODEL = DoublePendulum()
Q10, Q20 = math.radians(75.0), math.radians(45.0)
P = D.pack(MODEL, Q10, Q20)
CASES = sorted(DOUBLE_STOPPING_TIMES)


@pytest.fixture(scope="module")
def events_results():
    return {dq: D.simulate_double(dq10=dq, dq20=dq) for dq in CASES}


@pytest.fixture(scope="module")
def rk4_results():
    return {dq: D.simulate_double(dq10=dq, dq20=dq, method="rk4") for dq in CASES}


def _random_states(n, seed=1):
    rng = np.random.default_rng(seed)
    # angles near the impact configuration, so that the tip is in the bed (z_tip > 0)
    q1 = Q10 - rng.uniform(0.05, 0.6, n)
    q2 = Q20 + rng.uniform(-0.1, 0.3, n)
    return np.column_stack([q1, q2, rng.uniform(-5, 5, n), rng.uniform(-5, 5, n)])


def _plain_symbols(d):
    """Substitution q_k(t) and derivatives -> plain symbols, and the parameter values."""
    s = d.symbols
    q1, q2, u1, u2, a1, a2 = sp.symbols("q1 q2 u1 u2 a1 a2")
    subs = {d.q1.diff(t, 2): a1, d.q2.diff(t, 2): a2, d.q1.diff(t): u1, d.q2.diff(t): u2}
    subs2 = {d.q1: q1, d.q2: q2}
    values = {s["m1"]: MODEL.m1, s["m2"]: MODEL.m2, s["L1"]: MODEL.L1, s["L2"]: MODEL.L2,
              s["g"]: MODEL.g, s["q10"]: Q10, s["q20"]: Q20}
    return (q1, q2, u1, u2, a1, a2), subs, subs2, values


def test_closed_form_solve_matches_sympy_solution_of_eq6_eq7():
    d = derive_double()
    (q1, q2, u1, u2, a1, a2), subs, subs2, values = _plain_symbols(d)
    eqs = [e.subs(subs).subs(subs2).subs(values) for e in (d.eq6, d.eq7)]
    solution = sp.solve(eqs, [a1, a2], dict=True)[0]
    F_x, F_z = d.symbols["F_x"], d.symbols["F_z"]
    f = sp.lambdify((q1, q2, u1, u2, F_x, F_z), [solution[a1], solution[a2]], "math")
    for y in _random_states(5):
        for sx, sz in ((-1.0, 1.0), (1.0, -1.0)):
            z, _, vx, vz = gen.double_kinematics(*y, MODEL.L1, MODEL.L2, Q10, Q20)
            assert z > 0
            c = MODEL.coefficients
            fx, fz = forces.resistance_force(sx, sz, vx, vz, z, math.tan(y[1]), math.cos(y[1]),
                                             MODEL.d_c, MODEL.rho, MODEL.g, c.beta, c.eta_h,
                                             c.eta_v_plunge, c.lambda_plunge,
                                             c.eta_v_withdraw, c.lambda_withdraw)
            expected = f(*y, fx, fz)
            got = D.rhs(0.0, y, P, sx, sz)
            np.testing.assert_allclose(got[2:], expected, rtol=1e-11, atol=1e-11)
            np.testing.assert_array_equal(got[:2], y[2:])


@pytest.mark.parametrize("y", _random_states(4, seed=7))
def test_mass_matrix_symmetric_and_force_matrix_is_jacobian_transpose(y):
    a11, a12, a21, a22, _, _, B11, B12, B21, B22 = gen.double_dynamics(
        *y, MODEL.m1, MODEL.m2, MODEL.L1, MODEL.L2, Q10, Q20, MODEL.g)
    J11, J12, J21, J22, _, _ = gen.double_velocity_jacobian(*y, MODEL.L1, MODEL.L2, Q10, Q20)
    assert a12 == pytest.approx(a21, rel=1e-15)
    assert a11 * a22 - a12 * a21 > 0
    np.testing.assert_allclose([B11, B12, B21, B22], [J11, J21, J12, J22], rtol=1e-13,
                               atol=1e-15)


def test_conservative_part_matches_lagrange():
    """Eq. (6)-(7) without resistance against sympy.physics.mechanics' Lagrange equations:
    equal mass matrix and equal forcing (gravity and velocity terms)."""
    d = derive_double()
    s = d.symbols
    A, _, b = linear_form([d.eq6, d.eq7], [d.q1.diff(t, 2), d.q2.diff(t, 2)],
                          [s["F_x"], s["F_z"]])
    q1, q2 = me.dynamicsymbols("q1 q2")
    N = me.ReferenceFrame("N")  # x right, z down
    O = me.Point("O")
    O.set_vel(N, 0)
    B1 = N.orientnew("B1", "Axis", [q1, N.y])  # rotation about +y takes z towards x
    B2 = N.orientnew("B2", "Axis", [q2, N.y])
    C1 = O.locatenew("C1", s["L1"] / 2 * B1.z)
    A_pt = O.locatenew("A", s["L1"] * B1.z)
    C2 = A_pt.locatenew("C2", s["L2"] / 2 * B2.z)
    for pt in (C1, A_pt, C2):
        pt.set_vel(N, pt.pos_from(O).dt(N))
    # planar motion about y: only the transverse moment m L^2 / 12 about the centre matters
    link1 = me.RigidBody("link1", C1, B1, s["m1"],
                         (me.inertia(B1, s["m1"] * s["L1"] ** 2 / 12,
                                     s["m1"] * s["L1"] ** 2 / 12, 0), C1))
    link2 = me.RigidBody("link2", C2, B2, s["m2"],
                         (me.inertia(B2, s["m2"] * s["L2"] ** 2 / 12,
                                     s["m2"] * s["L2"] ** 2 / 12, 0), C2))
    link1.potential_energy = -s["m1"] * s["g"] * C1.pos_from(O).dot(N.z)
    link2.potential_energy = -s["m2"] * s["g"] * C2.pos_from(O).dot(N.z)
    lm = me.LagrangesMethod(me.Lagrangian(N, link1, link2), [q1, q2])
    lm.form_lagranges_equations()
    M_l, f_l = lm.mass_matrix, lm.forcing
    tt = me.dynamicsymbols._t
    ours_subs = {d.q1.diff(t): sp.Symbol("u1"), d.q2.diff(t): sp.Symbol("u2")}
    theirs_subs = {q1.diff(tt): sp.Symbol("u1"), q2.diff(tt): sp.Symbol("u2")}
    syms = [s[k] for k in ("m1", "m2", "L1", "L2", "g")]
    ours = sp.lambdify([sp.Symbol("x1"), sp.Symbol("x2"), sp.Symbol("u1"), sp.Symbol("u2")]
                       + syms, [A.subs(ours_subs).subs({d.q1: sp.Symbol("x1"),
                                                        d.q2: sp.Symbol("x2")}),
                                b.subs(ours_subs).subs({d.q1: sp.Symbol("x1"),
                                                        d.q2: sp.Symbol("x2")})])
    theirs = sp.lambdify([sp.Symbol("x1"), sp.Symbol("x2"), sp.Symbol("u1"), sp.Symbol("u2")]
                         + syms, [M_l.subs(theirs_subs).subs({q1: sp.Symbol("x1"),
                                                              q2: sp.Symbol("x2")}),
                                  f_l.subs(theirs_subs).subs({q1: sp.Symbol("x1"),
                                                              q2: sp.Symbol("x2")})])
    rng = np.random.default_rng(3)
    for _ in range(5):
        args = list(rng.uniform(-1.5, 1.5, 2)) + list(rng.uniform(-5, 5, 2)) + [
            rng.uniform(0.5, 2), rng.uniform(0.5, 2), rng.uniform(0.2, 1), rng.uniform(0.2, 1),
            9.8]
        (A_o, b_o), (A_l, b_l) = ours(*args), theirs(*args)
        np.testing.assert_allclose(np.array(A_o, float), np.array(A_l, float), rtol=1e-12)
        np.testing.assert_allclose(np.array(b_o, float).ravel(), np.array(b_l, float).ravel(),
                                   rtol=1e-12, atol=1e-12)


def _energy(y):
    return np.array([sum(gen.double_energy(*s, MODEL.m1, MODEL.m2, MODEL.L1, MODEL.L2, Q10,
                                           Q20, MODEL.g)) for s in np.asarray(y).T])


@pytest.mark.parametrize("method", ["events", "rk4"])
def test_energy_conserved_without_resistance(method):
    free = DoublePendulum(resistance=False)
    r = D.simulate_double(dq10=-1.0, dq20=-1.0, model=free, method=method, step=1e-5)
    # no resistance: the tip swings out of the bed again, which ends the run
    assert r.status == 2
    y = r.sol(np.linspace(0.0, r.t[-1], 501)) if method == "events" else r.y
    E = _energy(y)
    assert np.ptp(E) < 1e-9 * abs(E[0])


def test_rk4_is_fourth_order_on_a_smooth_case():
    """Halving the step divides the error by ~16 (no resistance: a smooth system)."""
    from scipy.integrate import solve_ivp
    p = D.pack(DoublePendulum(resistance=False), Q10, Q20)
    y0 = np.array([Q10, Q20, -3.0, -2.0])
    T = 0.4
    ref = solve_ivp(D.rhs, (0, T), y0, method="DOP853", rtol=1e-13, atol=1e-14,
                    args=(p, 0.0, 0.0)).y[:, -1]
    errors = []
    for n in (40, 80, 160):
        errors.append(np.abs(D.rk4_steps(y0, T / n, n, p) - ref).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders >= 3.7) & (orders <= 4.3)), orders


def test_fused_rk4_step_is_bitwise_the_generic_step():
    """The compiled loop's fused step does the arithmetic of make_rk4_step(rhs_sign) exactly,
    also across sign changes of V_E (from impact through the first sliding phase)."""
    y0 = np.array([Q10, Q20, -1.0, -1.0])
    h = 1e-5
    y = y0.copy()
    for i in range(12000):
        y = D.rk4_step_reference(i * h, y, h, P, 0.0, 0.0)
    np.testing.assert_array_equal(D.rk4_steps(y0, h, 12000, P), y)


@pytest.mark.parametrize("dq", CASES)
def test_rk4_reproduces_the_papers_stopping_times(dq, rk4_results):
    # the paper's printed values (Print[... tend ...] of the double-pendulum section)
    r = rk4_results[dq]
    assert r.status == 0
    assert r.stopping_time == pytest.approx(DOUBLE_STOPPING_TIMES[dq], abs=3e-6)
    # the criterion is met at a step end
    assert r.stopping_time / 1e-6 == pytest.approx(round(r.stopping_time / 1e-6), abs=1e-6)
    assert r.steps == round(r.stopping_time / 1e-6)


@pytest.mark.parametrize("dq", CASES)
def test_rk4_converges_to_events_at_first_order(dq, events_results):
    exact = events_results[dq].stopping_time
    steps = np.array([2e-6, 1e-6, 5e-7, 2.5e-7])
    gaps = np.array([D.simulate_double(dq10=dq, dq20=dq, method="rk4", step=h).stopping_time
                     - exact for h in steps])
    # the fixed step overshoots the exact answer; the gap shrinks like h (sliding mode: the
    # chattering around V_Ez = 0 costs O(h) per unit time, whatever the order of the method)
    assert np.all(gaps > 0)
    slope = np.polyfit(np.log(steps), np.log(gaps), 1)[0]
    assert 0.7 <= slope <= 1.3, (gaps, slope)
    assert gaps[-1] < 4.5e-6


def test_rk4_at_the_smallest_step_is_within_a_microsecond_of_events(events_results):
    dq = -5.0  # the case with the largest gap
    r = D.simulate_double(dq10=dq, dq20=dq, method="rk4", step=5e-8)
    assert 0 < r.stopping_time - events_results[dq].stopping_time < 1.2e-6


@pytest.mark.parametrize("dq", CASES)
def test_events_is_within_tens_of_microseconds_of_the_paper(dq, events_results):
    r = events_results[dq]
    assert r.status == 0
    assert abs(r.stopping_time - DOUBLE_STOPPING_TIMES[dq]) < 3e-5
    assert r.phases[-1].end_reason == "stopping criterion"
    y = r.sol(r.stopping_time)[:, 0]
    assert max(abs(y[2]), abs(y[3])) == pytest.approx(2e-3, rel=1e-8)


@pytest.mark.parametrize("method", ["events", "rk4"])
@pytest.mark.parametrize("dq", CASES)
def test_trajectories_lie_in_the_papers_plot_frames(dq, method, events_results, rk4_results):
    r = (events_results if method == "events" else rk4_results)[dq]
    ex = r.extras
    for key, (name_min, name_max) in {"q1_deg": ("q1_min_deg", "q1_max_deg"),
                                      "q2_deg": ("q2_min_deg", "q2_max_deg"),
                                      "dq1": ("dq1_min", "dq1_max"),
                                      "dq2": ("dq2_min", "dq2_max")}.items():
        low, high = DOUBLE_FRAMES[key]
        assert low <= ex[name_min] <= ex[name_max] <= high, key


def test_extremes_exact_and_independent_of_sampling(events_results, rk4_results):
    for dq in CASES:
        r = events_results[dq]
        y = r.sol(np.linspace(0.0, r.stopping_time, 20001))
        for row, key in enumerate(("dq1", "dq2")):
            assert y[2 + row].min() >= r.extras[f"{key}_min"] - 1e-9
            assert y[2 + row].max() <= r.extras[f"{key}_max"] + 1e-9
            assert y[2 + row].min() == pytest.approx(r.extras[f"{key}_min"], abs=1e-4)
        assert math.degrees(y[0].min()) == pytest.approx(r.extras["q1_min_deg"], abs=1e-4)
        # both methods agree on the summaries to the O(h) accuracy of rk4
        for key, value in r.extras.items():
            if key in rk4_results[dq].extras:
                assert rk4_results[dq].extras[key] == pytest.approx(value, rel=2e-3, abs=2e-3)


@pytest.mark.parametrize("dq", CASES)
def test_events_regimes_hold_V_Ez_within_the_static_bounds(dq, events_results):
    r = events_results[dq]
    names = [ph.regime for ph in r.phases]
    # plunging, the first horizontal reversal, sliding on V_Ez = 0, withdrawal, sliding again
    assert names == ["free", "free", "sliding z", "free", "sliding z"]
    tt = np.linspace(0.0, r.stopping_time, 4001)
    _, F, lower, upper, V = D.force_along(r, t=tt)
    for ph in r.phases:
        inside = (tt > ph.start) & (tt < ph.end)
        for c, mode in enumerate((ph.sgn_x, ph.sgn_z)):
            if mode == 0.0:
                assert np.abs(V[c, inside]).max() < 1e-9
                assert np.all(F[c, inside] >= lower[c, inside])
                assert np.all(F[c, inside] <= upper[c, inside])
            else:
                assert np.all(mode * V[c, inside] > 0)


@pytest.mark.parametrize("impact, exit_reason", [
    ((70.0, 45.0, -2.0, 0.5), "F_z reached -S_p"),    # sliding z left downwards (plunging)
    ((50.0, 30.0, -2.0, -4.6), "F_x reached +S_x"),   # sliding x left towards -x
])
def test_exits_from_sliding_agree_with_rk4(impact, exit_reason):
    """Off the paper's cases a held component also leaves through a static bound; the
    event-driven answer still agrees with fine-step rk4."""
    r = D.simulate_double(*impact, t_max=3.0)
    assert r.status == 0
    assert exit_reason in [ph.end_reason for ph in r.phases]
    rk = D.simulate_double(*impact, t_max=3.0, method="rk4", step=2.5e-7)
    assert rk.stopping_time == pytest.approx(r.stopping_time, abs=2e-6)


def test_until_rest_ends_in_a_permanent_stick():
    r = D.simulate_double(dq10=-5.0, dq20=-5.0, until_rest=True)
    assert r.status == 0 and r.phases[-1].regime == "stick"
    assert r.phases[-1].end_reason == "rest"
    y = r.sol([r.phases[-1].start, 0.9])
    assert np.abs(y[2:]).max() < 1e-9
    assert r.stopping_time < r.phases[-1].start


def test_stop_kinds_and_rest_of_the_papers_cases():
    # the rest chapter's headline: the two faster impacts are held at the paper's stopping
    # time (and stick within a fraction of a millisecond), the slowest is a turning point and
    # the chain swings on until it sticks much later
    kinds, rests = {}, {}
    for dq in (-5.0, -3.0, -1.0):
        r = D.simulate_double(dq10=dq, dq20=dq, until_rest=True, t_max=20.0)
        kinds[dq], rests[dq] = r.extras["stop_kind"], r.extras["rest_time"]
        assert r.extras["final_status"].startswith("at rest")
        assert rests[dq] >= r.stopping_time
        if kinds[dq] == "rest":
            assert rests[dq] - r.stopping_time < 1e-3
    assert kinds == {-5.0: "rest", -3.0: "rest", -1.0: "turning point"}
    assert rests[-1.0] > 1.5


@pytest.mark.parametrize("dq", CASES)
def test_rk4_reports_sign_flips(dq, rk4_results):
    ex = rk4_results[dq].extras
    assert isinstance(ex["sign_flips_x"], int) and isinstance(ex["sign_flips_z"], int)
    assert ex["sign_flips_x"] >= 2 and ex["sign_flips_z"] >= 1


@pytest.mark.parametrize("kwargs, name", [
    (dict(q10_deg=0.0), "q10"),
    (dict(q10_deg=90.0), "q10"),
    (dict(q20_deg=-5.0), "q20"),
    (dict(q20_deg=float("nan")), "q20"),
    (dict(dq10=1e4), "dq10"),
    (dict(dq20=float("inf")), "dq20"),
    (dict(dq10=5.0, dq20=5.0), "dq10, dq20"),
    (dict(method="euler"), "method"),
    (dict(method="rk4", step=0.0), "step"),
    (dict(method="rk4", step=1e-3), "step"),
    (dict(t_max=0.0), "t_max"),
    (dict(t_max=1e3), "t_max"),
    (dict(threshold=0.0), "threshold"),
    (dict(threshold=2.0), "threshold"),
    (dict(record_every=0), "record_every"),
    (dict(max_switches=0), "max_switches"),
    (dict(model="paper"), "model"),
])
def test_invalid_parameters_are_rejected_with_their_name(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        D.simulate_double(**kwargs)


def test_max_switches_gives_status_3():
    r = D.simulate_double(max_switches=2)
    assert r.status == 3 and r.stopping_time is None and len(r.phases) == 2


def test_heun_method_is_bitwise_the_tableau_run_and_prints_the_papers_digits():
    """``method="heun"`` is the compiled loop with Heun's step: its stopping times are those of
    the generic tableau loop of granlib.studies.interpretations to the last bit, and every digit the
    paper prints (Mathematica's six significant digits)."""
    from granlib.reference import PRINTED_DIGITS
    from granlib.studies.interpretations import double_stopping_time_with

    for dq in CASES:
        r = D.simulate_double(75.0, 45.0, dq, dq, method="heun", step=1e-6)
        assert r.status == 0 and r.method == "heun"
        assert r.stopping_time == double_stopping_time_with(
            "Heun / explicit trapezoid (order 2)", dq)
        assert float(f"{r.stopping_time:.{PRINTED_DIGITS}g}") == DOUBLE_STOPPING_TIMES[dq]


def test_heun_is_second_order_on_a_smooth_case():
    """Without resistance the right-hand side is smooth: halving the step quarters the error."""
    model = D.DoublePendulum(resistance=False)
    p = D.pack(model, Q10, Q20)
    y0 = np.array([Q10, Q20, -1.0, -0.5])
    T = 0.004
    ref = D.rk4_steps(y0, T / 4000, 4000, p)
    errors = []
    for n in (40, 80, 160):
        out = D.simulate_double(75.0, 45.0, -1.0, -0.5, model=model, method="heun",
                                step=T / n, t_max=T, threshold=1e-12)
        errors.append(np.abs(out.y[:, -1] - ref).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders >= 1.8) & (orders <= 2.2)), orders


# -- honest statuses at the edges (issue 10 §4) -----------------------------------------------

@pytest.mark.parametrize("method", ["events", "rk4", "heun"])
@pytest.mark.parametrize("t_max", [1e-20, 1e-15])
def test_a_run_too_short_to_move_ends_at_t_max_not_out_of_the_bed(method, t_max):
    r = D.simulate_double(method=method, t_max=t_max)
    assert r.status == 1 and r.phases[-1].end_reason == "t_max" and r.t[-1] == t_max


@pytest.mark.parametrize("method", ["rk4", "heun"])
def test_fixed_step_ends_exactly_at_t_max(method):
    for t_max, step in ((1e-6, 2e-5), (0.01 + 3e-7, 1e-5)):
        r = D.simulate_double(method=method, step=step, t_max=t_max)
        assert r.status == 1 and r.t[-1] == t_max and r.phases[-1].end == t_max
        assert np.all(np.diff(r.t) > 0)


def _withdraw_exponent(value):
    from dataclasses import replace

    from granlib.params import ResistanceCoefficients
    return D.DoublePendulum(coefficients=replace(ResistanceCoefficients(),
                                                 lambda_withdraw=value))


def test_rk4_that_runs_away_is_reported_as_too_coarse_not_as_an_exit():
    # lambda_w = 30 makes the withdrawing bound ~1e17 N: RK4 at 1e-6 s blows up (q1' reaches
    # 1e26 rad/s within a few steps, then the tip "leaves"); the energy check says what it is
    r = D.simulate_double(model=_withdraw_exponent(30.0), method="rk4")
    assert r.status == 5 and "too coarse" in r.message and r.stopping_time is None


@pytest.mark.parametrize("exponent", [20.0, 30.0])
def test_events_with_a_huge_withdrawing_bound_switches_once_and_slides(exponent):
    # the complementarity problem compares each component with its own scale: a bound of
    # 1e11 N on F_z no longer makes every mode look consistent (it looped through ~200
    # zero-length regimes before)
    r = D.simulate_double(model=_withdraw_exponent(exponent))
    assert r.status == 0 and r.extras["switches"] < 10
    assert all(ph.end > ph.start for ph in r.phases)
    assert "sliding z" in [ph.regime for ph in r.phases]


@pytest.mark.parametrize("step", ["abc", -1.0, 1e-3])
def test_events_refuses_a_step_the_fixed_step_methods_would_refuse(step):
    with pytest.raises(D.ParameterError, match="step"):
        D.simulate_double(method="events", step=step)


# -- the joint between the links reaching the bed's surface ------------------------------------

def test_generated_joint_depth_is_the_joint_of_the_derivation():
    # joint A is L2 cos(q2) above the tip: its depth is the tip's minus that
    d = DoublePendulum()
    for q1, q2 in ((1.2, 0.9), (0.3, -0.4), (1.5, 1.4)):
        z_tip = gen.double_kinematics(q1, q2, 0.0, 0.0, d.L1, d.L2, 1.3, 0.8)[0]
        z_joint = gen.double_joint_depth(q1, d.L1, d.L2, 1.3, 0.8)[0]
        assert z_joint == pytest.approx(z_tip - d.L2 * math.cos(q2), abs=1e-15)


@pytest.mark.parametrize("method", ["events", "rk4", "heun"])
def test_a_joint_reaching_the_surface_ends_the_run_with_status_7(method):
    # steep links struck slowly: the tip sinks until joint A reaches the surface at 0.1477 s
    # (the model resists the immersed part of link 2 only, so the run cannot go on)
    r = D.simulate_double(80.0, 70.0, -1.5, 0.5, method=method, step=1e-5)
    exact = D.simulate_double(80.0, 70.0, -1.5, 0.5)
    assert r.status == 7 and r.stopping_time is None
    assert "joint above the tip reached the bed" in r.message
    assert r.phases[-1].end_reason == "joint 1 reached the bed"
    t_joint = exact.phases[-1].end
    p = D.pack(DoublePendulum(), math.radians(80.0), math.radians(70.0))
    assert abs(D._joint_depth(exact.sol(t_joint)[:, 0], p)) < 1e-9
    if method == "events":
        assert r.phases[-1].end == t_joint
    else:  # the first step that ends with the joint at or below the surface
        assert 0.0 <= r.phases[-1].end - t_joint <= 1e-5 * (1 + 1e-9)
    rest = D.simulate_double(80.0, 70.0, -1.5, 0.5, method="events", until_rest=True)
    assert rest.status == 7 and rest.extras["final_status"] == "a joint reached the bed before rest"


def test_the_paper_cases_keep_their_joint_above_the_surface():
    p = D.pack(DoublePendulum(), math.radians(75.0), math.radians(45.0))
    for dq in sorted(DOUBLE_STOPPING_TIMES):
        r = D.simulate_double(75.0, 45.0, dq, dq)
        assert r.status == 0
        depths = [D._joint_depth(r.sol(t)[:, 0], p) for t in np.linspace(0, r.stopping_time, 200)]
        assert max(depths) < -0.1


def test_a_switch_starting_within_the_round_off_of_its_velocity_is_not_ended_at_once():
    # a draw of the uncertainty study (-5 rad/s, the coefficients 0.73-0.90 of the paper's):
    # at 0.058984 s V_Ez = 9e-16 m/s, inside the event function's round-off, and with a
    # tolerance below that noise the root finder returned the regime's start 200 times over
    # (status 3); the run stops, and where a fine RK4 says
    from granlib.params import ResistanceCoefficients

    coefficients = ResistanceCoefficients(
        beta=1291.6524737448058, eta_h=2.179600840676576, eta_v_plunge=7.607910558581352,
        lambda_plunge=1.0639574239775538, eta_v_withdraw=0.3649436268955469,
        lambda_withdraw=1.4576024512574075)
    model = DoublePendulum(coefficients=coefficients)
    r = D.simulate_double(75.0, 45.0, -5.0, -5.0, model)
    assert r.status == 0 and r.extras["switches"] < 10
    assert all(ph.end > ph.start for ph in r.phases[:-1])
    fine = D.simulate_double(75.0, 45.0, -5.0, -5.0, model, method="rk4", step=1e-7)
    assert abs(fine.stopping_time - r.stopping_time) < 2e-6
