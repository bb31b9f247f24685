"""The figures of the study chapters: longer chains, uncertainty, sweeps and the rest of the
chain.

Each ``*_figure`` function takes a chapter's results (runs, summaries, studies) and returns a
matplotlib figure, which the chapter glues and closes; none of them runs a model.  The
chapter on the two resistance laws has its own module, :mod:`granlib.chapters.law_figures`.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..models.chain import kinematics
from ..studies import chain_study as cs
from ..studies.energy import TERMS
from .plotting import style
from .sketch import sketch_chain
from .tables import CHAIN_FAMILY_NAMES, TERM_LABELS, UQ_RATE, impact_label

__all__ = ["TERM_COLORS", "chain_shapes_figure", "chain_depth_figure", "chain_times_figure",
           "chain_held_figure", "chain_energy_figure", "chain_energy_speed_figure",
           "uq_distribution_figure", "uq_sobol_figure", "uq_convergence_figure", "PALETTE",
           "sweep_single_figure", "sweep_double_figure", "angle_until_rest",
           "rest_single_figure", "rest_double_figure", "METHOD_LINES", "convergence_figure",
           "tornado_figure", "energy_audit_figure", "conclusion_figure", "phases_figure"]

#: One colour per resistance term (:data:`granlib.studies.energy.TERMS`): blue for the static
#: terms, red for the drag, the vertical one lighter.
TERM_COLORS = {"static_h": "#1f77b4", "static_v": "#9ecae1", "drag_h": "#d62728",
               "drag_v": "#fcae91"}


# --------------------------------------------------------------------------- the chains chapter

def chain_shapes_figure(n_links, total_mass: float, total_length: float, q0_deg):
    """The chains at impact, one panel per cut (:data:`granlib.studies.chain_study.FAMILIES`),
    one colour per number of links of ``n_links``; the chain's mass (kg), length (m) and impact
    angles (deg) as :func:`granlib.studies.chain_study.study_chain` takes them."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), layout="constrained", sharey=True)
    colors = plt.cm.viridis(np.linspace(0, 0.9, len(n_links)))
    for ax, family in zip(axes, cs.FAMILIES, strict=True):
        drawn = 0
        for color, n in zip(colors, n_links, strict=True):
            if family == "split_upper" and n < 2:
                continue
            chain, q0 = cs.study_chain(family, n, total_mass, total_length, q0_deg)
            _, pts = sketch_chain(q0, q0, chain, ax=ax, color=color, label=f"n = {n}",
                                  bed=not drawn)
            pts_depth = pts["surface"]
            drawn += 1
        ax.set_aspect("equal")
        ax.set_title(CHAIN_FAMILY_NAMES[family])
        ax.set_xlabel("x [m]")
        ax.legend(loc="upper right", fontsize=10)
    axes[0].set_ylabel("z [m] (downward)")
    axes[0].set_ylim(pts_depth + 0.06, -0.04)  # z downward
    return fig


def chain_depth_figure(results, n_links, speeds):
    """The equal links' deepest tip (left) and end of run (right) against the number of
    links, one line per tip speed (m/s) of ``speeds``."""
    equal = {(r["n"], r["tip_speed"]): r for r in results if r["family"] == "equal"}
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
    for v in speeds:
        rs = [equal[n, v] for n in n_links]
        axes[0].plot(n_links, [1e3 * r["z_tip_max"] for r in rs], "o-", label=f"{v:g} m/s")
        axes[1].plot(n_links, [r["end_time"] for r in rs], "o-", label=f"{v:g} m/s")
    axes[0].set_ylabel("deepest tip $z_T$ [mm]")
    axes[1].set_ylabel("end of the run [s]")
    for ax in axes:
        ax.set_xlabel("number of links n")
        ax.set_xticks(n_links)
    axes[1].legend(title="tip speed", fontsize=10)
    return fig


