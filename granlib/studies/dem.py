r"""A discrete-element cross-check of the two resistance laws: reading and fitting the forces
that ``scripts/dem_runs.py`` records with LAMMPS.

**What the simulation is.**  A two-dimensional bed of a few thousand frictional discs
(diameters spread uniformly by +-20 % about a mean of a sixth of the rod's width) poured into
a walled box under gravity and left to settle; a rod of the paper's diameter
:math:`d_c = 2.54` cm, built as a row of overlapping discs, pushed through it at constant
velocity and constant orientation: straight down and back up at 0, 30 and 60 degrees from the
vertical, and sideways at fixed depths while vertical.  The contacts are linear springs with
viscous damping and a Coulomb-limited tangential spring (LAMMPS ``gran/hooke/history``); the
grain density is chosen so that the settled bed's bulk density is close to the paper's 2460
kg/m^3.  The discs are read as cylinders one metre thick, so LAMMPS's forces are per metre;
the CSV multiplies them by :math:`d_c` to give the force on a rod of width :math:`d_c`, which
is what is compared with the laws below.  LAMMPS: Thompson et al., Comp. Phys. Comm. 271,
108171 (2022).

**What it is not.**  Discs in a plane are not sand: the grains cannot pass around the rod out
of the plane, so what the rod pushes aside must go sideways or up; round discs roll more
freely than angular sand grains (no rolling resistance is modelled), which lowers the bed's
friction angle; the contact stiffness is far below that of glass or quartz so that the
timestep stays affordable (at the deepest point of the 1 m/s plunges of the vertical and the
60-degree rod, the largest overlap between two discs was 4 % of a mean grain diameter and the
mean over the contacts near the rod 0.5-1.5 %); the grains are a sixth of the rod's width,
not a hundredth, so the forces fluctuate strongly from one millimetre of travel to the next;
the box is 20 rod diameters wide and 8 deep.  The force on a row of discs 1 m thick, times
:math:`d_c`, is a stand-in for the force on a round rod, not the same thing.  The numbers
are a test of the *form* of the two laws -- how the force grows with depth, speed and angle,
and how plunging differs from withdrawing -- not a calibration of either.

**The two laws' forms, for a straight rod whose tip is at depth** :math:`z`:

* the paper's point law: vertical static force
  :math:`F_{sv} = \eta_v (z/d_c)^\lambda g\rho\,\pi d_c^2 z/(4\cos q)`, so
  :math:`F \propto z^{1+\lambda}` (:math:`\lambda = 1.4` plunging, 1.7 withdrawing);
  horizontal static force :math:`F_{sh} = \eta_h g\rho z^2 d_c`; drag :math:`\beta A V^2` with
  :math:`A_h = d_c z`, :math:`A_v = d_c z|\tan q|`;
* resistive force theory (Li, Zhang & Goldman, Science 339, 1408 (2013)): stress
  :math:`\zeta\alpha(\beta, \gamma)|z|` on every element, so a straight rod's static force is
  :math:`\zeta\alpha w z^2/(2\cos q)` -- exponent 2 whatever the direction -- and, in dynamic
  RFT, an added :math:`\lambda\rho v_n^2` on the normal velocity only.

:func:`analyse` fits, per series: the static depth exponent (log-log least squares at the
slowest speed, beyond one grain diameter), the prefactor, both expressed in the paper's terms
and in RFT's; the speed dependence at fixed depths (:math:`F = F_0 + cV^2`); the angle
dependence of the static force and of :math:`c`; and the ratio of plunging to withdrawing.
:func:`report` prints it.  :func:`compare_laws` sets the features on which the two laws'
forms differ whatever their calibration (the depth exponents, the plunging over the
withdrawing force, the tilted rods' force over the vertical one's) beside the grains' values
and says which law lies nearer (:func:`closer_law`); :func:`depth_panels` is what the
chapter's force-against-depth figure draws.  A number quoted from the simulation should come
from these functions run on the shipped ``notebooks/_data/dem_forces.csv``;
:func:`made_by_current_script` checks that the file was written by the script as it is now.
"""

from __future__ import annotations

import csv
import hashlib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..params import ResistanceCoefficients

__all__ = ["DATA", "SCRIPT", "read_forces", "read_header", "script_digest",
           "made_by_current_script", "resisting_force", "PowerFit", "fit_power",
           "fit_fixed_exponent", "fit_tip_and_sides", "window_mean", "SpeedFit", "fit_speed",
           "fit_speed_exponent",
           "DepthLaw", "SpeedLaw", "AngleLaw", "WithdrawRatio", "DemAnalysis", "analyse",
           "report", "rft_alpha", "D_C", "G", "PAPER", "book_zeta", "DEPTHS", "LawComparison",
           "closer_law", "within", "compare_laws", "depth_panels"]

_ROOT = Path(__file__).resolve().parents[2]
#: The script that writes the data (``scripts/dem_runs.py`` of this tree).
#:
#: :meta hide-value:
SCRIPT = _ROOT / "scripts" / "dem_runs.py"
#: The data the book ships (``notebooks/_data/dem_forces.csv``).
#:
#: :meta hide-value:
DATA = _ROOT / "notebooks" / "_data" / "dem_forces.csv"

#: The rod's diameter (m), as in the script and the paper.
D_C = 0.0254
#: Gravity (m/s^2), as in the script and the paper.
G = 9.8
#: The paper's coefficients (:class:`granlib.params.ResistanceCoefficients` defaults).
PAPER = ResistanceCoefficients()


def book_zeta(rho: float = 2460.0) -> dict:
    """The book's two calibrations of RFT's scale zeta for this rod in a bed of density
    ``rho`` (kg/m^3): ``{rule: zeta}`` from :func:`granlib.models.rft.calibrate`."""
    from ..models.rft import CALIBRATIONS, calibrate

    return {rule: calibrate(D_C, rho, G, PAPER, rule=rule).zeta for rule in CALIBRATIONS}

#: The depths (m) at which forces are compared across speeds, angles and directions.
DEPTHS = (0.02, 0.04, 0.06)

_TEXT = ("run", "motion", "direction")
_DIGEST = re.compile(r"^# made by scripts/dem_runs\.py sha256=([0-9a-f]{64})\s*$")


# -- the file --------------------------------------------------------------------------------

def read_header(path: str | Path | None = None) -> list[str]:
    """The comment lines at the top of the CSV file (with their leading ``#``).

    Parameters
    ----------
    path : str or Path
        The CSV file written by ``scripts/dem_runs.py``.

    Returns
    -------
    list of str
        Every line before the column names that starts with ``#``, newline stripped.
    """
    path = DATA if path is None else path
    header = []
    with open(path, encoding="utf-8") as f:
        for line in f:
            if not line.startswith("#"):
                break
            header.append(line.rstrip("\n"))
    return header


