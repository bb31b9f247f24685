"""The chapters' tables: their rows built from a study's results, as Markdown.

A chapter shows a table in one line, ``display(Markdown(tables.law_grains(comparisons)))``: the
function here picks the numbers out of the results, formats them and lays them out with
:func:`granlib.chapters.plotting.markdown_table`, so the notebook keeps the prose, the
equations, the figures and the few lines a reader would change.  A few small helpers
(:func:`dash`, :func:`bullets`, :func:`fields`) are the formatting every table shares.  No
function here runs a model: each takes results (plain numbers, the studies' records) and returns
text or rows.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .. import reference
from ..models.single import holding_torque_range
from ..studies.energy import TERMS
from .plotting import (
    markdown_table,
    microseconds_from,
    rest_case,
    rest_outcome,
    run_summary,
    seconds,
    seconds_fine,
    stop_kind_words,
    stop_outcome,
)
from .prose import (
    LawStop,
    agrees_with_printed,
    angle_clauses,
    angle_summary,
    euler_digits_line,
    indices_note,
    paper_step_lines,
    rejected_line,
    rest_line,
)

__all__ = ["DASH", "dash", "bullets", "fields", "LAW_MODEL_NAMES", "LAW_WORDS", "LAW_SHORT",
           "law_stop_text", "law_stop", "law_coefficients", "law_six_cases", "law_deepest",
           "law_grains", "NEARER", "free_link_ranges", "free_link_times", "free_link_counts",
           "free_link_data", "CHAIN_FAMILY_NAMES", "TERM_LABELS", "chain_cuts", "chain_end",
           "chain_equal_links", "chain_split", "chain_energy_bars", "chain_energy", "UQ_RATE",
           "impact_label", "uq_data", "uq_summary", "uq_indices", "uq_sooner", "step_error",
           "observed_order", "mean_order", "printed_status", "within_frame", "held_plunging",
           "AngleSweep", "sweep_angles", "sweep_text", "grid_outcomes", "stopping_map",
           "uq_notes", "uq_gaps", "uq_passing", "law_refinement", "convergence_single",
           "convergence_digits", "convergence_double", "convergence_summary", "printed_time",
           "rest_single", "rest_double", "rest_lines", "readings_table", "tableaux_table",
           "sensitivity_table", "work_share", "energy_shares", "grows_from_fastest",
           "conclusion_table", "single_methods", "double_methods", "double_phases",
           "phase_durations"]

#: What a cell shows when it has no value.
DASH = "—"


def dash(value, spec: str = ".4f", none: str = DASH) -> str:
    """``value`` formatted with ``spec`` (``format(value, spec)``), or ``none`` for None.

    Parameters
    ----------
    value : float, int or None
        The number of the cell.
    spec : str
        A format specification (``".4f"``, ``".3g"``, ``"+.2e"``).
    none : str
        The text of a cell without a value.

    Returns
    -------
    str
    """
    return none if value is None else format(value, spec)


def bullets(items: Iterable[str]) -> str:
    """One Markdown bullet (``* ...``) per item, one a line."""
    return "\n".join(f"* {t}" for t in items)


def fields(records: Iterable, names: Sequence[str]) -> list[list]:
    """The rows of a data file: for each record, the values of ``names``.

    Parameters
    ----------
    records : iterable
        Mappings (their items are read) or objects (their attributes are read); a name missing
        from a mapping gives None.
    names : sequence of str
        The keys or attributes, in the order of the columns.

    Returns
    -------
    list of list
    """
    return [[r.get(n) if isinstance(r, Mapping) else getattr(r, n) for n in names]
            for r in records]


# ----------------------------------------------------------------------------- the laws chapter

#: How the laws chapter names the two models.
LAW_MODEL_NAMES = {"single": "single pendulum", "double": "double pendulum"}

#: How the laws chapter's sentences name the laws.
LAW_WORDS = {"point": "point law", "sideways": "distributed law calibrated sideways",
             "plunge": "distributed law calibrated on a plunge"}

#: A run's end in a table cell of the laws chapter, by status, when it has no stopping time.
LAW_SHORT = {1: "no stop by t_max", 2: "tip left the bed", 5: "unstable", 7: "joint in the bed"}


def law_stop_text(run) -> str:
    """A run's stopping time to four decimals, or in a few words why it has none.

    ``run`` has ``stopping_time``, ``status`` and ``message``
    (:class:`granlib.studies.laws.LawRun`); a status without words of its own in
    :data:`LAW_SHORT` shows the run's message.
    """
    if run.stopping_time is not None:
        return f"{run.stopping_time:.4f}"
    return LAW_SHORT.get(run.status, run.message)


def law_stop(run) -> LawStop:
    """A run of :mod:`granlib.studies.laws` as the plain numbers the laws chapter's sentences
    are composed from (:class:`granlib.chapters.prose.LawStop`)."""
    return LawStop(run.rate, run.stopping_time, run.message)


def law_coefficients(coefficients, calibrations: Mapping, depth: float) -> str:
    """The coefficients of the paper's law beside those of the two calibrations of RFT.

    Parameters
    ----------
    coefficients : granlib.params.ResistanceCoefficients
        The paper's coefficients.
    calibrations : mapping
        ``"sideways"`` and ``"plunge"`` to a calibrated law with ``zeta`` and ``inertial``.
    depth : float
        The depth of the plunge calibration (m).

    Returns
    -------
    str
        A Markdown table.
    """
    side, plunge = calibrations["sideways"], calibrations["plunge"]
    c = coefficients
    rows = [["scale factor zeta", DASH, f"{side.zeta:.4f}", f"{plunge.zeta:.4f}"],
            ["inertial coefficient lambda", DASH, f"{side.inertial:.4f}",
             f"{plunge.inertial:.4f}"],
            ["eta_h, Eq. (3)", f"{c.eta_h:g}", DASH, DASH],
            ["eta_v, lambda plunging, Eq. (4)", f"{c.eta_v_plunge:g}, {c.lambda_plunge:g}",
             DASH, DASH],
            ["eta_v, lambda withdrawing, Eq. (4)",
             f"{c.eta_v_withdraw:g}, {c.lambda_withdraw:g}", DASH, DASH],
            ["beta, Eq. (1)-(2) (kg/m^3)", f"{c.beta:g}", DASH, DASH]]
    return markdown_table(["coefficient", "paper's law", "RFT, sideways rule",
                           f"RFT, plunge rule ({1e3 * depth:g} mm)"], rows)


def law_six_cases(runs: Mapping, cases: Sequence[tuple[str, float]], printed: Callable,
                  laws: Sequence[str]) -> str:
    """The paper's six impacts under each law: the stopping times beside the printed ones.

    Parameters
    ----------
    runs : mapping
        ``(model, rate, law)`` to its run (:class:`granlib.studies.laws.LawRun`).
    cases : sequence of (model, rate)
        The rows, in order.
    printed : callable
        ``printed(model, rate)``: the paper's printed text (:func:`granlib.reference.printed`).
    laws : sequence of str
        The columns after the printed value (:data:`granlib.studies.laws.COMPARED`).

    Returns
    -------
    str
        A Markdown table.
    """
    rows = [[LAW_MODEL_NAMES[m], f"{r:g}", printed(m, r)]
            + [law_stop_text(runs[m, r, law]) for law in laws] for m, r in cases]
    return markdown_table(["model", "rate (rad/s)", "paper's printed (s)",
                           "point law, exact (s)", "RFT sideways (s)", "RFT plunge (s)"], rows)


def law_deepest(runs: Mapping, cases: Sequence[tuple[str, float]], laws: Sequence[str]) -> str:
    """The deepest tip (mm) of each run of :func:`law_six_cases`, with its lead-in line."""
    rows = [[LAW_MODEL_NAMES[m], f"{r:g}"]
            + [f"{1e3 * runs[m, r, law].z_tip_max:.1f}" for law in laws] for m, r in cases]
    return "The deepest tip of each run (mm):\n\n" + markdown_table(
        ["model", "rate (rad/s)", "point law", "RFT sideways", "RFT plunge"], rows)


#: How the grains table names the law nearer to the grains.
NEARER = {"paper": "the paper's law", "rft": "RFT", "neither": "undecided"}


def law_grains(comparisons, feature_names: Mapping) -> str:
    """The features of the grains' forces beside the two laws' values of them.

    Parameters
    ----------
    comparisons : sequence
        The comparisons of :func:`granlib.studies.dem.compare_laws` (``kind``, ``depth``,
        ``angle_deg``, ``dem``, ``dem_se``, ``paper``, ``rft``, ``closer``).
    feature_names : mapping
        A feature's kind to its name (:data:`granlib.chapters.prose.FEATURE_NAMES`).

    Returns
    -------
    str
        A Markdown table.
    """
    rows = [[feature_names[c.kind] + ("" if c.depth is None else f" ({1e3 * c.depth:g} mm)"),
             f"{c.angle_deg:g}°", f"{c.dem:.2f} ± {c.dem_se:.2f}", f"{c.paper:.2f}",
             f"{c.rft:.2f}", NEARER[c.closer]] for c in comparisons]
    return markdown_table(["feature", "rod's angle", "grains (± one standard error)",
                           "paper's law", "RFT", "nearer"], rows)


def free_link_ranges(ranges: Mapping, units: Mapping, reasons: Mapping) -> str:
    """The free link's unknowns, the range each is sampled over and why.

    ``ranges`` maps a name to its (low, high), ``units`` and ``reasons`` a name to its unit and
    to the reason for its range (:data:`granlib.studies.free_link.RANGES` ...).
    """
    rows = [[name, f"{lo:g} to {hi:g} {units[name]}", reasons[name]]
            for name, (lo, hi) in ranges.items()]
    return markdown_table(["unknown", "range sampled", "why"], rows)


def free_link_times(measured: Mapping, angles: Sequence[float], summaries: Mapping) -> str:
    """The free link's measured stopping times beside each law's closest sample.

    Parameters
    ----------
    measured : mapping
        An angle (deg) to its published (impact speed, stopping time) texts
        (:data:`granlib.reference.FREE_LINK_MEASURED`).
    angles : sequence of float
        The angles, in the order of the samples' times.
    summaries : mapping
        A law to its summary (:func:`granlib.studies.free_link.summarise`): its ``best``
        sample's ``times[i][k]`` is the time of the k-th speed at the i-th angle (None: no stop).

    Returns
    -------
    str
        A Markdown table, one row per measurement.
    """
    rows = []
    for i, q in enumerate(angles):
        for k, (text_v, text_t) in enumerate(measured[q]):
            row = [f"{q:g}°", text_v, text_t]
            for summary in summaries.values():
                best = summary.best
                row.append(dash(None if best is None else best.times[i][k]))
            rows.append(row)
    return markdown_table(["angle q(0)", "impact speed (m/s), as published",
                           "measured stopping time (s), as published",
                           "point law, closest sample (s)", "RFT, closest sample (s)"], rows)


def free_link_counts(summaries: Mapping, law_names: Mapping, tolerance: float) -> str:
    """How many of each law's samples stop, follow the experiment's trends and fit it.

    Parameters
    ----------
    summaries : mapping
        A law to its summary (:func:`granlib.studies.free_link.summarise`).
    law_names : mapping
        A law to the name the table gives it.
    tolerance : float
        How close to each measured time a fitting sample comes (s).

    Returns
    -------
    str
        A Markdown table, one row per law.
    """
    rows = [[law_names[law], str(s.samples), str(s.stopped), str(s.faster_sooner),
             str(s.angle_order), str(s.all_trends), str(len(s.fits)),
             dash(None if s.best is None else 1e3 * s.best_error, ".1f")]
            for law, s in summaries.items()]
    return markdown_table(["law", "samples", "stop at all nine", "faster stops sooner",
                           "0° > 32° > 55°", "both trends",
                           f"all nine within {1e3 * tolerance:g} ms",
                           "closest: worst error (ms)"], rows)


def free_link_data(runs, angles: Sequence[float], speeds: int = 3) -> tuple[list, list]:
    """The header and rows of the free link's data file: each sample's law and unknowns and its
    stopping time at every measured angle and speed.

    Parameters
    ----------
    runs : sequence
        The samples' runs (:func:`granlib.studies.free_link.scan`): ``law``, ``sample`` (``L``,
        ``d_c``, ``link_density``, ``rho``, ``m``) and ``times`` (per angle, per speed).
    angles : sequence of float
        The angles (deg) of the measurements, in the order of ``times``.
    speeds : int
        The measured speeds per angle.

    Returns
    -------
    (list of str, list of list)
    """
    header = (["law", "L_m", "d_c_m", "link_density_kg_m3", "rho_kg_m3", "m_kg"]
              + [f"t_{q:g}deg_{k + 1}_s" for q in angles for k in range(speeds)])
    rows = [[r.law, r.sample.L, r.sample.d_c, r.sample.link_density, r.sample.rho, r.sample.m]
            + [t for row in r.times for t in row] for r in runs]
    return header, rows


# --------------------------------------------------------------------------- the chains chapter

#: How the chains chapter names the two ways of cutting the chain
#: (:data:`granlib.studies.chain_study.FAMILIES`).
CHAIN_FAMILY_NAMES = {"equal": "equal links", "split_upper": "split upper link"}

#: The four resistance terms (:data:`granlib.studies.energy.TERMS`) with the paper's equations.
TERM_LABELS = {"static_h": "static, horizontal (3)", "static_v": "static, vertical (4)",
               "drag_h": "drag, horizontal (1)", "drag_v": "drag, vertical (2)"}


def chain_cuts(n_links: Sequence[int], total_mass: float, total_length: float,
               q0_deg: Sequence[float]) -> str:
    """The chains of the chapter: for each cut and number of links, the links' masses, lengths
    and impact angles and the distance from the pivot to the tip.

    Parameters
    ----------
    n_links : sequence of int
        The numbers of links; the split upper link needs two at least (fewer are left out).
    total_mass, total_length : float
        The chain's mass (kg) and length (m).
    q0_deg : sequence of float
        The impact angles (deg), pivot end first.

    Returns
    -------
    str
        A Markdown table.
    """
    from ..studies import chain_study as cs

    rows = []
    for family in cs.FAMILIES:
        for n in n_links:
            if family == "split_upper" and n < 2:
                continue
            chain, q0 = cs.study_chain(family, n, total_mass, total_length, q0_deg)
            rate = cs.rigid_impact_rates(chain, q0, 1.0)[0]
            rows.append([CHAIN_FAMILY_NAMES[family], str(n),
                         ", ".join(f"{m:.3g}" for m in chain.m),
                         ", ".join(f"{v:.3g}" for v in chain.L),
                         ", ".join(f"{v:.3g}" for v in q0), f"{-1 / rate:.4f}"])
    return markdown_table(["cut", "n", "masses (kg)", "lengths (m)", "angles (deg)",
                           "|OT| (m)"], rows)


def chain_end(run: Mapping) -> str:
    """How a chain's run ended, in a table cell: its stopping time, the joint that reached the
    bed and when, or its outcome and end time.

    ``run`` is a summary of :func:`granlib.studies.chain_study.run_case` (``status``,
    ``stopping_time``, ``joint_in_bed``, ``outcome``, ``end_time``).
    """
    from ..models.chain import JOINT_IN_BED

    if run["status"] == 0:
        return f"stops, {run['stopping_time']:.4f} s"
    if run["status"] == JOINT_IN_BED:
        return f"joint {run['joint_in_bed']}, {run['end_time']:.4f} s"
    return f"{run['outcome']}, {run['end_time']:.4f} s"


def chain_equal_links(results, n_links: Sequence[int], speeds: Sequence[float]) -> str:
    """How each run of equal links ended (:func:`chain_end`): one row per number of links, one
    column per tip speed (m/s)."""
    equal = {(r["n"], r["tip_speed"]): r for r in results if r["family"] == "equal"}
    rows = [[str(n)] + [chain_end(equal[n, v]) for v in speeds] for n in n_links]
    return markdown_table(["n"] + [f"{v:g} m/s" for v in speeds], rows)


def chain_split(results) -> str:
    """The runs of the split upper link: how each ended, its stopping time and stop kind, when
    its tip was first held and held to the end, its residual energy and its deepest tip."""
    split = [r for r in results if r["family"] == "split_upper"]
    rows = [[str(r["n"]), f"{r['tip_speed']:g}", r["outcome"], dash(r["stopping_time"]),
             r["stop_kind"] or DASH, dash(r["tip_rest_time"]), dash(r["held_from"]),
             dash(r["residual_energy"], ".3g"), f"{1e3 * r['z_tip_max']:.1f}"] for r in split]
    return markdown_table(
        ["n", "tip speed (m/s)", "how the run ended", "stopping time (s)", "stop kind",
         "tip first held (s)", "tip held from (s) to the end", "residual kinetic energy (J)",
         "deepest tip (mm)"], rows)


def chain_energy_bars(results, speed: float) -> dict:
    """The audited runs at tip speed ``speed`` (m/s), per cut: ``{family: [(n, run), ...]}``
    in the order of ``results``."""
    from ..studies.chain_study import FAMILIES

    bars = {f: [] for f in FAMILIES}
    for r in results:
        if r["tip_speed"] == speed and r["work"] is not None:
            bars[r["family"]].append((r["n"], r))
    return bars


def chain_energy(results, speed: float) -> str:
    """Where the energy of each audited run at tip speed ``speed`` (m/s) went: the kinetic
    energy at impact, the energy the bed took and each term's share of it."""
    from ..studies.energy import TERMS

    rows = []
    for r in results:
        if r["tip_speed"] != speed or r["work"] is None:
            continue
        dissipated = -sum(r["work"].values())
        rows.append([CHAIN_FAMILY_NAMES[r["family"]], str(r["n"]), f"{r['end_time']:.4f}",
                     f"{r['impact_kinetic']:.3f}", f"{dissipated:.3f}"]
                    + [f"{100 * r['work'][k] / -dissipated:.1f} %" if dissipated else DASH
                       for k in TERMS])
    return markdown_table(["cut", "n", "audited to (s)", "kinetic energy at impact (J)",
                           "dissipated (J)"] + [TERM_LABELS[k] for k in TERMS], rows)


