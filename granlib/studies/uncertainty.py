"""Global sensitivity and uncertainty of the stopping time (Sobol indices, Monte Carlo).

The resistance coefficients beta, eta_h and the plunging and withdrawing eta_v, lambda were
measured on other bodies in other sands, so each is uncertain, and all of them at once.  This
module gives each a distribution around its value (and, if asked, the bed density ``rho`` and
the impact conditions), draws a quasi-random sample of all of them together and runs the exact
(event-driven) solution, or the method given, at every point, for one or several impact cases
with the same draws (:func:`run_study`; the runs on worker processes or a Dask cluster, and
written as sweep rows to a CSV file that a later study may resume).  From the stopping times:

* the distribution of the stopping time (Monte Carlo propagation, on the sample's ``A`` and
  ``B`` matrices: ``2 n_base`` independent draws of every input);
* Sobol's first-order index ``S1`` (the share of the variance of the stopping time that one
  input explains alone) and total index ``ST`` (its share with every interaction it takes part
  in), with bootstrap confidence intervals: Saltelli's sampling scheme on a scrambled Sobol'
  sequence and the estimators of Saltelli et al. (2010), as SALib implements them;
* the probability, over the inputs' uncertainty, that one case stops sooner than another
  (the same draws for both).

Distributions, on a multiplier ``f`` of the input's value (``value = nominal * f``), for a
relative range ``r``:

``uniform``
    ``f`` uniform on ``[1 - r, 1 + r]`` (the default, r = 0.3).
``normal``
    ``f`` normal with mean 1 and standard deviation ``r / 2`` (``1 +- r`` is its 95 %
    interval), cut at ``1 +- 1.5 r`` (three standard deviations: the value keeps its sign).
``lognormal``
    ``ln f`` normal with mean 0 and standard deviation ``ln(1 + r) / 2``: the 95 % interval
    is ``[1 / (1 + r), 1 + r]``.

A run without a stopping time (the tip leaves the bed, say) has none to attribute: its case's
Sobol indices are not defined (:class:`IndicesUndefined` says how many runs lack one), and the
Monte Carlo statistics count such runs apart.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..params import ParameterError, check_count, check_flag
from .cases import CHAIN_INPUTS, COEFFICIENTS, INPUTS, METHODS, resolve_chain, validate_case

__all__ = ["DISTRIBUTIONS", "DEFAULT_RANGE", "MAX_RANGE", "MIN_RANGE", "Factor", "factors",
           "varied_names", "sample", "run_study", "Study", "SobolIndices", "IndicesUndefined",
           "check_n_base", "MAX_N_BASE", "MIN_N_BASE"]

#: The distributions an input may take (see the module's notes).
DISTRIBUTIONS = ("uniform", "normal", "lognormal")
#: The default relative range ``r``: +-30 % around the paper's values.
DEFAULT_RANGE = 0.3
#: Largest relative range (a coefficient must stay positive).
MAX_RANGE = 0.6
#: Smallest relative range.  The stopping time is computed to a relative accuracy of about
#: the solver's tolerance, 1e-11 (``granlib.solvers.events.RTOL``; events are then located to 4
#: eps). A range r moves it by about e * r, e the elasticity of the stopping time to the input,
#: which is 1e-3 to 1 for the coefficients of the paper's cases; for that spread to stand
#: 100 times above the solver's error even at e = 1e-3, r must be at least 1e-6.  Below it
#: the indices would apportion numerical error (at r = 1e-16 they are noise; at 1e-20,
#: 1 +- r is 1 in floating point and the distribution is empty).
MIN_RANGE = 1e-6
#: A stopping time whose spread over the runs is within this fraction of its size is taken
#: as constant: 100 times the solver's relative tolerance (see MIN_RANGE).
CONSTANT_SPREAD = 1e-9
#: Smallest and largest number of base samples (powers of two, for the Sobol' sequence).
MIN_N_BASE = 8
#: The largest number of base samples.
MAX_N_BASE = 16384

#: Per model: the impact conditions and bed density that may be varied besides the
#: coefficients.
_EXTRA = {"single": ("rho", "q0", "dq0"), "double": ("rho", "q10", "q20", "dq10", "dq20")}


def varied_names(kind: str, n_links: int = 2) -> tuple:
    """The inputs of the ``kind`` model an uncertainty study may vary: the six coefficients,
    the bed density ``rho`` and the impact conditions (the chain's ``q0_1`` ... ``dq0_n``)."""
    if kind == "chain":
        links = range(1, n_links + 1)
        return (*COEFFICIENTS, "rho", *(f"q0_{i}" for i in links),
                *(f"dq0_{i}" for i in links))
    if kind not in _EXTRA:
        raise ParameterError(f"model must be 'single', 'double' or 'chain' (got {kind!r})")
    return (*COEFFICIENTS, *_EXTRA[kind])


@dataclass(frozen=True)
class Factor:
    """One uncertain input: its name (an input of :data:`granlib.studies.cases.INPUTS`), its
    distribution (one of :data:`DISTRIBUTIONS`) and relative range ``r`` in [1e-6, 0.6]
    (:data:`MIN_RANGE`, :data:`MAX_RANGE`)."""

    name: str
    distribution: str = "uniform"
    range: float = DEFAULT_RANGE

    def salib(self):
        """SALib's name and parameters of the multiplier's distribution."""
        r = self.range
        if self.distribution == "uniform":
            return "unif", [1.0 - r, 1.0 + r]
        if self.distribution == "normal":
            return "truncnorm", [1.0 - 1.5 * r, 1.0 + 1.5 * r, 1.0, r / 2.0]
        return "lognorm", [0.0, math.log1p(r) / 2.0]

    def describe(self) -> str:
        """``uniform +-30 %`` and the like."""
        pct = f"{self.range * 100:g} %"
        return {"uniform": f"uniform ±{pct}", "normal": f"normal, ±{pct} at 2 sd",
                "lognormal": f"log-normal, ×/÷(1 + {pct}) at 2 sd"}[self.distribution]


def _check_range(value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) \
            or not math.isfinite(value) or not MIN_RANGE <= value <= MAX_RANGE:
        raise ParameterError(f"range must be a relative range in [{MIN_RANGE:g}, "
                             f"{MAX_RANGE:g}] (got {value!r}); below {MIN_RANGE:g} the "
                             f"stopping time's spread is the solver's error")
    return float(value)


def _check_distribution(value):
    if not isinstance(value, str) or value not in DISTRIBUTIONS:
        raise ParameterError(f"distribution must be one of {', '.join(DISTRIBUTIONS)} "
                             f"(got {value!r})")
    return value


def factors(kind: str, vary=tuple(COEFFICIENTS), rel_range=DEFAULT_RANGE,
            distribution="uniform", n_links: int = 2) -> list[Factor]:
    """The factors of a study: each name of ``vary`` with its distribution and range.

    ``rel_range`` and ``distribution`` are one value for all, or a dict name -> value (names
    missing from it take :data:`DEFAULT_RANGE` / ``"uniform"``).
    """
    allowed = varied_names(kind, n_links)
    if isinstance(vary, str):
        vary = [v.strip() for v in vary.split(",")]
    vary = list(vary)
    if not vary:
        raise ParameterError("vary must name at least one input")
    for name in vary:
        if name not in allowed:
            raise ParameterError(f"vary: {name!r} is not an input the {kind} model can vary; "
                                 f"expected some of {', '.join(allowed)}")
    if len(set(vary)) != len(vary):
        raise ParameterError(f"vary names an input twice ({', '.join(vary)})")
    out = []
    for name in vary:
        r = rel_range.get(name, DEFAULT_RANGE) if isinstance(rel_range, dict) else rel_range
        d = distribution.get(name, "uniform") if isinstance(distribution, dict) \
            else distribution
        out.append(Factor(name, _check_distribution(d), _check_range(r)))
    return out


def check_n_base(n_base) -> int:
    """``n_base`` as a power of two in [:data:`MIN_N_BASE`, :data:`MAX_N_BASE`]."""
    allowed = (f"n_base must be a power of two in [{MIN_N_BASE}, {MAX_N_BASE}] (the Sobol' "
               f"sequence's balance)")
    n = check_count("n_base", n_base, 1, MAX_N_BASE) if not isinstance(n_base, bool) else 0
    if n < MIN_N_BASE or n & (n - 1):
        raise ParameterError(f"{allowed} (got {n_base!r})")
    return n


def _problem(facs):
    dists = [f.salib() for f in facs]
    return {"num_vars": len(facs), "names": [f.name for f in facs],
            "bounds": [b for _, b in dists], "dists": [d for d, _ in dists]}


def _check_seed(seed):
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) \
            or not 0 <= seed < 2**32:
        raise ParameterError(f"seed must be an integer in [0, 2^32) (got {seed!r})")
    return int(seed)