def read_forces(path: str | Path | None = None) -> dict[str, np.ndarray]:
    """The samples of the CSV file, one array per column.

    Parameters
    ----------
    path : str or Path
        The CSV file written by ``scripts/dem_runs.py``.

    Returns
    -------
    dict
        ``run``, ``motion`` and ``direction`` as arrays of str, every other column as floats,
        in the file's row order.

    Raises
    ------
    ValueError
        If the file holds no samples or a number cannot be read.
    """
    path = DATA if path is None else path
    with open(path, encoding="utf-8", newline="") as f:
        lines = [line for line in f if not line.startswith("#")]
    reader = csv.DictReader(lines)
    rows = list(reader)
    if not rows or not reader.fieldnames:
        raise ValueError(f"{path}: no samples")
    return {name: (np.array([r[name] for r in rows]) if name in _TEXT
                   else np.array([float(r[name]) for r in rows]))
            for name in reader.fieldnames}


def script_digest(script: str | Path | None = None) -> str:
    """The SHA-256 of the script's bytes, in hexadecimal."""
    script = SCRIPT if script is None else script
    return hashlib.sha256(Path(script).read_bytes()).hexdigest()


def made_by_current_script(path: str | Path | None = None,
                           script: str | Path | None = None) -> bool:
    """Whether the CSV's first line names the digest of the script as it is now.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    script : str or Path
        The script whose bytes are hashed (by default ``scripts/dem_runs.py`` of this tree).

    Returns
    -------
    bool
        False if the header has no ``# made by scripts/dem_runs.py sha256=...`` line first,
        if the script is missing, or if the digests differ.
    """
    path = DATA if path is None else path
    script = SCRIPT if script is None else script
    header = read_header(path)
    match = _DIGEST.match(header[0]) if header else None
    if match is None or not Path(script).is_file():
        return False
    return match.group(1) == script_digest(script)


def resisting_force(data: dict[str, np.ndarray]) -> np.ndarray:
    """The force component that opposes each sample's motion (N, rod of width d_c).

    ``fz`` while plunging (the grains push up), ``-fz`` while withdrawing (they hold the rod
    down), ``-fx`` while dragging towards +x; ``fz`` while the rod is held still.
    """
    direction = data["direction"]
    return np.where(direction == "withdraw", -data["fz_N"],
                    np.where(direction == "drag", -data["fx_N"], data["fz_N"]))


# -- the fits --------------------------------------------------------------------------------

def _lag1(residuals: np.ndarray) -> float:
    """Lag-1 autocorrelation of a sequence, clipped to [0, 0.95] (0 when it is too short)."""
    r = residuals - residuals.mean()
    if r.size < 4 or not np.any(r):
        return 0.0
    return float(np.clip(np.dot(r[1:], r[:-1]) / np.dot(r, r), 0.0, 0.95))


@dataclass(frozen=True)
class PowerFit:
    """A least-squares fit of ``ln F = ln k + a ln z``.

    Attributes
    ----------
    prefactor : float
        k (N m^-a).
    exponent : float
        a.
    exponent_se : float
        Standard error of a, widened for the correlation of neighbouring samples (the
        residuals' lag-1 autocorrelation rho: by sqrt((1 + rho)/(1 - rho))).
    log_prefactor_se : float
        Standard error of ln k, widened the same way.
    n : int
        Samples fitted.
    excluded : int
        Samples in the depth window left out because their force was not positive.
    lag1 : float
        The residuals' lag-1 autocorrelation (in depth order).
    z_min, z_max : float
        The depth window (m).
    rms_log : float
        Root-mean-square residual of ln F.
    """

    prefactor: float
    exponent: float
    exponent_se: float
    log_prefactor_se: float
    n: int
    excluded: int
    lag1: float
    z_min: float
    z_max: float
    rms_log: float

    def __call__(self, z):
        """The fitted force at depth(s) z."""
        return self.prefactor * np.asarray(z, dtype=float) ** self.exponent


def fit_power(z, force, z_min: float = 0.0, z_max: float = math.inf,
              correlated: bool = True) -> PowerFit | None:
    """Fit ``F = k z^a`` by least squares on logarithms over ``z_min <= z <= z_max``.

    Parameters
    ----------
    z, force : array_like
        Depths (m, > 0 below the surface) and forces (N); non-positive forces in the window
        are left out (counted in ``excluded``).
    z_min, z_max : float
        The depth window (m).
    correlated : bool
        Whether neighbouring samples share their noise (successive millimetres of one run):
        then the errors are widened for the residuals' lag-1 autocorrelation.  False for
        forces from separate runs.

    Returns
    -------
    PowerFit or None
        None when fewer than four positive samples lie in the window.

    Examples
    --------
    >>> import numpy as np
    >>> from granlib.studies.dem import fit_power
    >>> z = np.linspace(0.01, 0.08, 50)
    >>> fit = fit_power(z, 300.0 * z ** 2.4)
    >>> round(fit.exponent, 6), round(fit.prefactor, 3)
    (2.4, 300.0)
    """
    z, force = np.asarray(z, dtype=float), np.asarray(force, dtype=float)
    window = np.isfinite(z) & np.isfinite(force) & (z >= z_min) & (z <= z_max) & (z > 0)
    use = window & (force > 0)
    if use.sum() < 4:
        return None
    order = np.argsort(z[use], kind="stable")
    x, y = np.log(z[use][order]), np.log(force[use][order])
    design = np.column_stack([np.ones_like(x), x])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    resid = y - design @ coef
    dof = max(x.size - 2, 1)
    cov = np.linalg.inv(design.T @ design) * float(resid @ resid) / dof
    rho = _lag1(resid) if correlated else 0.0
    widen = math.sqrt((1 + rho) / (1 - rho))
    return PowerFit(prefactor=float(np.exp(coef[0])), exponent=float(coef[1]),
                    exponent_se=float(math.sqrt(cov[1, 1]) * widen),
                    log_prefactor_se=float(math.sqrt(cov[0, 0]) * widen), n=int(x.size),
                    excluded=int(window.sum() - use.sum()), lag1=rho,
                    z_min=float(z[use].min()), z_max=float(z[use].max()),
                    rms_log=float(math.sqrt(resid @ resid / x.size)))


def fit_fixed_exponent(z, force, exponent: float, z_min: float = 0.0,
                       z_max: float = math.inf) -> float | None:
    """The prefactor k of ``F = k z^a`` with the exponent a given: the least-squares value on
    logarithms (the geometric mean of F / z^a over the positive samples in the window).

    Returns
    -------
    float or None
        None when no positive sample lies in the window.
    """
    z, force = np.asarray(z, dtype=float), np.asarray(force, dtype=float)
    use = np.isfinite(z) & np.isfinite(force) & (z >= z_min) & (z <= z_max) & (z > 0) & (
        force > 0)
    if not use.any():
        return None
    return float(np.exp(np.mean(np.log(force[use]) - exponent * np.log(z[use]))))


