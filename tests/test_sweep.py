"""Tests of granlib/studies/sweep.py: grids, atomic CSV, resume, determinism."""

import csv
import os
import stat

import pytest

from granlib.cli import main
from granlib.models.single import simulate_single
from granlib.params import ParameterError
from granlib.studies import cases, sweep


def test_parse_axis_forms():
    assert sweep.parse_axis("dq0", "-3") == [-3.0]
    assert sweep.parse_axis("dq0", "-3,-1.5") == [-3.0, -1.5]
    assert sweep.parse_axis("dq0", "-3:-1:5") == [-3.0, -2.5, -2.0, -1.5, -1.0]
    assert sweep.parse_axis("dq0", "2:2:1") == [2.0]


@pytest.mark.parametrize("text,match", [
    ("-3:-1:0", "N must be an integer >= 1"),
    ("-3:-1:-2", "N must be an integer >= 1"),
    ("-3:-1:2.5", "N must be an integer >= 1"),
    ("-3:-1", "must be START:STOP:N"),
    ("a:1:3", "START and STOP must be numbers"),
    ("1:2:1", "with N = 1, START and STOP must be equal"),
    ("1,,2", "a comma list"),
    ("nan", "finite"),
])
def test_parse_axis_errors_name_the_parameter(text, match):
    with pytest.raises(ParameterError, match=match) as info:
        sweep.parse_axis("dq0", text)
    assert str(info.value).startswith("dq0")


def test_rows_match_single_runs(tmp_path):
    out = tmp_path / "s.csv"
    counts = sweep.run_sweep("single", {"dq0": "-3:-1:3", "q0": "30"}, out, jobs=2)
    assert counts == {"cases": 3, "computed": 3, "reused": 0, "invalid": 0,
                      "edited": 0, "legacy": False}
    rows = list(csv.DictReader(out.open()))
    assert [float(r["dq0"]) for r in rows] == [-3.0, -2.0, -1.0]
    for r in rows:
        expected = simulate_single(30.0, float(r["dq0"])).stopping_time
        assert float(r["stopping_time"]) == expected  # repr round-trips exactly
        assert r["dc"] == "0.0254" and r["method"] == "events"