def sample(facs: list[Factor], n_base: int, seed: int = 0) -> np.ndarray:
    """Saltelli's sample of the multipliers: ``n_base * (k + 2)`` rows, ``k`` factors (the
    blocks ``A``, ``AB_1`` ... ``AB_k``, ``B`` of each base point, as SALib orders them).

    The first ``m * (k + 2)`` rows are the sample of ``m`` base points (same seed), so the
    indices of any smaller power of two come from the same runs.
    """
    from SALib.sample import sobol

    n_base = check_n_base(n_base)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # SALib's notes on the sequence's balance
        return sobol.sample(_problem(facs), n_base, calc_second_order=False, scramble=True,
                            seed=_check_seed(seed))


def _nominals(kind, base, facs):
    """Each factor's value in the case ``base`` (the defaults where ``base`` has none)."""
    if kind == "chain":
        v = resolve_chain(base)
        out = {}
        for f in facs:
            if f.name in CHAIN_INPUTS:
                out[f.name] = v[f.name]
            else:
                name, link = f.name.rsplit("_", 1)
                if int(link) > v["n"]:
                    raise ParameterError(f"vary: {f.name} names link {link}, but the chain "
                                         f"has n = {v['n']} links")
                out[f.name] = v[name][int(link) - 1]
        return out
    table = INPUTS[kind]
    return {f.name: float(base.get(f.name, table[f.name][0])) for f in facs}


