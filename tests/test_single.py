"""Tests of granlib/models/single.py: Eq. (5), the two methods, the paper's stopping times."""

import math

import numpy as np
import pytest

from granlib import reference
from granlib.models.single import pack, simulate_single, tip_state
from granlib.params import ParameterError, SinglePendulum

CASES = sorted(reference.SINGLE_STOPPING_TIMES.items())


@pytest.fixture(scope="module")
def exact():
    return {dq0: simulate_single(30.0, dq0, method="events") for dq0, _ in CASES}


@pytest.mark.parametrize("dq0,paper", CASES)
def test_events_reproduces_the_paper(exact, dq0, paper):
    # Paper, single-pendulum section, printed stopping times (six digits).  The exact solution
    # differs from them by up to 3e-6 s (the paper's Euler discretisation, see the next test).
    r = exact[dq0]
    assert r.status == 0
    assert r.stopping_time == pytest.approx(paper, abs=5e-6)


@pytest.mark.parametrize("dq0,paper", CASES)
def test_euler_at_2e_5_reproduces_all_printed_digits(dq0, paper):
    r = simulate_single(30.0, dq0, method="euler", step=2e-5)
    assert r.stopping_time == pytest.approx(paper, abs=1e-6)


def test_faster_impacts_stop_sooner(exact):
    times = [exact[dq0].stopping_time for dq0, _ in CASES]  # dq0 = -3, -1.5, -0.1
    assert times[0] < times[1] < times[2]


@pytest.mark.parametrize("dq0,paper", CASES)
def test_phase_ends_are_zeros_of_V_Ez(exact, dq0, paper):
    r = exact[dq0]
    p = pack(SinglePendulum(), math.radians(30))
    assert [ph.regime for ph in r.phases] == ["plunging", "withdrawing"]
    for ph in r.phases:
        y = r.sol(ph.end)
        assert abs(tip_state(y, p)[3][0]) < 1e-9
        # bracketed: V_Ez has the phase's sign just inside it
        inside = tip_state(r.sol(ph.end - 1e-4), p)[3][0]
        assert np.sign(inside) == ph.sgn_z
    # the first phase ends with the rod vertical, the second with q' = 0
    assert r.sol(r.phases[0].end)[0, 0] == pytest.approx(0.0, abs=1e-9)
    assert r.sol(r.stopping_time)[1, 0] == pytest.approx(0.0, abs=1e-8)


@pytest.mark.parametrize("dq0,paper", CASES)
def test_trajectories_lie_in_the_papers_frames(exact, dq0, paper):
    lo, hi = reference.SINGLE_FRAMES["q_deg"]
    ex = exact[dq0].extras
    assert lo <= ex["q_min_deg"] and ex["q_max_deg"] <= hi
    lo, hi = reference.SINGLE_FRAMES["dq"]
    assert lo <= ex["dq_min"] and ex["dq_max"] <= hi


def test_fastest_case_spans_the_plotted_range(exact):
    # the paper's frames are tight around the -3 rad/s curve: q reaches about -28 deg and
    # q' about -3.6 rad/s
    ex = exact[-3.0].extras
    assert -30 < ex["q_min_deg"] < -25
    assert -3.8 < ex["dq_min"] < -3.4


def test_euler_converges_at_first_order():
    ref = simulate_single(30.0, -1.5, method="events").stopping_time
    steps = [4e-5, 2e-5, 1e-5, 5e-6]
    errs = [abs(simulate_single(30.0, -1.5, method="euler", step=h).stopping_time - ref)
            for h in steps]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 0.8) & (orders < 1.2)), orders


def test_extremes_are_exact_and_sampling_free(exact):
    r = exact[-3.0]
    dense = r.sol(np.linspace(0, r.stopping_time, 20001))
    assert r.extras["dq_min"] <= dense[1].min() + 1e-12
    assert r.extras["dq_min"] == pytest.approx(dense[1].min(), abs=1e-7)


def test_time_limit_without_event_reports_status():
    r = simulate_single(30.0, -3.0, t_max=0.1)
    assert r.status == 1 and r.stopping_time is None
    assert len(r.phases) == 1 and r.phases[0].end == pytest.approx(0.1)
    r = simulate_single(30.0, -3.0, t_max=0.1, method="euler", step=1e-4)
    assert r.status == 1 and r.stopping_time is None


def test_zero_impact_velocity_falls_into_the_bed():
    r = simulate_single(30.0, 0.0)
    assert r.status == 0 and r.stopping_time > 0.5


def test_no_resistance_swings_out_of_the_bed():
    r = simulate_single(30.0, -1.0, model=SinglePendulum(resistance=False))
    # plunging until vertical, then withdrawing: the rod leaves the bed at q = -q0' < -30 deg
    assert r.status == 2
    assert "left the bed" in r.message


