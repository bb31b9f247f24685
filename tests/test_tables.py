"""granlib.chapters.tables and granlib.chapters.study_figures: the chapters' tables and figures
built from results, and the sentences moved out of the notebooks with them (split_speed_line,
kept_link_energy, printed_value), over many parameter sets."""

from __future__ import annotations

import math
from types import SimpleNamespace as NS

import matplotlib
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from granlib.chapters import study_figures, tables  # noqa: E402
from granlib.chapters.prose import (  # noqa: E402
    kept_link_energy,
    printed_value,
    split_speed_line,
)


def _rows(table: str) -> list[list[str]]:
    """The cells of a Markdown table's body."""
    return [[c.strip() for c in line.strip("|").split(" | ")] for line in table.splitlines()[2:]]


# ---------------------------------------------------------------------------- small helpers

@given(st.one_of(st.none(), st.floats(-1e6, 1e6, allow_nan=False)))
def test_dash_formats_or_dashes(value):
    assert tables.dash(value) == ("—" if value is None else f"{value:.4f}")
    assert tables.dash(value, "+.2e", none="n/a") == ("n/a" if value is None
                                                       else f"{value:+.2e}")


@given(st.lists(st.text(alphabet="abc xyz", min_size=1), max_size=5))
def test_bullets_one_a_line(items):
    text = tables.bullets(items)
    assert text.split("\n") == [f"* {t}" for t in items] if items else text == ""


def test_fields_reads_mappings_and_attributes():
    assert tables.fields([{"a": 1, "b": 2}, {"a": 3}], ["b", "a"]) == [[2, 1], [None, 3]]
    assert tables.fields([NS(a=1, b=None)], ["a", "b"]) == [[1, None]]


# ------------------------------------------------------------------------------ the laws

def _run(model, rate, law, t=None, status=0, message="stopped", z=0.01):
    return NS(model=model, rate=rate, law=law, stopping_time=t, status=status, message=message,
              z_tip_max=z, zeta=1.0)


@given(st.sampled_from([0, 1, 2, 5, 7, 9]), st.one_of(st.none(), st.floats(0.0, 3.0)))
def test_law_stop_text(status, t):
    run = _run("single", -3.0, "point", t, status, "some message")
    text = tables.law_stop_text(run)
    if t is not None:
        assert text == f"{t:.4f}"
    else:
        assert text == tables.LAW_SHORT.get(status, "some message")
    stop = tables.law_stop(run)
    assert (stop.rate, stop.stopping_time, stop.outcome) == (-3.0, t, "some message")


def test_law_tables_lay_out_every_run():
    laws = ("point", "sideways", "plunge")
    cases = [("single", -3.0), ("double", -5.0)]
    runs = {(m, r, law): _run(m, r, law, None if law == "plunge" else 0.1 * k,
                              2 * (law == "plunge"),
                              z=0.001 * k)
            for k, (m, r) in enumerate(cases, 1) for law in laws}
    six = _rows(tables.law_six_cases(runs, cases, lambda m, r: f"p{m}{r:g}", laws))
    assert six == [["single pendulum", "-3", "psingle-3", "0.1000", "0.1000", "tip left the bed"],
                   ["double pendulum", "-5", "pdouble-5", "0.2000", "0.2000",
                    "tip left the bed"]]
    deep = tables.law_deepest(runs, cases, laws)
    assert deep.startswith("The deepest tip of each run (mm):\n\n")
    assert _rows(deep.split("\n\n", 1)[1])[1] == ["double pendulum", "-5", "2.0", "2.0", "2.0"]


def test_law_coefficients_table():
    from granlib.params import ResistanceCoefficients

    c = ResistanceCoefficients()
    cal = {"sideways": NS(zeta=0.123456, inertial=1.0), "plunge": NS(zeta=2.5, inertial=0.25)}
    text = tables.law_coefficients(c, cal, 0.05)
    assert "RFT, plunge rule (50 mm)" in text
    rows = _rows(text)
    assert rows[0] == ["scale factor zeta", "—", "0.1235", "2.5000"]
    assert rows[2] == ["eta_h, Eq. (3)", f"{c.eta_h:g}", "—", "—"]


def test_law_grains_names_the_nearer_law():
    comps = [NS(kind="k", depth=None, angle_deg=30.0, dem=1.234, dem_se=0.1, paper=1.0, rft=2.0,
                closer="paper"),
             NS(kind="k", depth=0.04, angle_deg=0.0, dem=1.0, dem_se=0.1, paper=1.0, rft=2.0,
                closer="neither")]
    rows = _rows(tables.law_grains(comps, {"k": "exponent"}))
    assert rows[0] == ["exponent", "30°", "1.23 ± 0.10", "1.00", "2.00", "the paper's law"]
    assert rows[1][0] == "exponent (40 mm)" and rows[1][-1] == "undecided"