def fit_tip_and_sides(z, force, z_min: float = 0.0, z_max: float = math.inf,
                      correlated: bool = True) -> dict | None:
    """Fit ``F = A z + B z^2``: a part that grows like the pressure on the rod's end (A z) and
    one that grows like a pressure integrated along its immersed side (B z^2).

    Least squares of F/z on (1, z), so that a scatter proportional to the force weighs every
    depth alike; the errors are widened for correlated neighbours as in :func:`fit_power`.

    Returns
    -------
    dict or None
        ``tip`` (A, N/m) and ``tip_se``, ``side`` (B, N/m^2) and ``side_se``, ``n``; None with
        fewer than four samples in the window.

    Examples
    --------
    >>> import numpy as np
    >>> from granlib.studies.dem import fit_tip_and_sides
    >>> z = np.linspace(0.005, 0.08, 40)
    >>> fit = fit_tip_and_sides(z, 120.0 * z + 900.0 * z ** 2)
    >>> round(fit["tip"], 6), round(fit["side"], 6)
    (120.0, 900.0)
    """
    z, force = np.asarray(z, dtype=float), np.asarray(force, dtype=float)
    use = np.isfinite(z) & np.isfinite(force) & (z >= z_min) & (z <= z_max) & (z > 0)
    if use.sum() < 4:
        return None
    order = np.argsort(z[use], kind="stable")
    x, y = z[use][order], (force[use] / z[use])[order]
    design = np.column_stack([np.ones_like(x), x])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    resid = y - design @ coef
    cov = np.linalg.inv(design.T @ design) * float(resid @ resid) / max(x.size - 2, 1)
    rho = _lag1(resid) if correlated else 0.0
    widen = math.sqrt((1 + rho) / (1 - rho))
    return {"tip": float(coef[0]), "tip_se": float(math.sqrt(cov[0, 0]) * widen),
            "side": float(coef[1]), "side_se": float(math.sqrt(cov[1, 1]) * widen),
            "n": int(x.size)}


def window_mean(values, lag1: float = 0.0) -> tuple[float, float, int]:
    """Mean, standard error and count of a run of correlated samples.

    The standard error is the plain one widened by sqrt((1 + rho)/(1 - rho)) for a lag-1
    autocorrelation rho (``lag1``; clipped to [0, 0.95]).  With one sample the error is
    infinite; with none the mean is nan.
    """
    values = np.asarray(values, dtype=float)
    n = int(values.size)
    if n == 0:
        return math.nan, math.inf, 0
    if n == 1:
        return float(values[0]), math.inf, 1
    rho = float(np.clip(lag1, 0.0, 0.95))
    se = float(values.std(ddof=1) / math.sqrt(n) * math.sqrt((1 + rho) / (1 - rho)))
    return float(values.mean()), se, n


@dataclass(frozen=True)
class SpeedFit:
    """A weighted least-squares fit of ``F = F0 + c V^2`` over a few speeds at one depth.

    Attributes
    ----------
    static, static_se : float
        F0 (N) and its standard error.
    coefficient, coefficient_se : float
        c (N s^2/m^2, i.e. kg/m) and its standard error.
    chi2 : float
        The weighted sum of squared residuals (the errors are scaled up by sqrt(chi2/dof)
        when it exceeds the degrees of freedom).
    """

    static: float
    static_se: float
    coefficient: float
    coefficient_se: float
    chi2: float


def fit_speed(speeds, forces, errors=None) -> SpeedFit:
    """Fit ``F = F0 + c V^2`` to forces measured at several speeds.

    Parameters
    ----------
    speeds, forces : array_like
        Speeds (m/s) and forces (N), at least two distinct speeds.
    errors : array_like, optional
        Standard errors of the forces (weights 1/error^2); equal weights if omitted or if
        any is zero or not finite.

    Returns
    -------
    SpeedFit

    Examples
    --------
    >>> from granlib.studies.dem import fit_speed
    >>> fit = fit_speed([0.05, 0.2, 0.5, 1.0], [2.0 + 3.0 * v * v for v in (0.05, 0.2, 0.5, 1.0)])
    >>> round(fit.static, 9), round(fit.coefficient, 9)
    (2.0, 3.0)
    """
    v = np.asarray(speeds, dtype=float)
    f = np.asarray(forces, dtype=float)
    if v.size < 2 or np.unique(v).size < 2:
        raise ValueError("fit_speed needs forces at two or more distinct speeds")
    e = np.ones_like(f) if errors is None else np.asarray(errors, dtype=float)
    if not np.all(np.isfinite(e) & (e > 0)):
        e = np.ones_like(f)
    design = np.column_stack([np.ones_like(v), v * v]) / e[:, None]
    coef, *_ = np.linalg.lstsq(design, f / e, rcond=None)
    resid = f / e - design @ coef
    chi2 = float(resid @ resid)
    dof = v.size - 2
    cov = np.linalg.pinv(design.T @ design)
    if errors is None or dof > 0 and chi2 > dof:
        cov = cov * (chi2 / dof if dof > 0 else 1.0)
    return SpeedFit(float(coef[0]), float(math.sqrt(max(cov[0, 0], 0.0))), float(coef[1]),
                    float(math.sqrt(max(cov[1, 1], 0.0))), chi2)