# ---------------------------------------------------------------------- the uncertainty chapter

#: The input that is each model's impact rate in the uncertainty chapter's cases.
UQ_RATE = {"single": "dq0", "double": "dq10"}


def impact_label(kind: str, case: Mapping) -> str:
    """A case of the uncertainty chapter by its impact rate: ``"-3 rad/s"``.

    ``kind`` is ``"single"`` or ``"double"``; ``case`` its inputs (``dq0``, or ``dq10``).
    """
    return f"{case[UQ_RATE[kind]]:g} rad/s"


def uq_data(study, kind: str) -> tuple[list, list]:
    """The header and rows of a study's data file: each run's multipliers of the coefficients
    and its stopping time at each impact (None where it has none).

    ``study`` is :func:`granlib.studies.uncertainty.run_study`'s result for ``kind``.
    """
    names = [f.name for f in study.factors]
    rates = [impact_label(kind, case).replace(" rad/s", "") for case in study.cases]
    header = ["run"] + [f"{n}_multiplier" for n in names] + \
        [f"stopping_time_at_{r}" for r in rates]
    rows = [[i] + [float(x) for x in study.multipliers[i]]
            + [None if t != t else float(t) for t in study.times[i]]
            for i in range(study.times.shape[0])]
    return header, rows


def uq_summary(studies: Mapping) -> str:
    """Each impact's stopping time over the draws: mean, standard deviation, the 5-95 %
    range and how many independent draws have no stop.

    ``studies`` maps a model to its :func:`granlib.studies.uncertainty.run_study` result.
    """
    rows = []
    for kind, study in studies.items():
        for c, case in enumerate(study.cases):
            s = study.summary(c)
            rows.append([kind, impact_label(kind, case),
                         DASH if "mean" not in s else f"{s['mean']:.4f}",
                         DASH if "sd" not in s else f"{s['sd'] * 1e3:.2f}",
                         DASH if "mean" not in s else f"{s['q05']:.4f} – {s['q95']:.4f}",
                         f"{s['without_stopping_time']} of {s['draws']}"])
    return markdown_table(["model", "impact rate", "mean (s)", "sd (ms)", "5 – 95 % (s)",
                           "independent draws without a stop"], rows)