def test_free_link_tables():
    from granlib import reference
    from granlib.studies import free_link

    text = tables.free_link_ranges(free_link.RANGES, free_link.RANGE_UNITS,
                                   free_link.RANGE_REASONS)
    assert len(_rows(text)) == len(free_link.RANGES)
    angles = free_link.ANGLES
    best = NS(times=[[0.1, None, 0.3] for _ in angles])
    summaries = {"point": NS(best=best, samples=8, stopped=4, faster_sooner=3, angle_order=2,
                             all_trends=1, fits=[1], best_error=0.0042),
                 "rft": NS(best=None, samples=8, stopped=0, faster_sooner=0, angle_order=0,
                           all_trends=0, fits=[], best_error=None)}
    rows = _rows(tables.free_link_times(reference.FREE_LINK_MEASURED, angles, summaries))
    assert len(rows) == 3 * len(angles)
    assert rows[0][3:] == ["0.1000", "—"] and rows[1][3:] == ["—", "—"]
    counts = tables.free_link_counts(summaries, {"point": "P", "rft": "R"}, 0.002)
    assert "all nine within 2 ms" in counts
    assert _rows(counts) == [["P", "8", "4", "3", "2", "1", "1", "4.2"],
                             ["R", "8", "0", "0", "0", "0", "0", "—"]]
    run = NS(law="point", sample=NS(L=0.3, d_c=0.01, link_density=7850.0, rho=1500.0, m=1.0),
             times=[[1.0, 2.0, 3.0] for _ in angles])
    header, data = tables.free_link_data([run], angles)
    assert len(header) == len(data[0]) == 6 + 3 * len(angles)
    assert header[6] == f"t_{angles[0]:g}deg_1_s"


def test_force_rows_one_per_panel_and_depth():
    from granlib.chapters.law_figures import force_rows

    depths = np.array([0.01, 0.02])
    panels = [("a", {"point": np.array([1.0, 2.0]), "sideways": np.array([3.0, 4.0]),
                     "plunge": np.array([5.0, 6.0])})]
    assert force_rows(depths, panels) == [["a", 0.01, 1.0, 3.0, 5.0], ["a", 0.02, 2.0, 4.0, 6.0]]


# ---------------------------------------------------------------------------- the chains

@st.composite
def chain_results(draw):
    speeds = sorted(draw(st.lists(st.sampled_from([1.0, 2.0, 3.0, 4.0]), min_size=1,
                                  max_size=3, unique=True)))
    out = []
    for family in ("equal", "split_upper"):
        for n in (2, 3):
            for v in speeds:
                status = draw(st.sampled_from([0, 1, 2, 7]))
                t = draw(st.floats(0.01, 2.0))
                work = {k: -draw(st.floats(0.01, 5.0))
                        for k in ("static_h", "static_v", "drag_h", "drag_v")}
                out.append({"family": family, "n": n, "tip_speed": v, "status": status,
                            "stopping_time": t if status == 0 else None, "end_time": t,
                            "outcome": "moving", "joint_in_bed": 1, "stop_kind": None,
                            "tip_rest_time": None, "held_from": None,
                            "residual_energy": 0.5, "z_tip_max": 0.01, "work": work,
                            "impact_kinetic": 3.0})
    return speeds, out


@given(chain_results())
def test_chain_tables(data):
    speeds, results = data
    rows = _rows(tables.chain_equal_links(results, [2, 3], speeds))
    assert [r[0] for r in rows] == ["2", "3"] and all(len(r) == 1 + len(speeds) for r in rows)
    for r in results:
        cell = tables.chain_end(r)
        assert cell.startswith({0: "stops", 7: "joint 1"}.get(r["status"], "moving"))
    assert len(_rows(tables.chain_split(results))) == len(results) // 2
    bars = tables.chain_energy_bars(results, speeds[0])
    assert [n for n, _ in bars["equal"]] == [2, 3]
    for row in _rows(tables.chain_energy(results, speeds[0])):
        shares = [float(c.rstrip(" %")) for c in row[5:]]
        assert math.isclose(sum(shares), 100.0, abs_tol=0.3)


