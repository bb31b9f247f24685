r"""Longer chains (issue 11): one chain of fixed length and mass cut into n links.

Two ways of cutting it are studied (:data:`FAMILIES`):

``"equal"``
    n equal links, each of mass M/n and length L/n.  The impact shape is a list of angles
    spread over the links by :func:`impact_shape`.
``"split_upper"``
    The paper's double pendulum with its upper link cut into n - 1 equal links: the striking
    link keeps the double pendulum's share of the mass and of the length
    (``m2 / (m1 + m2)``, ``L2 / (L1 + L2)`` of :class:`~granlib.params.DoublePendulum`) and the
    last listed angle; the links above share the rest and the other angles.  n = 2 with
    M = 2 kg, L = 0.8 m and angles (75, 45) degrees is the paper's double pendulum.

Every chain is struck as a rigid body turning about the pivot O (all rates equal, as the
paper's double pendulum with ``dq10 = dq20``), the rate chosen so that the tip moves at the
given speed: :math:`\dot q_i = -v / |OT|` (:func:`rigid_impact_rates`).

A case is run by :func:`run_case` and summarised as a plain dict (what the chapter's tables
and the tests read); :func:`run_cases` runs many on worker processes; :func:`study_cases`
lists the chapter's cases and :func:`check_combination` checks its parameters together, by
the library's own checks.  No physics is computed here: the runs are
:func:`granlib.models.chain.simulate_chain`'s, the energies
:func:`granlib.studies.energy.audit_chain`'s.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from ..models import chain as chain_mod
from ..models.chain import Chain, simulate_chain
from ..params import (
    PHYSICAL_RANGE,
    DoublePendulum,
    ParameterError,
    check_count,
)
from ..runtime.workers import map_in_order
from ..solvers import events
from ..symbolic.codegen import MAX_LINKS

__all__ = ["FAMILIES", "MAX_TIP_SPEED", "impact_shape", "study_chain", "joint_positions",
           "rigid_impact_rates", "force_along", "run_case", "run_cases",
           "check_combination", "outcome", "study_cases", "by_speed", "faster_sooner"]

#: The two ways of cutting the chain (see the module's docstring).
FAMILIES = ("equal", "split_upper")

#: Largest tip speed at impact accepted by the chapter (m/s).
MAX_TIP_SPEED = 20.0

#: How a run ended, in words (``status`` of :func:`granlib.models.chain.simulate_chain`).
OUTCOMES = {0: "stopped", 1: "moving at t_max", 2: "tip left the bed",
            3: "switch limit", 4: "step limit", 5: "step too coarse", 6: "solver failure",
            events.JOINT_IN_BED: "joint reached the bed"}


def outcome(status: int) -> str:
    """How a run with ``status`` ended, in words."""
    return OUTCOMES.get(int(status), f"status {status}")


def impact_shape(q0_deg, n: int) -> list:
    """Impact angles (deg) of n links spread from the listed angles ``q0_deg``.

    The listed angles are placed at equal intervals along the chain, the first at the pivot
    end, the last at the tip end; link i (1 ... n) takes the piecewise-linear interpolation at
    ``s_i = (i - 1) / (n - 1)`` (a single link: ``s = 1/2``).  With ``(75, 45)``: one link at
    60, two at 75 and 45, three at 75, 60 and 45 degrees.
    """
    q0 = np.asarray(q0_deg, dtype=float)
    n = check_count("n", n, 1, MAX_LINKS)
    s = np.array([0.5]) if n == 1 else np.linspace(0.0, 1.0, n)
    nodes = np.linspace(0.0, 1.0, q0.size) if q0.size > 1 else np.zeros(1)
    return [float(v) for v in (np.interp(s, nodes, q0) if q0.size > 1 else
                               np.full(n, q0[0]))]


def study_chain(family: str, n: int, total_mass: float = 2.0, total_length: float = 0.8,
                q0_deg=(75.0, 45.0)) -> tuple:
    """``(Chain, impact angles (deg))`` of the chain of ``family`` with ``n`` links."""
    if family not in FAMILIES:
        raise ParameterError(f"family must be one of {FAMILIES} (got {family!r})")
    n = check_count("n", n, 1 if family == "equal" else 2, MAX_LINKS)
    if family == "equal":
        return (Chain(m=(total_mass / n,) * n, L=(total_length / n,) * n),
                impact_shape(q0_deg, n))
    if len(q0_deg) < 2:
        raise ParameterError("q0_deg must hold at least two angles for the split upper link")
    paper = DoublePendulum()
    mass_share = paper.m2 / (paper.m1 + paper.m2)
    length_share = paper.L2 / (paper.L1 + paper.L2)
    k = n - 1
    m = (total_mass * (1.0 - mass_share) / k,) * k + (total_mass * mass_share,)
    L = (total_length * (1.0 - length_share) / k,) * k + (total_length * length_share,)
    return Chain(m=m, L=L), impact_shape(q0_deg[:-1], k) + [float(q0_deg[-1])]


def joint_positions(q, chain: Chain) -> np.ndarray:
    """Positions (x, z) (m, z down) of O and of the ends of links 1 ... n for angles ``q``
    (rad): array (n + 1, 2), or (k, n + 1, 2) for ``q`` of shape (n, k).

    Link i runs from joint i - 1 along (sin q_i, cos q_i), as in
    :func:`granlib.symbolic.derivation.derive_chain`.
    """
    q = np.asarray(q, dtype=float)
    L = np.asarray(chain.L)[:, None] if q.ndim == 2 else np.asarray(chain.L)
    steps = np.stack([L * np.sin(q), L * np.cos(q)], axis=-1)  # (n, [k,] 2)
    ends = np.cumsum(steps, axis=0)
    out = np.concatenate([np.zeros_like(ends[:1]), ends], axis=0)
    return np.moveaxis(out, 0, 1) if q.ndim == 2 else out


def rigid_impact_rates(chain: Chain, q0_deg, tip_speed: float) -> list:
    """Equal rates (rad/s) of every link that move the tip at ``tip_speed`` (m/s) into the
    bed: the chain turning as a rigid body about O, :math:`\\dot q = -v / |OT|`."""
    tip = joint_positions(np.radians(q0_deg), chain)[-1]
    rate = -float(tip_speed) / math.hypot(*tip)
    return [rate] * chain.n


def force_along(result, q0_deg, chain: Chain, t) -> np.ndarray:
    """The resistance at E (N), array (2, k), along an ``events`` result at times ``t``: the
    sign law of each regime, the equivalent control of a held component included (zero
    outside the bed)."""
    t = np.asarray(t, dtype=float)
    y = result.sol(t)
    F = np.zeros((2, t.size))
    if chain.n == 1:
        from ..models.single import resistance_along
        from ..params import SinglePendulum

        model = SinglePendulum(m=chain.m[0], L=chain.L[0], d_c=chain.d_c, rho=chain.rho,
                               g=chain.g, coefficients=chain.coefficients,
                               resistance=chain.resistance)
        return np.nan_to_num(np.asarray(resistance_along(result, q0_deg[0], model, t)[1]))
    p = chain.pack(np.radians(q0_deg))
    lay = events.layout(chain.n)
    for ph in result.phases:
        for i in np.flatnonzero((t >= ph.start) & (t <= ph.end)):
            r = chain_mod.regime_terms(np.ascontiguousarray(y[:, i]), p, ph.sgn_x, ph.sgn_z)
            F[:, i] = r[lay.force:lay.force + 2]
    return F


def _held_from(phases):
    """Start (s) of the last ``"stick"`` regime if it lasts to the end of the run, else None."""
    if phases and phases[-1].regime == "stick":
        return float(phases[-1].start)
    return None


def run_case(case: dict) -> dict:
    """Run one case and summarise it.

    ``case`` holds ``family``, ``n``, ``tip_speed`` (m/s), ``total_mass`` (kg),
    ``total_length`` (m), ``q0_deg`` (the listed angles), ``method``, ``t_max`` (s).  The
    summary holds the case, the chain (``m``, ``L``, ``q0``, ``dq0``), the run's ``status``
    (and :func:`outcome`), ``end_time``, ``stopping_time``, ``z_tip_max`` (m), the stop's
    readings of :func:`granlib.models.chain.stop_summary` (``stop_kind``, ``tip_rest_time``,
    ``tip_held_to_end``, ``residual_energy``), ``first_hold_end`` (the end of the first hold,
    s), ``held_from`` (the start of a hold that lasts to the end), ``joint_in_bed``, and for
    an ``events`` run the energy audit (``work`` per term, ``impact_kinetic``,
    ``initial_energy``, ``final_energy``, ``balance_error``, J);
    ``runtime`` (s) is the wall time of the simulation.
    """
    from .energy import TERMS, audit_chain

    chain, q0 = study_chain(case["family"], case["n"], case["total_mass"],
                            case["total_length"], case["q0_deg"])
    dq0 = rigid_impact_rates(chain, q0, case["tip_speed"])
    start = time.perf_counter()
    r = simulate_chain(q0, dq0, chain, method=case["method"], t_max=case["t_max"])
    runtime = time.perf_counter() - start
    ex = r.extras
    out = dict(case, m=list(chain.m), L=list(chain.L), q0=q0, dq0=dq0, status=int(r.status),
               outcome=outcome(r.status), end_time=float(r.t[-1]),
               stopping_time=r.stopping_time, z_tip_max=float(ex["z_tip_max"]),
               stop_kind=ex.get("stop_kind"), joint_in_bed=ex.get("joint_in_bed"),
               tip_rest_time=None, tip_held_to_end=None, residual_energy=None,
               held_from=None, first_hold_end=None, work=None, impact_kinetic=None,
               initial_energy=None, final_energy=None, balance_error=None, runtime=runtime)
    if case["method"] != "events":
        return out
    if chain.n == 1:
        # the single pendulum: its one phase ends when the pendulum stops, held by the bed
        out.update(tip_rest_time=out["stopping_time"], tip_held_to_end=r.status == 0,
                   residual_energy=0.0 if r.status == 0 else None,
                   held_from=out["stopping_time"])
    else:
        sticks = [ph for ph in r.phases if ph.regime == "stick"]
        out.update(tip_rest_time=ex["tip_rest_time"], tip_held_to_end=ex["tip_held_to_end"],
                   residual_energy=ex["residual_energy"], held_from=_held_from(r.phases),
                   first_hold_end=float(sticks[0].end) if sticks else None)
    audit = audit_chain(r, q0, chain, n_per_phase=case.get("n_per_phase", 401))
    out.update(work={k: float(audit.work[k][-1]) for k in TERMS},
               impact_kinetic=float(audit.kinetic[0]), initial_energy=float(audit.mechanical[0]),
               final_energy=float(audit.mechanical[-1]),
               balance_error=audit.balance_error)
    return out


def _warm_up():
    """One short case through every path (regimes, a held tip, the audit), so that the forked
    workers inherit compiled kernels rather than each compiling its own."""
    run_case(dict(family="split_upper", n=4, tip_speed=4.0, total_mass=2.0,
                  total_length=0.8, q0_deg=(75.0, 45.0), method="events", t_max=0.5,
                  n_per_phase=5))


def run_cases(cases, jobs: int = 2) -> list:
    """:func:`run_case` on every case, on ``jobs`` worker processes (in order)."""
    cases = list(cases)
    jobs = check_count("jobs", jobs, 1, max(1, os.cpu_count() or 1))
    if jobs == 1 or len(cases) < 2:
        return [run_case(c) for c in cases]
    _warm_up()
    # forked workers (granlib.runtime.workers) inherit the parent's compiled kernels; the
    # costly cases (the longer chains held until t_max) go first so that the two workers
    # finish together
    order = sorted(range(len(cases)), key=lambda i: (-cases[i]["n"], cases[i]["family"]))
    done = map_in_order(run_case, [cases[i] for i in order], jobs)
    out = [None] * len(cases)
    for i, summary in zip(order, done, strict=True):
        out[i] = summary
    return out


# ---------------------------------------------------------------------------------------------
# the chapter's papermill parameters

def check_combination(values: dict) -> dict:
    """The checks of the longer-chains chapter's parameters that need several of them, on
    values already checked one by one (``granlib.chapters.chapter_params.validate("chains", ...)``
    checks each, then calls this): link counts once each
    (returned sorted), a mass and a length that every link of the longest chain can have, a
    method the one-link chain has, then every case of the chapter by the library itself
    (:func:`granlib.models.chain.check_arguments`), so that what the chapter accepts the library
    runs.
    """
    out = dict(values)
    n_links = list(values["n_links"])
    if len(set(n_links)) != len(n_links):
        raise ParameterError(f"n_links must not repeat a link count (got {n_links!r})")
    out["n_links"] = n_links = sorted(n_links)
    for name, key, unit in (("total_mass", "m", "kg"), ("total_length", "L", "m")):
        lower, upper = PHYSICAL_RANGE[key]
        # every link of every chain must be a valid link: n * lower <= total <= upper
        low, high = lower * max(n_links), upper
        if not low <= values[name] <= high:
            raise ParameterError(f"{name} must be in [{low:g}, {high:g}] {unit} for "
                                 f"{max(n_links)} links (got {values[name]!r})")
    if values["method"] not in chain_mod.ONE_LINK_METHODS and 1 in n_links:
        raise ParameterError(f"method must be one of {chain_mod.ONE_LINK_METHODS} when n_links "
                             f"holds 1 (the single pendulum's methods; got "
                             f"{values['method']!r})")
    for case in study_cases(out):
        chain, q0_n = study_chain(case["family"], case["n"], out["total_mass"],
                                  out["total_length"], out["q0_deg"])
        chain_mod.check_arguments(q0_n, rigid_impact_rates(chain, q0_n, case["tip_speed"]),
                                  chain, out["method"], 1e-6, out["t_max"], 2e-3)
    return out


def study_cases(params: dict) -> list:
    """The chapter's cases: both families, every n (the split upper link from n = 2) and
    every tip speed."""
    common = {k: params[k] for k in ("total_mass", "total_length", "q0_deg", "method",
                                     "t_max")}
    return [dict(common, family=f, n=n, tip_speed=v) for f in FAMILIES
            for n in params["n_links"] if f == "equal" or n >= 2
            for v in params["impact_velocities"]]


def by_speed(results, family: str, n: int, key: str) -> tuple:
    """``(speeds, values)``: the tip speeds (m/s, ascending) of the ``family``'s n-link runs
    among ``results`` and each run's ``key``, skipping runs where it is None."""
    rows = sorted((r["tip_speed"], r[key]) for r in results
                  if r["family"] == family and r["n"] == n and r[key] is not None)
    return [v for v, _ in rows], [x for _, x in rows]


def faster_sooner(results, family: str, n: int, key: str = "stopping_time"):
    """Whether ``key`` (a time) strictly decreases as the tip speed grows, over the runs that
    have one; None with fewer than two such runs."""
    _, values = by_speed(results, family, n, key)
    if len(values) < 2:
        return None
    return all(b < a for a, b in zip(values[:-1], values[1:], strict=True))
