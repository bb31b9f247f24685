"""The notebooks as stored and as re-run by papermill.

* Every notebook is committed *executed* (nbval compares nothing in a cell stored without
  outputs, so an unexecuted notebook would "pass"), with the kernelspec ``python3`` the book
  build needs.
* A papermill run of the single-pendulum notebook with a new impact velocity glues the stopping
  time granlib computes for that case, and draws its figures.
* Bad parameters (out of range, unknown name, wrong type) make the run fail with a message
  that names the parameter.
* Both model notebooks run to the end for every way a run can end (a stop at a turning point or
  at rest, the tip leaving the bed, t_max, the switch limit, the evaluation budget, a non-finite
  fixed step, a solver failure -- each where the notebook's parameters can reach it), glue
  what granlib computes for every method, glue the *chosen* method's values as
  ``stopping_times``, and say in their tables how each run ended.

The output comparison itself is nbval's job (``make notebooks``).  Tests of a notebook that
does not exist yet skip, saying so.
"""

from __future__ import annotations

import ast
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
EXPECTED = ("single_pendulum", "double_pendulum", "reproduction")
SINGLE = NOTEBOOKS / "single_pendulum.ipynb"

#: Same case computed in two processes by the same code: equal up to round-off in the output.
GLUE_TOL = 1e-9


def _notebook_names():
    found = {p.stem for p in NOTEBOOKS.glob("*.ipynb")}
    return sorted(set(EXPECTED) | found)


def _load(name: str) -> dict:
    path = NOTEBOOKS / f"{name}.ipynb"
    if not path.exists():
        pytest.skip(f"notebooks/{name}.ipynb does not exist yet")
    return json.loads(path.read_text())


def _source(cell) -> str:
    src = cell.get("source", "")
    return "".join(src) if isinstance(src, list) else src


def glued_values(nb: dict) -> dict:
    """``{name: value}`` of the ``myst_nb.glue`` outputs of an executed notebook.

    A glued output carries ``metadata.scrapbook.name``; its mime types are plain when it is
    displayed and prefixed (``application/papermill.record/text/plain``) when it is not.
    """
    values = {}
    for cell in nb["cells"]:
        for out in cell.get("outputs", []):
            name = out.get("metadata", {}).get("scrapbook", {}).get("name")
            if not name:
                continue
            for key, text in out.get("data", {}).items():
                if key.endswith("text/plain"):
                    text = "".join(text) if isinstance(text, list) else text
                    text = re.sub(r"np\.float\d*\(([^()]*)\)", r"\1", text)
                    try:
                        values[name] = ast.literal_eval(text)
                    except (SyntaxError, ValueError):  # a figure's or an object's repr
                        values[name] = text
    return values


# -- stored notebooks -----------------------------------------------------------------------

@pytest.mark.parametrize("name", _notebook_names())
def test_stored_with_python3_kernelspec(name):
    nb = _load(name)
    assert nb["metadata"].get("kernelspec", {}).get("name") == "python3", (
        f"{name}.ipynb must be saved with kernelspec 'python3' (the book build needs it)")


@pytest.mark.parametrize("name", _notebook_names())
def test_stored_executed(name):
    nb = _load(name)
    code = [c for c in nb["cells"] if c["cell_type"] == "code" and _source(c).strip()]
    assert code, f"{name}.ipynb has no code"
    unexecuted = [i for i, c in enumerate(code) if c.get("execution_count") is None]
    assert not unexecuted, f"{name}.ipynb: code cells {unexecuted} are stored unexecuted"
    checked = [c for c in code if "# NBVAL_CHECK_OUTPUT" in _source(c)]
    assert checked, f"{name}.ipynb has no '# NBVAL_CHECK_OUTPUT' cell for nbval to compare"
    empty = [_source(c).splitlines()[0] for c in checked if not c.get("outputs")]
    assert not empty, f"{name}.ipynb: checked cells stored without outputs: {empty}"


#: The most digits after the point that a number in a checked cell may print.  nbval
#: compares text exactly, and compiled floating point differs in the last bits between CPUs
#: (numba compiles for the host); six decimals (a stopping time to 1 µs) is what the book's
#: claims need, and a value would have to lie within ~1e-15 s of a rounding boundary for
#: another CPU to print it differently.
CHECKED_DECIMALS = 6
_NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.(\d+))?(?:[eE][-+]?\d+)?")


