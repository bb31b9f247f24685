"""What the test files share: the hypothesis profile (tests/hypothesis_profile.py), and
``tests/`` on ``sys.path`` for the helper modules beside the tests (``procs``: processes as
/proc shows them; ``runners``: commands interrupted, sweep files written and corrupted;
``derivations``: the chain's independent mechanics derivation; ``hypothesis_profile``).

Fixtures: ``swept``, sweep files written once for the session (tests/runners.py).
"""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import hypothesis_profile  # noqa: E402, F401  (loads the profile)


@pytest.fixture(scope="session")
def swept(tmp_path_factory):
    """``swept(kind, axes, **options)``: the bytes of a sweep, written once for the session
    (tests/runners.py, ``Swept``)."""
    import runners

    return runners.Swept(tmp_path_factory.mktemp("swept"))


# -- parts of the suite (``--shard K/N``, tests/shards.py) and the record of their times ------

def pytest_addoption(parser):
    group = parser.getgroup("granlib")
    group.addoption("--shard", default=None, metavar="K/N",
                    help="run only the K-th of N parts of the selected tests (whole files, "
                         "balanced by tests/durations.json)")
    group.addoption("--record-durations", default=None, metavar="PATH",
                    help="write the seconds each test file took (setup, call and teardown) "
                         "to PATH as JSON (make durations)")


class _Durations:
    """The plugin of ``--record-durations``: seconds per test file, written at the end."""

    def __init__(self, path):
        self.path, self.seconds = Path(path), {}

    def pytest_runtest_logreport(self, report):
        f = report.nodeid.split("::")[0]
        self.seconds[f] = self.seconds.get(f, 0.0) + report.duration

    def pytest_sessionfinish(self):
        import json

        seconds = {f: round(s, 1) for f, s in sorted(self.seconds.items())}
        tmp = self.path.with_name(self.path.name + ".tmp")
        tmp.write_text(json.dumps(seconds, indent=1) + "\n")
        tmp.replace(self.path)


def pytest_configure(config):
    import shards

    spec = config.getoption("--shard")
    if spec is not None:
        try:
            shards.parse(spec)
        except ValueError as exc:
            raise pytest.UsageError(str(exc)) from None
    path = config.getoption("--record-durations")
    if path is not None:
        config.pluginmanager.register(_Durations(path), "granlib-durations")


@pytest.hookimpl(trylast=True)  # after -m and -k have deselected
def pytest_collection_modifyitems(config, items):
    import shards

    spec = config.getoption("--shard")
    if spec is None:
        return
    k, n = shards.parse(spec)
    counts = {}
    for item in items:
        counts[item.nodeid.split("::")[0]] = counts.get(item.nodeid.split("::")[0], 0) + 1
    part = shards.assign(shards.weights(counts, shards.recorded()), n)
    keep = [it for it in items if part[it.nodeid.split("::")[0]] == k]
    dropped = [it for it in items if part[it.nodeid.split("::")[0]] != k]
    if dropped:
        config.hook.pytest_deselected(items=dropped)
    items[:] = keep