def test_chain_cuts_lists_every_chain():
    rows = _rows(tables.chain_cuts([1, 2, 3], 2.0, 0.8, [75.0, 45.0]))
    assert [(r[0], r[1]) for r in rows] == [("equal links", "1"), ("equal links", "2"),
                                            ("equal links", "3"), ("split upper link", "2"),
                                            ("split upper link", "3")]


speeds_st = st.lists(st.sampled_from([0.5, 1.0, 2.0, 3.0, 4.5, 5.0]), min_size=1, max_size=6,
                     unique=True).map(sorted)


@given(st.integers(2, 6), speeds_st, st.data(), st.one_of(st.none(), st.booleans()),
       st.booleans())
def test_split_speed_line_says_what_stops(n, speeds, data, held, faster):
    stops = data.draw(st.lists(st.sampled_from(speeds), unique=True, max_size=len(speeds))
                      .map(sorted))
    text = split_speed_line(n, speeds, stops, faster, held)
    assert text.startswith(f"**n = {n}**: ") and text.endswith(".")
    if len(stops) >= 2:
        assert f"over the {len(stops)} speeds that stop" in text
        assert ("faster stops sooner" in text) == bool(faster)
    elif stops:
        assert f"only {stops[0]:g} m/s stops" in text
    else:
        assert "no speed meets the stopping criterion" in text
    missing = [v for v in speeds if v not in stops]
    assert ("do not stop before t_max" in text) == bool(missing and stops)
    assert ("first held" in text) == (held is not None)
    if held is not None:
        assert ("sooner the faster the impact" in text) == held


works = st.fixed_dictionaries({k: st.floats(-10.0, -0.001)
                               for k in ("static_h", "static_v", "drag_h", "drag_v")})


@given(st.integers(2, 6), works, st.integers(2, 6), works)
def test_kept_link_energy_numbers(n_lo, lo, n_hi, hi):
    text = kept_link_energy(n_lo, lo, n_hi, hi)
    assert f"{-sum(lo.values()):.2f} J with {n_lo} links" in text
    assert f"{-sum(hi.values()):.2f} J with {n_hi};" in text
    share = 100 * hi["drag_h"] / sum(hi.values())
    assert text.endswith(f"to {share:.1f} %.")


# ------------------------------------------------------------------- convergence, reproduction

@given(st.floats(1e-3, 10.0), st.integers(1, 10))
def test_printed_value_and_status(value, significant):
    shown = printed_value(value, significant)
    assert shown == float(f"{value:.{significant}g}")
    assert tables.printed_status(value, shown, significant) == "all printed digits"
    other = shown + 1.0
    assert tables.printed_status(value, other, significant) == \
        f"within {1e6 * abs(value - other):.2f} µs"


@given(st.floats(0.5, 4.0), st.floats(1e-3, 1.0), st.lists(st.sampled_from([1e-3, 5e-4, 2e-4,
                                                                              1e-4, 5e-5]),
                                                         min_size=1, max_size=5, unique=True))
def test_observed_order_recovers_a_power_law(order, c, steps):
    errors = [c * h ** order for h in steps]
    found = tables.observed_order(steps, errors)
    if len(steps) < 3:
        assert found is None
    else:
        assert found == pytest.approx(order, rel=1e-6)


def test_step_error_and_mean_order():
    assert tables.step_error(NS(stopping_time=0.3), NS(stopping_time=0.1)) == \
        pytest.approx(0.2)
    assert tables.step_error(NS(stopping_time=None), NS(stopping_time=0.1)) is None
    assert tables.observed_order([1e-3, 1e-4, 1e-5], [0.0, None, 1.0]) is None
    assert tables.mean_order([1.0, None, 2.0]) == 1.5
    assert math.isnan(tables.mean_order([None]))


def test_within_frame():
    extras = {"lo": -1.0, "hi": 2.0}
    assert tables.within_frame(extras, "lo", "hi", (-1.0, 2.0))
    assert not tables.within_frame(extras, "lo", "hi", (-0.5, 2.0))


# ---------------------------------------------------------------------------- uncertainty

class _Study:
    def __init__(self, times, cases):
        self.times = np.asarray(times)
        self.cases = cases
        self.factors = [NS(name="beta"), NS(name="eta_h")]
        self.multipliers = np.ones((len(times), 2))

    def summary(self, c):
        t = self.times[:, c]
        t = t[~np.isnan(t)]
        s = {"draws": len(self.times), "without_stopping_time": len(self.times) - len(t)}
        if len(t):
            s.update(mean=t.mean(), sd=t.std(), q05=t.min(), q95=t.max())
        return s

    def p_sooner(self, a, b):
        both = ~np.isnan(self.times[:, a]) & ~np.isnan(self.times[:, b])
        n = int(both.sum())
        return (float(np.mean(self.times[both, a] < self.times[both, b])) if n else 1.0), n