@pytest.mark.parametrize("kwargs,match", [
    (dict(q0_deg=0.0), r"q0 must be in \(0, 90\)"),
    (dict(q0_deg=90.0), r"q0 must be in \(0, 90\)"),
    (dict(dq0=0.5), r"dq0 must be <= 0"),
    (dict(dq0=math.nan), r"dq0 must be a finite"),
    (dict(method="rk4"), r"method must be one of"),
    (dict(method="euler", step=0.0), r"step must be in \(0, 0.001\]"),
    (dict(method="euler", step=0.5), r"step must be in \(0, 0.001\]"),
    (dict(t_max=-1.0), r"t_max must be in \(0, 100\]"),
    (dict(dq0="fast"), r"dq0 must be a real number"),
])
def test_bad_input_names_the_parameter(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        simulate_single(**kwargs)


# --- beyond the paper: what happens at and after the stopping time -------------------------

@pytest.mark.parametrize("dq0,paper", CASES)
def test_papers_stops_are_turning_points(exact, dq0, paper):
    # at the paper's stopping time gravity exceeds what the static resistance can hold
    from granlib.models.single import holding_torque_range
    r = exact[dq0]
    assert r.extras["stop_kind"] == "turning point"
    p = pack(SinglePendulum(), math.radians(30))
    torque_g, lo, hi = holding_torque_range(r.sol(r.stopping_time)[:, 0], p)
    assert not lo <= -torque_g <= hi


@pytest.fixture(scope="module")
def to_rest():
    return {dq0: simulate_single(30.0, dq0, until_rest=True, t_max=20.0) for dq0, _ in CASES}


@pytest.mark.parametrize("dq0,paper", CASES)
def test_until_rest_ends_held_by_the_static_resistance(to_rest, dq0, paper):
    from granlib.models.single import holding_torque_range
    r = to_rest[dq0]
    rest = r.extras["rest_time"]
    assert rest is not None and rest > r.stopping_time
    # the paper's stopping time and its phases are unchanged by going on
    assert r.stopping_time == pytest.approx(paper, abs=5e-6)
    y = r.sol(rest)[:, 0]
    assert abs(y[1]) < 1e-8
    p = pack(SinglePendulum(), math.radians(30))
    torque_g, lo, hi = holding_torque_range(y, p)
    assert lo <= -torque_g <= hi
    assert r.extras["rest_q_deg"] == pytest.approx(math.degrees(y[0]))
    # every later swing is smaller: the turning points close in on the rest angle
    turns = [abs(r.sol(ph.end)[0, 0]) for ph in r.phases if ph.end_reason.startswith(("q'",
                                                                                       "V_Ez ="))
             and abs(r.sol(ph.end)[1, 0]) < 1e-8]
    assert all(a >= b - 1e-12 for a, b in zip(turns, turns[1:], strict=False))


def test_until_rest_regime_signs_match_the_motion(to_rest):
    p = pack(SinglePendulum(), math.radians(30))
    for r in to_rest.values():
        for ph in r.phases:
            mid = r.sol(0.5 * (ph.start + ph.end))
            _, _, vx, vz = tip_state(mid, p)
            assert np.sign(vx[0]) == ph.sgn_x and np.sign(vz[0]) == ph.sgn_z


# -- honest statuses at the edges (issue 10 §4) -----------------------------------------------

@pytest.mark.parametrize("method", ["events", "euler"])
@pytest.mark.parametrize("t_max", [1e-20, 1e-15, 1e-9])
def test_a_run_too_short_to_move_ends_at_t_max_not_out_of_the_bed(method, t_max):
    # at impact the tip is on the surface: a run whose state cannot move has not left the bed
    r = simulate_single(30.0, -3.0, method=method, t_max=t_max)
    assert r.status == 1 and r.phases[-1].end_reason == "t_max"
    assert r.t[-1] == t_max and np.all(np.diff(r.t) > 0)


@pytest.mark.parametrize("t_max,step", [(1e-6, 2e-5), (0.3 + 1e-7, 2e-5), (0.01, 3e-4)])
def test_euler_ends_exactly_at_t_max(t_max, step):
    r = simulate_single(30.0, -3.0, method="euler", step=step, t_max=t_max)
    assert r.status == 1 and r.t[-1] == t_max and r.phases[-1].end == t_max
    assert np.all(np.diff(r.t) > 0)  # no time recorded twice


def test_a_coarse_euler_step_that_gains_energy_says_it_is_too_coarse():
    # a horizontal coefficient 4000 times the paper's makes the drag stiff: at h = 1e-3 s the
    # explicit step overshoots q' = 0 and the rod speeds up (gains energy), then "leaves the
    # bed"; the exact solution comes to rest at 0.0197 s
    model = SinglePendulum(coefficients=reference_coefficients(eta_h=1e4))
    exact = simulate_single(30.0, -3.0, model)
    assert exact.status == 0 and exact.extras["stop_kind"] == "rest"
    coarse = simulate_single(30.0, -3.0, model, method="euler", step=1e-3)
    assert coarse.status == 5 and "too coarse" in coarse.message
    fine = simulate_single(30.0, -3.0, model, method="euler", step=1e-6)
    assert fine.status == 0
    assert fine.stopping_time == pytest.approx(exact.stopping_time, abs=1e-5)


def reference_coefficients(**changes):
    from dataclasses import replace

    from granlib.params import ResistanceCoefficients
    return replace(ResistanceCoefficients(), **changes)


@pytest.mark.parametrize("step", ["abc", -1.0, 0.0, float("nan"), 1.0])
def test_events_refuses_a_step_euler_would_refuse(step):
    with pytest.raises(ParameterError, match="step"):
        simulate_single(30.0, -3.0, method="events", step=step)


def test_until_rest_reports_why_there_is_no_rest_when_the_tip_leaves():
    r = simulate_single(20.0, -2.0, until_rest=True)
    assert r.status == 2
    assert r.extras["rest_time"] is None and r.extras["rest_q_deg"] is None
    assert r.extras["final_status"] == "the tip left the bed before rest"
