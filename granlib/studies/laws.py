"""Point force or distributed resistance: the paper's pendulums under both laws.

The paper's law (:mod:`granlib.models.forces`) acts at one point E of the immersed part; the
distributed law (:mod:`granlib.models.rft`) spreads resistive force theory over it.  This module
runs the paper's two pendulums under each, for the chapter ``notebooks/laws.ipynb``:

* :func:`run_case` -- one impact under one law: the paper's point force solved exactly (the
  event-driven method of the single or double pendulum), or RFT on the chain's fixed-step
  RK4 for one or two links, calibrated by one of the two rules of
  :func:`granlib.models.rft.calibrate` or with a given scale factor;
* :func:`static_forces` -- the static force on a rod pushed slowly into the bed, against
  depth, under each law;
* :func:`moment_share` -- along a distributed-law run, the moment about E that the point-force
  assumption leaves out, as a share of the generalized force;
* :func:`run_cases` -- many impacts on forked worker processes; :func:`history` and
  :func:`impact_direction` -- the striking link's angle along a run, and the direction in
  which its tip enters the bed, for the chapter's figures.

The stopping criterion is each model's own: the paper's for the point law (the single
pendulum's first turning point after the withdrawal begins, the double pendulum's rates both
below 2e-3 rad/s), the chain's for RFT (every rate below 2e-3 rad/s at the end of a step, so
that its stopping time is known to one step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..models import rft
from ..models.chain import Chain, simulate_chain, state_info
from ..models.forces import immersed_volume, static_horizontal_bound, static_vertical_bound
from ..params import DoublePendulum, ParameterError, SinglePendulum

__all__ = ["COMPARED", "LAW_LABELS", "MODELS", "IMPACT_ANGLES", "LawRun", "pendulum_chain",
           "law_for", "run_case", "run_cases", "static_forces", "moment_share", "history",
           "impact_direction", "RFT_STEP"]

#: The laws compared: the paper's point force, and RFT under each calibration rule (not to be
#: confused with the engine's two laws, :data:`granlib.models.fixed_step.LAWS`: two of these
#: three are the engine's ``"rft"`` with different calibrations).
COMPARED = ("point",) + rft.CALIBRATIONS

#: How the chapter names each law.
LAW_LABELS = {"point": "point force (the paper's law, exact)",
              "sideways": "RFT, calibrated sideways",
              "plunge": "RFT, calibrated on a plunge"}

#: The two pendulums, as the chain engine holds them.
MODELS = ("single", "double")

#: The paper's impact angles (deg): the single pendulum's q0, the double's (q10, q20).
IMPACT_ANGLES = {"single": (30.0,), "double": (75.0, 45.0)}

#: The fixed step (s) of the distributed law's RK4: its stopping time is known to one step.
RFT_STEP = 1e-5


@dataclass(frozen=True)
class LawRun:
    """One impact under one law.

    Attributes
    ----------
    model, law : str
        ``"single"`` or ``"double"``; a key of :data:`COMPARED` (or ``"zeta"`` for a given scale).
    rate : float
        Impact angular velocity (rad/s): q0' of the single pendulum, q10' = q20' of the double.
    status : int
        The run's status (0: the stopping criterion met; see
        :class:`granlib.solvers.integrators.SimulationResult`).
    message : str
        What the status means, in words.
    stopping_time : float or None
        The stopping time (s), None when the run ended otherwise.
    z_tip_max : float
        The deepest tip (m).
    zeta : float or None
        The RFT scale factor used (None for the point law).
    """

    model: str
    law: str
    rate: float
    status: int
    message: str
    stopping_time: float | None
    z_tip_max: float
    zeta: float | None


def pendulum_chain(model: str) -> Chain:
    """The paper's single or double pendulum as a chain of one or two links."""
    if model == "single":
        rod = SinglePendulum()
        return Chain(m=(rod.m,), L=(rod.L,), d_c=rod.d_c, rho=rod.rho, g=rod.g,
                     coefficients=rod.coefficients)
    if model == "double":
        pend = DoublePendulum()
        return Chain(m=(pend.m1, pend.m2), L=(pend.L1, pend.L2), d_c=pend.d_c, rho=pend.rho,
                     g=pend.g, coefficients=pend.coefficients)
    raise ParameterError(f"model must be one of {', '.join(MODELS)} (got {model!r})")


