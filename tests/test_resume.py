"""``--resume`` never produces a wrong file (issue 10 §3).

A row is reused only when everything that decides it matches (every input, the method,
``until_rest``, granlib's model version); every row of the earlier file is checked as strictly
as a fresh result, and a file that is not an intact granlib sweep is refused, untouched; a
resumed file is byte-identical to a fresh run.
"""

from __future__ import annotations

import csv
import io

import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from hypothesis_profile import FUNCTION_FIXTURE
from runners import assert_refused_untouched, corrupt_cell

from granlib.cli import main
from granlib.params import ParameterError
from granlib.studies import sweep
from granlib.studies.cases import model_version

# -- the key ----------------------------------------------------------------------------------

SETTINGS = st.fixed_dictionaries({
    "method": st.sampled_from(["events", "euler"]),
    "until_rest": st.booleans(),
    "step": st.sampled_from(["2e-05", "0.0001"]),
    "t_max": st.sampled_from(["2.0", "1.0"]),
    "beta": st.sampled_from(["1569.7", "2000.0"]),
    "rates": st.sets(st.sampled_from([-3.0, -2.0, -1.0]), min_size=1, max_size=3),
})


def _run(settings_, out, resume=False):
    until_rest = settings_["until_rest"] and settings_["method"] == "events"
    axes = {"dq0": sorted(settings_["rates"]), "step": settings_["step"],
            "t_max": settings_["t_max"], "beta": settings_["beta"]}
    return sweep.run_sweep("single", axes, out, method=settings_["method"],
                           until_rest=until_rest, jobs=1, resume=resume)


@settings(FUNCTION_FIXTURE, max_examples=12)  # tmp_path: each example writes its own files
@given(first=SETTINGS, second=SETTINGS)
def test_resume_reuses_exactly_the_rows_whose_whole_key_matches(tmp_path, first, second):
    out, ref = tmp_path / "resumed.csv", tmp_path / "fresh.csv"
    _run(first, out)
    counts = _run(second, out, resume=True)
    _run(second, ref)
    assert out.read_bytes() == ref.read_bytes()          # never a wrong (or reordered) file
    same = all(first[k] == second[k] for k in ("method", "step", "t_max", "beta")) and (
        (first["until_rest"] and first["method"] == "events")
        == (second["until_rest"] and second["method"] == "events"))
    common = len(first["rates"] & second["rates"]) if same else 0
    assert counts["reused"] == common
    assert counts["computed"] == len(second["rates"]) - common


def test_rows_without_until_rest_are_not_reused_with_it_and_vice_versa(tmp_path, swept):
    out = tmp_path / "s.csv"
    sweep.run_sweep("single", {"dq0": "-3,-2"}, out, jobs=1)
    counts = sweep.run_sweep("single", {"dq0": "-3,-2"}, out, jobs=1, resume=True,
                             until_rest=True)
    assert counts["reused"] == 0
    header = next(csv.reader(io.StringIO(out.read_text())))
    assert "rest_time" in header and "final_status" in header and "until_rest" in header
    assert out.read_bytes() == swept("single", {"dq0": "-3,-2"}, until_rest=True)
    counts = sweep.run_sweep("single", {"dq0": "-3,-2"}, out, jobs=1, resume=True)
    assert counts["reused"] == 0 and "rest_time" not in out.read_text()


def test_rows_of_another_model_version_are_recomputed(tmp_path):
    out = tmp_path / "s.csv"
    sweep.run_sweep("single", {"dq0": "-3,-2"}, out, jobs=1)
    text = out.read_text()
    assert text.count(model_version()) == 2
    out.write_text(text.replace(model_version(), "0.0.1+000000000000"))
    counts = sweep.run_sweep("single", {"dq0": "-3,-2"}, out, jobs=1, resume=True)
    assert counts["reused"] == 0 and out.read_text() == text


def test_a_double_until_rest_sweep_resumed_from_a_subset_is_byte_identical(tmp_path, swept):
    out = tmp_path / "s.csv"
    axes = {"dq10": "-4,-2", "dq20": "-3"}
    sweep.run_sweep("double", {"dq10": "-2", "dq20": "-3"}, out, jobs=1, until_rest=True)
    counts = sweep.run_sweep("double", axes, out, jobs=1, until_rest=True, resume=True)
    assert counts["reused"] == 1
    assert out.read_bytes() == swept("double", axes, until_rest=True)


# -- the strict reading of the earlier file ---------------------------------------------------