def test_uq_tables():
    study = _Study([[0.1, 0.2], [0.15, np.nan], [0.3, 0.25]],
                   [{"dq0": -3.0}, {"dq0": -1.5}])
    assert tables.impact_label("single", study.cases[0]) == "-3 rad/s"
    header, rows = tables.uq_data(study, "single")
    assert header == ["run", "beta_multiplier", "eta_h_multiplier", "stopping_time_at_-3",
                      "stopping_time_at_-1.5"]
    assert rows[1][-1] is None and rows[1][0] == 1
    summary = _rows(tables.uq_summary({"single": study}))
    assert summary[1][-1] == "1 of 3"
    table, p, pair = tables.uq_sooner({"single": study})
    assert p == 0.5 and pair == "single -3 rad/s against -1.5 rad/s"
    assert _rows(table) == [["single", "-3 rad/s", "-1.5 rad/s", "0.500", "2"]]
    idx = [NS(name="beta", S1=0.1, S1_conf=0.01, ST=0.2, ST_conf=0.02),
           NS(name="eta_h", S1=0.5, S1_conf=0.01, ST=0.6, ST_conf=0.02)]
    rows = _rows(tables.uq_indices({"single": idx}, {"single": {"beta": -0.9, "eta_h": None}},
                                   {"beta": "B", "eta_h": "E"}))
    assert [r[1] for r in rows] == ["E", "B"]
    assert rows[0][4:] == ["—", "2"] and rows[1][4:] == ["-0.9000", "1"]


# ------------------------------------------------------------------------------ the figures

def test_study_figures_draw():
    from granlib import reference

    study = _Study([[0.1, 0.2], [0.15, 0.3], [0.3, 0.25]], [{"dq0": -3.0}, {"dq0": -1.5}])
    study.monte_carlo = lambda c: study.times[:, c]
    study.missing = lambda c: 0.0
    double = _Study([[0.1, 0.2], [0.15, 0.3]], [{"dq10": -5.0}, {"dq10": -3.0}])
    double.monte_carlo = lambda c: double.times[:, c]
    double.missing = lambda c: 0.5
    figs = [study_figures.uq_distribution_figure(
        {"single": study, "double": double},
        {"single": reference.SINGLE_STOPPING_TIMES, "double": reference.DOUBLE_STOPPING_TIMES})]
    idx = [NS(name="beta", S1=0.1, S1_conf=0.01, ST=0.2, ST_conf=0.02)]
    figs.append(study_figures.uq_sobol_figure({"single": idx}, {"single": "t"}, {"beta": "B"}))
    r1 = r2 = np.linspace(-6.0, -1.0, 6)
    times = np.add.outer(-r2, -r1) / 10
    figs.append(study_figures.sweep_double_figure(r1, r2, times, (-5.0, -3.0, -1.0)))
    figs.append(study_figures.sweep_double_figure(r1, r2, np.full((6, 6), np.nan), (-5.0,)))
    stops = {30.0: [(-3.0, {"stopping_time": 0.3}), (-1.0, {"stopping_time": 0.5})], 45.0: []}
    figs.append(study_figures.sweep_single_figure([30.0, 45.0], stops, {30.0: 4.0, 45.0: None}))
    figs.append(study_figures.chain_shapes_figure([1, 2, 3], 2.0, 0.8, [75.0, 45.0]))
    for fig in figs:
        assert fig.axes
        plt.close(fig)


# ------------------------------------------------------------------------------- the sweeps

_SUMMARY = st.one_of(
    st.builds(lambda t, k, q: {"status": 0, "stopping_time": t, "stop_kind": k, "q_min_deg": q},
              st.floats(0.05, 2.0), st.sampled_from(["rest", "turning point"]),
              st.floats(-40.0, 40.0).filter(lambda q: q != 0.0)),
    st.just({"status": 2, "message": "the tip left the bed before the stopping criterion"}),
    st.just({"status": 1, "message": "no stop by t_max"}))


@given(st.dictionaries(st.floats(-8.0, -0.05).map(lambda r: round(r, 2)), _SUMMARY, min_size=1,
                       max_size=10),
       st.sampled_from([20.0, 45.0]))