def law_for(model: str, law: str, zeta: float | None = None, nodes: int = 16,
            depth: float = rft.CALIBRATION_DEPTH) -> rft.RFTLaw | None:
    """The :class:`~granlib.models.rft.RFTLaw` of ``law`` for the model's rod (None for the
    point law); ``zeta`` given replaces the calibrated scale factor (the inertial coefficient
    stays the calibrated one)."""
    if law == "point":
        return None
    if law not in COMPARED:
        raise ParameterError(f"law must be one of {', '.join(COMPARED)} (got {law!r})")
    chain = pendulum_chain(model)
    calibrated = rft.calibrate(chain.d_c, chain.rho, chain.g, chain.coefficients, depth,
                               nodes, rule=law)
    if zeta is None:
        return calibrated
    return rft.RFTLaw(zeta=zeta, inertial=calibrated.inertial, nodes=nodes)


def _simulate(model, rate, law, zeta=None, nodes=16, depth=rft.CALIBRATION_DEPTH,
              step=RFT_STEP, t_max=2.0, record_every=None):
    """``(result, law used)``: the one run behind :func:`run_case`, :func:`history` and
    :func:`moment_share` -- the paper's point force solved exactly (the single or double
    pendulum's event-driven method), or the distributed law on the chain's fixed-step RK4."""
    chain = pendulum_chain(model)  # checks the model's name
    angles = IMPACT_ANGLES[model]
    if law == "point":
        if model == "single":
            from ..models.single import simulate_single

            return simulate_single(angles[0], rate, t_max=t_max), None
        from ..models.double import simulate_double

        return simulate_double(*angles, rate, rate, t_max=t_max), None
    used = law_for(model, law, zeta, nodes, depth)
    return simulate_chain(angles, (rate,) * chain.n, chain, method="rk4", step=step,
                          t_max=t_max, law=used, record_every=record_every), used


def _run(model, rate, law, zeta=None, nodes=16, depth=rft.CALIBRATION_DEPTH, step=RFT_STEP,
         t_max=2.0):
    result, used = _simulate(model, rate, law, zeta, nodes, depth, step, t_max)
    stop = result.stopping_time
    return LawRun(model, law if zeta is None else "zeta", float(rate), int(result.status),
                  result.message, None if stop is None else float(stop),
                  float(result.extras["z_tip_max"]), None if used is None else used.zeta)


def run_case(model: str, rate: float, law: str, zeta: float | None = None, nodes: int = 16,
             depth: float = rft.CALIBRATION_DEPTH, step: float = RFT_STEP,
             t_max: float = 2.0) -> LawRun:
    """One impact of the paper's single (q0 = 30 deg) or double pendulum (75, 45 deg, both
    rates ``rate``) under ``law`` (:data:`COMPARED`); ``zeta`` a scale factor of its own."""
    return _run(model, rate, law, zeta, nodes, depth, step, t_max)


def _job(args):
    return _run(*args)


def run_cases(jobs_list, jobs: int = 2) -> list[LawRun]:
    """:func:`run_case` for each tuple of ``jobs_list`` (its positional arguments), on
    ``jobs`` forked workers (:func:`granlib.runtime.workers.map_in_order`), in order."""
    from ..runtime.workers import map_in_order

    return map_in_order(_job, [tuple(j) for j in jobs_list], jobs)