def chain_times_figure(results, n_links):
    """The split upper link's stopping time (left) and the time its tip is first held (right)
    against the tip speed, one line per number of links (two or more) of ``n_links``."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), layout="constrained", sharey=True)
    for n in n_links:
        if n < 2:
            continue
        for ax, key in zip(axes, ("stopping_time", "tip_rest_time"), strict=True):
            v, t = cs.by_speed(results, "split_upper", n, key)
            if v:
                ax.plot(v, t, "o-", label=f"n = {n}")
    axes[0].set_title("paper's criterion met")
    axes[1].set_title("tip first held by the sand")
    axes[0].set_ylabel("time after impact [s]")
    for ax in axes:
        ax.set_xlabel("tip speed at impact [m/s]")
        ax.legend(fontsize=10)
    return fig


def chain_held_figure(run, audit, chain, q0_deg, threshold: float = 2e-3):
    """One chain's run, stacked against time: the speed of E, the largest angular velocity
    (with the paper's ``threshold``, rad/s) and the kinetic energy, the regimes where the tip
    is held shaded.

    ``run`` is :func:`granlib.models.chain.simulate_chain`'s result, ``audit`` its
    :func:`granlib.studies.energy.audit_chain`, ``chain`` and ``q0_deg`` (deg) its chain and
    impact angles.
    """
    n = chain.n
    packed = chain.pack(np.radians(q0_deg))
    y = run.sol(audit.t)
    speed_e = [np.hypot(*kinematics(np.ascontiguousarray(s), packed)[1:]) for s in y.T]
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), layout="constrained", sharex=True)
    axes[0].plot(audit.t, speed_e, color="k")
    axes[0].set_ylabel("$|V_E|$ [m/s]")
    axes[1].semilogy(audit.t, np.abs(y[n:]).max(axis=0), color="k")
    axes[1].axhline(threshold, color="#b03a2e", ls="--", lw=1, label="paper's threshold")
    axes[1].set_ylabel(r"max $|\dot q_i|$ [rad/s]")
    axes[1].legend(fontsize=10, loc="lower left")
    axes[2].plot(audit.t, audit.kinetic, color="k")
    axes[2].set_ylabel("kinetic energy [J]")
    axes[2].set_xlabel("time after impact [s]")
    for ax in axes:
        for ph in run.phases:
            if ph.regime == "stick":
                ax.axvspan(ph.start, ph.end, color="#e8d7b0", lw=0)
    return fig


def chain_energy_figure(bars):
    """The work each resistance term took, stacked, against the number of links, one panel
    per cut; ``bars`` is :func:`granlib.chapters.tables.chain_energy_bars`'s."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), layout="constrained", sharey=True)
    for ax, family in zip(axes, cs.FAMILIES, strict=True):
        ns = [n for n, _ in bars[family]]
        bottom = np.zeros(len(ns))
        for k in TERMS:
            w = np.array([-r["work"][k] for _, r in bars[family]])
            ax.bar(ns, w, bottom=bottom, color=TERM_COLORS[k], label=TERM_LABELS[k])
            bottom += w
        ax.set_title(CHAIN_FAMILY_NAMES[family])
        ax.set_xlabel("number of links n")
        ax.set_xticks(ns)
    axes[0].set_ylabel("work taken by the bed [J]")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=2,
               fontsize=10)
    return fig