def test_same_inputs_give_byte_identical_files(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    sweep.run_sweep("single", {"dq0": "-2:-1:4"}, a, jobs=2)
    sweep.run_sweep("single", {"dq0": "-2:-1:4"}, b, jobs=1)
    assert a.read_bytes() == b.read_bytes()


def test_resume_reuses_complete_rows(tmp_path, swept):
    out = tmp_path / "s.csv"
    sweep.run_sweep("single", {"dq0": "-2:-1:3"}, out, jobs=1)
    first = out.read_bytes()
    counts = sweep.run_sweep("single", {"dq0": "-2:-1:3"}, out, resume=True)
    assert counts["computed"] == 0 and counts["reused"] == 3
    assert out.read_bytes() == first
    counts = sweep.run_sweep("single", {"dq0": "-2:-0.5:4"}, out, resume=True, jobs=1)
    # -2, -1.5, -1 were there
    assert counts == {"cases": 4, "computed": 1, "reused": 3, "invalid": 0,
                      "edited": 0, "legacy": False}
    assert out.read_bytes() == swept("single", {"dq0": "-2:-0.5:4"})


def test_resume_rejects_a_corrupt_file(tmp_path):
    out = tmp_path / "s.csv"
    out.write_text("dq0,q0\n1,2,3\n")
    with pytest.raises(ParameterError, match="not a complete sweep file"):
        sweep.run_sweep("single", {"dq0": "-1"}, out, resume=True)


def test_interrupt_leaves_no_file(tmp_path, monkeypatch):
    out = tmp_path / "s.csv"
    calls = {"n": 0}
    real = sweep.case_summary

    def flaky(job):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return real(job)

    monkeypatch.setattr(sweep, "case_summary", flaky)
    with pytest.raises(KeyboardInterrupt):
        sweep.run_sweep("single", {"dq0": "-3:-1:5"}, out, jobs=1)
    assert os.listdir(tmp_path) == []


def test_interrupt_keeps_an_earlier_file_intact(tmp_path, monkeypatch):
    out = tmp_path / "s.csv"
    sweep.run_sweep("single", {"dq0": "-2"}, out, jobs=1)
    before = out.read_bytes()
    monkeypatch.setattr(sweep, "_atomic_write", lambda *a: (_ for _ in ()).throw(
        KeyboardInterrupt()))
    with pytest.raises(KeyboardInterrupt):
        sweep.run_sweep("single", {"dq0": "-3:-1:3"}, out, jobs=1)
    assert out.read_bytes() == before


def test_invalid_case_in_grid_is_rejected_before_running(tmp_path):
    with pytest.raises(ParameterError, match=r"dq0 must be <= 0.*in the case"):
        sweep.run_sweep("single", {"dq0": "-1:1:3"}, tmp_path / "x.csv")
    assert not (tmp_path / "x.csv").exists()


def test_cli_sweep(tmp_path, capsys):
    out = tmp_path / "cli.csv"
    code = main(["sweep", "single", "--dq0", "-3:-1:3", "--q0", "25,30", "--csv", str(out),
                 "--jobs", "2"])
    assert code == 0
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 6 and {r["q0"] for r in rows} == {"25.0", "30.0"}
    assert "6 cases" in capsys.readouterr().err


@pytest.mark.parametrize("argv,needle", [
    (["sweep", "single", "--dq0", "-3:-1:0", "--csv", "x.csv"], "N must be an integer >= 1"),
    (["sweep", "single", "--dq0", "-3:-1", "--csv", "x.csv"], "must be START:STOP:N"),
    (["sweep", "single", "--dq0", "-1", "--csv", "/nonexistent/x.csv"], "does not exist"),
    (["sweep", "single", "--dq0", "-1"], "--csv"),
])
def test_cli_sweep_errors(tmp_path, capsys, argv, needle, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]
    assert not (tmp_path / "x.csv").exists()


def test_single_sweep_headlines():
    # the sweeps chapter: at q0 = 30 deg the stopping time falls with the impact speed over
    # the whole range in which the rod stops in the bed; faster than about 3.2 rad/s it swings
    # out of the bed; at q0 = 60 deg it is held at rest while still plunging
    rows = sweep.sweep_rows("single", {"q0": "30,60", "dq0": "-5:0:41"}, jobs=2)
    at30 = [(c["dq0"], s) for c, s in rows if c["q0"] == 30.0]
    stops = [s["stopping_time"] for _, s in at30 if s["status"] == 0]
    assert all(a < b for a, b in zip(stops, stops[1:], strict=False))
    left = [v for v, s in at30 if s["status"] == 2]
    assert left and -3.4 < max(left) < -3.0
    at60 = [s for c, s in rows if c["q0"] == 60.0]
    assert all(s["status"] == 0 and s["stop_kind"] == "rest" and len(s["phases"]) == 1
               for s in at60)


# -- invalid combinations and failing cases (issue 9 §2, issue 10 §4) -------------------------

def test_invalid_combinations_become_rows_and_the_valid_cells_are_computed(tmp_path, capsys):
    # the grid, coarser: (dq10, dq20) = (-0.2, 2) moves the tip out of the bed
    out = tmp_path / "map.csv"
    code = main(["sweep", "double", "--dq10", "-8:-0.2:3", "--dq20", "-8:2:3", "--csv",
                 str(out), "--jobs", "2", "--progress", "none"])
    assert code == 0
    err = capsys.readouterr().err
    assert "9 cases (8 computed, 0 reused, 1 invalid (status -1))" in err
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 9
    bad = [r for r in rows if r["status"] == str(sweep.INVALID)]
    assert [(round(float(r["dq10"]), 9), float(r["dq20"])) for r in bad] == [(-0.2, 2.0)]
    assert bad[0]["message"].startswith("invalid input: dq10, dq20 must move the tip")
    assert bad[0]["stopping_time"] == "" and bad[0]["regimes"] == ""
    assert all(r["status"] in {"0", "1", "2"} and r["regimes"] for r in rows if r not in bad)


def test_sweep_rows_lists_invalid_combinations_too():
    rows = sweep.sweep_rows("double", {"dq10": "-8,-0.2", "dq20": "-8,2"}, jobs=1)
    assert [s["status"] for _, s in rows][3] == sweep.INVALID
    assert all(s["status"] in (0, 1, 2) for _, s in rows[:3])


def test_a_value_invalid_in_every_case_is_still_an_error(tmp_path):
    with pytest.raises(ParameterError, match=r"m must be in \[1e-06, 1e\+06\] kg.*in the case"):
        sweep.run_sweep("single", {"m": "0,1", "dq0": "-3,-2"}, tmp_path / "x.csv")
    assert os.listdir(tmp_path) == []


def test_a_map_past_where_the_model_applies_keeps_every_case_when_not_strict():
    # dq0 = 0.5 rad/s lifts the tip out of the bed in every case: refused as a typo unless
    # strict=False (the sweeps chapter), where it is a row of its own with the reason
    axes = {"q0": "20,30", "dq0": "-3,0.5"}
    with pytest.raises(ParameterError, match="dq0 must be <= 0.*in the case"):
        sweep.sweep_rows("single", axes, jobs=1)
    rows = sweep.sweep_rows("single", axes, jobs=1, strict=False)
    assert [c for c, _ in rows] == sweep.grid("single", axes)
    for case, summary in rows:
        if case["dq0"] > 0:
            with pytest.raises(ParameterError) as refused:
                cases.validate_case("single", case)
            assert summary["status"] == sweep.INVALID
            assert summary["message"] == f"invalid input: {refused.value}"
        else:
            full = cases.run_case("single", case)[1]  # a row is the --json summary's columns
            assert summary == {k: full[k] for k in summary} and summary["status"] != sweep.INVALID
    with pytest.raises(ParameterError, match="strict must be"):
        sweep.sweep_rows("single", axes, jobs=1, strict="no")


def test_a_case_that_raises_becomes_one_row_and_the_others_are_kept(tmp_path, monkeypatch):
    real = sweep.case_summary

    def fails_at_minus_two(job):
        if job[1]["dq0"] == -2.0:
            raise ZeroDivisionError("float division by zero")
        return real(job)

    monkeypatch.setattr(sweep, "case_summary", fails_at_minus_two)
    out = tmp_path / "s.csv"
    sweep.run_sweep("single", {"dq0": "-3:-1:3"}, out, jobs=1)
    rows = list(csv.DictReader(out.open()))
    assert [r["status"] for r in rows] == ["0", str(sweep.FAILED), "0"]
    assert "ZeroDivisionError" in rows[1]["message"]


# -- order, progress, work estimate (issue 10 §6) ---------------------------------------------

def test_axes_vary_in_the_order_given(tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert main(["sweep", "single", "--dq0", "-3,-2", "--q0", "25,30", "--csv", str(out),
                 "--jobs", "1", "--progress", "none"]) == 0
    order = [(float(r["dq0"]), float(r["q0"])) for r in csv.DictReader(out.open())]
    assert order == [(-3.0, 25.0), (-3.0, 30.0), (-2.0, 25.0), (-2.0, 30.0)]


def test_progress_lines_when_stderr_is_not_a_terminal(tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert main(["sweep", "single", "--dq0", "-3:-1:4", "--csv", str(out), "--jobs", "1"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[:4] == [f"granlib: {p}% ({n} of 4 cases)" for p, n in
                       ((25, 1), (50, 2), (75, 3), (100, 4))]
    assert main(["sweep", "single", "--dq0", "-3:-1:4", "--csv", str(out), "--jobs", "1",
                 "--progress", "none"]) == 0
    assert len(capsys.readouterr().err.splitlines()) == 1


def test_run_sweep_rejects_a_bad_progress(tmp_path):
    with pytest.raises(ParameterError, match="progress must be"):
        sweep.run_sweep("single", {"dq0": "-3"}, tmp_path / "s.csv", progress="x")
    with pytest.raises(ParameterError, match="progress must be"):
        sweep.sweep_rows("single", {"dq0": "-3"}, progress=2)


def test_a_huge_sweep_needs_yes(tmp_path, capsys):
    out = tmp_path / "s.csv"
    code = main(["sweep", "single", "--method", "euler", "--step", "1e-8", "--t-max", "1",
                 "--dq0", "-3:-1:1000", "--csv", str(out), "--jobs", "2"])
    err = capsys.readouterr().err.splitlines()
    assert code == 2 and len(err) == 1
    assert "estimated at" in err[0] and "--yes" in err[0] and "1000 cases" in err[0]
    assert not out.exists()
    assert sweep.estimate_seconds("single", [{}] * 10, "euler", 1) == pytest.approx(
        cases._START_COST + 10 * (1e5 * cases._STEP_COST["single/euler"] + cases._PARENT_COST))


# -- files (issue 10 §5) ----------------------------------------------------------------------

@pytest.mark.parametrize("umask,mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_a_new_file_honours_the_umask(tmp_path, umask, mode):
    out = tmp_path / "s.csv"
    old = os.umask(umask)
    try:
        sweep.run_sweep("single", {"dq0": "-3"}, out, jobs=1)
    finally:
        os.umask(old)
    assert stat.S_IMODE(out.stat().st_mode) == mode


def test_an_existing_file_keeps_its_mode(tmp_path):
    out = tmp_path / "s.csv"
    out.write_text("old\n")
    out.chmod(0o640)
    sweep.run_sweep("single", {"dq0": "-3"}, out, jobs=1)
    assert stat.S_IMODE(out.stat().st_mode) == 0o640 and out.read_text() != "old\n"


def test_a_symbolic_link_is_written_through(tmp_path):
    target = tmp_path / "data" / "real.csv"
    target.parent.mkdir()
    target.write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    sweep.run_sweep("single", {"dq0": "-3"}, link, jobs=1)
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text().startswith("q0,dq0,")
    assert sorted(os.listdir(target.parent)) == ["real.csv"]


def _null_device(folder):
    """A character device like /dev/null, made in ``folder``: a faulty implementation must
    replace this copy, never the system's /dev/null."""
    node = folder / "null"
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    except (PermissionError, AttributeError, OSError):
        pytest.skip("cannot make a device node here (not root)")
    return node


@pytest.mark.parametrize("make", ["fifo", "device", "link to a device"])
def test_a_target_that_is_not_a_regular_file_is_refused(tmp_path, capsys, make):
    # the `--csv /dev/null` of the issue, on a private copy of the device
    if make == "fifo":
        target = tmp_path / "pipe"
        os.mkfifo(target)
    elif make == "device":
        target = _null_device(tmp_path)
    else:
        target = tmp_path / "null.csv"
        target.symlink_to(_null_device(tmp_path))
    code = main(["sweep", "single", "--dq0", "-3", "--csv", str(target), "--jobs", "1"])
    err = capsys.readouterr().err.splitlines()
    assert code == 2 and len(err) == 1 and "not a regular file" in err[0]
    if make == "fifo":
        assert stat.S_ISFIFO(os.stat(target).st_mode)
    else:
        assert stat.S_ISCHR(os.stat(target).st_mode)


def test_a_worker_that_dies_is_replaced_and_only_its_case_is_lost():
    # a crash inside compiled code kills the worker process: the other cases of its chunk are
    # computed again on a new worker, the one that kills a worker on its own is reported
    with sweep.WorkerPool(1) as pool:
        out = sorted(pool.imap(eval, ["1 + 1", "__import__('os')._exit(3)", "2 * 3"], chunk=3))
        assert [(i, ok) for i, ok, _ in out] == [(0, True), (1, False), (2, True)]
        assert out[0][2] == 2 and out[2][2] == 6
        assert out[1][2][0] == "WorkerDied" and "exit code 3" in out[1][2][1]
        assert sorted(pool.imap(abs, [-1, -2])) == [(0, True, 1), (1, True, 2)]