def fit_speed_exponent(speeds, forces, errors=None, exponents=None) -> dict:
    """The exponent n of ``F = F0 + c V^n`` that fits best, n on a grid.

    For each n, F0 and c by weighted least squares as in :func:`fit_speed`; the n of the least
    weighted squared residual is returned with the range of n over which that sum stays within
    1 of its least value (with the errors as given, not rescaled).  With four speeds this
    leaves one degree of freedom: a coarse check of whether V^2 is the right power, not a
    measurement of it.

    Parameters
    ----------
    speeds, forces, errors : array_like
        As for :func:`fit_speed`; at least three distinct speeds.
    exponents : array_like, optional
        The grid of n (default 0.25 ... 4 by 0.01).

    Returns
    -------
    dict
        ``exponent``, ``low``, ``high`` (the range), ``chi2`` (at the best n), ``chi2_at_2``.

    Examples
    --------
    >>> from granlib.studies.dem import fit_speed_exponent
    >>> v = [0.05, 0.2, 0.5, 1.0]
    >>> round(fit_speed_exponent(v, [1.0 + 4.0 * x ** 1.5 for x in v])["exponent"], 2)
    1.5
    """
    v = np.asarray(speeds, dtype=float)
    f = np.asarray(forces, dtype=float)
    if np.unique(v).size < 3:
        raise ValueError("fit_speed_exponent needs forces at three or more distinct speeds")
    e = np.ones_like(f) if errors is None else np.asarray(errors, dtype=float)
    if not np.all(np.isfinite(e) & (e > 0)):
        e = np.ones_like(f)
    grid = np.arange(0.25, 4.0 + 1e-9, 0.01) if exponents is None else np.asarray(exponents)

    def chi2(n):
        design = np.column_stack([np.ones_like(v), v ** n]) / e[:, None]
        coef, *_ = np.linalg.lstsq(design, f / e, rcond=None)
        r = f / e - design @ coef
        return float(r @ r)

    values = np.array([chi2(n) for n in grid])
    best = int(np.argmin(values))
    inside = grid[values <= values[best] + 1.0]
    return {"exponent": float(grid[best]), "low": float(inside.min()),
            "high": float(inside.max()), "chi2": float(values[best]), "chi2_at_2": chi2(2.0)}


def rft_alpha(angle_deg: float, direction: str) -> float:
    """Li, Zhang & Goldman's generic stress (N/cm^3 per cm of depth, zeta = 1) on an element
    of a straight rod whose axis is ``angle_deg`` from the vertical, moved as ``direction``
    says: the vertical component for ``plunge`` and ``withdraw`` (straight down and up), the
    horizontal one for ``drag`` (a vertical rod moved sideways).  Signed as the resisting
    force: positive when it opposes the motion.
    """
    beta = 0.5 * math.pi - math.radians(angle_deg)  # the element's angle above the horizontal
    if direction == "drag":
        return _generic_alpha(beta, 0.0, 1)
    return _generic_alpha(beta, 0.5 * math.pi if direction == "plunge" else -0.5 * math.pi, 2)


def _generic_alpha(beta: float, gamma: float, component: int) -> float:
    """Li et al.'s generic stress at (beta, gamma): component 1 horizontal, 2 vertical, signed
    to oppose the motion (a withdrawal's vertical one as it comes)."""
    from ..models.rft import RFTLaw, alphas

    law = RFTLaw(zeta=1.0, inertial=0.0).pack()
    value = float(alphas(beta, gamma, law, 0)[component - 1])
    return -value if gamma < 0 else value


# -- the analysis ----------------------------------------------------------------------------

@dataclass(frozen=True)
class DepthLaw:
    """The static depth law of one series: a rod at one angle moved one way at the slowest
    speed.

    Attributes
    ----------
    motion, direction : str
        ``vertical`` with ``plunge``/``withdraw``, or ``horizontal`` with ``drag``.
    angle_deg, speed : float
        The rod's axis from the vertical; the speed (m/s).
    run : str
        The run (``insert`` is a second vertical plunge at another place in the bed); for the
        horizontal law, ``drag``.
    fit : PowerFit
        ``F = k z^a`` with a free, over the depth window.
    shallow, deep : PowerFit or None
        The same over the shallower and the deeper half of the window (local exponents).
    surface_shift : float
        How far a moves when the surface is taken a quarter grain higher minus when it is taken
        a quarter grain lower (the surface of a rough bed is defined to about that).
    paper : dict
        In the paper's terms.  Vertical: ``lambda`` = a - 1 and ``eta_v`` at that lambda,
        ``eta_v_at_paper_lambda`` (the exponent fixed at the paper's 1 + lambda), with the
        paper's ``lambda_paper``, ``eta_v_paper``, and ``prefactor_at_paper_lambda`` (the
        k of that fixed-exponent fit).  Horizontal: ``eta_h`` with the exponent
        fixed at 2, ``eta_h_paper``.
    rft : dict
        In RFT's terms, the exponent fixed at 2: ``zeta_alpha`` (N/cm^3 per cm of depth, from
        ``F = zeta alpha w z^2 / (2 cos q)``), ``alpha_generic`` (Li et al.'s value for this
        element angle and motion), ``zeta`` (their ratio) beside :func:`book_zeta`.
    tip_and_sides : dict or None
        :func:`fit_tip_and_sides` over the same window, with ``side_share`` (the part of the
        force at 6 cm, or at the deepest sample if shallower, that the z^2 term gives) and in
        RFT's terms ``zeta_tip`` (A over d_c^2 and Li et al.'s alpha of a horizontal plate,
        the rod's end taken as a d_c x d_c plate moved like the rod) and ``zeta_side`` (B as
        zeta alpha w / (2 cos q), over the element's alpha).
    forces : dict
        Mean resisting force (N) near each of :data:`DEPTHS` (or at each drag depth):
        ``{depth: (mean, standard error, samples)}``.
    """

    motion: str
    direction: str
    angle_deg: float
    speed: float
    run: str
    fit: PowerFit
    shallow: PowerFit | None
    deep: PowerFit | None
    surface_shift: float
    paper: dict
    rft: dict
    tip_and_sides: dict | None
    forces: dict = field(default_factory=dict)


@dataclass(frozen=True)
class SpeedLaw:
    """How the resisting force grows with speed at one depth, for one angle and direction.

    Attributes
    ----------
    motion, direction : str
    angle_deg, depth : float
    speeds, forces, errors : tuple of float
        The speeds (m/s) and the mean resisting forces (N) with their standard errors.
    fit : SpeedFit
        ``F = F0 + c V^2``.
    power : dict
        :func:`fit_speed_exponent`: the best n of ``F = F0 + c V^n``.
    per_area : float
        c / (d_c z) (kg/m^3): the coefficient per unit area of the rod's immersed side, to set
        beside the paper's beta (1569.7 kg/m^3 on A_h = d_c z) -- for a rod at angle q moved
        vertically, the paper's law gives ``beta |tan q|`` and dynamic RFT, with the book's
        ``lambda = beta/rho``, ``beta sin^2 q |tan q|``.
    """

    motion: str
    direction: str
    angle_deg: float
    depth: float
    speeds: tuple
    forces: tuple
    errors: tuple
    fit: SpeedFit
    power: dict
    per_area: float


