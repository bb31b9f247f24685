"""granlib.chapters.prose: every generated sentence says what its numbers say, over many parameter
sets.

The cases are drawn by hypothesis (any order, any durations, stops missing), and real runs of
the single pendulum at angles and speeds far from the paper's (the re-run that once printed
"not by enough to make up the difference" under a "no" verdict: q0 = 60°, rates -50, -20,
-8 rad/s).
"""

from __future__ import annotations

import math
import re
from itertools import pairwise

import pytest
from hypothesis import given
from hypothesis import strategies as st

from granlib.chapters.prose import (
    EnergyRun,
    RestCase,
    StoppedCase,
    angle_summary,
    energy_with_speed,
    links_paragraph,
    one_sided_change,
    phase_split,
    printed_digits,
    rest_line,
    rest_paragraph,
    speed_trend,
    sweep_overview,
)

durations = st.floats(0.0, 2.0, allow_nan=False)
rates = st.floats(-60.0, -0.01, allow_nan=False).map(lambda x: round(x, 2))


@st.composite
def case_sets(draw):
    rs = draw(st.lists(rates, min_size=1, max_size=6, unique=True))
    out = []
    for r in rs:
        p, w = draw(durations), draw(st.one_of(st.just(0.0), durations))
        stopped = draw(st.booleans()) or len(rs) < 3
        out.append(StoppedCase(r, p + w if stopped else None, p, w))
    return out


def _stopped(cases):
    return sorted((c for c in cases if c.stopping_time is not None), key=lambda c: c.rate)


@given(case_sets())
def test_speed_trend_verdict_follows_the_times(cases):
    text = speed_trend(cases)
    done = _stopped(cases)
    times = [c.stopping_time for c in done]
    # the verdict is decided on the printed values, so compare at the printed precision
    shown = [float(f"{t:.6f}") for t in times]
    if len(done) < 2:
        assert text.startswith("Fewer than two")
    elif all(a < b for a, b in pairwise(shown)):
        assert text.startswith("Yes")
    elif all(a > b for a, b in pairwise(shown)):
        assert text.startswith("No, the opposite")
    elif text.startswith("Not for these cases"):
        assert not all(a < b for a, b in pairwise(times))
    for c in cases:
        if c.stopping_time is None:
            assert f"{c.rate:g} rad/s" in text.split("Left out")[1]


@given(case_sets())
def test_phase_split_terms_add_up_and_name_the_decider(cases):
    text = phase_split(cases)
    done = _stopped(cases)
    if len(done) < 2:
        assert text == ""
        return
    fast, slow = done[0], done[-1]
    total, plunge, withdraw = (float(x) for x in re.findall(
        r"changes by ([-+][\d.]+) ms: ([-+][\d.]+) ms in the plunge and ([-+][\d.]+) ms", text)[0])
    assert total == pytest.approx(plunge + withdraw, abs=0.15)  # three roundings to 0.1 ms
    assert total == pytest.approx(1e3 * (slow.stopping_time - fast.stopping_time), abs=0.051)
    d_p, d_w = slow.plunging - fast.plunging, slow.withdrawing - fast.withdrawing
    if d_p * d_w < 0:
        decider = "plunge" if abs(d_p) > abs(d_w) else "withdrawal"
        assert f"the {decider} decides the order" in text
    else:
        assert "opposite directions" not in text
    held = sum(c.withdrawing == 0.0 for c in (fast, slow))
    assert text.count("no withdrawing phase") == held


@st.composite
def sweeps(draw):
    rs = sorted(draw(st.lists(rates, min_size=0, max_size=12, unique=True)))
    return [(r, draw(st.floats(0.01, 2.0))) for r in rs]


@given(sweeps())
def test_angle_summary_claims_the_order_it_sees(stops):
    text = angle_summary(45.0, stops, len(stops) + 3)
    times = [t for _, t in sorted(stops)]
    if len(times) < 2:
        assert "too few stops" in text
    elif all(a < b for a, b in pairwise(times)):
        assert "falls steadily" in text and "later" not in text
    else:
        assert "falls steadily" not in text
        i = min(range(len(times)), key=times.__getitem__)
        if i > 0:
            assert f"{-sorted(stops)[i][0]:.2f} rad/s" in text


def test_printed_digits_names_the_cases_the_model_rounds_to():
    rows = [(-3.0, "0.430259", 0.4302586, 0.4302617), (-1.5, "0.474437", 0.4744372, 0.4744370),
            (-0.1, "0.553072", 0.5530719, 0.5530723)]
    text = printed_digits(rows, "Euler")
    assert "Euler gives 3 to every printed digit" in text
    assert "rounds to 2 of them" in text
    assert "For -1.5, -0.1 rad/s the printed digits are the model's" in text
    assert "for -3 rad/s the last digits carry" in text
    # "0.53981" is six significant digits with the trailing zero dropped: 0.539810, which Heun
    # gives and the exact 0.539805 does not
    text = printed_digits([(-1.0, "0.53981", 0.5398100004, 0.539805)], "Heun")
    assert "Heun gives 1 to every printed digit" in text and "rounds to 0 of them" in text
    assert "nothing to compare" in printed_digits([(-2.0, None, 0.5, 0.5)], "Euler")


