"""Sketches of the two mechanisms (matplotlib), drawn from granlib's own kinematics.

Nothing is re-typed here: the positions of the centre of mass, the joint ``A`` and the point
``E`` are the vectors of :mod:`granlib.symbolic.derivation` (turned into numbers with
``sympy.lambdify``), the tip depth ``z_T`` and the distance ``L_E`` are those of the generated
kernels (``granlib.symbolic._generated``, the functions the integrators call).  The tip ``T`` is
the end of the last link, twice the way from its upper end to its centre of mass.

Axes as in the paper's Fig. 1 and 2: x to the right, z **downward** (the plot's vertical
axis is inverted), angles measured from the z axis.  Like :mod:`granlib.chapters.plotting`, this is
the user layer; the numerical modules never import it.
"""

from __future__ import annotations

import math
from functools import cache

import matplotlib.pyplot as plt
import numpy as np
import sympy as sp

from ..params import DoublePendulum, SinglePendulum
from ..symbolic import _generated as gen
from ..symbolic.derivation import derive_double, derive_single

__all__ = ["single_points", "double_points", "sketch_single", "sketch_double", "chain_points",
           "sketch_chain"]

_BED = "#e8d7b0"      # sand
_ROD = "#1f3a93"      # links
_MARK = "#b03a2e"     # E and the dimensions


def _xz(vector):
    """The (x, z) components of a 3-vector (x, y, z)."""
    return np.array([float(vector[0]), float(vector[2])])


@cache
def _single_functions():
    d = derive_single()
    s = d.symbols
    q = sp.Symbol("q")
    args = (q, s["L"], s["q0"])
    exprs = [sp.Matrix(v).subs(d.q, q) for v in (d.r_C, d.r_E)]
    return tuple(sp.lambdify(args, list(e), "math") for e in exprs)


@cache
def _double_functions():
    d = derive_double()
    s = d.symbols
    q1, q2 = sp.symbols("q1 q2")
    args = (q1, q2, s["L1"], s["L2"], s["q10"], s["q20"])
    exprs = [sp.Matrix(v).subs({d.q1: q1, d.q2: q2}) for v in (d.r_A, d.r_C2, d.r_E)]
    return tuple(sp.lambdify(args, list(e), "math") for e in exprs)


def single_points(q_deg: float, q0_deg: float = 30.0, model: SinglePendulum | None = None):
    """Named points of the single pendulum at angle ``q_deg`` (impact at ``q0_deg``).

    Returns a dict with ``O``, ``C``, ``E``, ``T`` as (x, z) arrays (m), ``surface`` (the
    depth of the bed's surface below O, m), ``z_T`` and ``L_E`` (m) from the generated
    kinematics.
    """
    model = SinglePendulum() if model is None else model
    q, q0 = math.radians(q_deg), math.radians(q0_deg)
    r_C, r_E = _single_functions()
    C = _xz(r_C(q, model.L, q0))
    T = 2.0 * C
    surface = 2.0 * _xz(r_C(q0, model.L, q0))[1]  # the tip's depth at impact
    z_T, L_E, _, _ = gen.single_kinematics(q, 0.0, model.L, q0)
    return {"O": np.zeros(2), "C": C, "E": _xz(r_E(q, model.L, q0)), "T": T,
            "surface": surface, "z_T": float(z_T), "L_E": float(L_E)}


def double_points(q1_deg: float, q2_deg: float, q10_deg: float = 75.0, q20_deg: float = 45.0,
                  model: DoublePendulum | None = None):
    """Named points of the double pendulum at angles ``q1_deg``, ``q2_deg``.

    Returns a dict with ``O``, ``A``, ``C2``, ``E``, ``T`` as (x, z) arrays (m), ``surface``
    (m below O), ``z_T`` and ``L_E`` (m) from the generated kinematics.
    """
    model = DoublePendulum() if model is None else model
    q1, q2 = math.radians(q1_deg), math.radians(q2_deg)
    q10, q20 = math.radians(q10_deg), math.radians(q20_deg)
    r_A, r_C2, r_E = _double_functions()
    L = (model.L1, model.L2, q10, q20)
    A = _xz(r_A(q1, q2, *L))
    C2 = _xz(r_C2(q1, q2, *L))
    surface = 2.0 * _xz(r_C2(q10, q20, *L))[1] - _xz(r_A(q10, q20, *L))[1]
    z_T, L_E, _, _ = gen.double_kinematics(q1, q2, 0.0, 0.0, *L)
    return {"O": np.zeros(2), "A": A, "C2": C2, "E": _xz(r_E(q1, q2, *L)), "T": 2.0 * C2 - A,
            "surface": surface, "z_T": float(z_T), "L_E": float(L_E)}


