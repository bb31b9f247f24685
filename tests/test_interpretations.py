"""Tests of granlib/studies/interpretations.py: the evidence for the reading of the omitted code."""

import pytest

from granlib import reference
from granlib.models.single import simulate_single
from granlib.studies.interpretations import READINGS, stopping_time_under

GRANLIB = next(iter(READINGS))
CASES = sorted(reference.SINGLE_STOPPING_TIMES.items())


@pytest.mark.parametrize("dq0,paper", CASES)
def test_granlib_reading_is_the_compiled_model(dq0, paper):
    # the lambdified check path and the generated, compiled path solve the same equations
    assert stopping_time_under(GRANLIB, dq0) == pytest.approx(
        simulate_single(30.0, dq0).stopping_time, abs=1e-9)


def test_only_granlibs_reading_reproduces_the_paper():
    # paper, single-pendulum section: the printed stopping times
    for reading in READINGS:
        worst = max(abs(stopping_time_under(reading, dq0) - paper) for dq0, paper in CASES)
        if reading == GRANLIB:
            assert worst < 3e-6
        else:
            assert worst > 5e-5, reading


def test_heun_reproduces_every_printed_digit_of_the_double_pendulum():
    # the interpretations chapter's finding; classical RK4 is within 3e-6 s (test_double.py)
    from granlib.studies.interpretations import double_stopping_time_with

    for dq, paper in reference.DOUBLE_STOPPING_TIMES.items():
        t = double_stopping_time_with("Heun / explicit trapezoid (order 2)", dq)
        assert float(f"{t:.{reference.PRINTED_DIGITS}g}") == paper
        t4 = double_stopping_time_with("classical RK4 (order 4)", dq)
        from granlib.models.double import simulate_double
        assert t4 == simulate_double(75.0, 45.0, dq, dq, method="rk4").stopping_time
