"""Compiled (numba) versions of the two pendulums' generated functions, beside the force law.

Nothing here is new physics: each ``single_*`` and ``double_*`` name is
:func:`granlib.solvers.compile_cache.jit` applied to the function of that name in
``granlib.symbolic._generated`` (derived with sympy), and the force law's names are those of
:mod:`granlib.models.forces` (Eq. 1-4), which are ``register_jitable`` already, so that the
single and double pendulum's right-hand sides and loops can call them in nopython mode.  The
chain's generated terms are compiled in :mod:`granlib.models.dynamics`.
"""

from __future__ import annotations

from ..solvers.compile_cache import jit
from ..symbolic import _generated as gen
from . import forces

# The force law is register_jitable: the plain functions are usable in nopython code as is.
sign = forces.sign
resistance_force = forces.resistance_force
static_horizontal_bound = forces.static_horizontal_bound
static_vertical_bound = forces.static_vertical_bound
vertical_coefficients = forces.vertical_coefficients

single_kinematics = jit(gen.single_kinematics)
single_dynamics = jit(gen.single_dynamics)
single_energy = jit(gen.single_energy)
double_kinematics = jit(gen.double_kinematics)
double_dynamics = jit(gen.double_dynamics)
double_velocity_jacobian = jit(gen.double_velocity_jacobian)
double_energy = jit(gen.double_energy)
double_joint_depth = jit(gen.double_joint_depth)