@pytest.fixture(scope="module")
def earlier(swept):
    return swept("single", {"dq0": "-3,-2"}).decode()


CORRUPTIONS = [
    ("stopping_time", "nan"), ("stopping_time", "Infinity"), ("stopping_time", "-inf"),
    ("stopping_time", "soon"), ("stopping_time", "4.3e-01"), ("q_min_deg", "NaN"),
    ("stopping_time", ""),                       # status 0 without a stopping time
    ("status", "7"), ("status", "zero"), ("message", "fine"), ("steps", "1.5"),
    ("phases", "[{\"start\": NaN}]"), ("phases", "not json"), ("phases", ""),
    ("dq0", "-3"), ("dq0", "nan"),               # an input not written as granlib writes it
    ("method", "banana"), ("until_rest", "maybe"), ("model_version", ""),
]


@pytest.mark.parametrize("column,value", CORRUPTIONS)
def test_a_corrupt_cell_refuses_the_file_untouched(tmp_path, earlier, column, value):
    out = tmp_path / "s.csv"
    assert_refused_untouched(out, corrupt_cell(earlier, column, value),
                             lambda: sweep.run_sweep("single", {"dq0": "-3,-2,-1"}, out, jobs=1,
                                                     resume=True),
                             f"not a granlib single-pendulum sweep file .*row 2.*{column}|"
                             f"{column}")


FOREIGN = {
    "inputs only": "q0,dq0\n30.0,-3.0\n",
    "a foreign CSV": "name,value\nalpha,1\n",
    "header only": None,                         # filled in below from the real header
    "empty": "",
    "no final newline": None,
    "ragged": "a,b\n1,2,3\n",
}


@pytest.mark.parametrize("what", sorted(FOREIGN))
def test_a_file_that_is_not_a_granlib_sweep_is_refused_untouched(tmp_path, earlier, what,
                                                                  capsys):
    content = FOREIGN[what]
    if what == "header only":
        content = earlier.splitlines(keepends=True)[0]
    elif what == "no final newline":
        content = earlier.rstrip("\n")
    out = tmp_path / "s.csv"
    out.write_text(content)
    code = main(["sweep", "single", "--dq0", "-3,-2", "--csv", str(out), "--resume",
                 "--jobs", "1"])
    err = capsys.readouterr().err.splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("granlib: error: "), err
    assert out.read_text() == content


def test_a_non_utf8_file_is_refused_in_one_line(tmp_path, capsys):
    out = tmp_path / "s.csv"
    out.write_bytes(b"q0,dq0\n\xff\xfe,1\n")
    code = main(["sweep", "single", "--dq0", "-3", "--csv", str(out), "--resume"])
    err = capsys.readouterr().err.splitlines()
    assert code == 2 and len(err) == 1 and "not UTF-8" in err[0]
    assert out.read_bytes() == b"q0,dq0\n\xff\xfe,1\n"


def test_a_sweep_of_the_other_model_is_refused(tmp_path, earlier):
    out = tmp_path / "s.csv"
    assert_refused_untouched(out, earlier, lambda: sweep.run_sweep(
        "double", {"dq10": "-3"}, out, jobs=1, resume=True), "sweep of the single pendulum")


# -- nothing edited is ever reused (issue 22 §1) ----------------------------------------------

TINY = {"q0": "20,30", "dq0": "-3,-2"}


@pytest.fixture(scope="module")
def tiny(swept):
    """A sweep written once: 4 rows, until rest (every kind of column)."""
    return swept("single", TINY, until_rest=True)


def _table(data: bytes):
    return list(csv.reader(io.StringIO(data.decode(), newline="")))


def _text(table):
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(table)
    return buf.getvalue().encode()


_CELL_TEXT = st.text(st.characters(blacklist_categories=("Cs",)), max_size=6)