@dataclass(frozen=True)
class AngleLaw:
    """How the plunging rod's static force and its V^2 coefficient depend on the angle, at
    one depth.

    Attributes
    ----------
    depth : float
    angles : tuple of float
    static_ratio, static_ratio_se : tuple of float
        The slowest plunge's force at each angle over that of the vertical rod, and its
        standard error (first-order propagation of the two means' errors).
    static_ratio_paper, static_ratio_rft : tuple of float
        What the two laws give: 1/cos q, and alpha_z(q)/(alpha_z(0) cos q).
    drag_ratio, drag_ratio_se : float
        (c(60) - c(0)) / (c(30) - c(0)): the growth of c with angle beyond the vertical rod's.
    drag_ratio_paper, drag_ratio_rft : float
        The same for a drag on the projected area (tan q: 3.0) and on the normal velocity
        only (sin^2 q tan q: 9.0).
    """

    depth: float
    angles: tuple
    static_ratio: tuple
    static_ratio_se: tuple
    static_ratio_paper: tuple
    static_ratio_rft: tuple
    drag_ratio: float
    drag_ratio_se: float
    drag_ratio_paper: float
    drag_ratio_rft: float


@dataclass(frozen=True)
class WithdrawRatio:
    """Plunging over withdrawing resisting force at one depth (slowest speed, one angle).

    Attributes
    ----------
    angle_deg, depth : float
    plunge, withdraw : float
        Mean resisting forces (N).
    ratio, ratio_se : float
    ratio_paper, ratio_rft : float
        The paper's (eta_v and lambda of each direction) and RFT's
        (alpha_z(down) / -alpha_z(up)).
    """

    angle_deg: float
    depth: float
    plunge: float
    withdraw: float
    ratio: float
    ratio_se: float
    ratio_paper: float
    ratio_rft: float


@dataclass(frozen=True)
class DemAnalysis:
    """Everything :func:`analyse` finds in one CSV file.

    Attributes
    ----------
    path : str
    current : bool
        :func:`made_by_current_script` of the file.
    header : list of str
    n_discs : int
    d_mean : float
        Mean grain diameter (m).
    bulk_density : float
        The settled bed's (kg/m^3).
    slowest : float
        The slowest speed (m/s): the static laws' runs.
    depth_laws : list of DepthLaw
    speed_laws : list of SpeedLaw
    angle_laws : list of AngleLaw
    withdraw_ratios : list of WithdrawRatio
    """

    path: str
    current: bool
    header: list
    n_discs: int
    d_mean: float
    bulk_density: float
    slowest: float
    depth_laws: list
    speed_laws: list
    angle_laws: list
    withdraw_ratios: list


def _subset(data: dict, mask: np.ndarray) -> dict:
    return {k: v[mask] for k, v in data.items()}


def _vertical_series(data, run, direction, d_mean):
    """Depths and resisting forces of one vertical run's phase, the reversal's first two grain
    diameters left out of a withdrawal."""
    m = (data["run"] == run) & (data["direction"] == direction)
    z, f = data["tip_depth_m"][m], resisting_force(_subset(data, m))
    if direction == "withdraw" and z.size:
        keep = z <= z.max() - 2 * d_mean
        z, f = z[keep], f[keep]
    return z, f


def _near(z, f, depth, half, lag1):
    return window_mean(f[np.abs(z - depth) <= half], lag1)


def _paper_vertical(fit: PowerFit, z, f, z_lo, z_hi, angle_deg, direction, rho):
    lam_paper = PAPER.lambda_plunge if direction == "plunge" else PAPER.lambda_withdraw
    eta_paper = PAPER.eta_v_plunge if direction == "plunge" else PAPER.eta_v_withdraw
    scale = G * rho * math.pi * D_C ** 2 / (4 * math.cos(math.radians(angle_deg)))

    def eta(k, lam):  # F = eta (z/d_c)^lam scale z = eta scale d_c^-lam z^(1+lam)
        return k * D_C ** lam / scale

    lam = fit.exponent - 1.0
    k_paper = fit_fixed_exponent(z, f, 1.0 + lam_paper, z_lo, z_hi)
    return {"lambda": lam, "lambda_se": fit.exponent_se, "eta_v": eta(fit.prefactor, lam),
            "eta_v_at_paper_lambda": eta(k_paper, lam_paper) if k_paper else math.nan,
            "prefactor_at_paper_lambda": k_paper if k_paper else math.nan,
            "lambda_paper": lam_paper, "eta_v_paper": eta_paper}


def _rft_terms(z, f, z_lo, z_hi, angle_deg, direction):
    k2 = fit_fixed_exponent(z, f, 2.0, z_lo, z_hi)
    cos_q = math.cos(math.radians(angle_deg))
    zeta_alpha = 2.0 * k2 * cos_q / D_C * 1e-6 if k2 else math.nan  # N/m^3 -> N/cm^3
    alpha = rft_alpha(angle_deg, direction)
    return {"zeta_alpha": zeta_alpha, "alpha_generic": alpha, "zeta": zeta_alpha / alpha,
            "prefactor_z2": k2 if k2 else math.nan}


def _depth_law(motion, direction, angle, speed, run, z, f, z_lo, z_hi, rho, d_mean, forces):
    corr = motion == "vertical"  # the horizontal law's forces come from separate runs
    fit = fit_power(z, f, z_lo, z_hi, corr)
    if fit is None:
        return None
    mid = math.sqrt(fit.z_min * fit.z_max)
    shallow = fit_power(z, f, z_lo, mid, corr)
    deep = fit_power(z, f, mid, z_hi, corr)
    up = fit_power(z + 0.25 * d_mean, f, z_lo, z_hi, corr)
    down = fit_power(z - 0.25 * d_mean, f, z_lo, z_hi, corr)
    shift = up.exponent - down.exponent if up and down else math.nan
    if motion == "vertical":
        paper = _paper_vertical(fit, z, f, z_lo, z_hi, angle, direction, rho)
    else:
        k2 = fit_fixed_exponent(z, f, 2.0, z_lo, z_hi)
        paper = {"eta_h": k2 / (G * rho * D_C) if k2 else math.nan, "eta_h_paper": PAPER.eta_h,
                 "exponent_paper": 2.0}
    rft = _rft_terms(z, f, z_lo, z_hi, angle, direction)
    two = fit_tip_and_sides(z, f, z_lo, z_hi, corr)
    if two is not None:
        at = min(0.06, fit.z_max)
        total = two["tip"] * at + two["side"] * at * at
        # the end moves as the rod does: a horizontal plate pushed down, pulled up or sideways
        end = {"plunge": (0.0, 0.5 * math.pi), "withdraw": (0.0, -0.5 * math.pi),
               "drag": (0.0, 0.0)}[direction]
        alpha_end = _generic_alpha(*end, 1 if direction == "drag" else 2)
        two = dict(two, side_share=two["side"] * at * at / total if total else math.nan,
                   zeta_tip=two["tip"] / D_C ** 2 * 1e-6 / alpha_end,
                   zeta_side=2 * two["side"] * math.cos(math.radians(angle)) / D_C * 1e-6
                   / rft["alpha_generic"])
    return DepthLaw(motion, direction, angle, speed, run, fit, shallow, deep, shift, paper, rft,
                    two, forces)


