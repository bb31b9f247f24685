"""Sentences the chapters compose from their results.

A chapter that is re-run with other parameters must still say what its numbers say, so every
sentence that depends on a result is written here, as a function of that result, and tested
over many parameter sets (``tests/test_prose.py``), not only the paper's.  Each function takes
plain numbers (no plotting, no notebook state) and returns Markdown.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from itertools import pairwise

__all__ = ["StoppedCase", "speed_trend", "phase_split", "angle_summary", "sweep_overview",
           "printed_digits", "one_sided_change", "run_outcome", "methods_against_printed",
           "stops_by_speed", "RestCase", "rest_paragraph", "rest_line", "EnergyRun",
           "energy_with_speed", "links_paragraph", "LawStop", "law_speed_sentence",
           "law_against_point", "calibration_sentence", "moment_sentence", "FEATURE_NAMES",
           "grain_verdict", "end_or_side", "free_link_sentence", "split_speed_line",
           "kept_link_energy", "printed_value", "agrees_with_printed", "LEFT_BED",
           "angle_clauses", "rejected_line",
           "grid_outcome_line", "indices_note", "interactions_sentence", "sooner_verdict",
           "refinement_sentence", "direction_sentence", "euler_digits_line", "paper_step_lines",
           "no_sensitivity_line", "withdraw_sentence", "audit_line", "curve_ends",
           "regimes_sentence", "animation_caption"]


@dataclass(frozen=True)
class StoppedCase:
    """One impact of a speed comparison.

    Attributes
    ----------
    rate : float
        Impact angular velocity (rad/s), negative: the more negative, the faster the impact.
    stopping_time : float or None
        The paper's stopping time (s), None if the run ended otherwise.
    plunging : float
        Time spent plunging, V_Ez > 0 (s).
    withdrawing : float
        Time spent withdrawing, V_Ez < 0 (s); 0 when the rod was held while still plunging.
    """

    rate: float
    stopping_time: float | None
    plunging: float = 0.0
    withdrawing: float = 0.0


def _rising(values) -> bool:
    """Whether ``values`` grow strictly from each to the next (true for fewer than two)."""
    return all(a < b for a, b in pairwise(values))


def _falling(values) -> bool:
    """Whether ``values`` fall strictly from each to the next (true for fewer than two)."""
    return all(a > b for a, b in pairwise(values))


def _fastest_first(cases: Sequence[StoppedCase]) -> list[StoppedCase]:
    return sorted(cases, key=lambda c: c.rate)


def _times(values, digits=6) -> str:
    return ", ".join(f"{t:.{digits}f}" for t in values)


def speed_trend(cases: Sequence[StoppedCase]) -> str:
    """Does a faster impact stop sooner, for these cases?  One paragraph.

    "Yes" only if the stopping times grow strictly from the fastest stopped impact to the
    slowest; "no, the opposite" if they fall strictly; otherwise the order is mixed.  Cases
    without a stopping time are named and left out.
    """
    ordered = _fastest_first(cases)
    done = [c for c in ordered if c.stopping_time is not None]
    times = [c.stopping_time for c in done]
    rates = ", ".join(f"{c.rate:g}" for c in done)
    if len(done) < 2:
        text = ("Fewer than two cases reached the stopping time here, so the question has no "
                "answer for these parameters.")
    elif _rising(times):
        text = (f"Yes, for these cases: from the fastest to the slowest impact that stopped "
                f"({rates} rad/s), the stopping times grow: {' < '.join(f'{t:.6f}' for t in times)}"
                " s.")
    elif _falling(times):
        text = (f"No, the opposite, for these cases: from the fastest to the slowest impact "
                f"that stopped ({rates} rad/s), the stopping times fall: "
                f"{' > '.join(f'{t:.6f}' for t in times)} s; a faster impact stops later.")
    else:
        text = (f"Not for these cases: ordered from the fastest to the slowest impact that "
                f"stopped ({rates} rad/s), the stopping times are {_times(times)} s, which "
                "neither grow nor fall throughout.")
    skipped = [f"{c.rate:g} rad/s" for c in ordered if c.stopping_time is None]
    if skipped:
        text += " Left out, because they did not stop: " + ", ".join(skipped) + "."
    return text


def _signed_ms(x: float) -> str:
    return f"{1e3 * x:+.1f} ms"


def phase_split(cases: Sequence[StoppedCase]) -> str:
    """Where the difference between the fastest and the slowest stopped impact comes from.

    The difference of their stopping times is, exactly, the difference of their plunging
    times plus that of their withdrawing times; the paragraph gives both terms with their
    signs and names the one that decides, and says when an impact had no withdrawing phase
    (held while still plunging).  Empty when fewer than two cases stopped.
    """
    done = [c for c in _fastest_first(cases) if c.stopping_time is not None]
    if len(done) < 2:
        return ""
    fast, slow = done[0], done[-1]
    d_total = slow.stopping_time - fast.stopping_time
    d_plunge = slow.plunging - fast.plunging
    d_withdraw = slow.withdrawing - fast.withdrawing

    def phases(c):
        w = ("no withdrawing phase (the bed held it while it was still plunging)"
             if c.withdrawing == 0.0 else f"withdrawing {c.withdrawing:.4f} s")
        return f"plunging {c.plunging:.4f} s, {w}"

    text = (f"The split shows where the difference comes from. The fastest of these impacts "
            f"({fast.rate:g} rad/s) spends {phases(fast)}; the slowest ({slow.rate:g} rad/s) "
            f"{phases(slow)}. From the fastest to the slowest the stopping time changes by "
            f"{_signed_ms(d_total)}: {_signed_ms(d_plunge)} in the plunge and "
            f"{_signed_ms(d_withdraw)} in the withdrawal.")
    if d_plunge * d_withdraw < 0:
        bigger = "plunge" if abs(d_plunge) > abs(d_withdraw) else "withdrawal"
        text += (f" The two phases pull in opposite directions, and the {bigger} decides the "
                 "order.")
    elif d_plunge != 0.0 or d_withdraw != 0.0:
        text += " Both phases change in the same direction."
    return text


def angle_summary(angle: float, stops: Sequence[tuple[float, float]], cases: int,
                  left_bed_from: float | None = None, extras: Sequence[str] = ()) -> str:
    """How the stopping time of one impact angle behaves over its sweep of impact rates.

    Parameters
    ----------
    angle : float
        The impact angle q0 (deg).
    stops : sequence of (rate, stopping_time)
        The rates (rad/s, negative) that reached the stopping time, with that time (s).
    cases : int
        The number of rates swept at this angle.
    left_bed_from : float, optional
        The slowest impact speed (rad/s, positive) of the sweep at which the rod left the bed.
    extras : sequence of str
        Further clauses about this angle, appended in order.
    """
    pts = sorted(stops)  # fastest first
    text = f"**q0 = {angle:g}°** ({len(pts)} of {cases} rates stop in the bed): "
    times = [t for _, t in pts]
    if len(pts) < 2:
        text += "too few stops to speak of a trend"
    elif _rising(times):
        text += "the stopping time falls steadily as the impact gets faster, the paper's order"
    else:
        i_min = min(range(len(times)), key=times.__getitem__)
        rate_min, t_min = pts[i_min]
        if i_min == 0:
            text += ("the fastest impact stops soonest, but the order is broken between slower "
                     "impacts")
        else:
            later = _falling(times[:i_min + 1])
            clean = _rising(times[i_min:])
            text += (f"the stopping time is shortest at {-rate_min:.2f} rad/s "
                     f"({t_min:.4f} s); impacts faster than that stop **later**"
                     + ("" if later and clean else
                        " (and the order is not clean on either side of that speed)"))
    if left_bed_from is not None:
        text += (f"; from {left_bed_from:.2f} rad/s up (the first such rate of the grid) the rod "
                 "swings through the bed and leaves it")
    for clause in extras:
        text += "; " + clause
    return text + "."


def _angles(values) -> str:
    names = [f"{a:g}°" for a in values]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def sweep_overview(trends: dict) -> str:
    """What a sweep of impact angles says about the paper's ordering, in one paragraph.

    Parameters
    ----------
    trends : dict
        impact angle (deg) -> ``"order"`` (the stopping time falls steadily as the impact gets
        faster, over every rate that stops), ``"reversed"`` (it does not: somewhere a faster
        impact stops later), or None (fewer than two stops).
    """
    kept = [a for a, t in sorted(trends.items()) if t == "order"]
    broken = [a for a, t in sorted(trends.items()) if t == "reversed"]
    unknown = [a for a, t in sorted(trends.items()) if t is None]
    parts = []
    if kept:
        parts.append(f"At {_angles(kept)} the paper's ordering holds over every rate that stops "
                     "in the bed, not only at the paper's three points")
    if broken:
        parts.append(f"at {_angles(broken)} it does not: there a faster impact can stop later "
                     "(the list above gives the speed of the shortest stop)")
    if unknown:
        parts.append(f"at {_angles(unknown)} too few rates stop to say")
    if not parts:
        return "The sweep has no impact angle to speak of."
    text = "; ".join(parts) + "."
    return text[0].upper() + text[1:]


def printed_digits(rows: Sequence[tuple[float, str, float | None, float | None]],
                   method: str, significant: int = 6) -> str:
    """What the paper's printed digits are the digits of, case by case.

    Parameters
    ----------
    rows : sequence of (rate, printed, fixed_step, exact)
        The impact rate (rad/s), the paper's printed text, the paper's method as granlib runs
        it (s) and the exact solution (s); None where a run has no stopping time.
    method : str
        How to name the paper's method in the sentence.
    significant : int
        The significant digits the paper prints (Mathematica's six; it drops trailing zeros,
        so a printed value with five decimals may stand for six).

    A printed value is "the model's" when the exact solution rounds to it; otherwise its last
    digits carry the method's step error.  The sentence counts both.
    """
    compared = [r for r in rows if r[1] is not None and r[3] is not None]
    if not compared:
        return "None of these cases is one the paper printed, so there is nothing to compare with."

    def rounds_to(value, r):
        return value is not None and printed_value(value, significant) == float(r[1])

    by_method = [r for r in compared if rounds_to(r[2], r)]
    model = [r for r in compared if rounds_to(r[3], r)]
    n = len(compared)
    worst = max(abs(r[3] - float(r[1])) for r in compared)
    text = (f"Of the {n} printed value{'s' if n > 1 else ''}, {method} gives "
            f"{len(by_method)} to every printed digit, and the exact solution rounds to "
            f"{len(model)} of them (largest difference {1e6 * worst:.2f} µs).")
    if len(model) == n:
        text += " The printed digits are the model's: the method's error is below the last one."
    elif not model:
        text += (" None of the printed values is the model's to the last digit: those digits "
                 "carry the method's step error.")
    else:
        names = ", ".join(f"{r[0]:g}" for r in model)
        others = ", ".join(f"{r[0]:g}" for r in compared if r not in model)
        text += (f" For {names} rad/s the printed digits are the model's (the method's error is "
                 f"below the last digit); for {others} rad/s the last digits carry the method's "
                 "step error.")
    return text


def one_sided_change(t_nominal: float, t_low: float | None, t_high: float | None) -> float:
    """The largest change of a time from its nominal value when one input is moved one way
    (down or up), in s: ``max(|t_low - t0|, |t_high - t0|)`` over the moves that have a time.

    The whole span ``t_high - t_low`` is two such moves; a sentence about "a 20 % change" must
    use this one.  NaN when neither move has a time.
    """
    moves = [abs(t - t_nominal) for t in (t_low, t_high) if t is not None]
    return max(moves) if moves else math.nan


def run_outcome(status: int, stopping_time: float | None, message: str, t_end: float,
                stop_words: str | None = None, regime: str | None = None) -> str:
    """How one run ended, as the model chapters' tables say it.

    ``"stopped at 0.123456 s, sliding z: a turning point"`` (the regime at the stop and the
    words of its stop kind, each when given) for a run that met the paper's criterion (status
    0); ``"no stop: <message> (the run ended at 0.1234 s)"`` otherwise.
    """
    if status != 0 or stopping_time is None:
        return f"no stop: {message} (the run ended at {t_end:.4f} s)"
    return (f"stopped at {stopping_time:.6f} s" + (f", {regime}" if regime else "")
            + (f": {stop_words}" if stop_words else ""))


def printed_value(value: float, significant: int = 6) -> float:
    """``value`` as the paper prints it: rounded to ``significant`` significant digits
    (Mathematica's default of six), trailing zeros dropped, read back as a float."""
    return float(f"{value:.{significant}g}")


def agrees_with_printed(value: float, printed: float, significant: int = 6) -> bool:
    """Whether ``value`` reproduces the paper's ``printed`` value: it rounds to it
    (:func:`printed_value`)."""
    return printed_value(value, significant) == printed


def methods_against_printed(printed: Sequence[float], times: dict, labels: dict,
                            exact: str = "events", significant: int = 6) -> str:
    """How each fixed-step method and the exact solution compare with the printed values.

    Parameters
    ----------
    printed : sequence of float
        The paper's printed stopping times (s) of the cases compared.
    times : dict
        Method -> the stopping times (s) of the same cases, in the same order; ``exact`` is
        the exact solution, the other keys fixed-step methods, named in that order.
    labels : dict
        Method -> how the sentence names it (``"the paper's method (Heun, $h = 10^{-6}$ s)"``).
    exact, significant
        The exact solution's key; the significant digits the paper prints.

    A method "gives" a printed value when its time rounds to it at ``significant`` digits.
    """
    n = len(printed)
    if n == 0:
        return "None of these cases is one the paper printed, so there is nothing to compare with."
    if any(len(t) != n for t in times.values()):
        raise ValueError("times must hold one stopping time per printed value for each method")

    def worst(name):
        return max(abs(t - p) for t, p in zip(times[name], printed, strict=True))

    def agreeing(name):
        return sum(agrees_with_printed(t, p, significant) for t, p in zip(times[name], printed,
                                                                  strict=True))

    fixed = [m for m in times if m != exact]
    parts = []
    for k, name in enumerate(fixed):
        gives = "gives" if k == 0 else "at the same step gives"
        count = f"{agreeing(name)} digit for digit" if k == 0 else f"{agreeing(name)}"
        parts.append(f"{labels[name]} {gives} {count} (largest difference "
                     f"{1e6 * worst(name):.2f} µs)")
    text = f"Of the {n} printed value{'s' if n > 1 else ''}, " + "; ".join(parts)
    earlier = all(t < p for t, p in zip(times[exact], printed, strict=True))
    text += (f"; the exact solution differs from them by up to {1e6 * worst(exact):.1f} µs"
             + (", always earlier" if earlier else "") + ".")
    return text


def stops_by_speed(times_fastest_first: Sequence[float]) -> str:
    """The stopping times (s) of the runs that stopped, from the fastest impact to the slowest,
    and whether the faster impact always stopped sooner; empty for fewer than two runs."""
    times = list(times_fastest_first)
    if len(times) < 2:
        return ""
    sooner = _rising(times)
    return ("Ordered from the fastest impact to the slowest, the stopping times are "
            + ", ".join(f"{t:.6f}" for t in times) + " s: "
            + ("the faster impact stops sooner." if sooner
               else "here a faster impact does not always stop sooner."))


@dataclass(frozen=True)
class RestCase:
    """One impact followed on to rest (``until_rest``), as the rest chapter reports it.

    Attributes
    ----------
    rate : float
        Impact angular velocity (rad/s), negative: the more negative, the faster the impact.
    status : int
        The run's status at the paper's criterion (0: it stopped there).
    message : str
        The run's own words for how it ended.
    t_end : float
        Where the run ended (s).
    stopping_time : float or None
        The paper's stopping time (s), None if the run ended otherwise.
    stop_kind : str or None
        ``"rest"`` (the bed can hold it there) or ``"turning point"``, at the stopping time.
    rest_time : float or None
        From when the rod is at rest for good (s), None if the continuation did not get there.
    regimes : int
        The smooth regimes of the whole run.
    continuation : str
        How the continuation to rest ended, in words (``plotting.rest_outcome``).
    """

    rate: float
    status: int
    message: str
    t_end: float
    stopping_time: float | None = None
    stop_kind: str | None = None
    rest_time: float | None = None
    regimes: int = 1
    continuation: str = ""


def _regimes(n: int) -> str:
    return f"{n} further " + ("regime" if n == 1 else "regimes")


def rest_paragraph(cases: Sequence[RestCase]) -> str:
    """What the runs continued to rest show: where the rod is at the stopping time, which
    turning points swing back and rest later, which runs never stop or never rest, and
    whether "faster impacts stop sooner" survives when "stop" means rest.

    Each claim is what the numbers say: the order "sooner" holds only if the times grow
    strictly from the fastest impact to the slowest, for the paper's criterion and for rest
    separately (compared over the runs that reached rest).
    """
    stopped = [c for c in cases if c.status == 0 and c.stopping_time is not None]
    missed = [c for c in cases if c not in stopped]
    rested = [c for c in stopped if c.rest_time is not None]
    text = []
    if stopped:
        kinds = sorted({c.stop_kind for c in stopped if c.stop_kind})
        if kinds:
            text.append("At the stopping time the rod is " + " or ".join(
                "**at rest**" if k == "rest" else "at a **turning point**" for k in kinds) + ".")
        back = [c for c in rested if c.stop_kind == "turning point"]
        if back:
            text.append("At a turning point gravity wins: the rod swings back and comes to rest "
                        "later, after " + ", ".join(
                            f"{_regimes(c.regimes - 2)} ({c.rate:g} rad/s)" for c in back) + ".")
    for c in stopped:
        if c.rest_time is None:
            text.append(f"At {c.rate:g} rad/s the continuation did not reach rest: "
                        f"{c.continuation}.")
    for c in missed:
        text.append(f"At {c.rate:g} rad/s there is no stopping time: {c.message} "
                    f"(the run ended at t = {c.t_end:.3g} s).")
    if len(rested) >= 2:
        by_speed = _fastest_first(rested)
        stops = [c.stopping_time for c in by_speed]
        rests = [c.rest_time for c in by_speed]
        same_stop = _rising(stops)
        same_rest = _rising(rests)
        sentence = ("Faster impacts meet the paper's criterion sooner" if same_stop else
                    "Even the paper's criterion is not met in the order of the impact speeds")
        if same_rest:
            sentence += "; measured to real rest, faster impacts still stop sooner."
        else:
            sentence += ("; measured to real rest, that order does not hold: "
                         + ", ".join(f"{c.rest_time:.3f} s at {c.rate:g} rad/s"
                                     for c in by_speed)
                         + ". 'Faster impacts stop sooner' is a statement about the first zero "
                           "of the angular velocity, not about rest.")
        text.append(sentence)
    return " ".join(text)


def rest_line(case: RestCase, label: str) -> str:
    """One case of the rest chapter's summary: where the rod is at the stopping time and from
    when it is at rest for good (or how the continuation ended)."""
    if case.status != 0 or case.stopping_time is None:
        return f"no stopping time at {label} ({case.message})"
    kind = "at rest" if case.stop_kind == "rest" else "at a turning point"
    return (f"{kind} at {label}, " + (f"at rest for good from {case.rest_time:.4f} s"
                                       if case.rest_time is not None else case.continuation))


@dataclass(frozen=True)
class EnergyRun:
    """One run of the chains chapter's energy audit.

    Attributes
    ----------
    family : str
        How the chain was cut into links (the chapter's name for it).
    n : int
        Number of links.
    speed : float
        Speed of the tip at impact (m/s).
    dissipated : float
        Energy the bed took over the run (J), the negative of the resistance's work.
    drag_share : float
        The share of it taken by the two drag terms (0 to 1).
    """

    family: str
    n: int
    speed: float
    dissipated: float
    drag_share: float


def energy_with_speed(runs: Sequence[EnergyRun], families: Sequence[str]) -> str:
    """Does the bed take more energy the faster the impact, at every number of links, and for
    which chains does the drag terms' share grow with the speed?  One paragraph; empty when no
    chain was run at two speeds.

    "More energy the faster" is claimed for every number of links only if, for each family and
    n run at two speeds or more, the dissipated energy grows strictly with the impact speed
    (the runs are put in order of speed here, whatever order they come in); a chain with a
    single speed is not counted.  Each of ``families`` is named, ``none`` if no chain of it
    qualifies.
    """
    groups = {}
    for run in runs:
        groups.setdefault((run.family, run.n), []).append(run)
    checked = {key: sorted(rs, key=lambda r: r.speed) for key, rs in groups.items()
               if len(rs) >= 2}
    if not checked:
        return ""
    more = [_rising([r.dissipated for r in rs]) for rs in checked.values()]
    drag = {f: sorted(n for (fam, n), rs in checked.items()
                      if fam == f and _rising([r.drag_share for r in rs])) for f in families}
    return (("At every number of links the bed takes" if all(more) else
             "Not at every number of links does the bed take")
            + " more energy the faster the impact. The drag terms' share grows steadily with "
              "the speed for "
            + "; ".join(f"{f}: n = {', '.join(map(str, ns)) or 'none'}" for f, ns in drag.items())
            + ".")


def links_paragraph(total: int, folded: int, left: int, stopped: int,
                    single_times: Sequence[float | None], single_sooner: bool | None,
                    depths: Sequence[Sequence[float]]) -> str:
    """How the chains of two links or more ended, how the single link's stops order with the
    speed, and whether each added link keeps the tip shallower at every speed.

    ``total`` runs with two links or more, of which ``folded`` ended with a joint at the
    surface, ``left`` with the tip leaving the bed and ``stopped`` at the criterion;
    ``single_times`` the single link's stopping times (s) in the chapter's order of speed (None
    for a run that did not stop; empty: no single link was run) and ``single_sooner`` whether
    they fall as the speed grows (None: fewer than two stops);
    ``depths[i][j]`` the deepest tip (m) of the i-th number of links, in increasing order,
    at the j-th speed.  "Less deep the more links" is claimed only if the depth falls strictly
    from each number of links to the next at every speed.
    """
    text = [f"Of the {total} runs with two links or more, {folded} end with the joint above "
            f"the tip reaching the bed and {left} with the tip leaving the bed; {stopped} meet "
            "the stopping criterion."]
    times = ", ".join("—" if t is None else f"{t:.4f}" for t in single_times)
    if single_times and single_sooner is None:  # fewer than two stops: no order to speak of
        text.append(f"The single link's stopping time: {times} s.")
    elif single_times:
        text.append("The single link stops " + ("sooner the faster it strikes" if single_sooner
                                                 else "in no monotone order of the speed")
                    + f" ({times} s).")
    if len(depths) >= 2:
        # one column per speed (a depth list shorter than the others ends the comparison)
        columns = zip(*depths, strict=False)
        shallower = all(_falling(column) for column in columns)
        text.append("At every speed the tip goes less deep the more links the chain has."
                    if shallower else
                    "An added link does not make the tip go less deep at every speed.")
    return " ".join(text)


@dataclass(frozen=True)
class LawStop:
    """One impact of a comparison of resistance laws.

    Attributes
    ----------
    rate : float
        Impact angular velocity (rad/s), negative: the more negative, the faster the impact.
    stopping_time : float or None
        The stopping time (s), None if the run ended otherwise.
    outcome : str
        How a run without a stopping time ended, in words ("the tip left the bed ...").
    """

    rate: float
    stopping_time: float | None
    outcome: str = ""


def _outcomes(runs: Sequence[LawStop]) -> str:
    counts: dict = {}
    for r in runs:
        counts[r.outcome or "no stopping time"] = counts.get(r.outcome or "no stopping time",
                                                             0) + 1
    return "; ".join(f"{k}: {v}" for k, v in counts.items())


def law_speed_sentence(model: str, law: str, runs: Sequence[LawStop], digits: int = 4) -> str:
    """Does the ``model`` stop sooner the faster it strikes, under the ``law``?  One sentence
    (two when some runs did not stop).

    "Sooner" only if the stopping times fall strictly from the slowest stopped impact to the
    fastest, "later" if they rise strictly, and otherwise the longest and shortest are named;
    the runs without a stopping time are counted by how they ended.
    """
    slow_first = sorted(runs, key=lambda r: abs(r.rate))
    done = [r for r in slow_first if r.stopping_time is not None]
    missed = [r for r in slow_first if r.stopping_time is None]
    head = f"Under the {law}, the {model}"
    if not done:
        return (f"{head} meets the stopping criterion at none of the {len(runs)} impacts "
                f"({_outcomes(missed)}).")
    times = [r.stopping_time for r in done]

    def at(r):
        return f"{r.stopping_time:.{digits}f} s at {r.rate:g} rad/s"

    if len(done) == 1:
        text = f"{head} stops at one impact only: {at(done[0])}."
    elif _falling(times):
        text = (f"{head} stops sooner the faster it strikes: from {at(done[0])} to "
                f"{at(done[-1])}.")
    elif _rising(times):
        text = (f"{head} stops later the faster it strikes: from {at(done[0])} to "
                f"{at(done[-1])}.")
    else:
        longest = max(done, key=lambda r: r.stopping_time)
        shortest = min(done, key=lambda r: r.stopping_time)
        text = (f"{head} does not stop sooner the faster it strikes: its stopping time is "
                f"longest, {at(longest)}, and shortest, {at(shortest)}.")
    if missed:
        verb = "does" if len(missed) == 1 else "do"
        text += (f" {len(missed)} of the {len(runs)} impacts {verb} not meet the criterion "
                 f"({_outcomes(missed)}).")
    return text


def law_against_point(model: str, law: str, point: Sequence[LawStop],
                      other: Sequence[LawStop]) -> str:
    """How the ``law``'s stopping times of the ``model`` compare with the point law's, case by
    case (``point[i]`` and ``other[i]`` the same impact).  One or two sentences."""
    pairs = [(p, o) for p, o in zip(point, other, strict=True)
             if p.stopping_time is not None and o.stopping_time is not None]
    missed = [o for p, o in zip(point, other, strict=True)
              if p.stopping_time is not None and o.stopping_time is None]
    head = f"Under the {law}, the {model}"
    parts = []
    if pairs:
        change = [100.0 * (o.stopping_time - p.stopping_time) / p.stopping_time
                  for p, o in pairs]
        later = [c for c in change if c > 0]
        sooner = [c for c in change if c < 0]
        cases = f"{len(pairs)} case{'s' if len(pairs) > 1 else ''}"
        if not later and not sooner:
            parts.append(f"{head} stops when the point law does, in the {cases}.")
        elif not sooner:
            parts.append(f"{head} stops later than under the point law in the {cases}, by "
                         f"{_percent_range(later)}.")
        elif not later:
            parts.append(f"{head} stops sooner than under the point law in the {cases}, by "
                         f"{_percent_range([-c for c in sooner])}.")
        else:
            parts.append(f"{head} stops later than under the point law in {len(later)} of the "
                         f"{cases} (by up to {max(later):.1f} %) and sooner in {len(sooner)} "
                         f"(by up to {-min(sooner):.1f} %).")
    if missed:
        parts.append(f"{'It' if pairs else head} does not meet the stopping criterion in "
                     f"{len(missed)} case{'s' if len(missed) > 1 else ''} the point law stops "
                     f"({_outcomes(missed)}).")
    if not parts:
        parts.append(f"No case stops under both the point law and the {law} for the {model}.")
    return " ".join(parts)


def _percent_range(values) -> str:
    low, high = min(values), max(values)
    if f"{low:.1f}" == f"{high:.1f}":
        return f"{high:.1f} %"
    return f"{low:.1f} to {high:.1f} %"


def calibration_sentence(zeta_sideways: float, zeta_plunge: float, depth_mm: float) -> str:
    """What the two calibration rules of the distributed law say together: the ratio of their
    scale factors, and which direction of the paper's law each one leaves stronger."""
    ratio = zeta_plunge / zeta_sideways
    both = (f"The plunge rule at {depth_mm:g} mm gives a scale factor {zeta_plunge:.3f}, the "
            f"sideways rule {zeta_sideways:.3f}")
    if math.isclose(ratio, 1.0, rel_tol=0.05):
        return (both + ": at this depth the two rules nearly agree, so one scale makes RFT "
                "match the paper's law on the vertical rod both sideways and plunging.")
    if ratio > 1.0:
        return (both + f", {ratio:.1f} times larger: made to match the paper's law plunging, "
                "RFT resists a sideways push more than the paper's law; made to match it "
                "sideways, it resists the plunge less. No one scale matches both.")
    return (both + f", {1 / ratio:.1f} times smaller: made to match the paper's law plunging, "
            "RFT resists a sideways push less than the paper's law; made to match it sideways, "
            "it resists the plunge more. No one scale matches both.")


def moment_sentence(shares: dict) -> str:
    """How large the moment about E that a point force leaves out gets, as a share (%) of the
    resultant's generalized force on the striking link, per model (``{name: percent}``)."""
    parts = ", ".join(f"{share:.1f} % for the {name}" for name, share in shares.items())
    small = max(shares.values()) < 10
    verdict = ("for these rods, putting the resultant at the middle of the immersed part costs "
               "little; what separates the laws is the resultant itself" if small
               else "a part of the resistance that a point force at E cannot represent")
    return (f"At its largest, the moment about E is {'a small' if small else 'a sizeable'} "
            f"share of the largest generalized force of the resultant on the striking link "
            f"({parts}): {verdict}.")


#: How the chapter names each feature that :func:`granlib.studies.dem.compare_laws` compares.
FEATURE_NAMES = {"plunge exponent": "the depth exponent of the plunging force",
                 "withdraw exponent": "the depth exponent of the withdrawing force",
                 "plunge/withdraw": "the plunging force over the withdrawing one",
                 "angle": "the tilted rod's plunging force over the vertical rod's"}

_SIDE = {"paper": "the paper's law", "rft": "RFT", "neither": "neither law"}


def _degrees(values) -> str:
    names = [f"{v:g}°" for v in values]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def grain_verdict(comparisons, sigmas: float = 2.0) -> str:
    """What the grains say of the two laws' forms, from the comparisons of
    :func:`granlib.studies.dem.compare_laws` (each with ``kind``, ``angle_deg``, ``closer``,
    ``paper_within``, ``rft_within``): one Markdown bullet per feature, naming at which angles
    each law is the nearer one and at which the grains meet it within ``sigmas`` standard
    errors, then one sentence with the totals."""
    if not comparisons:
        return "No feature of the discrete-element forces could be compared."
    lines, totals = [], {"paper": 0, "rft": 0, "neither": 0}
    kinds = list(dict.fromkeys(c.kind for c in comparisons))
    for kind in kinds:
        rows = [c for c in comparisons if c.kind == kind]
        parts = []
        for side in ("paper", "rft", "neither"):
            angles = [c.angle_deg for c in rows if c.closer == side]
            totals[side] += len(angles)
            if angles:
                verb = "decides" if side == "neither" else "is the nearer"
                parts.append(f"{_SIDE[side]} {verb} at {_degrees(angles)}")
        paper = [c.angle_deg for c in rows if c.paper_within]
        rft = [c.angle_deg for c in rows if c.rft_within]
        within = f"Within {sigmas:g} standard errors the grains agree with"
        if not paper and not rft:
            met = f"{within} neither law's value."
        elif paper and rft:
            met = f"{within} the paper's value at {_degrees(paper)} and RFT's at {_degrees(rft)}."
        elif paper:
            met = f"{within} the paper's value at {_degrees(paper)}, with RFT's nowhere."
        else:
            met = f"{within} RFT's value at {_degrees(rft)}, with the paper's nowhere."
        lines.append(f"* {FEATURE_NAMES.get(kind, kind).capitalize()}: {'; '.join(parts)}. "
                     f"{met}")
    summary = (f"Over the {len(comparisons)} comparisons, the paper's law is the nearer in "
               f"{totals['paper']}, RFT in {totals['rft']}, and "
               f"{totals['neither']} {'is' if totals['neither'] == 1 else 'are'} undecided.")
    return "\n".join(lines) + "\n\n" + summary


def end_or_side(angle_deg: float, tip: float, tip_se: float, side: float, side_se: float,
                sigmas: float = 2.0) -> str:
    """What a fit ``F = A z + B z^2`` of a plunging rod's force says of where the force acts:
    on the rod's end (the A z of a pressure on a plate at the tip's depth) or along its side
    (the B z^2 of a stress summed over the immersed length, as in both laws' forms).  One
    sentence, with A (N/m) and B (N/m^2) and their standard errors; a term is "resolved" when
    it lies more than ``sigmas`` standard errors from zero."""
    fit = (f"For the rod at {angle_deg:g}° plunging, the fit F = A z + B z² gives "
           f"A = {tip:.0f} ± {tip_se:.0f} N/m and B = {side:.0f} ± {side_se:.0f} N/m²")
    tip_on = abs(tip) > sigmas * tip_se
    side_on = abs(side) > sigmas * side_se
    if tip_on and not side_on:
        return (fit + f": only the end's term is resolved (B is within {sigmas:g} standard "
                "errors of zero), so the force grows like a pressure on the rod's end, in "
                "proportion to the depth, not with its square or faster as both laws' forms "
                "do.")
    if side_on and not tip_on:
        return (fit + f": only the side's term is resolved (A is within {sigmas:g} standard "
                "errors of zero), so the force is a stress summed along the side, growing with the "
                "square of the depth, as in RFT's form.")
    if tip_on and side_on:
        return (fit + ": both terms are resolved, so the end and the side both carry part of "
                "the force.")
    return (fit + f": neither term is resolved within {sigmas:g} standard errors, so the "
            "samples do not say where the force acts.")


_PARAMETER_WORDS = {"L": ("length", "m", 1.0, ".2f"), "d_c": ("diameter", "mm", 1e3, ".0f"),
                    "m": ("mass", "kg", 1.0, ".3f"), "rho": ("bed density", "kg/m³", 1.0, ".0f"),
                    "link_density": ("material density", "kg/m³", 1.0, ".0f")}


def free_link_sentence(law: str, summary) -> str:
    """What the samples of the free link say of one law: how many show each of the
    experiment's trends, how many put all nine stopping times within the tolerance, over what
    ranges of the unknowns, and by how much the closest sample misses.  ``summary`` has the
    fields of :class:`granlib.studies.free_link.LawSummary`."""
    s = summary
    n = s.samples
    head = (f"Under the {law}, {s.faster_sooner} of the {n} sampled links stop sooner the "
            f"faster they strike at every angle, {s.angle_order} take longer at 0° than at 32° "
            f"and at 32° than at 55° at every speed, and {s.all_trends} show both trends")
    if s.stopped < n:
        head += f" ({n - s.stopped} did not stop at all nine impacts)"
    tol = f"{1e3 * s.tolerance:g} ms"
    if s.best is None:
        return head + f". None stops at all nine impacts, so none comes within {tol}."
    closest = f"the closest misses by {1e3 * s.best_error:.1f} ms at its worst point"
    sample = getattr(s.best, "sample", None)
    if sample is not None:
        closest += f" ({_link_words({n: (getattr(sample, n),) * 2 for n in _LINK_ORDER})})"
    if not s.fits:
        return (head + f". None puts all nine stopping times within {tol} of the measured "
                f"ones; {closest}.")
    count = len(s.fits)
    which = "sample puts" if count == 1 else "samples put"
    return (head + f". {count} {which} all nine stopping times within {tol} of the measured "
            f"ones, with {_link_words(s.spread)}; {closest}.")


_LINK_ORDER = ("L", "d_c", "m", "rho")


def _link_words(spread) -> str:
    """``length 0.16 m, diameter 10 mm, mass 0.04 kg and bed density 2467 kg/m³``, each a
    value or a range ``low to high`` of ``spread[name] = (low, high)``."""
    parts = []
    for name in _LINK_ORDER:
        word, unit, scale, fmt = _PARAMETER_WORDS[name]
        low, high = spread[name]
        if format(scale * low, fmt) == format(scale * high, fmt):
            parts.append(f"{word} {scale * low:{fmt}} {unit}")
        else:
            parts.append(f"{word} {scale * low:{fmt}} to {scale * high:{fmt}} {unit}")
    return ", ".join(parts[:-1]) + " and " + parts[-1]


def split_speed_line(n: int, speeds: Sequence[float], stops: Sequence[float],
                     faster_sooner: bool | None, held_sooner: bool | None = None) -> str:
    """How the stops of a chain with its striking link kept follow the tip speed, in a line.

    Parameters
    ----------
    n : int
        The number of links.
    speeds : sequence of float
        Every tip speed run (m/s).
    stops : sequence of float
        The speeds whose runs met the stopping criterion (m/s).
    faster_sooner : bool or None
        Whether the stopping time falls strictly as the speed grows over ``stops`` (read only
        with two stops or more).
    held_sooner : bool or None
        Whether the time the tip is first held falls strictly as the speed grows; None: not
        said (fewer than two runs with the tip held, or fewer than three links).

    Returns
    -------
    str
        A line of Markdown, ending with a full stop.
    """
    missing = [v for v in speeds if v not in stops]
    text = f"**n = {n}**: "
    if len(stops) >= 2:
        text += ("faster stops sooner" if faster_sooner
                 else "faster does not always stop sooner") + \
            f" over the {len(stops)} speeds that stop"
    elif stops:
        text += f"only {stops[0]:g} m/s stops"
    else:
        text += "no speed meets the stopping criterion"
    if missing and stops:
        text += " (" + ", ".join(f"{v:g}" for v in missing) + " m/s do not stop before t_max)"
    if held_sooner is not None:
        text += "; the tip is first held " + ("sooner the faster the impact" if held_sooner
                                              else "in no monotone order of the speed")
    return text + "."


def kept_link_energy(n_low: int, work_low: dict, n_high: int, work_high: dict) -> str:
    """What the bed takes from the chain with its striking link kept, with fewest and most
    links: the energy and the shares of the static vertical term and of the horizontal drag.

    ``work_low`` and ``work_high`` map each resistance term (``"static_h"``, ``"static_v"``,
    ``"drag_h"``, ``"drag_v"``) to its work on the chain (J, negative when it takes energy)
    with ``n_low`` and ``n_high`` links.
    """
    def share(work, key):
        return 100 * work[key] / sum(work.values())

    lo, hi = work_low, work_high
    return (f"With the striking link kept, the bed takes {-sum(lo.values()):.2f} J with "
            f"{n_low} links and {-sum(hi.values()):.2f} J with {n_high}; the static vertical "
            f"term's share goes from {share(lo, 'static_v'):.1f} % to "
            f"{share(hi, 'static_v'):.1f} %, the horizontal drag's from "
            f"{share(lo, 'drag_h'):.1f} % to {share(hi, 'drag_h'):.1f} %.")


# --------------------------------------------------------------------------- the sweeps chapter

#: The outcome of a run whose tip swung through the bed and out
#: (:func:`granlib.chapters.plotting.stop_outcome`).
LEFT_BED = "the tip left the bed before the stopping criterion"


def angle_clauses(plunging: int, crossed: Sequence[float], kinds: Sequence[str],
                  exit_speed: float | None, outcomes: Mapping[str, int]) -> list[str]:
    """The further clauses of an angle's line in the sweeps chapter (:func:`angle_summary`'s
    ``extras``).

    Parameters
    ----------
    plunging : int
        How many stops are at rest before the rod reaches the vertical.
    crossed : sequence of float
        The rates (rad/s, negative) of the stops at rest past the vertical; named only when
        some stops are held while plunging (the two kinds of rest side by side).
    kinds : sequence of str
        The stop kinds seen (``"rest"``, ``"turning point"``).
    exit_speed : float or None
        The speed (rad/s) from which the rod leaves the bed, by bisection.
    outcomes : mapping
        An outcome's words to its number of runs; those that neither stopped nor left the bed
        are listed.
    """
    extras = []
    if plunging:
        extras.append(f"{plunging} of the stops are at rest before the rod reaches the "
                      "vertical (held while still plunging)")
    if plunging and crossed:
        extras.append(f"{len(crossed)} impacts, from {-max(crossed):.2f} rad/s up, "
                      "carry the rod past the vertical before it is held")
    if kinds:
        extras.append("at the stop the rod is " + " or ".join(
            "where the bed can hold it" if k == "rest" else "at a turning point" for k in kinds))
    if exit_speed is not None:
        extras.append(f"bisection on the run's outcome puts the speed from which it leaves the "
                      f"bed at {exit_speed:.3f} rad/s")
    others = {k: n for k, n in outcomes.items() if not k.startswith("stopped") and k != LEFT_BED}
    if others:
        extras.append(", ".join(f"{n} runs: {k}" for k, n in others.items()))
    return extras


def rejected_line(count: int, example: str) -> str:
    """How many combinations of a grid granlib rejected before running, with one reason."""
    return f"{count} combinations were rejected by granlib before running, e.g. {example}"


def grid_outcome_line(outcomes: Mapping[str, int], rejected: int = 0, example: str = "") -> str:
    """A grid's outcomes in one sentence: each outcome's number of cases (sorted by the
    outcome's words), then the combinations rejected before running, with one reason."""
    parts = [f"{n} cases: {k}" for k, n in sorted(outcomes.items())]
    if rejected:
        parts.append(f"{rejected} combinations rejected before running (e.g. {example})")
    return "Outcomes over the map: " + "; ".join(parts) + "."


# ---------------------------------------------------------------------- the uncertainty chapter

def indices_note(kind: str, chosen: str | None, undefined: Sequence[tuple[str, Mapping]],
                 runs: int) -> str:
    """Why a model's Sobol indices are those of the impact they are, or why it has none.

    Parameters
    ----------
    kind : str
        The model, ``"single"`` or ``"double"``.
    chosen : str or None
        The impact whose indices are shown (``"-3 rad/s"``); None: no impact has indices.
    undefined : sequence of (str, mapping)
        The impacts passed over before it, each with its runs' messages and their counts.
    runs : int
        The runs of the whole sample per impact.

    Returns
    -------
    str
        ``""`` when the first impact has indices.
    """
    if chosen is None:
        return (f"The {kind} pendulum has no Sobol indices at this range: every impact "
                f"has draws without a stopping time.")
    if not undefined:
        return ""
    why = []
    for impact, messages in undefined:
        reasons = "; ".join(f"{m}: {k} run{'s' if k > 1 else ''}" for m, k in messages.items())
        why.append(f"at {impact} some of its {runs} runs (the whole sample, not only the "
                   f"independent draws of the table) have no stopping time ({reasons})")
    return (f"The {kind} pendulum's indices are those of the {chosen} impact: "
            + "; ".join(why) + ".")


def interactions_sentence(gaps: Mapping[str, tuple[str, float, float]]) -> str:
    """Whether the Sobol indices resolve an interaction, model by model.

    ``gaps`` maps a model to the coefficient with the largest ``ST - S1``, that difference
    and the sum of the two indices' confidence half-widths: an interaction is resolved when
    the difference exceeds that sum.
    """
    lines = []
    for kind, (name, gap, width) in gaps.items():
        seen = gap > width
        lines.append(f"for the {kind} pendulum the largest $S_T - S_1$ is {gap:.2f} "
                     f"({name}), "
                     + ("larger than" if seen else "within")
                     + f" the sum of the two intervals ({width:.2f})"
                     + (": an interaction the one-at-a-time study cannot see" if seen
                        else ": no interaction is resolved at this sample size"))
    return "Interactions: " + "; ".join(lines) + "."


def sooner_verdict(p_lowest: float, pair: str | None, rel_range: float,
                   passing: Sequence[tuple[str, str, float]] = ()) -> str:
    """Does the paper's "faster stops sooner" survive the coefficients' uncertainty?

    Parameters
    ----------
    p_lowest : float
        The lowest probability, over the pairs of a model's impacts, that the faster stops
        sooner (above 1: no pair).
    pair : str or None
        That pair in words.
    rel_range : float
        The coefficients' relative range (0.3: within 30 %).
    passing : sequence of (str, str, float)
        Model, impact and the fraction of its draws whose tip passes through the bed, for the
        impacts where some do.
    """
    if p_lowest > 1.0:
        verdict = "No model has two impacts to compare here."
    elif p_lowest == 1.0:
        verdict = ("In every draw where both impacts stop, the faster one stops sooner: within "
                   f"±{100 * rel_range:.0f} % on every coefficient, the paper's conclusion holds "
                   "— the impact rate moves the stopping time more than the coefficients' "
                   "uncertainty does.")
    else:
        verdict = (f"In {100 * (1 - p_lowest):.1f} % of the draws where both stop, the faster "
                   f"impact of the {pair} pair stops later: the paper's conclusion does not "
                   f"hold everywhere within ±{100 * rel_range:.0f} % on the coefficients.")
    if passing:
        verdict += (" A fast impact with weak resistance may not stop in the bed at all: "
                    + "; ".join(f"at the {k} pendulum's {impact} impact the tip passes through "
                                f"the bed in {100 * f:.0f} % of the draws"
                                for k, impact, f in passing) + ".")
    return verdict


# ----------------------------------------------------------------------------- the laws chapter

def refinement_sentence(moved: Sequence[float], same: bool) -> str:
    """What halving the step and doubling the nodes does to the distributed law's runs.

    ``moved`` are the changes of the stopping times (s, of the runs that stop both times);
    ``same`` whether every run keeps its outcome (a stop or not).
    """
    text = (f"Halving the step and doubling the nodes moves the distributed law's stopping times "
            f"above by at most {max(moved):.1e} s" if moved else
            "No distributed-law run above stops, with the step halved and the nodes doubled "
            "either")
    return text + (" and changes no run's outcome." if same else
                   ", but changes the outcome of a run: read the table with that in mind.")


def direction_sentence(single_deg: float, double_deg: float) -> str:
    """The direction in which each model's tip enters the bed (degrees below the horizontal,
    at the paper's fastest impacts), and what it means for the two laws."""
    return (f"The direction of motion explains the pattern of the table. The single "
            f"pendulum's tip enters the bed moving {single_deg:.0f}° below the horizontal, "
            f"the double pendulum's {double_deg:.0f}° (at the paper's fastest impacts): the "
            "rod sweeps through the bed, where the sideways rule makes the two laws agree, and "
            "the double pendulum's striking link plunges, where the rules and the paper's law "
            "part ({numref}`fig-laws-history`).")


# ----------------------------------------------------------------------- the convergence chapter

def euler_digits_line(rate: float, printed: str, exact_time: float | None,
                      exact_message: str = "", error: float | None = None,
                      run_message: str = "", step_listed: bool = True,
                      significant: int = 6) -> str:
    """One impact of the single pendulum: Euler's error at the paper's step and whose the
    printed digits are (the model's when the exact solution rounds to them,
    :func:`printed_value`, the rule of :func:`printed_digits`).

    Parameters
    ----------
    rate : float
        The impact rate (rad/s).
    printed : str
        The paper's printed stopping time.
    exact_time, exact_message
        The exact stopping time (s, None if none) and how the exact run ended.
    error, run_message
        Euler minus exact at the paper's step (s, None if the Euler run has no stop) and how
        the Euler run ended.
    step_listed : bool
        Whether the paper's step is among the steps run.
    significant : int
        The significant digits the paper prints.
    """
    if exact_time is None:
        return f"* {rate:g} rad/s: no exact stopping time ({exact_message})."
    if not step_listed:
        return f"* {rate:g} rad/s: the paper's step is not among `single_steps`."
    if error is None:
        return f"* {rate:g} rad/s: the Euler run has no stopping time ({run_message})."
    model_digits = printed_value(exact_time, significant) == float(printed)
    return (f"* {rate:g} rad/s: Euler is {abs(error):.1e} s "
            + ("late" if error > 0 else "early") + "; the exact solution rounds to "
            + f"{exact_time:.{significant}g} against the printed "
            + f"{printed}: the printed digits are "
            + ("the model's" if model_digits else "Euler's, not the model's") + ".")


def paper_step_lines(single_errors: Sequence[float],
                     double: Mapping[str, tuple[Sequence[float], int, int]]) -> str:
    """What the errors at the paper's steps mean for its six values, as bullets.

    Parameters
    ----------
    single_errors : sequence of float
        Euler minus exact at the paper's step (s), for the single pendulum's impacts that stop.
    double : mapping
        A method to its errors at the paper's step (s, of the impacts that stop), how many of
        the paper's printed values it matches to the sixth decimal, and how many there are.
    """
    lines = []
    for m, (errs, agree, total) in double.items():
        if not errs:
            continue
        head = f"* **Double pendulum, {m} at $h = 10^{{-6}}$ s.** "
        lines.append(head + (f"The stopping time is {min(errs):.1e} to {max(errs):.1e} s later "
                             "than the exact one " if min(errs) > 0 else
                             f"The error against the exact stopping time ranges from "
                             f"{min(errs):+.1e} to {max(errs):+.1e} s ")
                     + f"and matches {agree} of the paper's {total} printed values to the "
                       "sixth decimal.")
    if single_errors:
        lines.insert(0, f"* **Single pendulum, Euler at $h = 2\\times10^{{-5}}$ s.** The "
                        f"model's own stopping times differ from the Euler values by up to "
                        f"{max(abs(e) for e in single_errors):.1e} s.")
    if lines:
        lines.append("* Where a printed value differs from the exact one, its last digits are "
                     "properties of the step, not of the chain.")
    else:
        lines.append("* With these parameters no run at the paper's steps has a stopping time to "
                     "compare.")
    return "\n".join(lines)


# ----------------------------------------------------- the sensitivity and energy chapters

def no_sensitivity_line(failed: Mapping[str, str], cases: Mapping) -> str:
    """The models whose nominal case has no stopping time, so no sensitivity: each with its
    case and how the run ended; ``""`` when every model has one."""
    if not failed:
        return ""
    return ("No sensitivity (the nominal case has no stopping time): "
            + "; ".join(f"{name} pendulum {cases[name]}: {msg}" for name, msg in failed.items())
            + ".")


def withdraw_sentence(spread: float, name: str, move: float, t_nominal: float, swing: float,
                      paper_gap: float) -> str:
    """How much one withdrawing coefficient moves the double pendulum's stopping time, beside
    the gap between the paper's printed values and the exact ones.

    Parameters
    ----------
    spread : float
        The relative change of the coefficient (0.2: 20 %).
    name : str
        The coefficient as the paper writes it.
    move : float
        The larger of its one-sided changes of the stopping time (s, :func:`one_sided_change`).
    t_nominal : float
        The nominal stopping time (s).
    swing : float
        The span of its bar, from the lower to the upper value (s).
    paper_gap : float
        The largest difference between the paper's printed values and the exact ones (s).
    """
    return (f"A {spread:.0%} change of one withdrawing coefficient ({name}), up or "
            f"down, moves the double pendulum's stopping time by up to {1e3 * move:.1f} ms "
            f"({100 * move / t_nominal:.1f} % of {t_nominal:.4f} s); its whole bar, from "
            f"−{spread:.0%} to +{spread:.0%}, spans {1e3 * swing:.1f} ms. The paper's printed "
            f"values and the exact ones differ by at most {1e6 * paper_gap:.0f} µs.")


def audit_line(not_audited: Sequence[tuple[str, object, str]]) -> str:
    """Whether every case of the energy chapter is audited, or which are not: ``(model, case,
    outcome)`` of each run without a stopping time."""
    if not not_audited:
        return "Every case meets the stopping criterion and is audited."
    return ("Not audited (no stopping time): "
            + "; ".join(f"{name} {c}: {outcome}" for name, c, outcome in not_audited) + ".")


# -------------------------------------------------------------------------- the model chapters

def curve_ends(ended: Sequence[str], where: str = "") -> str:
    """Where a figure's curves end: at the stopping time (``where`` says what holds there,
    ``", where $\\dot q = 0$"``), or, for the runs in ``ended`` (each in words, with how it
    ended), where the run ended without a stop."""
    if not ended:
        return f"Every curve ends at the stopping time{where}."
    return (f"A curve ends at the stopping time{where}, or where its run ended without a stop: "
            + "; ".join(ended) + ".")


def regimes_sentence(sequences: int, sliding: Sequence[float]) -> str:
    """Whether the cases follow one sequence of regimes (``sequences`` is how many distinct
    sequences there are) and the fraction of each run spent sliding at constant depth, in the
    order of the cases."""
    return (("Every case follows the same sequence of regimes. " if sequences == 1 else
             "The cases follow different sequences of regimes. ")
            + "The tip slides at constant depth ($V_{Ez}$ held at zero) for "
            + ", ".join(f"{100 * f:.0f} %" for f in sliding)
            + " of each run, in the order of the table.")


def animation_caption(name: str, stopping_time: float | None, outcome: str, t_end: float,
                      printed: str | None = None) -> str:
    """What an animation shows, with every time labelled by where it comes from: from impact
    to the exact stopping time (s) and how the run stopped, with the paper's printed value
    when it has one; or, without a stopping time, to the end of the run (``t_end``, s)."""
    if stopping_time is None:
        return (f"**{name}:** no stopping time ({outcome}); animated from impact to the "
                f"end of the run, t = {t_end:.4f} s.")
    text = (f"**{name}:** animated from impact to the exact stopping time "
            f"{stopping_time:.6f} s, {outcome}")
    if printed is not None:
        text += f"; the paper prints {printed} s for this case"
    return text + "."
