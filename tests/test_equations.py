"""granlib.chapters.equations: the model chapters' displays of derived expressions."""

import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from granlib.chapters.equations import (
    LINE_BUDGET,
    equation_lines,
    short_tex,
    tex_lines,
    visible_width,
)
from granlib.chapters.plotting import run_summary
from granlib.models.double import simulate_double
from granlib.models.single import simulate_single
from granlib.symbolic.derivation import derive_double, derive_single

x, y, z = sp.symbols("x y z")


def test_visible_width_counts_what_a_reader_sees():
    assert visible_width("x + y") == 3
    assert visible_width(r"\frac{a b}{c}") == 2  # the longer part of a fraction
    assert visible_width(r"\sin{\left(q \right)}") == 6  # sin, the parentheses and q
    assert visible_width(r"\dot{q}_{1}^{2}") == 4  # a command is one character


def test_a_short_expression_is_one_display_of_one_line():
    assert tex_lines(x + y) == [sp.latex(x + y)]
    assert equation_lines("f", x + y) == [f"f = {sp.latex(x + y)}"]


@settings(max_examples=60)
@given(st.lists(st.tuples(st.integers(-9, 9).filter(bool), st.integers(0, 4),
                          st.integers(0, 4), st.integers(0, 4)), min_size=1, max_size=12),
       st.integers(8, 60))
def test_a_long_sum_is_broken_between_its_terms_and_loses_none(terms, budget):
    expr = sp.Add(*[c * x**i * y**j * z**k for c, i, j, k in terms])
    lines = tex_lines(expr, budget)
    if len(lines) == 1:
        return
    # each line after the first starts with its sign; a line over the budget is one term
    assert all(line[:2] in ("+ ", "- ") for line in lines[1:])
    for line in lines:
        body = line[2:] if line[:2] in ("+ ", "- ") else line
        assert visible_width(line) <= budget or len(sp.Add.make_args(
            sp.parse_expr(_plain(body)))) == 1
    # the terms, read back in order, are the expanded expression's
    joined = " ".join(lines)
    assert sp.simplify(sp.parse_expr(_plain(joined)) - sp.expand(expr)) == 0


def _plain(tex):
    """The LaTeX of a polynomial in x, y, z back to Python syntax."""
    import re

    text = re.sub(r"\^\{(\d+)\}", r"**\1", tex)
    text = re.sub(r"\^(\d)", r"**\1", text)
    text = re.sub(r"(\d|[xyz])\s+(?=[xyz\d])", r"\1*", text)
    return text


def test_a_vector_too_wide_for_one_line_is_shown_by_components():
    d = derive_double()
    names = {d.q1: "q_1", d.q2: "q_2"}
    displays = equation_lines(r"\mathbf{V}_E", d.V_E, names)
    assert len(displays) == 3
    assert [t.split("&=")[0].split("=")[0].strip().removeprefix(r"\begin{aligned}")
            for t in displays] == [rf"(\mathbf{{V}}_E)_{a}" for a in "xyz"]
    for tex in displays:
        body = tex.removeprefix(r"\begin{aligned}").removesuffix(r"\end{aligned}")
        for line in body.split(r"\\"):
            assert visible_width(line.split("=", 1)[-1].replace(r"&\quad", "")) <= max(
                LINE_BUDGET, max(visible_width(sp.latex(a)) for a in sp.Add.make_args(
                    sp.expand(d.V_E[0])))) + 2


def test_short_tex_writes_the_coordinates_by_their_short_names():
    d = derive_single()
    tex = short_tex(d.V_E[0], {d.q: "q"})
    assert r"\dot{q}" in tex and "q{\\left(t \\right)}" not in tex


def test_run_summary_says_how_each_run_ended():
    stopped = simulate_single(30.0, -3.0)
    text = run_summary(stopped)
    assert text.startswith(f"stopped at {stopped.stopping_time:.6f} s")
    short = simulate_single(30.0, -3.0, t_max=1e-3)
    assert run_summary(short).startswith("no stop: ")
    exact = simulate_double(75.0, 45.0, -5.0, -5.0)
    assert exact.phases[-1].regime in run_summary(exact, with_regime=True)
    assert exact.phases[-1].regime not in run_summary(exact)


def test_a_matrix_is_never_expanded_as_if_it_were_a_sum():
    d = derive_single()
    (tex,) = equation_lines(r"\mathbf{r}_E", d.r_E, {d.q: "q"})
    assert tex == r"\mathbf{r}_E = " + short_tex(d.r_E, {d.q: "q"})  # factored, as simplified
