r"""A planar chain of n uniform links striking the bed: the paper's model for any n.

State ``y = (q_1 ... q_n, q_1' ... q_n')`` (rad, rad/s), angles from the downward vertical as
in the paper; the tip of the last link strikes the bed and the resistance of Eq. (1)-(4) acts
at E on its immersed part.  This module holds the chain's record (:class:`Chain`), the
validation of a case and the driver :func:`simulate_chain`; the equations are in
:mod:`granlib.models.dynamics` (generated from the sympy derivation for every n up to 6) and the
methods in their own modules:

``events`` (default)
    Exact, event-driven, with sliding and sticking regimes per velocity component of E
    (:mod:`granlib.solvers.events`).  For one link, the single pendulum's own method
    (:func:`granlib.models.single.simulate_single`).
``euler``, ``heun``, ``rk4``
    Fixed step, Sign[V_E] at every stage (:mod:`granlib.models.fixed_step`), stopping at the first
    step end where every ``|q_i'|`` is below the threshold.  For one link under the point
    law, only ``euler``, the paper's single-pendulum method with its two phases.

A run also ends, with status 7, when a joint above the tip reaches the bed's surface: the
resistance law acts on the last link's immersed part only, so the model does not cover a
joint dipping in (the message names the joint).

**Two resistance laws** (``law=``): None, the paper's point force at E, with every method
above; or an :class:`~granlib.models.rft.RFTLaw`, resistive force theory over the immersed
part of the last link (:mod:`granlib.models.rft`), with the fixed-step methods only -- for one
link too, on the chain's loop (its criterion ``|q_1'|`` below the threshold).

**A free base** (``base="free"``, Marghitu & Lee 2013, "Analytical and Experimental Analysis
of a Free Link in Contact with a Granular Medium"): O is not pinned but moves with the chain,
which is dropped onto the bed with O's velocity ``v0`` at impact.  State ``y = (x_O, z_O,
q_1 ... q_n, x_O', z_O', q_1' ... q_n')``, (x_O, z_O) O's displacement (m) from where it is
at impact (z down); the same generated equations (``free{n}_terms``, from
:func:`granlib.symbolic.derivation.derive_chain` with ``base="free"``), the same resistance
laws and fixed-step loop, and Marghitu & Lee's stopping criterion: the first instant the
tip's vertical velocity dz_T/dt is zero (:func:`granlib.models.fixed_step.runner`).

What "the chain stops" means (:func:`stop_summary`): the paper's criterion (every
``|q_i'|`` below the threshold) gives ``stopping_time``; for three links or more it may
never be met, or be met at a turning point of the links above a tip the sand already holds
-- a linkage that nothing damps -- so the first instant the tip is held
(``tip_rest_time``) and the energy the linkage keeps (``residual_energy``) are reported too.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from ..params import (
    PHYSICAL_RANGE,
    ParameterError,
    ResistanceCoefficients,
    SinglePendulum,
    _ChainRecord,
    check_angle_deg,
    check_number,
    check_range,
    check_run_options,
    check_sequence,
)
from ..solvers import events
from ..solvers.compile_cache import jit
from ..solvers.events import RegimeModel
from ..solvers.integrators import (
    JOINT_IN_BED,
    REST_MESSAGES,
    Phase,
    PiecewiseSolution,
    SimulationResult,
    instability_tolerance,
)
from .dynamics import (
    BASES,
    MAX_FREE_LINKS,
    MAX_LINKS,
    chain_terms,
    coordinates,
    free_tip_rate,
    kernels,
    offsets,
)
from .dynamics import HEAD as _HEAD
from .fixed_step import SCHEMES, runner
from .rft import RFTLaw

__all__ = ["Chain", "simulate_chain", "check_arguments", "stop_kind", "stop_summary",
           "fixed_step_run", "state_info", "joint_depths", "regime_terms", "kinematics",
           "regime_model", "tip_rate", "METHODS", "ALL_METHODS", "MAX_LINKS",
           "JOINT_IN_BED", "compiled_regime", "COMPILED_SOLVER", "LAW_METHODS", "law_name",
           "BASES", "BASE_METHODS", "V0_MAX", "check_base", "MAX_FREE_LINKS"]
# chain_terms is granlib.models.dynamics' (imported above, documented there): listed here, Sphinx's
# viewcode took granlib.models.chain for the home of every name of dynamics.py, and its source page
# linked to anchors that do not exist (granlib.models.chain.kernels, .Kernels, .terms_size)

#: Fixed-step methods and the code of their step in the compiled loop.
METHODS = SCHEMES

#: Every method, the exact one first (the default).
ALL_METHODS = ("events", "euler", "heun", "rk4")

#: The methods of one link: the single pendulum's (:mod:`granlib.models.single`).
ONE_LINK_METHODS = ("events", "euler")

#: Largest fixed step accepted (s).
MAX_STEP = 1e-4

#: Largest |impact angular velocity| accepted (rad/s).
DQ_MAX = 1000.0

#: Largest absolute value of each component of a free base's velocity at impact accepted
#: (m/s): 20 times the fastest of Marghitu & Lee's drops (2.5 m/s), a typo catcher as DQ_MAX
#: is.
V0_MAX = 50.0

#: The methods of each base.  A free base runs the fixed-step methods only: the event-driven
#: method's regimes, its MLCP and its stopping logic are built on a pinned chain's
#: (every ``|q_i'|`` below the threshold, a rest the sand holds), not on a free link's stop (the
#: tip's vertical velocity crossing zero) with O's two more coordinates.
BASE_METHODS = {"pinned": ALL_METHODS, "free": tuple(SCHEMES)}

# Packed layout (granlib.models.dynamics): n, d_c, rho, g, on, six coefficients, then m (n), L (n),
# q0 (n).
_N = 0



@dataclass(frozen=True)
class Chain(_ChainRecord):
    """A chain of n uniform links from O, its last link's tip striking the bed (O pinned, or
    free with ``simulate_chain(..., base="free")``: the record is the same).

    Parameters
    ----------
    m, L : tuple of float
        Masses (kg) and lengths (m) of links 1 ... n (1 <= n <= 6), from the pivot.
    d_c, rho, g, coefficients, resistance
        As for :class:`granlib.params.DoublePendulum`: the last link's diameter (m), the bed's
        density (kg/m^3), gravity (m/s^2), the resistance coefficients, and whether the bed
        resists at all.
    """

    m: tuple = (1.0, 1.0)
    L: tuple = (0.3, 0.5)
    d_c: float = 0.0254
    rho: float = 2460.0
    g: float = 9.8
    coefficients: ResistanceCoefficients = field(default_factory=ResistanceCoefficients)
    resistance: bool = True

    _PHYSICAL = ("d_c", "rho", "g")  # checked by _ChainRecord, with the coefficients

    def __post_init__(self):
        for name in ("m", "L"):
            value = check_sequence(name, getattr(self, name),
                                   f"{name} must be a list of 1 to {MAX_LINKS} numbers, one "
                                   f"per link, in order from the pivot")
            lower, upper = PHYSICAL_RANGE[name]
            unit = "kg" if name == "m" else "m"
            object.__setattr__(self, name, tuple(
                check_range(f"{name}[{i}]", v, lower, upper, unit) for i, v in enumerate(value)))
        n = len(self.m)
        if not 1 <= n <= MAX_LINKS:
            raise ParameterError(f"m must hold 1 to {MAX_LINKS} masses, one per link (got {n})")
        if len(self.L) != n:
            raise ParameterError(f"L must hold one length per link: {n} (got {len(self.L)})")
        super().__post_init__()

    @property
    def n(self) -> int:
        return len(self.m)

    def pack(self, q0) -> np.ndarray:
        """Packed float array of the chain and the impact angles ``q0`` (rad)."""
        return np.concatenate([[self.n], self.as_array(), self.m, self.L, q0])


# --------------------------------------------------------------------------------------------
# the compiled pieces of granlib.models.dynamics and granlib.models.fixed_step, for the chain
# packed in p
# --------------------------------------------------------------------------------------------

def _kernels(p, base="pinned"):
    return kernels(int(p[_N]), base)


def state_info(y, p, base="pinned"):
    """(z_tip (m), depth of the deepest joint above the tip (m, -inf for one pinned link; O
    counts for a free base), mechanical energy (J)) at state ``y`` of the chain packed in
    ``p``."""
    return _kernels(p, base).state_info(np.ascontiguousarray(y, dtype=float), p)


def joint_depths(y, p, base="pinned"):
    """Depths below the surface (m) of joints 1 ... n-1 at state ``y`` (negative above); for
    ``base="free"`` O's depth first."""
    return _kernels(p, base).joint_depths(np.ascontiguousarray(y, dtype=float), p)


