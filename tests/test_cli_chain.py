"""``python -m granlib chain`` and ``sweep chain`` (issue 11, "Command line").

Most checks run in this process (validation, the flags' mapping, ``run_case``, ``run_sweep``
with one job); a few go through the real command line (an events run computes in its process,
a long fixed-step run on a spawned worker process), and three through real ``python -m
granlib`` processes that receive signals.
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import procs
import pytest
from runners import (
    assert_interrupted,
    assert_refused_untouched,
    corrupt_cell,
    signal_during_final_write,
    start,
    wait_for_workers,
)

from granlib.cli import _chain_inputs, _join_negative_values, build_parser, main
from granlib.params import ParameterError
from granlib.studies import sweep
from granlib.studies.cases import (
    CHAIN_INPUTS,
    CHAIN_LISTS,
    CHAIN_MAX_LINKS,
    METHODS,
    chain_defaults,
    model_version,
    resolve_chain,
    run_case,
    summary_keys,
)

LINUX = sys.platform.startswith("linux")


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


# -- the engine's names, as this module copies them -------------------------------------------

def test_the_copied_constants_are_the_engines():
    from granlib.models import chain
    from granlib.symbolic import codegen

    assert CHAIN_MAX_LINKS == codegen.MAX_LINKS == chain.MAX_LINKS
    assert METHODS["chain"] == chain.ALL_METHODS


# -- the chain command: JSON ------------------------------------------------------------------

EVENTS_KEYS = ["model", "method", "status", "message", "stopping_time", "steps", "regimes",
               "n_links", "q_min_deg", "q_max_deg", "dq_min", "dq_max", "z_tip_max",
               "joint_in_bed", "stop_kind", "switches", "tip_rest_time", "tip_held_to_end",
               "residual_energy", "parameters"]
PARAMETER_KEYS = ["n", "q0", "dq0", "m", "L", "d_c", "rho", "g", "step", "t_max", "threshold",
                  "beta", "eta_h", "eta_v_plunge", "lambda_plunge", "eta_v_withdraw",
                  "lambda_withdraw", "method", "until_rest"]


def _is_number(v):
    return isinstance(v, float)


def test_chain_json_keys_types_and_the_issues_example(capsys):
    code, out, err = run(capsys, "chain", "--n", "3", "--q0", "80,60,45", "--dq0", "-4,-4,-4",
                         "--json")
    assert code == 0, err
    data = json.loads(out)
    assert list(data) == EVENTS_KEYS
    assert list(data["parameters"]) == PARAMETER_KEYS
    assert data["model"] == "chain" and data["method"] == "events"
    assert isinstance(data["status"], int) and isinstance(data["message"], str)
    assert isinstance(data["steps"], int) and isinstance(data["switches"], int)
    assert data["n_links"] == 3
    for key in ("q_min_deg", "q_max_deg", "dq_min", "dq_max"):
        assert len(data[key]) == 3 and all(map(_is_number, data[key])), key
    assert all(lo <= hi for lo, hi in zip(data["q_min_deg"], data["q_max_deg"], strict=True))
    assert data["q_max_deg"][0] >= 80.0 and data["dq_min"][2] <= -4.0
    assert _is_number(data["z_tip_max"]) and data["z_tip_max"] > 0
    assert data["regimes"] and all(
        set(r) == {"start", "end", "regime", "sgn_x", "sgn_z", "end_reason"}
        for r in data["regimes"])
    assert data["regimes"][0]["start"] == 0.0
    # this blow drives joint 2 into the bed: status 7, the joint named, no stopping time
    assert data["status"] == 7 and data["joint_in_bed"] == 2
    assert data["stopping_time"] is None and data["stop_kind"] is None
    assert "joint" in data["regimes"][-1]["end_reason"]
    assert isinstance(data["tip_held_to_end"], bool)
    par = data["parameters"]
    assert par["n"] == 3 and par["q0"] == [80.0, 60.0, 45.0] and par["dq0"] == [-4.0] * 3
    assert par["m"] == pytest.approx([2 / 3] * 3) and par["L"] == pytest.approx([0.8 / 3] * 3)
    assert par["step"] is None and par["method"] == "events" and par["until_rest"] is False


def test_the_summary_is_the_json_and_its_keys_follow_summary_keys():
    _, s = run_case("chain", {"n": 2}, "events", True)
    assert list(s)[:-1] == list(summary_keys("chain", "events", True))
    assert s["stopping_time"] is not None and s["status"] == 0
    # two links: a held tip holds the whole chain, which rests for good
    assert s["stop_kind"] in ("rest", "turning point")
    assert s["tip_held_to_end"] is True and s["residual_energy"] == pytest.approx(0, abs=1e-12)
    assert s["tip_rest_time"] == s["rest_time"] and s["rest_time"] >= s["stopping_time"]
    assert s["final_status"].startswith("at rest")
    json.dumps(s, allow_nan=False)


def test_human_summary_of_a_chain(capsys):
    from granlib.cli import _print_chain_summary

    _, s = run_case("chain", {"q0": (80.0, 60.0, 45.0), "dq0": (-4.0, -4.0, -4.0)})
    _print_chain_summary(s)
    out = capsys.readouterr().out
    assert out.startswith("chain of 3 links, q0 = 80, 60, 45 deg, dq0 = -4, -4, -4 rad/s, "
                          "method events\n")
    assert "a joint above the tip reached the bed" in out
    assert "q1 in [" in out and "q3 in [" in out and "tip depth up to" in out


# -- the defaults and n -----------------------------------------------------------------------

def test_defaults_are_the_papers_double_pendulum_for_two_links_else_equal_links():
    assert chain_defaults(2) == {"q0": (75.0, 45.0), "dq0": (-5.0, -5.0), "m": (1.0, 1.0),
                                 "L": (0.3, 0.5)}
    for n in (1, 3, 4, 5, 6):
        d = chain_defaults(n)
        assert sum(d["m"]) == pytest.approx(2.0) and sum(d["L"]) == pytest.approx(0.8)
        assert len(set(d["m"])) == 1 and len(set(d["L"])) == 1
        assert len(d["q0"]) == n and d["dq0"] == (-5.0,) * n
        assert all(0 < q < 90 for q in d["q0"])
    assert chain_defaults(4)["q0"] == (75.0, 65.0, 55.0, 45.0)



def test_help_states_the_defaults(capsys):
    with pytest.raises(SystemExit) as info:
        main(["chain", "--help"])
    assert info.value.code == 0
    help_ = " ".join(capsys.readouterr().out.split())
    assert "the paper's double pendulum for n = 2 (1, 1 kg; 0.3, 0.5 m)" in help_
    assert "n equal links of total mass 2 kg and total length 0.8 m" in help_
    with pytest.raises(SystemExit):
        main(["sweep", "chain", "--help"])
    help_ = " ".join(capsys.readouterr().out.split())
    assert "--q0-I, --dq0-I, --m-I, --L-I" in help_ and "separated by ';'" in help_


@pytest.mark.parametrize("inputs,n", [
    ({}, 2), ({"q0": (80.0, 60.0, 45.0)}, 3), ({"dq0": (-3.0,)}, 1),
    ({"m": (1.0,) * 4}, 4), ({"L": (0.1,) * 6}, 6), ({"n": 5}, 5), ({"n": 3.0}, 3),
])
def test_n_is_given_or_the_length_of_the_lists_or_two(inputs, n):
    v = resolve_chain(inputs)
    assert v["n"] == n and all(len(v[k]) == n for k in CHAIN_LISTS)


def test_every_flag_reaches_its_parameter():
    values = {"n": "3", "q0": "70,50,40", "dq0": "-3,-2,-1", "m": "1,2,3", "L": "0.2,0.3,0.4",
              "d_c": "0.03", "rho": "2000", "g": "9.81", "step": "2e-5", "t_max": "0.5",
              "threshold": "0.001", "beta": "1500", "eta_h": "2", "eta_v_plunge": "9",
              "lambda_plunge": "1.3", "eta_v_withdraw": "0.4", "lambda_withdraw": "1.6"}
    assert set(values) == {*CHAIN_INPUTS, *CHAIN_LISTS}
    from granlib.studies.cases import flag

    argv = ["chain", "--method", "rk4"]
    for name, text in values.items():
        argv += [flag(name), text]
    args = build_parser().parse_args(_join_negative_values(argv))
    v = resolve_chain(_chain_inputs(args))
    for name, text in values.items():
        expected = [float(x) for x in text.split(",")]
        got = v[name] if name in CHAIN_LISTS else [v[name]]
        assert list(got) == expected, name
    assert args.method == "rk4" and args.until_rest is False and args.json is False
    args = build_parser().parse_args(["chain", "--until-rest", "--json"])
    assert args.until_rest is True and args.json is True and _chain_inputs(args) == {}


def test_every_flag_changes_the_run(capsys):
    # one run with every input off its default: the JSON echoes each, and the result moves
    argv = ["chain", "--json", "--n", "2", "--q0", "70,50", "--dq0", "-4,-3", "--m", "1.2,0.8",
            "--L", "0.35,0.45", "--dc", "0.03", "--rho", "2200", "--g", "9.81", "--t-max",
            "0.9", "--threshold", "0.003", "--beta", "1500", "--eta-h", "2.2",
            "--eta-v-plunge", "9", "--lambda-plunge", "1.3", "--eta-v-withdraw", "0.6",
            "--lambda-withdraw", "1.6", "--step", "5e-5"]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    par = json.loads(out)["parameters"]
    assert par == {"n": 2, "q0": [70.0, 50.0], "dq0": [-4.0, -3.0], "m": [1.2, 0.8],
                   "L": [0.35, 0.45], "d_c": 0.03, "rho": 2200.0, "g": 9.81, "step": None,
                   "t_max": 0.9, "threshold": 0.003, "beta": 1500.0, "eta_h": 2.2,
                   "eta_v_plunge": 9.0, "lambda_plunge": 1.3, "eta_v_withdraw": 0.6,
                   "lambda_withdraw": 1.6, "method": "events", "until_rest": False}
    changed = json.loads(out)["z_tip_max"]
    assert changed != run_case("chain", {"q0": (70.0, 50.0), "dq0": (-4.0, -3.0)})[1]["z_tip_max"]


def test_one_link_is_the_single_pendulum():
    from granlib.models.single import simulate_single

    _, s = run_case("chain", {"q0": (30.0,), "dq0": (-3.0,), "m": (10.0,), "L": (0.5,)})
    assert s["n_links"] == 1 and [r["regime"] for r in s["regimes"]] == ["plunging",
                                                                         "withdrawing"]
    assert s["stopping_time"] == simulate_single(30.0, -3.0).stopping_time
    _, e = run_case("chain", {"n": 1, "step": 2e-5}, "euler")
    assert e["status"] == 0 and e["stopping_time"] is not None


def test_two_links_heun_agree_with_the_double_command_to_the_last_printed_digit(capsys):
    # the defaults of chain --n 2 are the paper's double pendulum, those of double
    argv = ["--method", "heun", "--step", "1e-5", "--json"]
    code_c, out_c, err_c = run(capsys, "chain", "--n", "2", *argv)
    code_d, out_d, err_d = run(capsys, "double", *argv)
    assert code_c == code_d == 0, (err_c, err_d)
    chain_, double = json.loads(out_c), json.loads(out_d)
    assert chain_["status"] == double["status"] == 0
    # every digit the human summary prints ("stopping time 0.389870 s") and every bit
    assert f"{chain_['stopping_time']:.6f}" == f"{double['stopping_time']:.6f}" == "0.389870"
    assert chain_["stopping_time"] == double["stopping_time"]
    assert chain_["steps"] == double["steps"]
    assert chain_["z_tip_max"] == pytest.approx(double["z_tip_max"], rel=1e-9)
    # a fixed-step run's keys: no event-driven stop keys (a chain's fixed-step compilation
    # costs seconds, so the one run checks them too)
    assert list(chain_)[:-1] == list(summary_keys("chain", "heun", False))
    assert "switches" not in chain_ and "tip_rest_time" not in chain_
    assert chain_["stop_kind"] is None and chain_["joint_in_bed"] is None
    assert chain_["parameters"]["step"] == 1e-5 and chain_["parameters"]["method"] == "heun"
    assert chain_["regimes"] == [{"start": 0.0, "end": chain_["stopping_time"],
                                  "regime": "fixed step", "sgn_x": None, "sgn_z": None,
                                  "end_reason": "stopping criterion"}]


# -- bad input: one line naming the parameter and its range, exit 2 ---------------------------

BAD = [
    (["--q0", ""], "argument --q0: expected a comma list of 1 to 6 numbers"),
    (["--dq0", ""], "argument --dq0: expected a comma list of 1 to 6 numbers"),
    (["--q0", "80,,45"], "argument --q0: expected a comma list"),
    (["--m", "1,abc"], "argument --m: expected a comma list of 1 to 6 numbers"),
    (["--L", "0.3;0.5"], "argument --L: expected a comma list"),
    (["--q0", "nan,45"], "q0_1 must be a finite number"),
    (["--q0", "75,inf"], "q0_2 must be a finite number"),
    (["--dq0", "-inf,-5"], "dq0_1 must be a finite number"),
    (["--dq0", "-5,-nan"], "dq0_2 must be a finite number"),
    (["--m", "1e400,1"], "m_1 must be a finite number"),
    (["--L", "0.3,1e400"], "L_2 must be a finite number"),
    (["--q0", "1,2,3,4,5,6,7"], "q0 must be a list of 1 to 6 numbers, one per link"),
    (["--n", "3", "--q0", "80,60"], "q0 must hold one value per link, n = 3 (got 2"),
    (["--n", "2", "--dq0", "-4,-4,-4"], "dq0 must hold one value per link, n = 2 (got 3"),
    (["--q0", "80,60,45", "--m", "1,1"], "m must hold one value per link, n = 3 (got 2"),
    (["--n", "3", "--L", "0.3,0.5"], "L must hold one value per link, n = 3"),
    (["--n", "0"], "n must be an integer in [1, 6]"),
    (["--n", "7"], "n must be an integer in [1, 6]"),
    (["--n", "-1"], "n must be an integer in [1, 6]"),
    (["--n", "2.5"], "n must be an integer in [1, 6]"),
    (["--n", "nan"], "n must be an integer in [1, 6]"),
    (["--n", "1e400"], "argument --n: 1e400 is beyond the range of floating-point numbers"),
    (["--n", "two"], "argument --n: expected a number"),
    (["--L", "0.3,-0.5"], "L_2 must be in [0.0001, 100] m"),
    (["--L", "0,0.5"], "L_1 must be in [0.0001, 100] m"),
    (["--m", "-1,1"], "m_1 must be in [1e-06, 1e+06] kg"),
    (["--q0", "90,45"], "q0_1 must be in (0, 90) degrees"),
    (["--q0", "75,0"], "q0_2 must be in (0, 90) degrees"),
    (["--dq0", "-2000,-5"], "dq0_1 must be in [-1000, 1000] rad/s"),
    (["--dq0", "5,5"], "dq0 must move the tip into the bed (initial dz_tip/dt > 0)"),
    (["--n", "3", "--dq0", "4,4,4"], "dq0 must move the tip into the bed"),
    (["--dq0", "0,0"], "dq0 must move the tip into the bed"),
    (["--dc", "nan"], "d_c must be a finite number"),
    (["--rho", "0"], "rho must be in [0.001, 100000] kg/m^3"),
    (["--g", "-9.8"], "g must be in [0.001, 1000] m/s^2"),
    (["--beta", "-1"], "beta must be in [1e-12, 1e+12]"),
    (["--eta-h", "inf"], "eta_h must be a finite"),
    (["--lambda-withdraw", "1e9"], "lambda_withdraw must be in [1e-12, 1000]"),
    (["--t-max", "-1"], "t_max must be in (0, 100]"),
    (["--threshold", "2"], "threshold must be in (0, 1]"),
    (["--step", "0", "--method", "rk4"], "step must be in (0,"),
    (["--step", "1e-3", "--method", "heun"], "step must be in (0, 0.0001]"),
    (["--step", "1e-12", "--method", "euler"], "step must be in [1e-08, 0.0001] s"),
    (["--n", "1", "--method", "heun"], "method must be one of ('events', 'euler') for one link"),
    (["--n", "1", "--method", "rk4"], "for one link, the single pendulum's methods"),
    (["--until-rest", "--method", "rk4"], "until_rest needs method 'events'"),
    (["--method", "rk9"], "argument --method: invalid choice"),
    (["--q0-2", "50"], "unrecognized arguments"),
    (["--frobnicate"], "unrecognized arguments"),
    # the distributed law's flags
    (["--law", "rft", "--method", "events"], "method must be one of ('euler', 'heun', 'rk4') "
                                             "for the distributed law"),
    (["--law", "rft", "--until-rest"], "until_rest is the event-driven method's"),
    (["--law", "rft", "--method", "rk4", "--until-rest"], "until_rest is the event-driven"),
    (["--zeta", "2"], "zeta is a parameter of the distributed law: give --law rft"),
    (["--calibration", "plunge"], "calibration is a parameter of the distributed law"),
    (["--law", "rft", "--zeta", "0"], "zeta must be in [1e-06, 1e+06]"),
    (["--law", "rft", "--zeta", "inf"], "zeta must be a finite number"),
    (["--law", "rft", "--rft-lambda", "-1"], "rft_lambda must be in [0, 1000]"),
    (["--law", "rft", "--rft-lambda", "nan"], "rft_lambda must be a finite number"),
    (["--law", "rft", "--rft-nodes", "0"], "rft_nodes must be an integer in [1, 64]"),
    (["--law", "rft", "--rft-nodes", "65"], "rft_nodes must be an integer in [1, 64]"),
    (["--law", "rft", "--rft-nodes", "2.5"], "rft_nodes must be an integer in [1, 64]"),
    (["--law", "rft", "--calibration-depth", "0"], "calibration_depth must be in [0.0001, 10]"),
    (["--law", "rft", "--calibration", "both"], "argument --calibration: invalid choice"),
    (["--law", "dem"], "argument --law: invalid choice"),
    (["--law", "rft", "--dq0", "5,5"], "dq0 must move the tip into the bed"),
]


@pytest.mark.parametrize("argv,needle", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_one_line_exit_2(capsys, argv, needle):
    code, out, err = run(capsys, "chain", *argv)
    assert code == 2, err
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granlib: error:"), err
    assert needle in lines[0], lines[0]
    assert "Traceback" not in err


def test_the_module_entry_point_exits_2_without_a_traceback():
    proc = subprocess.run([sys.executable, "-m", "granlib", "chain", "--q0", "80,60,45",
                           "--n", "7"], capture_output=True, text=True, check=False,
                          timeout=120)
    assert proc.returncode == 2
    assert proc.stderr == "granlib: error: n must be an integer in [1, 6] (got 7.0)\n"


@pytest.mark.parametrize("inputs,needle", [
    ({"q0_3": 50.0}, "q0_3 sets link 3, but the chain has n = 2 links"),
    ({"n": 2, "L_6": 0.1}, "L_6 sets link 6"),
    ({"q0": "80,60"}, "q0 must be a list of 1 to 6 numbers"),
    ({"q0": ()}, "q0 must be a list of 1 to 6 numbers"),
    ({"m": (1.0, True)}, "m_2 must be a real number"),
    ({"n": True}, "n must be an integer in [1, 6]"),
    ({"nn": 2}, "unknown parameter 'nn' for the chain"),
    ({"q10": 75.0}, "unknown parameter 'q10' for the chain"),
    ({"method": "rk4"}, "method is an argument of its own"),
])
def test_bad_python_inputs_name_the_parameter(inputs, needle):
    with pytest.raises(ParameterError, match=re.escape(needle)):
        run_case("chain", inputs)


# -- sweep chain ------------------------------------------------------------------------------

CHAIN_INPUT_COLUMNS = (["n"] + [f"{name}-{i}" for name in ("q0", "dq0", "m", "L")
                                for i in range(1, 7)]
                       + ["dc", "rho", "g", "step", "t-max", "threshold", "beta", "eta-h",
                          "eta-v-plunge", "lambda-plunge", "eta-v-withdraw",
                          "lambda-withdraw"])
EVENTS_OUTPUT_COLUMNS = ["status", "message", "stopping_time", "steps", "regimes", "n_links",
                         "q_min_deg", "q_max_deg", "dq_min", "dq_max", "z_tip_max",
                         "joint_in_bed", "stop_kind", "switches", "tip_rest_time",
                         "tip_held_to_end", "residual_energy"]


def _rows(path):
    return list(csv.DictReader(io.StringIO(Path(path).read_text())))


def test_cli_sweep_chain_columns_and_rows(tmp_path, capsys):
    out = tmp_path / "c.csv"
    code, _, err = run(capsys, "sweep", "chain", "--q0", "75,45;70,40", "--dq0-2", "-5,-4",
                       "--csv", str(out), "--jobs", "1", "--progress", "none")
    assert code == 0, err
    assert err.strip().splitlines() == [f"wrote {out}: 4 cases (4 computed, 0 reused)"]
    header = next(csv.reader(io.StringIO(out.read_text())))
    assert header == (CHAIN_INPUT_COLUMNS + ["method", "until_rest"] + EVENTS_OUTPUT_COLUMNS
                      + ["model_version", "row_digest"])
    rows = _rows(out)
    assert [(r["q0-1"], r["q0-2"], r["dq0-1"], r["dq0-2"]) for r in rows] == [
        ("75.0", "45.0", "-5.0", "-5.0"), ("75.0", "45.0", "-5.0", "-4.0"),
        ("70.0", "40.0", "-5.0", "-5.0"), ("70.0", "40.0", "-5.0", "-4.0")]
    for r in rows:
        assert r["n"] == "2" and r["q0-3"] == "" and r["L-6"] == "" and r["m-1"] == "1.0"
        assert r["model_version"] == model_version() and r["until_rest"] == "false"
        expected = run_case("chain", {"q0": (float(r["q0-1"]), float(r["q0-2"])),
                                      "dq0": (-5.0, float(r["dq0-2"]))})[1]
        assert float(r["stopping_time"]) == expected["stopping_time"]
        assert json.loads(r["q_min_deg"]) == expected["q_min_deg"]
        assert json.loads(r["regimes"]) == expected["regimes"]
        assert r["tip_held_to_end"] in ("true", "false") and r["joint_in_bed"] == ""


def test_sweep_axes_over_n_entries_and_scalars():
    rows = sweep.sweep_rows("chain", {"n": "2,3", "L_1": "0.2:0.3:2", "beta": "1500"}, jobs=1)
    assert [(c["n"], c["L_1"]) for c, _ in rows] == [(2.0, 0.2), (2.0, 0.3), (3.0, 0.2),
                                                      (3.0, 0.3)]
    for case, s in rows:
        assert s["status"] >= 0 and s["n_links"] == int(case["n"])
    assert sweep.grid("chain", {"dq0": "-4,-4;-2,-2", "m": [1.0, 2.0]}) == [
        {"dq0": (-4.0, -4.0), "m": (1.0, 2.0)}, {"dq0": (-2.0, -2.0), "m": (1.0, 2.0)}]
    assert sweep.grid("chain", {"q0": [[80, 45], [70, 40]]}) == [{"q0": (80.0, 45.0)},
                                                                 {"q0": (70.0, 40.0)}]


def test_invalid_combinations_are_rows_and_failures_are_rows(tmp_path, monkeypatch):
    out = tmp_path / "c.csv"
    counts = sweep.run_sweep("chain", {"q0": "75,45;80,60,45", "n": "2,3"}, out, jobs=1)
    assert counts == {"cases": 4, "computed": 2, "reused": 0, "invalid": 2,
                      "edited": 0, "legacy": False}
    rows = _rows(out)
    assert [r["status"] for r in rows] == ["0", "-1", "-1", "7"]
    bad = [r for r in rows if r["status"] == "-1"]
    assert [r["message"] for r in bad] == [
        "invalid input: q0 must hold one value per link, n = 3 (got 2: 75, 45)",
        "invalid input: q0 must hold one value per link, n = 2 (got 3: 80, 60, 45)"]
    assert all(r["stopping_time"] == "" and r["regimes"] == "" for r in bad)
    # a case whose computation raises is a failed row; the others are kept
    real = sweep.case_summary

    def flaky(job):
        if job[1].get("dq0_1") == -4.0:
            raise RuntimeError("boom")
        return real(job)

    monkeypatch.setattr(sweep, "case_summary", flaky)
    sweep.run_sweep("chain", {"dq0_1": "-5,-4"}, out, jobs=1)
    rows = _rows(out)
    assert [r["status"] for r in rows] == ["0", "-2"]
    assert rows[1]["message"] == "the computation failed: RuntimeError: boom"


@pytest.mark.parametrize("axes,needle", [
    ({"n": "2,7"}, r"n must be an integer in \[1, 6\] \(got 7.0\) \(in the case n=7\)"),
    ({"q0_3": "50"}, r"q0_3 sets link 3.*\(in the case q0-3=50\)"),
    ({"q0": "80,60,45;75,45", "dq0": "-4,-4,-4"}, r"dq0 must hold one value per link, n = 2"),
    ({"q0": ";"}, "q0 must be a comma list of 1 to 6 numbers, one per link, or several"),
    ({"q0": "80,x"}, "q0 must be a comma list"),
    ({"q0": "nan,45"}, "q0 must hold finite numbers"),
    ({"dq0_2": "-8:-1:0"}, "dq0_2: N must be an integer >= 1"),
    ({"dq0_2": "-inf"}, "dq0_2 must hold finite numbers"),
    ({"L_7": "0.1"}, "unknown parameter 'L_7' for the chain"),
    ({"dq0": "5,5;-5,-5"}, "dq0 must move the tip into the bed"),
])
def test_a_value_invalid_in_every_case_stops_the_sweep(tmp_path, axes, needle):
    with pytest.raises(ParameterError, match=needle):
        sweep.run_sweep("chain", axes, tmp_path / "c.csv", jobs=1)
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("argv,needle", [
    (["--q0-2", "95"], "q0_2 must be in (0, 90) degrees"),
    (["--n", "0"], "n must be an integer in [1, 6]"),
    (["--dq0", "-4,-4;"], "dq0 must be a comma list"),
    (["--method", "heun", "--n", "1"], "for one link"),
    (["--method", "rk4", "--step", "1e-6", "--n", "2:6:5", "--t-max", "100", "--beta",
      "1000:2000:100"], "add --yes to run it"),
])
def test_cli_sweep_chain_errors(tmp_path, capsys, argv, needle):
    code, out, err = run(capsys, "sweep", "chain", *argv, "--csv", str(tmp_path / "c.csv"))
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granlib: error:") and needle in lines[0]
    assert os.listdir(tmp_path) == []


def test_progress_lines(tmp_path, capsys):
    sweep.run_sweep("chain", {"dq0_1": "-5,-4"}, tmp_path / "c.csv", jobs=1, progress="lines")
    assert capsys.readouterr().err.splitlines() == ["granlib: 50% (1 of 2 cases)",
                                                    "granlib: 100% (2 of 2 cases)"]


def test_the_estimate_grows_with_n_and_the_steps():
    # an events case costs about the same for n = 2 ... 6 (measured: 5 to 7 ms); one link is
    # the single pendulum's
    one = sweep.estimate_seconds("chain", [{"n": 1.0}], "events", 1)
    few = sweep.estimate_seconds("chain", [{"n": 2.0}], "events", 1)
    many = sweep.estimate_seconds("chain", [{"n": 6.0}], "events", 1)
    assert 0 < one < few <= many
    fixed = sweep.estimate_seconds("chain", [{"n": 3.0, "step": 1e-8, "t_max": 1.0}], "rk4", 1)
    assert fixed > 10.0


# -- resume -----------------------------------------------------------------------------------

def test_resume_reuses_rows_whose_whole_key_matches_and_is_byte_identical(tmp_path, swept):
    out = tmp_path / "c.csv"
    sweep.run_sweep("chain", {"dq0_2": "-5,-4"}, out, jobs=1)
    axes = {"dq0_2": "-5,-4,-3"}
    counts = sweep.run_sweep("chain", axes, out, jobs=1, resume=True)
    assert counts == {"cases": 3, "computed": 1, "reused": 2, "invalid": 0,
                      "edited": 0, "legacy": False}
    fresh = swept("chain", axes)
    assert out.read_bytes() == fresh
    # the key is the inputs made whole: the same case spelt another way is reused
    counts = sweep.run_sweep("chain", {"n": "2", "dq0": "-5,-5;-5,-4;-5,-3"}, out, jobs=1,
                             resume=True)
    assert counts["reused"] == 3 and out.read_bytes() == fresh
    # ... but another until_rest, method or model version is not
    assert sweep.run_sweep("chain", axes, out, jobs=1, resume=True,
                           until_rest=True)["reused"] == 0
    assert "rest_time" in out.read_text()
    sweep.run_sweep("chain", axes, out, jobs=1)
    out.write_text(out.read_text().replace(model_version(), "0.0.1+000000000000"))
    assert sweep.run_sweep("chain", axes, out, jobs=1, resume=True)["reused"] == 0
    assert out.read_bytes() == fresh


@pytest.fixture(scope="module")
def earlier(swept):
    return swept("chain", {"q0": "75,45;80,60,45", "n": "2,3"}).decode()


@pytest.mark.parametrize("column,value", [
    ("n", "2.5"), ("n", "7"), ("n", ""), ("q0-1", "nan"), ("q0-2", ""), ("q0-4", "1.0"),
    ("L-1", "0.30"), ("dc", ""), ("q_min_deg", "[NaN, 1.0]"), ("q_min_deg", "[1, 2]"),
    ("q_min_deg", "not json"), ("dq_max", "[]"), ("tip_held_to_end", "maybe"),
    ("joint_in_bed", "two"), ("n_links", "2.0"), ("regimes", ""), ("message", "fine"),
    ("status", "8"), ("stopping_time", "soon"), ("switches", "x"), ("model_version", ""),
])
def test_a_corrupt_chain_row_refuses_the_file_untouched(tmp_path, earlier, column, value):
    out = tmp_path / "c.csv"
    assert_refused_untouched(out, corrupt_cell(earlier, column, value),
                             lambda: sweep.run_sweep("chain", {"n": "2"}, out, jobs=1,
                                                     resume=True),
                             f"not a granlib chain sweep file .*row 2.*{column}")


def test_sweeps_of_other_models_are_refused_both_ways(tmp_path, earlier):
    out = tmp_path / "c.csv"
    assert_refused_untouched(out, earlier, lambda: sweep.run_sweep(
        "double", {"dq10": "-3"}, out, jobs=1, resume=True), "it is a sweep of the chain")
    double = ",".join(sweep.columns("double", "events", False)) + "\n"  # its header is enough
    assert_refused_untouched(out, double, lambda: sweep.run_sweep(
        "chain", {"n": "2"}, out, jobs=1, resume=True), "it is a sweep of the double pendulum")


# -- signals and an interrupted sweep, on real processes --------------------------------------

@pytest.mark.skipif(not LINUX, reason="reads /proc to find the worker processes")
@pytest.mark.parametrize("argv,sig", [
    (["chain", "--method", "rk4", "--step", "2e-8", "--t-max", "1"], signal.SIGINT),
    (["sweep", "chain", "--method", "heun", "--step", "2e-8", "--t-max", "1", "--dq0-1",
      "-5,-4", "--csv", "out.csv", "--jobs", "1"], signal.SIGTERM),
])
def test_a_signal_inside_the_compiled_loop_stops_at_once(tmp_path, argv, sig):
    proc = start(argv, tmp_path)
    workers = wait_for_workers(proc, timeout=60, poll=0.2)
    assert workers, "no worker process started"
    time.sleep(1.5)  # the worker imports, then enters the loop (2e7 steps: many seconds)
    assert proc.poll() is None, "the run ended before the signal"
    sent = time.monotonic()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=10)
    assert_interrupted(proc, sig, err, time.monotonic() - sent)
    assert os.listdir(tmp_path) == []
    assert procs.wait_gone(workers, 2.0) == [], "a worker outlived the command"


def test_a_sweep_interrupted_in_its_final_write_keeps_the_earlier_file_and_resumes(tmp_path,
                                                                                    swept):
    """SIGINT raised from inside the final write (as the temporary file is synced) of a
    resumed sweep: the earlier file stays as it was, no temporary file is left, and the same
    command run again completes it, byte-identical to a fresh run."""
    out = tmp_path / "c.csv"
    sweep.run_sweep("chain", {"dq0_1": "-5"}, out, jobs=1)
    before = out.read_bytes()
    argv = ["sweep", "chain", "--dq0-1", "-5,-4", "--csv", "c.csv", "--jobs", "1", "--resume",
            "--progress", "none"]
    proc = signal_during_final_write(tmp_path, argv, signal.SIGINT, timeout=120)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.decode().splitlines()[-1].startswith("granlib: interrupted by SIGINT")
    assert os.listdir(tmp_path) == ["c.csv"] and out.read_bytes() == before
    counts = sweep.run_sweep("chain", {"dq0_1": "-5,-4"}, out, jobs=1, resume=True)
    assert counts == {"cases": 2, "computed": 1, "reused": 1, "invalid": 0,
                      "edited": 0, "legacy": False}
    assert out.read_bytes() == swept("chain", {"dq0_1": "-5,-4"})


def test_the_distributed_law_from_the_command_line(capsys):
    code, out, err = run(capsys, "chain", "--law", "rft", "--t-max", "0.02", "--step", "1e-5",
                         "--calibration", "plunge", "--rft-nodes", "8", "--json")
    assert code == 0, err
    summary = json.loads(out)
    par = summary["parameters"]
    assert (par["law"], par["rft_nodes"], par["method"]) == ("rft", 8, "rk4")
    from granlib.models.chain import Chain
    from granlib.models.rft import calibrate

    c = Chain()
    assert par["zeta"] == calibrate(c.d_c, c.rho, c.g, c.coefficients, rule="plunge").zeta
    assert summary["law"] == {"law": "rft", "zeta": par["zeta"],
                              "rft_lambda": par["rft_lambda"], "rft_nodes": 8}
    # the point law's summary names no law: it is the one it always was
    code, out, _ = run(capsys, "chain", "--t-max", "0.02", "--json")
    assert code == 0 and "law" not in json.loads(out)["parameters"]


# -- the single and double pendulum under the distributed law -------------------------------

@pytest.mark.parametrize("kind, pendulum, chain_argv", [
    ("single", ["--dq0", "-4", "--m", "2", "--L", "0.4", "--t-max", "0.05"],
     ["--n", "1", "--q0", "30", "--dq0", "-4", "--m", "2", "--L", "0.4", "--t-max", "0.05",
      "--step", "2e-05"]),
    ("double", ["--dq10", "-6", "--L2", "0.6", "--t-max", "0.05", "--step", "1e-5"],
     ["--n", "2", "--q0", "75,45", "--dq0", "-6,-5", "--m", "1,1", "--L", "0.3,0.6",
      "--t-max", "0.05", "--step", "1e-5"]),
])
def test_a_pendulum_under_the_distributed_law_is_the_chain_of_its_links(capsys, kind, pendulum,
                                                                       chain_argv):
    law = ["--law", "rft", "--rft-nodes", "8", "--json"]
    code, out, err = run(capsys, kind, *pendulum, *law)
    assert code == 0, err
    mine = json.loads(out)
    code, out, err = run(capsys, "chain", *chain_argv, *law)
    assert code == 0, err
    chain = json.loads(out)
    assert mine == chain  # every field: the same run of the same engine
    assert mine["method"] == "rk4" and mine["parameters"]["law"] == "rft"


@pytest.mark.parametrize("kind", ["single", "double"])
@pytest.mark.parametrize("argv, needle", [
    (["--law", "rft", "--method", "events"], "method must be one of ('euler', 'heun', 'rk4') "
                                             "for the distributed law"),
    (["--law", "rft", "--until-rest"], "until_rest is the event-driven method's"),
    (["--zeta", "2"], "zeta is a parameter of the distributed law: give --law rft"),
    (["--calibration", "plunge"], "calibration is a parameter of the distributed law"),
    (["--law", "rft", "--zeta", "-1"], "zeta must be in [1e-06, 1e+06]"),
    (["--law", "rft", "--rft-nodes", "65"], "rft_nodes must be an integer in [1, 64]"),
    (["--law", "rft", "--rho", "0"], "rho must be in"),
    (["--law", "dem"], "argument --law: invalid choice"),
])
def test_a_pendulum_s_bad_law_input_is_one_line(capsys, kind, argv, needle):
    code, out, err = run(capsys, kind, *argv)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], err


def test_the_point_law_refuses_the_chain_s_fixed_step_methods(capsys):
    # rk4 is offered for the distributed law; the single pendulum's point law keeps its own
    code, _, err = run(capsys, "single", "--method", "rk4")
    assert code == 2 and "argument --method: 'rk4' is a method of the distributed law" in err
    assert "under the point law are events, euler" in err
    code, out, err = run(capsys, "single", "--json")
    assert code == 0 and json.loads(out)["method"] == "events"


def test_the_library_runs_a_pendulum_under_the_distributed_law_on_the_chain():
    from granlib.studies.cases import pendulum_as_chain, run_case

    law = {"law": "rft", "rft_nodes": 8}
    inputs = {"dq0": -4.0, "t_max": 0.05}
    _, mine = run_case("single", inputs, "rk4", law=law)
    _, chain = run_case("chain", pendulum_as_chain("single", inputs), "rk4", law=law)
    assert mine == chain
    with pytest.raises(ParameterError, match="model must be 'single' or 'double'"):
        pendulum_as_chain("triple", {})
    with pytest.raises(ParameterError, match="unknown parameter .q10."):
        pendulum_as_chain("single", {"q10": 3.0})
