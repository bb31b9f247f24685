"""The discrete-element cross-check: ``scripts/dem_runs.py`` (LAMMPS runs to a CSV file) and
:mod:`granlib.studies.dem` (its fits).

* the shipped ``notebooks/_data/dem_forces.csv`` was written by the script as it is now;
* a tiny run end to end: the columns, the header, a force that grows with depth, and Ctrl-C
  (the LAMMPS child is killed, nothing is written);
* the fitter recovers a known depth exponent and V^2 coefficient from synthetic data, on its
  own and through a whole synthetic CSV file;
* bad arguments: exit 2 and one line that names the parameter.
"""

from __future__ import annotations

import importlib.util
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import procs
import pytest

from granlib.studies import dem

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "dem_runs.py"
LMP = shutil.which("lmp")
needs_lammps = pytest.mark.skipif(
    LMP is None, reason="LAMMPS is not installed (no `lmp` on PATH): `make system-deps` "
    "installs the Debian package lammps")


def _script_module():
    """scripts/dem_runs.py as a module (its dataclasses need it in sys.modules)."""
    if "dem_runs" not in sys.modules:
        spec = importlib.util.spec_from_file_location("dem_runs", SCRIPT)
        module = importlib.util.module_from_spec(spec)
        sys.modules["dem_runs"] = module
        spec.loader.exec_module(module)
    return sys.modules["dem_runs"]


def _run_script(*args, timeout=120):
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)


# -- the shipped data ------------------------------------------------------------------------

def test_shipped_data_made_by_current_script():
    assert dem.DATA.is_file(), f"{dem.DATA} is missing"
    assert dem.made_by_current_script(dem.DATA), (
        f"{dem.DATA.relative_to(ROOT)} was not written by scripts/dem_runs.py as it is now; "
        "run: python scripts/dem_runs.py --out notebooks/_data/dem_forces.csv")
    header = dem.read_header(dem.DATA)
    assert any(line.startswith("# lammps: ") for line in header)
    assert "mode production" in header[1]


def test_digest_check_notices_a_changed_script(tmp_path):
    data = tmp_path / "f.csv"
    script = tmp_path / "s.py"
    script.write_bytes(b"print('one')\n")
    data.write_text(f"# made by scripts/dem_runs.py sha256={dem.script_digest(script)}\n"
                    "run,fz_N\nx,1\n")
    assert dem.made_by_current_script(data, script)
    script.write_bytes(b"print('two')\n")
    assert not dem.made_by_current_script(data, script)
    data.write_text("run,fz_N\nx,1\n")
    assert not dem.made_by_current_script(data, script)


def test_shipped_data_analyses():
    analysis = dem.analyse(dem.DATA)
    assert analysis.current
    vertical = {(law.angle_deg, law.direction) for law in analysis.depth_laws
                if law.motion == "vertical"}
    assert {(0.0, "plunge"), (30.0, "plunge"), (60.0, "plunge")} <= vertical
    assert any(law.motion == "horizontal" for law in analysis.depth_laws)
    assert analysis.speed_laws and analysis.angle_laws and analysis.withdraw_ratios
    assert 2000.0 < analysis.bulk_density < 3000.0
    assert "Static depth laws" in dem.report(analysis)