def checked_number_problems(text: str) -> list[str]:
    """The numbers of ``text`` printed with more than ``CHECKED_DECIMALS`` decimals."""
    return [m.group(0) for m in _NUMBER.finditer(text)
            if m.group(1) is not None and len(m.group(1)) > CHECKED_DECIMALS]


def test_checked_number_problems_finds_long_floats():
    assert checked_number_problems("t = 0.38969858738283336 s") == ["0.38969858738283336"]
    assert checked_number_problems("stopping time 0.389608 s, 1.5e-07, 42") == []


@pytest.mark.parametrize("name", _notebook_names())
def test_checked_cells_are_portable(name):
    """What nbval compares holds on any CPU: a checked cell prints text only (no glued or
    displayed value, whose repr has every digit of a float), at most six decimals a number."""
    nb = _load(name)
    for cell in nb["cells"]:
        if cell["cell_type"] != "code" or "# NBVAL_CHECK_OUTPUT" not in _source(cell):
            continue
        first = _source(cell).splitlines()[1:2]
        kinds = {out["output_type"] for out in cell.get("outputs", [])}
        assert kinds <= {"stream"}, f"{name}.ipynb, checked cell {first}: outputs {kinds}"
        assert "glue(" not in _source(cell), f"{name}.ipynb, checked cell {first} glues"
        for out in cell.get("outputs", []):
            text = "".join(out["text"]) if isinstance(out["text"], list) else out["text"]
            bad = checked_number_problems(text)
            assert not bad, f"{name}.ipynb, checked cell {first} prints {bad[:3]}"


@pytest.mark.parametrize("name", _notebook_names())
def test_glued_outputs_are_displayed(name):
    """An executed chapter opened in Jupyter shows what it glues: no ``display=False`` (its
    outputs live only under ``application/papermill.record/``, which no viewer shows); the
    book shows each glued output once, where it is pasted (book/_ext/granlib_book.py)."""
    nb = _load(name)
    hidden = [out["metadata"]["scrapbook"]["name"] for cell in nb["cells"]
              for out in cell.get("outputs", [])
              if out.get("metadata", {}).get("scrapbook", {}).get("mime_prefix")]
    assert not hidden, f"{name}.ipynb glues without displaying: {hidden[:5]}"
    sources = [_source(c) for c in nb["cells"] if c["cell_type"] == "code"]
    assert not [s for s in sources if "display=False" in s], f"{name}.ipynb: display=False"


@pytest.mark.parametrize("name", ["single_pendulum", "double_pendulum"])
def test_has_parameters_cell(name):
    nb = _load(name)
    tagged = [c for c in nb["cells"] if "parameters" in c.get("metadata", {}).get("tags", [])]
    assert len(tagged) == 1, f"{name}.ipynb needs exactly one cell tagged 'parameters'"


# -- papermill ------------------------------------------------------------------------------

def _papermill(tmp_path, parameters):
    papermill = pytest.importorskip("papermill")
    if not SINGLE.exists():
        pytest.skip("notebooks/single_pendulum.ipynb does not exist yet")
    out = tmp_path / "out.ipynb"
    papermill.execute_notebook(str(SINGLE), str(out), parameters=parameters,
                               kernel_name="python3", cwd=str(tmp_path), progress_bar=False,
                               execution_timeout=600)
    return json.loads(out.read_text())


def test_papermill_new_impact_velocity(tmp_path):
    from granlib.models.single import simulate_single

    nb = _papermill(tmp_path, {"impact_velocities": [-2.0]})
    values = glued_values(nb)
    assert "stopping_times" in values, "the notebook glues no 'stopping_times'"
    times = values["stopping_times"]
    assert len(times) == 1
    expected = simulate_single(30.0, -2.0).stopping_time
    assert times[0] == pytest.approx(expected, abs=GLUE_TOL)
    # figures may be plain outputs or glued (display=False: the mime type carries a prefix)
    figures = sum(any(key.endswith("image/png") for key in out.get("data", {}))
                  for cell in nb["cells"] for out in cell.get("outputs", []))
    assert figures >= 1, "the papermill run produced no figure"