def uq_indices(indices: Mapping, elasticities: Mapping, names: Mapping) -> str:
    """The Sobol indices of each model, largest total index first, beside the one-at-a-time
    elasticities and their rank.

    Parameters
    ----------
    indices : mapping
        A model to its indices (``name``, ``S1``, ``S1_conf``, ``ST``, ``ST_conf``).
    elasticities : mapping
        A model to ``{coefficient: elasticity or None}``.
    names : mapping
        A coefficient to its name in the table.

    Returns
    -------
    str
        A Markdown table.
    """
    rows = []
    for kind, idx in indices.items():
        el = elasticities[kind]
        rank_oat = sorted(el, key=lambda n: -abs(el[n] or 0.0))
        for i in sorted(idx, key=lambda i: -i.ST):
            rows.append([kind, names[i.name], f"{i.S1:.3f} ± {i.S1_conf:.3f}",
                         f"{i.ST:.3f} ± {i.ST_conf:.3f}", dash(el[i.name], "+.4f"),
                         str(rank_oat.index(i.name) + 1)])
    return markdown_table(["model", "coefficient", "S1", "ST", "elasticity",
                           "rank by |elasticity|"], rows)


def uq_sooner(studies: Mapping) -> tuple[str, float, str | None]:
    """For each pair of a model's impacts, the probability that the faster stops sooner.

    ``studies`` maps a model to its study, whose cases are sorted by rate (the fastest first).

    Returns
    -------
    (str, float, str or None)
        The Markdown table, the lowest probability (2.0 without a pair) and its pair in words.
    """
    rows, lowest = [], (2.0, None)
    for kind, study in studies.items():
        k = len(study.cases)
        for a in range(k):
            for b in range(a + 1, k):  # a is the faster impact
                p, n = study.p_sooner(a, b)
                rows.append([kind, impact_label(kind, study.cases[a]),
                             impact_label(kind, study.cases[b]), f"{p:.3f}", str(n)])
                if p < lowest[0]:
                    lowest = (p, f"{kind} {impact_label(kind, study.cases[a])} against "
                                 f"{impact_label(kind, study.cases[b])}")
    table = markdown_table(["model", "faster impact", "slower impact", "P(faster stops sooner)",
                            "draws where both stop"], rows)
    return table, lowest[0], lowest[1]


