r"""What every model's methods share: result records, status messages, steps and guards.

* the result records (:class:`SimulationResult`, :class:`Phase`, :class:`PiecewiseSolution`)
  and the words of each run status (:data:`STATUS_MESSAGES`; :data:`REST_MESSAGES` for a
  run followed to rest);
* the fixed-step steps, explicit Euler and classical RK4 (below);
* the guards around the adaptive solvers, scipy's (:func:`guarded_solve_ivp`) and the compiled
  DOP853 (:func:`guarded_solve_compiled`): a budget of right-hand-side evaluations, a failure
  as a status, never an exception;
* the scans for a crossing that falls within one solver step (:func:`missed_crossing`,
  :func:`missed_crossing_compiled`, and :func:`scan_piece`, which picks the one of the solver
  a piece was computed by) and the fixed-step runs' energy check.

A step function (:func:`make_euler_step`, :func:`make_rk4_step`) is built around a
right-hand side ``f(t, y, p, s1, s2)`` (``p`` the packed parameters, ``s1, s2`` two signs, the
shape of the pendulums' right-hand sides), compiled with numba and cached on disk; the loop
that drives it is the model's.  The single pendulum's Euler runs on the first; the double
pendulum's loop takes fused scalar steps (its RK4 tested bit for bit against the second), and
the chain's loop has its own (:mod:`granlib.models.fixed_step`).

Tableaux
--------
Explicit Euler: :math:`y_{n+1} = y_n + h f(t_n, y_n)` (Euler, 1768); order 1.

Classical Runge-Kutta (Kutta, 1901), order 4, Butcher tableau

.. math::

    \begin{aligned}
    c &= (0, \tfrac12, \tfrac12, 1), \\
    a_{21} &= a_{32} = \tfrac12,\quad a_{43} = 1, \\
    b &= (\tfrac16, \tfrac13, \tfrac13, \tfrac16).
    \end{aligned}
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np
from numba.extending import register_jitable

from .compile_cache import jit  # the one home of jit (numba.njit(cache=True), keyed alike)

__all__ = ["RK4_TABLEAU", "make_euler_step", "make_rk4_step", "Phase", "SimulationResult",
           "PiecewiseSolution", "event", "STATUS_MESSAGES", "REST_MESSAGES",
           "JOINT_IN_BED", "CountedRHS", "StepBudgetExceeded", "MAX_RHS_EVALUATIONS",
           "guarded_solve_ivp", "guarded_solve_compiled",
           "missed_crossing", "missed_crossing_compiled", "scan_piece", "trimmed", "track_extremes",
           "instability_tolerance", "ENERGY_CHECK_EVERY", "ENERGY_RISE_TOL", "SURFACE_TOL",
           "put_column"]

#: Classical RK4 tableau ``(A, b, c)``; the compiled step below implements exactly this.
RK4_TABLEAU = (
    np.array([[0.0, 0.0, 0.0, 0.0], [0.5, 0.0, 0.0, 0.0], [0.0, 0.5, 0.0, 0.0],
              [0.0, 0.0, 1.0, 0.0]]),
    np.array([1 / 6, 1 / 3, 1 / 3, 1 / 6]),
    np.array([0.0, 0.5, 0.5, 1.0]),
)


def _named(func, rhs, kind):
    # numba names its cache files after the qualified name: give every closure its own, so two
    # right-hand sides never share (and overwrite) one cache entry.
    func.__qualname__ = func.__name__ = f"{kind}_{rhs.__name__}"
    return jit(func)


def make_euler_step(rhs):
    """Compiled explicit-Euler step ``step(t, y, h, p, s1, s2) -> y_next`` for ``rhs``."""

    def step(t, y, h, p, s1, s2):
        return y + h * rhs(t, y, p, s1, s2)

    return _named(step, rhs, "euler_step")


def make_rk4_step(rhs):
    """Compiled classical RK4 step ``step(t, y, h, p, s1, s2) -> y_next`` for ``rhs``.

    ``s1, s2`` are passed to every stage unchanged; a right-hand side that evaluates
    ``sign()`` itself (the paper's double-pendulum method) ignores them.
    """

    def step(t, y, h, p, s1, s2):
        k1 = rhs(t, y, p, s1, s2)
        k2 = rhs(t + 0.5 * h, y + 0.5 * h * k1, p, s1, s2)
        k3 = rhs(t + 0.5 * h, y + 0.5 * h * k2, p, s1, s2)
        k4 = rhs(t + h, y + h * k3, p, s1, s2)
        return y + h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0

    return _named(step, rhs, "rk4_step")


@register_jitable
def put_column(a, k, y):
    """``a[:, k] = y`` as a loop: numba compiles a slice assignment slowly (~0.4 s of CPU each
    on a fresh install, and the fixed-step loops have a dozen), a loop in a few ms; a copy
    either way.  Not inlined (inlining costs compile time too): the loops call it to record a
    state, not at every step."""
    for r in range(y.size):
        a[r, k] = y[r]


# inlined as numba IR before typing (not a typed overload's inlining, which retypes the caller
# at each call site: granlib.models.double says more)
@numba.njit(inline="always")
def track_extremes(y, z, ext, z_best):
    """Keep in ``ext`` (m, 2m + 1) the states of smallest and largest ``y[j]`` (columns 2j,
    2j + 1) and of the deepest tip (column 2m) seen so far; ``z`` is the tip depth of ``y``,
    ``z_best`` the deepest so far.  Returns the new deepest depth.  The fixed-step loops of
    every model call it at every step."""
    m = y.size
    # (copies as loops: a slice assignment compiles slowly; not put_column, whose call at
    # every step of a monotonic stretch would cost run time)
    for j in range(m):
        if y[j] < ext[j, 2 * j]:
            for r in range(m):
                ext[r, 2 * j] = y[r]
        if y[j] > ext[j, 2 * j + 1]:
            for r in range(m):
                ext[r, 2 * j + 1] = y[r]
    if z > z_best:
        for r in range(m):
            ext[r, 2 * m] = y[r]
    return max(z, z_best)  # (no rebinding inside a branch: the function is inlined)


#: Fixed-step runs check the mechanical energy every this many steps (and at every end).
ENERGY_CHECK_EVERY = 16

#: A fixed-step solution whose mechanical energy rises by more than this fraction of the
#: largest kinetic energy the motion can have (E(impact) - E(hanging at rest)) above its own
#: running minimum has gone unstable: the resistance only dissipates (the energy chapter's
#: property), and a stable explicit step drifts by O(h^2) of that per step -- under 2 % over a
#: whole run at the largest step accepted.
ENERGY_RISE_TOL = 0.05


def instability_tolerance(energy_at_impact, energy_hanging):
    """The rise of mechanical energy (J) that marks an unstable fixed-step run:
    :data:`ENERGY_RISE_TOL` of E(impact) - E(hanging at rest), the largest kinetic energy
    the motion can ever have."""
    return ENERGY_RISE_TOL * max(float(energy_at_impact) - float(energy_hanging), 1e-300)


#: Height above the bed's surface, relative to the model's length, past which the tip has left
#: (at impact it is on the surface: a run too short to move must not count as an exit).
SURFACE_TOL = 1e-14


def event(fun, direction, terminal=True):
    """Mark ``fun(t, y, *args)`` as a solve_ivp event (scipy's protocol: attributes)."""
    fun.terminal = terminal
    fun.direction = direction
    return fun


class PiecewiseSolution:
    """Dense output over consecutive regimes: ``sol(t)`` returns ``y`` (n, len(t)).

    ``pieces`` is a list of ``(t0, t1, callable)``; times before the first piece or after the
    last are given to the first or last piece.
    """

    def __init__(self, pieces):
        self.pieces = pieces

    def __call__(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = None
        for i, (a, b, f) in enumerate(self.pieces):
            last = i == len(self.pieces) - 1
            mask = (t >= a) & ((t <= b) if last else (t < b))
            if i == 0:
                mask |= t < a
            if last:
                mask |= t > b
            if mask.any():
                values = np.asarray(f(t[mask]))
                if out is None:
                    out = np.empty((values.shape[0], t.size))
                out[:, mask] = values
        return out


@dataclass(frozen=True)
class Phase:
    """One smooth regime of a simulated motion.

    ``regime`` names it (e.g. ``"plunging"``, ``"withdrawing"``, ``"sliding z"``); ``sgn_x`` and
    ``sgn_z`` are the signs of V_Ex, V_Ez assumed in it (0 = held at zero; None for a
    fixed-step run, whose signs are evaluated at every stage); ``end_reason`` says what ended
    it.
    """

    start: float
    end: float
    regime: str
    sgn_x: float | None
    sgn_z: float | None
    end_reason: str

    def to_dict(self) -> dict:
        return {"start": self.start, "end": self.end, "regime": self.regime,
                "sgn_x": self.sgn_x, "sgn_z": self.sgn_z, "end_reason": self.end_reason}


#: Status codes of :class:`SimulationResult` (scipy-like: 0 = success).
STATUS_MESSAGES = {
    0: "stopping criterion met",
    1: "t_max reached before the stopping criterion",
    2: "the tip left the bed before the stopping criterion",
    3: "maximum number of regime switches reached",
    4: "maximum number of steps reached",
    5: "the fixed step is too coarse for these parameters: the solution went unstable "
       "(it gained mechanical energy, which the resistance cannot give, or became non-finite)",
    6: "the adaptive solver failed: the equations became too stiff or singular",
    7: "a joint above the tip reached the bed's surface (the model covers the last link's "
       "immersed part only)",
}

#: Status of a run that ended because a joint above the tip reached the bed's surface.
JOINT_IN_BED = 7

#: Most right-hand-side evaluations an event-driven run may spend (all regimes together); a
#: paper case takes a few hundred, so only a pathologically stiff parameter set reaches it.
MAX_RHS_EVALUATIONS = 200_000


class _FailedSolve:
    """Stands in for solve_ivp's result when a regime could not be integrated: no step taken,
    no event, the state frozen at the regime's start."""

    def __init__(self, t0, y0, n_events):
        y0 = np.asarray(y0, dtype=float)
        self.t = np.array([float(t0)])
        self.y = y0[:, None].copy()
        self.t_events = [np.empty(0) for _ in range(n_events)]
        self.y_events = [np.empty((0, y0.size)) for _ in range(n_events)]
        self.sol = lambda t, y0=y0: np.repeat(y0[:, None], np.size(t), axis=1)
        self.status = -1


def guarded_solve_ivp(fun, t_span, y0, events, args, **options):
    """``solve_ivp`` that never raises nor runs unbounded: returns ``(sol, status)``.

    ``fun`` is a :class:`CountedRHS`; ``status`` is None on success, 4 when the run's budget of
    right-hand-side evaluations ran out, 6 when the solver failed (step size underflow, a
    non-finite derivative).  On failure ``sol`` is a stand-in holding only the initial state,
    so the regime ends where it began.
    """
    from scipy.integrate import solve_ivp

    try:
        with np.errstate(all="ignore"):
            sol = solve_ivp(fun, t_span, y0, events=events, args=args, dense_output=True,
                            **options)
    except StepBudgetExceeded:
        return _FailedSolve(t_span[0], y0, len(events)), 4
    except ValueError as exc:
        # an event's root finder (brentq) refuses a NaN it met in the right-hand side: the
        # equations overflowed, a solver failure like any other
        if "NaN" not in str(exc) and "finite" not in str(exc):
            raise
        return _FailedSolve(t_span[0], y0, len(events)), 6
    if sol.status == -1 or not np.all(np.isfinite(sol.y)):
        return _FailedSolve(t_span[0], y0, len(events)), 6
    return sol, None


def guarded_solve_compiled(rhs, t_span, y0, args, events, directions, terminal, rtol, atol,
                           budget):
    """The compiled DOP853 (:func:`granlib.solvers.dopri.solve`) under :func:`guarded_solve_ivp`'s
    contract: ``(sol, status, nfev)``, ``status`` None on success, 4 when the ``budget`` of
    right-hand-side evaluations ran out, 6 when the solver failed or the solution is not finite
    (``sol`` then a stand-in holding only the initial state); ``nfev`` the evaluations used.
    One smooth piece of the single pendulum's phases and of the regimes of
    :mod:`granlib.solvers.events` alike."""
    from .dopri import solve

    with np.errstate(all="ignore"):
        sol = solve(rhs, t_span, y0, args, events, directions, terminal, rtol=rtol, atol=atol,
                    max_nfev=max(budget, 1))
    if sol.status == -2:
        return _FailedSolve(t_span[0], y0, len(directions)), 4, sol.nfev
    if sol.status < 0 or not np.all(np.isfinite(sol.y)):
        return _FailedSolve(t_span[0], y0, len(directions)), 6, sol.nfev
    return sol, None, sol.nfev


def trimmed(sol, t_end, y_end):
    """solve_ivp's output points of a regime cut at its end ``(t_end, y_end)``: ``(t, y)``
    with ``t_end`` as the last point (an event ends the regime inside the last solver step)."""
    t = np.append(sol.t[sol.t < t_end], t_end)
    return t, np.column_stack([sol.y[:, : t.size - 1], y_end])


#: Samples per solver step at which :func:`missed_crossing` checks a regime's assumptions.
SCAN_SAMPLES = 16


#: Sub-samples of the first sampled interval of a regime searched for its allowed side (see
#: :func:`_crossing`).
START_SAMPLES = 64


def _crossing(f, t0, prev, s, tol):
    """Where ``f`` (allowed side ``f >= -tol``, ``f(s) < -tol``) crossed out on ``(prev, s]``,
    or None for the regime's own start.

    From an allowed sample (``f(prev) > 0``) the crossing is bracketed.  At ``prev = t0``, the
    regime's start, ``f`` is zero up to the round-off of the switch state and may have either
    sign; a component that then moves to its allowed side and back out before the first sample
    (a quick reversal right after the switch) crossed out *inside* ``(t0, s)``: the interval is
    searched on :data:`START_SAMPLES` sub-samples for the allowed side, and the crossing after
    the last allowed one is located.  None when the whole interval stays out: the round-off at
    the start, which the scan steps over.
    """
    from scipy.optimize import brentq  # here: scipy.optimize takes 0.2 s

    def root(a, b):
        return brentq(f, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps)

    if f(prev) > 0.0:
        return root(prev, s)
    if prev > t0:
        return prev  # within tol of zero at the last allowed sample
    last, first_out = None, s
    for u in np.linspace(t0, s, START_SAMPLES + 1)[1:-1]:
        value = f(u)
        if value > 0.0:
            last, first_out = u, s
        elif value < -tol and last is not None and first_out == s:
            first_out = u
    if last is None:
        return None
    # the first sub-sample out after the last allowed one brackets the crossing
    return root(last, first_out)


def missed_crossing(sol, t0, t_end, checks, tol=1e-12, samples=SCAN_SAMPLES):
    """A crossing solve_ivp's events cannot see, on ``(t0, t_end]``.

    solve_ivp finds an event from the signs of its function at the two ends of a solver step,
    so a function that leaves its allowed side and comes back within one step (a velocity
    component of E reversing right after a switch, the tip rising through the surface and
    sinking back) goes unseen and the regime runs on with the wrong force law.  The dense
    output is sampled ``samples`` times in every step; ``checks`` is a list of
    ``(g, label)`` with ``g(y) >= 0`` on the allowed side.  The first sample where some
    ``g < -tol`` brackets the crossing, located with brentq.  Returns ``(t, y, label)`` or None.
    """
    at = lambda s: np.asarray(sol.sol(s), dtype=float).reshape(-1)  # noqa: E731
    knots = np.append(sol.t[(sol.t > t0) & (sol.t < t_end)], t_end)
    prev = t0
    for a, b in zip(np.append(t0, knots[:-1]), knots, strict=True):
        times = np.linspace(a, b, samples + 1)[1:]
        states = np.ascontiguousarray(np.asarray(sol.sol(times), dtype=float).T)
        for s, y in zip(times, states, strict=True):
            for g, label in checks:
                if g(y) < -tol:
                    f = lambda u, g=g: g(at(u))  # noqa: E731
                    root = _crossing(f, t0, prev, s, tol)
                    if root is None or root <= t0:
                        continue  # the regime's own start: round-off of the switch state
                    return float(root), at(root), label
            prev = s
    return None


def scan_piece(sol, t0, t_end, checks, compiled=None, tol=1e-12):
    """The missed-crossing scan of one smooth piece on whichever solver computed it: ``checks``
    are ``(index, sign, offset, g, label)`` (:func:`missed_crossing_compiled`'s); ``compiled``
    is ``(events_fn, args, n_events)`` for a piece of the compiled DOP853, whose samples are
    scanned with its compiled event function, or None for solve_ivp's, scanned with the
    ``g``'s (:func:`missed_crossing`).  Returns ``(t, y, label)`` or None."""
    if compiled is not None:
        events_fn, args, n_events = compiled
        return missed_crossing_compiled(sol, t0, t_end, events_fn, args, n_events, checks,
                                        tol=tol)
    return missed_crossing(sol, t0, t_end, [c[3:] for c in checks], tol=tol)


def missed_crossing_compiled(sol, t0, t_end, events_fn, args, n_events, checks, tol=1e-12,
                             samples=SCAN_SAMPLES):
    """:func:`missed_crossing` for a :class:`granlib.solvers.dopri.DopriResult`, the samples scanned
    in compiled code.

    ``events_fn(t, y, args, out)`` is the regime's compiled event function (``n_events``
    values); each check is ``(index, sign, offset, g, label)``: the allowed side is
    ``sign * out[index] - offset >= -tol``, and ``g(y)``, the same function in Python, locates
    the crossing (brentq, as :func:`missed_crossing` does).  Returns ``(t, y, label)`` or
    None.
    """
    from .dopri import compiled, scan_checks

    d = sol.sol
    if d.n_segments == 0:
        return None
    fn = compiled(events_fn)
    idx = np.array([c[0] for c in checks], dtype=np.int64)
    sign = np.array([c[1] for c in checks], dtype=float)
    offset = np.array([c[2] for c in checks], dtype=float)
    at = lambda u: np.asarray(d(u), dtype=float).reshape(-1)  # noqa: E731
    seg, j, c = 0, 1, 0
    while True:
        found, seg, j, c, prev, s = scan_checks(fn, d.ts, d.ys, d.hs, d.F, float(t0), float(t_end),
                                         samples, args, idx, sign, offset, float(tol), seg,
                                         j, c, n_events)
        if not found:
            return None
        g, label = checks[c][3], checks[c][4]
        f = lambda u, g=g: g(at(u))  # noqa: E731
        root = _crossing(f, float(t0), prev, s, tol)
        if root is not None and root > t0:
            return float(root), at(root), label
        c += 1  # the regime's own start (round-off of the switch state): scan on


class StepBudgetExceeded(Exception):
    """Raised by :class:`CountedRHS` when a run has used up its evaluations."""


class CountedRHS:
    """A right-hand side that counts its calls and raises :class:`StepBudgetExceeded` past
    ``budget`` (shared by every regime of one run), so no solve_ivp call can run unbounded."""

    def __init__(self, fun, budget=None):
        self.fun = fun
        self.calls = 0
        self.budget = MAX_RHS_EVALUATIONS if budget is None else budget

    def __call__(self, t, y, *args):
        self.calls += 1
        if self.calls > self.budget:
            raise StepBudgetExceeded
        return self.fun(t, y, *args)


#: How a run continued past the stopping time (``until_rest``) ended.
REST_MESSAGES = {
    0: "at rest (held by the static resistance)",
    1: "t_max reached before rest",
    2: "the tip left the bed before rest",
    3: "maximum number of regime switches reached before rest",
    4: "maximum number of steps reached before rest",
    6: "the adaptive solver failed before rest",
    7: "a joint reached the bed before rest",
}


@dataclass
class SimulationResult:
    """Outcome of a simulation, shaped like scipy's ``OdeResult``.

    Attributes
    ----------
    t : ndarray (n_points,)
        Output times (s).
    y : ndarray (n_states, n_points)
        States at ``t``: angles (rad) then angular velocities (rad/s).
    status : int
        0 stopping criterion met; 1 t_max reached; 2 tip left the bed; 3 regime-switch limit;
        4 step limit; 5 fixed step too coarse (non-finite state); 6 adaptive solver failure
        (see ``STATUS_MESSAGES``).
    message : str
        Human-readable ``status``.
    stopping_time : float or None
        The paper's stopping time (s), None when ``status != 0``.
    method : str
        ``"events"``, ``"euler"`` or ``"rk4"``.
    phases : list of Phase
        Smooth regimes in order.
    steps : int
        Integrator steps taken (fixed-step: steps; adaptive: accepted steps over all phases).
    sol : callable or None
        ``sol(t) -> y`` on ``[0, t_end]`` (dense output), when the method provides it.
    extras : dict
        Model-specific summaries (extreme angles and rates, maximum tip depth, ...).
    """

    t: np.ndarray
    y: np.ndarray
    status: int
    stopping_time: float | None
    method: str
    phases: list = field(default_factory=list)
    steps: int = 0
    sol: object = None
    extras: dict = field(default_factory=dict)

    @property
    def message(self) -> str:
        return STATUS_MESSAGES[self.status]

    @property
    def success(self) -> bool:
        return self.status == 0