@pytest.mark.parametrize("parameters, name", [
    ({"m": -1}, "m"),                              # out of range
    ({"mass": 3}, "mass"),                         # unknown name (papermill only warns)
    ({"impact_velocities": -2.0}, "impact_velocities"),  # a number where a list is expected
])
def test_papermill_rejects_bad_parameter(tmp_path, parameters, name):
    papermill = pytest.importorskip("papermill")
    with pytest.raises(papermill.PapermillExecutionError) as info:
        _papermill(tmp_path, parameters)
    message = f"{info.value.ename}: {info.value.evalue}"
    assert re.search(rf"\b{re.escape(name)}\b", message), (
        f"the error does not name {name!r}: {message}")


# -- every run status, through papermill -----------------------------------------------------

def _execute(tmp_path, name, parameters):
    papermill = pytest.importorskip("papermill")
    path = NOTEBOOKS / f"{name}.ipynb"
    if not path.exists():
        pytest.skip(f"notebooks/{name}.ipynb does not exist yet")
    out = tmp_path / f"{name}.ipynb"
    papermill.execute_notebook(str(path), str(out), parameters=parameters,
                               kernel_name="python3", cwd=str(tmp_path), progress_bar=False,
                               execution_timeout=600)
    return json.loads(out.read_text())


def _text_outputs(nb) -> str:
    """Everything the notebook printed or displayed as text or Markdown."""
    parts = []
    for cell in nb["cells"]:
        for out in cell.get("outputs", []):
            parts.append("".join(out.get("text", "")))
            for key, text in out.get("data", {}).items():
                if key.endswith(("text/markdown", "text/plain")):
                    parts.append("".join(text) if isinstance(text, list) else text)
    return "\n".join(parts)


def _expected(name, parameters):
    """What granlib computes, in this process, for the run's chosen method."""
    method = parameters["method"]
    if name == "single_pendulum":
        from granlib.models.single import simulate_single
        from granlib.params import SinglePendulum

        model = SinglePendulum(**{k: parameters[k] for k in ("m", "L", "d_c", "rho", "g")
                                  if k in parameters})
        return [simulate_single(parameters.get("q0_deg", 30.0), v, model, method=method,
                                step=parameters.get("step", 2e-5),
                                t_max=parameters.get("t_max", 2.0))
                for v in parameters["impact_velocities"]]
    from granlib.models.double import simulate_double
    from granlib.params import DoublePendulum

    model = DoublePendulum(**{k: parameters[k] for k in ("m1", "m2", "L1", "L2", "d_c", "rho",
                                                         "g") if k in parameters})
    return [simulate_double(parameters.get("q10_deg", 75.0), parameters.get("q20_deg", 45.0),
                            a, b, model, method=method, step=parameters.get("step", 1e-6),
                            t_max=parameters.get("t_max", 1.0))
            for a, b in parameters["impact_velocities"]]


#: The methods each model notebook runs for every case.
NOTEBOOK_METHODS = {"single_pendulum": ("events", "euler"),
                    "double_pendulum": ("events", "heun", "rk4")}