def test_one_sided_change_is_the_larger_single_move():
    assert one_sided_change(1.0, 0.978, 1.023) == pytest.approx(0.023)
    assert one_sided_change(1.0, None, 1.01) == pytest.approx(0.01)
    assert math.isnan(one_sided_change(1.0, None, None))


@pytest.mark.parametrize("q0, rates_", [(30.0, (-3.0, -1.5, -0.1)), (60.0, (-50.0, -20.0, -8.0)),
                                        (45.0, (-5.0, -3.0, -1.0)), (20.0, (-1.0, -0.5, -0.05)),
                                        (70.0, (-6.0, -2.0))])
def test_sentences_follow_real_runs(q0, rates_):
    from granlib.models.single import simulate_single

    cases = []
    for v in rates_:
        r = simulate_single(q0, v)
        split = {name: sum(ph.end - ph.start for ph in r.phases if ph.regime == name)
                 for name in ("plunging", "withdrawing")}
        cases.append(StoppedCase(v, r.stopping_time, split["plunging"], split["withdrawing"]))
    trend, why = speed_trend(cases), phase_split(cases)
    done = _stopped(cases)
    times = [c.stopping_time for c in done]
    if len(done) >= 2 and not all(a < b for a, b in pairwise(times)):
        assert not trend.startswith("Yes")
        assert "make up the difference" not in why


@given(st.dictionaries(st.sampled_from([10.0, 20.0, 30.0, 45.0, 60.0, 70.0]),
                       st.sampled_from(["order", "reversed", None]), max_size=6))
def test_sweep_overview_names_each_angle_once_under_its_trend(trends):
    text = sweep_overview(trends)
    for angle in trends:
        assert text.count(f"{angle:g}°") == 1
    if not trends:
        assert "no impact angle" in text
    held = [a for a, t in trends.items() if t == "order"]
    if held:
        clause = text.split(";")[0]
        assert all(f"{a:g}°" in clause for a in held) and "holds" in clause


# -- the model chapters' outcome lines and the comparison with the printed values -----------

def test_run_outcome_says_how_a_run_ended():
    from granlib.chapters.prose import run_outcome

    assert run_outcome(0, 0.1234567, "", 0.2, "a turning point", "sliding z") == (
        "stopped at 0.123457 s, sliding z: a turning point")
    assert run_outcome(0, 0.1234567, "", 0.2) == "stopped at 0.123457 s"
    assert run_outcome(2, None, "the tip left the bed", 0.31234) == (
        "no stop: the tip left the bed (the run ended at 0.3123 s)")
    # a run without a stopping time never reads as stopped, whatever its status says
    assert run_outcome(0, None, "t_max reached", 1.0).startswith("no stop")


times_s = st.floats(0.01, 0.5, allow_nan=False)


@given(st.lists(st.tuples(times_s, st.floats(-3e-6, 3e-6), st.floats(-3e-6, 3e-6),
                          st.floats(-3e-6, 3e-6)), min_size=0, max_size=6))
def test_methods_against_printed_counts_what_it_says(cases):
    from granlib.chapters.prose import methods_against_printed

    printed = [float(f"{p:.6g}") for p, *_ in cases]
    times = {"heun": [p + a for p, (_, a, _, _) in zip(printed, cases, strict=True)],
             "rk4": [p + b for p, (_, _, b, _) in zip(printed, cases, strict=True)],
             "events": [p + c for p, (_, _, _, c) in zip(printed, cases, strict=True)]}
    text = methods_against_printed(printed, times, {"heun": "Heun", "rk4": "RK4"})
    if not cases:
        assert "nothing to compare" in text
        return

    def gives(name):
        return sum(float(f"{t:.6g}") == p for t, p in zip(times[name], printed, strict=True))

    n = len(cases)
    assert text.startswith(f"Of the {n} printed value{'s' if n > 1 else ''}, Heun gives "
                           f"{gives('heun')} digit for digit")
    assert f"RK4 at the same step gives {gives('rk4')} (" in text
    worst = max(abs(t - p) for t, p in zip(times["events"], printed, strict=True))
    assert f"by up to {1e6 * worst:.1f} µs" in text
    earlier = all(t < p for t, p in zip(times["events"], printed, strict=True))
    assert ("always earlier" in text) == earlier


def test_methods_against_printed_refuses_mismatched_lists():
    from granlib.chapters.prose import methods_against_printed

    with pytest.raises(ValueError, match="one stopping time per printed value"):
        methods_against_printed([0.1, 0.2], {"heun": [0.1], "events": [0.1, 0.2]}, {})


