"""What the test files share: the hypothesis profile, and ``tests/`` on ``sys.path`` for the
helper modules beside the tests (``procs``: processes as /proc shows them).

The profile: examples derived from the test's name (the same ones in every run and on every
machine), no deadline and no too-slow health check (one example is a simulation), and no
shrinking (a failure is reported as generated: shrinking re-runs simulations for minutes).
A test sets its own ``max_examples``.
"""

import sys
from pathlib import Path

from hypothesis import HealthCheck, Phase, settings

sys.path.insert(0, str(Path(__file__).resolve().parent))

settings.register_profile("granlib", deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow],
                          phases=[Phase.explicit, Phase.generate], print_blob=False)
settings.load_profile("granlib")