# ---------------------------------------------------------------------- the convergence chapter

def step_error(run, exact) -> float | None:
    """A fixed-step run's stopping time minus the exact one (s); None if either has none."""
    if run.stopping_time is None or exact.stopping_time is None:
        return None
    return run.stopping_time - exact.stopping_time


def observed_order(steps: Sequence[float], errors: Sequence[float | None]) -> float | None:
    """The observed order of a method: the least-squares slope of log of the error's size
    against log h, over the steps with a nonzero error.

    Parameters
    ----------
    steps : sequence of float
        The steps h (s).
    errors : sequence of float or None
        The error at each step (s, :func:`step_error`); None where there is none.

    Returns
    -------
    float or None
        None with fewer than three steps with a nonzero error.
    """
    pts = [(h, abs(e)) for h, e in zip(steps, errors, strict=True) if e is not None and e != 0.0]
    if len(pts) < 3:
        return None
    h, e = np.array(pts).T
    return float(np.polyfit(np.log(h), np.log(e), 1)[0])


def mean_order(orders: Iterable[float | None]) -> float:
    """The mean of the known orders (None left out); NaN when none is known."""
    known = [o for o in orders if o is not None]
    return float(np.mean(known)) if known else float("nan")


# --------------------------------------------------------------------- the reproduction report

def printed_status(value: float, paper: float, significant: int = 6) -> str:
    """Whether a computed stopping time reproduces the paper's printed one: ``"all printed
    digits"`` when it rounds to it (:func:`granlib.chapters.prose.agrees_with_printed`), otherwise
    how far it is, ``"within 2.74 µs"``."""
    return ("all printed digits" if agrees_with_printed(value, paper, significant)
            else f"within {1e6 * abs(value - paper):.2f} µs")


def within_frame(extras: Mapping, low: str, high: str, frame: Sequence[float]) -> bool:
    """Whether a run's range, ``extras[low]`` to ``extras[high]``, lies inside ``frame``
    (lowest, highest), as a plotted frame of the paper's figures."""
    return frame[0] <= extras[low] and extras[high] <= frame[1]


# --------------------------------------------------------------------------- the sweeps chapter

def held_plunging(summary: Mapping) -> bool:
    """Whether a run stopped at rest before the rod reached the vertical: the first phase
    (plunging) was the whole motion.  ``summary`` is a run's ``--json`` summary."""
    return summary.get("stop_kind") == "rest" and summary.get("q_min_deg", -1.0) > 0.0


