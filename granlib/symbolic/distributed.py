r"""Symbolic derivation of the distributed resistance: resistive force theory (RFT) along the
immersed part of the last link.

The paper's law acts at one point E.  Resistive force theory (Li, Zhang & Goldman, *Science*
339, 1408, 2013) instead gives a stress on every surface element below the surface, and the
dynamic extension (Agarwal, Karsai, Goldman & Kamrin, *Science Advances* 7, eabe0631, 2021)
adds an inertial stress on the element's normal velocity.  For an element of the link at
signed distance :math:`\sigma` from E along its axis (towards the tip), of width :math:`w`
(the rod's diameter) and length :math:`d\sigma`:

.. math::

    v(\sigma) = V_E + \sigma\,\dot q_n\,\hat n,

    z(\sigma) = \tfrac{z_T}{2} + \sigma \cos q_n,

    \hat n = (\cos q_n, -\sin q_n),

    df_s = -\,w\,\zeta\,z(\sigma)\,(s\,\alpha_x, \alpha_z)\,d\sigma,

    df_i = -\,w\,\lambda\,\rho\,v_n |v_n|\,\hat n\,d\sigma,

    v_n = v\cdot\hat n,

(static and inertial parts, ``s = sign(v_x)``) with :math:`\sigma \in [-\ell/2, \ell/2]`,
:math:`\ell = z_T / \cos q_n` the immersed length
(E is its midpoint, as for the point law), :math:`\zeta` the medium's scale factor and
:math:`\lambda` the inertial coefficient.  The generic stress functions (Li et al.'s
discrete-Fourier fit, per unit depth, N/cm^3 for :math:`\zeta = 1`) are

.. math::

    \begin{aligned}
    \alpha_z &= A_{00} + A_{10}\cos 2\beta \\
    &\quad + B_{11}\sin(2\beta+\gamma) + B_{01}\sin\gamma \\
    &\quad + B_{-11}\sin(-2\beta+\gamma),
    \end{aligned}

    \begin{aligned}
    \alpha_x &= C_{11}\cos(2\beta+\gamma) + C_{01}\cos\gamma \\
    &\quad + C_{-11}\cos(-2\beta+\gamma) + D_{10}\sin 2\beta.
    \end{aligned}

**Angles (this book's reading; see** :mod:`granlib.models.rft` **for the evidence).**  In the
frame whose x axis points along the element's horizontal velocity (``s = sign(v_x)``, the
plane mirrored when the element moves to the left), with z down: :math:`\gamma' =
\operatorname{atan2}(v_z, |v_x|)` is the angle of the velocity *below* the horizontal
(:math:`\pi/2` straight down, into the bed), and :math:`\beta' = s\,\beta` with
:math:`\beta` the angle of the link's axis *above* the horizontal, folded into
:math:`[-\pi/2, \pi/2)` (a plate is the same plate turned by :math:`\pi`).  Positive
:math:`\alpha_z` pushes up, positive :math:`\alpha_x` opposes the horizontal velocity.

**Generalized forces.**  The element's velocity is linear in :math:`\dot q` with Jacobian
:math:`J(\sigma) = J_E + \sigma\,\hat n\,e_n^T` (:math:`e_n` the n-th unit vector: only the
last link's rate moves the element relative to E), so the generalized force of the whole
distribution is

.. math::

    Q = J_E^T F + e_n T,

    F = \int df, \qquad T = \int \sigma\,\hat n \cdot df,

a point force at E plus a moment about E on the last link, which the point law lacks.  The
power :math:`Q\cdot\dot q = \int df\cdot v(\sigma)` is the sum of the elements' powers, so a
quadrature of F and T dissipates exactly when every element does.

:func:`derive_distributed` also integrates the stresses on a vertical rod, plunged or moved
sideways, against the paper's Eq. (1), (3) and (4): the formulas of the two calibration rules
of :func:`granlib.models.rft.calibrate`.  Everything the numerics need is generated from here
(:func:`granlib.symbolic.codegen.generate_rft`, ``granlib/symbolic/_generated_rft.py``); the
quadrature and the folding are in :mod:`granlib.models.rft`.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

__all__ = ["DistributedDerivation", "derive_distributed", "COEFFICIENT_NAMES"]

#: The nine coefficients of the generic stress functions, in the generated functions' order.
COEFFICIENT_NAMES = ("A00", "A10", "B11", "B01", "Bm11", "C11", "C01", "Cm11", "D10")


@dataclass(frozen=True)
class DistributedDerivation:
    """Every step of the distributed-resistance derivation."""

    symbols: dict           # beta, gamma, the nine coefficients, q, dq, V_Ex, V_Ez, z_T,
                            # sigma, w, zeta, lam, rho, z, eta_v, lam_v, d_c, g, V, beta_d,
                            # eta_h
    alpha_x: sp.Expr        # generic horizontal stress per unit depth (opposing v_x)
    alpha_z: sp.Expr        # generic vertical stress per unit depth (upward)
    normal: sp.Matrix       # unit normal of the last link, d(axis)/dq (x, z)
    velocity: sp.Matrix     # v(sigma) of the element at sigma from E (x, z)
    depth: sp.Expr          # z(sigma), depth of the element (m)
    half_length: sp.Expr    # l / 2 = z_T / (2 cos q)
    vertical_rod_force: sp.Expr     # static RFT force on a vertical rod to depth z (N, up)
    vertical_rod_work: sp.Expr      # its work over a plunge from 0 to z (J)
    point_vertical_work: sp.Expr    # the paper's Eq. (4) on a vertical rod: work 0 -> z (J)
    zeta_equal_work: sp.Expr        # zeta making the two works equal at depth z
    sideways_rod_force: sp.Expr     # static RFT force on a vertical rod moved sideways (N)
    zeta_sideways: sp.Expr          # zeta making it equal to the paper's Eq. (3) at every z
    inertial_equal_drag: sp.Expr    # lam making RFT's inertial force on a vertical rod moved
                                    # sideways equal to the paper's drag, Eq. (1)


def derive_distributed() -> DistributedDerivation:
    """Derive the element kinematics, the generic stress functions and the vertical-rod
    integrals behind the two calibration rules (:func:`granlib.models.rft.calibrate`)."""
    beta, gamma = sp.symbols("beta gamma", real=True)
    c = dict(zip(COEFFICIENT_NAMES, sp.symbols(" ".join(COEFFICIENT_NAMES), real=True),
                 strict=True))
    alpha_z = (c["A00"] + c["A10"] * sp.cos(2 * beta) + c["B11"] * sp.sin(2 * beta + gamma)
               + c["B01"] * sp.sin(gamma) + c["Bm11"] * sp.sin(-2 * beta + gamma))
    alpha_x = (c["C11"] * sp.cos(2 * beta + gamma) + c["C01"] * sp.cos(gamma)
               + c["Cm11"] * sp.cos(-2 * beta + gamma) + c["D10"] * sp.sin(2 * beta))
    q, dq, sigma = sp.symbols("q dq sigma", real=True)
    V_Ex, V_Ez = sp.symbols("V_Ex V_Ez", real=True)
    z_T, w, zeta, lam, rho, z, d_c, g = sp.symbols("z_T w zeta lam rho z d_c g", positive=True)
    eta_v, lam_v = sp.symbols("eta_v lam_v", positive=True)
    axis = sp.Matrix([sp.sin(q), sp.cos(q)])          # (x, z), z down
    normal = axis.diff(q)
    velocity = sp.Matrix([V_Ex, V_Ez]) + sigma * dq * normal
    depth = z_T / 2 + sigma * axis[1]
    half_length = z_T / (2 * sp.cos(q))
    # a vertical rod (beta = pi/2: its axis is vertical) plunging (gamma = pi/2): the stress
    # zeta alpha_z(pi/2, pi/2) z' on every element of width w down to the tip at depth z
    zp = sp.Symbol("zp", positive=True)
    unit = 10**6                                      # N/cm^3 -> N/m^3
    a_vertical = alpha_z.subs({beta: sp.pi / 2, gamma: sp.pi / 2})
    vertical_rod_force = sp.integrate(zeta * unit * a_vertical * w * zp, (zp, 0, z))
    vertical_rod_work = sp.integrate(vertical_rod_force.subs(z, zp), (zp, 0, z))
    # the paper's Eq. (4) on the same rod at q = 0: eta_v (z/d_c)^lam g rho pi d_c^2 z / 4
    point_force = eta_v * (zp / d_c) ** lam_v * g * rho * sp.pi * d_c**2 * zp / 4
    point_vertical_work = sp.simplify(sp.integrate(point_force, (zp, 0, z)))
    zeta_equal_work, = sp.solve(sp.Eq(vertical_rod_work, point_vertical_work), zeta)
    # the same rod moved sideways (gamma = 0): zeta alpha_x(pi/2, 0) z' per element against
    # the paper's Eq. (3), eta_h g rho z^2 d_c; both grow as z^2, so one zeta fits every depth
    eta_h = sp.Symbol("eta_h", positive=True)
    a_sideways = alpha_x.subs({beta: sp.pi / 2, gamma: 0})
    sideways_rod_force = sp.integrate(zeta * unit * a_sideways * w * zp, (zp, 0, z))
    zeta_sideways, = sp.solve(sp.Eq(sideways_rod_force, eta_h * g * rho * z**2 * d_c), zeta)
    # sideways at speed V: every element's normal velocity is V (n = (1, 0) at q = 0), so the
    # inertial force is lam rho w z V^2; the paper's Eq. (1) gives beta_d A_h V^2, A_h = d_c z
    V, beta_d = sp.symbols("V beta_d", positive=True)
    inertial_force = sp.integrate(lam * rho * w * V**2, (zp, 0, z))
    inertial_equal_drag, = sp.solve(sp.Eq(inertial_force, beta_d * d_c * z * V**2), lam)
    symbols = dict(beta=beta, gamma=gamma, q=q, dq=dq, V_Ex=V_Ex, V_Ez=V_Ez, z_T=z_T,
                   sigma=sigma, w=w, zeta=zeta, lam=lam, rho=rho, z=z, eta_v=eta_v,
                   lam_v=lam_v, d_c=d_c, g=g, V=V, beta_d=beta_d, eta_h=eta_h, **c)
    return DistributedDerivation(symbols, alpha_x, alpha_z, normal, velocity, depth,
                                 half_length, sp.simplify(vertical_rod_force),
                                 sp.simplify(vertical_rod_work), point_vertical_work,
                                 sp.simplify(zeta_equal_work), sp.simplify(sideways_rod_force),
                                 sp.simplify(zeta_sideways), inertial_equal_drag)
