"""What the tests of the chain's derivation share (tests/test_chain_derivation.py, the pinned
chain; tests/test_free_link.py, the free base): the generated terms by name, an independent
derivation with ``sympy.physics.mechanics`` and the comparison of the two.

Imported by the tests as ``derivations`` (``tests/`` is on ``sys.path`` through its
conftest.py).
"""

from __future__ import annotations

import numpy as np
import sympy as sp


def named_terms(out, coords, joints):
    """The flat output of a generated ``*_terms`` function by name, for ``coords`` generalised
    coordinates and ``joints`` joint depths (M reshaped to coords x coords, J to 2 x coords)."""
    named, k = {}, 0
    for key, size in (("M", coords * coords), ("f", coords), ("J", 2 * coords), ("Jdot", 2),
                      ("z_tip", 1), ("L_E", 1), ("V_E", 2), ("z_joints", joints),
                      ("energy", 2)):
        named[key] = np.array(out[k:k + size], dtype=float)
        k += size
    assert k == len(out)
    named["M"] = named["M"].reshape(coords, coords)
    named["J"] = named["J"].reshape(2, coords)
    return named


def mechanics_chain(n, base="pinned"):
    """An independent derivation of the n-link chain with sympy.physics.mechanics
    (LagrangesMethod, rigid bodies in rotating frames, the force applied at the material point
    E): lambdified ``(M, f, J)`` of ``(q, dq, m, L, q0, g)``.  ``base="pinned"``: O fixed,
    coordinates (q_1 ... q_n); ``base="free"``: O a point moving in the plane, coordinates
    (x_O, z_O, q_1 ... q_n)."""
    from sympy.physics import mechanics as me

    if base not in ("pinned", "free"):
        raise ValueError(f"base must be 'pinned' or 'free' (got {base!r})")
    q = me.dynamicsymbols(f"q1:{n + 1}")
    dq = me.dynamicsymbols(f"q1:{n + 1}", 1)
    m = sp.symbols(f"m1:{n + 1}", positive=True)
    L = sp.symbols(f"L1:{n + 1}", positive=True)
    q0 = sp.symbols(f"p1:{n + 1}", positive=True)
    g, F_x, F_z = sp.symbols("g F_x F_z", real=True)
    N = me.ReferenceFrame("N")  # x right, z down
    if base == "free":
        xO, zO = me.dynamicsymbols("xO zO")
        dxO, dzO = me.dynamicsymbols("xO zO", 1)
        O0 = me.Point("O0")
        O0.set_vel(N, 0)
        O = O0.locatenew("O", xO * N.x + zO * N.z)
        O.set_vel(N, dxO * N.x + dzO * N.z)
        coords, rates, z_O = [xO, zO, *q], [dxO, dzO, *dq], zO
    else:
        O = me.Point("O")
        O.set_vel(N, 0)
        coords, rates, z_O = list(q), list(dq), 0
    bodies, loads = [], []
    joint = O
    for i in range(n):
        frame = N.orientnew(f"B{i}", "Axis", [q[i], N.y])  # B.z is the link's axis
        frame.set_ang_vel(N, dq[i] * N.y)
        centre = joint.locatenew(f"C{i}", L[i] / 2 * frame.z)
        centre.v2pt_theory(joint, N, frame)
        inertia = me.inertia(frame, m[i] * L[i] ** 2 / 12, m[i] * L[i] ** 2 / 12, 0)
        bodies.append(me.RigidBody(f"link{i}", centre, frame, m[i], (inertia, centre)))
        loads.append((centre, m[i] * g * N.z))
        if i == n - 1:
            depth = z_O + sum(L[k] * sp.cos(q[k]) - L[k] * sp.cos(q0[k]) for k in range(n))
            L_E = L[i] - depth / (2 * sp.cos(q[i]))
            E = joint.locatenew("E", L_E * frame.z)
            E.v2pt_theory(joint, N, frame)  # the material point of the link at E
            loads.append((E, F_x * N.x + F_z * N.z))
        end = joint.locatenew(f"J{i}", L[i] * frame.z)
        end.v2pt_theory(joint, N, frame)
        joint = end
    lm = me.LagrangesMethod(me.Lagrangian(N, *bodies), coords, forcelist=loads, frame=N)
    lm.form_lagranges_equations()
    M = lm.mass_matrix
    forcing = lm.forcing
    f = forcing.subs({F_x: 0, F_z: 0})
    J = forcing.jacobian([F_x, F_z]).T
    qs = sp.symbols(f"Q1:{len(coords) + 1}")
    dqs = sp.symbols(f"D1:{len(coords) + 1}")
    plain = {**dict(zip(rates, dqs, strict=True)), **dict(zip(coords, qs, strict=True))}
    args = (qs, dqs, m, L, q0, g)
    return tuple(sp.lambdify(args, e.subs(plain), "numpy") for e in (M, f, J))


def assert_matches_mechanics(c, derived, q, dq, m, L, q0, g=9.8, rel=1e-12):
    """The generated terms ``c`` (:func:`named_terms`) have the M, f and J_E of ``derived``
    (:func:`mechanics_chain`) at the state, each to ``rel`` of its largest entry."""
    M_fn, f_fn, J_fn = derived
    M = np.array(M_fn(q, dq, m, L, q0, g), dtype=float)
    f = np.array(f_fn(q, dq, m, L, q0, g), dtype=float).ravel()
    J = np.array(J_fn(q, dq, m, L, q0, g), dtype=float)
    assert np.abs(c["M"] - M).max() <= rel * np.abs(M).max()
    assert np.abs(c["f"] - f).max() <= rel * np.abs(f).max()
    assert np.abs(c["J"] - J).max() <= rel * np.abs(J).max()
