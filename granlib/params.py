"""Validated, immutable parameter records (SI units, defaults = the paper's values).

Every value a user can give -- from Python, from the command line or from a notebook's
``parameters`` cell -- goes through the checks in this module, so the three entry points
reject bad input with the same message: the parameter's name, the value given and the
allowed range.

References
----------
The defaults are those of the paper (Lee & Marghitu, *Impact of a Planar Kinematic Chain
with Granular Matter*, The Mathematica Journal), input-data listings of the single- and
double-pendulum sections and the coefficient lists ``data1``/``data2``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields

import numpy as np

__all__ = [
    "ParameterError",
    "ResistanceCoefficients",
    "SinglePendulum",
    "DoublePendulum",
    "check_positive",
    "check_sequence",
    "check_angle_deg",
    "check_number",
    "check_range",
    "check_step",
    "check_record_every",
    "check_flag",
    "check_run_options",
    "MAX_FIXED_STEPS",
    "MAX_RECORDED",
    "PHYSICAL_RANGE",
    "COEFFICIENT_RANGE",
]


class ParameterError(ValueError):
    """A parameter outside its allowed range (a :class:`ValueError`)."""


def check_number(name: str, value) -> float:
    """Return ``value`` as a float, or raise if it is not a real number (bools excluded); a
    0-d numpy array of numbers (``np.array(30.0)``, what numpy reductions give) is one."""
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value[()]
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f"{name} must be a real number (got {value!r} of type "
                             f"{type(value).__name__})")
    try:
        value = float(value)
    except OverflowError:  # an int beyond the float range, e.g. 10**400
        raise ParameterError(f"{name} must be a finite number (got an integer of "
                             f"{len(str(abs(value)))} digits)") from None
    if not math.isfinite(value):
        raise ParameterError(f"{name} must be a finite number (got {value!r})")
    return value


def check_sequence(name: str, value, allowed: str):
    """``value`` as a list if it is an ordered sequence (a list, a tuple, a 1-d array);
    raise with ``allowed`` otherwise: a set or a dict has no order, so its values could not
    be matched to the links."""
    import collections.abc as abc

    if isinstance(value, (str, bytes)) or not (
            isinstance(value, abc.Sequence) or (isinstance(value, np.ndarray)
                                                and value.ndim == 1)):
        unordered = isinstance(value, (abc.Set, abc.Mapping, abc.MappingView))
        why = f"a {type(value).__name__}, which has no order" if unordered else repr(value)
        raise ParameterError(f"{allowed} (got {why})")
    return list(value)


def check_positive(name: str, value, upper: float | None = None) -> float:
    """Return ``value`` as a float if it is finite and in (0, upper]; raise otherwise."""
    value = check_number(name, value)
    allowed = "(0, inf)" if upper is None else f"(0, {upper:g}]"
    if value <= 0 or (upper is not None and value > upper):
        raise ParameterError(f"{name} must be in {allowed} (got {value!r})")
    return value


def check_range(name: str, value, lower: float, upper: float, unit: str = "") -> float:
    """Return ``value`` as a float if it is finite and in [lower, upper]; raise otherwise."""
    value = check_number(name, value)
    if not lower <= value <= upper:
        unit = f" {unit}" if unit else ""
        raise ParameterError(f"{name} must be in [{lower:g}, {upper:g}]{unit} (got {value!r})")
    return value


#: Most steps a fixed-step run may take (t_max / step): bounds its run time (about 10 s for
#: Euler, 30 s for RK4 on 2 cores).
MAX_FIXED_STEPS = 100_000_000

#: Most states a fixed-step run may record in ``t``/``y`` (bounds its memory).
MAX_RECORDED = 1_000_000


def check_step(name: str, step, t_max: float, upper: float) -> float:
    """Return a fixed step in [t_max / MAX_FIXED_STEPS, upper]; raise otherwise."""
    step = check_positive(name, step, upper)
    lower = t_max / MAX_FIXED_STEPS
    if step < lower:
        raise ParameterError(f"{name} must be in [{lower:g}, {upper:g}] s for t_max = "
                             f"{t_max:g} s: at most {MAX_FIXED_STEPS:.0e} fixed steps "
                             f"(got {step!r})")
    return step


def check_record_every(value, n_steps: int):
    """Return ``record_every`` (None or an integer >= 1 keeping at most MAX_RECORDED states of
    ``n_steps``); raise otherwise."""
    if value is None:
        return None
    # the upper bound: no run takes more than MAX_FIXED_STEPS steps, so a larger value records
    # nothing more, and it keeps the value a 64-bit integer for the compiled loops
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) \
            or not 1 <= value <= MAX_FIXED_STEPS:
        raise ParameterError(f"record_every must be an integer in [1, {MAX_FIXED_STEPS}] "
                             f"(got {value!r})")
    lowest = max(1, math.ceil(n_steps / MAX_RECORDED))
    if value < lowest:
        raise ParameterError(f"record_every must be in [{lowest}, {MAX_FIXED_STEPS}] for "
                             f"{n_steps} steps: at most {MAX_RECORDED:.0e} recorded states "
                             f"(got {value!r})")
    return int(value)


def check_run_options(method, fixed_step_methods, step, max_step, t_max, threshold,
                      record_every=None, until_rest=False, max_switches=200):
    """The options every model's run shares, checked: ``(t_max, threshold, step)``.

    ``t_max`` in (0, 100] s, ``threshold`` in (0, 1] rad/s, ``step`` in (0, ``max_step``]
    s (for the fixed-step methods also at most ``t_max``; ``events`` ignores it but refuses
    what they would refuse), ``record_every`` a count of steps, ``until_rest`` a flag for
    ``events`` only, ``max_switches`` in [1, MAX_SWITCHES].  Raises
    :class:`ParameterError` naming the first bad one.
    """
    t_max = check_positive("t_max", t_max, 100.0)
    threshold = check_positive("threshold", threshold, 1.0)
    if method in fixed_step_methods:
        step = check_step("step", step, t_max, max_step)
        check_record_every(record_every, math.ceil(t_max / step))
    else:
        # events ignores the step, but a value the fixed-step methods refuse is refused too
        step = check_positive("step", step, max_step)
        check_record_every(record_every, 1)
    until_rest = check_flag("until_rest", until_rest)
    check_count("max_switches", max_switches, 1, MAX_SWITCHES)
    if until_rest and method != "events":
        raise ParameterError("until_rest needs method 'events' (the general sign logic is "
                             "event-driven)")
    return t_max, threshold, step


#: Most regime switches an event-driven run may make before it ends with status 3.
MAX_SWITCHES = 100_000


def check_count(name: str, value, lowest: int, highest: int) -> int:
    """Return ``value`` if it is an integer (not a bool) in [lowest, highest]; raise otherwise."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) \
            or not lowest <= value <= highest:
        raise ParameterError(f"{name} must be an integer in [{lowest}, {highest}] "
                             f"(got {value!r})")
    return int(value)