@dataclass(frozen=True)
class AngleSweep:
    """One impact angle of the single pendulum's sweep of impact rates.

    Attributes
    ----------
    angle : float
        The impact angle q0 (deg).
    points : tuple of (float, mapping)
        Each rate (rad/s) of the sweep at this angle with its run's ``--json`` summary, the
        fastest impact (most negative rate) first.
    """

    angle: float
    points: tuple = ()

    @property
    def stops(self) -> list:
        """The points whose run reached the stopping time, the fastest first."""
        return [(rate, s) for rate, s in self.points if s.get("stopping_time") is not None]

    @property
    def falls_with_speed(self) -> bool | None:
        """Whether the stopping time grows strictly from the fastest stop to the slowest;
        None with fewer than two stops."""
        ts = [s["stopping_time"] for _, s in self.stops]
        return bool(np.all(np.diff(ts) > 0)) if len(ts) > 1 else None

    @property
    def trend(self) -> str | None:
        """``"order"``, ``"reversed"`` or None, as
        :func:`granlib.chapters.prose.sweep_overview` reads it."""
        falls = self.falls_with_speed
        return None if falls is None else ("order" if falls else "reversed")

    @property
    def plunging(self) -> int:
        """How many stops are at rest before the rod reaches the vertical
        (:func:`held_plunging`)."""
        return sum(held_plunging(s) for _, s in self.stops)

    @property
    def crossed(self) -> list:
        """The rates of the stops at rest past the vertical, where the impact carried the rod
        through q = 0 first."""
        return [rate for rate, s in self.stops
                if s.get("stop_kind") == "rest" and s.get("q_min_deg", 1.0) < 0.0]

    @property
    def left_bed(self) -> list:
        """The rates whose rod swung through the bed and left it (status 2)."""
        return [rate for rate, s in self.points if s.get("status") == 2]

    @property
    def exit_grid(self) -> float | None:
        """The slowest impact speed of the grid (rad/s, positive) whose rod left the bed."""
        return -max(self.left_bed) if self.left_bed else None

    @property
    def kinds(self) -> list:
        """The stop kinds of the stops (``"rest"``, ``"turning point"``), sorted."""
        return sorted({s.get("stop_kind") for _, s in self.stops})

    @property
    def counts(self) -> dict:
        """How many runs ended with each outcome
        (:func:`granlib.chapters.plotting.stop_outcome`)."""
        counts = {}
        for _, s in self.points:
            counts[stop_outcome(s)] = counts.get(stop_outcome(s), 0) + 1
        return counts


def sweep_angles(rows: Sequence, rejected: Sequence = ()) -> dict:
    """The single pendulum's sweep, angle by angle: ``{q0: AngleSweep}``, the angles sorted
    (those whose every case granlib rejected included, with no points).

    ``rows`` and ``rejected`` are :func:`granlib.chapters.runs.sweep_grid`'s results.
    """
    angles = sorted({c["q0"] for c, _ in rows} | {c["q0"] for c, _ in rejected})
    return {q0: AngleSweep(q0, tuple(sorted(((c["dq0"], s) for c, s in rows if c["q0"] == q0),
                                            key=lambda p: p[0])))
            for q0 in angles}


def sweep_text(sweeps: Mapping, exit_speeds: Mapping, rejected: Sequence = ()) -> str:
    """The sweep in words, one bullet per angle (:func:`granlib.chapters.prose.angle_summary`
    with the clauses of :func:`granlib.chapters.prose.angle_clauses`), and one for the
    rejected combinations.

    Parameters
    ----------
    sweeps : mapping
        :func:`sweep_angles`' result.
    exit_speeds : mapping
        An angle to the speed from which the rod leaves the bed (rad/s), by bisection; the
        angles whose rod does not leave it left out.
    rejected : sequence of (case, reason)
        The combinations granlib rejected.
    """
    text = []
    for q0, sw in sweeps.items():
        extras = angle_clauses(sw.plunging, sw.crossed, sw.kinds, exit_speeds.get(q0),
                               sw.counts)
        pts = [(rate, s["stopping_time"]) for rate, s in sw.stops]
        text.append("- " + angle_summary(q0, pts, len(sw.points), sw.exit_grid, extras))
    if rejected:
        text.append("- " + rejected_line(len(rejected), rejected[0][1]))
    return "\n".join(text)


def grid_outcomes(rows: Sequence) -> dict:
    """How many runs of a grid ended with each outcome
    (:func:`granlib.chapters.plotting.stop_outcome`).

    ``rows`` are ``(case, summary)`` pairs.
    """
    outcomes = {}
    for _, s in rows:
        outcomes[stop_outcome(s)] = outcomes.get(stop_outcome(s), 0) + 1
    return outcomes


def stopping_map(rows: Sequence, rejected: Sequence, x: str,
                 y: str) -> tuple[list, list, np.ndarray]:
    """A grid's stopping times as a map: the values of axes ``x`` and ``y`` (sorted, those of
    the rejected cases included) and the times, one row per ``y``, NaN where no stop."""
    xs = sorted({c[x] for c, _ in rows} | {c[x] for c, _ in rejected})
    ys = sorted({c[y] for c, _ in rows} | {c[y] for c, _ in rejected})
    times = np.full((len(ys), len(xs)), np.nan)
    for c, s in rows:
        if s.get("stopping_time") is not None:
            times[ys.index(c[y]), xs.index(c[x])] = s["stopping_time"]
    return xs, ys, times


# ------------------------------------------------------- the uncertainty chapter, in sentences

def uq_notes(studies: Mapping, chosen: Mapping, undefined: Mapping,
             kinds: Sequence[str] = ("single", "double")) -> str:
    """Why each model's Sobol indices are those of their impact, or why it has none
    (:func:`granlib.chapters.prose.indices_note`), in one paragraph.

    Parameters
    ----------
    studies : mapping
        A model to its :func:`granlib.studies.uncertainty.run_study` result.
    chosen : mapping
        A model to the index of the impact whose indices are shown; a model without indices
        left out.
    undefined : mapping
        A model to the ``(index, reason)`` of the impacts passed over.
    kinds : sequence of str
        The models, in the paragraph's order.
    """
    notes = []
    for kind in kinds:
        study = studies.get(kind)
        if kind not in chosen:
            notes.append(indices_note(kind, None, (), 0))
            continue
        skipped = [(impact_label(kind, study.cases[c]), study.messages[c])
                   for c, _ in undefined.get(kind, ())]
        note = indices_note(kind, impact_label(kind, study.cases[chosen[kind]]), skipped,
                            study.times.shape[0])
        if note:
            notes.append(note)
    return " ".join(notes)


def uq_gaps(indices: Mapping, names: Mapping) -> dict:
    """Each model's coefficient with the largest ``ST - S1``: ``{model: (name, ST - S1,
    ST_conf + S1_conf)}``, as :func:`granlib.chapters.prose.interactions_sentence` reads it."""
    gaps = {}
    for kind, idx in indices.items():
        gap = max(idx, key=lambda i: i.ST - i.S1)
        gaps[kind] = (names[gap.name], gap.ST - gap.S1, gap.ST_conf + gap.S1_conf)
    return gaps


def uq_passing(studies: Mapping) -> list:
    """The impacts some of whose draws have no stop (the tip passes through the bed):
    ``(model, impact, fraction of the draws)``, as
    :func:`granlib.chapters.prose.sooner_verdict` reads them."""
    return [(k, impact_label(k, s.cases[c]), s.missing(c))
            for k, s in studies.items() for c in range(len(s.cases)) if s.missing(c) > 0]