def regime_terms(y, p, mode_x, mode_z):
    """The regime terms of :mod:`granlib.solvers.events` at state ``y`` in the regime
    ``(mode_x, mode_z)`` (a mode of 0 holds that component of V_E at zero): offsets
    :func:`granlib.solvers.events.layout` (n)."""
    return _kernels(p).regime_terms(np.ascontiguousarray(y, dtype=float), p, float(mode_x),
                                    float(mode_z))


def kinematics(y, p, base="pinned"):
    """(z_tip (m), V_Ex, V_Ez (m/s)) at state ``y``."""
    return _kernels(p, base).kinematics(np.ascontiguousarray(y, dtype=float), p)


def fixed_step_run(y0, h, t_max, p, threshold, record_every, scheme, energy_tol,
                   law="point", base="pinned"):
    """:func:`granlib.models.fixed_step.runner` for the chain packed in ``p`` (and, for
    ``law="rft"``, the distributed law packed after it) with its ``base``."""
    return runner(int(p[_N]), law, base)(np.ascontiguousarray(y0, dtype=float), h, t_max, p,
                                         threshold, record_every, scheme, energy_tol)


def mass_jacobian(y, p, base="pinned"):
    """(M, J_E) at state ``y``: the N x N mass matrix and the 2 x N Jacobian of V_E (N = n
    coordinates, n + 2 for a free base)."""
    N = coordinates(int(p[_N]), base)
    o = _kernels(p, base).terms(np.ascontiguousarray(y, dtype=float), p)
    nn = N * N
    return o[:nn].reshape(N, N).copy(), np.vstack([o[nn + N:nn + 2 * N], o[nn + 2 * N:nn + 3 * N]])


