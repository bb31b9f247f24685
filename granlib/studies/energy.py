r"""Energy audit: kinetic and potential energy, and the work of each resistance term.

Along a solution the power of the resistance splits into four terms, one per term of the
force law (Eq. 1-4): static horizontal :math:`F_{sh} V_{Ex}`, static vertical
:math:`F_{sv} V_{Ez}`, drag horizontal :math:`F_{dh} V_{Ex}`, drag vertical
:math:`F_{dv} V_{Ez}`.  Their time integrals are the work each term has done; by the
work-energy theorem their sum equals the change of mechanical energy, which the audit checks
(:attr:`EnergyAudit.balance_error`).  The audits are of event-driven runs under the paper's
point law: :func:`audit_single`, :func:`audit_double` and :func:`audit_chain` (n links).

In a regime where a velocity component of E is held at zero (the sliding and sticking
regimes of the double pendulum and the chain) the held force component is the equivalent
static force; it does no work, since the velocity it multiplies is zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import cumulative_simpson

from ..models import forces
from ..params import ParameterError, check_count, check_positive
from ..symbolic import _generated as gen

__all__ = ["EnergyAudit", "TERMS", "audit_single", "audit_double", "audit_chain"]

#: The four resistance terms, in the order of the paper's equations (3), (4), (1), (2).
TERMS = ("static_h", "static_v", "drag_h", "drag_v")


@dataclass
class EnergyAudit:
    """Energies (J) and cumulative work per resistance term (J) on a time grid (s)."""

    t: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    power: dict
    work: dict

    @property
    def mechanical(self) -> np.ndarray:
        return self.kinetic + self.potential

    @property
    def total_work(self) -> np.ndarray:
        return sum(self.work[k] for k in TERMS)

    @property
    def balance_error(self) -> float:
        """Largest ``|E(t) - E(0) - W(t)|`` over the run, W the work of the resistance (J):
        zero up to quadrature error."""
        return float(np.max(np.abs(self.mechanical - self.mechanical[0] - self.total_work)))

    def shares(self) -> dict:
        """Fraction of the total dissipated work done by each term, at the last time."""
        total = self.total_work[-1]
        return {k: float(self.work[k][-1] / total) if total != 0 else 0.0 for k in TERMS}


def _terms(sx, sz, z, vx, vz, tan_q, cos_q, d_c, rho, g, c):
    """The four force terms (N) for arrays of states, each regime's signs ``sx``, ``sz``."""
    inside = z > 0.0
    zz = np.where(inside, z, 0.0)
    plunge = sz > 0
    eta_v = np.where(plunge, c.eta_v_plunge, np.where(sz < 0, c.eta_v_withdraw, 0.0))
    lam = np.where(plunge, c.lambda_plunge, c.lambda_withdraw)
    area_h = forces.reference_area_horizontal(zz, d_c)
    area_v = forces.reference_area_vertical(zz, d_c, tan_q)
    volume = forces.immersed_volume(zz, d_c, cos_q)
    out = {
        "static_h": forces.static_resistance_horizontal(sx, zz, d_c, rho, g, c.eta_h),
        "static_v": forces.static_resistance_vertical(sz, zz, volume, d_c, rho, g, eta_v, lam),
        "drag_h": forces.drag_horizontal(sx, vx, area_h, c.beta),
        "drag_v": forces.drag_vertical(sz, vz, area_v, c.beta),
    }
    return {k: np.where(inside, v, 0.0) for k, v in out.items()}


def _grid(result, n_per_phase, t_end):
    pieces = []
    for ph in result.phases:
        a, b = ph.start, min(ph.end, t_end)
        if b > a:
            pieces.append((np.linspace(a, b, n_per_phase), ph))
    return pieces


def _integrate(pieces_power):
    """Cumulative Simpson integral phase by phase (kinks only at phase boundaries)."""
    work, offset = [], 0.0
    for t, p in pieces_power:
        w = offset + cumulative_simpson(p, x=t, initial=0.0)
        work.append(w)
        offset = w[-1]
    return np.concatenate(work)


def _audit(result, model, t_end, n_per_phase, kinematics, energy, striking_angle):
    """The audit on each phase's grid: ``kinematics(state) -> (z, L_E, V_Ex, V_Ez)``,
    ``energy(state) -> (kinetic, potential)`` and ``striking_angle`` (the state index of the
    immersed link's angle)."""
    method = getattr(result, "method", None)
    if method != "events" or result.sol is None:
        raise ParameterError("result must be an 'events' simulation (its regimes carry the "
                             f"signs of the force law); got method {method!r}")
    check_count("n_per_phase", n_per_phase, 3, 100001)
    t_end = result.t[-1] if t_end is None else check_positive("t_end", t_end, 1e3)
    per_phase = []
    for t, ph in _grid(result, n_per_phase, t_end):
        y = result.sol(t)
        z, _, vx, vz = np.array([kinematics(s) for s in y.T]).T
        kinetic, potential = np.array([energy(s) for s in y.T]).T
        q = y[striking_angle]
        terms = _terms(ph.sgn_x, ph.sgn_z, z, vx, vz, np.tan(q), np.cos(q), model.d_c,
                       model.rho, model.g, model.coefficients)
        if not model.resistance:
            terms = {k: 0.0 * v for k, v in terms.items()}
        # a held component (mode 0 of the double pendulum's sliding regimes) has the sign
        # law's terms zero and V = 0: its equivalent force does no work
        power = {k: terms[k] * (vx if k.endswith("_h") else vz) for k in TERMS}
        per_phase.append({"t": t, "kinetic": kinetic, "potential": potential, "power": power})
    t = np.concatenate([pp["t"] for pp in per_phase])
    kin = np.concatenate([pp["kinetic"] for pp in per_phase])
    pot = np.concatenate([pp["potential"] for pp in per_phase])
    power = {k: np.concatenate([pp["power"][k] for pp in per_phase]) for k in TERMS}
    work = {k: _integrate([(pp["t"], pp["power"][k]) for pp in per_phase]) for k in TERMS}
    return EnergyAudit(t, kin, pot, power, work)


