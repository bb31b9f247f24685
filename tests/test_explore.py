"""Tests of granlib/chapters/explore.py and of the book's Explore chapter (notebooks/explore.ipynb).

The unit tests check the data the build gives the page (granlib's own results, unchanged), the
generated JavaScript's source expressions against the library's numerics, and the chapter's
parameter checks.  The browser tests (``-m browser``, run by ``make book-test``) open the chapter
in the built book, served on 127.0.0.1 as in ``tests/test_book.py``: every request off
127.0.0.1 or console error fails; sliders are moved and the stopping times shown compared with
granlib's; the in-page simulation of the single pendulum is run on every grid point and on cases
between them; the map's click is checked; a value a reader types that a field cannot take
(not a number, out of its range) must bring a visible message next to the field, in a live
region, naming the parameter and its allowed range; the double pendulum's legends must leave
the plot areas free; screenshots go to the build's ``screenshots/``.
"""

from __future__ import annotations

import json
import math
import random
import re
from pathlib import Path
from urllib.parse import urlsplit

import numpy as np
import pytest
import sympy as sp

from granlib.chapters import explore
from granlib.models import forces
from granlib.models.double import simulate_double
from granlib.models.double import validate_impact as validate_double_impact
from granlib.models.single import simulate_single
from granlib.params import DoublePendulum, ParameterError
from granlib.symbolic import _generated as gen

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "notebooks" / "explore.ipynb"
#: The page's plotting library as `make book` installs it (npm, book/plotly/package-lock.json).
PLOTLY_JS = (ROOT / "book" / "plotly" / "node_modules" / "plotly.js-cartesian-dist-min"
             / explore.PLOTLY_SCRIPT)
#: The pinned Python plotly package's full bundle: the release the cartesian one must match.
PLOTLY_FULL = Path(__import__("plotly").__file__).parent / "package_data" / "plotly.min.js"

#: Agreement required between a stopping time shown in the page and granlib's (s): the issue's.
TIME_TOL = 1e-6
#: The whole chapter (HTML, data, scripts, styles, fonts) may weigh this much (bytes): the
#: issue's 8 MB, read as 8e6 bytes.
PAGE_BUDGET = 8_000_000

DEFAULTS = dict(single_q0_range=[10.0, 70.0], single_q0_count=7, single_rate_range=[-6.0, -0.1],
                single_rate_count=60, double_rate_range=[-7.0, -1.0], double_rate_count=25,
                double_q10=75.0, double_q20=45.0, curve_samples=80, jobs=2)


# -- the data -------------------------------------------------------------------------------

def _release(header):
    found = re.search(r"plotly\.js (?:\(cartesian - minified\) )?v(\d+\.\d+\.\d+)", header)
    assert found, header
    return found.group(1)


def test_the_pages_plotly_is_the_pinned_release_with_the_traces_it_draws():
    # the npm lock pins the cartesian bundle of the plotly.js release the Python package ships
    lock = json.loads((ROOT / "book" / "plotly" / "package-lock.json").read_text())
    pinned = lock["packages"]["node_modules/plotly.js-cartesian-dist-min"]
    full = _release(PLOTLY_FULL.read_text()[:300])
    assert pinned["version"] == full and pinned["integrity"].startswith("sha512-")
    manifest = json.loads((ROOT / "book" / "plotly" / "package.json").read_text())
    assert manifest["dependencies"] == {"plotly.js-cartesian-dist-min": full}
    # every trace type the page's script asks for is one the cartesian bundle registers
    script = (ROOT / "book" / "_static" / "explore.js").read_text()
    traces = set(re.findall(r"type: \"(scatter|heatmap|bar|contour|histogram\w*)\"", script))
    assert traces == {"scatter", "heatmap"}
    if PLOTLY_JS.exists():  # (installed by make book)
        bundle = PLOTLY_JS.read_text()
        assert _release(bundle[:300]) == full
        for trace in traces:
            assert f'moduleType:"trace",name:"{trace}"' in bundle, trace


def test_single_grid_is_granlib():
    grid = explore.single_grid([20.0, 60.0], [-4.0, -0.5], jobs=1)
    assert grid["q0"] == [20.0, 60.0] and grid["dq0"] == [-4.0, -0.5]
    for i, q0 in enumerate(grid["q0"]):
        for j, dq0 in enumerate(grid["dq0"]):
            r = simulate_single(q0, dq0)
            assert grid["t_stop"][i][j] == r.stopping_time
            kind = explore.STOP_KINDS[grid["stop"][i][j]]
            expected = r.extras["stop_kind"] if r.status == 0 else "tip left the bed"
            assert kind == expected, (q0, dq0, kind, expected)


def test_single_grid_in_processes_equals_one_process():
    axes = ([30.0, 50.0], [-3.0, -1.0, -0.2])
    assert explore.single_grid(*axes, jobs=2) == explore.single_grid(*axes, jobs=1)


@pytest.fixture(scope="module")
def small_grid():
    """A 2 x 2 double-pendulum grid; (-1, +3) lifts the tip at impact: a cell with no
    impact, not an error."""
    return explore.double_grid([-5.0, -1.0], [-5.0, 3.0], samples=40, jobs=1)


