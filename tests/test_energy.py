"""Tests of granlib/studies/energy.py: the work-energy balance and the sign of the dissipation."""

import numpy as np
import pytest

from granlib import reference
from granlib.models.single import simulate_single
from granlib.params import SinglePendulum
from granlib.studies.energy import TERMS, audit_single

CASES = sorted(reference.SINGLE_STOPPING_TIMES)


@pytest.fixture(scope="module", params=CASES)
def audit(request):
    r = simulate_single(30.0, request.param, until_rest=True, t_max=20.0)
    return audit_single(r, 30.0)


def test_work_energy_balance(audit):
    # E(t) - E(0) equals the summed work of the four terms, up to Simpson's quadrature error
    assert audit.balance_error < 1e-7


def test_mechanical_energy_never_increases_in_the_bed(audit):
    dE = np.diff(audit.mechanical)
    assert dE.max() <= 1e-9 * abs(audit.mechanical).max()


def test_every_resistance_term_dissipates(audit):
    scale = max(abs(audit.power[k]).max() for k in TERMS)
    for k in TERMS:
        # at a phase end V_Ez is zero only to round-off (~1e-17 m/s) and may sit on the far side
        # of the frozen sign: allow powers of that size
        assert audit.power[k].max() <= 1e-12 * scale
        assert np.all(np.diff(audit.work[k]) <= 1e-12)


def test_without_resistance_energy_is_conserved():
    model = SinglePendulum(resistance=False)
    r = simulate_single(30.0, -2.0, model=model)
    a = audit_single(r, 30.0, model)
    assert np.ptp(a.mechanical) < 1e-9 * abs(a.mechanical).max()
    assert all(np.all(a.work[k] == 0.0) for k in TERMS)


def test_drag_share_grows_with_impact_speed():
    shares = [audit_single(simulate_single(30.0, dq0), 30.0).shares()["drag_h"] for dq0 in
              CASES]  # dq0 = -3, -1.5, -0.1
    assert shares[0] > shares[1] > shares[2]


@pytest.fixture(scope="module", params=[-5.0, -3.0, -1.0])
def double_audit(request):
    from granlib.models.double import simulate_double
    from granlib.studies.energy import audit_double

    v = request.param
    return v, audit_double(simulate_double(75.0, 45.0, v, v), 75.0, 45.0)


def test_double_work_energy_balance_and_dissipation(double_audit):
    _, a = double_audit
    assert a.balance_error < 1e-7
    assert np.diff(a.mechanical).max() <= 1e-9 * abs(a.mechanical).max()
    scale = max(abs(a.power[k]).max() for k in TERMS)
    for k in TERMS:
        assert a.power[k].max() <= 1e-12 * scale


def test_double_fast_impacts_lose_their_energy_to_the_vertical_resistance():
    # the energy chapter's headline: the vertical terms' share grows with the impact speed
    from granlib.models.double import simulate_double
    from granlib.studies.energy import audit_double

    shares = []
    for v in (-5.0, -3.0, -1.0):
        sh = audit_double(simulate_double(75.0, 45.0, v, v), 75.0, 45.0).shares()
        shares.append(sh["static_v"] + sh["drag_v"])
    assert shares[0] > shares[1] > shares[2]


def test_audit_rejects_a_fixed_step_result():
    from granlib.params import ParameterError

    r = simulate_single(30.0, -1.0, method="euler")
    with pytest.raises(ParameterError, match="result must be an 'events' simulation"):
        audit_single(r, 30.0)
    with pytest.raises(ParameterError, match="n_per_phase must be an integer"):
        audit_single(simulate_single(30.0, -1.0), 30.0, n_per_phase=1)


# -- chains of n links (granlib.studies.energy.audit_chain)
# ----------------------------------------------

def test_chain_audit_of_two_links_is_the_double_pendulums():
    from granlib.models.chain import Chain, simulate_chain
    from granlib.models.double import simulate_double
    from granlib.studies.energy import audit_chain, audit_double

    a = audit_chain(simulate_chain((75.0, 45.0), (-5.0, -5.0), Chain()), (75.0, 45.0), Chain())
    b = audit_double(simulate_double(75.0, 45.0, -5.0, -5.0), 75.0, 45.0)
    assert np.abs(a.kinetic - b.kinetic).max() < 1e-12
    assert np.abs(a.potential - b.potential).max() < 1e-12
    for k in TERMS:
        assert a.work[k][-1] == pytest.approx(b.work[k][-1], abs=1e-12)


@pytest.fixture(scope="module", params=[-6.0, -3.0, -1.0])
def chain_audit(request):
    from granlib.models.chain import Chain, simulate_chain
    from granlib.studies.energy import audit_chain

    chain = Chain(m=(1.0, 1.0, 1.0), L=(0.3, 0.3, 0.4))
    v = request.param
    r = simulate_chain((75.0, 45.0, 30.0), (v, v, v), chain, t_max=1.5)
    return r, audit_chain(r, (75.0, 45.0, 30.0), chain)


def test_chain_work_energy_balance_and_dissipation(chain_audit):
    r, a = chain_audit
    assert a.balance_error < 1e-7
    scale = max(abs(a.power[k]).max() for k in TERMS)
    for k in TERMS:
        assert a.power[k].max() <= 1e-12 * scale
        assert a.work[k][-1] < 0
    # the sand holding the tip (regime "stick") takes no work: the mechanical energy is kept
    for ph in r.phases:
        if ph.regime == "stick":
            inside = (a.t >= ph.start) & (a.t <= ph.end)
            assert np.ptp(a.mechanical[inside]) < 1e-8


def test_chain_audit_of_one_link_is_the_single_pendulums():
    from granlib.models.chain import Chain, simulate_chain
    from granlib.studies.energy import audit_chain

    chain = Chain(m=(1.0,), L=(0.8,))
    a = audit_chain(simulate_chain((30.0,), (-3.0,), chain), (30.0,), chain)
    model = SinglePendulum(m=1.0, L=0.8)
    b = audit_single(simulate_single(30.0, -3.0, model=model), 30.0, model)
    assert np.array_equal(a.mechanical, b.mechanical)
    from granlib.params import ParameterError

    with pytest.raises(ParameterError, match="q0_deg must hold one angle per link: 1"):
        audit_chain(simulate_chain((30.0,), (-3.0,), chain), (30.0, 20.0), chain)