@given(st.lists(times_s, max_size=6))
def test_stops_by_speed_says_sooner_only_when_each_faster_impact_stopped_sooner(times):
    from granlib.chapters.prose import stops_by_speed

    text = stops_by_speed(times)
    if len(times) < 2:
        assert text == ""
        return
    assert ", ".join(f"{t:.6f}" for t in times) in text
    sooner = all(a < b for a, b in pairwise(times))
    assert text.endswith("the faster impact stops sooner.") == sooner
    assert ("does not always stop sooner" in text) == (not sooner)


# -- the rest chapter ------------------------------------------------------------------------

@st.composite
def rest_sets(draw):
    """Runs continued to rest: some missing the criterion, some never resting, turning points
    that swing back over several regimes, in any order of speed and time."""
    out = []
    for rate in draw(st.lists(rates, min_size=1, max_size=6, unique=True)):
        if draw(st.integers(0, 5)) == 0:
            out.append(RestCase(rate, 2, "the tip left the bed", draw(durations)))
            continue
        stop = draw(st.floats(0.01, 2.0, allow_nan=False))
        kind = draw(st.sampled_from(["rest", "turning point"]))
        rested = draw(st.integers(0, 4)) > 0
        rest = stop + draw(st.floats(0.0, 5.0, allow_nan=False)) if rested else None
        out.append(RestCase(rate, 0, "stopping criterion", rest or stop + 1.0, stop, kind,
                            rest, draw(st.integers(1, 9)),
                            "at rest" if rested else "t_max reached before rest"))
    return out


@given(rest_sets())
def test_rest_paragraph_says_what_the_runs_show(cases):
    text = rest_paragraph(cases)
    stopped = [c for c in cases if c.status == 0]
    rested = sorted((c for c in stopped if c.rest_time is not None), key=lambda c: c.rate)
    for c in cases:
        if c.status != 0:
            assert f"At {c.rate:g} rad/s there is no stopping time: {c.message}" in text
        elif c.rest_time is None:
            assert f"At {c.rate:g} rad/s the continuation did not reach rest" in text
    kinds = {c.stop_kind for c in stopped}
    assert ("**at rest**" in text) == ("rest" in kinds)
    assert ("at a **turning point**" in text) == ("turning point" in kinds)
    for c in rested:
        if c.stop_kind == "turning point":
            n = c.regimes - 2
            assert f"{n} further {'regime' if n == 1 else 'regimes'} ({c.rate:g} rad/s)" in text
    if len(rested) < 2:
        assert "sooner" not in text and "order" not in text
        return
    stops_sooner = all(a.stopping_time < b.stopping_time for a, b in pairwise(rested))
    rests_sooner = all(a.rest_time < b.rest_time for a, b in pairwise(rested))
    assert ("Faster impacts meet the paper's criterion sooner" in text) == stops_sooner
    assert ("not met in the order of the impact speeds" in text) == (not stops_sooner)
    assert ("faster impacts still stop sooner" in text) == rests_sooner
    assert ("that order does not hold" in text) == (not rests_sooner)


def test_rest_line_says_where_each_run_is():
    held = RestCase(-3.0, 0, "stopping criterion", 1.0, 0.4, "rest", 0.41234, 1, "at rest")
    assert rest_line(held, "3 rad/s") == "at rest at 3 rad/s, at rest for good from 0.4123 s"
    swinging = RestCase(-3.0, 0, "stopping criterion", 2.0, 0.4, "turning point", None, 5,
                        "t_max reached before rest")
    assert rest_line(swinging, "x") == "at a turning point at x, t_max reached before rest"
    gone = RestCase(-9.0, 2, "the tip left the bed", 0.2)
    assert rest_line(gone, "9 rad/s") == "no stopping time at 9 rad/s (the tip left the bed)"


# -- the chains chapter's energy ---------------------------------------------------------------

FAMILIES = ["equal links", "split upper link"]


@given(st.lists(st.tuples(st.sampled_from(FAMILIES), st.integers(1, 4),
                          st.sampled_from([0.5, 1.0, 1.5, 2.0, 3.0]),
                          st.floats(0.01, 50.0, allow_nan=False),
                          st.floats(0.0, 1.0, allow_nan=False)), max_size=24,
                unique_by=lambda r: (r[0], r[1], r[2])))