@st.composite
def _edits(draw, table):
    """One to three edits of ``table`` (header included): a cell set to another cell's value,
    a nudged number or any text; two cells swapped (in a row, or in a column between rows);
    a row duplicated with one cell changed; two rows' outputs swapped."""
    table = [list(r) for r in table]
    width, height = len(table[0]), len(table)
    outputs = range(table[0].index("status"), width - 2)
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["set", "swap_in_row", "swap_in_column", "duplicate",
                                   "swap_outputs"]))
        r = draw(st.integers(0, height - 1))  # the header too
        c = draw(st.integers(0, width - 1))
        if op in ("set", "duplicate"):
            old = table[r][c]
            try:
                nudged = repr(float(old) * (1 + draw(st.sampled_from([1e-15, -1e-9, 0.5]))))
            except ValueError:
                nudged = old + "x"
            # mostly a number nudged (a well-formed edit, the kind only the digest can see)
            value = draw(st.one_of(st.just(nudged), st.just(nudged), _CELL_TEXT, st.just(""),
                                   st.sampled_from([cell for row in table for cell in row])))
            if op == "set":
                table[r][c] = value
            else:
                copy = list(table[r])
                copy[c] = value
                table.insert(draw(st.integers(1, len(table))), copy)
                height += 1
        elif op == "swap_in_row":
            c2 = draw(st.integers(0, width - 1))
            table[r][c], table[r][c2] = table[r][c2], table[r][c]
        else:
            r2 = draw(st.integers(0, height - 1))
            cols = [c] if op == "swap_in_column" else outputs
            for k in cols:
                table[r][k], table[r2][k] = table[r2][k], table[r][k]
    return table


@settings(FUNCTION_FIXTURE, max_examples=150)  # tmp_path: each example writes s.csv anew
@given(data=st.data())
def test_an_edited_swapped_or_duplicated_row_is_never_reused(tmp_path, tiny, data):
    original = _table(tiny)
    edited = data.draw(_edits(original))
    bad = _text(edited)
    out = tmp_path / "s.csv"
    out.write_bytes(bad)
    intact = {tuple(r) for r in original[1:]} & {tuple(r) for r in edited[1:]}
    try:
        counts = sweep.run_sweep("single", TINY, out, jobs=1, until_rest=True, resume=True)
    except ParameterError:  # refused (the form is damaged): untouched
        event("refused")
        assert out.read_bytes() == bad
        return
    event(f"resumed, {4 - len(intact)} recomputed")
    assert out.read_bytes() == tiny                 # no edited value reached the new file
    assert counts["reused"] == len(intact)          # and only rows granlib wrote were reused
    assert counts["computed"] == 4 - len(intact)


def test_the_issue_example_recomputes_the_edited_stopping_time(tmp_path, capsys):
    """sweep single --dq0 -5:0:6 --q0 20,30, one stopping time set to 0.5, --resume."""
    out = tmp_path / "s.csv"
    argv = ["sweep", "single", "--dq0", "-5:0:6", "--q0", "20,30", "--csv", str(out),
            "--jobs", "1", "--progress", "none"]
    assert main(argv) == 0
    fresh_bytes = out.read_bytes()
    # sed -i 's/0\.430261743172466/0.5/': the first one of each line, the stopping time
    lines = fresh_bytes.splitlines(keepends=True)
    assert sum(b"0.430261743172466" in ln for ln in lines) == 1
    out.write_bytes(b"".join(ln.replace(b"0.430261743172466", b"0.5", 1) for ln in lines))
    capsys.readouterr()
    assert main([*argv, "--resume"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"wrote {out}: 12 cases (1 computed, 11 reused); 1 row of the earlier file "
                   f"was edited (the row_digest does not match) and was not reused"]
    assert out.read_bytes() == fresh_bytes


def test_an_uncertainty_study_does_not_reuse_an_edited_stopping_time(tmp_path):
    from granlib.studies.uncertainty import run_study

    out = tmp_path / "C.csv"
    first = run_study("single", {"dq0": -1.5}, vary="beta,eta_h", n_base=8, jobs=1, csv=out)
    table = _table(out.read_bytes())
    col = table[0].index("stopping_time")
    row = next(r for r in table[1:] if r[col])
    row[col] = "9.0"
    out.write_bytes(_text(table))
    again = run_study("single", {"dq0": -1.5}, vary="beta,eta_h", n_base=8, jobs=1, csv=out,
                      resume=True)
    assert (again.computed, again.reused, again.resumed["edited"]) == (1, 31, 1)
    assert 9.0 not in again.times and (again.times == first.times).all()


def test_a_file_without_row_digests_is_computed_again(tmp_path, tiny):
    out = tmp_path / "s.csv"
    legacy = [r[:-1] for r in _table(tiny)]      # as a granlib before the digests wrote it
    out.write_bytes(_text(legacy))
    counts = sweep.run_sweep("single", TINY, out, jobs=1, until_rest=True, resume=True)
    assert (counts["reused"], counts["legacy"]) == (0, True)
    assert out.read_bytes() == tiny
