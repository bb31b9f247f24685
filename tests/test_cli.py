"""Tests of granlib/cli.py: the command-line contract."""

import json
import subprocess
import sys

import pytest

from granlib.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_single_json_contract(capsys):
    code, out, _ = run(capsys, "single", "--q0", "30", "--dq0", "-1.5", "--json")
    assert code == 0
    data = json.loads(out)
    for key in ("stopping_time", "method", "phases", "q_min_deg", "dq_min", "z_tip_max",
                "parameters", "status"):
        assert key in data
    assert data["method"] == "events"
    assert [p["regime"] for p in data["phases"]] == ["plunging", "withdrawing"]
    assert data["parameters"]["m"] == 10.0
    assert data["parameters"]["beta"] == 1569.7


def test_single_flags_change_the_model(capsys):
    _, out1, _ = run(capsys, "single", "--json")
    _, out2, _ = run(capsys, "single", "--json", "--beta", "3000", "--m", "5")
    a, b = json.loads(out1), json.loads(out2)
    assert b["parameters"]["m"] == 5.0 and b["parameters"]["beta"] == 3000.0
    assert a["stopping_time"] != b["stopping_time"]


def test_single_json_is_byte_identical_on_rerun(capsys):
    _, out1, _ = run(capsys, "single", "--method", "euler", "--json")
    _, out2, _ = run(capsys, "single", "--method", "euler", "--json")
    assert out1 == out2


def test_human_summary(capsys):
    code, out, _ = run(capsys, "single", "--dq0", "-3")
    assert code == 0 and "stopping time 0.4302" in out and "withdrawing" in out