def test_energy_with_speed_claims_what_the_runs_in_speed_order_show(rows):
    runs = [EnergyRun(*r) for r in rows]
    text = energy_with_speed(runs, FAMILIES)
    groups = {}
    for r in runs:
        groups.setdefault((r.family, r.n), []).append(r)
    checked = {k: sorted(v, key=lambda r: r.speed) for k, v in groups.items() if len(v) >= 2}
    if not checked:
        assert text == ""
        return
    more = all(all(a.dissipated < b.dissipated for a, b in pairwise(v))
               for v in checked.values())
    assert text.startswith("At every number of links" if more else "Not at every number")
    for family in FAMILIES:
        ns = sorted(n for (f, n), v in checked.items() if f == family
                    and all(a.drag_share < b.drag_share for a, b in pairwise(v)))
        named = f"{family}: n = {', '.join(map(str, ns)) or 'none'}"
        assert re.search(re.escape(named) + r"[;.]", text), (named, text)
    # the order the runs come in does not change the sentence
    assert energy_with_speed(list(reversed(runs)), FAMILIES) == text


@given(st.lists(st.lists(st.floats(0.001, 0.2, allow_nan=False), min_size=3, max_size=3),
                max_size=5),
       st.lists(st.one_of(st.none(), st.floats(0.01, 0.2, allow_nan=False)), max_size=4),
       st.integers(0, 20), st.integers(0, 20))
def test_links_paragraph_claims_what_its_numbers_show(depths, single, folded, left):
    stops = [t for t in single if t is not None]
    sooner = None if len(stops) < 2 else all(b < a for a, b in pairwise(stops))
    text = links_paragraph(folded + left, folded, left, 0, single, sooner, depths)
    assert text.startswith(f"Of the {folded + left} runs with two links or more, {folded} end")
    if not single:
        assert "single link" not in text
    elif sooner is None:
        assert "The single link's stopping time:" in text and "order" not in text
    else:
        assert ("sooner the faster it strikes" in text) == sooner
    shallower = all(all(b < a for a, b in pairwise(col)) for col in zip(*depths, strict=False))
    if len(depths) < 2:
        assert "less deep" not in text
    else:
        assert ("At every speed the tip goes less deep" in text) == shallower
        assert ("does not make the tip go less deep" in text) == (not shallower)


# -- the comparison of resistance laws ------------------------------------------------------

from granlib.chapters.prose import LawStop, law_against_point, law_speed_sentence  # noqa: E402

_OUTCOMES = st.sampled_from(["the tip left the bed", "t_max reached"])
_LAW_RUN = st.builds(LawStop, st.floats(-20.0, -0.05).map(lambda r: round(r, 2)),
                     st.one_of(st.none(), st.floats(0.01, 3.0)), _OUTCOMES)


@given(st.lists(_LAW_RUN, min_size=1, max_size=8, unique_by=lambda r: r.rate))
def test_law_speed_sentence_says_what_the_times_say(runs):
    text = law_speed_sentence("double pendulum", "distributed law", runs)
    done = sorted((r for r in runs if r.stopping_time is not None), key=lambda r: abs(r.rate))
    times = [r.stopping_time for r in done]
    missed = len(runs) - len(done)
    if not done:
        assert "meets the stopping criterion at none" in text
        return
    if len(done) == 1:
        assert "at one impact only" in text
    elif all(a > b for a, b in pairwise(times)):
        assert "stops sooner the faster it strikes" in text
    elif all(a < b for a, b in pairwise(times)):
        assert "stops later the faster it strikes" in text
    else:
        assert "does not stop sooner" in text
        longest = max(done, key=lambda r: r.stopping_time)
        assert f"longest, {longest.stopping_time:.4f} s at {longest.rate:g} rad/s" in text
    if missed:
        assert f"{missed} of the {len(runs)} impacts" in text
        assert ("does not meet" if missed == 1 else "do not meet") in text
    else:
        assert "criterion (" not in text


@given(st.lists(st.tuples(st.floats(0.05, 2.0), st.one_of(st.none(), st.floats(0.05, 2.0))),
                min_size=1, max_size=6))
def test_law_against_point_says_which_way_and_by_how_much(pairs):
    point = [LawStop(-1.0 - i, p) for i, (p, _) in enumerate(pairs)]
    other = [LawStop(-1.0 - i, o, "the tip left the bed") for i, (_, o) in enumerate(pairs)]
    text = law_against_point("single pendulum", "distributed law", point, other)
    change = [100 * (o - p) / p for p, o in pairs if o is not None]
    if change and all(c > 0 for c in change):
        assert "stops later than under the point law in the" in text
        assert f"{max(change):.1f} %" in text
    elif change and all(c < 0 for c in change):
        assert "stops sooner than under the point law in the" in text
        assert f"{-min(change):.1f} %" in text
    elif change and any(c > 0 for c in change) and any(c < 0 for c in change):
        assert f"by up to {max(change):.1f} %" in text
        assert f"by up to {-min(change):.1f} %" in text
    missed = sum(o is None for _, o in pairs)
    if missed:
        assert f"does not meet the stopping criterion in {missed} case" in text
    assert "nan" not in text


from granlib.chapters.prose import calibration_sentence, moment_sentence  # noqa: E402