def test_double_grid_is_granlib(small_grid):
    grid = small_grid
    assert grid["no_impact"] == [[False, False], [False, True]]
    assert grid["t_stop"][1][1] is None and grid["curve"][1][1] is None
    curves = explore.unpack_curves(grid["curves"], grid["curve_count"], 4, 40)
    assert grid["curve_count"] == 3
    for i, b in enumerate(grid["dq20"]):
        for j, a in enumerate(grid["dq10"]):
            if grid["no_impact"][i][j]:
                continue
            r = simulate_double(75.0, 45.0, a, b)
            assert grid["t_stop"][i][j] == r.stopping_time
            assert [p[0] for p in grid["phases"][i][j]] == [p.end for p in r.phases]
            assert [explore.REGIME_CODES[p.regime] for p in r.phases] == [
                p[1] for p in grid["phases"][i][j]]
            ts = np.linspace(0.0, r.stopping_time, 40)
            y = r.sol(ts)
            exact = [np.degrees(y[0]), np.degrees(y[1]), y[2], y[3]]
            for got, want in zip(curves[grid["curve"][i][j]], exact, strict=True):
                assert np.max(np.abs(got - want)) <= np.ptp(want) / 131070 * (1 + 1e-9) + 1e-12


def test_still_map_is_the_grid(small_grid):
    import matplotlib.pyplot as plt

    grid = small_grid
    paper = explore.paper_cases()["double"]  # (-5, -5), (-3, -3), (-1, -1)
    fig = explore.map_figure(grid, mark=(-5.0, -5.0), paper=paper)
    ax = fig.axes[0]
    shown = np.ma.filled(ax.collections[0].get_array(), np.nan).reshape(2, 2)
    want = np.array([[np.nan if v is None else v for v in row] for row in grid["t_stop"]])
    assert np.array_equal(shown, want, equal_nan=True)
    stars, square = ax.lines
    assert list(zip(stars.get_xdata(), stars.get_ydata(), strict=True)) == [(-5.0, -5.0)]
    assert (square.get_xdata()[0], square.get_ydata()[0]) == (-5.0, -5.0)
    plt.close(fig)
    with pytest.raises(ParameterError, match="not a rate of the grid"):
        explore.map_figure(grid, mark=(-4.0, -5.0))


def test_still_case_is_the_grid_cell(small_grid):
    import matplotlib.pyplot as plt

    grid = small_grid
    fig = explore.case_figure(grid, -1.0, -5.0)
    ax_q, ax_dq, ax_regime = fig.axes[:3]
    r = simulate_double(75.0, 45.0, -1.0, -5.0)
    t = np.linspace(0.0, r.stopping_time, 40)
    q1 = ax_q.lines[0]
    assert np.allclose(q1.get_xdata(), t)
    assert np.max(np.abs(q1.get_ydata() - np.degrees(r.sol(t)[0]))) < 1e-3  # 16 bits
    assert np.max(np.abs(ax_dq.lines[1].get_ydata() - r.sol(t)[3])) < 1e-3
    bars = ax_regime.collections
    assert len(bars) == len(r.phases)
    colours = [explore.REGIME_COLOURS[p.regime] for p in r.phases]
    assert [matplotlib_colour(b.get_facecolor()[0]) for b in bars] == colours
    assert f"{r.stopping_time:.6f} s" in fig.get_suptitle()
    plt.close(fig)
    with pytest.raises(ParameterError, match="no impact"):
        explore.case_figure(grid, -1.0, 3.0)
    with pytest.raises(ParameterError, match="not a rate of the grid"):
        explore.case_figure(grid, -2.0, -5.0)


def matplotlib_colour(rgba) -> str:
    from matplotlib.colors import to_hex
    return to_hex(rgba)


def test_still_regime_colours_are_the_page_s():
    js = (ROOT / "book" / "_static" / "explore.js").read_text()
    block = re.search(r"const REGIMES = \[(.*?)\];", js, re.S).group(1)
    page = dict(re.findall(r'\["([^"]+)", "(#[0-9a-f]{6})"\]', block))
    assert page == explore.REGIME_COLOURS
    assert set(page) == set(explore.REGIME_CODES)


def test_packed_curves_restore_within_half_a_step():
    rng = np.random.default_rng(5)
    curves = [np.vstack([np.cumsum(rng.normal(size=60)), np.full(60, 1.5),
                         np.sin(np.linspace(0, 9, 60)), rng.normal(size=60) * 1e3])
              for _ in range(7)]
    back = explore.unpack_curves(explore.pack_curves(curves), 7, 4, 60)
    for got, want in zip(back, curves, strict=True):
        span = np.ptp(want, axis=1, keepdims=True)
        assert np.all(np.abs(got - want) <= span / 131070 * (1 + 1e-9) + 1e-15)


def test_single_curves_are_the_dense_output_to_the_digits_asked():
    cases = [(30.0, -3.0), (70.0, -0.1)]  # the paper's case and a run without a stop
    full = explore.single_curves(cases, samples=40)
    short = explore.single_curves(cases, samples=40, significant=6)
    for case, a, b in zip(cases, full, short, strict=True):
        r = simulate_single(*case)
        assert a["t_stop"] == b["t_stop"] == r.stopping_time  # never rounded
        end = r.stopping_time if r.stopping_time is not None else float(r.t[-1])
        ts = np.linspace(0.0, end, 40)
        y = r.sol(ts)
        assert a["t"] == ts.tolist()  # 17 digits keep every bit
        assert a["q"] == np.degrees(y[0]).tolist() and a["dq"] == y[1].tolist()
        for key, want in (("t", ts), ("q", np.degrees(y[0])), ("dq", y[1])):
            got = np.array(b[key])
            assert np.all(np.abs(got - want) <= 5e-6 * np.abs(want) + 1e-300)
            # what the page's JSON prints (the shortest repr): six digits at most
            assert all(len(repr(abs(v)).split("e")[0].replace(".", "").strip("0")) <= 6
                       for v in b[key])