def _drag_means(data, d_mean):
    """``{(depth, speed): (mean, se, n, actual depth)}``: the steady sideways resisting force,
    averaged over the second half of each drag."""
    out = {}
    drag = data["direction"] == "drag"
    for run in dict.fromkeys(data["run"][drag]):
        m = drag & (data["run"] == run)
        dx = data["rod_dx_m"][m]
        travel = dx.max()
        f = resisting_force(_subset(data, m))
        steady = dx >= 0.5 * travel
        mean, se, n = window_mean(f[steady], _lag1(f[steady]))
        key = (float(data["target_depth_m"][m][0]), float(data["speed_m_s"][m][0]))
        out[key] = (mean, se, n, float(data["tip_depth_m"][m][steady].mean()))
    return out


def analyse(path: str | Path | None = None) -> DemAnalysis:
    """Fit the static depth laws, the speed laws, the angle laws and the plunge/withdraw ratios
    of one CSV file written by ``scripts/dem_runs.py``.

    The static laws use the slowest speed's samples deeper than one mean grain diameter (a
    withdrawal's also leave out the first two grain diameters after the reversal); the forces
    at fixed depths are means over +-5 mm (vertical) or over the second half of a drag
    (horizontal).

    Parameters
    ----------
    path : str or Path
        The CSV file (by default the one the book ships).

    Returns
    -------
    DemAnalysis
    """
    path = DATA if path is None else path
    data = read_forces(path)
    d_mean = float(data["d_mean_m"][0])
    rho = float(data["bulk_density_kg_m3"][0])
    speeds = sorted(set(data["speed_m_s"].tolist()))
    slowest = speeds[0]
    half = 5e-3
    vertical = data["motion"] == "vertical"
    depth_laws, speed_laws, angle_laws, ratios = [], [], [], []
    angles = sorted(set(data["angle_deg"][vertical].tolist()))
    lags = {}

    # static depth laws of the vertical series (the slowest runs, the insert run among them)
    slow_runs = list(dict.fromkeys(data["run"][vertical & (data["speed_m_s"] == slowest)]))
    for run in slow_runs:
        m = data["run"] == run
        angle = float(data["angle_deg"][m][0])
        for direction in ("plunge", "withdraw"):
            z, f = _vertical_series(data, run, direction, d_mean)
            if not z.size:
                continue
            fit = fit_power(z, f, d_mean)
            lag = fit.lag1 if fit else _lag1(f)
            lags[(run, direction)] = lag
            forces = {d: _near(z, f, d, half, lag) for d in DEPTHS if z.max() >= d + half}
            law = _depth_law("vertical", direction, angle, slowest, run, z, f, d_mean, math.inf,
                             rho, d_mean, forces)
            if law is not None:
                depth_laws.append(law)

    # the horizontal static law: steady drag forces at the slowest speed, one per depth
    drags = _drag_means(data, d_mean)
    slow = sorted((k[0], v) for k, v in drags.items() if k[1] == slowest)
    if len(slow) >= 4:
        z = np.array([v[3] for _, v in slow])
        f = np.array([v[0] for _, v in slow])
        forces = {depth: v[:3] for depth, v in slow}
        law = _depth_law("horizontal", "drag", 0.0, slowest, "drag", z, f, 0.0, math.inf, rho,
                         d_mean, forces)
        if law is not None:
            depth_laws.append(law)

    # speed laws: vertical runs at fixed depths, drags at their depths
    for angle in angles:
        for direction in ("plunge", "withdraw"):
            for depth in DEPTHS:
                vs, fs, es = [], [], []
                for v in speeds:
                    m = (vertical & (data["angle_deg"] == angle) & (data["speed_m_s"] == v)
                         & (data["run"] != "insert"))
                    runs = list(dict.fromkeys(data["run"][m]))
                    if len(runs) != 1:
                        continue
                    z, f = _vertical_series(data, runs[0], direction, d_mean)
                    if not z.size or z.max() < depth + half:
                        continue
                    mean, se, n = _near(z, f, depth, half, _lag1(f[np.abs(z - depth) <= half]))
                    if n >= 2:
                        vs.append(v)
                        fs.append(mean)
                        es.append(se)
                if len(set(vs)) >= 3:
                    fit = fit_speed(vs, fs, es)
                    speed_laws.append(SpeedLaw("vertical", direction, angle, depth, tuple(vs),
                                               tuple(fs), tuple(es), fit,
                                               fit_speed_exponent(vs, fs, es),
                                               fit.coefficient / (D_C * depth)))
    for depth in sorted({k[0] for k in drags}):
        rows = sorted((k[1], v) for k, v in drags.items() if k[0] == depth)
        if len(rows) >= 3:
            vs = [v for v, _ in rows]
            fs = [r[0] for _, r in rows]
            es = [r[1] for _, r in rows]
            fit = fit_speed(vs, fs, es)
            speed_laws.append(SpeedLaw("horizontal", "drag", 0.0, depth, tuple(vs), tuple(fs),
                                       tuple(es), fit, fit_speed_exponent(vs, fs, es),
                                       fit.coefficient / (D_C * depth)))

    # the angle laws of the plunge: static ratios and the growth of c
    plunges = {law.angle_deg: law for law in depth_laws
               if law.motion == "vertical" and law.direction == "plunge" and law.run != "insert"}
    coeffs = {(s.angle_deg, s.depth): s.fit for s in speed_laws
              if s.motion == "vertical" and s.direction == "plunge"}
    alpha0 = rft_alpha(0.0, "plunge")
    if 0.0 in plunges and len(plunges) >= 2:
        for depth in DEPTHS:
            qs = [q for q in sorted(plunges) if depth in plunges[q].forces]
            if 0.0 not in qs:
                continue
            base, base_se, _ = plunges[0.0].forces[depth]
            static = tuple(plunges[q].forces[depth][0] / base for q in qs)
            static_se = tuple(
                abs(r) * math.sqrt((plunges[q].forces[depth][1] / plunges[q].forces[depth][0])
                                   ** 2 + (base_se / base) ** 2)
                for q, r in zip(qs, static, strict=True))
            paper = tuple(1.0 / math.cos(math.radians(q)) for q in qs)
            rft = tuple(rft_alpha(q, "plunge") / alpha0 / math.cos(math.radians(q)) for q in qs)
            ratio = ratio_se = math.nan
            if all((q, depth) in coeffs for q in (0.0, 30.0, 60.0)):
                c0, c30, c60 = (coeffs[(q, depth)] for q in (0.0, 30.0, 60.0))
                num = c60.coefficient - c0.coefficient
                den = c30.coefficient - c0.coefficient
                ratio = num / den
                # first-order propagation, the three fits independent
                ratio_se = abs(ratio) * math.sqrt(
                    (c60.coefficient_se ** 2 + c0.coefficient_se ** 2) / num ** 2
                    + (c30.coefficient_se ** 2 + c0.coefficient_se ** 2) / den ** 2)
            t30, t60 = math.tan(math.radians(30)), math.tan(math.radians(60))
            s30, s60 = math.sin(math.radians(30)) ** 2, math.sin(math.radians(60)) ** 2
            angle_laws.append(AngleLaw(depth, tuple(qs), static, static_se, paper, rft, ratio,
                                       ratio_se,
                                       t60 / t30, s60 * t60 / (s30 * t30)))

    # plunge over withdraw at the slowest speed
    withdraws = {law.run: law for law in depth_laws if law.direction == "withdraw"}
    for law in depth_laws:
        if law.direction != "plunge" or law.run not in withdraws:
            continue
        back = withdraws[law.run]
        for depth in DEPTHS:
            if depth not in law.forces or depth not in back.forces:
                continue
            (fp, ep, _), (fw, ew, _) = law.forces[depth], back.forces[depth]
            ratio = fp / fw if fw else math.nan
            se = abs(ratio) * math.sqrt((ep / fp) ** 2 + (ew / fw) ** 2) if fw and fp else math.nan
            paper = (PAPER.eta_v_plunge / PAPER.eta_v_withdraw
                     * (depth / D_C) ** (PAPER.lambda_plunge - PAPER.lambda_withdraw))
            rft = rft_alpha(law.angle_deg, "plunge") / rft_alpha(law.angle_deg, "withdraw")
            ratios.append(WithdrawRatio(law.angle_deg, depth, fp, fw, ratio, se, paper, rft))

    header = read_header(path)
    return DemAnalysis(str(path), made_by_current_script(path), header,
                       int(data["n_discs"][0]), d_mean, rho, slowest, depth_laws, speed_laws,
                       angle_laws, ratios)


