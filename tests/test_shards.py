"""The parts of the suite (``pytest --shard K/N``, tests/shards.py): every test in exactly one
part, the same parts in every process, parts about as long as each other, and a bad option
refused in one line."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import shards
from hypothesis import given, settings
from hypothesis import strategies as st

HERE = Path(__file__).resolve().parent

weights = st.dictionaries(st.text("abcdef", min_size=1, max_size=4),
                          st.floats(0.0, 500.0, allow_nan=False), min_size=0, max_size=40)


@given(weights, st.integers(1, 6))
@settings(max_examples=60)
def test_every_file_is_in_exactly_one_part_and_the_parts_are_even(weight, n):
    part = shards.assign(weight, n)
    assert set(part) == set(weight) and set(part.values()) <= set(range(1, n + 1))
    load = [sum(w for f, w in weight.items() if part[f] == k) for k in range(1, n + 1)]
    # longest first: no part exceeds the even share by more than one file's time
    assert max(load) <= sum(load) / n + max(weight.values(), default=0.0) + 1e-9
    # the same parts whatever order the files were found in
    assert shards.assign(dict(reversed(list(weight.items()))), n) == part


def test_a_file_without_a_record_counts_its_tests_at_the_median_time():
    got = shards.weights({"a": 10, "b": 2, "c": 4}, {"a": 5.0, "b": 3.0})
    assert got == {"a": 5.0, "b": 3.0, "c": 4 * 1.5}  # per test: 0.5 and 1.5, median 1.5
    assert shards.weights({"a": 3}, {}) == {"a": pytest.approx(0.3)}


@pytest.mark.parametrize("spec", ["0/3", "4/3", "1", "a/b", "1/0", "1/2/3", ""])
def test_bad_shards_are_refused(spec):
    with pytest.raises(ValueError, match="--shard must be K/N"):
        shards.parse(spec)


def _collected(folder, *args):
    # without the installed plugins (nbval, playwright's ...): seconds of imports each time
    env = dict(os.environ, PYTEST_DISABLE_PLUGIN_AUTOLOAD="1")
    done = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q",
                           "-p", "no:cacheprovider", *args], cwd=folder, capture_output=True,
                          text=True, timeout=120, env=env)
    return done, [line for line in done.stdout.splitlines() if "::" in line]


def test_the_parts_of_a_suite_are_disjoint_and_cover_it(tmp_path):
    # a small suite with this conftest: files of unequal lengths, one with no recorded time
    tests = tmp_path / "tests"
    tests.mkdir()
    for name in ("conftest.py", "shards.py", "hypothesis_profile.py"):
        shutil.copy(HERE / name, tests / name)
    sizes = {"test_a.py": 5, "test_b.py": 1, "test_c.py": 3, "test_d.py": 2, "test_e.py": 4}
    for name, count in sizes.items():
        (tests / name).write_text("".join(f"def test_{i}():\n    pass\n\n\n"
                                          for i in range(count)))
    (tests / "durations.json").write_text(json.dumps({"tests/test_a.py": 9.0,
                                                      "tests/test_b.py": 8.0,
                                                      "tests/test_c.py": 1.0}))
    _, everything = _collected(tmp_path, "tests")
    assert len(everything) == sum(sizes.values())
    parts = [_collected(tmp_path, "tests", "--shard", f"{k}/3")[1] for k in (1, 2, 3)]
    assert sorted(sum(parts, [])) == sorted(everything)
    # whole files, longest first: a 9 s, b 8 s, then e and d at the median 1.8 s per test
    # (7.2 s, 3.6 s), then c 1 s
    files = [{t.split("::")[0][len("tests/test_"):-3] for t in p} for p in parts]
    assert files == [{"a"}, {"b", "c"}, {"e", "d"}]
    done, _ = _collected(tmp_path, "tests", "--shard", "3/2")
    assert done.returncode != 0
    assert "--shard must be K/N with integers 1 <= K <= N (got '3/2')" in done.stderr
