"""Animations of the chain entering the bed (matplotlib), for the book pages.

Each frame draws the links, the bed surface and the bed below it, the immersed part of the
striking link, the point E and the resistance force at E as an arrow.  Positions come from the
solution's dense output and the generated kinematics; the force from the model's own
``force_along`` functions.  Nothing here computes physics of its own.  :func:`frame_strip` is
the still version for print (the PDF shows no animation): frames of the same drawing side by
side, at the same scale.
"""

from __future__ import annotations

import math
import re
from typing import NamedTuple

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation

from ..params import ParameterError

__all__ = ["animate_single", "animate_double", "animate_chain", "frame_strip", "to_offline_html"]

# matplotlib's JavaScript player links Font Awesome from a CDN for its button icons; the book
# must fetch nothing from another host, so the link is dropped and the icons become characters
_ICONS = {"fa fa-minus": "\u2212", "fa fa-fast-backward": "\u25c0\u25c0",
          "fa fa-step-backward": "\u25c1|", "fa fa-play fa-flip-horizontal": "\u25c0",
          "fa fa-pause": "\u275a\u275a", "fa fa-play": "\u25b6", "fa fa-step-forward": "|\u25b7",
          "fa fa-fast-forward": "\u25b6\u25b6", "fa fa-plus": "+"}


def to_offline_html(anim, alt: str | None = None, **kwargs) -> str:
    """``anim.to_jshtml(**kwargs)`` with no request to another host (see ``_ICONS``).

    ``alt`` is the alternative text of the player's frame image (for readers who cannot see
    it); without it the image is described as an animation of the chain.
    """
    html = anim.to_jshtml(**kwargs)
    text = alt or "Animation of the chain entering the granular bed, frame by frame."
    text = text.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")
    # the frame never wider than the column it is shown in (a phone's screen included)
    html, n = re.subn(r"<img id=\"(_anim_img\w*)\"",
                      lambda m: f'<img id="{m.group(1)}" alt="{text}" '
                                f'style="max-width: 100%; height: auto"', html)
    if n != 1:  # pragma: no cover - a new template
        raise RuntimeError("matplotlib's animation template changed: update to_offline_html")
    # the player (its slider is 374 px wide by matplotlib's style) shrinks to its column too
    html = html.replace('<div class="animation">',
                        '<div class="animation" style="max-width: 100%">', 1)
    html = html.replace('class="anim-slider"', 'class="anim-slider" style="max-width: 100%"', 1)
    html = re.sub(r"<link[^>]*font-awesome[^>]*>", "", html)
    for icon, text in _ICONS.items():
        html = html.replace(f'<i class="{icon}"></i>', text)
    if "font-awesome" in html or 'class="fa ' in html:  # pragma: no cover - a new template
        raise RuntimeError("matplotlib's animation template changed: update _ICONS")
    return html


class _Motion(NamedTuple):
    """What a frame draws, at the instants ``t`` (s): ``joints`` (n, k, 2) in (x, z) with z
    down, the bed's ``surface`` depth (m), ``E`` (n, 2) and the force ``F`` (n, 2, N) there;
    ``title`` names the case and ``force_scale`` (m/N) draws the largest force of the run at a
    fixed length."""

    t: np.ndarray
    joints: np.ndarray
    surface: float
    E: np.ndarray
    F: np.ndarray
    title: str
    force_scale: float

    def at(self, index) -> _Motion:
        """The motion at the instants ``index`` only (same scale)."""
        return self._replace(t=self.t[index], joints=self.joints[index], E=self.E[index],
                             F=self.F[index])


def _limits(motion: _Motion):
    """The axes' limits ``(xlim, zlim)`` that hold every instant of ``motion`` (z down)."""
    xs = motion.joints[:, :, 0]
    zs = motion.joints[:, :, 1]
    pad = 0.05
    return ((xs.min() - pad - 0.05, xs.max() + pad + 0.05),
            (zs.max() + pad + 0.05, min(zs.min(), 0.0) - pad))