# -- drawing ---------------------------------------------------------------------------------

def _angle(ax, centre, angle, radius, label):
    """Arc from the downward vertical through ``centre`` to the link at ``angle`` (rad)."""
    # z is plotted downward: the direction (sin a, cos a) has plot angle -(90 - a) degrees
    start, end = sorted((-90.0, -90.0 + math.degrees(angle)))
    from matplotlib.patches import Arc

    ax.add_patch(Arc(centre, 2 * radius, 2 * radius, theta1=-end, theta2=-start, color="0.2",
                     lw=1.0))
    mid = angle / 2
    ax.annotate(label, centre + 1.25 * radius * np.array([math.sin(mid), math.cos(mid)]),
                ha="center", va="center", fontsize=12)
    ax.plot([centre[0], centre[0]], [centre[1], centre[1] + 1.6 * radius], ls=":", color="0.3",
            lw=1.0)


def _dimension(ax, a, b, label, offset, text_side=1.0):
    """A double-headed dimension arrow from ``a`` to ``b`` shifted by ``offset``."""
    a, b = np.asarray(a) + offset, np.asarray(b) + offset
    ax.annotate("", b, a, arrowprops={"arrowstyle": "<->", "color": _MARK, "lw": 1.2})
    mid = (a + b) / 2
    ax.annotate(label, mid + text_side * offset * 0.9, color=_MARK, ha="center", va="center",
                fontsize=12)


def _bed(ax, surface, xlim, depth):
    ax.fill_between(xlim, surface, surface + depth, color=_BED, zorder=0)
    ax.plot(xlim, [surface, surface], color="0.35", lw=1.0)
    ax.annotate("bed surface", (xlim[0], surface), xytext=(4, -4), textcoords="offset points",
                ha="left", va="bottom", fontsize=10, color="0.25")


def _point(ax, p, label, offset, **style):
    ax.plot(*p, **{"marker": "o", "ms": 6, "color": _ROD, **style})
    ax.annotate(label, p, xytext=offset, textcoords="offset points", fontsize=12,
                ha="center", va="center")


def _finish(ax, xs, zs):
    pad = 0.06 * max(np.ptp(xs), np.ptp(zs))
    ax.set_xlim(min(xs) - pad, max(xs) + pad)
    ax.set_ylim(max(zs) + pad, min(zs) - pad)  # z downward
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m] (downward)")


def _pivot(ax, p):
    ax.plot(*p, marker="^", ms=11, color="0.2", zorder=4)
    ax.plot(*p, marker="o", ms=4, color="white", zorder=5)


def sketch_single(q_deg: float = 12.0, q0_deg: float = 30.0,
                  model: SinglePendulum | None = None, ax=None):
    """Draw the single pendulum at angle ``q_deg`` (impact at ``q0_deg``).

    Returns ``(ax, points)`` with the :func:`single_points` that were drawn.
    """
    pts = single_points(q_deg, q0_deg, model)
    if ax is None:
        _, ax = plt.subplots(figsize=(4.6, 4.8), layout="constrained")
    O, E, T, s = pts["O"], pts["E"], pts["T"], pts["surface"]
    q = math.radians(q_deg)
    xs = [O[0], T[0], -0.35 * abs(T[1]), 0.45 * abs(T[1])]
    zs = [O[1] - 0.05, T[1] + 0.08]
    xlim = (min(xs) - 0.05, max(xs) + 0.05)
    _bed(ax, s, xlim, 0.2)
    ax.plot([O[0], T[0]], [O[1], T[1]], color=_ROD, lw=4, solid_capstyle="round",
            label="rod")
    _pivot(ax, O)
    ax.annotate("O", O, xytext=(-12, 6), textcoords="offset points", fontsize=12)
    _point(ax, T, "T", (10, 6))
    _point(ax, E, "E", (-10, -8), color=_MARK)
    _angle(ax, O, q, 0.3 * np.hypot(*T), "$q$")
    normal = np.array([-math.cos(q), math.sin(q)])  # perpendicular to the rod
    _dimension(ax, O, E, r"$L_E$", 0.05 * normal)
    ax.plot([T[0], T[0] + 0.12], [s, s], color=_MARK, lw=0.8, ls="--")
    _dimension(ax, (T[0] + 0.09, s), (T[0] + 0.09, T[1]), "", np.array([0.0, 0.0]))
    ax.annotate(r"$z_T$", (T[0] + 0.12, (s + T[1]) / 2), color=_MARK, fontsize=12,
                va="center")
    _finish(ax, xs + [T[0] + 0.16], zs)
    return ax, pts