@given(st.floats(1e-3, 1e3), st.floats(1e-3, 1e3), st.floats(0.1, 1e4))
def test_calibration_sentence_names_the_stronger_direction(sideways, plunge, depth):
    text = calibration_sentence(sideways, plunge, depth)
    ratio = plunge / sideways
    if abs(ratio - 1) <= 0.05:
        assert "nearly agree" in text
    elif ratio > 1:
        assert f"{ratio:.1f} times larger" in text and "resists the plunge less" in text
    else:
        assert f"{1 / ratio:.1f} times smaller" in text and "resists the plunge more" in text
    assert f"{plunge:.3f}" in text and f"{sideways:.3f}" in text


@given(st.dictionaries(st.sampled_from(["single pendulum", "double pendulum"]),
                       st.floats(0.0, 60.0), min_size=1))
def test_moment_sentence_calls_it_small_only_below_ten_percent(shares):
    text = moment_sentence(shares)
    assert ("costs little" in text) == (max(shares.values()) < 10)
    assert text.startswith("At its largest, the moment about E is a ")
    for name, share in shares.items():
        assert f"{share:.1f} % for the {name}" in text


# -- what the grains say of the two laws -----------------------------------------------------

from granlib.chapters.prose import FEATURE_NAMES, grain_verdict  # noqa: E402
from granlib.studies.dem import LawComparison  # noqa: E402

_VALUE = st.floats(-50.0, 50.0, allow_nan=False)
_COMPARISON = st.builds(LawComparison.of, st.sampled_from(sorted(FEATURE_NAMES)),
                        st.sampled_from([0.0, 30.0, 45.0, 60.0]), st.just(None), _VALUE,
                        st.floats(0.0, 20.0), _VALUE, _VALUE, st.just(2.0))


@given(st.lists(_COMPARISON, max_size=14, unique_by=lambda c: (c.kind, c.angle_deg)))
def test_grain_verdict_counts_and_places_every_comparison(comparisons):
    text = grain_verdict(comparisons)
    if not comparisons:
        assert "No feature" in text
        return
    n = {side: sum(c.closer == side for c in comparisons) for side in ("paper", "rft",
                                                                          "neither")}
    assert (f"Over the {len(comparisons)} comparisons, the paper's law is the nearer in "
            f"{n['paper']}, RFT in {n['rft']}, and {n['neither']} "
            f"{'is' if n['neither'] == 1 else 'are'} undecided.") in text
    bullets = [line for line in text.splitlines() if line.startswith("* ")]
    kinds = list(dict.fromkeys(c.kind for c in comparisons))
    assert len(bullets) == len(kinds)
    for kind, line in zip(kinds, bullets, strict=True):
        assert line.startswith(f"* {FEATURE_NAMES[kind].capitalize()}:")
        head, _, met = line.partition(" Within ")
        for c in (c for c in comparisons if c.kind == kind):
            name = {"paper": "the paper's law is the nearer", "rft": "RFT is the nearer",
                    "neither": "neither law decides"}[c.closer]
            clause = re.search(re.escape(name) + r" at ([^;.]*)", head)
            assert clause and f"{c.angle_deg:g}°" in re.split(r", | and ", clause.group(1))
        paper = [c.angle_deg for c in comparisons if c.kind == kind and c.paper_within]
        rft = [c.angle_deg for c in comparisons if c.kind == kind and c.rft_within]
        assert ("neither law's value" in met) == (not paper and not rft)
        assert ("the paper's value at" in met) == bool(paper)
        assert ("RFT's at" in met or "RFT's value at" in met) == bool(rft)
    assert "nan" not in text


from granlib.chapters.prose import end_or_side  # noqa: E402


@given(st.floats(-1e4, 1e4), st.floats(0.0, 1e3), st.floats(-1e4, 1e4), st.floats(0.0, 1e3),
       st.floats(0.5, 5.0))
def test_end_or_side_names_the_resolved_terms(tip, tip_se, side, side_se, sigmas):
    text = end_or_side(0.0, tip, tip_se, side, side_se, sigmas)
    assert f"A = {tip:.0f} ± {tip_se:.0f} N/m and B = {side:.0f} ± {side_se:.0f} N/m²" in text
    tip_on, side_on = abs(tip) > sigmas * tip_se, abs(side) > sigmas * side_se
    assert ("only the end's term is resolved" in text) == (tip_on and not side_on)
    assert ("only the side's term is resolved" in text) == (side_on and not tip_on)
    assert ("both terms are resolved" in text) == (tip_on and side_on)
    assert ("neither term is resolved" in text) == (not tip_on and not side_on)


# -- the free link ----------------------------------------------------------------------------

from granlib.chapters.prose import free_link_sentence  # noqa: E402
from granlib.studies.free_link import FreeLinkRun, LawSummary, Sample  # noqa: E402

