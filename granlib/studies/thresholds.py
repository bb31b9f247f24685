"""Critical impact speeds, found by bisection on how a run ends.

Above some impact speed the single pendulum's rod swings through the bed and out on the far
side before its angular velocity vanishes: the run ends with status 2 (the tip left the bed)
and the paper's stopping time does not exist.  A sweep over a grid of rates sees that speed
only to the grid's spacing; :func:`exit_speed` brackets it to a stated tolerance.
"""

from __future__ import annotations

import math

from ..params import ParameterError

__all__ = ["exit_speed", "LEFT_BED"]

#: The status of a run whose tip left the bed before the stopping criterion.
LEFT_BED = 2


def exit_speed(inputs: dict, fastest: float = 5.0, slowest: float = 0.01,
               tol: float = 1e-4) -> float | None:
    """The impact speed (rad/s) from which the single pendulum's rod leaves the bed.

    Bisection on the outcome of the exact solution: at ``fastest`` the rod must leave the bed
    (status 2), at ``slowest`` it must not; the bracket is halved until it is narrower than
    ``tol``, and its midpoint is returned.  The outcome is assumed to change once in the
    bracket (it does over the book's sweeps: a faster rod swings further).

    Parameters
    ----------
    inputs : dict
        The single pendulum's case as :func:`granlib.studies.cases.run_case` takes it (``q0``, the
        rod, the bed, the coefficients; defaults for what is missing), without ``dq0``.
    fastest, slowest : float
        The bracket of impact speeds -q0' (rad/s), ``fastest > slowest > 0``.
    tol : float
        Width of the final bracket (rad/s), in [1e-9, 1].

    Returns
    -------
    float or None
        The speed, to within ``tol / 2``; None if the rod does not leave the bed even at
        ``fastest``.

    Raises
    ------
    ParameterError
        On a bracket that is not ordered or not positive, a tolerance out of range, or a rod
        that leaves the bed already at ``slowest``.
    """
    from .cases import run_case

    if "dq0" in inputs:
        raise ParameterError("inputs must not hold dq0: exit_speed searches for it")
    for name, value in (("fastest", fastest), ("slowest", slowest), ("tol", tol)):
        if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            raise ParameterError(f"{name} must be a positive number of rad/s (got {value!r})")
    if not fastest > slowest:
        raise ParameterError(f"fastest must be larger than slowest (got {fastest!r} and "
                             f"{slowest!r})")
    if not 1e-9 <= tol <= 1.0:
        raise ParameterError(f"tol must be in [1e-9, 1] rad/s (got {tol!r})")

    def leaves(speed):
        return run_case("single", {**inputs, "dq0": -speed})[0].status == LEFT_BED

    if not leaves(fastest):
        return None
    if leaves(slowest):
        raise ParameterError(f"the rod leaves the bed already at slowest = {slowest!r} rad/s: "
                             f"lower it")
    low, high = slowest, fastest  # stays in the bed at low, leaves it at high
    while high - low > tol:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if leaves(mid) else (mid, high)
    return 0.5 * (low + high)