# ------------------------------------------------------------------ the laws chapter's refinement

def law_refinement(finer: Sequence, runs: Mapping) -> tuple[list, bool]:
    """How refined runs differ from the chapter's: the changes of the stopping times (s, of the
    runs that stop both times) and whether every run keeps its outcome.

    ``finer`` are the refined runs (``model``, ``rate``, ``law``, ``stopping_time``); ``runs``
    maps ``(model, rate, law)`` to the chapter's run, as
    :func:`granlib.chapters.prose.refinement_sentence` reads them.
    """
    moved = [abs(f.stopping_time - runs[(f.model, f.rate, f.law)].stopping_time) for f in finer
             if f.stopping_time is not None
             and runs[(f.model, f.rate, f.law)].stopping_time is not None]
    same = all((f.stopping_time is None) == (runs[(f.model, f.rate, f.law)].stopping_time is None)
               for f in finer)
    return moved, same


# ----------------------------------------------------------------- the convergence chapter's tables

def convergence_single(exact: Mapping, runs: Mapping, errors: Mapping, k: int | None,
                       half_digit: float) -> str:
    """The single pendulum at the paper's step: the printed value, Euler's and the exact
    stopping time, their difference and whether it is within half a printed digit.

    Parameters
    ----------
    exact, runs, errors : mapping
        An impact rate to its exact run, its Euler runs (one per step) and their errors (s).
    k : int or None
        The index of the paper's step among the steps; None if it is not one of them.
    half_digit : float
        Half a unit of the paper's last printed digit (s).
    """
    rows = []
    for v, ex in exact.items():
        run = runs[v][k] if k is not None else None
        e = None if run is None else errors[v][k]
        rows.append([f"{v:g}", reference.printed("single", v),
                     seconds(run.stopping_time if run else None, 7),
                     seconds(ex.stopping_time, 7), dash(e, "+.2e"),
                     DASH if e is None else ("yes" if abs(e) < half_digit else "no"),
                     DASH if run is None else stop_outcome(run)])
    return markdown_table(
        ["$\\dot q_0$ (rad/s)", "paper's printed value (s)", "Euler at the paper's step (s)",
         "exact (s)", "Euler − exact (s)", "within half a printed digit", "outcome"], rows)


def convergence_digits(exact: Mapping, runs: Mapping, errors: Mapping, k: int | None) -> str:
    """Whose the single pendulum's printed digits are, one bullet per impact
    (:func:`granlib.chapters.prose.euler_digits_line`); the arguments as
    :func:`convergence_single`'s."""
    lines = []
    for v, ex in exact.items():
        run = runs[v][k] if k is not None else None
        lines.append(euler_digits_line(
            v, reference.printed("single", v), ex.stopping_time, ex.message,
            None if k is None else errors[v][k], "" if run is None else run.message,
            k is not None, reference.PRINTED_DIGITS))
    return "\n".join(lines)


def convergence_double(runs: Mapping, errors: Mapping, steps: Sequence[float]) -> str:
    """Every fixed-step run of the double pendulum: its stopping time, its error and the sign
    flips of the tip's velocity.  ``runs`` and ``errors`` map ``(method, rate)`` to the runs
    and errors at each of ``steps``."""
    rows = []
    for (m, v), rs in runs.items():
        for h, r, e in zip(steps, rs, errors[m, v], strict=True):
            rows.append([f"{v:g}", m, f"{h:.0e}", seconds(r.stopping_time, 9),
                         dash(e, "+.2e"),
                         str(r.extras.get("sign_flips_z", DASH)),
                         str(r.extras.get("sign_flips_x", DASH)), stop_outcome(r)])
    return markdown_table(
        ["$\\dot q_{10} = \\dot q_{20}$ (rad/s)", "method", "h (s)",
         "fixed-step stopping time (s)", "fixed step − exact (s)", "sign flips of $V_{Ez}$",
         "sign flips of $V_{Ex}$", "outcome"], rows)


def convergence_summary(single_errors: Mapping, k_single: int | None, runs: Mapping,
                        errors: Mapping, k_double: int | None, methods: Sequence[str],
                        cases: Sequence[float]) -> str:
    """What the errors at the paper's steps mean for its six values
    (:func:`granlib.chapters.prose.paper_step_lines`).

    Parameters
    ----------
    single_errors : mapping
        A single-pendulum impact to its Euler errors (s), one per step.
    k_single, k_double : int or None
        The index of the paper's step among each model's steps; None if it is not one.
    runs, errors : mapping
        ``(method, rate)`` to the double pendulum's runs and errors, one per step.
    methods, cases : sequence
        The double pendulum's methods and impact rates.
    """
    single = [] if k_single is None else [e[k_single] for e in single_errors.values()]
    double = {}
    for m in methods:
        errs = [] if k_double is None else [errors[m, v][k_double] for v in cases]
        agree = 0 if k_double is None else sum(
            runs[m, v][k_double].stopping_time is not None
            and round(runs[m, v][k_double].stopping_time, 6)
            == round(reference.DOUBLE_STOPPING_TIMES[v], 6) for v in cases)
        double[m] = ([e for e in errs if e is not None], agree, len(cases))
    return paper_step_lines([e for e in single if e is not None], double)


# ------------------------------------------------------------------------- the rest chapter

def printed_time(table: Mapping, key: float, shown: bool) -> str:
    """The paper's printed stopping time of a case (``table[key]``, as ``%g``) when ``shown``
    (the paper has the case, with the paper's setup) and the table has it; a dash otherwise."""
    value = table.get(key) if shown else None
    return DASH if value is None else f"{value:g}"


def rest_single(rates: Sequence[float], runs: Sequence, pars, paper: bool) -> tuple[str, str]:
    """The single pendulum's runs continued to rest, as two tables: at the paper's criterion
    (the angle there, the gravity torque and the static range that holds it), and at rest.

    Parameters
    ----------
    rates : sequence of float
        The impact rates (rad/s).
    runs : sequence
        Their runs (``until_rest=True``).
    pars
        The model's packed parameters at the impact angle
        (:func:`granlib.models.single.pack`).
    paper : bool
        Whether the cases are the paper's (its angle and setup): its printed values shown.
    """
    at_stop, to_rest = [], []
    for v, r in zip(rates, runs, strict=True):
        row = [f"{v:g}", stop_outcome(r),
               printed_time(reference.SINGLE_STOPPING_TIMES, float(v), paper),
               seconds(r.stopping_time)]
        if r.stopping_time is None:
            at_stop.append(row + [DASH] * 3)
            to_rest.append([f"{v:g}", rest_outcome(r), DASH, DASH, DASH])
            continue
        y = r.sol(r.stopping_time)[:, 0]
        tau_g, lo, hi = holding_torque_range(y, pars)
        at_stop.append(row + [f"{math.degrees(y[0]):.2f}", f"{tau_g:.3f}",
                              f"[{lo:.3f}, {hi:.3f}]"])
        rest = r.extras["rest_time"]
        to_rest.append([f"{v:g}", rest_outcome(r), seconds(rest, 4),
                        DASH if rest is None else f"{r.extras['rest_q_deg']:.2f}",
                        str(len(r.phases))])
    return (markdown_table(["$\\dot q_0$ (rad/s)", "at the paper's criterion",
                            "paper's printed value (s)", "stopping time, exact (s)",
                            "q there (°)", "gravity torque (N m)",
                            "static torque range (N m)"], at_stop),
            markdown_table(["$\\dot q_0$ (rad/s)", "continued to rest",
                            "at rest from, exact (s)", "rest angle (°)", "regimes"], to_rest))


