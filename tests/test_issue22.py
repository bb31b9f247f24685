"""Issue 22: every message true, every failure one line (items 2 to 6; item 1, ``--resume``
and edited rows, is in test_resume.py)."""

from __future__ import annotations

import pytest

from granlib.cases import run_case

# -- §2: a final status that says what ended the run ------------------------------------------

SWITCH_LIMIT = "maximum number of regime switches reached before rest"
# almost no resistance: the stopping criterion is met at 2.65 s and the links then swing
# through 200 regime switches before t_max = 100 s (36.9 s); the rest never comes
LIMP = {"t_max": 100.0, "beta": 1e-12, "eta_h": 1e-12}


@pytest.mark.parametrize("kind,inputs", [("double", {}), ("chain", {"n": 2})])
def test_the_switch_limit_after_the_stopping_time_is_the_final_status(kind, inputs):
    summary = run_case(kind, {**inputs, **LIMP}, until_rest=True)[1]
    assert summary["status"] == 0 and summary["switches"] == 200
    assert summary["rest_time"] is None
    assert summary["regimes"][-1]["end"] < 50.0          # it ended long before t_max
    assert summary["final_status"] == SWITCH_LIMIT


@pytest.mark.parametrize("kind,inputs", [("double", {}), ("chain", {"n": 2})])
def test_t_max_after_the_stopping_time_is_the_final_status(kind, inputs):
    summary = run_case(kind, {**inputs, **LIMP, "t_max": 3.0}, until_rest=True)[1]
    assert summary["stopping_time"] < 3.0 and summary["regimes"][-1]["end"] == 3.0
    assert summary["final_status"] == "t_max reached before rest"