# -- the two laws against the grains ----------------------------------------------------------

@dataclass(frozen=True)
class LawComparison:
    """One feature of the force that the two laws predict differently, beside the grains'.

    Attributes
    ----------
    kind : str
        ``"plunge exponent"``, ``"withdraw exponent"`` (the static force's depth exponent),
        ``"plunge/withdraw"`` (the ratio of the two static forces at one depth) or
        ``"angle"`` (the static plunging force of the tilted rod over the vertical one's).
    angle_deg : float
        The rod's angle from the vertical (for ``"angle"``: the tilted rod's).
    depth : float or None
        The depth (m) of a ratio; None for an exponent.
    dem, dem_se : float
        The discrete-element value and its standard error.
    paper, rft : float
        What the paper's point law and RFT (Li et al.'s generic form) give; neither depends on
        a calibration, both being ratios or exponents.
    closer : str
        :func:`closer_law` of the four numbers.
    paper_within, rft_within : bool
        :func:`within`: whether each law's value lies within the same number of standard
        errors of the grains' (a law can be the nearer one and still miss).
    """

    kind: str
    angle_deg: float
    depth: float | None
    dem: float
    dem_se: float
    paper: float
    rft: float
    closer: str
    paper_within: bool
    rft_within: bool

    @classmethod
    def of(cls, kind, angle_deg, depth, dem, se, paper, rft, sigmas):
        return cls(kind, float(angle_deg), depth, float(dem), float(se), float(paper),
                   float(rft), closer_law(dem, se, paper, rft, sigmas),
                   within(dem, se, paper, sigmas), within(dem, se, rft, sigmas))


def closer_law(dem: float, se: float, paper: float, rft: float, sigmas: float = 2.0) -> str:
    """Which law's value lies nearer the grains' one, robustly: ``"paper"`` or ``"rft"`` when
    the nearer law stays the nearer one for every value within ``sigmas`` standard errors of
    ``dem`` -- that is, when ``dem`` lies more than ``sigmas * se`` from the midpoint of the
    two laws' values, on the nearer one's side; ``"neither"`` otherwise, when the laws agree,
    or when a number is not finite."""
    if not all(math.isfinite(v) for v in (dem, se, paper, rft)) or se < 0 or paper == rft:
        return "neither"
    middle = 0.5 * (paper + rft)
    if abs(dem - middle) <= sigmas * se:
        return "neither"
    return "paper" if (dem - middle) * (paper - middle) > 0 else "rft"


def within(dem: float, se: float, value: float, sigmas: float = 2.0) -> bool:
    """Whether ``value`` lies within ``sigmas`` standard errors of ``dem``."""
    return bool(math.isfinite(dem) and math.isfinite(se) and abs(dem - value) <= sigmas * se)


def compare_laws(analysis: DemAnalysis, depth: float = 0.04,
                 sigmas: float = 2.0) -> list[LawComparison]:
    """The features of the static force on which the two laws differ whatever their
    calibration, each with the grains' value and :func:`closer_law`: the depth exponent of
    every vertical series at the slowest speed (the paper: 1 + lambda of its direction; RFT:
    2), the plunging over the withdrawing force at ``depth`` for each angle, and the tilted
    rods' plunging force over the vertical one's at ``depth`` (the paper: 1/cos q; RFT:
    alpha_z(q)/(alpha_z(0) cos q)).

    The second plunge of the vertical rod elsewhere in the bed (``insert``) is left out: it
    repeats the first.
    """
    if depth not in DEPTHS:
        raise ValueError(f"depth must be one of {DEPTHS} (got {depth!r})")
    out = []
    for law in analysis.depth_laws:
        if law.motion != "vertical" or law.run == "insert":
            continue
        paper = 1.0 + law.paper["lambda_paper"]
        f = law.fit
        out.append(LawComparison.of(f"{law.direction} exponent", law.angle_deg, None,
                                    f.exponent, f.exponent_se, paper, 2.0, sigmas))
    for r in analysis.withdraw_ratios:
        if r.depth == depth:
            out.append(LawComparison.of("plunge/withdraw", r.angle_deg, depth, r.ratio,
                                        r.ratio_se, r.ratio_paper, r.ratio_rft, sigmas))
    for g in analysis.angle_laws:
        if g.depth != depth:
            continue
        for q, r, se, paper, rft in zip(g.angles, g.static_ratio, g.static_ratio_se,
                                        g.static_ratio_paper, g.static_ratio_rft, strict=True):
            if q != 0.0:
                out.append(LawComparison.of("angle", q, depth, r, se, paper, rft, sigmas))
    order = ("plunge exponent", "withdraw exponent", "plunge/withdraw", "angle")
    return sorted(out, key=lambda c: (order.index(c.kind), c.angle_deg))