def _scene(ax, motion: _Motion, fontsize: float = 9.0, label_above: bool = False):
    """Set up ``ax`` for frames of ``motion`` (limits from all its instants, the bed, the
    pivot); returns ``draw(i)``, which draws instant ``i`` and returns its artists.  The one
    drawing code of :func:`_animate` and :func:`frame_strip`.  The line naming the time and
    the force goes in the frame's top left corner, or above it (``label_above``: the axes'
    title, for small frames)."""
    joints, E, F, t = motion.joints, motion.E, motion.F, motion.t
    xs = joints[:, :, 0]
    zs = joints[:, :, 1]
    xlim, zlim = _limits(motion)
    ax.set_xlim(*xlim)
    ax.set_ylim(*zlim)  # z down: inverted
    ax.set_aspect("equal")
    ax.axhspan(motion.surface, zs.max() + 1.0, color="#e8d9b0", zorder=0)
    ax.axhline(motion.surface, color="#8a6d2b", lw=1.2)
    ax.plot([0], [0], "ko", ms=5)
    (chain,) = ax.plot([], [], "-o", color="#3b5b92", lw=3, ms=4)
    (immersed,) = ax.plot([], [], "-", color="#c0392b", lw=4.5, solid_capstyle="butt")
    (point_e,) = ax.plot([], [], "o", color="#c0392b", ms=5)
    arrow = ax.annotate("", xy=(0, 0), xytext=(0, 0),
                        arrowprops=dict(arrowstyle="->", color="#c0392b", lw=1.8))
    if label_above:
        label = ax.set_title("", fontsize=fontsize)
    else:
        label = ax.text(0.02, 0.96, "", transform=ax.transAxes, va="top", fontsize=fontsize)
    scale = motion.force_scale

    def draw(i):
        chain.set_data(xs[i], zs[i])
        tip = joints[i, -1]
        base = joints[i, -2]
        depth = tip[1] - motion.surface
        if depth > 0:
            frac = depth / (tip[1] - base[1]) if tip[1] != base[1] else 0.0
            entry = tip + frac * (base - tip)
            immersed.set_data([entry[0], tip[0]], [entry[1], tip[1]])
            point_e.set_data([E[i, 0]], [E[i, 1]])
            arrow.set_position((E[i, 0], E[i, 1]))
            arrow.xy = (E[i, 0] + scale * F[i, 0], E[i, 1] + scale * F[i, 1])
        else:
            immersed.set_data([], [])
            point_e.set_data([], [])
            arrow.set_position((0, 0))
            arrow.xy = (0, 0)
        label.set_text(f"t = {t[i]:.3f} s   |F| = {math.hypot(*F[i]):.1f} N")
        return chain, immersed, point_e, arrow, label

    return draw


def _animate(motion: _Motion, frames_ms):
    fig, ax = plt.subplots(figsize=(5.2, 4.6))
    draw = _scene(ax, motion)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m] (down)")
    ax.set_title(motion.title, fontsize=10)
    anim = FuncAnimation(fig, draw, frames=len(motion.t), interval=frames_ms, blit=False)
    plt.close(fig)
    return anim


def _end(result, t_end):
    """``t_end``, else the stopping time, else (a run without one) the end of the run (s)."""
    if t_end is not None:
        return float(t_end)
    return float(result.stopping_time if result.stopping_time is not None else result.t[-1])


def _single_motion(result, q0_deg, model, t) -> _Motion:
    from ..models.single import resistance_along
    from ..params import SinglePendulum
    from ..symbolic import _generated as gen

    model = SinglePendulum() if model is None else model
    y = result.sol(t)
    q0 = math.radians(q0_deg)
    unit = np.stack([np.sin(y[0]), np.cos(y[0])], axis=1)
    joints = np.stack([np.zeros_like(unit), model.L * unit], axis=1)
    L_E = np.array([gen.single_kinematics(a, b, model.L, q0)[1] for a, b in y.T])
    E = L_E[:, None] * unit
    _, F = resistance_along(result, q0_deg, model, t)
    return _Motion(t, joints, model.L * math.cos(q0), E, F.T,
                   f"single pendulum, q0 = {q0_deg:g} deg", 0.6 / max(1e-9, abs(F).max()))


def _double_motion(result, q10_deg, q20_deg, model, t) -> _Motion:
    from ..models.double import force_along
    from ..params import DoublePendulum
    from ..symbolic import _generated as gen

    model = DoublePendulum() if model is None else model
    y = result.sol(t)
    q10, q20 = math.radians(q10_deg), math.radians(q20_deg)
    u1 = np.stack([np.sin(y[0]), np.cos(y[0])], axis=1)
    u2 = np.stack([np.sin(y[1]), np.cos(y[1])], axis=1)
    A = model.L1 * u1
    tip = A + model.L2 * u2
    joints = np.stack([np.zeros_like(A), A, tip], axis=1)
    L_E = np.array([gen.double_kinematics(*s, model.L1, model.L2, q10, q20)[1] for s in y.T])
    E = A + L_E[:, None] * u2
    _, F, _, _, _ = force_along(result, q10_deg, q20_deg, model, t)
    F = np.nan_to_num(F)
    surface = model.L1 * math.cos(q10) + model.L2 * math.cos(q20)
    return _Motion(t, joints, surface, E, F.T,
                   f"double pendulum, q10 = {q10_deg:g}, q20 = {q20_deg:g} deg",
                   0.3 / max(1e-9, abs(F).max()))


def _chain_motion(result, q0_deg, chain, t, title=None) -> _Motion:
    from ..models.chain import chain_terms
    from ..studies.chain_study import force_along, joint_positions

    n = chain.n
    y = result.sol(t)
    q0 = np.radians(q0_deg)
    joints = joint_positions(y[:n], chain)  # (frames, n + 1, 2)
    terms = chain_terms(n)
    L_E = np.array([terms(s[:n], s[n:], chain.m, chain.L, q0, chain.g)[n * n + 3 * n + 3]
                    for s in y.T])
    E = joints[:, -2] + L_E[:, None] * np.stack([np.sin(y[n - 1]), np.cos(y[n - 1])], axis=1)
    F = force_along(result, q0_deg, chain, t)
    surface = float(joint_positions(q0, chain)[-1, 1])
    angles = ", ".join(f"{v:g}" for v in q0_deg)
    return _Motion(t, joints, surface, E, F.T, title or f"{n} links, q0 = ({angles}) deg",
                   0.3 / max(1e-9, abs(F).max()))