_SAMPLE = st.builds(Sample, st.floats(0.1, 0.6), st.floats(0.006, 0.03),
                    st.floats(2700, 7850), st.floats(1400, 2500))


@st.composite
def _summaries(draw):
    n = draw(st.integers(1, 64))
    stopped = draw(st.integers(0, n))
    fits = draw(st.lists(_SAMPLE, max_size=stopped))
    best_error = draw(st.floats(0.0, 0.05))
    spread = {name: ((min(getattr(f, name) for f in fits), max(getattr(f, name) for f in fits))
                     if fits else None) for name in ("L", "d_c", "link_density", "rho", "m")}
    best = FreeLinkRun(draw(_SAMPLE), "point", (), ()) if stopped else None
    return LawSummary("point", n, stopped, draw(st.integers(0, n)), draw(st.integers(0, n)),
                      draw(st.integers(0, n)), fits, draw(st.floats(1e-4, 0.01)), best,
                      best_error, spread)


@given(_summaries())
def test_free_link_sentence_says_what_the_samples_say(s):
    text = free_link_sentence("point law", s)
    assert text.startswith(f"Under the point law, {s.faster_sooner} of the {s.samples} sampled")
    assert f"and {s.all_trends} show both trends" in text
    assert (f"({s.samples - s.stopped} did not stop" in text) == (s.stopped < s.samples)
    tol = f"{1e3 * s.tolerance:g} ms"
    if s.best is None:
        assert f"None stops at all nine impacts, so none comes within {tol}" in text
        return
    assert f"{1e3 * s.best_error:.1f} ms at its worst point (length " in text
    best = s.best.sample
    assert f"(length {best.L:.2f} m, diameter {1e3 * best.d_c:.0f} mm, mass {best.m:.3f} kg " \
           f"and bed density {best.rho:.0f} kg/m³)" in text
    if s.fits:
        count = len(s.fits)
        assert f"{count} sample{'s put' if count > 1 else ' puts'} all nine" in text
        low, high = s.spread["L"]
        assert f"length {low:.2f}" in text and (f"{high:.2f} m" in text)
    else:
        assert f"None puts all nine stopping times within {tol}" in text
    assert "nan" not in text


# -- the second round: the sweeps, uncertainty, laws and convergence chapters' sentences -----

from granlib.chapters.prose import (  # noqa: E402
    LEFT_BED,
    angle_clauses,
    direction_sentence,
    euler_digits_line,
    grid_outcome_line,
    indices_note,
    interactions_sentence,
    paper_step_lines,
    printed_value,
    refinement_sentence,
    rejected_line,
    sooner_verdict,
)

_OUTCOMES = ["stopped (rest)", "stopped (turning point)", LEFT_BED, "no stop by t_max",
             "unstable"]


@given(st.integers(0, 20), st.lists(rates, max_size=6, unique=True),
       st.lists(st.sampled_from(["rest", "turning point"]), unique=True),
       st.one_of(st.none(), st.floats(0.01, 60.0)),
       st.dictionaries(st.sampled_from(_OUTCOMES), st.integers(1, 50)))
def test_angle_clauses_state_each_count_it_is_given(plunging, crossed, kinds, exit_, outcomes):
    clauses = angle_clauses(plunging, crossed, sorted(kinds), exit_, outcomes)
    text = "; ".join(clauses)
    held = [c for c in clauses if "held while still plunging" in c]
    assert (held == [f"{plunging} of the stops are at rest before the rod reaches the vertical "
                     "(held while still plunging)"]) == bool(plunging)
    past = [c for c in clauses if "past the vertical" in c]
    if plunging and crossed:
        assert past == [f"{len(crossed)} impacts, from {-max(crossed):.2f} rad/s up, carry the "
                        "rod past the vertical before it is held"]
    else:
        assert not past
    assert ("where the bed can hold it" in text) == ("rest" in kinds)
    assert ("at a turning point" in text) == ("turning point" in kinds)
    if exit_ is None:
        assert "bisection" not in text
    else:
        assert f"leaves the bed at {exit_:.3f} rad/s" in text
    for k, n in outcomes.items():
        listed = f"{n} runs: {k}" in text
        assert listed == (not k.startswith("stopped") and k != LEFT_BED)


@given(st.dictionaries(st.sampled_from(_OUTCOMES), st.integers(1, 500)), st.integers(0, 40))
def test_grid_outcome_line_counts_every_outcome(outcomes, rejected):
    text = grid_outcome_line(outcomes, rejected, "q0: out of range")
    assert text.startswith("Outcomes over the map: ") and text.endswith(".")
    for k, n in outcomes.items():
        assert f"{n} cases: {k}" in text
    listed = [k for k in sorted(outcomes) if f": {k}" in text]
    assert listed == sorted(outcomes)
    assert ("rejected before running" in text) == (rejected > 0)
    if rejected:
        assert f"{rejected} combinations rejected before running (e.g. q0: out of range)" in text
    assert rejected_line(rejected, "x").startswith(f"{rejected} combinations were rejected")