def sketch_double(q1_deg: float = 62.0, q2_deg: float = 30.0, q10_deg: float = 75.0,
                  q20_deg: float = 45.0, model: DoublePendulum | None = None, ax=None):
    """Draw the double pendulum at angles ``q1_deg``, ``q2_deg`` (impact at q10, q20).

    Returns ``(ax, points)`` with the :func:`double_points` that were drawn.
    """
    pts = double_points(q1_deg, q2_deg, q10_deg, q20_deg, model)
    if ax is None:
        _, ax = plt.subplots(figsize=(6.4, 4.6), layout="constrained")
    O, A, E, T, s = pts["O"], pts["A"], pts["E"], pts["T"], pts["surface"]
    q1, q2 = math.radians(q1_deg), math.radians(q2_deg)
    xs = [O[0] - 0.08, A[0], T[0] + 0.18]
    zs = [O[1] - 0.05, T[1] + 0.08]
    xlim = (min(xs) - 0.05, max(xs) + 0.05)
    _bed(ax, s, xlim, 0.2)
    ax.plot([O[0], A[0]], [O[1], A[1]], color=_ROD, lw=4, solid_capstyle="round",
            label="link 1")
    ax.plot([A[0], T[0]], [A[1], T[1]], color=_ROD, lw=4, solid_capstyle="round",
            label="link 2")
    _pivot(ax, O)
    ax.annotate("O", O, xytext=(-12, 6), textcoords="offset points", fontsize=12)
    _point(ax, A, "A", (-12, 4), color="white", mec=_ROD, mew=2)
    _point(ax, T, "T", (10, 6))
    _point(ax, E, "E", (-10, -8), color=_MARK)
    _angle(ax, O, q1, 0.07, r"$q_1$")
    _angle(ax, A, q2, 0.08, r"$q_2$")
    normal = np.array([-math.cos(q2), math.sin(q2)])
    _dimension(ax, A, E, r"$L_E$", 0.04 * normal)
    ax.plot([T[0], T[0] + 0.12], [s, s], color=_MARK, lw=0.8, ls="--")
    _dimension(ax, (T[0] + 0.09, s), (T[0] + 0.09, T[1]), "", np.array([0.0, 0.0]))
    ax.annotate(r"$z_T$", (T[0] + 0.11, (s + T[1]) / 2), color=_MARK, fontsize=12,
                va="center")
    _finish(ax, xs, zs)
    return ax, pts


# -- chains of n links -------------------------------------------------------------------------

def chain_points(q_deg, q0_deg, chain):
    """Named points of a chain of n links (:class:`granlib.models.chain.Chain`) at angles ``q_deg``
    (impact at ``q0_deg``), one angle per link (deg).

    Returns a dict with ``joints`` ((n + 1, 2): O, the ends of links 1 ... n, the last being
    the tip T), ``E`` (x, z) (m), ``surface`` (m below O), ``z_T`` and ``L_E`` (m).  The joints
    are those of :func:`granlib.studies.chain_study.joint_positions`; ``z_T`` and ``L_E`` come from
    the generated chain terms (:func:`granlib.models.dynamics.chain_terms`).
    """
    from ..models.dynamics import chain_terms
    from ..studies.chain_study import joint_positions

    n = chain.n
    q, q0 = np.radians(q_deg), np.radians(q0_deg)
    joints = joint_positions(q, chain)
    out = chain_terms(n)(q, np.zeros(n), chain.m, chain.L, q0, chain.g)
    z_T, L_E = float(out[n * n + 3 * n + 2]), float(out[n * n + 3 * n + 3])
    E = joints[-2] + L_E * np.array([math.sin(q[-1]), math.cos(q[-1])])
    surface = float(joint_positions(q0, chain)[-1, 1])
    return {"joints": joints, "E": E, "T": joints[-1], "surface": surface, "z_T": z_T,
            "L_E": L_E}


def sketch_chain(q_deg, q0_deg, chain, ax=None, color=_ROD, label=None, bed=True):
    """Draw a chain of n links at angles ``q_deg`` (impact at ``q0_deg``): the links, its
    joints, the pivot and (``bed``) the bed below the surface through the tip at impact.

    Returns ``(ax, points)`` with the :func:`chain_points` that were drawn.
    """
    pts = chain_points(q_deg, q0_deg, chain)
    if ax is None:
        _, ax = plt.subplots(figsize=(5.0, 4.0), layout="constrained")
    J = pts["joints"]
    if bed:
        xlim = (min(J[:, 0].min(), 0.0) - 0.05, J[:, 0].max() + 0.08)
        _bed(ax, pts["surface"], xlim, 0.12)
    ax.plot(J[:, 0], J[:, 1], "-o", color=color, lw=2.5, ms=4, label=label,
            solid_capstyle="round")
    _pivot(ax, J[0])
    return ax, pts