def animate_single(result, q0_deg, model=None, frames=60, t_end=None):
    """Animation of a single-pendulum ``events`` result from impact to ``t_end`` (default: the
    stopping time, or the end of a run that has none)."""
    t = np.linspace(0.0, _end(result, t_end), frames)
    return _animate(_single_motion(result, q0_deg, model, t), 80)


def animate_double(result, q10_deg, q20_deg, model=None, frames=60, t_end=None):
    """Animation of a double-pendulum ``events`` result from impact to ``t_end`` (default: the
    stopping time, or the end of a run that has none)."""
    t = np.linspace(0.0, _end(result, t_end), frames)
    return _animate(_double_motion(result, q10_deg, q20_deg, model, t), 80)


def animate_chain(result, q0_deg, chain, frames=60, t_end=None, title=None):
    """Animation of an ``events`` result of :func:`granlib.models.chain.simulate_chain` (n links,
    impact angles ``q0_deg`` in degrees) from impact to ``t_end`` (default: the stopping
    time, or the end of a run that has none).

    The joints are :func:`granlib.studies.chain_study.joint_positions`, E and the tip depth the
    generated chain terms', the force at E :func:`granlib.studies.chain_study.force_along`.
    """
    t = np.linspace(0.0, _end(result, t_end), frames)
    return _animate(_chain_motion(result, q0_deg, chain, t, title), 80)


#: Instants between two panels of a strip at which the force is also sampled, so that the
#: arrows have the scale of an animation of the run (its largest force at a fixed length).
_STRIP_SUBSTEPS = 12


def frame_strip(result, q0_deg, model=None, count: int = 6, t_end=None, columns: int = 3,
                title: str | None = None):
    """A strip of ``count`` frames of the animation of ``result``, evenly spaced from impact
    to ``t_end`` (default: the stopping time, or the end of a run that has none), as one
    matplotlib figure: the still version of :func:`animate_single`, :func:`animate_double`
    and :func:`animate_chain` for print, drawn by the same code at the same scale.

    Parameters
    ----------
    result : SimulationResult
        An ``events`` result (its dense output gives the positions).
    q0_deg : float or sequence of float
        The impact angle(s) in degrees: one number for the single pendulum, ``(q10, q20)``
        for the double pendulum, one angle per link for a chain.
    model : SinglePendulum, DoublePendulum or Chain, optional
        The mechanism (default: the paper's single or double pendulum); a
        :class:`~granlib.models.chain.Chain` selects the n-link drawing.
    count : int
        Frames (2 to 24), the first at impact and the last at ``t_end``.
    columns : int
        Frames per row (1 to ``count``); the panels share one scale.
    title : str, optional
        The figure's title (default: the case, as the animation names it).

    Returns
    -------
    matplotlib.figure.Figure
        One axes per frame, in time order, each labelled with its time and the force at E.
    """
    from ..models.chain import Chain
    from ..params import check_count

    count = check_count("count", count, 2, 24)
    columns = check_count("columns", columns, 1, count)
    end = _end(result, t_end)
    t = np.linspace(0.0, end, (count - 1) * _STRIP_SUBSTEPS + 1)
    if isinstance(model, Chain):
        motion = _chain_motion(result, q0_deg, model, t)
    elif np.ndim(q0_deg) == 0:
        motion = _single_motion(result, float(q0_deg), model, t)
    elif len(q0_deg) == 2:
        motion = _double_motion(result, float(q0_deg[0]), float(q0_deg[1]), model, t)
    else:
        raise ParameterError(f"q0_deg must be one angle (single pendulum) or two (double "
                             f"pendulum) without a Chain model (got {q0_deg!r})")
    motion = motion.at(slice(None, None, _STRIP_SUBSTEPS))
    rows = -(-count // columns)
    xlim, zlim = _limits(motion)
    width = 2.5  # inches a frame, its height as the drawing's (equal scales)
    height = width * (zlim[0] - zlim[1]) / (xlim[1] - xlim[0])
    fig, axes = plt.subplots(rows, columns, sharex=True, sharey=True, squeeze=False,
                             figsize=(width * columns + 0.6, (height + 0.45) * rows + 0.7),
                             layout="constrained")
    for k, ax in enumerate(axes.flat):
        if k >= count:
            ax.set_visible(False)
            continue
        _scene(ax, motion, fontsize=8.5, label_above=True)(k)
        if k % columns == 0:
            ax.set_ylabel("z [m] (down)")
        if k >= count - columns:
            ax.set_xlabel("x [m]")
    fig.suptitle(title or motion.title, fontsize=10)
    return fig
