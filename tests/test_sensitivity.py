"""Tests of granlib/studies/sensitivity.py."""

import pytest

from granlib.params import ParameterError
from granlib.studies.cases import run_case
from granlib.studies.sensitivity import coefficient_sensitivity


@pytest.fixture(scope="module")
def single():
    return {s.name: s for s in coefficient_sensitivity("single", {"dq0": -1.5})}


def test_bars_are_recomputed_cases(single):
    s = single["beta"]
    _, summary = run_case("single", {"dq0": -1.5, "beta": s.value * 0.8})
    assert s.t_low == summary["stopping_time"]


def test_elasticity_agrees_with_a_smaller_step(single):
    fine = {s.name: s for s in coefficient_sensitivity("single", {"dq0": -1.5},
                                                          rel_step=1e-5, names=("eta_h",))}
    assert fine["eta_h"].elasticity == pytest.approx(single["eta_h"].elasticity, rel=1e-3)


def test_more_resistance_stops_sooner(single):
    # a larger drag or horizontal static coefficient brakes harder: negative elasticities
    assert single["beta"].elasticity < 0 and single["eta_h"].elasticity < 0
    # the bars are sorted by length
    swings = [s.swing for s in single.values()]
    assert swings == sorted(swings, reverse=True)


@pytest.mark.parametrize("kwargs,match", [(dict(spread=0.0), "spread"),
                                          (dict(spread=1.5), "spread"),
                                          (dict(names=("gamma",)), "unknown coefficient")])
def test_bad_arguments(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        coefficient_sensitivity("single", **kwargs)


def test_double_pendulum_is_governed_by_the_vertical_coefficients():
    # the sensitivity chapter's headline for the chain: Eq. (4)'s coefficients lead
    sens = coefficient_sensitivity("double", {"dq10": -5.0, "dq20": -5.0})
    top = {s.name for s in sens[:4]}
    assert top == {"eta_v_plunge", "lambda_plunge", "eta_v_withdraw", "lambda_withdraw"}
    assert max(abs(s.elasticity) for s in sens) < 1.0


def test_unknown_model_is_named():
    with pytest.raises(ParameterError, match="kind must be 'single', 'double' or 'chain'"):
        coefficient_sensitivity("triple")


def test_a_bar_end_without_a_stopping_time_is_reported_not_raised():
    # at 3.2 rad/s the rod stays in the bed only just: with 20 % less drag it swings out
    sens = {s.name: s for s in coefficient_sensitivity("single", {"dq0": -3.2},
                                                        names=("beta", "eta_v_withdraw"))}
    beta = sens["beta"]
    assert beta.t_low is None and beta.swing is None
    assert beta.outcomes["low"] == "the tip left the bed before the stopping criterion"
    assert beta.t_high is not None and beta.elasticity is not None
    assert sens["eta_v_withdraw"].outcomes == {}
    # complete bars first
    assert list(sens) == ["eta_v_withdraw", "beta"]


def test_nominal_case_without_a_stopping_time_names_its_status():
    from granlib.studies.sensitivity import NoStoppingTime

    with pytest.raises(NoStoppingTime, match="t_max reached") as info:
        coefficient_sensitivity("single", {"dq0": -3.0, "t_max": 0.1})
    assert info.value.summary["status"] == 1
