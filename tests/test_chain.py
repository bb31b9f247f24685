"""Tests of granlib/models/chain.py: the n-link chain's fixed-step methods.

* n = 2 is the paper's double pendulum: the chain's RK4 and Heun give the double pendulum's
  stopping times (the paper's six cases) and states within round-off.
* Without resistance the energy is conserved and RK4 converges at fourth order (n = 3, 4).
* With resistance the mechanical energy never increases while the tip is in the bed (n = 3, 4,
  random chains and impacts).
* Statuses: a joint reaching the surface ends the run with status 7 naming the joint; bad
  input names the parameter.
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
    fixed_step_run,
    joint_depths,
    simulate_chain,
    state_info,
    tip_rate,
)
from granlib.models.double import simulate_double
from granlib.params import ParameterError


@pytest.mark.parametrize("method", ["rk4", "heun"])
@pytest.mark.parametrize("dq", sorted(reference.DOUBLE_STOPPING_TIMES))
def test_two_links_reproduce_the_double_pendulum(method, dq):
    chain = simulate_chain((75.0, 45.0), (dq, dq), method=method)
    double = simulate_double(75.0, 45.0, dq, dq, method=method)
    assert chain.status == double.status == 0
    assert chain.stopping_time == double.stopping_time
    np.testing.assert_allclose(chain.y[:, -1], double.y[:, -1], rtol=0, atol=1e-12)


def _energy(chain, q0_deg, y):
    p = chain.pack(np.radians(q0_deg))
    return np.array([state_info(np.ascontiguousarray(s), p)[2] for s in np.asarray(y).T])


@pytest.mark.parametrize("n", [3, 4])
def test_without_resistance_energy_is_conserved_and_rk4_is_fourth_order(n):
    chain = Chain(m=(1.0,) * n, L=(0.4,) * n, resistance=False)
    q0 = tuple(np.linspace(70.0, 40.0, n))
    dq0 = (-1.0,) * n
    T = 0.02
    ref = simulate_chain(q0, dq0, chain, method="rk4", step=T / 3200, t_max=T, threshold=1e-12)
    e = _energy(chain, q0, ref.y)
    assert np.abs(e - e[0]).max() <= 1e-11 * abs(e[0])
    # steps of up to 1e-3 s (beyond what simulate_chain accepts): the compiled run itself
    run = fixed_step_run
    p = chain.pack(np.radians(q0))
    y0 = np.concatenate([np.radians(q0), dq0])
    T = 0.05
    ref = run(y0, T / 4000, T, p, 1e-12, 4000, 2, np.inf)[3][:, -1]
    errors = [np.abs(run(y0, T / k, T, p, 1e-12, k, 2, np.inf)[3][:, -1] - ref).max()
              for k in (50, 100, 200)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 3.7) & (orders < 4.3)), orders


chains = st.integers(3, 4).flatmap(lambda n: st.tuples(
    st.lists(st.floats(0.3, 3.0), min_size=n, max_size=n),
    st.lists(st.floats(0.15, 0.6), min_size=n, max_size=n),
    st.lists(st.floats(20.0, 85.0), min_size=n, max_size=n),
    st.lists(st.floats(-6.0, 0.0), min_size=n, max_size=n)))


@settings(max_examples=30)
@given(case=chains)
def test_energy_never_increases_while_the_tip_is_in_the_bed(case):
    m, L, q0, dq0 = case
    chain = Chain(m=tuple(m), L=tuple(L))
    assume(tip_rate(chain, np.radians(q0), dq0) > 0.0)
    r = simulate_chain(q0, dq0, chain, method="rk4", step=1e-5, t_max=0.5, record_every=1)
    assert r.status in (0, 1, 2, JOINT_IN_BED)
    e = _energy(chain, q0, r.y)
    scale = np.abs(e).max()
    # Sign[] at every stage: a stage straddling a sign change of V_E can add O(h^2) of energy
    # per step; 1e-6 of the energy scale bounds that over a run
    assert np.diff(e).max() <= 1e-6 * scale


def test_a_joint_reaching_the_surface_ends_the_run_naming_it():
    # a three-link chain struck hard near the horizontal folds at joint 2, which dips in
    chain = Chain(m=(1.0, 1.0, 1.0), L=(0.3, 0.3, 0.4))
    r = simulate_chain((80.0, 60.0, 45.0), (-4.0, -4.0, -4.0), chain, method="rk4", step=1e-5)
    assert r.status == JOINT_IN_BED and r.extras["joint_in_bed"] == 2
    assert "joint" in r.message and r.stopping_time is None
    # at the end the joint is at (or just below) the surface, and it was above before
    p = chain.pack(np.radians((80.0, 60.0, 45.0)))
    depth = [joint_depths(np.ascontiguousarray(s), p)[1] for s in r.y.T]
    assert depth[-1] >= 0.0 and max(depth[:-1]) < 0.0


@pytest.mark.parametrize("kwargs,name", [
    (dict(q0_deg=(75.0,), dq0=(-5.0, -5.0)), "q0"),
    (dict(dq0=(-5.0,)), "dq0"),
    (dict(q0_deg=(75.0, 95.0)), "q0"),
    (dict(dq0=(4.0, 4.0)), "dq0"),
    (dict(method="banana"), "method"),
    (dict(step=1e-3), "step"),
    (dict(t_max=0.0), "t_max"),
])
def test_bad_input_names_the_parameter(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        simulate_chain(**kwargs)


@pytest.mark.parametrize("kwargs,name", [
    (dict(m=(1.0,) * 7, L=(0.1,) * 7), "m"),
    (dict(m=(1.0, 1.0), L=(0.3,)), "L"),
    (dict(m=(1.0, -1.0)), "m\\[1\\]"),
    (dict(m="1,1"), "m"),
])
def test_bad_chains_are_refused(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        Chain(**kwargs)


def test_longer_chains_run_and_report_extremes_per_link():
    for n in (1, 5, 6):
        chain = Chain(m=(6.0 / n,) * n, L=(0.8 / n,) * n)
        q0 = tuple(np.linspace(60.0, 30.0, n)) if n > 1 else (30.0,)
        r = simulate_chain(q0, (-3.0,) * n, chain, method="rk4" if n > 1 else "euler",
                           step=1e-5, t_max=1.0)
        assert r.status in (0, 1, 2, JOINT_IN_BED)
        ex = r.extras
        assert ex["n_links"] == n and len(ex["q_min_deg"]) == n and len(ex["dq_max"]) == n
        assert all(math.isfinite(v) for v in ex["q_min_deg"] + ex["dq_max"])
        assert ex["z_tip_max"] > 0.0