def _case_inputs(kind, base, facs, multipliers):
    """The inputs of every run: ``base`` with each factor's nominal value times its
    multiplier, for each row of ``multipliers``."""
    nominal = _nominals(kind, base, facs)
    names = [f.name for f in facs]
    scale = np.array([nominal[n] for n in names])
    values = multipliers * scale
    return [dict(base, **{n: float(x) for n, x in zip(names, row, strict=True)})
            for row in values]


@dataclass(frozen=True)
class SobolIndices:
    """Sobol indices of one input: first order ``S1`` and total ``ST`` with the half-widths
    of their bootstrap confidence intervals (``S1_conf``, ``ST_conf``, at ``conf_level``)."""

    name: str
    S1: float
    S1_conf: float
    ST: float
    ST_conf: float

    def to_dict(self) -> dict:
        return {"S1": self.S1, "S1_conf": self.S1_conf, "ST": self.ST,
                "ST_conf": self.ST_conf}


class IndicesUndefined(ParameterError):
    """Some runs of the case have no stopping time, so its Sobol indices are not defined."""


@dataclass
class Study:
    """The runs of an uncertainty study and what follows from them.

    Attributes
    ----------
    kind : str
        ``"single"``, ``"double"`` or ``"chain"``.
    factors : list of Factor
        The uncertain inputs.
    cases : list of dict
        The impact cases (inputs of :func:`granlib.studies.cases.run_case`), all run on the same
        draws.
    n_base, seed : int
        Base samples and the seed of the scrambled Sobol' sequence.
    multipliers : numpy.ndarray
        ``(n_base * (k + 2), k)``: each run's multiplier of each factor.
    times : numpy.ndarray
        ``(n_base * (k + 2), len(cases))``: stopping times (s), NaN where a run has none.
    messages : list of dict
        Per case: status message -> number of runs without a stopping time.
    """

    kind: str
    factors: list
    cases: list
    n_base: int
    seed: int
    multipliers: np.ndarray
    times: np.ndarray
    messages: list = field(default_factory=list)
    method: str = "events"
    #: Runs computed and reused from an earlier ``csv`` file (``resume``).
    computed: int = 0
    reused: int = 0
    #: What ``resume`` did not reuse of the earlier file (``edited``, ``legacy``: the counts
    #: of :func:`granlib.studies.sweep.write_cases`).
    resumed: dict = field(default_factory=dict)

    @property
    def runs(self) -> int:
        """Simulations in the study (every draw of every case)."""
        return self.times.size

    def _block(self):
        return len(self.factors) + 2

    def _mc_rows(self, n_base=None):
        n = self.n_base if n_base is None else n_base
        rows = np.arange(n * self._block())
        position = rows % self._block()
        return rows[(position == 0) | (position == self._block() - 1)]

    def monte_carlo(self, case: int = 0) -> np.ndarray:
        """The stopping times of the ``2 n_base`` independent draws (matrices ``A`` and
        ``B``) of case ``case``, NaN where a run has none."""
        return self.times[self._mc_rows(), case]

    def missing(self, case: int = 0) -> float:
        """Fraction of the independent draws of case ``case`` without a stopping time."""
        return float(np.mean(np.isnan(self.monte_carlo(case))))

    def summary(self, case: int = 0) -> dict:
        """Mean, standard deviation, 5 %, 50 % and 95 % quantiles of the stopping time (s)
        over the draws that have one, and the fraction that has none."""
        t = self.monte_carlo(case)
        stopped = t[~np.isnan(t)]
        out = {"draws": int(t.size), "without_stopping_time": int(t.size - stopped.size)}
        if stopped.size:
            q5, q50, q95 = np.quantile(stopped, [0.05, 0.5, 0.95])
            out.update(mean=float(stopped.mean()), sd=float(stopped.std(ddof=1))
                       if stopped.size > 1 else 0.0, q05=float(q5), median=float(q50),
                       q95=float(q95))
        return out

    def sobol(self, case: int = 0, n_base: int | None = None, num_resamples: int = 500,
              conf_level: float = 0.95, seed: int = 0) -> list[SobolIndices]:
        """Sobol indices of the stopping time of case ``case`` (SALib's ``sobol.analyze``),
        from the first ``n_base`` base samples (default: all), in the order of the factors.

        Raises :class:`IndicesUndefined` when a run of those has no stopping time.
        """
        from SALib.analyze import sobol

        n = self.n_base if n_base is None else check_n_base(n_base)
        if n > self.n_base:
            raise ParameterError(f"n_base must be at most the study's {self.n_base} (got {n})")
        y = self.times[:n * self._block(), case]
        lacking = int(np.isnan(y).sum())
        if lacking:
            reasons = "; ".join(f"{m} ({k})" for m, k in self.messages[case].items())
            raise IndicesUndefined(f"{lacking} of {y.size} runs of case {case + 1} have no "
                                   f"stopping time ({reasons}): Sobol indices of the stopping "
                                   f"time are not defined; narrow the range or vary fewer "
                                   f"inputs")
        spread = float(np.ptp(y))
        if spread <= CONSTANT_SPREAD * float(np.max(np.abs(y))):
            # a spread at the level of the solver's error: indices of it would be noise
            raise IndicesUndefined(
                f"the stopping time of case {case + 1} does not vary beyond the solver's "
                f"accuracy (spread {spread:.2g} s over {y.size} runs, at most "
                f"{CONSTANT_SPREAD:g} of its value): Sobol indices are not defined; widen "
                f"the range or vary other inputs")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = sobol.analyze(_problem(self.factors), y, calc_second_order=False,
                                num_resamples=num_resamples, conf_level=conf_level,
                                # a generator: SALib leaves its resampling unseeded for seed 0
                                seed=np.random.default_rng(_check_seed(seed)))
        return [SobolIndices(f.name, float(res["S1"][i]), float(res["S1_conf"][i]),
                             float(res["ST"][i]), float(res["ST_conf"][i]))
                for i, f in enumerate(self.factors)]

    def p_sooner(self, first: int, second: int) -> tuple[float, int]:
        """``(P, n)``: the fraction of the ``n`` independent draws in which both cases stop
        where case ``first`` stops sooner than case ``second``."""
        a, b = self.monte_carlo(first), self.monte_carlo(second)
        both = ~(np.isnan(a) | np.isnan(b))
        n = int(both.sum())
        return (float(np.mean(a[both] < b[both])) if n else float("nan")), n