def check_flag(name: str, value) -> bool:
    """Return ``value`` if it is a bool; raise otherwise (a string "no" is truthy)."""
    if not isinstance(value, (bool, np.bool_)):
        raise ParameterError(f"{name} must be True or False (got {value!r})")
    return bool(value)


def check_angle_deg(name: str, value) -> float:
    """Return an impact angle in degrees if it lies in the open interval (0, 90)."""
    value = check_number(name, value)
    if not 0.0 < value < 90.0:
        raise ParameterError(f"{name} must be in (0, 90) degrees (got {value!r})")
    return value


@dataclass(frozen=True)
class ResistanceCoefficients:
    """Coefficients of the granular resistance force, Eq. (1)-(4) of the paper.

    Parameters
    ----------
    beta : float
        Drag coefficient beta of Eq. (1)-(2) (kg/m^3).
    eta_h : float
        Horizontal static coefficient eta_h of Eq. (3) (dimensionless).
    eta_v_plunge, lambda_plunge : float
        eta_v and lambda of Eq. (4) while the application point moves down, V_Ez > 0
        (the paper's list ``data1``).
    eta_v_withdraw, lambda_withdraw : float
        eta_v and lambda of Eq. (4) while it moves up, V_Ez < 0 (list ``data2``).

    Examples
    --------
    >>> from granlib.params import ResistanceCoefficients, SinglePendulum
    >>> ResistanceCoefficients().beta
    1569.7
    >>> rod = SinglePendulum(coefficients=ResistanceCoefficients(beta=1200.0))
    >>> rod.coefficients.beta, rod.coefficients.eta_h
    (1200.0, 2.43)
    """

    beta: float = 1569.7
    eta_h: float = 2.43
    eta_v_plunge: float = 10.0
    lambda_plunge: float = 1.4
    eta_v_withdraw: float = 0.5
    lambda_withdraw: float = 1.7

    def __post_init__(self):
        for f in fields(self):
            lower, upper = COEFFICIENT_RANGE[f.name]
            object.__setattr__(self, f.name, check_range(f.name, getattr(self, f.name), lower,
                                                         upper, _UNITS.get(f.name, "")))

    def as_array(self) -> np.ndarray:
        """The six coefficients in declaration order (the layout the compiled kernels use)."""
        return np.array([getattr(self, f.name) for f in fields(self)], dtype=float)


#: Allowed range [lower, upper] of each physical parameter (SI units).  The upper bounds catch a
#: typo (a mass of 1e30 kg); the lower bounds keep the model's arithmetic in normal floats:
#: below them products such as m L^2 underflow (a mass of 5e-324 kg or a length of 1e-300 m
#: divide by zero).  Within them every run ends with a status (tests/test_reliability.py).
PHYSICAL_RANGE = {"m": (1e-6, 1e6), "m1": (1e-6, 1e6), "m2": (1e-6, 1e6),
                  "L": (1e-4, 100.0), "L1": (1e-4, 100.0), "L2": (1e-4, 100.0),
                  "d_c": (1e-6, 10.0), "rho": (1e-3, 1e5), "g": (1e-3, 1e3)}
