"""Tests of granlib/symbolic/derivation.py and granlib/symbolic/codegen.py."""

import math

import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me

from granlib.symbolic import _generated as gen
from granlib.symbolic.codegen import TARGET, generate
from granlib.symbolic.derivation import derive_single, t


def test_generated_module_is_up_to_date():
    # the numerics must be exactly what the derivation produces: rerun `make codegen` if not
    assert TARGET.read_text() == generate()


def test_single_eq5_conservative_part_matches_lagrange():
    """Eq. (5) without resistance against Lagrange's equation from sympy.physics.mechanics."""
    d = derive_single()
    s = d.symbols
    q, u = me.dynamicsymbols("q u")
    N = me.ReferenceFrame("N")  # x right, z down: N.x, N.z
    O = me.Point("O")
    O.set_vel(N, 0)
    B = N.orientnew("B", "Axis", [q, N.y])  # rotation about +y takes z towards x
    C = O.locatenew("C", s["L"] / 2 * B.z)
    C.v2pt_theory(O, N, B)
    rod = me.RigidBody("rod", C, B, s["m"],
                       (me.inertia(B, s["m"] * s["L"] ** 2 / 12, s["m"] * s["L"] ** 2 / 12, 0), C))
    rod.potential_energy = -s["m"] * s["g"] * C.pos_from(O).dot(N.z)
    lagrangian = me.Lagrangian(N, rod)
    lm = me.LagrangesMethod(lagrangian, [q])
    lm.form_lagranges_equations()
    lagrange_qdd = sp.solve(lm.eom[0], q.diff(me.dynamicsymbols._t, 2))[0]
    eq5 = d.eq5.subs({s["F_x"]: 0, s["F_z"]: 0})
    ours = sp.solve(eq5, d.q.diff(t, 2))[0].subs(d.q, q.subs(me.dynamicsymbols._t, t))
    diff = sp.simplify(ours - lagrange_qdd.subs(me.dynamicsymbols._t, t))
    assert diff == 0


def test_single_velocity_of_E_is_the_material_point_velocity():
    d = derive_single()
    qd = d.q.diff(t)
    # omega x r_E is perpendicular to the rod and proportional to q'
    assert sp.simplify(d.V_E.dot(d.r_E)) == 0
    assert sp.simplify(d.V_E.dot(d.V_E) - (qd * d.L_E) ** 2) == 0


@pytest.mark.parametrize("q", [0.1, 0.4, -0.3])
def test_generated_single_levers_equal_moments_of_the_force(q):
    L, q0 = 0.5, math.radians(30)
    z, L_E, vx, vz = gen.single_kinematics(q, -2.0, L, q0)
    _, _, lx, lz = gen.single_dynamics(q, -2.0, 10.0, L, q0, 9.8)
    r_E = L_E * np.array([math.sin(q), 0.0, math.cos(q)])
    for F in ([1.0, 0, 0], [0, 0, 1.0]):
        moment = np.cross(r_E, F)[1]
        assert moment == pytest.approx(lx * F[0] + lz * F[2], rel=1e-13, abs=1e-15)
    assert z == pytest.approx(L * (math.cos(q) - math.cos(q0)))


def test_compact_display_form():
    from granlib.symbolic.derivation import compact

    d = derive_single()
    shown = compact(d.V_E[0] + d.q.diff(t, 2), {d.q: "q"})
    assert not shown.has(d.q) and sp.Symbol(r"\dot{q}") in shown.free_symbols
    assert sp.Symbol(r"\ddot{q}") in shown.free_symbols
