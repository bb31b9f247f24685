r"""Symbolic derivation of the models (sympy), step by step as in the paper.

:func:`derive_single` and :func:`derive_double` rebuild the paper's two pendulums from their
position vectors and cross products (Eq. 5 and 6-7); :func:`derive_chain` derives a chain of
n links by Lagrange's equations, pinned at O (``base="pinned"``) or with a free base
(``base="free"``: O moves).  Each returns every intermediate quantity, so a notebook can
display each step.  The numerical code is generated from these expressions by
:mod:`granlib.symbolic.codegen` (into ``granlib/symbolic/_generated.py``,
``_generated_chain.py`` and ``_generated_free.py``); nothing derived here is typed a second
time.

Conventions (the paper's Fig. 1 and 2): x horizontal to the right, z vertical and positive
*downward*, y normal to the plane of motion; link angles are measured from the z axis, so a
link of angle q points along :math:`(\sin q, 0, \cos q)` and its angular velocity is
:math:`(0, \dot q, 0)`.  The bed surface is the depth of the tip at impact.

The resistance force enters as two symbols ``F_x`` and ``F_z`` applied at E; the equations of
motion are linear in them, which is what lets the event-driven integrators replace the force
law by the force that holds a sliding or sticking regime.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

__all__ = ["SingleDerivation", "DoubleDerivation", "ChainDerivation", "BASES", "derive_single",
           "derive_double", "derive_chain",
           "y_component"]

t = sp.Symbol("t", real=True)


def y_component(a: sp.Matrix, b: sp.Matrix) -> sp.Expr:
    """The y component of the cross product ``a x b`` (the paper's ``Cross[a, b][[2]]``)."""
    return a.cross(b)[1]


@dataclass(frozen=True)
class SingleDerivation:
    """Every step of the single-pendulum derivation (Eq. 5 of the paper)."""

    q: sp.Function          # q(t)
    symbols: dict           # name -> sympy Symbol (m, L, d_c, rho, g, q0, F_x, F_z)
    r_C: sp.Matrix          # O -> centre of mass C (m)
    z_T: sp.Expr            # depth of the tip below the surface (m)
    L_E: sp.Expr            # distance O -> E, E = midpoint of the immersed part (m)
    r_E: sp.Matrix          # O -> E (m)
    V_E: sp.Matrix          # velocity of the material point at E, omega x r_E (m/s)
    G: sp.Matrix            # weight (N)
    F_r: sp.Matrix          # resistance at E, (F_x, 0, F_z) (N)
    I_O: sp.Expr            # moment of inertia about O (kg m^2)
    eq5: sp.Eq              # I_O q'' = (r_C x G + r_E x F_r)_y
    kinetic_energy: sp.Expr     # (J)
    potential_energy: sp.Expr   # (J), zero at the pivot's height (z down, so V = -m g z_C)


def derive_single() -> SingleDerivation:
    """Derive the single-pendulum kinematics and Eq. (5) of the paper.

    The paper omits the listings for ``r_E``, ``V_E`` and ``U``; the reading used here (see the
    book's chapter on conventions) is: E is the midpoint of the immersed part, so
    :math:`r_E = L_E (\\sin q, 0, \\cos q)`, and :math:`V_E = \\omega \\times r_E` is the velocity
    of the material point of the rod at E (not the rate of change of ``r_E``, which would add
    the motion of E along the rod).
    """
    m, L, d_c, rho, g, q0 = sp.symbols("m L d_c rho g q_0", positive=True)
    F_x, F_z = sp.symbols("F_x F_z", real=True)
    q = sp.Function("q", real=True)(t)
    axis = sp.Matrix([sp.sin(q), 0, sp.cos(q)])
    r_C = L / 2 * axis
    z_T = L * sp.cos(q) - L * sp.cos(q0)
    L_E = L - z_T / (2 * sp.cos(q))
    r_E = L_E * axis
    omega = sp.Matrix([0, q.diff(t), 0])
    V_E = omega.cross(r_E)
    G = sp.Matrix([0, 0, m * g])
    F_r = sp.Matrix([F_x, 0, F_z])
    I_O = m * L**2 / 3
    eq5 = sp.Eq(I_O * q.diff(t, 2), y_component(r_C, G) + y_component(r_E, F_r))
    kinetic = I_O * q.diff(t) ** 2 / 2
    potential = -G.dot(r_C)
    symbols = dict(m=m, L=L, d_c=d_c, rho=rho, g=g, q0=q0, F_x=F_x, F_z=F_z)
    return SingleDerivation(q, symbols, r_C, z_T, L_E, r_E, V_E, G, F_r, I_O, eq5,
                            kinetic, potential)


@dataclass(frozen=True)
class DoubleDerivation:
    """Every step of the double-pendulum derivation (Eq. 6-7 of the paper)."""

    q1: sp.Function
    q2: sp.Function
    symbols: dict           # m1 m2 L1 L2 d_c rho g q10 q20 F_x F_z
    r_C1: sp.Matrix
    r_A: sp.Matrix
    r_C2: sp.Matrix
    a_C2: sp.Matrix         # acceleration of C2 (contains q1'' and q2'')
    z_T: sp.Expr
    L_E: sp.Expr
    r_E: sp.Matrix
    V_E: sp.Matrix          # velocity of the material point of link 2 at E
    G1: sp.Matrix
    G2: sp.Matrix
    F_r: sp.Matrix
    I_O: sp.Expr            # link 1 about O
    I_C2: sp.Expr           # link 2 about C2
    eq6: sp.Eq
    eq7: sp.Eq
    kinetic_energy: sp.Expr
    potential_energy: sp.Expr


def derive_double() -> DoubleDerivation:
    """Derive the double-pendulum kinematics and the Newton-Euler equations (6)-(7)."""
    m1, m2, L1, L2, d_c, rho, g, q10, q20 = sp.symbols(
        "m_1 m_2 L_1 L_2 d_c rho g q_10 q_20", positive=True)
    F_x, F_z = sp.symbols("F_x F_z", real=True)
    q1 = sp.Function("q_1", real=True)(t)
    q2 = sp.Function("q_2", real=True)(t)
    axis1 = sp.Matrix([sp.sin(q1), 0, sp.cos(q1)])
    axis2 = sp.Matrix([sp.sin(q2), 0, sp.cos(q2)])
    r_C1 = L1 / 2 * axis1
    r_A = 2 * r_C1
    r_C2 = r_A + L2 / 2 * axis2
    a_C2 = r_C2.diff(t, 2)
    z_T = (L1 * sp.cos(q1) + L2 * sp.cos(q2)) - (L1 * sp.cos(q10) + L2 * sp.cos(q20))
    L_E = L2 - z_T / (2 * sp.cos(q2))
    r_E = r_A + L_E * axis2
    V_E = r_A.diff(t) + sp.Matrix([0, q2.diff(t), 0]).cross(r_E - r_A)
    G1 = sp.Matrix([0, 0, m1 * g])
    G2 = sp.Matrix([0, 0, m2 * g])
    F_r = sp.Matrix([F_x, 0, F_z])
    I_O = m1 * L1**2 / 3
    I_C2 = m2 * L2**2 / 12
    eq6 = sp.Eq(I_O * q1.diff(t, 2),
                y_component(r_C1, G1) + y_component(r_A, -m2 * a_C2 + G2 + F_r))
    eq7 = sp.Eq(I_C2 * q2.diff(t, 2),
                y_component(r_A - r_C2, m2 * a_C2 - G2 - F_r) + y_component(r_E - r_C2, F_r))
    v_C2 = r_C2.diff(t)
    kinetic = (I_O * q1.diff(t) ** 2 + m2 * v_C2.dot(v_C2) + I_C2 * q2.diff(t) ** 2) / 2
    potential = -(G1.dot(r_C1) + G2.dot(r_C2))
    symbols = dict(m1=m1, m2=m2, L1=L1, L2=L2, d_c=d_c, rho=rho, g=g, q10=q10, q20=q20,
                   F_x=F_x, F_z=F_z)
    return DoubleDerivation(q1, q2, symbols, r_C1, r_A, r_C2, a_C2, z_T, L_E, r_E, V_E,
                            G1, G2, F_r, I_O, I_C2, eq6, eq7, kinetic, potential)


def linear_form(equations, unknowns, forces):
    """Write residual equations ``lhs - rhs = 0`` as ``A @ unknowns = b + B @ forces``.

    Returns the matrices ``A``, ``B`` and the vector ``b`` (sympy), the coefficients being read
    off the (linear) equations with a Jacobian, never by hand.
    """
    residual = sp.Matrix([eq.lhs - eq.rhs for eq in equations])
    A = residual.jacobian(list(unknowns))
    B = -residual.jacobian(list(forces))
    zero = {s: 0 for s in list(unknowns) + list(forces)}
    b = -residual.subs(zero)
    return sp.simplify(A), sp.simplify(B), sp.simplify(b)


def compact(expr, functions):
    """``expr`` with ``q(t)``, ``q'(t)``, ``q''(t)`` written as ``q``, ``\\dot q``, ``\\ddot q``
    (for display only).

    ``functions`` maps each coordinate function to its LaTeX name, e.g.
    ``{d.q1: "q_1", d.q2: "q_2"}``.
    """
    subs = {}
    for f, name in functions.items():
        subs[f.diff(t, 2)] = sp.Symbol(rf"\ddot{{{name}}}")
        subs[f.diff(t)] = sp.Symbol(rf"\dot{{{name}}}")
    out = sp.sympify(expr).subs(subs)
    return out.subs({f: sp.Symbol(name) for f, name in functions.items()})


# --------------------------------------------------------------------------------------------
# A planar chain of n uniform links (issue 11): the single and double pendulum generalised
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class ChainDerivation:
    """Every step of the n-link chain derivation (Lagrange's equations from the positions).

    Link i (1-based) has mass ``m_i``, length ``L_i`` and angle ``q_i`` from the downward
    vertical; link 1 hangs from O, link i+1 from the end of link i; the tip T is the free end
    of link n and E the midpoint of link n's immersed part, as in the double pendulum.  O is
    pinned (``base="pinned"``, the paper's chains: the coordinates are the angles) or free
    (``base="free"``: O moves in the plane, by ``(x_O, z_O)`` from its position at impact, and
    the coordinates are ``(x_O, z_O, q_1, ..., q_n)``).
    """

    n: int
    q: tuple                # q_1(t) ... q_n(t)
    symbols: dict           # m_i, L_i, q_i0, d_c, rho, g, F_x, F_z
    joints: tuple           # O_0 -> joint i (the end of link i), i = 1 ... n (the last is T)
    centres: tuple          # O_0 -> centre of mass C_i
    z_T: sp.Expr            # depth of the tip below the surface (m)
    L_E: sp.Expr            # distance from the last joint (or O) to E along link n (m)
    r_E: sp.Matrix          # O_0 -> E (m)
    V_E: sp.Matrix          # velocity of the material point of link n at E (x, z) (m/s)
    kinetic_energy: sp.Expr     # (J)
    potential_energy: sp.Expr   # (J), zero at the height of O at impact
    equations: tuple        # Lagrange's equations, d/dt dT/dc' - dT/dc + dV/dc = (J_E^T F)_c,
                            # one per coordinate c
    base: str = "pinned"    # "pinned" (O fixed) or "free" (O moves)
    coordinates: tuple = () # the generalised coordinates: q (pinned) or (x_O, z_O, *q) (free)
    origin: sp.Matrix = None    # O_0 -> O: zero (pinned) or (x_O, 0, z_O) (free)


#: The bases a chain may have: O pinned (the paper's chains) or free (a link dropped onto the
#: bed, Marghitu & Lee 2013).
BASES = ("pinned", "free")


def derive_chain(n: int, base: str = "pinned") -> ChainDerivation:
    """Derive the kinematics and equations of motion of a chain of ``n`` uniform links.

    The same vectors as the paper's single and double pendulum (x right, z down, link angles
    from the z axis), with the equations from Lagrange's formalism rather than Newton-Euler:

    .. math::

        \\begin{aligned}
        &\\frac{d}{dt}\\frac{\\partial T}{\\partial \\dot c_i}
        - \\frac{\\partial T}{\\partial c_i} + \\frac{\\partial V}{\\partial c_i} \\\\
        &\\qquad = \\left(J_E^T F\\right)_i, \\\\
        &J_E = \\partial V_E / \\partial \\dot c,
        \\end{aligned}

    F = (F_x, F_z) the resistance at E, c the generalised coordinates: the angles q for
    ``base="pinned"`` (link 1 pinned at O), ``(x_O, z_O, q_1, ..., q_n)`` for ``base="free"``
    (O displaced by ``(x_O, z_O)`` from where it is at impact, so both are zero at t = 0 and
    the tip's depth is :math:`z_T = z_O + \\sum L_i \\cos q_i - \\sum L_i \\cos q_{i0}`).
    ``V_E`` is the velocity of the material point of link n at E (E's distance ``L_E`` along
    the link frozen, as in the paper's reading for one and two links), so J_E^T F is the
    generalised force of F; for the free base J_E is 2 x (n + 2), its columns of x_O' and
    z_O' the unit vectors (O's translation moves every point alike).
    """
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"n must be an integer >= 1 (got {n!r})")
    if base not in BASES:
        raise ValueError(f"base must be one of {', '.join(BASES)} (got {base!r})")
    m = sp.symbols(f"m_1:{n + 1}", positive=True)
    L = sp.symbols(f"L_1:{n + 1}", positive=True)
    q0 = sp.symbols(f"q_1:{n + 1}_0", positive=True)
    d_c, rho, g = sp.symbols("d_c rho g", positive=True)
    F_x, F_z = sp.symbols("F_x F_z", real=True)
    q = tuple(sp.Function(f"q_{i + 1}", real=True)(t) for i in range(n))
    if base == "free":
        x_O = sp.Function("x_O", real=True)(t)
        z_O = sp.Function("z_O", real=True)(t)
        coordinates = (x_O, z_O, *q)
        origin = sp.Matrix([x_O, 0, z_O])
    else:
        coordinates = q
        origin = sp.zeros(3, 1)
    axes = [sp.Matrix([sp.sin(qi), 0, sp.cos(qi)]) for qi in q]
    joints, centres = [], []
    end = origin
    for i in range(n):
        centres.append(end + L[i] / 2 * axes[i])
        end = end + L[i] * axes[i]
        joints.append(end)
    z_T = sum(L[i] * sp.cos(q[i]) for i in range(n)) - sum(L[i] * sp.cos(q0[i])
                                                          for i in range(n))
    if base == "free":
        z_T = origin[2] + z_T
    L_E = L[-1] - z_T / (2 * sp.cos(q[-1]))
    last_joint = joints[-2] if n > 1 else origin
    r_E = last_joint + L_E * axes[-1]
    v_E = last_joint.diff(t) + sp.Matrix([0, q[-1].diff(t), 0]).cross(r_E - last_joint)
    V_E = sp.Matrix([v_E[0], v_E[2]])
    kinetic = 0
    potential = 0
    for i in range(n):
        v = centres[i].diff(t)
        kinetic += (m[i] * v.dot(v) + m[i] * L[i] ** 2 / 12 * q[i].diff(t) ** 2) / 2
        potential += -m[i] * g * centres[i][2]
    dq = [c.diff(t) for c in coordinates]
    J = V_E.jacobian(dq)
    generalised = J.T * sp.Matrix([F_x, F_z])
    equations = []
    for i, c in enumerate(coordinates):
        lhs = (kinetic.diff(dq[i]).diff(t) - kinetic.diff(c) + potential.diff(c))
        equations.append(sp.Eq(sp.expand(lhs), generalised[i]))
    symbols = {f"m{i + 1}": m[i] for i in range(n)}
    symbols.update({f"L{i + 1}": L[i] for i in range(n)})
    symbols.update({f"q{i + 1}0": q0[i] for i in range(n)})
    symbols.update(d_c=d_c, rho=rho, g=g, F_x=F_x, F_z=F_z)
    return ChainDerivation(n, q, symbols, tuple(joints), tuple(centres), z_T, L_E, r_E, V_E,
                           kinetic, potential, tuple(equations), base, tuple(coordinates),
                           origin)