_MESSAGES = st.dictionaries(st.sampled_from(["tip left the bed", "no stop by t_max"]),
                            st.integers(1, 9), min_size=1)


@given(st.sampled_from(["single", "double"]), st.one_of(st.none(), st.just("-3 rad/s")),
       st.lists(st.tuples(st.sampled_from(["-5 rad/s", "-1 rad/s"]), _MESSAGES), max_size=2),
       st.integers(8, 4096))
def test_indices_note_names_every_impact_passed_over(kind, chosen, undefined, runs):
    text = indices_note(kind, chosen, undefined, runs)
    if chosen is None:
        assert text.startswith(f"The {kind} pendulum has no Sobol indices")
        return
    if not undefined:
        assert text == ""
        return
    assert text.startswith(f"The {kind} pendulum's indices are those of the {chosen} impact")
    assert text.count(f"some of its {runs} runs") == len(undefined)
    for impact, messages in undefined:
        assert f"at {impact} some" in text
        for m, k in messages.items():
            assert f"{m}: {k} run{'s' if k > 1 else ''}" in text


@given(st.dictionaries(st.sampled_from(["single", "double"]),
                       st.tuples(st.sampled_from(["β", "η_h"]), st.floats(-0.5, 1.0),
                                 st.floats(0.0, 1.0))))
def test_interactions_sentence_resolves_only_what_exceeds_the_intervals(gaps):
    text = interactions_sentence(gaps)
    clauses = text.removeprefix("Interactions: ").removesuffix(".").split("; for the ")
    assert len([c for c in clauses if c]) == len(gaps)
    for kind, (name, gap, width) in gaps.items():
        clause = next(c for c in clauses if f"{kind} pendulum" in c)
        assert f"is {gap:.2f} ({name})" in clause and f"({width:.2f})" in clause
        assert ("larger than" in clause) == (gap > width)
        assert ("cannot see" in clause) == (gap > width)


@given(st.one_of(st.floats(0.0, 1.0), st.just(1.0), st.just(2.0)), st.floats(0.01, 0.9),
       st.lists(st.tuples(st.sampled_from(["single", "double"]),
                          st.sampled_from(["-3 rad/s", "-5 rad/s"]), st.floats(0.001, 1.0)),
                max_size=3))
def test_sooner_verdict_follows_the_lowest_probability(p, rel, passing):
    text = sooner_verdict(p, "single -3 rad/s against -1.5 rad/s", rel, passing)
    if p > 1.0:
        assert text.startswith("No model has two impacts")
    elif p == 1.0:
        assert text.startswith("In every draw") and "conclusion holds" in text
        assert f"±{100 * rel:.0f} %" in text
    else:
        assert text.startswith(f"In {100 * (1 - p):.1f} % of the draws")
        assert "stops later" in text and "does not hold" in text
    for k, impact, f in passing:
        assert f"at the {k} pendulum's {impact} impact the tip passes through the bed in " \
               f"{100 * f:.0f} % of the draws" in text
    assert ("may not stop in the bed" in text) == bool(passing)


@given(st.lists(st.floats(0.0, 0.1), max_size=6), st.booleans())
def test_refinement_sentence_gives_the_largest_move_and_the_outcomes(moved, same):
    text = refinement_sentence(moved, same)
    if moved:
        assert f"by at most {max(moved):.1e} s" in text
    else:
        assert text.startswith("No distributed-law run above stops")
    assert text.endswith("changes no run's outcome.") == same
    assert ("changes the outcome of a run" in text) == (not same)


@given(st.floats(0.0, 90.0), st.floats(0.0, 90.0))
def test_direction_sentence_gives_both_angles(single, double):
    text = direction_sentence(single, double)
    assert f"moving {single:.0f}° below" in text and f"double pendulum's {double:.0f}°" in text


@given(st.floats(0.3, 0.8), st.floats(-5e-5, 5e-5).filter(lambda e: e != 0.0))
def test_euler_digits_line_says_late_or_early_and_whose_digits(exact, error):
    printed = f"{printed_value(exact + error):.6g}"
    text = euler_digits_line(-3.0, printed, exact, error=error)
    assert text.startswith("* -3 rad/s: Euler is")
    assert f"{abs(error):.1e} s " + ("late" if error > 0 else "early") in text
    mine = printed_value(exact) == float(printed)
    assert text.endswith("digits are the model's.") == mine
    assert f"rounds to {exact:.6g} against the printed {printed}" in text
    assert text.endswith("Euler's, not the model's.") == (not mine)
    assert "no exact stopping time (ended)" in euler_digits_line(-3.0, printed, None, "ended")
    assert "not among" in euler_digits_line(-3.0, printed, exact, step_listed=False)
    assert "no stopping time (x)" in euler_digits_line(-3.0, printed, exact, run_message="x")