def chain_energy_speed_figure(results, n_links):
    """The work the bed took (top) and the two drag terms' share of it (bottom) against the
    tip speed, one panel per cut, one line per number of links of ``n_links``."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), layout="constrained", sharex=True)
    for col, family in enumerate(cs.FAMILIES):
        for n in n_links:
            rs = [r for r in results if r["family"] == family and r["n"] == n and r["work"]]
            if not rs:
                continue
            v = [r["tip_speed"] for r in rs]
            total = [-sum(r["work"].values()) for r in rs]
            drag = [100 * (r["work"]["drag_h"] + r["work"]["drag_v"]) / -t
                    for r, t in zip(rs, total, strict=True)]
            axes[0, col].plot(v, total, "o-", label=f"n = {n}")
            axes[1, col].plot(v, drag, "o-", label=f"n = {n}")
        axes[0, col].set_title(CHAIN_FAMILY_NAMES[family])
        axes[1, col].set_xlabel("tip speed at impact [m/s]")
        axes[0, col].legend(fontsize=9)
    axes[0, 0].set_ylabel("work taken by the bed [J]")
    axes[1, 0].set_ylabel("share of the two drag terms [%]")
    return fig


# ---------------------------------------------------------------------- the uncertainty chapter

def uq_distribution_figure(studies, printed):
    """Violins of each impact's stopping times over the draws, one panel per model, with the
    paper's printed values; a tick says what share of the draws passes through the bed.

    ``studies`` maps a model to its :func:`granlib.studies.uncertainty.run_study` result,
    ``printed`` a model to ``{rate: printed stopping time}``.
    """
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.2))
    for ax, (kind, study) in zip(axes, studies.items(), strict=True):
        data, ticks = [], []
        for c, case in enumerate(study.cases):
            t = study.monte_carlo(c)
            data.append(t[~np.isnan(t)])
            missing = study.missing(c)
            ticks.append(impact_label(kind, case) + (f"\n{missing:.0%} pass" if missing else ""))
        parts = ax.violinplot(data, showmedians=True)
        for body in parts["bodies"]:
            body.set_facecolor("#0072B2")
            body.set_alpha(0.5)
        paper = [printed[kind][case[UQ_RATE[kind]]] for case in study.cases]
        ax.plot(range(1, len(paper) + 1), paper, "o", color="#D55E00", label="paper")
        ax.set_xticks(range(1, len(ticks) + 1), ticks)
        ax.set_xlabel("impact angular velocity")
        ax.set_ylabel("stopping time [s]")
        ax.set_title(f"{kind} pendulum")
        ax.legend(frameon=False, loc="upper left")
    fig.tight_layout()
    return fig


def uq_sobol_figure(indices, titles, names):
    """Each model's first-order and total Sobol indices with their intervals, one panel per
    model of ``indices`` (a model to its indices), titled by ``titles`` (a model to its
    title); ``names`` maps a coefficient to its label."""
    fig, axes = plt.subplots(1, len(indices), figsize=(4.8 * len(indices) + 0.6, 4.4),
                             squeeze=False)
    for ax, (kind, idx) in zip(axes[0], indices.items(), strict=True):
        y = np.arange(len(idx))
        ax.barh(y - 0.2, [i.S1 for i in idx], 0.4, xerr=[i.S1_conf for i in idx],
                color="#0072B2", label="$S_1$ (first order)", capsize=2)
        ax.barh(y + 0.2, [i.ST for i in idx], 0.4, xerr=[i.ST_conf for i in idx],
                color="#D55E00", label="$S_T$ (total)", capsize=2)
        ax.set_yticks(y, [names[i.name] for i in idx])
        ax.invert_yaxis()
        ax.axvline(0, color="k", lw=0.8)
        ax.set_xlabel("Sobol index")
        ax.set_title(titles[kind])
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, frameon=False, loc="lower center", ncol=2)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return fig


def uq_convergence_figure(studies, indices, chosen, sizes, titles, names, seed: int = 0):
    """The total indices of each model's three most influential coefficients computed from the
    first m base samples, for m in ``sizes``, with their intervals.

    Parameters
    ----------
    studies, indices : mapping
        A model to its study and to its indices from the whole sample.
    chosen : mapping
        A model to the case its indices are of.
    sizes : sequence of int
        The numbers of base samples.
    titles, names : mapping
        A model to its panel's title; a coefficient to its label.
    seed : int
        The seed of the indices' bootstrap.
    """
    fig, axes = plt.subplots(1, len(indices), figsize=(4.8 * len(indices) + 0.6, 4.0),
                             squeeze=False)
    for ax, (kind, idx) in zip(axes[0], indices.items(), strict=True):
        top = sorted(idx, key=lambda i: -i.ST)[:3]
        series = {i.name: [] for i in top}
        for m in sizes:
            at = {i.name: i for i in studies[kind].sobol(chosen[kind], n_base=m, seed=seed)}
            for name in series:
                series[name].append(at[name])
        for j, (name, values) in enumerate(series.items()):
            st = np.array([v.ST for v in values])
            conf = np.array([v.ST_conf for v in values])
            color = ("#D55E00", "#0072B2", "#009E73")[j]
            ax.plot(sizes, st, "o-", color=color, label=f"$S_T$ {names[name]}")
            ax.fill_between(sizes, st - conf, st + conf, color=color, alpha=0.2)
        ax.set_xscale("log", base=2)
        ax.set_xlabel("base samples m")
        ax.set_ylabel("total index")
        ax.set_title(titles[kind])
        ax.legend(frameon=False)
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------------- the sweeps chapter

#: The sweeps' colours, one per curve in turn (colour-blind safe).
PALETTE = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"]


def sweep_single_figure(angles, stops, exits):
    """The single pendulum's exact stopping time against the impact speed, one curve per
    impact angle, a dotted line where the grid first shows the rod leaving the bed.

    Parameters
    ----------
    angles : sequence of float
        The impact angles (deg).
    stops : mapping
        An angle to its stopped runs, ``[(rate, summary), ...]`` (rad/s, the run's summary
        with its ``stopping_time``), the fastest impact first.
    exits : mapping
        An angle to the speed (rad/s, positive) of its dotted line, or None for none.
    """
    lines = ["-", "--", "-.", (0, (1, 1))]
    fig, ax = plt.subplots(figsize=(9, 4.8))
    for i, q0 in enumerate(angles):
        colour, ls = PALETTE[i % len(PALETTE)], lines[i % len(lines)]
        pts = stops[q0]
        if pts:
            ax.plot([-r for r, _ in pts], [s["stopping_time"] for _, s in pts], lw=1.8,
                    color=colour, ls=ls, label=f"q0 = {q0:g}°")
        if exits.get(q0) is not None:
            ax.axvline(exits[q0], color=colour, lw=1.0, ls=":")
    ax.set_xlabel(r"impact speed $-\dot q_0$ [rad/s]")
    ax.set_ylabel("stopping time, exact [s]")
    ax.grid(True, alpha=0.4)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(frameon=False, title="impact angle from the vertical")
    fig.tight_layout()
    return fig


def _label_spots(contours, r1, r2, avoid):
    """Where to label each contour: its point farthest from the points ``avoid`` (both rates
    equal), clear of the frame's edges where a label would be cut."""
    spots = []
    margin1, margin2 = 0.06 * (r1[-1] - r1[0]), 0.06 * (r2[-1] - r2[0])
    for segs in contours.allsegs:
        if not any(len(s) for s in segs):
            continue
        pts = np.concatenate([s for s in segs if len(s)])
        inner = ((pts[:, 0] > r1[0] + margin1) & (pts[:, 0] < r1[-1] - margin1)
                 & (pts[:, 1] > r2[0] + margin2) & (pts[:, 1] < r2[-1] - margin2))
        if inner.any():
            pts = pts[inner]
        d = np.min(np.hypot(pts[:, :1] - avoid[None, :], pts[:, 1:] - avoid[None, :]), axis=1)
        spots.append(tuple(pts[int(np.argmax(d))]))
    return spots