def static_forces(depths, q_deg: float, direction: str, model: str = "single",
                  law: str = "sideways", nodes: int = 16) -> dict:
    """The static force (N) on the model's rod at angle ``q_deg`` from the vertical, its tip at
    each of ``depths`` (m), pushed slowly ``"down"`` or ``"sideways"`` (to +x): the paper's
    static terms, Eq. (3)-(4) (at E, plunging coefficients), and RFT's with the ``law``'s
    calibration.  Returns ``{"point": (F_x, F_z), "rft": (F_x, F_z)}`` of arrays, z down."""
    if direction not in ("down", "sideways"):
        raise ParameterError(f"direction must be 'down' or 'sideways' (got {direction!r})")
    chain = pendulum_chain(model)
    c = chain.coefficients
    q = math.radians(q_deg)
    used = law_for(model, law, nodes=nodes)
    packed = used.pack()
    slow = 1e-9
    vx, vz = (0.0, slow) if direction == "down" else (slow, 0.0)
    point_x, point_z, rft_x, rft_z = [], [], [], []
    for z in np.asarray(depths, dtype=float):
        if direction == "down":
            volume = immersed_volume(z, chain.d_c, math.cos(q))
            point_z.append(-static_vertical_bound(z, volume, chain.d_c, chain.rho, chain.g,
                                                  c.eta_v_plunge, c.lambda_plunge))
            point_x.append(0.0)
        else:
            point_x.append(-static_horizontal_bound(z, chain.d_c, chain.rho, chain.g, c.eta_h))
            point_z.append(0.0)
        f_x, f_z, _ = rft.distributed_force(q, 0.0, vx, vz, z, chain.d_c, chain.rho, packed, 0)
        rft_x.append(f_x)
        rft_z.append(f_z)
    return {"point": (np.array(point_x), np.array(point_z)),
            "rft": (np.array(rft_x), np.array(rft_z))}


def moment_share(model: str, rate: float, law: str = "sideways", nodes: int = 16,
                 step: float = RFT_STEP) -> dict:
    """Along a distributed-law run, the moment about E on the last link, ``T``, beside the
    generalized force of the resultant at E on that link, ``(J_E^T F)_n``: what a point force
    at E would keep and what it leaves out.  Returns arrays ``t`` (s), ``moment`` (N m),
    ``at_E`` (N m) and the largest ``share``, ``max |T| / max |(J_E^T F)_n|`` over the run."""
    from ..models.chain import mass_jacobian

    if law == "point":
        raise ParameterError("law must be a distributed one, 'sideways' or 'plunge' (the "
                             "point law has no moment about E)")
    chain = pendulum_chain(model)
    result, used = _simulate(model, rate, law, nodes=nodes, step=step, record_every=10)
    p = np.concatenate([chain.pack(np.radians(IMPACT_ANGLES[model])), used.pack()])
    base = len(p) - len(used.pack())
    n = chain.n
    moment, at_e = [], []
    for y in result.y.T:
        y = np.ascontiguousarray(y)
        z = state_info(y, p)[0]
        _, J = mass_jacobian(y, p)
        v_e = J @ y[n:]
        f_x, f_z, torque = rft.distributed_force(y[n - 1], y[2 * n - 1], v_e[0], v_e[1], z,
                                                 chain.d_c, chain.rho, p, base)
        moment.append(torque)
        at_e.append(J[0, n - 1] * f_x + J[1, n - 1] * f_z)
    moment, at_e = np.array(moment), np.array(at_e)
    largest = float(np.abs(at_e).max())
    return {"t": np.asarray(result.t), "moment": moment, "at_E": at_e,
            "share": float(np.abs(moment).max() / largest) if largest > 0 else 0.0}


def history(model: str, rate: float, law: str, nodes: int = 16,
            depth: float = rft.CALIBRATION_DEPTH, step: float = RFT_STEP,
            t_max: float = 2.0, samples: int = 400):
    """``(t, q_deg)``: the striking link's angle (deg) against time (s) from impact to the end
    of the run, at ``samples`` instants, under ``law``."""
    result, _ = _simulate(model, rate, law, nodes=nodes, depth=depth, step=step, t_max=t_max)
    t_end = float(result.t[-1])
    t = np.linspace(0.0, t_end, samples)
    return t, np.degrees(result.sol(t)[len(IMPACT_ANGLES[model]) - 1])


def impact_direction(model: str, rate: float) -> float:
    """The angle (deg) below the horizontal at which the tip of the model's striking link
    enters the bed at impact (its velocity's direction)."""
    from ..models.chain import chain_terms

    chain = pendulum_chain(model)
    q0 = np.radians(IMPACT_ANGLES[model])
    out = chain_terms(chain.n)(q0, np.full(chain.n, float(rate)), chain.m, chain.L, q0, chain.g)
    n = chain.n
    v_x, v_z = out[n * n + 3 * n + 4], out[n * n + 3 * n + 5]   # V_E: E is the tip at impact
    return math.degrees(math.atan2(v_z, abs(v_x)))