def test_angle_sweep_reads_its_runs(by_rate, q0):
    rows = [({"q0": q0, "dq0": r}, s) for r, s in by_rate.items()]  # any order
    rejected = [({"q0": 60.0, "dq0": -1.0}, "q0: the tip is not driven into the bed")]
    sweeps = tables.sweep_angles(rows, rejected)
    assert list(sweeps) == [q0, 60.0] and sweeps[60.0].points == ()
    sw = sweeps[q0]
    rates = [r for r, _ in sw.points]
    assert rates == sorted(by_rate)
    stops = [(r, s) for r, s in sw.points if "stopping_time" in s]
    assert sw.stops == stops
    times = [s["stopping_time"] for _, s in stops]
    if len(times) < 2:
        assert sw.falls_with_speed is None and sw.trend is None
    else:
        rising = all(a < b for a, b in zip(times, times[1:], strict=False))
        assert sw.falls_with_speed == rising and sw.trend == ("order" if rising else "reversed")
    assert sw.plunging == sum(s["stop_kind"] == "rest" and s["q_min_deg"] > 0 for _, s in stops)
    assert sw.crossed == [r for r, s in stops if s["stop_kind"] == "rest" and s["q_min_deg"] < 0]
    left = [r for r, s in sw.points if s["status"] == 2]
    assert sw.left_bed == left and sw.exit_grid == (-max(left) if left else None)
    assert sum(sw.counts.values()) == len(by_rate)
    assert sw.kinds == sorted({s["stop_kind"] for _, s in stops})
    text = tables.sweep_text(sweeps, {q0: 3.21} if left else {}, rejected)
    lines = text.splitlines()
    assert len(lines) == 3 and all(line.startswith("- ") for line in lines)
    assert lines[0].startswith(f"- **q0 = {q0:g}°** ({len(stops)} of {len(by_rate)} rates")
    assert ("3.210 rad/s" in lines[0]) == bool(left)
    assert lines[2] == "- 1 combinations were rejected by granlib before running, e.g. " \
                       "q0: the tip is not driven into the bed"
    assert tables.held_plunging({"stop_kind": "rest", "q_min_deg": 3.0})
    assert not tables.held_plunging({"stop_kind": "turning point", "q_min_deg": 3.0})


def test_stopping_map_and_grid_outcomes():
    rows = [({"dq10": -2.0, "dq20": -1.0}, {"status": 0, "stopping_time": 0.4}),
            ({"dq10": -1.0, "dq20": -1.0}, {"status": 1, "stopping_time": None,
                                             "message": "no stop by t_max"})]
    rejected = [({"dq10": -1.0, "dq20": 0.0}, "dq20: out of range")]
    xs, ys, times = tables.stopping_map(rows, rejected, "dq10", "dq20")
    assert xs == [-2.0, -1.0] and ys == [-1.0, 0.0]
    assert times[0, 0] == 0.4 and np.isnan(times).sum() == 3
    assert tables.grid_outcomes(rows) == {"stopped": 1, "no stop by t_max": 1}


def test_sweep_grid_sets_the_rejected_apart(monkeypatch):
    from granlib.chapters import runs
    from granlib.studies.sweep import INVALID

    done = [({"dq0": -1.0}, {"status": 0}), ({"dq0": 1.0}, {"status": INVALID, "message": "no"})]
    monkeypatch.setattr(runs, "sweep_rows", lambda kind, axes, strict: done)
    assert runs.sweep_grid("single", {}) == ([done[0]], [({"dq0": 1.0}, "no")])


def test_cached_study_keeps_and_replaces_its_file(tmp_path, monkeypatch):
    from granlib.chapters import runs
    from granlib.params import ParameterError

    calls = []

    def fake(kind, cases, resume=False, csv=None, **options):
        calls.append((resume, csv))
        if resume and csv is not None and csv.exists():
            raise ParameterError("csv: not a study's file")
        return "study"

    monkeypatch.setattr(runs, "run_study", fake)
    options = dict(rel_range=0.3, distribution="uniform", n_base=8, seed=0, jobs=1)
    assert runs.cached_study("single", [], None, **options) == "study"
    assert calls[-1] == (True, None)
    path = runs.study_file(tmp_path / "kept", "single", 8, 0.3, "uniform", 0)
    assert path == tmp_path / "kept" / "single-n8-r0.3-uniform-s0.csv"
    path.write_text("damaged")
    assert runs.cached_study("single", [], tmp_path / "kept", **options) == "study"
    assert not path.exists() and calls[-1] == (False, path)
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert runs.study_file(blocker / "sub", "single", 8, 0.3, "uniform", 0) is None


# --------------------------------------------------------- uncertainty, laws and convergence