def sweep_double_figure(r1, r2, times, paper_cases):
    """The double pendulum's exact stopping time over the grid of impact rates, with labelled
    contours and the paper's cases (equal rates) starred.

    Parameters
    ----------
    r1, r2 : sequence of float
        The grid's rates of the upper and of the lower link (rad/s), ascending.
    times : numpy.ndarray
        ``times[j, i]``: the stopping time at ``(r1[i], r2[j])`` (s), NaN where there is none.
    paper_cases : sequence of float
        The paper's rates (rad/s), both links alike.
    """
    fig, ax = plt.subplots(figsize=(7.5, 6.2))
    ax.set_facecolor("0.8")
    if np.isfinite(times).any():
        mesh = ax.pcolormesh(r1, r2, times, shading="nearest", cmap="viridis")
        fig.colorbar(mesh, ax=ax, label="stopping time, exact [s]")
        if np.isfinite(times).sum() >= 4 and len(r1) > 1 and len(r2) > 1:
            contours = ax.contour(r1, r2, times, colors="w", linewidths=0.8)
            # each label where it is farthest from the paper's points, so none covers them
            spots = _label_spots(contours, r1, r2, np.array(paper_cases))
            if spots:
                ax.clabel(contours, fontsize=10, fmt="%.2f", manual=spots)
    ax.plot(paper_cases, paper_cases, "*", color="#D55E00", mec="k", ms=15, ls="none",
            label="the paper's cases")
    ax.legend(frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.12))
    ax.set_xlabel(r"$\dot q_{10}$ [rad/s]")
    ax.set_ylabel(r"$\dot q_{20}$ [rad/s]")
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------- the rest chapter

