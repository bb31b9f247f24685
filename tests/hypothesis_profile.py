"""The hypothesis profile of the test suite (loaded by tests/conftest.py for every test).

Examples derived from the test's name (the same ones in every run and on every machine), no
deadline and no too-slow health check (one example is a simulation), and no shrinking (a
failure is reported as generated: shrinking re-runs simulations for minutes).  A test sets its
own ``max_examples``.

Imported as ``hypothesis_profile`` (``tests/`` is on ``sys.path`` through its conftest.py).
"""

from __future__ import annotations

from hypothesis import HealthCheck, Phase, settings

settings.register_profile("granlib", deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow],
                          phases=[Phase.explicit, Phase.generate], print_blob=False)
settings.load_profile("granlib")

#: The profile for a test that takes a function-scoped fixture (tmp_path, monkeypatch) that
#: is meant to be shared by its examples: ``@settings(FUNCTION_FIXTURE, max_examples=...)``.
#: (A test's own ``suppress_health_check`` replaces the profile's list, too_slow and all.)
FUNCTION_FIXTURE = settings(
    suppress_health_check=[*settings.default.suppress_health_check,
                           HealthCheck.function_scoped_fixture])