def test_the_page_s_grid_rounds_its_phase_ends_only(small_grid):
    page = explore.for_page(small_grid)
    assert {k: v for k, v in page.items() if k != "phases"} == \
        {k: v for k, v in small_grid.items() if k != "phases"}
    for row, page_row in zip(small_grid["phases"], page["phases"], strict=True):
        for cell, page_cell in zip(row, page_row, strict=True):
            if cell is None:
                assert page_cell is None
                continue
            assert [c for _, c in cell] == [c for _, c in page_cell]
            for (t, _), (u, _) in zip(cell, page_cell, strict=True):
                assert abs(u - t) <= 5e-7 * abs(t) and len(repr(u).replace("0.", "")) <= 9
    assert explore.for_page(small_grid, 17)["phases"] == [
        [None if c is None else [list(p) for p in c] for c in row] for row in small_grid["phases"]]
    with pytest.raises(ParameterError, match="significant"):
        explore.for_page(small_grid, 0)


@pytest.mark.parametrize("significant", [0, 18, 2.5, "6"])
def test_single_curves_reject_bad_digits(significant):
    with pytest.raises(ParameterError, match="significant"):
        explore.single_curves([(30.0, -3.0)], significant=significant)


@pytest.mark.parametrize("values", [np.linspace(-3, 7, 50), np.full(5, 2.5), np.array([1.0])])
def test_quantize_restores_within_half_a_step(values):
    low, high, data = explore.quantize(values)
    back = explore.dequantize(low, high, data)
    assert back.shape == values.shape
    assert np.max(np.abs(back - values)) <= (high - low) / 131070 * (1 + 1e-12)
    assert back[np.argmin(values)] == low and back[np.argmax(values)] == high


def test_axis_values_hit_typed_values():
    values = explore.axis_values(-6.0, -0.1, 60)
    assert len(values) == 60 and -3.0 in values and -1.5 in values and -0.1 in values


# -- the generated JavaScript: its expressions are the library's ----------------------------

def _lambdas(functions):
    return {name: (args, sp.lambdify([sp.Symbol(a, real=True) for a in args],
                                     [e for _, e in outputs], "math"))
            for name, args, outputs in functions}