def depth_panels(analysis: DemAnalysis, bins: int = 18) -> list[dict]:
    """What the chapter's force-against-depth figure draws, one dict per angle of the vertical
    runs at the slowest speed: ``angle_deg`` and, for ``plunge`` and ``withdraw``, the
    samples' means in ``bins`` logarithmic depth bins over the fitted window (``z``, ``force``;
    bins whose mean force is not positive are left out), the free power fit ``fit``
    (:class:`PowerFit`), and the two laws' forms with their prefactors fitted to the same
    samples: ``paper`` (exponent 1 + lambda) and ``rft`` (exponent 2), as ``(exponent,
    prefactor)``."""
    data = read_forces(analysis.path)
    panels = {}
    for law in analysis.depth_laws:
        if law.motion != "vertical" or law.run == "insert":
            continue
        z, f = _vertical_series(data, law.run, law.direction, analysis.d_mean)
        fit = law.fit
        edges = np.geomspace(fit.z_min, fit.z_max, bins + 1)
        index = np.clip(np.searchsorted(edges, z, side="right") - 1, 0, bins - 1)
        inside = (z >= fit.z_min) & (z <= fit.z_max)
        zs, fs = [], []
        for k in range(bins):
            m = inside & (index == k)
            if m.any() and f[m].mean() > 0:
                zs.append(float(np.sqrt(edges[k] * edges[k + 1])))
                fs.append(float(f[m].mean()))
        paper = (1.0 + law.paper["lambda_paper"], law.paper["prefactor_at_paper_lambda"])
        rft = (2.0, law.rft["prefactor_z2"])
        panel = panels.setdefault(law.angle_deg, {"angle_deg": law.angle_deg})
        panel[law.direction] = {"z": np.array(zs), "force": np.array(fs), "fit": fit,
                                "paper": paper, "rft": rft}
    return [panels[q] for q in sorted(panels)]


# -- the text --------------------------------------------------------------------------------

def _pm(value, se, digits=2):
    return f"{value:.{digits}f} +- {se:.{digits}f}"


def report(analysis: DemAnalysis) -> str:
    """The analysis as plain text: one table per kind of fit.

    Parameters
    ----------
    analysis : DemAnalysis

    Returns
    -------
    str
    """
    a = analysis
    out = [f"{a.path}: {a.n_discs} discs, mean diameter {a.d_mean * 1e3:g} mm, bulk density "
           f"{a.bulk_density:.1f} kg/m^3; made by the current script: {a.current}", "",
           "Static depth laws F = k z^a (slowest speed "
           f"{a.slowest:g} m/s, z > {a.d_mean * 1e3:g} mm)",
           "  series                    a (+-se)      n  excl  shallow  deep   surface+-d/4"
           "  paper terms                         RFT zeta*alpha  zeta"]
    for law in a.depth_laws:
        f = law.fit
        name = (f"{law.motion[:4]} q={law.angle_deg:g} {law.direction}"
                + (" (insert)" if law.run == "insert" else ""))
        loc = (f"{law.shallow.exponent:6.2f} " if law.shallow else "   -   ") + (
            f"{law.deep.exponent:6.2f}" if law.deep else "   -  ")
        if law.motion == "vertical":
            p = law.paper
            paper = (f"lam {p['lambda']:.2f} eta_v {p['eta_v']:.3g}; at lam {p['lambda_paper']:g}"
                     f" eta_v {p['eta_v_at_paper_lambda']:.3g} (paper {p['eta_v_paper']:g})")
        else:
            paper = f"eta_h {law.paper['eta_h']:.3g} (paper {law.paper['eta_h_paper']:g})"
        out.append(f"  {name:24s} {_pm(f.exponent, f.exponent_se):13s} {f.n:4d} {f.excluded:4d}"
                   f"  {loc}  {law.surface_shift:+6.2f}      {paper:36s}"
                   f"  {law.rft['zeta_alpha']:.3g} N/cm^3  {law.rft['zeta']:.3g}")
    out += ["", "Tip and sides F = A z + B z^2 (RFT: zeta of the end as a horizontal d_c x d_c "
            "plate, zeta of the side elements)"]
    for law in a.depth_laws:
        t = law.tip_and_sides
        if t is None:
            continue
        name = (f"{law.motion[:4]} q={law.angle_deg:g} {law.direction}"
                + (" (insert)" if law.run == "insert" else ""))
        out.append(f"  {name:24s} A {_pm(t['tip'], t['tip_se'], 1)} N/m, B "
                   f"{_pm(t['side'], t['side_se'], 0)} N/m^2, z^2 share at 6 cm "
                   f"{t['side_share']:.2f}; zeta end {t['zeta_tip']:.3g}, zeta side "
                   f"{t['zeta_side']:.3g}")
    out += ["", "Speed laws F = F0 + c V^2 at fixed depths (c/(d_c z) beside the paper's beta "
            f"{PAPER.beta:g} kg/m^3)"]
    for s in a.speed_laws:
        forces = " ".join(f"{v:g}:{x:.3g}" for v, x in zip(s.speeds, s.forces, strict=True))
        out.append(f"  {s.motion[:4]} q={s.angle_deg:g} {s.direction:8s} z={s.depth:g}: "
                   f"F0 {_pm(s.fit.static, s.fit.static_se)} N, c "
                   f"{_pm(s.fit.coefficient, s.fit.coefficient_se)} kg/m, c/(d_c z) "
                   f"{s.per_area:.4g} kg/m^3; best power {s.power['exponent']:.2f} "
                   f"[{s.power['low']:.2f}, {s.power['high']:.2f}]   [{forces}]")
    out += ["", "Angle laws of the plunge"]
    for g in a.angle_laws:
        out.append(f"  z={g.depth:g}: F(q)/F(0) at q={list(g.angles)}: DEM "
                   f"{[round(x, 2) for x in g.static_ratio]}, paper "
                   f"{[round(x, 2) for x in g.static_ratio_paper]}, RFT "
                   f"{[round(x, 2) for x in g.static_ratio_rft]}; (c60-c0)/(c30-c0) DEM "
                   f"{_pm(g.drag_ratio, g.drag_ratio_se)}, projected area "
                   f"{g.drag_ratio_paper:.1f}, normal velocity {g.drag_ratio_rft:.1f}")
    out += ["", "Plunging over withdrawing (slowest speed)"]
    for r in a.withdraw_ratios:
        out.append(f"  q={r.angle_deg:g} z={r.depth:g}: {r.plunge:.3g} N / {r.withdraw:.3g} N"
                   f" = {_pm(r.ratio, r.ratio_se, 1)}; paper {r.ratio_paper:.1f}, RFT "
                   f"{r.ratio_rft:.2f}")
    return "\n".join(out)