@functools.cache
def compiled_regime(n):
    """The regime's right-hand side and event function of an n-link chain for
    :func:`granlib.solvers.dopri.solve` (:class:`granlib.solvers.events.RegimeModel`'s
    ``compiled``)."""
    k = kernels(n)
    # plain (register_jitable) functions only in the closures: see granlib.models.dynamics
    terms_of, tip_rate_of, depth_of = k.regime_terms_of, k.tip_rate_of, k.joint_depth_of

    def regime_rhs_c(t, y, args, out):
        m = args.size
        r = terms_of(y, args, args[m - 4], args[m - 3])
        for i in range(n):
            out[i] = y[n + i]
            out[n + i] = events.regime_acceleration(r, n, i)

    def regime_events_c(t, y, args, out):
        m = args.size
        r = terms_of(y, args, args[m - 4], args[m - 3])
        depths = np.empty(n - 1)
        for j in range(n - 1):
            depths[j] = depth_of(y, args, j)
        events.fill_regime_events(out, n, y, r, tip_rate_of(y, args), depths, args)

    for f in (regime_rhs_c, regime_events_c):
        f.__qualname__ = f.__name__ = f"chain{n}_{f.__name__}"
    return jit(regime_rhs_c), jit(regime_events_c)


#: Whether ``events`` integrates its regimes with the compiled DOP853 of
#: :mod:`granlib.solvers.dopri` (True) or with scipy's ``solve_ivp`` (False): the same method.
COMPILED_SOLVER = True


def regime_model(p) -> RegimeModel:
    """The chain (packed parameters ``p``) as :mod:`granlib.solvers.events` sees it."""
    n = int(p[_N])
    k = kernels(n)
    return RegimeModel(n=n, regime_terms=k.regime_terms, regime_rhs=k.regime_rhs,
                       kinematics=k.kinematics, tip_rate=k.tip_rate,
                       mass_jacobian=mass_jacobian,
                       length=float(np.sum(p[_HEAD + n:_HEAD + 2 * n])),
                       joint_depths=k.joint_depths if n >= 2 else None,
                       compiled=compiled_regime(n) if COMPILED_SOLVER else None)