def test_generated_model_is_the_library_model():
    rng = random.Random(12)
    f = _lambdas(explore._single_equations())
    for _ in range(50):
        q, dq, q0 = rng.uniform(-1.2, 1.2), rng.uniform(-6, 6), rng.uniform(0.1, 1.4)
        m, L, g = rng.uniform(1, 20), rng.uniform(0.1, 2), 9.8
        np.testing.assert_allclose(f["kinematics"][1](q, dq, L, q0),
                                   gen.single_kinematics(q, dq, L, q0), rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(f["dynamics"][1](q, dq, m, L, q0, g),
                                   gen.single_dynamics(q, dq, m, L, q0, g), rtol=1e-13,
                                   atol=1e-15)


def test_generated_double_model_is_the_library_model():
    rng = random.Random(13)
    f = _lambdas(explore._double_equations())
    for _ in range(30):
        y = (rng.uniform(-1.2, 1.5), rng.uniform(-1.2, 1.5), rng.uniform(-8, 8),
             rng.uniform(-8, 8))
        lengths = (0.3, 0.5, rng.uniform(0.5, 1.5), rng.uniform(0.3, 1.3))
        np.testing.assert_allclose(f["kinematics"][1](*y, *lengths),
                                   gen.double_kinematics(*y, *lengths), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(f["velocity_jacobian"][1](*y, *lengths),
                                   gen.double_velocity_jacobian(*y, *lengths), rtol=1e-12,
                                   atol=1e-14)
        pars = (1.0, 1.0, 0.3, 0.5, lengths[2], lengths[3], 9.8)
        np.testing.assert_allclose(f["dynamics"][1](*y, *pars), gen.double_dynamics(*y, *pars),
                                   rtol=1e-12, atol=1e-14)
    js = explore.double_model_js()
    for name in ("kinematics", "dynamics", "velocity_jacobian"):
        assert re.search(rf"^  {name}: function \(", js, re.M), name
    params = json.loads(re.search(r"params: (\{.*\}),", js).group(1))
    assert params["threshold"] == 2e-3 and params["t_max"] == 1.0 and params["L1"] == 0.3


@pytest.mark.parametrize("sgn_z, name", [(1.0, "force_plunging"), (-1.0, "force_withdrawing"),
                                         (0.0, "force_level")])
def test_generated_force_law_is_resistance_force(sgn_z, name):
    rng = random.Random(7)
    law = _lambdas(explore._force_equations())[name][1]
    for _ in range(50):
        sx = rng.choice([-1.0, 1.0])
        args = dict(sgn_x=sx, v_x=rng.uniform(-3, 3), v_z=rng.uniform(-3, 3),
                    z_tip=rng.uniform(1e-4, 0.3), q=rng.uniform(-1.2, 1.2))
        coeffs = (0.0254, 2460.0, 9.8, 1569.7, 2.43, 10.0, 1.4, 0.5, 1.7)
        tan_q, cos_q = math.tan(args["q"]), math.cos(args["q"])
        got = law(sx, args["v_x"], args["v_z"], args["z_tip"], tan_q, cos_q, *coeffs)
        want = forces.resistance_force(sx, sgn_z, args["v_x"], args["v_z"], args["z_tip"],
                                       tan_q, cos_q, *coeffs)
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-15)


def test_model_js_defines_every_function_and_the_paper_parameters():
    js = explore.single_model_js()
    for name in ("kinematics", "dynamics", "force_plunging", "force_withdrawing", "force_level",
                 "static_bounds"):
        assert re.search(rf"^  {name}: function \(", js, re.M), name
    params = json.loads(re.search(r"params: (\{.*\}),", js).group(1))
    assert params["m"] == 10.0 and params["L"] == 0.5 and params["eta_vw"] == 0.5
    # pi/4 of the immersed volume at full precision, not the printer's 15 digits
    assert repr(math.pi / 4) in js and "0.785398163397448*" not in js


def test_page_html_names_no_other_host_and_keeps_its_script_closed():
    data = {"single": {"note": "</script><script>alert(1)</script>"}}
    html = explore.page_html(data, explore.single_model_js())
    assert "http:" not in html and "https:" not in html and "//" not in re.sub(
        r"<script>.*?</script>", "", html, flags=re.S).replace("../_static", "")
    block = re.search(r'<script type="application/json" id="granlib-explore-data">(.*?)</script>',
                      html, re.S).group(1)
    assert json.loads(block) == data
    for name in explore.SECTIONS:
        assert f'id="explore-{name}"' in explore.section_html(name)
    with pytest.raises(ParameterError, match="name must be one of"):
        explore.section_html("other")


def test_page_data_rejects_nan():
    with pytest.raises(ValueError):
        explore.page_html({"x": float("nan")}, "")


# -- the chapter's parameters ---------------------------------------------------------------

def test_default_parameters_meet_the_issue():
    p = explore.check_parameters(DEFAULTS)
    assert p["single_rate_count"] >= 60 and p["single_q0_count"] >= 7
    assert p["double_rate_count"] >= 25


@pytest.mark.parametrize("name, value, message", [
    ("single_q0_range", [10.0, 95.0], r"single_q0_range\[1\] must be in \[1, 89\] deg"),
    ("single_q0_range", 30.0, "single_q0_range must be a pair"),
    ("single_rate_range", [-1.0, -3.0], "single_rate_range must be .* start < stop"),
    ("single_rate_range", [-3.0, 0.5], r"single_rate_range\[1\] must be in \[-20, -0.01\]"),
    ("single_rate_count", 500, r"single_rate_count must be .*\[2, 200\]"),
    ("double_rate_count", 1, r"double_rate_count must be .*\[2, 60\]"),
    ("double_q10", 90.0, r"double_q10 must be in \[30, 85\] deg"),
    ("double_rate_range", [-12.0, -1.0], r"double_rate_range\[0\] must be in \[-10, 5\] rad/s"),
    ("curve_samples", 2.5, r"curve_samples must be an integer in \[20, 400\]"),
    ("jobs", 0, r"jobs must be an integer in \[1, 64\]"),
    ("colour", "red", "unknown parameter 'colour'"),
])
def test_bad_parameter_is_one_line_naming_it(name, value, message):
    with pytest.raises(ParameterError, match=message) as info:
        explore.check_parameters(dict(DEFAULTS, **{name: value}))
    assert "\n" not in str(info.value)


# -- the stored chapter ---------------------------------------------------------------------

def _stored_data() -> dict:
    nb = json.loads(NOTEBOOK.read_text())
    for cell in nb["cells"]:
        for out in cell.get("outputs", []):
            html = "".join(out.get("data", {}).get("text/html", ""))
            found = re.search(r'id="granlib-explore-data">(.*?)</script>', html, re.S)
            if found:
                return json.loads(found.group(1))
    raise AssertionError("notebooks/explore.ipynb stores no page data")


def test_stored_chapter_shows_granlib_values():
    data = _stored_data()
    single, double = data["single"], data["double"]
    assert len(single["q0"]) >= 7 and len(single["dq0"]) >= 60
    assert len(double["dq10"]) >= 25 and len(double["dq20"]) >= 25
    rng = random.Random(3)
    for _ in range(4):
        i, j = rng.randrange(len(single["q0"])), rng.randrange(len(single["dq0"]))
        r = simulate_single(single["q0"][i], single["dq0"][j])
        assert single["t_stop"][i][j] == pytest.approx(r.stopping_time, abs=1e-9) if (
            r.stopping_time is not None) else single["t_stop"][i][j] is None
    for _ in range(2):
        i, j = rng.randrange(len(double["dq20"])), rng.randrange(len(double["dq10"]))
        r = simulate_double(double["q10"], double["q20"], double["dq10"][j], double["dq20"][i])
        assert double["t_stop"][i][j] == pytest.approx(r.stopping_time, abs=1e-9)


# ===========================================================================================
# In the browser
# ===========================================================================================

browser_only = pytest.mark.browser

# the book's browser-test conventions: Chromium launched as tests/test_book.py launches it
from test_book import browser  # noqa: E402, F401  (a fixture)


@pytest.fixture(scope="module")
def explore_page(browser):  # noqa: F811 (the fixture imported above)
    """The chapter opened at 1280 px in a fresh context: (page, problems, sizes)."""
    from test_book import HTML, SCREENSHOTS, serve  # the book's browser-test conventions

    if not (HTML / "notebooks" / "explore.html").exists():
        from test_book import _unavailable
        _unavailable(f"the book is not built ({HTML / 'notebooks/explore.html'} missing)")
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    with serve(HTML) as url:
        context = browser.new_context(viewport={"width": 1280, "height": 900})
        problems, sizes = [], {}

        def route(r):
            if urlsplit(r.request.url).hostname == "127.0.0.1" or r.request.url.startswith(
                    ("data:", "blob:")):
                r.continue_()
            else:
                problems.append(f"request to another host: {r.request.url}")
                r.abort()

        context.route("**/*", route)
        page = context.new_page()
        page.on("console", lambda m: m.type in ("error", "assert")
                and problems.append(f"console {m.type}: {m.text}"))
        page.on("pageerror", lambda e: problems.append(f"script error: {e}"))
        page.on("requestfailed", lambda r: problems.append(f"failed request: {r.url}"))

        def response(r):
            if r.status >= 400:
                problems.append(f"HTTP {r.status}: {r.url}")
            else:
                try:
                    sizes[r.url] = len(r.body())
                except Exception:  # a redirect has no body
                    pass

        page.on("response", response)
        page.goto(url + "notebooks/explore.html", wait_until="networkidle", timeout=60_000)
        page.wait_for_function("""() => ['single', 'double', 'map'].every(n =>
            document.getElementById('explore-' + n).dataset.status === 'ready')""",
                               timeout=30_000)
        yield page, problems, sizes, SCREENSHOTS
        context.close()


def _set(page, ident, value):
    """Move slider ``ident`` to ``value`` as a reader's drag does (input event)."""
    page.evaluate("""([id, v]) => { const e = document.getElementById(id); e.value = v;
                     e.dispatchEvent(new Event('input', {bubbles: true})); }""", [ident, value])


def _text(page, ident) -> str:
    return page.inner_text(f"#{ident}")


def _seconds(text: str) -> float | None:
    return None if text.strip() == "none" else float(text.replace(" s", ""))


def _trace(page, ident, k=-1):
    return page.evaluate("([id, k]) => { const d = document.getElementById(id).data; "
                         "return Array.from(d[k < 0 ? d.length + k : k].y); }", [ident, k])


@browser_only
def test_single_sliders_show_granlib_stopping_times(explore_page):
    page, problems, _, shots = explore_page
    data = page.evaluate("() => window.granlibExplore.data.single")
    # a turning point, a rest and a tip that leaves the bed, each at a grid point
    chosen = {}
    for i, q0 in enumerate(data["q0"]):
        for j, dq0 in enumerate(data["dq0"]):
            chosen.setdefault(data["stop"][i][j], (q0, dq0))
    assert {0, 1, 2} <= set(chosen), chosen
    before = _trace(page, "single-q")
    for _, (q0, dq0) in sorted(chosen.items()):
        _set(page, "single-q0", q0)
        _set(page, "single-dq0", dq0)
        r = simulate_single(q0, dq0)
        shown = _seconds(_text(page, "single-t-stop"))
        kind = _text(page, "single-stop-kind")
        want_kind = r.extras["stop_kind"] if r.status == 0 else "tip left the bed"
        assert kind == want_kind, (q0, dq0, kind, want_kind)
        if r.stopping_time is None:
            assert shown is None, (q0, dq0, shown)
        else:
            assert abs(shown - r.stopping_time) <= TIME_TOL, (q0, dq0, shown, r.stopping_time)
            build = _seconds(_text(page, "single-t-stop-granlib"))
            assert abs(build - r.stopping_time) <= 1e-9
        after = _trace(page, "single-q")
        assert after != before, f"q(t) did not change for q0 = {q0}, q0' = {dq0}"
        before = after
    # the number box moves the slider too (typed value, then Enter)
    page.fill("#single-dq0-value", "-2.5")
    page.press("#single-dq0-value", "Enter")
    assert page.input_value("#single-dq0") == "-2.5"
    r = simulate_single(chosen[2][0], -2.5)
    shown = _seconds(_text(page, "single-t-stop"))
    assert (shown is None) == (r.stopping_time is None)
    assert shown is None or abs(shown - r.stopping_time) <= TIME_TOL
    # the time slider moves the drawing
    _set(page, "single-q0", 30.0)
    _set(page, "single-dq0", -3.0)
    rod_end = page.evaluate("() => document.getElementById('single-drawing').data[0].x[1]")
    _set(page, "single-time", 0.1)
    rod_mid = page.evaluate("() => document.getElementById('single-drawing').data[0].x[1]")
    title = page.evaluate("() => document.getElementById('single-drawing').layout.title.text")
    shown_t = float(re.search(r"t = ([0-9.]+) s", title).group(1))
    step = float(page.evaluate("() => document.getElementById('single-time').step"))
    assert rod_mid != rod_end and abs(shown_t - 0.1) <= step + 5e-4, (title, step)
    page.evaluate("() => { document.activeElement.blur(); window.scrollTo(0, 0); }")
    page.screenshot(path=str(shots / "explore-single-1280.png"), full_page=True)
    assert not problems, problems


@browser_only
def test_page_simulation_agrees_with_granlib_everywhere(explore_page):
    """The single pendulum simulated in the page: every grid point against the build's exact
    values, and cases between grid points against granlib run here."""
    page, problems, _, _ = explore_page
    grid = page.evaluate("""() => { const g = window.granlibExplore.data.single;
        const out = [];
        g.q0.forEach((q0, i) => g.dq0.forEach((dq0, j) => {
            const r = window.granlibExplore.simulateSingle(q0, dq0);
            out.push([g.t_stop[i][j], r.tStop, g.stop[i][j], r.stop]);
        }));
        return out; }""")
    assert len(grid) >= 420
    worst = 0.0
    for build, page_time, build_stop, page_stop in grid:
        assert build_stop == page_stop
        assert (build is None) == (page_time is None)
        if build is not None:
            worst = max(worst, abs(build - page_time))
    assert worst <= TIME_TOL, worst
    rng = random.Random(12)
    data = page.evaluate("() => window.granlibExplore.data.single")
    cases = [(round(rng.uniform(data["q0"][0], data["q0"][-1]), 3),
              round(rng.uniform(data["dq0"][0], data["dq0"][-1]), 4)) for _ in range(30)]
    shown = page.evaluate("cases => cases.map(([q, v]) => { const r = window.granlibExplore"
                          ".simulateSingle(q, v); return [r.tStop, r.stop]; })", cases)
    for (q0, dq0), (t, stop) in zip(cases, shown, strict=True):
        r = simulate_single(q0, dq0)
        assert (t is None) == (r.stopping_time is None), (q0, dq0)
        if t is not None:
            assert abs(t - r.stopping_time) <= TIME_TOL, (q0, dq0, t, r.stopping_time)
        want = explore.STOP_KINDS[explore._stop_code(r)]
        assert explore.STOP_KINDS[stop] == want, (q0, dq0)
    assert not problems, problems


@browser_only
def test_double_page_simulation_agrees_with_granlib_everywhere(explore_page):
    """The double pendulum simulated in the page: a quarter of the grid's points against the
    build's exact values (stopping time, stop kind), and cases of other angles and rates over
    the sliders' extent against granlib run here (stopping time, stop kind, the regimes)."""
    page, problems, _, _ = explore_page
    grid = page.evaluate("""() => { const g = window.granlibExplore.data.double;
        const out = [];
        g.dq20.forEach((b, i) => g.dq10.forEach((a, j) => {
            // every other point each way (a quarter of the grid: some 50 ms a case)
            if (g.no_impact[i][j] || i % 2 || j % 2) return;
            const r = window.granlibExplore.simulateDouble(g.q10, g.q20, a, b);
            out.push([g.t_stop[i][j], r.tStop, g.stop[i][j], r.stop]);
        }));
        return out; }""")
    assert len(grid) >= 13 * 13
    worst = 0.0
    for build, page_time, build_stop, page_stop in grid:
        assert build_stop == page_stop and (build is None) == (page_time is None)
        if build is not None:
            worst = max(worst, abs(build - page_time))
    assert worst <= TIME_TOL, worst
    rng = random.Random(5)
    cases = []
    while len(cases) < 20:
        case = (round(rng.uniform(*explore.PAGE_Q10_RANGE), 2),
                round(rng.uniform(*explore.PAGE_Q20_RANGE), 2),
                round(rng.uniform(*explore.PAGE_RATE_RANGE), 3),
                round(rng.uniform(*explore.PAGE_RATE_RANGE), 3))
        try:
            validate_double_impact(*case, DoublePendulum())
        except ParameterError:
            continue
        cases.append(case)
    shown = page.evaluate("cases => cases.map(c => { const r = window.granlibExplore"
                          ".simulateDouble(...c); return [r.tStop, r.stop, "
                          "r.phases.map(p => p.regime)]; })", cases)
    for case, (t, stop, regimes) in zip(cases, shown, strict=True):
        r = simulate_double(*case)
        assert (t is None) == (r.stopping_time is None), case
        if t is not None:
            assert abs(t - r.stopping_time) <= TIME_TOL, (case, t, r.stopping_time)
        assert explore.STOP_KINDS[stop] == explore.STOP_KINDS[explore._stop_code(r)], case
        assert regimes == [p.regime for p in r.phases], (case, regimes)
    assert not problems, problems


@browser_only
def test_double_sliders_and_map_show_granlib_cases(explore_page):
    page, problems, _, shots = explore_page
    g = page.evaluate("() => window.granlibExplore.data.double")
    assert float(page.input_value("#double-q10")) == g["q10"]
    before = _trace(page, "double-dq", -1)
    for a, b in ((g["dq10"][2], g["dq20"][20]), (g["dq10"][-1], g["dq20"][0])):
        _set(page, "double-dq10", a)
        _set(page, "double-dq20", b)
        r = simulate_double(g["q10"], g["q20"], a, b)
        shown = _seconds(_text(page, "double-t-stop"))
        assert abs(shown - r.stopping_time) <= TIME_TOL, (a, b, shown, r.stopping_time)
        build = _seconds(_text(page, "double-t-stop-granlib"))
        assert abs(build - r.stopping_time) <= 1e-9, (a, b, build, r.stopping_time)
        assert _text(page, "double-stop-kind") == r.extras["stop_kind"]
        regimes = page.evaluate("() => Array.from(document.querySelectorAll("
                                "'#double-timeline span')).map(s => s.dataset.regime)")
        assert regimes == [p.regime for p in r.phases]
        # granlib's exact curves drawn under the page's on a grid point
        assert page.evaluate("() => document.getElementById('double-q').data.length") == 4
        after = _trace(page, "double-dq", -1)
        assert after != before
        before = after
    # another case, between grid points and at other angles: simulated in the page only
    case = (62.5, 31.0, -3.37, -1.91)
    for ident, value in zip(("double-q10", "double-q20", "double-dq10", "double-dq20"), case,
                            strict=True):
        _set(page, ident, value)
    r = simulate_double(*case)
    assert page.get_attribute("#double-readout", "data-on-grid") == "no"
    shown = _seconds(_text(page, "double-t-stop"))
    assert (shown is None) == (r.stopping_time is None)
    assert shown is None or abs(shown - r.stopping_time) <= TIME_TOL, (shown, r.stopping_time)
    assert page.evaluate("() => document.getElementById('double-q').data.length") == 2
    # rates that lift the tip: no impact, said so
    _set(page, "double-dq10", 3.0)
    _set(page, "double-dq20", 3.0)
    assert _text(page, "double-stop-kind") == "no impact"
    _set(page, "double-dq10", -4.0)
    _set(page, "double-dq20", -2.0)
    # the time slider moves the drawing
    drawing_title = "() => document.getElementById('double-drawing').layout.title.text"
    title = page.evaluate(drawing_title)
    _set(page, "double-time", 0.05)
    assert page.evaluate(drawing_title) != title
    # a click on a cell of the map loads that case (at the map's angles)
    a, b = g["dq10"][5], g["dq20"][17]
    page.locator("#double-map").scroll_into_view_if_needed()
    x, y = page.evaluate("""([a, b]) => { const gd = document.getElementById('double-map');
        const r = gd.querySelector('.nsewdrag').getBoundingClientRect();
        const xa = gd._fullLayout.xaxis, ya = gd._fullLayout.yaxis;
        return [r.left + xa.d2p(a), r.top + ya.d2p(b)]; }""", [a, b])
    page.mouse.move(x, y)
    page.mouse.click(x, y)
    page.wait_for_function("([a, b]) => Math.abs(+document.getElementById('double-dq10').value"
                           " - a) < 1e-9 && Math.abs(+document.getElementById('double-dq20')"
                           ".value - b) < 1e-9", arg=[a, b], timeout=5_000)
    assert float(page.input_value("#double-q10")) == g["q10"]
    assert float(page.input_value("#double-q20")) == g["q20"]
    r = simulate_double(g["q10"], g["q20"], a, b)
    assert abs(_seconds(_text(page, "double-t-stop")) - r.stopping_time) <= TIME_TOL
    assert abs(_seconds(_text(page, "double-t-stop-granlib")) - r.stopping_time) <= 1e-9
    marker = page.evaluate("() => { const d = document.getElementById('double-map').data[1];"
                           " return [d.x[0], d.y[0]]; }")
    assert marker == [a, b]
    page.evaluate("() => { document.activeElement.blur(); window.scrollTo(0, 0); }")
    page.screenshot(path=str(shots / "explore-map-click-1280.png"), full_page=True)
    assert not problems, problems


# -- typed values: a reader types what the field cannot take ---------------------------------

_NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def typed_value_problems(page, ident: str, typed: str) -> list[str]:
    """What goes wrong when a reader types ``typed`` into the number box of slider ``ident``
    (``#<ident>-value``) and presses Enter: unless the value is taken as typed, a visible
    message next to the field (in its row, or named by its aria-describedby), in a live region,
    must name the parameter (its label) and its allowed range (the slider's min and max)."""
    box = f"#{ident}-value"
    before = page.evaluate("""id => { const r = document.getElementById(id);
        const label = document.querySelector(`label[for="${id}"]`);
        return {min: +r.min, max: +r.max, value: +r.value,
                label: (label ? label.innerText : r.getAttribute('aria-label') || id).trim()};
    }""", ident)
    page.fill(box, typed)
    page.press(box, "Enter")
    after = page.evaluate(r"""box => {
        const b = document.querySelector(box);
        const row = b.closest('.explore-control') || b.parentElement;
        const described = (b.getAttribute('aria-describedby') || '').split(/\s+/)
            .map(i => i && document.getElementById(i)).filter(Boolean);
        const candidates = Array.from(new Set([
            ...row.querySelectorAll('[aria-live], [role="status"], [role="alert"]'),
            ...described]));
        const seen = candidates.filter(e => e.innerText.trim()
            && e.checkVisibility({visibilityProperty: true, opacityProperty: true})
            && e.getBoundingClientRect().width > 1 && e.getBoundingClientRect().height > 1);
        const live = e => !!e.closest('[aria-live]:not([aria-live="off"]), [role="status"], '
                                      + '[role="alert"]');
        return {box: b.value, messages: seen.map(e => ({text: e.innerText.trim(), live: live(e)}))};
    }""", box)
    label, what = before["label"], f"typing {typed!r} into {before['label']!r}"
    try:
        taken = float(typed.replace("\u2212", "-"))
    except ValueError:
        taken = None
    if taken is not None and before["min"] <= taken <= before["max"] and after["box"] and abs(
            float(after["box"]) - taken) < 1e-12:
        return []  # taken as typed: nothing to say
    if not after["messages"]:
        return [f"{what} left no visible message next to the field (the box shows "
                f"{after['box']!r})"]
    problems = []
    text = " ".join(m["text"] for m in after["messages"])
    if not any(m["live"] for m in after["messages"]):
        problems.append(f"{what}: the message is not in a live region (aria-live)")
    if label.lower() not in text.lower():
        problems.append(f"{what}: the message does not name the parameter: {text!r}")
    # each number as written, and how far it may be from what it rounds (0.4744 for 0.474437)
    numbers = [(float(x), 0.5 * 10.0 ** -len(x.partition(".")[2].partition("e")[0]) + 1e-12)
               for x in _NUMBER.findall(text.replace("\u2212", "-"))]
    if not any(abs(x - before["min"]) <= tol for x, tol in numbers) or not any(
            abs(x - before["max"]) <= tol for x, tol in numbers):
        problems.append(f"{what}: the message does not give the allowed range "
                        f"{before['min']:g} to {before['max']:g}: {text!r}")
    return problems


#: What a reader may type that a field cannot take: not a number, NaN, nothing, a rate below
#: the range, an angle above it, on both pendulums.
BAD_VALUES = [("single-dq0", "abc"), ("single-dq0", "nan"), ("single-dq0", "-10"),
              ("single-q0", "95"), ("single-q0", ""), ("double-dq10", "-12"),
              ("double-q10", "20"), ("double-q20", "nan"), ("single-time", "5")]


@browser_only
@pytest.mark.parametrize("ident, typed", BAD_VALUES)
def test_typed_value_out_of_range_is_said(explore_page, ident, typed):
    page, problems, _, shots = explore_page
    found = typed_value_problems(page, ident, typed)
    if (ident, typed) == BAD_VALUES[0]:
        page.evaluate("id => document.getElementById(id).scrollIntoView({block: 'center'})",
                      f"{ident}-value")
        page.screenshot(path=str(shots / "explore-typed-value-1280.png"))
    # the box shows a value the slider has: the one kept or the nearest allowed
    box, slider = page.input_value(f"#{ident}-value"), page.input_value(f"#{ident}")
    assert box and abs(float(box) - float(slider)) < 1e-3, (box, slider)
    # a value the field takes clears the message
    _set(page, ident, float(slider))
    left = page.evaluate("id => Array.from(document.getElementById(id + '-value')"
                         ".closest('.explore-control').querySelectorAll('[aria-live]'))"
                         ".map(e => e.innerText.trim()).join(' ')", ident)
    assert not found, "; ".join(found)
    assert not left, f"a message stays after the slider moved: {left!r}"
    assert not problems, problems


#: A field as the chapter had it before: the typed value clamped or reverted without a word
#: (SAY empty), or with a message that names neither the parameter nor the range.
SILENT_FIELD = """<!DOCTYPE html><html><head><meta charset="utf-8"></head><body>
<div class="explore-control"><label for="rate">impact rate q̇₀</label>
<input type="range" id="rate" min="-6" max="-0.1" step="0.01" value="-3">
<input type="text" id="rate-value" value="-3"><p id="note" aria-live="polite"></p></div>
<script>
  const range = document.getElementById("rate"), box = document.getElementById("rate-value");
  box.addEventListener("change", () => {
    const v = +box.value;
    if (Number.isFinite(v)) range.value = Math.min(Math.max(v, -6), -0.1);
    box.value = range.value;
    SAY
  });
</script></body></html>"""


@browser_only
@pytest.mark.parametrize("say", ["", "document.getElementById('note').textContent = 'Invalid.';",
                                 "document.getElementById('note').textContent = "
                                 "'impact rate q̇₀: invalid';"])
def test_typed_value_check_catches_a_silent_field(browser, say):  # noqa: F811
    context = browser.new_context(viewport={"width": 1280, "height": 900})
    try:
        page = context.new_page()
        page.set_content(SILENT_FIELD.replace("SAY", say))
        found = [typed_value_problems(page, "rate", typed) for typed in ("-10", "abc")]
        assert typed_value_problems(page, "rate", "-2.5") == []
    finally:
        context.close()
    assert all(found), found


# -- the double pendulum's legends ----------------------------------------------------------

_LEGEND_OVER_PLOT_JS = r"""id => {
    const gd = document.getElementById(id);
    const legend = gd.querySelector('.legend'), plot = gd.querySelector('.nsewdrag');
    if (!legend || !plot) return null;
    const a = legend.getBoundingClientRect(), b = plot.getBoundingClientRect();
    const w = Math.min(a.right, b.right) - Math.max(a.left, b.left);
    const h = Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top);
    return w > 1 && h > 1 ? [Math.round(w), Math.round(h)] : [];
}"""


@browser_only
@pytest.mark.parametrize("width", [1280, 400])
def test_double_legends_leave_the_curves_free(explore_page, width):
    """The legends of the double pendulum's q and q' figures lie outside their plot areas, so
    they never hide the end of a curve (at 1280 px, and at 400 px where the plots are narrow)."""
    page, problems, _, _ = explore_page
    page.set_viewport_size({"width": width, "height": 900})
    page.wait_for_timeout(600)   # explore.js resizes the plots 100 ms after the window
    try:
        for ident in ("double-q", "double-dq"):
            overlap = page.evaluate(_LEGEND_OVER_PLOT_JS, ident)
            assert overlap is not None, f"#{ident} has no legend"
            assert overlap == [], (f"#{ident} at {width} px: its legend covers {overlap} px "
                                   "of the plot area")
    finally:
        page.set_viewport_size({"width": 1280, "height": 900})
        page.wait_for_timeout(300)
    assert not problems, problems


@browser_only
def test_page_is_light_local_and_fits_a_phone(explore_page):
    page, problems, sizes, shots = explore_page
    from test_book import HTML
    total = sum(sizes.values())
    assert total <= PAGE_BUDGET, f"the chapter loads {total / 1e6:.2f} MB"
    plotly = [u for u in sizes if "plotly" in u]
    assert plotly == [u for u in sizes if u.endswith(f"/_static/{explore.PLOTLY_SCRIPT}")]
    assert len(plotly) == 1, sorted(sizes)
    assert (HTML / "_static" / explore.PLOTLY_SCRIPT).read_bytes() == PLOTLY_JS.read_bytes()
    data_loads = page.evaluate(
        "() => document.querySelectorAll('#granlib-explore-data').length")
    assert data_loads == 1
    page.set_viewport_size({"width": 400, "height": 900})
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
    page.wait_for_timeout(800)
    wide = page.evaluate("""() => {
        const col = document.querySelector('article.bd-article').getBoundingClientRect();
        const out = [];
        document.querySelectorAll('.granlib-explore .explore-plot, .granlib-explore input,'
                                  + ' .granlib-explore .explore-timeline').forEach(e => {
            const r = e.getBoundingClientRect();
            if (r.right > col.right + 1 || r.left < col.left - 1) out.push(e.id || e.className);
        });
        if (document.documentElement.scrollWidth > window.innerWidth + 1) out.push('page');
        return out; }""")
    assert not wide, f"wider than the column at 400 px: {wide}"
    # every figure still drawn after the window narrowed (plotly's own `responsive` option
    # collapsed some to zero height)
    flat = page.evaluate("""() => Array.from(document.querySelectorAll(
        '.granlib-explore .explore-plot')).filter(e => e.getBoundingClientRect().height < 100
        || e.getBoundingClientRect().width < 200).map(e => e.id)""")
    assert not flat, f"figures not drawn at 400 px: {flat}"
    page.evaluate("() => { document.activeElement.blur(); window.scrollTo(0, 0); }")
    page.wait_for_timeout(300)
    page.screenshot(path=str(shots / "explore-interactive-400.png"), full_page=True)
    page.set_viewport_size({"width": 1280, "height": 900})
    assert not problems, problems