# -- a tiny run ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    if LMP is None:
        pytest.skip("LAMMPS is not installed (no `lmp` on PATH): `make system-deps` installs "
                    "the Debian package lammps")
    out = tmp_path_factory.mktemp("dem") / "tiny.csv"
    proc = _run_script("--tiny", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    return out


@needs_lammps
def test_tiny_run_writes_the_columns_and_header(tiny):
    assert [p.name for p in tiny.parent.iterdir()] == ["tiny.csv"]  # no temporary file left
    header = dem.read_header(tiny)
    assert header[0] == f"# made by scripts/dem_runs.py sha256={dem.script_digest(SCRIPT)}"
    assert header[1].startswith("# lammps: ") and "mode tiny" in header[1]
    data = dem.read_forces(tiny)
    assert tuple(data) == _script_module().COLUMNS
    assert set(data["direction"]) == {"plunge", "withdraw", "hold", "drag"}
    assert np.all(data["n_discs"] < 1000)
    # the CSV's forces are the per-metre ones times d_c
    assert np.allclose(data["fz_N"], data["fz_2d_N_m"] * dem.D_C, rtol=1e-6, atol=1e-9)


@needs_lammps
def test_tiny_run_force_grows_with_depth(tiny):
    data = dem.read_forces(tiny)
    plunge = (data["direction"] == "plunge") & (data["run"] != "insert")
    z, f = data["tip_depth_m"][plunge], dem.resisting_force(
        {k: v[plunge] for k, v in data.items()})
    assert z[0] < 0 < z.max() and f[0] == 0.0  # it starts above the surface, untouched
    third = z.max() / 3
    shallow, deep = f[(z > 0) & (z < third)].mean(), f[z > 2 * third].mean()
    assert deep > 3 * shallow > 0, (shallow, deep)
    fit = dem.fit_power(z, f, float(data["d_mean_m"][0]))
    assert fit is not None and fit.exponent > 0.5


@needs_lammps
def test_ctrl_c_kills_lammps_and_writes_nothing(tmp_path):
    out = tmp_path / "x.csv"
    proc = subprocess.Popen([sys.executable, str(SCRIPT), "--tiny", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    children: set[int] = set()  # every child seen, until one is a LAMMPS run (not `lmp -h`)
    running = False
    deadline = time.monotonic() + 30
    try:
        while not running and time.monotonic() < deadline and proc.poll() is None:
            pids = set(procs.children(proc.pid))
            children |= pids
            running = running or any(b"in.lmp" in procs.cmdline(p) for p in pids)
            time.sleep(0.05)
        assert running, "no LAMMPS run started"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, err
    assert "interrupted" in err.splitlines()[-1]
    for pid in children:  # reaped by the script: gone, not even a zombie
        assert not procs.exists(pid), f"LAMMPS child {pid} outlived Ctrl-C"
    assert list(tmp_path.iterdir()) == []


# -- the fitter on synthetic data ------------------------------------------------------------

def test_fit_power_recovers_an_exponent_with_an_honest_error():
    rng = np.random.default_rng(7)
    z = np.linspace(0.004, 0.08, 200)
    fits = []
    for _ in range(40):
        noise = np.empty_like(z)  # correlated noise: AR(1), coefficient 0.8, 10 % scatter
        noise[0] = rng.normal(0, 0.1)
        for i in range(1, z.size):
            noise[i] = 0.8 * noise[i - 1] + rng.normal(0, 0.1 * math.sqrt(1 - 0.64))
        fits.append(dem.fit_power(z, 500.0 * z ** 2.4 * np.exp(noise), 0.004))
    exponents = np.array([f.exponent for f in fits])
    errors = np.array([f.exponent_se for f in fits])
    assert abs(exponents.mean() - 2.4) < 0.02
    assert abs(np.median([f.prefactor for f in fits]) / 500.0 - 1) < 0.15
    # the widened error is about the real scatter (the plain one would be a third of it)
    assert 0.5 < errors.mean() / exponents.std() < 2.0
    assert dem.fit_power([0.01, 0.02], [1.0, 2.0]) is None


def test_fit_power_leaves_out_non_positive_forces():
    z = np.linspace(0.01, 0.05, 20)
    f = 3.0 * z ** 2
    f[::5] = -1.0
    fit = dem.fit_power(z, f)
    assert fit.excluded == 4 and fit.n == 16
    assert fit.exponent == pytest.approx(2.0, abs=1e-9)


def test_fit_speed_recovers_the_v2_coefficient():
    rng = np.random.default_rng(3)
    v = np.array([0.05, 0.2, 0.5, 1.0])
    cs = [dem.fit_speed(v, 4.0 + 2.5 * v ** 2 + rng.normal(0, 0.05, v.size), np.full(4, 0.05))
          for _ in range(200)]
    c = np.array([f.coefficient for f in cs])
    assert abs(c.mean() - 2.5) < 0.02
    assert np.mean(np.abs(c - 2.5) < 2 * np.array([f.coefficient_se for f in cs])) > 0.85
    with pytest.raises(ValueError, match="two or more distinct speeds"):
        dem.fit_speed([1.0, 1.0], [1.0, 2.0])


def _synthetic_csv(path: Path, a: float, beta_side: float, ratio: float) -> None:
    """A CSV as the script writes it, from known laws: plunging F = k(q) z^a + c(q) V^2 with
    c = beta_side d_c z tan q (plus a tip term), withdrawing the plunge over ``ratio``, and
    sideways F = k_h z^2 + beta_side d_c z V^2; 1 % noise."""
    columns = _script_module().COLUMNS
    rng = np.random.default_rng(11)
    rows = []
    fixed = dict(n_discs=6500, d_mean_m=0.004, d_min_m=0.0032, d_max_m=0.0048,
                 grain_density_kg_m3=2975.0, bulk_density_kg_m3=2460.0, friction=0.5,
                 stiffness_n_N_m=3e6, stiffness_t_N_m=3e6 * 2 / 7, damping_n_1_s=5500.0,
                 damping_t_1_s=2750.0, timestep_s=1.25e-5, seed=1, surface_m=0.2)

    def add(run, motion, direction, q, v, target, z, dx, fx, fz):
        for i in range(z.size):
            row = dict(fixed, run=run, motion=motion, direction=direction, angle_deg=q,
                       speed_m_s=v, target_depth_m=target, time_s=0.001 * i, tip_depth_m=z[i],
                       rod_dx_m=dx[i], fx_N=fx[i], fz_N=fz[i], fx_2d_N_m=fx[i] / dem.D_C,
                       fz_2d_N_m=fz[i] / dem.D_C)
            rows.append([row[c] for c in columns])

    def noisy(f):
        return f * (1 + 0.01 * rng.standard_normal(f.size))

    z = np.arange(-0.002, 0.0805, 0.001)
    zero = np.zeros_like(z)
    for q in (0.0, 30.0, 60.0):
        k = 2e4 / math.cos(math.radians(q)) * (1 + 3 * math.sin(math.radians(q)))
        for v in (0.05, 0.2, 0.5, 1.0):
            c = beta_side * dem.D_C * np.clip(z, 0, None) * math.tan(math.radians(q)) + 0.5
            down = noisy(np.where(z > 0, k * np.clip(z, 0, None) ** a + c * v * v, 0.0))
            up = noisy(np.where(z > 0, k * np.clip(z, 0, None) ** a / ratio, 0.0))
            name = f"vertical-q{q:g}-v{v:g}"
            add(name, "vertical", "plunge", q, v, 0.08, z, zero, zero, down)
            add(name, "vertical", "withdraw", q, v, 0.08, z[::-1], zero, zero, -up[::-1])
            if q == 0.0 and v == 0.05:
                add("insert", "vertical", "plunge", q, v, 0.08, z, zero, zero, noisy(down))
    dx = np.arange(0.0005, 0.06, 0.001)
    for depth in (0.02, 0.04, 0.06, 0.08):
        for v in (0.05, 0.2, 0.5, 1.0) if depth in (0.04, 0.08) else (0.05,):
            f = noisy(np.full(dx.size, 300.0 * depth ** 2 + beta_side * dem.D_C * depth * v * v))
            add(f"drag-z{depth:g}-v{v:g}", "horizontal", "drag", 0.0, v, depth,
                np.full(dx.size, depth), dx, -f, 0.1 * f)
    with open(path, "w") as out:
        out.write("# made by scripts/dem_runs.py sha256=" + "0" * 64 + "\n")
        out.write(",".join(columns) + "\n")
        for row in rows:
            out.write(",".join(str(x) for x in row) + "\n")


def test_analyse_recovers_the_laws_of_a_synthetic_file(tmp_path):
    path = tmp_path / "synthetic.csv"
    _synthetic_csv(path, a=2.4, beta_side=1500.0, ratio=20.0)
    analysis = dem.analyse(path)
    assert not analysis.current  # its digest is not the script's
    laws = {(law.angle_deg, law.direction, law.run): law for law in analysis.depth_laws}
    for q in (0.0, 30.0, 60.0):
        for direction in ("plunge", "withdraw"):
            law = laws[(q, direction, f"vertical-q{q:g}-v0.05")]
            assert law.fit.exponent == pytest.approx(2.4, abs=0.05), (q, direction)
            assert law.paper["lambda"] == pytest.approx(1.4, abs=0.05)
    assert laws[(0.0, "plunge", "insert")].fit.exponent == pytest.approx(2.4, abs=0.05)
    horizontal = laws[(0.0, "drag", "drag")]
    assert horizontal.fit.exponent == pytest.approx(2.0, abs=0.1)
    eta_h = 300.0 / (dem.G * 2460.0 * dem.D_C)  # k_h z^2 = eta_h g rho z^2 d_c
    assert horizontal.paper["eta_h"] == pytest.approx(eta_h, rel=0.05)
    speed = {(s.motion, s.angle_deg, s.direction, s.depth): s for s in analysis.speed_laws}
    side = speed[("horizontal", 0.0, "drag", 0.08)]
    assert side.per_area == pytest.approx(1500.0, rel=0.1)
    for q in (30.0, 60.0):
        s = speed[("vertical", q, "plunge", 0.04)]
        expected = 1500.0 * math.tan(math.radians(q)) + 0.5 / (dem.D_C * 0.04)
        assert s.per_area == pytest.approx(expected, rel=0.15), q
        assert speed[("vertical", q, "withdraw", 0.04)].fit.coefficient == pytest.approx(
            0.0, abs=0.3)
    angle = {g.depth: g for g in analysis.angle_laws}[0.04]
    assert angle.drag_ratio == pytest.approx(angle.drag_ratio_paper, rel=0.15)
    ratios = [r.ratio for r in analysis.withdraw_ratios if r.depth == 0.04]
    assert len(ratios) == 3  # the three angles (the insert run has no withdrawal)
    assert np.allclose(ratios, 20.0, rtol=0.25)


def test_book_zeta_is_the_books_calibration():
    from granlib.studies.laws import law_for

    zeta = dem.book_zeta()
    assert set(zeta) == {"sideways", "plunge"}
    for rule in zeta:  # the chapter's rod is the paper's: the same zeta as the chapter's
        assert zeta[rule] == law_for("single", rule).zeta


# -- the two laws against the grains ----------------------------------------------------------

@pytest.mark.parametrize("dem_value, se, closer", [
    (2.4, 0.05, "paper"), (2.0, 0.05, "rft"), (3.4, 0.3, "paper"), (0.8, 0.1, "rft"),
    (2.2, 0.01, "neither"),       # on the midpoint
    (2.3, 0.04, "paper"),         # 0.1 from the midpoint, more than two errors of 0.04
    (2.3, 0.06, "neither"),       # ... but not of 0.06
    (2.3, math.nan, "neither"), (math.inf, 0.1, "neither"), (2.4, -1.0, "neither"),
])
def test_closer_law_is_the_side_of_the_midpoint_beyond_the_errors(dem_value, se, closer):
    assert dem.closer_law(dem_value, se, 2.4, 2.0) == closer
    assert dem.closer_law(dem_value, se, 2.0, 2.4) == {"paper": "rft", "rft": "paper"}.get(
        closer, closer)  # the verdict follows the values, not the names


def test_closer_law_is_stable_within_the_errors():
    rng = np.random.default_rng(3)
    for _ in range(2000):
        paper, rft, value = rng.uniform(-5, 5, 3)
        se = rng.uniform(0, 2)
        verdict = dem.closer_law(value, se, paper, rft)
        if verdict == "neither":
            continue
        for shifted in np.linspace(value - 2 * se, value + 2 * se, 9):
            nearer = "paper" if abs(shifted - paper) < abs(shifted - rft) else "rft"
            assert nearer == verdict


def test_compare_laws_on_a_synthetic_file_sides_with_the_law_it_was_made_from(tmp_path):
    path = tmp_path / "synthetic.csv"
    # the paper's exponent and a plunge/withdraw ratio near the paper's at 4 cm (17.5)
    _synthetic_csv(path, a=2.4, beta_side=1500.0, ratio=17.5)
    rows = dem.compare_laws(dem.analyse(path))
    plunge = [r for r in rows if r.kind == "plunge exponent"]
    assert {r.angle_deg for r in plunge} == {0.0, 30.0, 60.0}  # the insert run left out
    assert all(r.closer == "paper" and abs(r.dem - 2.4) < 0.01 for r in plunge)
    ratios = [r for r in rows if r.kind == "plunge/withdraw"]
    assert ratios and all(r.closer == "paper" for r in ratios)
    # the same file made with RFT's exponent sides with RFT on the exponents
    _synthetic_csv(path, a=2.0, beta_side=1500.0, ratio=17.5)
    rows = dem.compare_laws(dem.analyse(path))
    assert all(r.closer == "rft" for r in rows if r.kind.endswith("exponent"))
    with pytest.raises(ValueError, match="depth must be one of"):
        dem.compare_laws(dem.analyse(path), depth=0.05)


def test_compare_laws_on_the_shipped_data():
    rows = dem.compare_laws(dem.analyse())
    kinds = {r.kind for r in rows}
    assert kinds == {"plunge exponent", "withdraw exponent", "plunge/withdraw", "angle"}
    for r in rows:
        assert r.closer == dem.closer_law(r.dem, r.dem_se, r.paper, r.rft)
        assert r.paper_within == (abs(r.dem - r.paper) <= 2 * r.dem_se)
        if r.kind == "angle":
            assert r.paper == pytest.approx(1 / math.cos(math.radians(r.angle_deg)))


def test_depth_panels_are_the_fits_samples():
    analysis = dem.analyse()
    panels = dem.depth_panels(analysis, bins=10)
    assert [p["angle_deg"] for p in panels] == [0.0, 30.0, 60.0]
    fits = {(law.angle_deg, law.direction): law for law in analysis.depth_laws
            if law.motion == "vertical" and law.run != "insert"}
    for panel in panels:
        for direction in ("plunge", "withdraw"):
            d = panel[direction]
            law = fits[(panel["angle_deg"], direction)]
            assert d["fit"] == law.fit
            assert 0 < len(d["z"]) <= 10 and np.all(d["force"] > 0)
            assert np.all((d["z"] >= law.fit.z_min) & (d["z"] <= law.fit.z_max))
            assert d["rft"] == (2.0, law.rft["prefactor_z2"])
            assert d["paper"][0] == pytest.approx(
                1 + (dem.PAPER.lambda_plunge if direction == "plunge"
                     else dem.PAPER.lambda_withdraw))


# -- bad arguments ---------------------------------------------------------------------------

@pytest.mark.parametrize("args, name", [
    (["--out", "x.csv", "--jobs", "0"], "--jobs"),
    (["--out", "x.csv", "--jobs", "two"], "--jobs"),
    (["--out", "x.csv", "--seed", "-1"], "--seed"),
    (["--out", "x.csv", "--timeout", "nan"], "--timeout"),
    (["--out", "/no/such/folder/x.csv"], "--out"),
    (["--tiny"], "--out"),
    (["--out", "x.csv", "--speed", "3"], "--speed"),
])
def test_bad_arguments_exit_2_with_one_line(args, name, tmp_path):
    proc = subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True,
                          timeout=60, cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and name in lines[0], proc.stderr
    assert not proc.stdout
    assert not os.listdir(tmp_path)