def audit_single(result, q0_deg, model=None, t_end=None, n_per_phase=2001) -> EnergyAudit:
    """Energy audit of a single-pendulum ``events`` result up to ``t_end`` (default: its end).

    Parameters
    ----------
    result : SimulationResult
        From :func:`granlib.models.single.simulate_single` (dense ``sol`` and signed phases).
    q0_deg : float
        Its impact angle (deg).
    model : SinglePendulum, optional
        Its parameters (the paper's by default).
    t_end : float, optional
        End of the audit (s).
    n_per_phase : int
        Grid points per phase (Simpson's rule on each).

    Examples
    --------
    Where the energy of the paper's fastest single-pendulum impact goes:

    >>> from granlib.studies.energy import audit_single
    >>> from granlib.models.single import simulate_single
    >>> audit = audit_single(simulate_single(30.0, -3.0), 30.0)
    >>> {term: round(share, 2) for term, share in audit.shares().items()}
    {'static_h': 0.42, 'static_v': 0.16, 'drag_h': 0.42, 'drag_v': 0.0}
    """
    from ..params import SinglePendulum

    model = SinglePendulum() if model is None else model
    q0 = math.radians(q0_deg)
    return _audit(result, model, t_end, n_per_phase,
                  lambda s: gen.single_kinematics(s[0], s[1], model.L, q0),
                  lambda s: gen.single_energy(s[0], s[1], model.m, model.L, q0, model.g), 0)


def audit_double(result, q10_deg, q20_deg, model=None, t_end=None,
                 n_per_phase=2001) -> EnergyAudit:
    """Energy audit of a double-pendulum ``events`` result, its sliding and sticking regimes
    included (parameters as :func:`audit_single`)."""
    from ..params import DoublePendulum

    model = DoublePendulum() if model is None else model
    q10, q20 = math.radians(q10_deg), math.radians(q20_deg)
    geo = (model.L1, model.L2, q10, q20)
    dyn = (model.m1, model.m2, model.L1, model.L2, q10, q20, model.g)
    return _audit(result, model, t_end, n_per_phase,
                  lambda s: gen.double_kinematics(*s, *geo),
                  lambda s: gen.double_energy(*s, *dyn), 1)


def audit_chain(result, q0_deg, chain=None, t_end=None, n_per_phase=2001) -> EnergyAudit:
    """Energy audit of an ``events`` result of :func:`granlib.models.chain.simulate_chain` (n
    links).

    Parameters
    ----------
    result : SimulationResult
        The run (dense ``sol`` and signed phases).
    q0_deg : sequence of float
        Its impact angles (deg), one per link.
    chain : Chain, optional
        Its chain (the paper's double pendulum by default).
    t_end, n_per_phase
        As for :func:`audit_single`.

    Notes
    -----
    One link is the single pendulum's run (:func:`granlib.models.chain.simulate_chain` delegates to
    it) and is audited by :func:`audit_single`.  For n >= 2 the positions and velocities of E
    come from the generated chain terms (:func:`granlib.models.chain.kinematics`) and the energies
    from :func:`granlib.models.chain.state_info`: the potential energy is that of the configuration
    at rest, the kinetic energy the difference.  While the sand holds the tip of a chain of
    three links or more (regime ``"stick"``) the links above still move, but E does not: the
    resistance does no work and the mechanical energy stays constant.
    """
    from ..models import chain as chain_mod
    from ..params import SinglePendulum

    chain = chain_mod.Chain() if chain is None else chain
    q0_deg = [float(v) for v in q0_deg]
    if len(q0_deg) != chain.n:
        raise ParameterError(f"q0_deg must hold one angle per link: {chain.n} (got "
                             f"{len(q0_deg)})")
    if chain.n == 1:
        model = SinglePendulum(m=chain.m[0], L=chain.L[0], d_c=chain.d_c, rho=chain.rho,
                               g=chain.g, coefficients=chain.coefficients,
                               resistance=chain.resistance)
        return audit_single(result, q0_deg[0], model, t_end, n_per_phase)
    n = chain.n
    p = chain.pack(np.radians(q0_deg))

    def kinematics(s):
        z, vx, vz = chain_mod.kinematics(np.ascontiguousarray(s), p)
        return z, 0.0, vx, vz  # L_E is not needed by the audit

    def energy(s):
        s = np.ascontiguousarray(s)
        total = chain_mod.state_info(s, p)[2]
        still = np.concatenate([s[:n], np.zeros(n)])
        potential = chain_mod.state_info(still, p)[2]
        return total - potential, potential

    return _audit(result, chain, t_end, n_per_phase, kinematics, energy, n - 1)
