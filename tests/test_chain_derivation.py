"""The n-link chain's derivation and its generated numerics (granlib/symbolic/_generated_chain.py).

* The committed modules (the pinned chain's and the free base's) are exactly what the
  derivation generates (no formula typed twice).
* For n = 1 and 2 the chain is the paper's single and double pendulum: its generated mass
  matrix, forcing, Jacobian of E and kinematics equal those generated from the paper's own
  Newton-Euler equations (5)-(7) at random states.
* For n = 3 and 4 an independent derivation with ``sympy.physics.mechanics``
  (LagrangesMethod, rigid bodies in rotating frames, the force applied at the material point
  E) gives the same M, f and J_E to 1e-12 relative.
* M is symmetric positive definite for every generated n.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from derivations import assert_matches_mechanics, mechanics_chain, named_terms

from granlib.symbolic import _generated as gen
from granlib.symbolic import _generated_chain as chain_gen
from granlib.symbolic.codegen import (
    CHAIN_TARGET,
    FREE_TARGET,
    MAX_LINKS,
    generate_chain,
    generate_free,
)

RNG = np.random.default_rng(20261214)


def terms(n, q, dq, m, L, q0, g=9.8):
    """The generated outputs of ``chain{n}_terms`` by name."""
    return named_terms(getattr(chain_gen, f"chain{n}_terms")(q, dq, m, L, q0, g), n, n - 1)


def random_chain(n):
    m = RNG.uniform(0.3, 3.0, n)
    L = RNG.uniform(0.1, 0.8, n)
    q0 = RNG.uniform(0.2, 1.4, n)
    q = q0 + RNG.uniform(-0.15, 0.15, n)
    dq = RNG.uniform(-5.0, 5.0, n)
    return q, dq, m, L, q0


def test_generated_chain_module_is_up_to_date():
    assert CHAIN_TARGET.read_text() == generate_chain()


def test_generated_free_base_module_is_up_to_date():
    # the free base's terms (derive_chain(n, base="free")) in a module of their own, so that
    # the pinned chain's module above stays what it was
    assert FREE_TARGET.read_text() == generate_free()


def test_one_link_is_the_single_pendulum():
    for _ in range(20):
        q, dq, m, L, q0 = random_chain(1)
        c = terms(1, q, dq, m, L, q0)
        inertia, torque_g, lever_x, lever_z = gen.single_dynamics(q[0], dq[0], m[0], L[0],
                                                                 q0[0], 9.8)
        np.testing.assert_allclose(c["M"][0, 0], inertia, rtol=1e-13)
        np.testing.assert_allclose(c["f"][0], torque_g, rtol=1e-13)
        np.testing.assert_allclose(c["J"][:, 0], [lever_x, lever_z], rtol=1e-12)
        z, L_E, vx, vz = gen.single_kinematics(q[0], dq[0], L[0], q0[0])
        np.testing.assert_allclose([c["z_tip"][0], c["L_E"][0], *c["V_E"]], [z, L_E, vx, vz],
                                   rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(c["energy"], gen.single_energy(q[0], dq[0], m[0], L[0],
                                                                 q0[0], 9.8), rtol=1e-12)


def test_two_links_are_the_double_pendulum():
    for _ in range(20):
        q, dq, m, L, q0 = random_chain(2)
        c = terms(2, q, dq, m, L, q0)
        state = (q[0], q[1], dq[0], dq[1])
        a11, a12, a21, a22, b1, b2, B11, B12, B21, B22 = gen.double_dynamics(
            *state, m[0], m[1], L[0], L[1], q0[0], q0[1], 9.8)
        np.testing.assert_allclose(c["M"], [[a11, a12], [a21, a22]], rtol=1e-12)
        np.testing.assert_allclose(c["f"], [b1, b2], rtol=1e-11, atol=1e-12)
        # the paper's B is the transpose of the Jacobian of E
        np.testing.assert_allclose(c["J"].T, [[B11, B12], [B21, B22]], rtol=1e-12,
                                   atol=1e-15)
        J11, J12, J21, J22, jdx, jdz = gen.double_velocity_jacobian(*state, L[0], L[1], q0[0],
                                                                    q0[1])
        np.testing.assert_allclose(c["Jdot"], [jdx, jdz], rtol=1e-11, atol=1e-12)
        z, L_E, vx, vz = gen.double_kinematics(*state, L[0], L[1], q0[0], q0[1])
        np.testing.assert_allclose([c["z_tip"][0], c["L_E"][0], *c["V_E"]], [z, L_E, vx, vz],
                                   rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(c["energy"], gen.double_energy(
            *state, m[0], m[1], L[0], L[1], q0[0], q0[1], 9.8), rtol=1e-12)


@pytest.mark.parametrize("n", [3, 4])
def test_generated_chain_matches_an_independent_mechanics_derivation(n):
    derived = mechanics_chain(n)
    for _ in range(10):
        q, dq, m, L, q0 = random_chain(n)
        assert_matches_mechanics(terms(n, q, dq, m, L, q0), derived, q, dq, m, L, q0)


@pytest.mark.parametrize("n", range(1, MAX_LINKS + 1))
def test_mass_matrix_is_symmetric_positive_definite_and_joint_depths_are_the_joints(n):
    for _ in range(20):
        q, dq, m, L, q0 = random_chain(n)
        c = terms(n, q, dq, m, L, q0)
        np.testing.assert_allclose(c["M"], c["M"].T, rtol=1e-13, atol=0.0)
        assert np.linalg.eigvalsh(c["M"]).min() > 0.0
        surface = float(np.sum(L * np.cos(q0)))
        depths = np.cumsum(L * np.cos(q))[:-1] - surface
        np.testing.assert_allclose(c["z_joints"], depths, rtol=1e-12, atol=1e-15)
        # V_E = J_E q' (the velocity of the material point is linear in the rates)
        np.testing.assert_allclose(c["V_E"], c["J"] @ dq, rtol=1e-12, atol=1e-14)
        # kinetic energy is the quadratic form of M
        assert c["energy"][0] == pytest.approx(0.5 * dq @ c["M"] @ dq, rel=1e-12)


def test_chain_equations_read_as_lagrange_with_the_generalised_force():
    # d/dt dT/dq' - dT/dq + dV/dq = J_E^T F, with J_E = dV_E/dq' (two links, symbolically)
    from granlib.symbolic.derivation import derive_chain, t

    d = derive_chain(2)
    dq = [qi.diff(t) for qi in d.q]
    J = d.V_E.jacobian(dq)
    F = sp.Matrix([d.symbols["F_x"], d.symbols["F_z"]])
    for i, eq in enumerate(d.equations):
        assert sp.simplify(eq.rhs - (J.T * F)[i]) == 0
    assert math.isclose(float(d.L_E.subs({d.q[0]: 0.3, d.q[1]: 0.4,
                                          **{d.symbols[k]: v for k, v in
                                             (("L1", 0.3), ("L2", 0.5), ("q10", 0.3),
                                              ("q20", 0.4))}})), 0.5)


def test_the_chain_engine_knows_as_many_links_as_the_generator_writes():
    from granlib.models.dynamics import MAX_LINKS as ENGINE_MAX_LINKS
    assert ENGINE_MAX_LINKS == MAX_LINKS