def angle_until_rest(result, t_end: float, component: int, n: int = 2000):
    """The angle (deg) of ``component`` on [0, ``t_end``]: the solution up to the end of the
    run, held constant afterwards when the run ended at rest (NaN when it ended otherwise).

    ``result`` is a run continued to rest (``until_rest``,
    :class:`~granlib.solvers.integrators.SimulationResult`); returns ``(t, q)``, n samples.
    """
    end = result.extras.get("rest_time") or result.t[-1]
    t = np.linspace(0.0, t_end, n)
    inside = t <= end
    q = np.empty_like(t)
    q[inside] = np.degrees(result.sol(t[inside])[component])
    q[~inside] = np.degrees(result.y[component, -1]) if result.extras.get("rest_time") \
        else np.nan
    return t, q


def _rest_end(runs) -> float:
    return 1.1 * max((r.extras.get("rest_time") or r.t[-1]) for r in runs)


def rest_single_figure(rates, runs):
    """The single pendulum's angle against time for each impact rate (rad/s) of ``rates``,
    continued to rest: a circle at the paper's stopping time, a square where it is at rest."""
    fig, ax = plt.subplots(figsize=(9, 4.2))
    t_end = _rest_end(runs)
    for i, (v, r) in enumerate(zip(rates, runs, strict=True)):
        t, q = angle_until_rest(r, t_end, 0)
        ax.plot(t, q, lw=1.6, label=rf"$\dot q_0 = {v:g}$ rad/s", **style(i))
        if r.stopping_time is not None:
            ax.plot([r.stopping_time], [np.degrees(r.sol(r.stopping_time)[0, 0])], "o",
                    mfc="white", ms=7, color=style(i)["color"])
        if r.extras.get("rest_time") is not None:
            ax.plot([r.extras["rest_time"]], [r.extras["rest_q_deg"]], "s", ms=7,
                    color=style(i)["color"])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("q [°]")
    ax.grid(True, alpha=0.5)
    ax.legend(frameon=False)
    fig.tight_layout()
    return fig