def test_uq_notes_gaps_and_passing():
    study = _Study([[np.nan, 0.2], [0.15, 0.3]], [{"dq0": -3.0}, {"dq0": -1.5}])
    study.messages = [{"tip left the bed": 1}, {}]
    study.missing = lambda c: float(np.isnan(study.times[:, c]).mean())
    text = tables.uq_notes({"single": study, "double": study}, {"single": 1},
                           {"single": [(0, "undefined")]})
    assert text.startswith("The single pendulum's indices are those of the -1.5 rad/s impact")
    assert "at -3 rad/s some of its 2 runs" in text and "tip left the bed: 1 run)" in text
    assert text.endswith("The double pendulum has no Sobol indices at this range: every "
                         "impact has draws without a stopping time.")
    assert tables.uq_notes({"single": study}, {"single": 0}, {}, ("single",)) == ""
    idx = [NS(name="beta", S1=0.1, S1_conf=0.01, ST=0.2, ST_conf=0.02),
           NS(name="eta_h", S1=0.5, S1_conf=0.01, ST=0.9, ST_conf=0.03)]
    name, gap, width = tables.uq_gaps({"single": idx}, {"beta": "B", "eta_h": "E"})["single"]
    assert name == "E" and gap == pytest.approx(0.4) and width == pytest.approx(0.04)
    assert tables.uq_passing({"single": study}) == [("single", "-3 rad/s", 0.5)]


def test_law_refinement():
    six = {("single", -3.0, "plunge"): NS(stopping_time=0.5),
           ("single", -1.0, "plunge"): NS(stopping_time=None)}
    finer = [NS(model="single", rate=-3.0, law="plunge", stopping_time=0.52),
             NS(model="single", rate=-1.0, law="plunge", stopping_time=None)]
    moved, same = tables.law_refinement(finer, six)
    assert moved == [pytest.approx(0.02)] and same
    finer[1] = NS(model="single", rate=-1.0, law="plunge", stopping_time=0.7)
    assert not tables.law_refinement(finer, six)[1]


def _fixed_step_run(t, message="stopped", **extras):
    return NS(stopping_time=t, message=message, status=0 if t else 1,
              extras={"stop_kind": "rest", **extras} if t else extras)


def test_convergence_tables():
    from granlib import reference

    exact = {v: _fixed_step_run(t) for v, t in reference.SINGLE_STOPPING_TIMES.items()}
    runs = {v: [_fixed_step_run(t + 1e-7), _fixed_step_run(None, "no stop by t_max")] for v, t in
            reference.SINGLE_STOPPING_TIMES.items()}
    errors = {v: [1e-7, None] for v in exact}
    rows = _rows(tables.convergence_single(exact, runs, errors, 0, 0.5e-6))
    assert len(rows) == 3 and all(r[5] == "yes" for r in rows)
    assert all(r[1] == reference.printed("single", v) for r, v in zip(rows, exact, strict=True))
    assert _rows(tables.convergence_single(exact, runs, errors, None, 0.5e-6))[0][-1] == "—"
    lines = tables.convergence_digits(exact, runs, errors, 0).splitlines()
    assert len(lines) == 3 and all("Euler is 1.0e-07 s late" in x for x in lines)
    assert all("the Euler run has no stopping time (no stop by t_max)" in x
               for x in tables.convergence_digits(exact, runs, errors, 1).splitlines())
    cases = sorted(reference.DOUBLE_STOPPING_TIMES)
    druns = {("heun", v): [_fixed_step_run(reference.DOUBLE_STOPPING_TIMES[v], sign_flips_z=3)]
             for v in cases}
    derrs = {key: [2e-6] for key in druns}
    rows = _rows(tables.convergence_double(druns, derrs, [1e-6]))
    assert len(rows) == 3 and rows[0][5] == "3" and rows[0][6] == "—"
    text = tables.convergence_summary(errors, 0, druns, derrs, 0, ["heun"], cases)
    assert "matches 3 of the paper's 3 printed values" in text
    assert "by up to 1.0e-07 s" in text
    assert "no run at the paper's steps" in tables.convergence_summary(
        errors, None, druns, derrs, None, ["heun"], cases)


# ---------------------------------------------------------------------------------- rest

def test_printed_time():
    assert tables.printed_time({-3.0: 0.430259}, -3.0, True) == "0.430259"
    assert tables.printed_time({-3.0: 0.430259}, -3.0, False) == "—"
    assert tables.printed_time({}, -2.0, True) == "—"