#: (notebook, papermill parameters, the statuses and stop kinds the run must show).  Each run
#: packs several endings into one execution to keep the suite fast.  The single pendulum's
#: parameters cannot reach statuses 3-6 (a scan of the whole valid range found none: its
#: Euler overshoots leave the bed instead of blowing up).  The double pendulum's reach every
#: status but 6: its solver fails only where the resistance coefficients, which the notebook
#: does not vary, overflow (tests/test_reliability.py); a random search of its parameters'
#: valid range (up to 3 000 cases in 15 minutes, light and short links at high rates) found
#: no other failure.
STATUS_RUNS = [
    pytest.param("single_pendulum",
                 {"q0_deg": 34.0, "impact_velocities": [-12.0, -3.0, -0.5, -0.05],
                  "t_max": 0.51, "method": "euler"},
                 {0, 1, 2}, {"rest", "turning point"}, id="single-stop-rest-left-bed-t_max"),
    pytest.param("double_pendulum",
                 {"t_max": 0.5, "impact_velocities": [[-5.0, -5.0], [-8.0, -0.2], [-1.0, -1.0]],
                  "method": "heun", "step": 1e-5},
                 {0, 1}, {"rest", "turning point"}, id="double-stop-rest-t_max"),
    # a 1.6 m second link on a 2.3 mm first one struck at 500 rad/s: the exact solution
    # chatters between regimes until its switch limit, the fixed steps blow up; the pair
    # (-1000, -1) throws the tip out of the bed
    pytest.param("double_pendulum",
                 {"q10_deg": 43.0, "q20_deg": 17.0, "m1": 2.6, "m2": 0.17, "L1": 0.0023,
                  "L2": 1.6, "d_c": 0.23, "rho": 570.0, "g": 13.0, "step": 1e-4,
                  "impact_velocities": [[-500.0, -500.0], [-1000.0, -1.0]], "method": "rk4"},
                 {2, 3, 5}, set(), id="double-left-bed-switches-nonfinite"),
    pytest.param("double_pendulum",
                 {"q10_deg": 85.0, "q20_deg": 71.0, "m1": 0.8, "m2": 2e-4, "L1": 0.0053,
                  "L2": 0.028, "d_c": 0.14, "rho": 870.0, "g": 1.0, "step": 1e-4,
                  "impact_velocities": [[-500.0, -500.0]], "method": "heun"},
                 {4}, set(), id="double-evaluation-budget"),
    # steep links: joint A reaches the surface before any stop, for every method
    pytest.param("double_pendulum",
                 {"q10_deg": 80.0, "q20_deg": 70.0, "t_max": 0.5, "step": 1e-5,
                  "impact_velocities": [[-1.5, 0.5]], "method": "events"},
                 {7}, set(), id="double-joint-in-bed"),
]


@pytest.mark.parametrize("name, parameters, statuses, kinds", STATUS_RUNS)
def test_model_notebook_runs_and_reports_every_status(tmp_path, name, parameters, statuses,
                                                      kinds):
    nb = _execute(tmp_path, name, parameters)
    values = glued_values(nb)
    chosen = parameters["method"]
    methods = NOTEBOOK_METHODS[name]
    # the run covers what it claims to cover (otherwise pick new parameters)
    seen = {s for m in methods for s in values[f"statuses_{m}"]}
    assert statuses <= seen, f"{name}: statuses {sorted(statuses - seen)} not reached"
    seen_kinds = set(values["stop_kinds_events"])
    assert kinds <= seen_kinds, f"{name}: stop kinds {sorted(kinds - seen_kinds)} not reached"
    # ``method`` is honoured: the glued stopping_times and statuses are the chosen method's,
    # and they are what granlib computes for it
    results = _expected(name, parameters)
    assert values["statuses"] == values[f"statuses_{chosen}"] == [r.status for r in results]
    assert values["stopping_times"] == values[f"stopping_times_{chosen}"]
    for t, r in zip(values["stopping_times"], results, strict=True):
        assert (t is None) == (r.stopping_time is None)
        if t is not None:
            assert t == pytest.approx(r.stopping_time, abs=GLUE_TOL)
    # the outputs say how every run that did not stop ended, in granlib's words, and the
    # checked line says it for the chosen method
    from granlib.solvers.integrators import STATUS_MESSAGES

    text = _text_outputs(nb)
    missing = [STATUS_MESSAGES[s] for s in seen - {0} if STATUS_MESSAGES[s] not in text]
    assert not missing, f"{name}: the outputs never say {missing}"
    for r in results:
        line = (f"stopping time {r.stopping_time:.6f} s" if r.status == 0
                else f"no stopping time ({r.message})")
        assert line in text, f"{name}: the checked line does not say {line!r}"


@pytest.mark.parametrize("name, chosen, other", [("single_pendulum", "euler", "events"),
                                                 ("double_pendulum", "heun", "events")])
def test_glued_stopping_times_follow_method_in_the_stored_defaults_too(name, chosen, other):
    # the stored notebooks run method "events": their glued stopping_times are the exact ones,
    # and the other methods' values are glued under their own names and differ from them
    values = glued_values(_load(name))
    assert values["stopping_times"] == values["stopping_times_events"]
    assert values[f"stopping_times_{chosen}"] != values["stopping_times_events"]
    assert all(isinstance(t, float) for t in values[f"stopping_times_{chosen}"])