@given(st.lists(st.floats(-1e-4, 1e-4), max_size=3),
       st.dictionaries(st.sampled_from(["heun", "rk4"]),
                       st.tuples(st.lists(st.floats(-1e-5, 1e-5), max_size=3),
                                 st.integers(0, 3))))
def test_paper_step_lines_say_what_the_errors_say(single, double):
    text = paper_step_lines(single, {m: (e, a, 3) for m, (e, a) in double.items()})
    lines = text.splitlines()
    with_errors = {m: (e, a) for m, (e, a) in double.items() if e}
    assert len(lines) == bool(single) + len(with_errors) + 1
    if single:
        assert lines[0].startswith("* **Single pendulum")
        assert f"by up to {max(abs(e) for e in single):.1e} s" in lines[0]
    for m, (errs, agree) in with_errors.items():
        line = next(x for x in lines if f"Double pendulum, {m} at" in x)
        assert f"matches {agree} of the paper's 3 printed values" in line
        if min(errs) > 0:
            assert f"{min(errs):.1e} to {max(errs):.1e} s later" in line
        else:
            assert f"ranges from {min(errs):+.1e} to {max(errs):+.1e} s" in line
    assert lines[-1].startswith("* With these parameters") == (not single and not with_errors)


from granlib.chapters.prose import audit_line, no_sensitivity_line, withdraw_sentence  # noqa: E402


@given(st.dictionaries(st.sampled_from(["single", "double"]), st.text("abc ", min_size=1)))
def test_no_sensitivity_line_names_each_failed_model(failed):
    cases = {"single": {"dq0": -3.0}, "double": {"dq10": -5.0}}
    text = no_sensitivity_line(failed, cases)
    assert (text == "") == (not failed)
    for name, msg in failed.items():
        assert f"{name} pendulum {cases[name]}: {msg}" in text


@given(st.floats(0.01, 0.5), st.floats(0.0, 0.05), st.floats(0.1, 1.0), st.floats(0.0, 0.1),
       st.floats(0.0, 1e-4))
def test_withdraw_sentence_gives_the_move_its_share_and_the_gap(spread, move, t0, swing, gap):
    text = withdraw_sentence(spread, "λ", move, t0, swing, gap)
    assert f"A {spread:.0%} change" in text and "(λ)" in text
    assert f"by up to {1e3 * move:.1f} ms ({100 * move / t0:.1f} % of {t0:.4f} s)" in text
    assert f"spans {1e3 * swing:.1f} ms" in text and f"at most {1e6 * gap:.0f} µs" in text


@given(st.lists(st.tuples(st.sampled_from(["single", "double"]), st.floats(-6.0, -0.1),
                          st.sampled_from(["no stop by t_max", "unstable"])), max_size=4))
def test_audit_line_lists_the_runs_not_audited(not_audited):
    text = audit_line(not_audited)
    if not not_audited:
        assert text.startswith("Every case")
    for name, c, outcome in not_audited:
        assert f"{name} {c}: {outcome}" in text
    assert text.count(";") == max(len(not_audited) - 1, 0)


from granlib.chapters.prose import curve_ends, regimes_sentence  # noqa: E402


@given(st.lists(st.sampled_from(["-3 rad/s (unstable)", "-1 rad/s (no stop by t_max)"]),
                max_size=3), st.sampled_from(["", ", where $\\dot q = 0$"]))
def test_curve_ends_names_every_run_that_did_not_stop(ended, where):
    text = curve_ends(ended, where)
    assert text.startswith("Every curve" if not ended else "A curve")
    assert f"at the stopping time{where}" in text
    for e in ended:
        assert e in text


@given(st.integers(1, 4), st.lists(st.floats(0.0, 1.0), max_size=4))
def test_regimes_sentence_gives_each_share_in_order(sequences, sliding):
    text = regimes_sentence(sequences, sliding)
    assert text.startswith("Every case follows the same" if sequences == 1
                           else "The cases follow different")
    assert ", ".join(f"{100 * f:.0f} %" for f in sliding) + " of each run" in text


from granlib.chapters.prose import animation_caption  # noqa: E402


@given(st.one_of(st.none(), st.floats(0.01, 2.0)), st.floats(0.01, 5.0),
       st.one_of(st.none(), st.just("0.430259")))
def test_animation_caption_labels_every_time(stop, t_end, printed):
    text = animation_caption("Single", stop, "stopped (rest)", t_end, printed)
    if stop is None:
        assert "no stopping time (stopped (rest))" in text and f"t = {t_end:.4f} s." in text
        assert "paper prints" not in text
    else:
        assert f"exact stopping time {stop:.6f} s, stopped (rest)" in text
        assert ("the paper prints 0.430259 s" in text) == (printed is not None)
