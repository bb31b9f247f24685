r"""Distributed resistance: (dynamic) resistive force theory along the immersed part of the
last link, a second resistance law beside the paper's point force.

The law, its element kinematics and its calibration are derived in
:mod:`granlib.symbolic.distributed` and generated into ``granlib/symbolic/_generated_rft.py``;
this module adds what is not algebra: the folding of the angles, the Gauss-Legendre quadrature
over the immersed length (:func:`distributed_force`; :func:`held_distributed_force` with every
element's direction of motion held, for a free base's steps), the calibration
(:func:`calibrate`) and the record :class:`RFTLaw` that a chain's run takes
(``law=RFTLaw(...)`` in :func:`granlib.models.chain.simulate_chain`: the fixed-step methods;
the single and double pendulum run under it as chains of one and two links).

**The reading of the angles, and the evidence for it.**  Li, Zhang & Goldman (2013) tabulate
the generic stresses for attack angle :math:`\beta` and intrusion angle :math:`\gamma` in
:math:`[-\pi/2, \pi/2]`.  This book takes :math:`\gamma` as the angle of the velocity below
the horizontal and :math:`\beta` as the angle of the plate above it, both in the frame whose x
axis follows the horizontal velocity, with positive :math:`\alpha_z` pushing up and positive
:math:`\alpha_x` opposing the horizontal motion.  Three properties of the fit, each checked by
``tests/test_rft.py``, single out that reading:

* a horizontal plate is resisted four times harder going down than coming up
  (:math:`\alpha_z(0, \pi/2) = 1.000`, :math:`\alpha_z(0, -\pi/2) = -0.250`, i.e. a
  downward push on the way up): penetration is the hard direction;
* a vertical plate moved sideways is pushed back, :math:`\alpha_x(\pi/2, 0) = 0.370 > 0`;
* a plate moved sideways with its leading face turned down (:math:`\beta > 0` under this
  reading) gets the larger lift, :math:`\alpha_z(\pi/4, 0) = 0.363` against 0.049 at
  :math:`-\pi/4`: the grains under a down-facing leading face push it up;

and, with these signs, the stress does negative work for every direction of motion and every
plate angle on a 721 x 721 grid (the largest power is -0.054 per unit speed and depth).

**What this law needs that the point law does not.**  The width ``w`` of the elements (the
rod's diameter ``d_c``), the medium's scale :math:`\zeta` (dimensionless: 1 is Li et al.'s
generic medium, whose stresses are in N/cm^3 per cm of depth) and the inertial coefficient
:math:`\lambda` of dynamic RFT (the stress :math:`\lambda\rho v_n^2` on the normal velocity).
:func:`calibrate` chooses both by a stated rule (two are offered: no one :math:`\zeta` makes
RFT equal to the paper's law both sideways and plunging); :class:`RFTLaw` takes them
explicitly.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
from numba.extending import register_jitable

from ..params import ParameterError, ResistanceCoefficients, check_count, check_range
from ..symbolic import _generated_rft as gen
from ..symbolic.distributed import COEFFICIENT_NAMES

__all__ = ["RFTLaw", "GENERIC", "calibrate", "CALIBRATIONS", "CALIBRATION_DEPTH",
           "distributed_force", "element_stress", "fold_angles", "alphas", "block_size",
           "held_distributed_force", "held_element_stress",
           "NODES_RANGE", "ZETA_RANGE", "INERTIAL_RANGE"]

#: Li, Zhang & Goldman (2013), the generic coefficients of the stress functions (N/cm^3),
#: in the order of :data:`granlib.symbolic.distributed.COEFFICIENT_NAMES`.
GENERIC = (0.206, 0.169, 0.212, 0.358, 0.055, -0.124, 0.253, 0.007, 0.088)

#: The depth (m) at which :func:`calibrate`'s ``"plunge"`` rule makes the two laws' static
#: works on a vertical plunge equal by default: 5 cm, about the depth the paper's rods reach
#: (the single pendulum's tip passes 6.7 cm, the double pendulum's 7-11 cm, in its cases).
CALIBRATION_DEPTH = 0.05

#: Allowed range of the scale factor zeta.
ZETA_RANGE = (1e-6, 1e6)
#: Allowed range of the inertial coefficient lambda (0: static RFT).
INERTIAL_RANGE = (0.0, 1e3)
#: Allowed numbers of Gauss-Legendre nodes over the immersed length.
NODES_RANGE = (1, 64)

_PI_2 = 0.5 * math.pi


@dataclass(frozen=True)
class RFTLaw:
    """Dynamic resistive force theory along the immersed part of the last link.

    Parameters
    ----------
    zeta : float
        Scale factor of the medium (dimensionless; 1 is Li et al.'s generic medium), in
        [1e-6, 1e6].  :func:`calibrate` gives the book's choice.
    inertial : float
        The inertial coefficient lambda of dynamic RFT (dimensionless), in [0, 1000]; 0 is
        static RFT.
    nodes : int
        Gauss-Legendre nodes over the immersed length, 1 ... 64.
    coefficients : tuple of float
        The nine coefficients of the stress functions (N/cm^3), by default :data:`GENERIC`.

    Examples
    --------
    >>> from granlib.models.rft import RFTLaw
    >>> RFTLaw(zeta=2.0, inertial=0.5).nodes
    16
    """

    zeta: float
    inertial: float
    nodes: int = 16
    coefficients: tuple = field(default=GENERIC)

    def __post_init__(self):
        object.__setattr__(self, "zeta", check_range("zeta", self.zeta, *ZETA_RANGE))
        object.__setattr__(self, "inertial", check_range("rft_lambda", self.inertial,
                                                         *INERTIAL_RANGE))
        object.__setattr__(self, "nodes", check_count("rft_nodes", self.nodes, *NODES_RANGE))
        coefficients = tuple(float(c) for c in self.coefficients)
        if len(coefficients) != len(COEFFICIENT_NAMES) or not all(
                math.isfinite(c) for c in coefficients):
            raise ParameterError(f"coefficients must be {len(COEFFICIENT_NAMES)} finite numbers "
                                 f"({', '.join(COEFFICIENT_NAMES)}), N/cm^3")
        object.__setattr__(self, "coefficients", coefficients)

    def pack(self) -> np.ndarray:
        """The law as the float block the compiled rate reads (:func:`distributed_force`):
        zeta, lambda, the node count, the nine coefficients, the nodes on [-1, 1] and their
        weights."""
        x, wq = _gauss(self.nodes)
        return np.concatenate([[self.zeta, self.inertial, float(self.nodes)],
                               self.coefficients, x, wq])

    def to_dict(self) -> dict:
        """The law as the command line's parameters name it."""
        return {"law": "rft", "zeta": self.zeta, "rft_lambda": self.inertial,
                "rft_nodes": self.nodes}


def block_size(nodes: int) -> int:
    """Length of :meth:`RFTLaw.pack` for ``nodes`` nodes."""
    return 3 + len(COEFFICIENT_NAMES) + 2 * nodes


@functools.cache
def _gauss(nodes):
    x, wq = np.polynomial.legendre.leggauss(nodes)
    return x, wq


#: The calibration rules of :func:`calibrate`.
CALIBRATIONS = ("sideways", "plunge")


def calibrate(d_c: float, rho: float, g: float = 9.8,
              coefficients: ResistanceCoefficients | None = None,
              depth: float = CALIBRATION_DEPTH, nodes: int = 16,
              rft_coefficients: tuple = GENERIC, rule: str = "sideways") -> RFTLaw:
    r"""The book's calibration of the distributed law against the paper's, for a rod of
    diameter ``d_c`` (the elements' width) in a bed of density ``rho``.

    ``zeta`` by ``rule``:

    ``"sideways"`` (the default)
        a vertical rod moved slowly sideways receives the same static force from RFT
        (:math:`\zeta\alpha_x(\pi/2, 0) w z^2/2`) as from the paper's Eq. (3)
        (:math:`\eta_h g\rho z^2 d_c`), at every depth, both growing as :math:`z^2`.  The
        paper's rods strike the bed moving mostly sideways.
    ``"plunge"``
        a vertical rod plunged slowly to ``depth`` receives the same work from the RFT static
        stress (:math:`\zeta\alpha_z(\pi/2, \pi/2) w z^2/2`) as from the paper's plunging
        Eq. (4) (:math:`\eta_v (z/d_c)^\lambda g\rho\pi d_c^2 z/4`); the two grow as
        :math:`z^2` and :math:`z^{2.4}`, so this one depends on ``depth``.

    ``inertial`` (either rule): the same rod moved sideways receives RFT's inertial force
    :math:`\lambda\rho w z V^2` equal to the paper's drag, Eq. (1), :math:`\beta d_c z V^2`,
    so :math:`\lambda = \beta/\rho` for w = d_c.  The formulas are generated from the
    derivation (:mod:`granlib.symbolic.distributed`).

    Examples
    --------
    The paper's rod (2.54 cm) in its bed (2460 kg/m^3):

    >>> from granlib.models.rft import calibrate
    >>> for rule in ("sideways", "plunge"):
    ...     law = calibrate(0.0254, 2460.0, rule=rule)
    ...     print(f"{rule}: zeta = {law.zeta:.4f}, lambda = {law.inertial:.4f}")
    sideways: zeta = 0.3167, lambda = 0.6381
    plunge: zeta = 3.4227, lambda = 0.6381
    """
    if rule not in CALIBRATIONS:
        raise ParameterError(f"calibration must be one of {', '.join(CALIBRATIONS)} (got "
                             f"{rule!r})")
    c = coefficients or ResistanceCoefficients()
    d_c = check_range("d_c", d_c, 1e-6, 10.0, "m")
    rho = check_range("rho", rho, 1e-3, 1e5, "kg/m^3")
    depth = check_range("calibration_depth", depth, 1e-4, 10.0, "m")
    sideways, plunge, lam = gen.rft_calibration(d_c, d_c, rho, g, c.eta_h, c.eta_v_plunge,
                                                c.lambda_plunge, c.beta, depth,
                                                *rft_coefficients)
    zeta = sideways if rule == "sideways" else plunge
    return RFTLaw(zeta=zeta, inertial=lam, nodes=nodes, coefficients=rft_coefficients)


@register_jitable
def fold_angles(q, v_x, v_z):
    """``(beta', gamma', s)`` of an element of a link at angle ``q`` (from the downward
    vertical) moving at ``(v_x, v_z)`` (z down): the angles in the frame whose x axis follows
    the horizontal velocity, and ``s`` = +1 or -1, the sign that turns that frame's x back."""
    beta = q - _PI_2               # the axis' angle above the horizontal ...
    while beta >= _PI_2:           # ... as a plate: folded into [-pi/2, pi/2)
        beta -= math.pi
    while beta < -_PI_2:
        beta += math.pi
    s = 1.0
    if v_x < 0.0:
        s = -1.0
        beta = -beta
    gamma = math.atan2(v_z, abs(v_x))
    return beta, gamma, s


@register_jitable
def alphas(beta, gamma, law, base):
    """The generic stresses at ``(beta, gamma)`` with the coefficients of the law packed at
    ``law[base:]``."""
    c = base + 3
    return gen.rft_alpha(beta, gamma, law[c], law[c + 1], law[c + 2], law[c + 3], law[c + 4],
                         law[c + 5], law[c + 6], law[c + 7], law[c + 8])


@register_jitable
def element_stress(q, v_x, v_z, depth, w, rho, law, base):
    """Force per unit length (N/m, x and z down) on an element of width ``w`` (m) at
    ``depth`` (m) moving at ``(v_x, v_z)``: the static RFT stress (none at rest, none above
    the surface) and the inertial stress on its normal velocity."""
    # the held stress of an element whose direction is its own velocity's (v . v >= 0: never
    # turned back), the very operations of the static and inertial stresses
    return held_element_stress(q, v_x, v_z, v_x, v_z, depth, w, rho, law, base)


@register_jitable
def distributed_force(q, dq, v_ex, v_ez, z_tip, w, rho, law, base):
    """``(F_x, F_z, T)``: the resultant (N) of the distributed law over the immersed part of
    the last link (angle ``q``, rate ``dq``; E moving at ``(v_ex, v_ez)``; the tip at depth
    ``z_tip``) and its moment about E on that link (N m), ``T = int sigma n . df``; the law
    packed at ``law[base:]`` (:meth:`RFTLaw.pack`).  The generalized force is
    ``J_E^T (F_x, F_z)`` plus ``T`` on the last link's coordinate."""
    return _quadrature(q, dq, v_ex, v_ez, z_tip, w, rho, law, base, False, q, dq, v_ex, v_ez)


@register_jitable
def held_element_stress(q, v_x, v_z, r_x, r_z, depth, w, rho, law, base):
    """:func:`element_stress` with the element's direction of motion held at ``(r_x, r_z)``
    (its velocity at the start of a step): an element whose velocity ``(v_x, v_z)`` has
    turned back against it (``v . r < 0``) takes the static stress of the direction ``-v``,
    the one it moved in (the static stress depends on the direction alone, and jumps where
    the velocity passes through zero: moving down it is four times moving up); the inertial
    stress, continuous in v, is v's."""
    if depth <= 0.0:
        return 0.0, 0.0
    u_x, u_z = v_x, v_z
    if v_x * r_x + v_z * r_z < 0.0:
        u_x, u_z = -v_x, -v_z
    f_x = 0.0
    f_z = 0.0
    if u_x != 0.0 or u_z != 0.0:
        beta, gamma, s = fold_angles(q, u_x, u_z)
        a_x, a_z = alphas(beta, gamma, law, base)
        scale = law[base] * 1.0e6 * depth * w      # zeta, N/cm^3 -> N/m^3
        f_x = -scale * s * a_x
        f_z = -scale * a_z
    lam = law[base + 1]
    if lam != 0.0:
        n_x = math.cos(q)
        n_z = -math.sin(q)
        v_n = v_x * n_x + v_z * n_z
        inertial = lam * rho * w * v_n * abs(v_n)
        f_x -= inertial * n_x
        f_z -= inertial * n_z
    return f_x, f_z


@register_jitable
def held_distributed_force(q, dq, v_ex, v_ez, z_tip, w, rho, law, base, q_ref, dq_ref,
                           v_ex_ref, v_ez_ref):
    """:func:`distributed_force` with every element's direction of motion held at its
    velocity in a reference state (the last link at angle ``q_ref`` turning at ``dq_ref``,
    E moving at ``(v_ex_ref, v_ez_ref)``: the start of a step), by
    :func:`held_element_stress`.  The regime a free base's re-taken last step holds
    (:mod:`granlib.models.fixed_step`): a link that strikes the bed vertically without
    turning stops every element at once, and a stage past the stop would otherwise take the
    withdrawing stress.  Equal to :func:`distributed_force` while no element turns back."""
    return _quadrature(q, dq, v_ex, v_ez, z_tip, w, rho, law, base, True, q_ref, dq_ref,
                       v_ex_ref, v_ez_ref)


@register_jitable
def _quadrature(q, dq, v_ex, v_ez, z_tip, w, rho, law, base, hold, q_ref, dq_ref, v_ex_ref,
                v_ez_ref):
    # The Gauss-Legendre sum of both: each element's direction of motion is its own velocity,
    # or (hold) its velocity in the reference state -- computed only then, a second
    # rft_element per node being a third of a node's cost.
    if z_tip <= 0.0:
        return 0.0, 0.0, 0.0
    nodes = int(law[base + 2])
    x0 = base + 3 + 9
    half = gen.rft_half_length(q, z_tip)[0]
    f_x_total = 0.0
    f_z_total = 0.0
    torque = 0.0
    for k in range(nodes):
        sigma = half * law[x0 + k]
        weight = half * law[x0 + nodes + k]
        v_x, v_z, depth, n_x, n_z = gen.rft_element(q, dq, v_ex, v_ez, z_tip, sigma)
        r_x, r_z = v_x, v_z
        if hold:
            r_x, r_z, _, _, _ = gen.rft_element(q_ref, dq_ref, v_ex_ref, v_ez_ref, z_tip,
                                                sigma)
        f_x, f_z = held_element_stress(q, v_x, v_z, r_x, r_z, depth, w, rho, law, base)
        f_x_total += weight * f_x
        f_z_total += weight * f_z
        torque += weight * sigma * (n_x * f_x + n_z * f_z)
    return f_x_total, f_z_total, torque