def _check_cases(kind, cases):
    if cases is None:
        return [{}]
    if isinstance(cases, dict):
        return [dict(cases)]
    if not isinstance(cases, (list, tuple)) or not cases \
            or not all(isinstance(c, dict) for c in cases):
        raise ParameterError(f"cases must be a dict of inputs or a non-empty list of them "
                             f"(got {cases!r})")
    return [dict(c) for c in cases]


def study_jobs(kind, facs, cases, n_base, seed):
    """The multipliers and every run's inputs, draw-major (all cases of draw 0, then of draw
    1, ...): the order of the rows of a study's CSV file."""
    multipliers = sample(facs, n_base, seed)
    per_case = [_case_inputs(kind, base, facs, multipliers) for base in cases]
    runs = [per_case[c][r] for r in range(len(multipliers)) for c in range(len(cases))]
    return multipliers, runs


def run_study(kind: str, cases=None, vary=tuple(COEFFICIENTS), rel_range=DEFAULT_RANGE,
              distribution="uniform", n_base: int = 1024, seed: int = 0,
              method: str = "events", jobs: int | None = None, csv=None, resume: bool = False,
              progress=False, isolate: bool = False, scheduler: str | None = None) -> Study:
    """Run an uncertainty study: ``n_base * (k + 2)`` draws of the ``k`` inputs of ``vary``,
    each case of ``cases`` at every draw.

    Parameters
    ----------
    kind : {"single", "double", "chain"}
    cases : dict or list of dict, optional
        The impact cases (inputs of :func:`granlib.studies.cases.run_case`; default: the paper's).
    vary, rel_range, distribution
        The uncertain inputs and their distributions (:func:`factors`).
    n_base : int
        Base samples, a power of two in [8, 16384].
    seed : int
        Seed of the scrambled Sobol' sequence.
    method : str
        The solution method (``"events"``, the exact solution, by default).
    jobs, progress, isolate, scheduler
        Where the runs go: ``jobs`` local processes or the Dask scheduler at ``scheduler``
        (as :func:`granlib.studies.sweep.run_sweep`).
    csv : path, optional
        Write every run (inputs and ``--json`` outputs, one row each, draw-major) to this
        file atomically; ``resume=True`` reuses the rows of an earlier such file.

    Examples
    --------
    >>> from granlib.studies.uncertainty import run_study
    >>> s = run_study("single", {"dq0": -1.5}, vary="beta,eta_h", n_base=8, jobs=1)
    >>> s.runs, [i.name for i in s.sobol()]
    (32, ['beta', 'eta_h'])
    """
    from .sweep import _check_jobs, _check_progress, _rows_of, read_rows, refusals, write_cases

    if kind not in (*INPUTS, "chain"):
        raise ParameterError(f"model must be 'single', 'double' or 'chain' (got {kind!r})")
    cases = _check_cases(kind, cases)
    if not isinstance(method, str) or method not in METHODS[kind]:
        raise ParameterError(f"method must be one of {METHODS[kind]} (got {method!r})")
    n_links = max((resolve_chain(c)["n"] for c in cases), default=2) if kind == "chain" else 2
    facs = factors(kind, vary, rel_range, distribution, n_links)
    n_base = check_n_base(n_base)
    seed = _check_seed(seed)
    check_flag("resume", resume)
    for base in cases:  # the nominal cases themselves must be valid
        validate_case(kind, base, method, False)
    jobs = _check_jobs(jobs)
    mode = _check_progress(progress)
    multipliers, runs = study_jobs(kind, facs, cases, n_base, seed)
    reasons = refusals(kind, runs, method, False)
    if csv is not None:
        counts = write_cases(kind, runs, reasons, csv, method, False, jobs, resume, mode,
                             isolate, scheduler)
        _, rows = read_rows(csv)
        times = [float(r["stopping_time"]) if r["stopping_time"] != "" else math.nan
                 for r in rows]
        status = [int(r["status"]) for r in rows]
        messages = [r["message"] for r in rows]
    else:
        rows, computed = _rows_of(kind, runs, reasons, method, False, jobs, mode, isolate,
                                  scheduler=scheduler)
        counts = {"computed": computed, "reused": 0}
        times = [math.nan if r.get("stopping_time") is None else float(r["stopping_time"])
                 for r in rows]
        status = [int(r["status"]) for r in rows]
        messages = [r["message"] for r in rows]
    return _study(kind, facs, cases, n_base, seed, method, multipliers, times, status,
                  messages, counts)


def _study(kind, facs, cases, n_base, seed, method, multipliers, times, status, messages,
           counts):
    """The :class:`Study` of the runs' stopping times (NaN: none), statuses and messages,
    draw-major; a run that failed (a defect of granlib) raises."""
    from .sweep import FAILED

    if FAILED in status:
        i = status.index(FAILED)
        raise RuntimeError(f"run {i + 1} of the study failed: {messages[i]}")
    k = len(cases)
    times = np.array(times, dtype=float).reshape(len(multipliers), k)
    missing = [{} for _ in cases]
    for i, (t, m) in enumerate(zip(times.ravel(), messages, strict=True)):
        if math.isnan(t):
            missing[i % k][m] = missing[i % k].get(m, 0) + 1
    return Study(kind, facs, cases, n_base, seed, multipliers, times, missing, method,
                 counts["computed"], counts["reused"],
                 {k: counts[k] for k in ("edited", "legacy") if k in counts})
