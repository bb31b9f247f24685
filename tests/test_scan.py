"""The exact (event-driven) method against the fixed step over grids of impacts, both models.

The paper's six cases cannot show a method that is wrong elsewhere: an events run that misses
a regime switch runs on with the wrong force law and may end a second too late with no error.
Here ``events`` meets the fixed-step method at h = 1e-6 s over grids of impact angles and
rates, and the two must agree on how the run ends (its status) and, when it stops, on the
stopping time within the fixed step's own error bound, estimated from a second run at 2h:

* explicit Euler (single pendulum) is first order, so ``|T(h) - T_exact| ~ |T(2h) - T(h)|``;
  the allowance ``2 |T(2h) - T(h)| + 2 h`` leaves a factor two plus the event interpolation;
* RK4 with ``Sign`` at every stage (double pendulum) is first order too where the exact
  solution slides (its stages chatter across V_Ez = 0) and stops at a step end; its error is
  not monotone between two nearby steps, hence the extra ``20 h`` (measured: up to 3e-5 s at
  h = 1e-6 s over this grid, with ``|T(2h) - T(h)|`` of the same size).

Besides the regular grid, the single pendulum is probed where its motion is most delicate:
just above the impact rate below which a steep impact stops before the vertical.  There the
rod reaches the vertical slowly and turns back within a few milliseconds; a band of rates
about 0.02 rad/s wide per angle (q0 = 40 ... 65 deg) was solved wrongly before the phase ends
were located on the factors q and q' of V_Ez.  The edge is found by bisection with the fixed
step, independently of the method under test.
"""

from __future__ import annotations

import numpy as np
import pytest

from granlib.models.double import simulate_double, tip_velocity
from granlib.models.single import simulate_single
from granlib.params import DoublePendulum

H = 1e-6


def _assert_agree(exact, fine, coarse, allowance, case):
    assert exact.status == fine.status, (case, exact.message, fine.message)
    if exact.status != 0:
        return
    bound = 2.0 * abs(coarse.stopping_time - fine.stopping_time) + allowance
    error = abs(exact.stopping_time - fine.stopping_time)
    assert error <= bound, (case, exact.stopping_time, fine.stopping_time,
                            coarse.stopping_time)


def _single_case(q0, dq0):
    exact = simulate_single(q0, dq0, t_max=3.0)
    fine = simulate_single(q0, dq0, method="euler", step=H, t_max=3.0)
    coarse = simulate_single(q0, dq0, method="euler", step=2 * H, t_max=3.0)
    _assert_agree(exact, fine, coarse, 2 * H, (q0, dq0))
    return exact


@pytest.mark.parametrize("q0", [10.0, 30.0, 45.0, 60.0, 80.0])
def test_single_events_agrees_with_euler_over_a_grid_of_impacts(q0):
    for dq0 in np.linspace(-8.0, -0.1, 12):
        _single_case(q0, float(dq0))


def _passes_vertical(q0, dq0, step=1e-5):
    r = simulate_single(q0, dq0, method="euler", step=step)
    return r.extras["q_min_deg"] < 0.0


def _edge_rate(q0):
    """The impact rate below which (in magnitude) the plunge stops before the vertical."""
    lo, hi = -20.0, -0.01  # lo passes the vertical, hi does not
    assert _passes_vertical(q0, lo) and not _passes_vertical(q0, hi)
    for _ in range(24):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _passes_vertical(q0, mid) else (lo, mid)
    return lo


@pytest.mark.parametrize("q0", [40.0, 45.0, 50.0, 60.0])
def test_single_events_agrees_with_euler_where_the_rod_barely_passes_the_vertical(q0):
    edge = _edge_rate(q0)
    for dq0 in edge - np.array([0.002, 0.006, 0.012, 0.02, 0.03]):
        exact = _single_case(q0, float(dq0))
        # the rod never speeds up against the resistance before the stop
        assert exact.extras["dq_max"] <= 0.0


def test_single_reported_case_q0_45_dq0_minus_4_9():
    # reported in issue 9: the events run went on to 0.7037 s with q' reaching +2.64 rad/s;
    # the fixed step and an independent integration stop at 0.27092 s
    exact = _single_case(45.0, -4.9)
    assert exact.stopping_time == pytest.approx(0.2709180, abs=1e-6)
    assert exact.extras["dq_max"] <= 0.0


DOUBLE_ANGLES = [(75.0, 45.0), (60.0, 30.0), (80.0, 70.0)]


@pytest.mark.parametrize("q10,q20", DOUBLE_ANGLES)
def test_double_events_agrees_with_rk4_over_a_grid_of_impacts(q10, q20):
    model = DoublePendulum()
    ran = 0
    for dq10 in (-8.0, -5.0, -2.0, -0.5):
        for dq20 in (-8.0, -4.0, 0.0, 2.0):
            if tip_velocity(np.radians(q10), np.radians(q20), dq10, dq20, model.L1,
                            model.L2)[1] <= 0.0:
                continue  # this impact moves the tip out of the bed: not a valid case
            exact = simulate_double(q10, q20, dq10, dq20, t_max=2.0)
            fine = simulate_double(q10, q20, dq10, dq20, method="rk4", step=H, t_max=2.0)
            coarse = simulate_double(q10, q20, dq10, dq20, method="rk4", step=2 * H, t_max=2.0)
            _assert_agree(exact, fine, coarse, 20 * H, (q10, q20, dq10, dq20))
            ran += 1
    assert ran >= 10
