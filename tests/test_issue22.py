"""Issue 22: every message true, every failure one line (items 2 to 6; item 1, ``--resume``
and edited rows, is in test_resume.py)."""

from __future__ import annotations

import pytest

from granlib.studies.cases import run_case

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


# -- §4a: Ctrl-C to the process group: one line, whenever it comes ----------------------------

import os  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import textwrap  # noqa: E402

import procs  # noqa: E402
from runners import assert_interrupted_without_file, patched_granlib  # noqa: E402

linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")


@linux
def test_a_worker_ignores_sigint_from_its_first_instruction():
    from granlib.studies.sweep import WorkerPool

    # this process's handler as the test found it (another test of the session may have set
    # its own): the pool must give back exactly that one
    before = signal.getsignal(signal.SIGINT)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with WorkerPool(1) as pool:
            # at once: the new interpreter is still importing site, numpy, numba (a second or
            # more), long before the worker's own code could ignore the signal
            assert procs.ignored_signals(pool._workers[0][0].pid) == {signal.SIGINT}
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
    finally:
        signal.signal(signal.SIGINT, before)


def test_a_sigint_in_the_last_instant_still_gets_its_line(tmp_path):
    # the interpreter's shutdown reset SIGINT to the default action, so a Ctrl-C there killed
    # the process without a word (rc -2); the program now ends by os._exit with the handler
    # still in force: the signal comes at that very call
    done = patched_granlib(tmp_path, """
        import os, signal
        real = os._exit
        def late(code):
            os._exit = real
            os.kill(os.getpid(), signal.SIGINT)
            real(code)
        os._exit = late
    """, ["single"])
    assert_interrupted_without_file(done, signal.SIGINT)
    assert "stopping time 0.430262 s" in done.stdout


def test_a_signal_after_the_file_is_in_place_does_not_deny_it(tmp_path):
    done = patched_granlib(tmp_path, """
        import os, signal
        real = os.replace
        def replace(a, b):
            real(a, b)
            os.kill(os.getpid(), signal.SIGTERM)  # held until the rename is recorded
        os.replace = replace
    """, ["sweep", "single", "--dq0", "-3,-2", "--csv", "out.csv", "--jobs", "1",
          "--progress", "none"])
    assert done.returncode == 143, done.stderr
    assert done.stderr.splitlines() == [f"granlib: interrupted by SIGTERM; "
                                        f"{tmp_path / 'out.csv'} was written, complete"]
    assert (tmp_path / "out.csv").read_text().count("\n") == 3


# -- §4d: a closed pipe, a full disk ----------------------------------------------------------

def test_a_closed_pipe_ends_silently_with_141(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "granlib", "single", "--json"], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # `| true`: the reader is gone before anything is written
    err = proc.stderr.read()
    assert proc.wait(120) == 141 and err == b""


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("argv", [["single"], ["reproduce"]])
def test_a_full_device_is_one_line(tmp_path, argv):
    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "granlib", *argv], cwd=tmp_path,
                              stdout=full, stderr=subprocess.PIPE, text=True, timeout=300)
    assert done.returncode == 1
    assert done.stderr == "granlib: error: cannot write the output: No space left on device\n"


# -- §4b: a range of round-off ----------------------------------------------------------------

