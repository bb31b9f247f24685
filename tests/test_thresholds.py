"""granlib.studies.thresholds.exit_speed: the bracket it returns is the one the runs show."""

from __future__ import annotations

import pytest

from granlib.models.single import simulate_single
from granlib.params import ParameterError
from granlib.studies.thresholds import LEFT_BED, exit_speed


@pytest.mark.parametrize("q0", [20.0, 30.0])
def test_exit_speed_separates_the_outcomes(q0):
    tol = 1e-3
    speed = exit_speed({"q0": q0}, tol=tol)
    assert speed is not None
    assert simulate_single(q0, -(speed + tol)).status == LEFT_BED
    assert simulate_single(q0, -(speed - tol)).status != LEFT_BED


def test_exit_speed_none_when_the_rod_stays():
    # at 45 deg the rod is held before it reaches the vertical up to 5 rad/s (the sweeps)
    assert exit_speed({"q0": 45.0}, fastest=5.0) is None


@pytest.mark.parametrize("kwargs", [dict(fastest=1.0, slowest=2.0), dict(tol=0.0),
                                    dict(tol=2.0), dict(slowest=-1.0),
                                    dict(fastest=float("nan")), dict(slowest=4.0, fastest=5.0)])
def test_exit_speed_bad_input_names_the_parameter(kwargs):
    with pytest.raises(ParameterError) as info:
        exit_speed({"q0": 30.0}, **kwargs)
    assert any(name in str(info.value) for name in ("fastest", "slowest", "tol"))


def test_exit_speed_refuses_a_given_rate():
    with pytest.raises(ParameterError, match="dq0"):
        exit_speed({"q0": 30.0, "dq0": -1.0})