# --------------------------------------------------------------------------------------------
# driver
# --------------------------------------------------------------------------------------------

def _as_list(name, value, n):
    value = check_sequence(name, value, f"{name} must be a list of {n} numbers, one per link, "
                                        f"in order from the pivot")
    if len(value) != n:
        raise ParameterError(f"{name} must hold one value per link: {n} (got {len(value)})")
    return list(value)


def tip_rate(chain: Chain, q0_rad, dq0, base: str = "pinned", v0=(0.0, 0.0)) -> float:
    """dz_tip/dt (m/s) at impact: positive when the impact drives the tip into the bed.

    At impact the tip is on the surface, so E (the midpoint of the immersed part) is the tip
    and the generated V_Ez is its rate.  For ``base="free"`` the generated dz_T/dt
    (``free{n}_tip_rate``) with O at rest displacement and velocity ``v0`` (m/s)."""
    q0_rad = np.asarray(q0_rad, dtype=float)
    if base == "free":
        qs = np.concatenate([[0.0, 0.0], q0_rad])
        dqs = np.concatenate([np.asarray(v0, dtype=float), np.asarray(dq0, dtype=float)])
        return float(free_tip_rate(chain.n)(qs, dqs, chain.m, chain.L, q0_rad, chain.g)[0])
    out = chain_terms(chain.n)(q0_rad, np.asarray(dq0, dtype=float), chain.m, chain.L, q0_rad,
                               chain.g)
    n = chain.n
    return float(out[n * n + 3 * n + 5])


#: The methods of the distributed law (:class:`granlib.models.rft.RFTLaw`): fixed step.  Its
#: stress turns with the direction of every element's velocity, so the event-driven method's
#: two sign regimes of V_E (and the MLCP that holds them) do not describe it.
LAW_METHODS = {"point": ALL_METHODS, "rft": tuple(METHODS)}


def law_name(law) -> str:
    """``"point"`` for ``law=None`` (the paper's force at E), ``"rft"`` for an
    :class:`~granlib.models.rft.RFTLaw`; a :class:`~granlib.params.ParameterError` else."""
    if law is None:
        return "point"
    if isinstance(law, RFTLaw):
        return "rft"
    raise ParameterError(f"law must be None (the paper's point force) or an RFTLaw record "
                         f"(got {type(law).__name__})")


def check_base(base, v0):
    """``(base, v0)`` checked: ``base`` one of :data:`granlib.models.dynamics.BASES`; ``v0``
    O's velocity at impact ``(v_x, v_z)`` (m/s, z down), two finite numbers each in
    [-V0_MAX, V0_MAX], for the free base only (None there means (0, 0)); for the pinned base
    it must be None (O does not move).  Raises :class:`~granlib.params.ParameterError`
    naming the bad one."""
    if not isinstance(base, str) or base not in BASES:
        raise ParameterError(f"base must be one of {', '.join(repr(b) for b in BASES)} "
                             f"(got {base!r})")
    if base == "pinned":
        if v0 is not None:
            raise ParameterError("v0 is the free base's velocity at impact: give it with "
                                 "base='free' (a pinned O does not move)")
        return base, None
    if v0 is None:
        return base, (0.0, 0.0)
    value = check_sequence("v0", v0, "v0 must be a pair (v_x, v_z) of O's velocity at impact "
                                     "(m/s, z down)")
    if len(value) != 2:
        raise ParameterError(f"v0 must be a pair (v_x, v_z) of O's velocity at impact (m/s, z "
                             f"down) (got {len(value)} numbers)")
    out = []
    for label, v in zip(("v0[0]", "v0[1]"), value, strict=True):
        v = check_number(label, v)
        if abs(v) > V0_MAX:
            raise ParameterError(f"{label} must be in [-{V0_MAX:g}, {V0_MAX:g}] m/s (got "
                                 f"{v!r})")
        out.append(v)
    return base, tuple(out)


