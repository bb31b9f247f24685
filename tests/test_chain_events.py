"""Tests of the exact event-driven method for chains (granlib/solvers/events.py via
granlib/models/chain.py).

* n = 2 is the double pendulum: the chain's ``events`` gives the double pendulum's stopping
  times within 1e-9 s and the same regimes, on the paper's cases and on a grid of impacts; a
  joint dipping in (which the double pendulum does not check) ends the chain's run with
  status 7, at an instant where the double pendulum's own solution has that joint on the
  surface.
* n = 1 is the single pendulum: its own methods, the same numbers.
* n = 3: ``events`` agrees with the fixed-step RK4 as h -> 0 (the same status, the stopping
  time within the first-order bound of tests/test_scan.py); within every regime a held
  component of V_E stays at zero and its equivalent force within the static bounds; the
  energy never increases while the tip is in the bed (random chains and impacts, n = 3, 4);
  the stop's readings (tip rest, residual energy of the linkage, stop kind) are consistent.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from granlib import reference
from granlib.models.chain import (
    JOINT_IN_BED,
    Chain,
    check_arguments,
    joint_depths,
    regime_terms,
    simulate_chain,
    state_info,
    stop_kind,
    tip_rate,
)
from granlib.models.double import simulate_double
from granlib.models.single import simulate_single
from granlib.params import DoublePendulum, ParameterError, SinglePendulum
from granlib.solvers.events import layout

PAPER_CHAIN = Chain()  # the paper's double pendulum: m = 1, 1 kg, L = 0.3, 0.5 m
THREE = Chain(m=(1.0, 1.0, 1.0), L=(0.3, 0.3, 0.4))
THREE_Q0 = (75.0, 45.0, 30.0)


def _double_grid():
    model = DoublePendulum()
    for q10, q20 in ((75.0, 45.0), (60.0, 30.0), (80.0, 70.0), (45.0, 20.0)):
        for dq10 in (-8.0, -5.0, -2.0, -0.5):
            for dq20 in (-8.0, -4.0, 0.0, 2.0):
                from granlib.models.double import tip_velocity
                if tip_velocity(math.radians(q10), math.radians(q20), dq10, dq20, model.L1,
                                model.L2)[1] > 0.0:
                    yield q10, q20, dq10, dq20


@pytest.mark.parametrize("dq", sorted(reference.DOUBLE_STOPPING_TIMES))
@pytest.mark.parametrize("until_rest", [False, True])
def test_two_links_events_are_the_double_pendulum_on_the_paper_cases(dq, until_rest):
    chain = simulate_chain((75.0, 45.0), (dq, dq), until_rest=until_rest, t_max=2.0)
    double = simulate_double(75.0, 45.0, dq, dq, until_rest=until_rest, t_max=2.0)
    assert chain.status == double.status == 0
    assert abs(chain.stopping_time - double.stopping_time) <= 1e-9
    assert [p.regime for p in chain.phases] == [p.regime for p in double.phases]
    for a, b in zip(chain.phases, double.phases, strict=True):
        assert abs(a.end - b.end) <= 1e-9 and a.end_reason == b.end_reason
    assert chain.extras["stop_kind"] == double.extras["stop_kind"]
    if until_rest:
        a, b = chain.extras["rest_time"], double.extras["rest_time"]
        assert (a is None) == (b is None) and (a is None or abs(a - b) <= 1e-9)
        assert chain.extras["final_status"] == double.extras["final_status"]
        if a is not None:
            # two links: a held tip holds the whole chain, nothing is left to move
            assert chain.extras["tip_held_to_end"] and chain.extras["residual_energy"] < 1e-9


def test_two_links_events_are_the_double_pendulum_over_a_grid_of_impacts():
    # joints included: both models end a run whose joint 1 reaches the surface (status 7) at
    # the same instant, with the joint on the surface there
    same = joints = 0
    for case in _double_grid():
        q10, q20, dq10, dq20 = case
        chain = simulate_chain((q10, q20), (dq10, dq20), t_max=2.0)
        double = simulate_double(q10, q20, dq10, dq20, t_max=2.0)
        assert chain.status == double.status, case
        assert chain.message == double.message, case
        assert [p.regime for p in chain.phases] == [p.regime for p in double.phases], case
        assert [p.end_reason for p in chain.phases] == [p.end_reason for p in double.phases]
        assert abs(chain.phases[-1].end - double.phases[-1].end) <= 1e-9, case
        if chain.status == JOINT_IN_BED:
            joints += 1
            y = double.sol(double.phases[-1].end)[:, 0]
            p = PAPER_CHAIN.pack(np.radians((q10, q20)))
            assert abs(joint_depths(y, p)[0]) < 1e-9, case
            assert double.stopping_time is None
            continue
        same += 1
        if chain.status == 0:
            assert abs(chain.stopping_time - double.stopping_time) <= 1e-9, case
        assert chain.extras["z_tip_max"] == pytest.approx(double.extras["z_tip_max"],
                                                          rel=1e-9, abs=1e-12)
    assert same >= 30 and joints >= 1


@pytest.mark.parametrize("method", ["events", "euler"])
@pytest.mark.parametrize("q0,dq0", [(30.0, -3.0), (30.0, -1.0), (45.0, -4.9), (60.0, -8.0)])
def test_one_link_is_the_single_pendulum(method, q0, dq0):
    chain = Chain(m=(10.0,), L=(0.5,))
    step = 2e-5
    a = simulate_chain((q0,), (dq0,), chain, method=method, step=step, t_max=2.0)
    b = simulate_single(q0, dq0, model=SinglePendulum(), method=method, step=step, t_max=2.0)
    assert a.status == b.status and a.stopping_time == b.stopping_time
    assert a.extras["z_tip_max"] == b.extras["z_tip_max"]
    assert a.extras["stop_kind"] == b.extras.get("stop_kind")


def test_one_link_refuses_the_methods_the_single_pendulum_lacks():
    with pytest.raises(ParameterError, match="method"):
        simulate_chain((30.0,), (-3.0,), Chain(m=(10.0,), L=(0.5,)), method="rk4")


@pytest.mark.parametrize("dq", [-1.0, -3.0, -6.0])
def test_three_links_events_agree_with_rk4_as_the_step_shrinks(dq):
    case = (THREE_Q0, (dq,) * 3)
    exact = simulate_chain(*case, THREE, t_max=1.0)
    h = 1e-6
    fine = simulate_chain(*case, THREE, method="rk4", step=h, t_max=1.0)
    coarse = simulate_chain(*case, THREE, method="rk4", step=2 * h, t_max=1.0)
    assert exact.status == fine.status == coarse.status, (exact.message, fine.message)
    if exact.status == 0:
        bound = 2.0 * abs(coarse.stopping_time - fine.stopping_time) + 20 * h
        assert abs(exact.stopping_time - fine.stopping_time) <= bound


def _held_components_stay_held(result, chain, q0):
    """Along every regime a held component of V_E is zero and its force within bounds."""
    n = chain.n
    p = chain.pack(np.radians(q0))
    lay = layout(n)
    checked = 0
    for ph in result.phases:
        if ph.sgn_x is None or ph.end <= ph.start or ph.end_reason == "rest":
            continue
        held = [c for c, m in enumerate((ph.sgn_x, ph.sgn_z)) if m == 0.0]
        for t in np.linspace(ph.start, ph.end, 41)[1:-1]:
            r = regime_terms(result.sol(t)[:, 0], p, ph.sgn_x, ph.sgn_z)
            for c in held:
                assert abs(r[lay.v + c]) < 1e-7, (ph, t, c)
                lo = -r[lay.s_x] if c == 0 else -r[lay.s_p]
                hi = r[lay.s_x] if c == 0 else r[lay.s_w]
                f = r[lay.force + c]
                assert lo - 1e-6 * (hi - lo) <= f <= hi + 1e-6 * (hi - lo), (ph, t, c)
                checked += 1
    return checked


@pytest.mark.parametrize("dq", [-1.0, -3.0, -6.0])
def test_three_links_held_components_stay_held_and_within_bounds(dq):
    r = simulate_chain(THREE_Q0, (dq,) * 3, THREE, t_max=1.5, until_rest=True)
    assert _held_components_stay_held(r, THREE, THREE_Q0) > 0


def test_three_links_stop_readings_are_consistent():
    # the tip is held first; the paper's criterion fires later, when the linkage above it
    # turns; the linkage keeps the kinetic energy it had when the tip was held
    r = simulate_chain(THREE_Q0, (-3.0,) * 3, THREE, t_max=1.5, until_rest=True)
    ex = r.extras
    assert r.status == 0 and ex["tip_rest_time"] < r.stopping_time
    assert ex["stop_kind"] == "turning point" and ex["tip_held_to_end"]
    p = THREE.pack(np.radians(THREE_Q0))
    last = r.phases[-1]
    assert last.regime == "stick" and last.end == 1.5
    y = r.sol(last.start)[:, 0]
    kinetic = state_info(y, p)[2] - state_info(np.r_[y[:3], 0.0, 0.0, 0.0], p)[2]
    assert ex["residual_energy"] == pytest.approx(kinetic, rel=1e-9)
    assert ex["rest_time"] is None and ex["final_status"].startswith("t_max")
    # with the tip held, the energy of the linkage is conserved (the force does no work)
    e = [state_info(r.sol(t)[:, 0], p)[2] for t in np.linspace(last.start, last.end, 50)]
    assert np.ptp(e) < 1e-7 * abs(e[0])
    # the stop kind at the criterion: the tip held, the linkage not in equilibrium
    assert stop_kind(r.sol(r.stopping_time)[:, 0], p) == "turning point"


def test_three_links_can_fail_to_stop_within_the_time_limit():
    r = simulate_chain(THREE_Q0, (-1.0,) * 3, THREE, t_max=1.0)
    assert r.status == 1 and r.stopping_time is None and r.extras["stop_kind"] is None


def test_a_joint_reaching_the_surface_is_located_exactly():
    q0 = (80.0, 60.0, 45.0)
    r = simulate_chain(q0, (-4.0,) * 3, THREE)
    assert r.status == JOINT_IN_BED and r.extras["joint_in_bed"] == 2
    assert "joint" in r.message and r.phases[-1].end_reason == "joint 2 reached the bed"
    p = THREE.pack(np.radians(q0))
    t_end = r.phases[-1].end
    assert abs(joint_depths(r.sol(t_end)[:, 0], p)[1]) < 1e-10
    assert joint_depths(r.sol(0.9 * t_end)[:, 0], p)[1] < 0.0
    fixed = simulate_chain(q0, (-4.0,) * 3, THREE, method="rk4", step=1e-5)
    assert fixed.status == JOINT_IN_BED and fixed.extras["joint_in_bed"] == 2
    assert abs(fixed.phases[-1].end - t_end) < 2e-5


@st.composite
def _chains(draw):
    n = draw(st.sampled_from([3, 4]))
    m = tuple(draw(st.floats(0.3, 3.0)) for _ in range(n))
    L = tuple(draw(st.floats(0.1, 0.5)) for _ in range(n))
    q0 = tuple(sorted((draw(st.floats(10.0, 80.0)) for _ in range(n)), reverse=True))
    dq0 = tuple(draw(st.floats(-8.0, 1.0)) for _ in range(n))
    return Chain(m=m, L=L), q0, dq0


@settings(max_examples=120)
@given(_chains())
def test_energy_never_increases_while_the_tip_is_in_the_bed(case):
    chain, q0, dq0 = case
    try:
        check_arguments(q0, dq0, chain, "events", 1e-6, 0.6, 2e-3)
    except ParameterError:
        assume(False)
    assume(tip_rate(chain, np.radians(q0), dq0) > 0.0)
    r = simulate_chain(q0, dq0, chain, t_max=0.6, until_rest=True)
    assert r.status in (0, 1, 2, JOINT_IN_BED), r.message
    p = chain.pack(np.radians(q0))
    t = np.linspace(0.0, r.phases[-1].end, 400)
    y = r.sol(t)
    info = np.array([state_info(s, p) for s in y.T])
    inside = info[:, 0] >= 0.0
    e = info[inside, 2]
    scale = abs(state_info(np.r_[np.radians(q0), dq0], p)[2]) + 1.0
    assert np.all(np.diff(e) <= 1e-7 * scale), (q0, dq0, np.diff(e).max())


def test_sensitivity_analysis_works_for_chains():
    from granlib.studies.sensitivity import coefficient_sensitivity

    names = ("beta", "lambda_plunge")
    double = coefficient_sensitivity("double", {"dq10": -3.0, "dq20": -3.0}, names=names)
    chain = coefficient_sensitivity("chain", {"n": 2, "dq0": [-3.0, -3.0]}, names=names)
    for a, b in zip(double, chain, strict=True):
        assert a.name == b.name and a.elasticity == pytest.approx(b.elasticity, rel=1e-6)
    three = coefficient_sensitivity("chain", {"q0": list(THREE_Q0), "dq0": [-3.0] * 3,
                                              "m": [1.0] * 3, "L": [0.3, 0.3, 0.4]},
                                    names=names)
    assert all(s.t_nominal == pytest.approx(0.5429957, abs=1e-6) for s in three)
    assert all(s.elasticity is not None and math.isfinite(s.elasticity) for s in three)