def rest_double_figure(cases, runs):
    """The double pendulum's two angles against time for each impact case (both rates, rad/s)
    of ``cases``, continued to rest: a dotted line at the paper's stopping time, a square
    where it is at rest."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    t_end = _rest_end(runs)
    for i, ((a, b), r) in enumerate(zip(cases, runs, strict=True)):
        for k, ax in enumerate(axes):
            t, q = angle_until_rest(r, t_end, k, 3000)
            ax.plot(t, q, lw=1.6, label=rf"({a:g}, {b:g}) rad/s", **style(i))
            if r.stopping_time is not None:
                ax.axvline(r.stopping_time, color=style(i)["color"], lw=0.8, ls=":")
            if r.extras.get("rest_time") is not None:
                ax.plot([r.extras["rest_time"]], [q[np.searchsorted(t, r.extras["rest_time"])]],
                        "s", ms=7, color=style(i)["color"])
    for k, ax in enumerate(axes):
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"$q_{k + 1}$ [°]")
        ax.grid(True, alpha=0.5)
    axes[0].legend(frameon=False)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------- the convergence chapter

#: The line style of each fixed-step method of the double pendulum (another method: dotted).
METHOD_LINES = {"heun": "-", "rk4": "--"}


def convergence_figure(single_errors, single_steps, double_errors, double_steps, double_cases,
                       double_methods, half_digit: float):
    """The error of the stopping time against the step, log-log: the single pendulum's
    explicit Euler (left), the double pendulum's methods (right), with a slope-1 guide and
    half a printed digit (dotted).

    Parameters
    ----------
    single_errors : mapping
        A single-pendulum impact rate to its errors (s, None where none), one per step of
        ``single_steps``.
    double_errors : mapping
        ``(method, rate)`` to the errors at each of ``double_steps``.
    double_cases, double_methods : sequence
        The double pendulum's impact rates and methods, in the legend's order.
    half_digit : float
        Half a unit of the paper's last printed digit (s).
    """
    fig, axes = plt.subplots(1, 2, figsize=(10, 6.2))
    for i, (v, e) in enumerate(single_errors.items()):
        pts = [(h, abs(x)) for h, x in zip(single_steps, e, strict=True) if x]
        if pts:
            axes[0].loglog(*zip(*pts, strict=True), marker="o", label=rf"$\dot q_0 = {v:g}$",
                           **style(i))
    for i, v in enumerate(double_cases):
        for m in double_methods:
            pts = [(h, abs(x)) for h, x in zip(double_steps, double_errors[m, v], strict=True)
                   if x]
            if pts:
                axes[1].loglog(*zip(*pts, strict=True), marker="o" if m == "heun" else "s",
                               mfc="none",
                               color=style(i)["color"], ls=METHOD_LINES.get(m, ":"),
                               label=f"{v:g}, {m}")
    for ax, steps in ((axes[0], single_steps), (axes[1], double_steps)):
        h = np.array(steps)
        ax.loglog(h, 5e-7 * h / h[-1], color="0.6", lw=0.8, label="slope 1")
        ax.axhline(half_digit, color="0.3", lw=0.8, ls=":")
        ax.set_xlabel("step h [s]")
        ax.grid(True, which="both", alpha=0.4)
    axes[0].set_ylabel("|fixed step − exact| [s]")
    axes[0].set_title("single pendulum, explicit Euler")
    axes[1].set_title("double pendulum, Sign[] at every stage")
    axes[0].legend(frameon=False, title="impact (rad/s)", loc="upper center",
                   bbox_to_anchor=(0.5, -0.2), ncols=2)
    axes[1].legend(frameon=False, title="impact (rad/s), method", loc="upper center",
                   bbox_to_anchor=(0.5, -0.2), ncols=2)
    fig.tight_layout()
    return fig


# ------------------------------------------------- the sensitivity, energy and conclusion chapters

def tornado_figure(results, names, spread: float):
    """One panel per model: each coefficient's change of the stopping time (ms) at
    ``-spread`` (blue) and ``+spread`` (orange), the most influential on top.

    ``results`` maps a model to its :func:`granlib.studies.sensitivity.coefficient_sensitivity`
    result (at least one model); ``names`` a coefficient to its name as the paper writes it.
    """
    fig, axes = plt.subplots(1, len(results), figsize=(4.6 * len(results) + 0.8, 4.6),
                             squeeze=False)
    for ax, (name, sens) in zip(axes[0], results.items(), strict=True):
        t0 = sens[0].t_nominal
        shown = [s for s in sens if s.t_low is not None or s.t_high is not None][::-1]
        labels = [names[s.name] for s in shown]
        lows = [0.0 if s.t_low is None else (s.t_low - t0) * 1e3 for s in shown]
        highs = [0.0 if s.t_high is None else (s.t_high - t0) * 1e3 for s in shown]
        ax.barh(labels, lows, color="#0072B2", label=f"−{spread:.0%}")
        ax.barh(labels, highs, color="#D55E00", label=f"+{spread:.0%}")
        ax.axvline(0, color="k", lw=0.8)
        ax.set_xlabel("change of stopping time [ms]")
        ax.set_title(f"{name} pendulum, t = {t0:.4f} s")
        ax.legend(frameon=False)
    fig.tight_layout()
    return fig


def energy_audit_figure(audited):
    """The energy audit of the fastest and the slowest audited case of each model: kinetic
    energy, the change of mechanical energy and the work of each resistance term against time.

    ``audited`` maps ``"single"`` and ``"double"`` to their ``(case, audit)`` pairs, the
    fastest first; with none, a figure that says so.
    """
    panels = [(name, c, a) for name, runs in audited.items()
              for c, a in (runs[:1] + runs[-1:] if len(runs) > 1 else runs)]
    if not panels:
        fig = plt.figure(figsize=(6, 1))
        fig.text(0.5, 0.5, "no case met the stopping criterion", ha="center")
        return fig
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5), squeeze=False)
    for ax in axes.flat:
        ax.set_visible(False)
    for name, col in (("single", 0), ("double", 1)):
        for row, (_, c, a) in enumerate(p for p in panels if p[0] == name):
            ax = axes[row, col]
            ax.set_visible(True)
            ax.plot(a.t, a.kinetic, color="k", lw=1.4, label="kinetic")
            ax.plot(a.t, a.mechanical - a.mechanical[0], color="0.5", ls="--", lw=1.2,
                    label="mechanical − initial")
            for k in TERMS:
                ax.plot(a.t, a.work[k], color=TERM_COLORS[k], lw=1.4, label=TERM_LABELS[k])
            ax.set_title(f"{name}, impact {c} rad/s")
            ax.set_ylabel("energy, work [J]")
            ax.set_xlabel("time [s]")
            ax.grid(True, alpha=0.4)
    handles, labels = next(ax for ax in axes.flat if ax.get_visible()).get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncols=3, frameon=False)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return fig


def conclusion_figure(far_rates, far_times, q0_far: float, diag_rates, diag_stop, diag_rest):
    """Left: the single pendulum's stopping time against the impact speed at a far-from-vertical
    angle, its shortest marked; right: the double pendulum's stopping and rest times along the
    diagonal dq10 = dq20.

    Parameters
    ----------
    far_rates, far_times : array
        The rates (rad/s) and stopping times (s, NaN where none) at ``q0_far`` (deg).
    diag_rates : array
        The double pendulum's rates (rad/s).
    diag_stop, diag_rest : sequence of float or None
        Its stopping and rest times (s).
    """
    i_min = int(np.nanargmin(far_times))
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.6))
    axes[0].plot(-far_rates, far_times, color="#009E73", lw=1.8, label="paper's stop")
    axes[0].plot([-far_rates[i_min]], [far_times[i_min]], "o", color="k", ms=7,
                 label="shortest")
    axes[0].set_xlabel(r"impact speed $-\dot q_0$ [rad/s]")
    axes[0].set_ylabel("exact time [s]")
    axes[0].set_title(f"single pendulum, q0 = {q0_far:g}°")
    axes[1].plot(-diag_rates, diag_stop, "o-", color=style(0)["color"], label="paper's stop")
    axes[1].plot(-diag_rates, [np.nan if t is None else t for t in diag_rest], "s--",
                 color=style(1)["color"], label="true rest")
    axes[1].set_xlabel(r"impact speed $-\dot q_{10} = -\dot q_{20}$ [rad/s]")
    axes[1].set_title("double pendulum, (75°, 45°)")
    for ax in axes:
        ax.grid(True, alpha=0.4)
        ax.legend(frameon=False)
    fig.tight_layout()
    return fig


# -------------------------------------------------------------------------- the model chapters

def phases_figure(labels, durations, method: str):
    """Where the stopping time goes: one stacked bar per impact, the time spent plunging
    (dark) under the time spent withdrawing (light).

    ``labels`` name the impacts; ``durations`` are their ``(plunging, withdrawing)`` times (s,
    :func:`granlib.chapters.tables.phase_durations`); ``method`` the runs' method, for the
    title.  With no impact, the figure says that no case reached the stopping time.
    """
    plunging = [d[0] for d in durations]
    withdrawing = [d[1] for d in durations]
    fig, ax = plt.subplots(figsize=(6.4, 3.6), layout="constrained")
    ax.bar(labels, plunging, color="0.45", label="plunging ($V_{Ez} > 0$)")
    ax.bar(labels, withdrawing, bottom=plunging, color="0.8",
           label="withdrawing ($V_{Ez} < 0$)")
    if not labels:
        ax.text(0.5, 0.5, "no case reached the stopping time", ha="center",
                transform=ax.transAxes)
    ax.set_xlabel(r"impact angular velocity $\dot q_0$ [rad/s]")
    ax.set_ylabel("duration [s]")
    # the legend above the axes: inside, it covers a bar whatever the corner
    fig.legend(frameon=False, loc="outside upper center", ncols=2)
    ax.set_title(f"Where the stopping time goes ({method} method)")
    return fig