def _check_free_angle_deg(name, value):
    """An impact angle of a free base's link in [0, 90) degrees: a free link may strike the
    bed vertically (the point law's reference area d_c z_T |tan q| and volume of Eq. (4)
    are finite there, as are the distributed law's immersed length and angles)."""
    value = check_number(name, value)
    if not 0.0 <= value < 90.0:
        raise ParameterError(f"{name} must be in [0, 90) degrees for a free base (got "
                             f"{value!r})")
    return value


def check_arguments(q0_deg, dq0, chain, method, step, t_max, threshold, record_every=None,
                    until_rest=False, max_switches=200, law=None, base="pinned", v0=None):
    """Validate the arguments of :func:`simulate_chain` without simulating.

    Returns ``(q0_deg, dq0, chain, t_max, threshold, step)`` normalised; raises
    :class:`~granlib.params.ParameterError` naming the first bad argument and its range.
    """
    base, v0 = check_base(base, v0)
    chain = Chain() if chain is None else chain
    if not isinstance(chain, Chain):
        raise ParameterError("chain must be a Chain record")
    n = chain.n
    if base == "free" and n > MAX_FREE_LINKS:
        raise ParameterError(f"a free base's chain must have 1 to {MAX_FREE_LINKS} links "
                             f"(got {n})")
    angle = check_angle_deg if base == "pinned" else _check_free_angle_deg
    q0_deg = [angle(f"q0[{i}]", v) for i, v in enumerate(_as_list("q0", q0_deg, n))]
    dq0 = [check_number(f"dq0[{i}]", v) for i, v in enumerate(_as_list("dq0", dq0, n))]
    for i, v in enumerate(dq0):
        if abs(v) > DQ_MAX:
            raise ParameterError(f"dq0[{i}] must be in [-{DQ_MAX:g}, {DQ_MAX:g}] rad/s "
                                 f"(got {v!r})")
    if base == "pinned":
        rate = tip_rate(chain, np.radians(q0_deg), dq0)
        if not rate > 0.0:
            raise ParameterError(f"dq0 must move the tip into the bed (initial dz_tip/dt > "
                                 f"0); got dz_tip/dt = {rate:.6g} m/s")
    else:
        rate = tip_rate(chain, np.radians(q0_deg), dq0, base, v0)
        if not rate > 0.0:
            raise ParameterError(f"v0 and dq0 must move the tip into the bed (initial "
                                 f"dz_tip/dt > 0); got dz_tip/dt = {rate:.6g} m/s")
    if method not in ALL_METHODS:
        raise ParameterError(f"method must be one of {ALL_METHODS} (got {method!r})")
    if method not in BASE_METHODS[base]:
        raise ParameterError(f"method must be one of {BASE_METHODS[base]} for a free base, "
                             f"whose methods are the fixed-step ones (got {method!r})")
    name = law_name(law)
    if method not in LAW_METHODS[name]:
        raise ParameterError(f"method must be one of {LAW_METHODS[name]} for the distributed "
                             f"law, whose methods are the fixed-step ones (got {method!r})")
    if name == "rft" and until_rest:
        raise ParameterError("until_rest is the event-driven method's; the distributed law "
                             "runs the fixed-step methods only")
    if n == 1 and name == "point" and base == "pinned" and method not in ONE_LINK_METHODS:
        raise ParameterError(f"method must be one of {ONE_LINK_METHODS} for one link, the "
                             f"single pendulum's methods (got {method!r})")
    t_max, threshold, step = check_run_options(method, METHODS, step, MAX_STEP, t_max,
                                               threshold, record_every, until_rest,
                                               max_switches)
    return q0_deg, dq0, chain, t_max, threshold, step


