"""Tests of granlib/models/forces.py: Eq. (1)-(4) of the paper."""

import math

import numpy as np
import pytest
import sympy as sp

from granlib.models import forces
from granlib.params import ResistanceCoefficients

C = ResistanceCoefficients()
ARGS = dict(d_c=0.0254, rho=2460.0, g=9.8, beta=C.beta, eta_h=C.eta_h, eta_vp=C.eta_v_plunge,
            lam_p=C.lambda_plunge, eta_vw=C.eta_v_withdraw, lam_w=C.lambda_withdraw)


def force(vx, vz, z=0.03, q=0.4, signs=None):
    sx, sz = signs if signs else (forces.sign(vx), forces.sign(vz))
    return forces.resistance_force(sx, sz, vx, vz, z, math.tan(q), math.cos(q), **ARGS)


@pytest.mark.parametrize("vx", [-2.0, -0.1, 0.3, 1.5])
@pytest.mark.parametrize("vz", [-1.0, -0.01, 0.2, 2.0])
def test_each_component_opposes_the_velocity_of_E(vx, vz):
    fx, fz = force(vx, vz)
    assert fx * vx < 0 and fz * vz < 0
    # and so the resistance power is negative
    assert fx * vx + fz * vz < 0


def test_no_force_out_of_the_bed_and_no_nan_at_the_surface():
    assert force(1.0, 1.0, z=0.0) == (0.0, 0.0)
    assert force(1.0, 1.0, z=-1e-3) == (0.0, 0.0)
    assert all(np.isfinite(force(1.0, 1.0, z=1e-12)))


def test_vertical_coefficients_switch_with_the_direction():
    assert forces.vertical_coefficients(1.0, 10, 1.4, 0.5, 1.7) == (10, 1.4)
    assert forces.vertical_coefficients(-1.0, 10, 1.4, 0.5, 1.7) == (0.5, 1.7)
    # Mathematica's Piecewise gives 0 when no case holds (V_Ez = 0)
    assert forces.vertical_coefficients(0.0, 10, 1.4, 0.5, 1.7)[0] == 0.0


def test_static_parts_by_hand():
    z, q = 0.03, 0.4
    fx, fz = force(-1e-300, 1e-300, z=z, q=q)  # velocities ~0: only the static parts remain
    assert fx == pytest.approx(C.eta_h * 9.8 * 2460 * z**2 * 0.0254, rel=1e-14)
    volume = math.pi * 0.0254**2 / 4 * z / math.cos(q)
    assert fz == pytest.approx(-C.eta_v_plunge * (z / 0.0254) ** C.lambda_plunge * 9.8 * 2460
                               * volume, rel=1e-14)


def test_drag_is_quadratic_in_speed():
    z, q = 0.02, 0.3
    s0 = force(-1e-300, 1e-300, z=z, q=q)
    s1 = force(-1.0, 1.0, z=z, q=q)
    s2 = force(-2.0, 2.0, z=z, q=q)
    for k in range(2):
        assert (s2[k] - s0[k]) == pytest.approx(4 * (s1[k] - s0[k]), rel=1e-12)


def test_force_law_also_builds_the_symbolic_expressions():
    z, d, rho, g, eta, lam, q = sp.symbols("z_T d_c rho g eta_v lambda q", positive=True)
    volume = forces.immersed_volume(z, d, sp.cos(q), pi=sp.pi)
    expr = forces.static_resistance_vertical(1, z, volume, d, rho, g, eta, lam)
    expected = -eta * (z / d) ** lam * g * rho * sp.pi * d**2 / 4 * z / sp.cos(q)
    assert sp.simplify(expr - expected) == 0
