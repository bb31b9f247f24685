r"""The granular resistance force, Eq. (1)-(4) of the paper.

The resistance acting at the application point E of the immersed link is the sum of a
velocity-squared drag (Eq. 1-2) and a depth-dependent static resistance (Eq. 3-4), each
applied separately in the horizontal (x) and vertical (z, positive downward) directions.

Every function here is plain arithmetic on its arguments, so the same function

* runs on floats (the adaptive, event-driven integrators),
* is compiled by numba inside the compiled right-hand sides and loops (``register_jitable``:
  a plain Python function when called from Python, inlined when called from numba code), and
* builds the symbolic force law when called with sympy symbols (the notebooks display it,
  the Explore chapter prints it as JavaScript), the vertical sign then a number: it chooses
  the coefficients (:func:`vertical_coefficients`).

Signs are passed in explicitly (``sgn``): the fixed-step methods pass ``sign(V)`` evaluated at
every stage, the event-driven methods pass the sign frozen for the current smooth regime.
"""

from __future__ import annotations

import math

from numba.extending import register_jitable

__all__ = [
    "sign",
    "reference_area_horizontal",
    "reference_area_vertical",
    "immersed_volume",
    "drag_horizontal",
    "drag_vertical",
    "static_resistance_horizontal",
    "static_resistance_vertical",
    "static_horizontal_bound",
    "static_vertical_bound",
    "vertical_coefficients",
    "resistance_force",
]


@register_jitable
def sign(x):
    """Mathematica's ``Sign`` on reals: 1, -1 or 0."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@register_jitable
def reference_area_horizontal(z_tip, d_c):
    r"""Reference area for horizontal motion, :math:`A_h = d_c z_T` (m^2)."""
    return d_c * z_tip


@register_jitable
def reference_area_vertical(z_tip, d_c, tan_q):
    r"""Reference area for vertical motion, :math:`A_v = d_c z_T |\tan q|` (m^2).

    ``tan_q`` is the tangent of the immersed link's angle from the vertical.
    """
    return d_c * z_tip * abs(tan_q)


@register_jitable
def immersed_volume(z_tip, d_c, cos_q, pi=math.pi):
    r"""Volume of the immersed part of the cylinder, :math:`U = \frac{\pi d_c^2}{4}\,
    \frac{z_T}{\cos q}` (m^3): a cylinder of diameter ``d_c`` whose axis runs a length
    :math:`z_T/\cos q` below the surface.  ``pi`` is a parameter so sympy can pass ``sp.pi``.

    Examples
    --------
    5 cm of the paper's rod (diameter 2.54 cm) below the surface, at q = 30 deg:

    >>> import math
    >>> from granlib.models.forces import immersed_volume
    >>> print(f"{immersed_volume(0.05, 0.0254, math.cos(math.radians(30))):.4e} m^3")
    2.9255e-05 m^3
    """
    return pi * d_c * d_c / 4 * z_tip / cos_q


@register_jitable
def drag_horizontal(sgn_v, v, area, beta):
    r"""Horizontal drag, Eq. (1): :math:`F_{dh} = -\mathrm{sign}(V_h)\,\beta A_h V_h^2` (N)."""
    return -sgn_v * beta * area * v * v


@register_jitable
def drag_vertical(sgn_v, v, area, beta):
    r"""Vertical drag, Eq. (2): :math:`F_{dv} = -\mathrm{sign}(V_v)\,\beta A_v V_v^2` (N)."""
    return -sgn_v * beta * area * v * v


@register_jitable
def static_horizontal_bound(z_tip, d_c, rho, g, eta_h):
    r"""Magnitude of Eq. (3), :math:`\eta_h g \rho z_T^2 d_c` (N): the largest horizontal force
    the static resistance can supply."""
    return eta_h * g * rho * z_tip * z_tip * d_c


@register_jitable
def static_resistance_horizontal(sgn_v, z_tip, d_c, rho, g, eta_h):
    r"""Horizontal static resistance, Eq. (3):
    :math:`F_{sh} = -\mathrm{sign}(V_h)\,\eta_h g \rho z_T^2 d_c` (N)."""
    return -sgn_v * static_horizontal_bound(z_tip, d_c, rho, g, eta_h)


@register_jitable
def static_vertical_bound(z_tip, volume, lateral, rho, g, eta_v, lam):
    r"""Magnitude of Eq. (4), :math:`\eta_v (z_T/l)^\lambda g \rho U` (N)."""
    return eta_v * (z_tip / lateral) ** lam * g * rho * volume


@register_jitable
def static_resistance_vertical(sgn_v, z_tip, volume, lateral, rho, g, eta_v, lam):
    r"""Vertical static resistance, Eq. (4):
    :math:`F_{sv} = -\mathrm{sign}(V_v)\,\eta_v (z_T/l)^\lambda g \rho U` (N)."""
    return -sgn_v * static_vertical_bound(z_tip, volume, lateral, rho, g, eta_v, lam)


@register_jitable
def vertical_coefficients(sgn_v, eta_vp, lam_p, eta_vw, lam_w):
    """(eta_v, lambda) for the direction of vertical motion.

    Plunging (``sgn_v > 0``) takes the paper's ``data1`` values, withdrawing (``sgn_v < 0``)
    ``data2``; at ``sgn_v == 0`` eta_v is 0, as Mathematica's ``Piecewise`` gives when no case
    matches (the double-pendulum listing).
    """
    if sgn_v > 0.0:
        return eta_vp, lam_p
    if sgn_v < 0.0:
        return eta_vw, lam_w
    return 0.0, lam_p


@register_jitable
def resistance_force(sgn_x, sgn_z, v_x, v_z, z_tip, tan_q, cos_q, d_c, rho, g,
                     beta, eta_h, eta_vp, lam_p, eta_vw, lam_w):
    r"""Resistance :math:`F_r = (F_{dh} + F_{sh},\ F_{dv} + F_{sv})` at E (N), Eq. (1)-(4).

    Parameters
    ----------
    sgn_x, sgn_z : float
        Signs of the horizontal and vertical velocity of E (frozen or ``sign(V)``).
    v_x, v_z : float
        Velocity of the material point at E (m/s).
    z_tip : float
        Depth of the tip below the surface (m); no force when ``z_tip <= 0``.
    tan_q, cos_q : float
        Tangent and cosine of the immersed link's angle from the vertical.
    d_c, rho, g : float
        Diameter (m, also the lateral dimension l), bed density (kg/m^3), gravity (m/s^2).
    beta, eta_h, eta_vp, lam_p, eta_vw, lam_w : float
        Coefficients (see :class:`granlib.params.ResistanceCoefficients`).

    Returns
    -------
    (F_x, F_z) : tuple of float
        Horizontal and vertical (downward positive) resistance (N).
    """
    if z_tip <= 0.0:
        return 0.0, 0.0
    eta_v, lam = vertical_coefficients(sgn_z, eta_vp, lam_p, eta_vw, lam_w)
    area_h = reference_area_horizontal(z_tip, d_c)
    area_v = reference_area_vertical(z_tip, d_c, tan_q)
    volume = immersed_volume(z_tip, d_c, cos_q)
    f_x = (drag_horizontal(sgn_x, v_x, area_h, beta)
           + static_resistance_horizontal(sgn_x, z_tip, d_c, rho, g, eta_h))
    f_z = (drag_vertical(sgn_z, v_z, area_v, beta)
           + static_resistance_vertical(sgn_z, z_tip, volume, d_c, rho, g, eta_v, lam))
    return f_x, f_z
