"""The beyond-the-paper chapters and the conclusion, re-run and checked against granlib.

* Every chapter that takes papermill parameters runs to the end, with cheap parameters, for
  each run status its parameters can reach -- stopped (turning point / rest), at rest, the tip
  left the bed, ``t_max`` reached, the evaluation budget used up, a combination granlib rejects
  -- and its tables and prose name what happened to each case.
* The conclusion's headline claims are asserted from granlib itself, and its glued numbers are
  compared with granlib's.
* The stored pages: every figure has alt text, and cells that only build tables or figures
  are folded (``hide-input``).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from granlib import reference
from granlib.models.double import simulate_double
from granlib.models.single import simulate_single

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
BEYOND = ("rest", "convergence", "energy", "sweeps", "sensitivity", "animation", "chains",
          "conclusion", "laws")

#: Same case computed in two processes by the same code: equal up to round-off in the output.
GLUE_TOL = 1e-9

LEFT = "the tip left the bed before the stopping criterion"
T_MAX = "t_max reached before the stopping criterion"
T_MAX_REST = "t_max reached before rest"
BUDGET = "maximum number of steps reached"
AT_REST = "at rest (held by the static resistance)"


def _source(cell) -> str:
    src = cell.get("source", "")
    return "".join(src) if isinstance(src, list) else src


def _load(name: str) -> dict:
    return json.loads((NOTEBOOKS / f"{name}.ipynb").read_text())


def _outputs_text(nb: dict) -> str:
    """Everything the notebook printed or displayed as text (streams, Markdown, plain)."""
    parts = []
    for cell in nb["cells"]:
        for out in cell.get("outputs", []):
            if out.get("output_type") == "stream":
                parts.append("".join(out["text"]))
            for key in ("text/markdown", "text/plain"):
                value = out.get("data", {}).get(key)
                if value is not None:
                    parts.append("".join(value) if isinstance(value, list) else value)
    return "\n".join(parts)


def _glued(nb: dict) -> dict:
    values = {}
    for cell in nb["cells"]:
        for out in cell.get("outputs", []):
            scrapbook = out.get("metadata", {}).get("scrapbook", {})
            name = scrapbook.get("name")
            # displayed (plain mime types) or not (prefixed): the chapters display theirs
            text = out.get("data", {}).get(scrapbook.get("mime_prefix", "") + "text/plain")
            if name and text is not None:
                text = "".join(text) if isinstance(text, list) else text
                text = re.sub(r"np\.(float|int)\d*\(([^()]*)\)", r"\2", text)
                try:
                    values[name] = eval(text, {"nan": math.nan, "None": None})  # noqa: S307
                except Exception:  # a figure's repr
                    values[name] = text
    return values


def _run(tmp_path, name: str, parameters: dict) -> str:
    """Execute a chapter with papermill (it raises on any failing cell); return its text."""
    papermill = pytest.importorskip("papermill")
    out = tmp_path / f"{name}.ipynb"
    papermill.execute_notebook(str(NOTEBOOKS / f"{name}.ipynb"), str(out),
                               parameters=parameters, kernel_name="python3",
                               cwd=str(tmp_path), progress_bar=False, execution_timeout=300)
    return _outputs_text(json.loads(out.read_text()))


# -- every status through papermill, cheap runs ----------------------------------------------

RUNS = {
    # single: left the bed, stopped then t_max before rest, t_max before the stop;
    # double (at 30 deg / 20 deg): left the bed, stopped then t_max before rest
    "rest-left-tmax": ("rest", dict(q0_deg=20.0, impact_velocities=[-2.0, -0.5, -0.1],
                                    q10_deg=30.0, q20_deg=20.0,
                                    double_cases=[[-4.0, -4.0], [-1.0, -1.0]], t_max=0.55),
                       [LEFT, T_MAX_REST, T_MAX, "stopped (turning point)",
                        "not continued: " + LEFT]),
    "rest-at-rest": ("rest", dict(impact_velocities=[-3.0], double_cases=[[-5.0, -5.0]]),
                     ["stopped (turning point)", "stopped (rest)", AT_REST]),
    # the nominal single case exhausts the evaluation budget; the double one meets t_max
    "sensitivity-budget": ("sensitivity", dict(
        single_case={"q0": 89.9, "dq0": -50.0, "beta": 1e12},
        double_case={"dq10": -1.0, "dq20": -1.0, "t_max": 0.3}),
        [BUDGET, T_MAX, "no stopping time at the nominal coefficients"]),
    # near the exit speed: lowering some coefficients lets the rod leave the bed
    "sensitivity-partial": ("sensitivity", dict(
        single_case={"dq0": -3.2}, double_case={"dq10": -1.0, "dq20": -1.0, "t_max": 0.3}),
        ["low: " + LEFT, "single: nominal stopping time"]),
    "convergence-tmax": ("convergence", dict(single_steps=[1e-4, 5e-5, 2e-5],
                                             double_steps=[1e-5, 5e-6, 2e-6],
                                             double_methods=["heun"], t_max=0.45),
                         ["no exact stopping time (" + T_MAX, "observed order of Euler 1.0",
                          "undefined"]),
    "energy-left-tmax": ("energy", dict(single_cases=[-5.0, -1.0], double_cases=[[-1.0, -1.0]],
                                        t_max=0.5),
                         ["Not audited", LEFT, T_MAX, "single         -1.0: dissipated"]),
    # 20 deg: the rod leaves the bed; 45 deg with t_max 0.25: some runs end at t_max;
    # the pair (-0.2, 2) does not drive the tip into the bed: granlib rejects it
    "sweeps-mixed": ("sweeps", dict(single_rates="-5:-0.5:4", single_angles="20,45",
                                    single_fixed={"t_max": 0.25},
                                    double_rates_1="-0.2,-3", double_rates_2="2,-3"),
                     [LEFT, T_MAX, "must move the tip into the bed", "stopped (rest)"]),
    "animation-left": ("animation", dict(single_rate=-4.0, frames=4),
                       ["no stopping time (" + LEFT, "double: stopped (rest)"]),
    # the plunge rule at 0.1 mm falls below the sideways rule; one node has no moment; a coarse
    # step changes an outcome; tiny and huge scale factors
    "laws-edges": ("laws", dict(single_scan=[-10.0, -0.1], double_scan=[-12.0, -1.0],
                                zeta_factors=[0.01, 100.0], calibration_depth=1e-4, nodes=1,
                                step=1e-4, jobs=1, link_samples=4),
                   ["1.1 times smaller", "tip left the bed", "zero by construction",
                    "changes the outcome of a run", "Under the point law, the single pendulum",
                    "single -0.1 rad/s plunge: 0."]),
}


@pytest.mark.parametrize("run", list(RUNS))
def test_chapter_runs_and_names_each_outcome(tmp_path, run):
    name, parameters, phrases = RUNS[run]
    text = _run(tmp_path, name, parameters)
    missing = [p for p in phrases if p not in text]
    assert not missing, f"{name} with {parameters}: outputs never say {missing}"
    assert "Traceback" not in text


def test_every_status_is_covered():
    # the runs above reach each status of a run and of its continuation to rest
    phrases = {p for _, _, ps in RUNS.values() for p in ps}
    text = " ".join(phrases)
    for needed in (LEFT, T_MAX, BUDGET, AT_REST, T_MAX_REST, "stopped (rest)",
                   "stopped (turning point)", "must move the tip into the bed"):
        assert needed in text, needed


# -- the conclusion's claims, from granlib ----------------------------------------------------

@pytest.fixture(scope="module")
def paper_cases_to_rest():
    single = [simulate_single(30.0, v, until_rest=True, t_max=20.0)
              for v in sorted(reference.SINGLE_STOPPING_TIMES)]
    double = [simulate_double(75.0, 45.0, v, v, until_rest=True, t_max=20.0)
              for v in sorted(reference.DOUBLE_STOPPING_TIMES)]
    return single, double


def test_paper_stop_faster_impacts_first(paper_cases_to_rest):
    for runs in paper_cases_to_rest:
        stops = [r.stopping_time for r in runs]  # fastest impact first
        assert np.all(np.diff(stops) > 0.01), stops


def test_to_rest_single_breaks_the_order_double_keeps_it(paper_cases_to_rest):
    single, double = paper_cases_to_rest
    single_rest = [r.extras["rest_time"] for r in single]
    double_rest = [r.extras["rest_time"] for r in double]
    assert all(r.extras["stop_kind"] == "turning point" for r in single)
    # the fastest impact settles last: 1.54 s against 1.04 s and 1.10 s
    assert single_rest[0] > max(single_rest[1:]) + 0.3
    assert np.all(np.diff(double_rest) > 0)
    assert [r.extras["stop_kind"] for r in double] == ["rest", "rest", "turning point"]


@pytest.mark.parametrize("q0,stays,leaves", [(30.0, -3.21, -3.22), (20.0, -1.09, -1.10)])
def test_the_rod_swings_out_of_the_bed_above_an_exit_speed(q0, stays, leaves):
    assert simulate_single(q0, stays).status == 0
    r = simulate_single(q0, leaves)
    assert r.status == 2 and r.stopping_time is None


def test_far_from_the_vertical_the_order_ends():
    rates = np.linspace(-5.0, -0.1, 50)
    runs = [simulate_single(45.0, v) for v in rates]
    t = np.array([r.stopping_time for r in runs])
    i_min = int(np.argmin(t))
    assert 2.5 < -rates[i_min] < 3.5            # shortest stop at an intermediate speed
    assert t[0] > t[i_min] + 0.04               # the fastest impact stops later
    assert np.all(np.diff(t[i_min:]) > 0)       # slower than that, the paper's order holds
    held = [r.extras["stop_kind"] == "rest" and r.extras["q_min_deg"] > 0 for r in runs]
    assert sum(held) >= 45                      # held before reaching the vertical


def test_double_diagonal_keeps_the_stop_order_but_not_the_rest_order():
    rates = np.linspace(-6.0, -0.5, 12)
    runs = [simulate_double(75.0, 45.0, v, v, until_rest=True, t_max=20.0) for v in rates]
    stops = [r.stopping_time for r in runs]
    rests = [r.extras["rest_time"] for r in runs]
    assert np.all(np.diff(stops) > 0)
    assert any(b <= a for a, b in zip(rests[:-1], rests[1:], strict=True))


def test_conclusion_glues_granlib_numbers(paper_cases_to_rest):
    glued = _glued(_load("conclusion"))
    single, _ = paper_cases_to_rest
    assert glued["order_single_stop"] == "yes" and glued["order_double_stop"] == "yes"
    assert glued["order_single_rest"] == "no" and glued["order_double_rest"] == "yes"
    assert glued["single_rest_fast"] == pytest.approx(single[0].extras["rest_time"],
                                                      abs=GLUE_TOL)
    assert glued["single_rest_slow"] == pytest.approx(single[-1].extras["rest_time"],
                                                      abs=GLUE_TOL)
    assert glued["diag_rest_reversals"] >= 1
    # the exit speeds and the far-from-vertical numbers are the sweeps chapter's (one source):
    # the conclusion pastes them
    sweeps = _glued(_load("sweeps"))
    assert 3.21 < sweeps["exit_speed_30"] < 3.22 and 1.09 < sweeps["exit_speed_20"] < 1.10
    assert sweeps["exit_speed_grid_30"] >= sweeps["exit_speed_30"]
    assert sweeps["held_plunging_45"] >= 150
    source = "".join(_source(c) for c in _load("conclusion")["cells"])
    for key in ("exit_speed_20", "exit_speed_30", "shortest_speed_45", "held_plunging_45"):
        assert f"/notebooks/sweeps.ipynb::{key}" in source


def test_rest_chapter_glues_granlib_rest_times(paper_cases_to_rest):
    glued = _glued(_load("rest"))
    single, double = paper_cases_to_rest
    assert glued["single_rest_times"] == pytest.approx(
        [r.extras["rest_time"] for r in single], abs=GLUE_TOL)
    assert glued["double_rest_times"] == pytest.approx(
        [r.extras["rest_time"] for r in double], abs=GLUE_TOL)


# -- the stored pages -------------------------------------------------------------------------

@pytest.mark.parametrize("name", BEYOND)
def test_every_figure_has_alt_text(name):
    nb = _load(name)
    for cell in nb["cells"]:
        if cell["cell_type"] != "markdown":
            continue
        for block in re.findall(r"```\{glue:figure\}.*?```", _source(cell), flags=re.S):
            assert re.search(r"^:alt: \S", block, flags=re.M), f"{name}: no alt text in {block}"


@pytest.mark.parametrize("name", BEYOND)
def test_table_and_figure_cells_are_folded(name):
    nb = _load(name)
    for cell in nb["cells"]:
        src = _source(cell)
        if cell["cell_type"] != "code" or "parameters" in cell["metadata"].get("tags", []):
            continue
        if "markdown_table(" in src or "plt.subplots(" in src:
            assert "hide-input" in cell["metadata"].get("tags", []), (
                f"{name}: a cell that only builds a table or a figure is not folded:\n"
                f"{src[:200]}")


def test_conclusion_is_in_the_table_of_contents():
    toc = (ROOT / "_toc.yml").read_text()
    assert toc.index("notebooks/animation") < toc.index("notebooks/conclusion") < toc.index(
        "caption: Using the book")
