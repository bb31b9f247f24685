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

from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np

from .plotting import markdown_table
from .prose import LawStop, printed_value

__all__ = ["DASH", "dash", "bullets", "fields", "LAW_MODEL_NAMES", "LAW_WORDS", "LAW_SHORT",
           "law_stop_text", "law_stop", "law_coefficients", "law_six_cases", "law_deepest",
           "law_grains", "NEARER", "free_link_ranges", "free_link_times", "free_link_counts",
           "free_link_data", "CHAIN_FAMILY_NAMES", "TERM_LABELS", "chain_cuts", "chain_end",
           "chain_equal_links", "chain_split", "chain_energy_bars", "chain_energy", "UQ_RATE",
           "impact_label", "uq_data", "uq_summary", "uq_indices", "uq_sooner", "step_error",
           "observed_order", "mean_order", "printed_status", "within_frame"]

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
    digits"`` when it rounds to it (:func:`granlib.chapters.prose.printed_value`), otherwise
    how far it is, ``"within 2.74 µs"``."""
    return ("all printed digits" if printed_value(value, significant) == paper
            else f"within {1e6 * abs(value - paper):.2f} µs")


def within_frame(extras: Mapping, low: str, high: str, frame: Sequence[float]) -> bool:
    """Whether a run's range, ``extras[low]`` to ``extras[high]``, lies inside ``frame``
    (lowest, highest), as a plotted frame of the paper's figures."""
    return frame[0] <= extras[low] and extras[high] <= frame[1]