def test_rest_tables_lay_out_every_fixed_step_run():
    import math as _math

    from granlib.models.single import pack
    from granlib.studies.cases import run_case, validate_case

    single_in = [{"q0": 30.0, "dq0": v, "t_max": 3.0} for v in (-3.0, -0.1)]
    single = [run_case("single", c, until_rest=True)[0] for c in single_in]
    pars = pack(validate_case("single", single_in[0], until_rest=True)[1], _math.radians(30.0))
    at_stop, at_rest = tables.rest_single([-3.0, -0.1], single, pars, paper=True)
    rows = _rows(at_stop)
    assert [r[0] for r in rows] == ["-3", "-0.1"] and rows[0][2] == "0.430259"
    assert _rows(tables.rest_single([-3.0, -0.1], single, pars, paper=False)[0])[0][2] == "—"
    assert len(_rows(at_rest)) == 2
    double = [run_case("double", {"q10": 75.0, "q20": 45.0, "dq10": a, "dq20": b,
                                  "t_max": 3.0}, until_rest=True)[0]
              for a, b in ((-5.0, -5.0), (-5.0, -3.0))]
    at_stop, at_rest = tables.rest_double([(-5.0, -5.0), (-5.0, -3.0)], double, paper=True)
    rows = _rows(at_stop)
    assert rows[0][2] != "—" and rows[1][2] == "—"  # the paper has dq10 = dq20 only
    assert len(_rows(at_rest)) == 2
    lines = tables.rest_lines([-3.0, -0.1], single, [(-5.0, -5.0), (-5.0, -3.0)], double)
    assert lines.count("\n") == 1 and "-0.1 rad/s" in lines and "(-5, -3) rad/s" in lines


def test_convergence_figure_draws():
    steps = [1e-4, 5e-5, 2e-5]
    fig = study_figures.convergence_figure({-3.0: [1e-5, 5e-6, None]}, steps,
                                           {("heun", -5.0): [1e-6, 0.0, 2e-7],
                                            ("euler", -5.0): [1e-6, 5e-7, 2e-7]},
                                           steps, [-5.0], ["heun", "euler"], 0.5e-6)
    assert len(fig.axes) == 2 and fig.axes[1].get_legend() is not None
    plt.close(fig)


# ------------------------------------------- interpretations, sensitivity, energy, conclusion

@given(st.lists(st.floats(-5e-6, 5e-6), min_size=3, max_size=3),
       st.lists(st.floats(-5e-6, 5e-6), min_size=3, max_size=3))
def test_readings_table_largest_difference(d1, d2):
    printed = {-3.0: 0.430259, -1.5: 0.474437, -0.1: 0.553072}
    times = {"a": [p + d for p, d in zip(printed.values(), d1, strict=True)],
             "b": [p + d for p, d in zip(printed.values(), d2, strict=True)]}
    table, worst = tables.readings_table(times, printed)
    rows = _rows(table)
    assert [r[0] for r in rows] == ["a", "b"]
    for row, name in zip(rows, "ab", strict=True):
        assert worst[name] == pytest.approx(max(abs(t - p) for t, p in
                                                zip(times[name], printed.values(), strict=True)))
        assert row[-1] == f"{1e6 * worst[name]:.2f}"


def test_tableaux_table_counts_the_misses():
    printed = {-5.0: 0.384001, -3.0: 0.417036}
    times = {"good": [0.3840011, 0.417036], "bad": [0.384003, 0.417036]}
    table, matches, misses = tables.tableaux_table(times, printed)
    assert matches == ["good"] and misses == {"good": 0, "bad": 1}
    assert [r[-1] for r in _rows(table)] == ["yes", "no"]


def _sens(name, low, high, elasticity=None):
    return NS(name=name, value=1.0, t_nominal=0.5, t_low=low, t_high=high,
              elasticity=elasticity, outcomes={} if low else {"tip left the bed": 2},
              swing=None if low is None else abs(high - low))


def test_sensitivity_table_and_tornado():
    results = {"single": [_sens("beta", 0.49, 0.52, -0.3), _sens("eta_h", None, 0.51)]}
    rows = _rows(tables.sensitivity_table(results, {"beta": "B", "eta_h": "E"}, 0.2))
    assert rows[0][3:6] == ["-10.000", "+20.000", "-0.3000"]
    assert rows[1][3] == "—" and rows[1][-1] == "tip left the bed: 2"
    assert tables.sensitivity_table({}, {}, 0.2) == ""
    fig = study_figures.tornado_figure(results, {"beta": "B", "eta_h": "E"}, 0.2)
    assert len(fig.axes) == 1
    plt.close(fig)