_SANE_UPPER = {name: upper for name, (_, upper) in PHYSICAL_RANGE.items()}
_UNITS = {"m": "kg", "m1": "kg", "m2": "kg", "L": "m", "L1": "m", "L2": "m", "d_c": "m",
          "rho": "kg/m^3", "g": "m/s^2", "beta": "kg/m^3"}

#: Allowed range of each resistance coefficient: a drag of 1e50 kg/m^3 overflows the force to
#: inf/NaN inside the adaptive solver; 1e12 (already so stiff that the evaluation budget ends
#: the run) is the largest accepted.
COEFFICIENT_RANGE = {"beta": (1e-12, 1e12), "eta_h": (1e-12, 1e12),
                     "eta_v_plunge": (1e-12, 1e12), "lambda_plunge": (1e-12, 1e3),
                     "eta_v_withdraw": (1e-12, 1e12), "lambda_withdraw": (1e-12, 1e3)}


class _ChainRecord:
    """Validation and packing shared by the two model records: every name in ``_PHYSICAL`` is
    a finite positive float below its sane bound."""

    _PHYSICAL: tuple = ()

    def __post_init__(self):
        for name in self._PHYSICAL:
            lower, upper = PHYSICAL_RANGE[name]
            object.__setattr__(self, name, check_range(name, getattr(self, name), lower, upper,
                                                       _UNITS[name]))
        if not isinstance(self.coefficients, ResistanceCoefficients):
            raise ParameterError("coefficients must be a ResistanceCoefficients record")
        if not isinstance(self.resistance, bool):
            raise ParameterError(f"resistance must be True or False (got {self.resistance!r})")

    def as_array(self) -> np.ndarray:
        """The physical parameters in declaration order, then 1.0/0.0 for ``resistance``, then
        the six coefficients: the layout the compiled kernels index."""
        return np.concatenate([[getattr(self, n) for n in self._PHYSICAL],
                               [1.0 if self.resistance else 0.0],
                               self.coefficients.as_array()])

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class SinglePendulum(_ChainRecord):
    """A uniform rod of mass ``m`` and length ``L`` pivoted at O, striking the bed.

    Parameters
    ----------
    m : float
        Mass of the rod (kg).
    L : float
        Length of the rod (m).
    d_c : float
        Diameter of the rod (m); also the lateral dimension ``l`` of Eq. (4).
    rho : float
        Density of the granular medium (kg/m^3).
    g : float
        Gravitational acceleration (m/s^2).
    coefficients : ResistanceCoefficients
        The resistance-force coefficients.
    resistance : bool
        If False the bed exerts no force (used to test the conservative dynamics).

    Examples
    --------
    The paper's rod, a heavier one, and a value outside its range:

    >>> from granlib.params import SinglePendulum
    >>> SinglePendulum().m, SinglePendulum(m=5.0).m
    (10.0, 5.0)
    >>> SinglePendulum(m=-1.0)
    Traceback (most recent call last):
    ...
    granlib.params.ParameterError: m must be in [1e-06, 1e+06] kg (got -1.0)
    """

    m: float = 10.0
    L: float = 0.5
    d_c: float = 0.0254
    rho: float = 2460.0
    g: float = 9.8
    coefficients: ResistanceCoefficients = field(default_factory=ResistanceCoefficients)
    resistance: bool = True

    _PHYSICAL = ("m", "L", "d_c", "rho", "g")  # as_array: these, on, six coefficients


@dataclass(frozen=True)
class DoublePendulum(_ChainRecord):
    """Two uniform links: link 1 (``m1``, ``L1``) pivoted at O, link 2 (``m2``, ``L2``,
    diameter ``d_c``) hinged to it at A; link 2 strikes the bed.

    Parameters
    ----------
    m1, m2 : float
        Masses of the links (kg).
    L1, L2 : float
        Lengths of the links (m).
    d_c : float
        Diameter of link 2 (m); also the lateral dimension of Eq. (4).
    rho : float
        Density of the granular medium (kg/m^3).
    g : float
        Gravitational acceleration (m/s^2).
    coefficients : ResistanceCoefficients
        The resistance-force coefficients.
    resistance : bool
        If False the bed exerts no force.
    """

    m1: float = 1.0
    m2: float = 1.0
    L1: float = 0.3
    L2: float = 0.5
    d_c: float = 0.0254
    rho: float = 2460.0
    g: float = 9.8
    coefficients: ResistanceCoefficients = field(default_factory=ResistanceCoefficients)
    resistance: bool = True

    _PHYSICAL = ("m1", "m2", "L1", "L2", "d_c", "rho", "g")