def simulate_chain(q0_deg=(75.0, 45.0), dq0=(-5.0, -5.0), chain: Chain | None = None,
                   method: str = "events", step: float = 1e-6, t_max: float = 1.0,
                   threshold: float = 2e-3, record_every: int | None = None,
                   until_rest: bool = False, max_switches: int = 200,
                   law: RFTLaw | None = None, base: str = "pinned",
                   v0=None) -> SimulationResult:
    """Simulate a chain of n links from impact to the stopping criterion.

    Parameters
    ----------
    q0_deg, dq0 : sequence of float
        Impact angles from the vertical (degrees, each in (0, 90); [0, 90) for a free base)
        and rates (rad/s, each in [-1000, 1000]) of links 1 ... n; together (and with ``v0``
        for a free base) they must drive the tip into the bed.
    chain : Chain, optional
        The links and the bed; by default the paper's double pendulum.
    method : {"events", "euler", "heun", "rk4"}
        ``events``: the exact event-driven method (:mod:`granlib.solvers.events`; for one link the
        single pendulum's, :func:`granlib.models.single.simulate_single`).  ``euler``, ``heun``,
        ``rk4``: fixed step, Sign[V_E] at every stage; for one link only ``euler``, the
        paper's single-pendulum method with its two phases.  A free base takes ``euler``,
        ``heun`` and ``rk4`` only (:data:`BASE_METHODS`), for any n (the chain's loop).
    step : float
        Fixed step (s), in (0, 1e-4]; ignored by ``events``.
    t_max : float
        Time limit (s), in (0, 100].
    threshold : float
        Stopping criterion of a pinned chain of n >= 2 links, and of one link under the
        distributed law: every ``|q_i'|`` below it (rad/s), in (0, 1]; unused by a free base,
        whose criterion is dz_T/dt = 0.
    record_every : int, optional
        Fixed step: keep every k-th step in ``t``/``y`` (default: about 4000 points).
    until_rest : bool
        ``events``: go on past the stopping criterion to a permanent rest or t_max.
    max_switches : int
        ``events``: most regime switches before giving up (status 3).
    law : RFTLaw, optional
        The resistance: None, the paper's point force at E (Eq. 1-4); or the distributed law
        of :mod:`granlib.models.rft` over the immersed part of the last link, with the
        fixed-step methods ``euler``, ``heun``, ``rk4`` (for one link too: the chain's loop,
        the stopping criterion ``|q_1'|`` below ``threshold``).
    base : {"pinned", "free"}
        ``"pinned"``: link 1 pinned at O (the paper's chains).  ``"free"``: O free (Marghitu
        & Lee's free link, 1 ... MAX_FREE_LINKS links), the state ``(x_O, z_O, q, x_O', z_O',
        q')`` with O's displacement from impact (m, z down), and the stop the first instant
        the tip's vertical velocity dz_T/dt is zero, located inside its step by re-taking
        the step (:func:`granlib.models.fixed_step.runner`).
    v0 : pair of float, optional
        ``base="free"``: O's velocity ``(v_x, v_z)`` at impact (m/s, z down), each in [-50,
        50]; default (0, 0).  Not accepted for the pinned base.

    Returns
    -------
    SimulationResult
        ``status`` 0 (criterion met), 1 (t_max), 2 (tip left the bed), 3 (switch limit), 4
        (step limit), 5 (step too coarse), 6 (solver failure) or 7 (a joint reached the
        surface: ``extras["joint_in_bed"]`` names it, 0 for a free base's O); ``extras`` with
        per-link angle and rate extrema (``q_min_deg`` ... as lists), ``z_tip_max`` (m) and,
        for ``events``, the stop's kinds (:func:`stop_summary`); for a free base ``base``,
        ``base_displacement`` and ``base_velocity`` (O's (x, z) in m and m/s at the end),
        ``v0`` and ``tip_rate_end`` (dz_T/dt at the end, m/s: zero to round-off at a stop).
    """
    q0_deg, dq0, chain, t_max, threshold, step = check_arguments(
        q0_deg, dq0, chain, method, step, t_max, threshold, record_every, until_rest,
        max_switches, law, base, v0)
    base, v0 = check_base(base, v0)
    n = chain.n
    name = law_name(law)
    if n == 1 and name == "point" and base == "pinned":
        return _one_link(q0_deg[0], dq0[0], chain, method, step, t_max, record_every,
                         until_rest, max_switches)
    q0 = np.radians(q0_deg)
    p = chain.pack(q0)
    if name == "rft":
        p = np.concatenate([p, law.pack()])
    if base == "free":
        y0 = np.concatenate([[0.0, 0.0], q0, [v0[0], v0[1]], dq0])
    else:
        y0 = np.concatenate([q0, dq0])
    if method == "events":
        run = events.run_regimes(regime_model(p), y0, p, t_max, threshold, max_switches,
                                 until_rest)
        status = int(run["status"])
        result = SimulationResult(t=run["t"], y=run["y"], status=status,
                             stopping_time=run["stopping_time"] if status == 0 else None,
                             method=method, phases=run["phases"], steps=run["steps"],
                             sol=PiecewiseSolution(run["pieces"]))
        result.extras = _summaries(run["candidates"], p)
        result.extras["joint_in_bed"] = run["joint"]
        result.extras["switches"] = run["switches"]
        result.extras.update(stop_summary(result, p, until_rest, run["failure"],
                                          run["ended"]))
        return result
    N = coordinates(n, base)
    energy_tol = instability_tolerance(state_info(y0, p, base)[2],
                                       state_info(np.zeros(2 * N), p, base)[2])
    every = record_every or max(1, int(t_max / step) // 4000)
    status, t_end, ts, ys, steps, joint, ext = fixed_step_run(
        y0, step, t_max, p, threshold, every, METHODS[method], energy_tol, name, base)
    status = int(status)
    joint_name = "O" if base == "free" and joint == 0 else f"joint {joint}"
    reason = {0: "stopping criterion" if base == "pinned" else "the tip stopped (dz_T/dt = 0)",
              1: "t_max", 2: "tip left the bed",
              5: "step too coarse (unstable)", JOINT_IN_BED: f"{joint_name} reached the bed"}
    phases = [Phase(0.0, float(t_end), "fixed step", None, None, reason[status])]
    result = SimulationResult(t=ts, y=ys, status=status,
                         stopping_time=float(t_end) if status == 0 else None, method=method,
                         phases=phases, steps=int(steps), sol=_linear(ts, ys))
    result.extras = _summaries(np.column_stack([y0, ext, ys[:, -1]]), p, base)
    result.extras["joint_in_bed"] = int(joint) if status == JOINT_IN_BED else None
    if name == "rft":
        result.extras["law"] = law.to_dict()
    if base == "free":
        end = ys[:, -1]
        result.extras.update({
            "base": base, "v0": [float(v) for v in v0],
            "base_displacement": [float(end[0]), float(end[1])],
            "base_velocity": [float(end[N]), float(end[N + 1])],
            "tip_rate_end": float(_kernels(p, base).tip_rate(np.ascontiguousarray(end), p)),
        })
    return result


def _summaries(candidates, p, base="pinned"):
    """Per-link extremes of q (degrees) and q' (rad/s), and the deepest tip (m), over the
    candidate states (2N, k); a free base's angles are its coordinates 2 ... N - 1."""
    n = int(p[_N])
    N = coordinates(n, base)
    angles = slice(N - n, N)            # the links' angles among the coordinates
    rates = slice(2 * N - n, 2 * N)
    candidates = np.asarray(candidates, dtype=float)
    z = np.array([state_info(np.ascontiguousarray(s), p, base)[0] for s in candidates.T])
    return {
        "n_links": n,
        "q_min_deg": [math.degrees(v) for v in candidates[angles].min(axis=1)],
        "q_max_deg": [math.degrees(v) for v in candidates[angles].max(axis=1)],
        "dq_min": [float(v) for v in candidates[rates].min(axis=1)],
        "dq_max": [float(v) for v in candidates[rates].max(axis=1)],
        "z_tip_max": float(max(z.max(), 0.0)),
    }


#: Relative size of the accelerations below which a chain whose tip is held is still.
STILL_TOL = 1e-9


def stop_kind(y, p) -> str:
    """``"rest"`` if the static resistance can hold the whole chain still in the
    configuration of ``y`` (its rates set to zero), else ``"turning point"``.

    The MLCP of :func:`granlib.solvers.events.mlcp` decides whether the tip is held; for three links
    or more the links above a held tip must also be in equilibrium (no acceleration), which
    gravity generally denies them.
    """
    n = int(p[_N])
    still = np.concatenate([np.asarray(y[:n], dtype=float), np.zeros(n)])
    modes = events.mlcp(regime_model(p), still, p, (0.0, 0.0), (0, 1))
    if modes != (0.0, 0.0):
        return "turning point"
    if n <= 2:
        return "rest"
    r = regime_terms(still, p, 0.0, 0.0)
    acc = np.array([events.regime_acceleration(r, n, i) for i in range(n)])
    scale = np.abs(r[:n]).max() + 1e-300
    return "rest" if np.abs(acc).max() <= STILL_TOL * scale else "turning point"


def stop_summary(result, p, until_rest, failure=None, ended=None) -> dict:
    """What "the chain stops" means, each reading of it, for an ``events`` run.

    ``stop_kind``
        At the paper's stopping time (every ``|q_i'|`` below the threshold): ``"rest"`` or
        ``"turning point"`` (:func:`stop_kind`); None when the criterion was not met.
    ``tip_rest_time``
        The first instant the sand holds the tip still (both components of V_E held, regime
        ``"stick"``), s; None if it never does.
    ``tip_held_to_end``
        Whether the tip stays held from the start of the last ``"stick"`` regime to the end
        of the run.
    ``residual_energy``
        For a tip held to the end, the kinetic energy (J) of the links above it at the start
        of that regime: with the tip held the resistance does no work, so the linkage keeps
        it (zero for two links, whose held tip holds the whole chain).
    ``rest_time``, ``final_status`` (``until_rest`` only)
        The start of a permanent rest (two links: the regime ``"stick"``) or None, and how
        the run ended: ``ended``, the code of what ended it (``run_regimes``'s), when given.
    """
    n = int(p[_N])
    out = {"stop_kind": None, "tip_rest_time": None, "tip_held_to_end": False,
           "residual_energy": None}
    if result.stopping_time is not None:
        out["stop_kind"] = stop_kind(result.sol(result.stopping_time)[:, 0], p)
    sticks = [ph for ph in result.phases if ph.regime == "stick"]
    if sticks:
        out["tip_rest_time"] = sticks[0].start
        last = result.phases[-1]
        if last.regime == "stick":
            out["tip_held_to_end"] = True
            y = np.ascontiguousarray(result.sol(last.start)[:, 0])
            o = _kernels(p).terms(y, p)
            out["residual_energy"] = float(o[offsets(n)[7]])
    if until_rest:
        last = result.phases[-1] if result.phases else None
        at_rest = n <= 2 and last is not None and last.regime == "stick"
        out["rest_time"] = last.start if at_rest else None
        if at_rest:
            final = 0
        elif result.extras.get("joint_in_bed"):
            final = JOINT_IN_BED
        elif ended:  # what ended the run (events.run_regimes), e.g. the switch limit
            final = ended
        else:
            final = failure or (result.status if result.status != 0 else 1)
        out["final_status"] = REST_MESSAGES[final]
    return out


def _one_link(q0_deg, dq0, chain, method, step, t_max, record_every, until_rest,
              max_switches):
    """One link: the single pendulum's own methods (:mod:`granlib.models.single`), its results
    given the chain's summaries."""
    from .single import simulate_single

    model = SinglePendulum(m=chain.m[0], L=chain.L[0], d_c=chain.d_c, rho=chain.rho,
                           g=chain.g, coefficients=chain.coefficients,
                           resistance=chain.resistance)
    kwargs = dict(method=method, t_max=t_max, until_rest=until_rest,
                  max_switches=max_switches)
    if method == "euler":
        kwargs["step"] = step
        if record_every is not None:
            kwargs["record_every"] = record_every
    single = simulate_single(q0_deg, dq0, model=model, **kwargs)
    result = SimulationResult(t=single.t, y=single.y, status=single.status,
                         stopping_time=single.stopping_time, method=method,
                         phases=single.phases, steps=single.steps, sol=single.sol)
    ex = single.extras
    result.extras = {
        "n_links": 1,
        "q_min_deg": [ex["q_min_deg"]], "q_max_deg": [ex["q_max_deg"]],
        "dq_min": [ex["dq_min"]], "dq_max": [ex["dq_max"]],
        "z_tip_max": ex["z_tip_max"], "joint_in_bed": None,
        "stop_kind": ex.get("stop_kind"),
    }
    for key in ("switches", "rest_time", "final_status"):
        if key in ex:
            result.extras[key] = ex[key]
    return result


def _linear(ts, ys):
    return lambda t: np.vstack([np.interp(t, ts, row) for row in ys])