@pytest.mark.parametrize("argv,needle", [
    (["single", "--dq0", "1"], "dq0 must be <= 0"),
    (["single", "--q0", "0"], "q0 must be in (0, 90)"),
    (["single", "--m", "-2"], "m must be in [1e-06, 1e+06] kg"),
    (["single", "--dc", "nan"], "d_c must be a finite"),
    (["single", "--g", "0"], "g must be in [0.001, 1000]"),
    (["single", "--rho", "inf"], "rho must be a finite"),
    (["single", "--L", "abc"], "argument --L: expected a number"),
    (["single", "--step", "0", "--method", "euler"], "step must be in (0,"),
    (["single", "--t-max", "-1"], "t_max must be"),
    (["single", "--method", "rk9"], "argument --method: invalid choice"),
    (["single", "--eta-h", "-1"], "eta_h must be in [1e-12, 1e+12]"),
    (["single", "--frobnicate"], "unrecognized arguments"),
    ([], "the following arguments are required"),
])
def test_bad_input_one_line_exit_2(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granlib: error:")
    assert needle in lines[0]


def test_module_entry_point_exit_code():
    proc = subprocess.run([sys.executable, "-m", "granlib", "single", "--dq0", "2"],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1


def test_reproduce_prints_the_papers_values_and_the_paper_method_matches_them(capsys):
    from granlib import reference
    from granlib.cli import main

    assert main(["reproduce"]) == 0
    lines = capsys.readouterr().out.splitlines()
    rows = [line.split() for line in lines[3:]]
    printed = {**{("single", k): v for k, v in reference.SINGLE_STOPPING_TIMES.items()},
               **{("double", k): v for k, v in reference.DOUBLE_STOPPING_TIMES.items()}}
    seen = set()
    for model, rate, paper, method, _step, fixed, *_ in rows:
        key = (model, float(rate))
        assert float(paper) == printed[key]
        if method in ("euler", "heun"):
            # the paper's method as granlib runs it prints every one of the paper's digits
            assert f"{float(fixed):.6f}" == f"{printed[key]:.6f}", (model, rate, method)
            seen.add(key)
    assert seen == set(printed)


# -- where a run computes: in this process when short, on a worker when it can last ---------

QUICK = [["single", "--q0", "30", "--dq0", "-3"], ["single", "--method", "euler"], ["double"],
         ["double", "--until-rest"], ["chain", "--n", "3"], ["chain", "--n", "1"]]
LONG = [["double", "--method", "rk4"], ["double", "--method", "heun"],
        ["single", "--method", "euler", "--step", "2e-8"],
        ["single", "--until-rest", "--t-max", "100"], ["chain", "--method", "heun"],
        ["chain", "--until-rest", "--t-max", "50"]]


def _no_worker(func, arg):
    raise AssertionError(f"a short run went to a worker: {arg}")


@pytest.mark.parametrize("argv", QUICK)
def test_a_short_run_computes_in_this_process(capsys, monkeypatch, argv):
    import granlib.cli as cli

    monkeypatch.setattr(cli, "_in_worker", _no_worker)
    code, out, err = run(capsys, *argv, "--json")
    assert code == 0, err
    assert json.loads(out)["status"] in (0, 7)


@pytest.mark.parametrize("argv", LONG)
def test_a_run_that_can_last_goes_to_a_worker(capsys, monkeypatch, argv):
    import granlib.cli as cli

    jobs = []

    def worker(func, arg):  # records the job instead of computing it
        jobs.append(arg)
        raise cli._Failure("not computed in this test")

    monkeypatch.setattr(cli, "_in_worker", worker)
    monkeypatch.setattr(cli, "case_summary", _no_worker)
    code, _, err = run(capsys, *argv, "--json")
    assert code == 1 and "not computed in this test" in err
    assert len(jobs) == 1 and jobs[0][0] == argv[0]


def test_the_prediction_grows_with_the_steps_and_the_until_rest_time_limit():
    from granlib.cli import IN_PROCESS_SECONDS, predicted_seconds

    assert predicted_seconds("single", {"t_max": 2.0, "step": 2e-5}, "euler", False) \
        <= IN_PROCESS_SECONDS < predicted_seconds("single", {"t_max": 2.0, "step": 2e-7},
                                                  "euler", False)
    short = predicted_seconds("double", {"t_max": 1.0}, "events", True)
    assert short <= IN_PROCESS_SECONDS
    assert predicted_seconds("double", {"t_max": 10.0}, "events", True) == 10 * short
    assert predicted_seconds("double", {"t_max": 10.0}, "events", False) == short
    assert predicted_seconds("chain", {"n": 6}, "events", False) <= IN_PROCESS_SECONDS
    assert predicted_seconds("chain", {"n": 2}, "rk4", False) > IN_PROCESS_SECONDS


def test_in_this_process_and_on_a_worker_the_json_is_the_same(capsys, monkeypatch):
    import granlib.cli as cli

    argvs = [["single", "--q0", "30", "--dq0", "-3", "--until-rest"],
             ["double", "--dq10", "-3", "--dq20", "-3"], ["chain", "--n", "3"],
             ["single", "--method", "euler"]]
    here = []
    for argv in argvs:
        code, out, err = run(capsys, *argv, "--json")
        assert code == 0, err
        here.append(out)
    used = []
    real = cli._in_worker
    monkeypatch.setattr(cli, "_in_worker", lambda func, arg: used.append(arg) or real(func, arg))
    monkeypatch.setattr(cli, "IN_PROCESS_SECONDS", -1.0)  # every run on a worker
    for argv, out in zip(argvs, here, strict=True):
        code, there, err = run(capsys, *argv, "--json")
        assert code == 0, err
        assert there == out, argv
    assert len(used) == len(argvs)


def test_a_failure_in_this_process_is_one_line_and_exit_1(capsys, monkeypatch):
    import granlib.cli as cli

    def broken(job):
        raise ValueError("a defect")

    monkeypatch.setattr(cli, "case_summary", broken)
    code, out, err = run(capsys, "single")
    assert code == 1 and out == ""
    assert err.splitlines() == ["granlib: internal error (a defect of granlib, please report "
                                "it): ValueError: a defect"]
