"""Sensitivity of the stopping time to the resistance coefficients.

The coefficients beta, eta_h, eta_v and lambda were fitted on other bodies and media (the
paper's references), so how much the stopping time depends on each matters.  For one case of
the single pendulum, the double pendulum or the chain and each of the six coefficients
(eta_v and lambda plunging and withdrawing), :func:`coefficient_sensitivity` gives the
stopping time at a relative change of -/+ ``spread`` (the bars of a tornado chart) and the
local elasticity ``(c / t_stop) d t_stop / d c`` by a central difference of the exact
(event-driven) solution.

A perturbed run may end without a stopping time (the tip leaves the bed, ``t_max`` comes
first, the evaluation budget runs out): its time is then None and the reason is kept in
:attr:`Sensitivity.outcomes`, so a map of sensitivities never aborts on one case.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..params import ParameterError, check_positive
from .cases import CHAIN_INPUTS, COEFFICIENTS, INPUTS, run_case

__all__ = ["Sensitivity", "NoStoppingTime", "coefficient_sensitivity"]


class NoStoppingTime(ParameterError):
    """The nominal case has no stopping time, so there is nothing to be sensitive about.

    ``summary`` is the nominal run's ``--json`` summary (``status``, ``message`` ...).
    """

    def __init__(self, message, summary):
        super().__init__(message)
        self.summary = summary


@dataclass(frozen=True)
class Sensitivity:
    """Response of the stopping time (s) to one coefficient.

    ``t_low``, ``t_high`` and ``elasticity`` are None where a perturbed run has no stopping
    time; ``outcomes`` then maps the run (``"low"``, ``"high"``, ``"minus"``, ``"plus"``:
    -spread, +spread, -rel_step, +rel_step) to its status message.

    Attributes
    ----------
    name : str
        The coefficient's field of :class:`~granlib.params.ResistanceCoefficients`.
    value : float
        Its nominal value (the coefficient's unit: kg/m^3 for ``beta``, none for the others).
    t_nominal : float
        Stopping time at the nominal value (s).
    t_low, t_high : float or None
        Stopping times at ``value * (1 - spread)`` and ``value * (1 + spread)`` (s).
    elasticity : float or None
        ``(c / t) dt/dc`` (dimensionless), by a central difference.
    outcomes : dict
        Run (``"low"``, ``"high"``, ``"minus"``, ``"plus"``) -> status message, for the runs
        without a stopping time.
    """

    name: str
    value: float
    t_nominal: float
    t_low: float | None
    t_high: float | None
    elasticity: float | None
    outcomes: dict = field(default_factory=dict)

    @property
    def swing(self) -> float | None:
        """``|t_high - t_low|`` (s): the length of the tornado bar (None if a bar end is
        missing)."""
        if self.t_low is None or self.t_high is None:
            return None
        return abs(self.t_high - self.t_low)


def _stop(kind, inputs):
    """``(stopping time or None, summary)`` of the exact solution of one case."""
    _, summary = run_case(kind, inputs, method="events")
    return summary["stopping_time"], summary


def coefficient_sensitivity(kind: str, inputs: dict | None = None, spread: float = 0.2,
                            rel_step: float = 1e-4, names=tuple(COEFFICIENTS)):
    """Sensitivities of the stopping time of one case to each coefficient.

    Parameters
    ----------
    kind : {"single", "double", "chain"}
        Which model.
    inputs : dict, optional
        The case (input names as in :data:`granlib.studies.cases.INPUTS`, or
        :data:`granlib.studies.cases.CHAIN_INPUTS` and the lists ``q0``, ``dq0``, ``m``, ``L`` of
        the chain); defaults are the paper's.
    spread : float
        Relative change for the tornado bars, in (0, 0.9].
    rel_step : float
        Relative step of the central difference, in (0, 0.01].

    Returns
    -------
    list of Sensitivity
        Sorted by decreasing swing; coefficients whose bar is incomplete come last.

    Raises
    ------
    NoStoppingTime
        If the nominal case itself has no stopping time (its summary is attached).

    Examples
    --------
    The coefficient the paper's fastest single-pendulum impact depends on most:

    >>> from granlib.studies.sensitivity import coefficient_sensitivity
    >>> most = coefficient_sensitivity("single", {"dq0": -3.0})[0]
    >>> print(most.name, f"{most.elasticity:+.3f}")
    eta_h -0.037
    """
    if kind not in (*INPUTS, "chain"):
        raise ParameterError(f"kind must be 'single', 'double' or 'chain' (got {kind!r})")
    spread = check_positive("spread", spread, 0.9)
    rel_step = check_positive("rel_step", rel_step, 0.01)
    inputs = dict(inputs or {})
    table = CHAIN_INPUTS if kind == "chain" else INPUTS[kind]
    base = {n: d for n, (d, _) in table.items()} | inputs
    for name in names:
        if name not in COEFFICIENTS:
            raise ParameterError(f"unknown coefficient {name!r}; expected one of "
                                 f"{', '.join(COEFFICIENTS)}")
    t0, summary = _stop(kind, inputs)
    if t0 is None:
        raise NoStoppingTime(f"no stopping time for {inputs}: {summary['message']}", summary)
    out = []
    for name in names:
        c = base[name]
        times, outcomes = {}, {}
        for label, factor in (("low", 1 - spread), ("high", 1 + spread),
                              ("minus", 1 - rel_step), ("plus", 1 + rel_step)):
            times[label], s = _stop(kind, inputs | {name: c * factor})
            if times[label] is None:
                outcomes[label] = s["message"]
        elasticity = None
        if times["minus"] is not None and times["plus"] is not None:
            derivative = (times["plus"] - times["minus"]) / (2 * rel_step * c)
            elasticity = derivative * c / t0
        out.append(Sensitivity(name, c, t0, times["low"], times["high"], elasticity, outcomes))
    return sorted(out, key=lambda s: (s.swing is None, -(s.swing or 0.0)))