def rest_double(cases: Sequence, runs: Sequence, paper: bool) -> tuple[str, str]:
    """The double pendulum's runs continued to rest, as two tables: at the paper's criterion
    and at rest.  ``cases`` are the ``(dq10, dq20)`` pairs; ``paper`` whether the angles and
    setup are the paper's (its printed values shown for its cases, dq10 = dq20)."""
    at_stop, to_rest = [], []
    for (a, b), r in zip(cases, runs, strict=True):
        ex = r.extras
        rest = ex.get("rest_time")
        case = f"({a:g}, {b:g})"
        at_stop.append([case, stop_outcome(r),
                        printed_time(reference.DOUBLE_STOPPING_TIMES, float(a),
                                     paper and a == b),
                        seconds(r.stopping_time)])
        to_rest.append([case, rest_outcome(r), seconds(rest, 4),
                        DASH if rest is None else f"{ex['rest_q1_deg']:.2f}",
                        DASH if rest is None else f"{ex['rest_q2_deg']:.2f}",
                        str(len(r.phases))])
    header = "$(\\dot q_{10}, \\dot q_{20})$ (rad/s)"
    return (markdown_table([header, "at the paper's criterion", "paper's printed value (s)",
                            "stopping time, exact (s)"], at_stop),
            markdown_table([header, "continued to rest", "at rest from, exact (s)",
                            "$q_1$ at rest (°)", "$q_2$ at rest (°)", "regimes"], to_rest))


def rest_lines(rates: Sequence[float], single: Sequence, cases: Sequence,
               double: Sequence) -> str:
    """Where each run is at the stopping time (:func:`granlib.chapters.prose.rest_line`), one
    bullet per model."""
    return "\n".join([
        "* Single pendulum, at the stopping time: "
        + "; ".join(rest_line(rest_case(r, v), f"{v:g} rad/s")
                    for v, r in zip(rates, single, strict=True)) + ".",
        "* Double pendulum, at the stopping time: "
        + "; ".join(rest_line(rest_case(r, a), f"({a:g}, {b:g}) rad/s")
                    for (a, b), r in zip(cases, double, strict=True)) + "."])


# ------------------------------------------------------------------ the interpretations chapter

def readings_table(times: Mapping[str, Sequence[float]], printed: Mapping) -> tuple[str, dict]:
    """The single pendulum's stopping time under each reading of the paper, against its printed
    values.

    Parameters
    ----------
    times : mapping
        A reading to its stopping times (s), one per case of ``printed``, in its order.
    printed : mapping
        An impact rate (rad/s) to the paper's printed stopping time (s).

    Returns
    -------
    (str, dict)
        The Markdown table and each reading's largest difference to the printed values (s).
    """
    rows, worst = [], {}
    for name, ts in times.items():
        deltas = [t - p for t, p in zip(ts, printed.values(), strict=True)]
        worst[name] = max(abs(d) for d in deltas)
        rows.append([name] + [f"{t:.6f} ({microseconds_from(t, p)})"
                              for t, p in zip(ts, printed.values(), strict=True)]
                    + [f"{1e6 * worst[name]:.2f}"])
    table = markdown_table(
        ["reading"] + [f"$\\dot q_0 = {v:g}$ rad/s: t [s] (Δ to paper [µs])" for v in printed]
        + ["largest \\|Δ\\| [µs]"], rows)
    return table, worst


def tableaux_table(times: Mapping[str, Sequence[float]], printed: Mapping,
                   significant: int = 6) -> tuple[str, list, dict]:
    """The double pendulum's stopping time under each Runge-Kutta tableau, against the paper's
    printed values.

    Parameters
    ----------
    times : mapping
        A tableau to its stopping times (s), one per case of ``printed``, in its order.
    printed : mapping
        An impact rate (rad/s) to the paper's printed stopping time (s).
    significant : int
        The significant digits the paper prints.

    Returns
    -------
    (str, list, dict)
        The Markdown table, the tableaux that give every printed digit, and how many printed
        values each misses.
    """
    rows, matches, misses = [], [], {}
    for name, ts in times.items():
        shown = [float(f"{t:.{significant}g}") for t in ts]
        misses[name] = sum(a != b for a, b in zip(shown, printed.values(), strict=True))
        if not misses[name]:
            matches.append(name)
        # a fixed-step run stops at a step end, a multiple of h = 1 µs: the differences to the
        # printed values are whole microseconds
        rows.append([name] + [f"{t:.6f} ({1e6 * (t - p):+.0f})"
                              for t, p in zip(ts, printed.values(), strict=True)]
                    + ["no" if misses[name] else "yes"])
    table = markdown_table(
        ["method"] + [f"$\\dot q_{{10}} = \\dot q_{{20}} = {v:g}$ rad/s: t [s] (Δ [µs])"
                      for v in printed] + ["all printed digits"], rows)
    return table, matches, misses


# ------------------------------------------------------------------------ the sensitivity chapter

def _ms(t, t0) -> str:
    return DASH if t is None else f"{(t - t0) * 1e3:+.3f}"


def sensitivity_table(results: Mapping, names: Mapping, spread: float) -> str:
    """Each coefficient's change of the stopping time at ``-spread`` and ``+spread`` (ms), its
    elasticity and the runs without a stopping time; ``""`` when no model has results.

    ``results`` maps a model to its :func:`granlib.studies.sensitivity.coefficient_sensitivity`
    result; ``names`` a coefficient to its name as the paper writes it.
    """
    rows = []
    for name, sens in results.items():
        for s in sens:
            note = "; ".join(f"{k}: {v}" for k, v in s.outcomes.items()) or DASH
            rows.append([name, names[s.name], f"{s.value:g}", _ms(s.t_low, s.t_nominal),
                         _ms(s.t_high, s.t_nominal), dash(s.elasticity, "+.4f"), note])
    if not rows:
        return ""
    return markdown_table(["model", "coefficient", "value", f"−{spread:.0%} (ms)",
                           f"+{spread:.0%} (ms)", "elasticity", "runs without a stopping time"],
                          rows)