class _Audit:
    def __init__(self, shares):
        self._shares = shares
        self.t = np.linspace(0.0, 0.4, 5)
        self.kinetic = np.linspace(1.0, 0.0, 5)
        self.mechanical = np.linspace(1.0, 0.2, 5)
        self.work = {k: -s * (1 - self.kinetic) for k, s in shares.items()}
        self.total_work = sum(self.work.values())

    def shares(self):
        return self._shares


def test_energy_tables_and_figure():
    from granlib.studies.energy import TERMS

    a = _Audit(dict(zip(TERMS, (0.1, 0.2, 0.3, 0.4), strict=True)))
    assert tables.work_share(a, ("drag_h", "drag_v")) == pytest.approx(
        100 * (a.shares()["drag_h"] + a.shares()["drag_v"]))
    rows = _rows(tables.energy_shares({"single": [(-3.0, a)], "double": []}))
    assert rows == [["single", "-3.0", "1.000"] + [f"{100 * a.shares()[k]:.1f} %"
                                                   for k in TERMS]]
    for audited in ({"single": [(-3.0, a), (-1.0, a)], "double": [(-5.0, a)]},
                    {"single": [], "double": []}):
        fig = study_figures.energy_audit_figure(audited)
        assert fig is not None
        plt.close(fig)


@given(st.lists(st.one_of(st.none(), st.floats(0.0, 2.0)), max_size=5))
def test_grows_from_fastest(times):
    found = tables.grows_from_fastest(times)
    if None in times:
        assert found is None
    else:
        assert found == all(a < b for a, b in zip(times, times[1:], strict=False))


def test_conclusion_table_and_figure():
    run = NS(stopping_time=0.43, status=0, extras={"stop_kind": "rest", "rest_time": 0.9})
    rows = _rows(tables.conclusion_table({"single": ("single", {-3.0: run})}))
    assert rows[0][:3] == ["single", "-3", "0.430259"] and rows[0][-1] == "0.9000"
    rates = np.linspace(-5.0, -0.5, 10)
    fig = study_figures.conclusion_figure(rates, np.linspace(0.3, 0.6, 10), 45.0, rates,
                                          list(np.linspace(0.3, 0.6, 10)),
                                          [None] + list(np.linspace(1.0, 2.0, 9)))
    assert len(fig.axes) == 2
    plt.close(fig)


# ----------------------------------------------------------------------- the model chapters

def test_model_chapter_tables_and_phases():
    from granlib.models.double import simulate_double
    from granlib.models.single import simulate_single

    rates = [-3.0, -0.1]
    results = {m: [simulate_single(30.0, v, method=m, step=2e-5) for v in rates]
               for m in ("events", "euler")}
    table, ends = tables.single_methods(rates, ["0.430259", None], results, "2 \\times 10^{-5}")
    rows = _rows(table)
    assert rows[0][1] == "0.430259" and rows[1][1] == "—" and rows[1][3] == "—"
    assert len(_rows(ends)) == 2
    plunge, withdraw = tables.phase_durations(results["events"][0])
    assert plunge + withdraw == pytest.approx(results["events"][0].stopping_time, abs=1e-9)
    fig = study_figures.phases_figure(["-3"], [(plunge, withdraw)], "events")
    plt.close(fig)
    plt.close(study_figures.phases_figure([], [], "events"))
    pairs = [(-5.0, -5.0)]
    dres = {m: [simulate_double(75.0, 45.0, -5.0, -5.0, method=m, step=1e-5)]
            for m in ("events", "heun", "rk4")}
    table, ends = tables.double_methods(pairs, ["0.384"], dres)
    assert _rows(table)[0][:2] == ["(-5, -5)", "0.384"] and len(_rows(table)[0]) == 8
    assert len(_rows(ends)[0]) == 4
    phases = _rows(tables.double_phases(pairs, dres["events"]))
    assert len(phases) == len(dres["events"][0].phases)


def test_explore_grid_words_and_cells():
    from granlib.chapters import explore

    grid = {"stop": [[0, 0, 1], [2, 0, 1]], "dq10": [-5.0, -3.0], "dq20": [-1.0]}
    assert explore.stop_count(grid, 0) == 3 and explore.stop_count(grid, 4) == 0
    assert explore.stop_words(grid) == "3 turning point, 2 rest, 1 tip left the bed"
    assert explore.on_grid(grid, (-3.0 + 1e-12, -1.0)) and not explore.on_grid(grid, (-4.0, -1.0))