@pytest.mark.parametrize("value", [1e-20, 1e-16, 1e-7])
def test_a_range_below_the_solvers_accuracy_is_refused_in_one_line(value, capsys):
    from granlib.cli import main

    assert main(["uq", "single", "--n-base", "8", "--range", repr(value)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [f"granlib: error: range must be a relative range in [1e-06, 0.6] (got "
                   f"{value!r}); below 1e-06 the stopping time's spread is the solver's error"]


def test_a_stopping_time_constant_to_round_off_has_no_indices():
    import numpy as np

    from granlib.studies.uncertainty import IndicesUndefined, run_study

    study = run_study("single", {"dq0": -1.5}, vary="beta,eta_h", n_base=8, jobs=1)
    study.times[:, 0] = 0.43 * (1 + 1e-15 * np.random.default_rng(0).standard_normal(
        study.times.shape[0]))  # what indices of round-off would be computed from
    with pytest.raises(IndicesUndefined, match="does not vary beyond the solver's accuracy"):
        study.sobol()


# -- §4c: the output path, checked before anything is computed --------------------------------

def _sweep(tmp_path, csv, capsys):
    from granlib.cli import main

    code = main(["sweep", "single", "--dq0", "-3,-2", "--csv", str(csv), "--jobs", "1",
                 "--progress", "none"])
    return code, capsys.readouterr().err.splitlines()


def test_a_loop_of_symbolic_links_is_one_line(tmp_path, capsys):
    (tmp_path / "a").symlink_to(tmp_path / "b")
    (tmp_path / "b").symlink_to(tmp_path / "a")
    code, err = _sweep(tmp_path, tmp_path / "a", capsys)
    assert code == 2 and err == [f"granlib: error: csv: {str(tmp_path / 'a')!r} is a loop of "
                                 f"symbolic links"]


def test_a_name_over_255_bytes_is_one_line(tmp_path, capsys):
    code, err = _sweep(tmp_path, tmp_path / ("x" * 300), capsys)
    assert code == 2 and len(err) == 1
    assert err[0].startswith("granlib: error: csv: a file name may have at most 255 bytes")
    assert err[0].endswith("has 300") and os.listdir(tmp_path) == []


@pytest.mark.parametrize("length", [241, 248, 255])
def test_a_long_name_within_the_limit_is_written(tmp_path, capsys, length):
    # the temporary file's name (".NAME.XXXXXXXX.tmp", 14 more) is cut to fit
    code, err = _sweep(tmp_path, tmp_path / ("y" * length), capsys)
    assert code == 0, err
    assert os.listdir(tmp_path) == ["y" * length]


def test_a_dangling_link_names_the_missing_folder(tmp_path, capsys):
    (tmp_path / "link.csv").symlink_to(tmp_path / "nodir" / "x.csv")
    code, err = _sweep(tmp_path, tmp_path / "link.csv", capsys)
    assert code == 2
    assert err == [f"granlib: error: csv: {str(tmp_path / 'link.csv')!r} is a symbolic link to "
                   f"{str(tmp_path / 'nodir' / 'x.csv')!r}, whose folder "
                   f"{str(tmp_path / 'nodir')!r} does not exist"]


# -- §4f: an overflow is no warning -----------------------------------------------------------

def test_an_infinite_static_bound_is_no_warning_and_the_run_ends_with_a_status():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's overflow RuntimeWarning would raise
        summary = run_case("single", {"q0": 60.0, "lambda_withdraw": 1000.0},
                           until_rest=True)[1]
    # (z / d_c) ** 1000 is beyond every float: the sand holds the rod where it stops
    assert summary["status"] == 0 and summary["stop_kind"] == "rest"
    assert summary["final_status"] == "at rest (held by the static resistance)"


@pytest.mark.parametrize("argv", [["--dc", "1e-6"], ["--q0", "60"]])
def test_the_issue_command_prints_no_warning(argv, capfd):
    from granlib.cli import main

    assert main(["single", "--lambda-withdraw", "1000", "--until-rest", *argv]) == 0
    out, err = capfd.readouterr()  # the worker's stderr is the file descriptor's
    assert err == "" and "at the stopping time: None" not in out
    assert "not at rest: " in out or "at rest from" in out


# -- §6: the library --------------------------------------------------------------------------

def test_simulate_chain_is_exported_lazily():
    done = subprocess.run([sys.executable, "-c", (
        "import sys, granlib; assert 'numpy' not in sys.modules; "
        "assert 'simulate_chain' in granlib.__all__ and 'Chain' in granlib.__all__; "
        "from granlib import simulate_chain, Chain; "
        "print(simulate_chain([75.0, 45.0], [-5.0, -5.0], Chain()).status)")],
        capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout == "0\n", done.stderr


def test_a_0d_array_is_a_scalar():
    import numpy as np

    from granlib.models.chain import simulate_chain
    from granlib.models.single import simulate_single

    assert simulate_single(np.array(30.0), np.array(-3.0)).stopping_time == \
        simulate_single(30.0, -3.0).stopping_time
    assert simulate_chain([np.array(75.0), 45.0], np.array([-5.0, -5.0])).status == 0
    assert run_case("single", {"q0": np.array(30.0)})[1]["status"] == 0


@pytest.mark.parametrize("value", [{80.0, 45.0}, frozenset({80.0, 45.0}),
                                   {80.0: 1, 45.0: 2}, {80.0: 1, 45.0: 2}.keys()])
def test_an_unordered_collection_is_refused_in_one_line(value):
    from granlib.models.chain import Chain, simulate_chain
    from granlib.params import ParameterError

    with pytest.raises(ParameterError, match=r"^q0 must be a list of 2 numbers, one per link, "
                                             r"in order from the pivot \(got a \w+, which has "
                                             r"no order\)$"):
        simulate_chain(value, [-5.0, -5.0])
    with pytest.raises(ParameterError, match="which has no order"):
        run_case("chain", {"q0": value})
    with pytest.raises(ParameterError, match="^m must be .*which has no order"):
        Chain(m=value, L=(0.3, 0.5))


# -- §5: messages that are true ---------------------------------------------------------------

def test_a_huge_literal_is_not_called_inf(capsys):
    from granlib.cli import main

    assert main(["single", "--q0", "9" * 400]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == ["granlib: error: argument --q0: 999999999999...999999 (400 characters) is "
                   "beyond the range of floating-point numbers (|x| < 1.8e308)"]


@pytest.mark.parametrize("bad,words", [(["--seed", "99999999999"], "seed must be an integer"),
                                       (["--csv", "/nonexistent-folder/x.csv"],
                                        "csv: folder '/nonexistent-folder' does not exist")])
def test_uq_validates_everything_before_its_estimate(bad, words, capsys):
    from granlib.cli import main

    assert main(["uq", "single", "--n-base", "16384", "--yes", *bad]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith(f"granlib: error: {words}"), err


def test_the_mean_says_over_how_many_draws(capsys):
    from granlib.cli import main

    assert main(["uq", "single", "--q0", "20", "--dq0", "-2", "--vary", "dq0", "--range",
                 "0.6", "--n-base", "8", "--jobs", "1", "--progress", "none"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[2].startswith("  stopping time over the 2 of 16 independent draws that have "
                             "one: mean ")
    assert out[3].startswith("  14 of 16 draws have no stopping time")


def test_the_estimate_of_a_large_study_is_the_calibrated_one():
    from granlib.cli import CONFIRM_SECONDS
    from granlib.studies.sweep import estimate_seconds

    # uq single --n-base 16384: 131 072 runs, measured at 69 s on 2 processes; the old
    # estimate said 21.8 min and demanded --yes
    seconds = estimate_seconds("single", [{}] * 16384 * 8, "events", 2)
    assert 30.0 < seconds < 140.0 and seconds < CONFIRM_SECONDS
    # sweep of 20 000 cases, measured at 10.5 to 26 s; the old estimate said 3.3 min
    assert 5.0 < estimate_seconds("single", [{}] * 20000, "events", 2) < 40.0


@linux
def test_sigint_stays_blocked_through_a_workers_start():
    # multiprocessing's resource tracker, started by the first spawn, unblocks SIGINT and
    # SIGTERM (SIG_UNBLOCK) in the middle of Process.start, while SIGINT is ignored there: a
    # Ctrl-C then was lost and the sweep ran to its end (1 run of 80)
    script = textwrap.dedent("""
        import signal
        from multiprocessing import popen_spawn_posix
        from granlib.studies.sweep import WorkerPool
        masks = []
        real = popen_spawn_posix.Popen._launch
        def launch(self, process_obj):
            real(self, process_obj)
            masks.append(signal.pthread_sigmask(signal.SIG_BLOCK, set()))
        popen_spawn_posix.Popen._launch = launch
        with WorkerPool(2):
            pass
        assert len(masks) == 2 and all(signal.SIGINT in m for m in masks), masks
        assert signal.SIGINT not in signal.pthread_sigmask(signal.SIG_BLOCK, set())
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