# ----------------------------------------------------------------------------- the energy chapter

def work_share(audit, keys: Iterable[str]) -> float:
    """The share (%) of the dissipated energy done by the resistance terms ``keys``."""
    sh = audit.shares()
    return 100 * sum(sh[k] for k in keys)


def energy_shares(audited: Mapping[str, Sequence]) -> str:
    """Each audited run's dissipated energy and each term's share of it.

    ``audited`` maps a model to its ``(case, audit)`` pairs
    (:func:`granlib.studies.energy.audit_single`, ``audit_double``).
    """
    rows = []
    for name, runs in audited.items():
        for c, a in runs:
            sh = a.shares()
            rows.append([name, str(c), f"{-a.total_work[-1]:.3f}"]
                        + [f"{100 * sh[k]:.1f} %" for k in TERMS])
    return markdown_table(["model", "impact (rad/s)", "dissipated (J)"]
                          + [TERM_LABELS[k] for k in TERMS], rows)


# ------------------------------------------------------------------------- the conclusion chapter

def grows_from_fastest(times: Sequence[float | None]) -> bool | None:
    """True if the times grow strictly from the fastest impact to the slowest (None if one is
    missing)."""
    if any(t is None for t in times):
        return None
    return bool(np.all(np.diff(times) > 0))


def conclusion_table(runs: Mapping[str, tuple[str, Mapping]]) -> str:
    """The paper's cases beside the exact stopping and rest times.

    ``runs`` maps a model (``"single"``, ``"double"``) to its name in the table and its runs
    continued to rest, by impact rate.
    """
    rows = []
    for model, (name, by_rate) in runs.items():
        for v, r in by_rate.items():
            rows.append([name, f"{v:g}", reference.printed(model, v), seconds(r.stopping_time),
                         stop_kind_words(r.extras["stop_kind"]) if r.status == 0
                         else stop_outcome(r),
                         seconds(r.extras.get("rest_time"), 4)])
    return markdown_table(
        ["model", "impact rate (rad/s)", "paper's printed value (s)", "stopping time, exact (s)",
         "at the stop", "at rest from, exact (s)"], rows)


# ---------------------------------------------------------------------------- the model chapters

def single_methods(rates: Sequence[float], printed: Sequence[str | None], results: Mapping,
                   step_tex: str) -> tuple[str, str]:
    """The single pendulum's stopping times by the paper's method and the exact one, against
    the printed values (µs), and how each run ended.

    Parameters
    ----------
    rates : sequence of float
        The impact rates (rad/s).
    printed : sequence of str or None
        The paper's printed value of each, as printed; None where the paper has none.
    results : mapping
        ``"euler"`` and ``"events"`` to their runs, one per rate.
    step_tex : str
        The Euler step (s) as TeX.
    """
    rows, ends = [], []
    for i, v in enumerate(rates):
        p = None if printed[i] is None else float(printed[i])
        a, b = results["euler"][i].stopping_time, results["events"][i].stopping_time
        rows.append([f"{v:g}", DASH if printed[i] is None else printed[i],
                     seconds_fine(a), microseconds_from(a, p),
                     seconds_fine(b), microseconds_from(b, p)])
        ends.append([f"{v:g}", run_summary(results["events"][i]),
                     run_summary(results["euler"][i])])
    return (markdown_table(["$\\dot q_0$ (rad/s)", "paper's printed value (s)",
                            f"paper's method: Euler, $h = {step_tex}$ s (s)", "Δ (µs)",
                            "exact: granlib `events` (s)", "Δ (µs)"], rows),
            markdown_table(["$\\dot q_0$ (rad/s)", "exact (`events`)",
                            "paper's method (`euler`)"], ends))


def double_methods(velocities: Sequence, printed: Sequence[str | None],
                   results: Mapping) -> tuple[str, str]:
    """The double pendulum's stopping times by Heun, RK4 and the exact solution, against the
    printed values (µs), and how each run ended (the exact one with its last regime).

    ``velocities`` are the ``(dq10, dq20)`` pairs; ``printed`` the paper's value of each as
    printed (None where it has none); ``results`` maps ``"events"``, ``"heun"`` and ``"rk4"`` to
    their runs, one per pair.
    """
    rows, ends = [], []
    for i, (a, b) in enumerate(velocities):
        p = None if printed[i] is None else float(printed[i])
        times = [results[name][i].stopping_time for name in ("heun", "rk4", "events")]
        rows.append([f"({a:g}, {b:g})", DASH if printed[i] is None else printed[i]]
                    + [c for t in times for c in (seconds_fine(t), microseconds_from(t, p))])
        ends.append([f"({a:g}, {b:g})"] + [run_summary(results[name][i], with_regime=True)
                                           for name in ("events", "heun", "rk4")])
    header = "$(\\dot q_{10}, \\dot q_{20})$ (rad/s)"
    return (markdown_table([header, "printed (s)", "Heun (s)", "Δ (µs)", "RK4 (s)", "Δ (µs)",
                            "exact (s)", "Δ (µs)"], rows),
            markdown_table([header, "exact (`events`)", "paper's method (`heun`)",
                            "RK4 (`rk4`)"], ends))


def double_phases(velocities: Sequence, runs: Sequence) -> str:
    """Every phase of the double pendulum's exact runs: its regime, its span, the modes of the
    tip's velocity and what ended it.  ``velocities`` are the ``(dq10, dq20)`` pairs."""
    rows = []
    for (a, b), r in zip(velocities, runs, strict=True):
        for ph in r.phases:
            rows.append([f"({a:g}, {b:g})", ph.regime, f"{ph.start:.4f}", f"{ph.end:.4f}",
                         f"{ph.sgn_x:+.0f}", f"{ph.sgn_z:+.0f}", ph.end_reason])
    return markdown_table(["case", "regime", "from (s)", "to (s)", "mode of $V_{Ex}$",
                           "mode of $V_{Ez}$", "ended by"], rows)


def phase_durations(result, names: Sequence[str] = ("plunging", "withdrawing")) -> list:
    """The time (s) a run spent in each regime of ``names``."""
    return [sum(ph.end - ph.start for ph in result.phases if ph.regime == name)
            for name in names]
