"""The figures of the chapter on the two resistance laws (``notebooks/laws.ipynb``).

Each ``*_figure`` function takes the results of :mod:`granlib.studies.laws` and returns a
matplotlib figure; the chapter glues it.  :func:`force_panels` computes the static forces the
first figure draws (and :func:`force_rows` lays them out for its data file).  Colours and line
styles name the laws the same way in every figure.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import FixedLocator, FormatStrFormatter, NullFormatter

from ..studies import laws
from ..studies.laws import LAW_LABELS

__all__ = ["LAW_STYLES", "FORCE_LABELS", "FORCE_PANELS", "force_panels", "force_rows",
           "force_depth_figure", "rate_scan_figure", "zeta_figure",
           "history_figure", "moment_figure", "dem_depth_figure", "free_link_figure",
           "FREE_LINK_LAWS"]

#: One style per law, in every figure of the chapter.
LAW_STYLES = {"point": dict(color="k", ls="-", marker="o"),
              "sideways": dict(color="#1f77b4", ls="--", marker="s"),
              "plunge": dict(color="#d62728", ls=":", marker="^")}


#: The laws' names in the static-force figure (a static force has no method to name).
FORCE_LABELS = {"point": "paper's law, Eq. (3)-(4)", "sideways": LAW_LABELS["sideways"],
                "plunge": LAW_LABELS["plunge"]}


def _panels(count, width=5.2, height=3.8, sharey=False):
    """One row of ``count`` panels, the figure at most 11 inches wide: ``(fig, axes)``."""
    fig, axes = plt.subplots(1, count, figsize=(min(11.0, width * count), height),
                             layout="constrained", sharey=sharey, squeeze=False)
    return fig, axes[0]


def _legend(fig, ax, ncols):
    """The legend of ``ax``'s lines, once, under the panels."""
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=ncols, frameon=False)


def _line(law):
    """The law's style without its marker (for a curve)."""
    return {k: v for k, v in LAW_STYLES[law].items() if k != "marker"}


#: The static-force figure's panels: (title, the rod's angle from the vertical in degrees, the
#: direction it is pushed, the component of the force drawn: 0 for x, 1 for z).
FORCE_PANELS = (("vertical rod, pushed down", 0.0, "down", 1),
                ("vertical rod, pushed sideways", 0.0, "sideways", 0),
                ("rod at 45°, pushed down", 45.0, "down", 1))


def force_panels(depths, nodes: int = 16, panels=FORCE_PANELS):
    """The curves of :func:`force_depth_figure`: for each of ``panels``, its title and the
    resisting force (N, positive) of the paper's law and of RFT's two calibrations
    (:func:`granlib.studies.laws.static_forces`) at each of ``depths`` (m).

    Returns
    -------
    list of (str, dict)
        ``(title, {"point": array, "sideways": array, "plunge": array})`` per panel.
    """
    out = []
    for title, q_deg, direction, component in panels:
        curves = {}
        for rule in ("sideways", "plunge"):
            f = laws.static_forces(depths, q_deg, direction, law=rule, nodes=nodes)
            curves.setdefault("point", -f["point"][component])
            curves[rule] = -f["rft"][component]
        out.append((title, curves))
    return out


def force_rows(depths, panels) -> list[list]:
    """The rows of the static-force figure's data file: panel, depth (m), the point law's and
    the two calibrations' forces (N), one row per panel and depth of :func:`force_panels`."""
    return [[title, float(z), float(cv["point"][i]), float(cv["sideways"][i]),
             float(cv["plunge"][i])] for title, cv in panels for i, z in enumerate(depths)]


def force_depth_figure(depths, panels):
    """Static force against depth, one panel per ``(title, {law: force array})`` of
    ``panels`` (forces in N, positive: resisting), log-log, with the depth exponents 2 and
    2.4 drawn for reference."""
    fig, axes = _panels(len(panels), 3.7, 3.9, sharey=True)
    depths = np.asarray(depths)
    for ax, (title, curves) in zip(axes, panels, strict=True):
        for law, force in curves.items():
            ax.loglog(1e3 * depths, force, lw=1.8, label=FORCE_LABELS[law], **_line(law))
        ax.set_title(title)
        ax.set_xlabel("depth of the tip [mm]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("static force [N]")
    _legend(fig, axes[0], 3)
    return fig


def rate_scan_figure(scans):
    """Stopping time against the impact rate, one panel per ``(title, {law: (rates, times)})``
    of ``scans`` (a time None is a run that did not stop, left out of its line)."""
    fig, axes = _panels(len(scans))
    for ax, (title, curves) in zip(axes, scans, strict=True):
        for law, (rates, times) in curves.items():
            pts = [(r, t) for r, t in zip(rates, times, strict=True) if t is not None]
            if pts:
                r, t = zip(*pts, strict=True)
                ax.plot(r, t, lw=1.4, ms=5, label=LAW_LABELS[law], **LAW_STYLES[law])
        ax.set_title(title)
        ax.set_xlabel("impact angular velocity [rad/s]")
        ax.set_ylabel("stopping time [s]")
        ax.grid(True, alpha=0.4)
    _legend(fig, axes[0], 3)
    return fig


def zeta_figure(panels, marks):
    """Stopping time against the scale factor zeta (log axis), one panel per ``(title,
    zetas, times, point_time)``; ``marks`` maps a law to its calibrated zeta, drawn as a
    vertical line."""
    fig, axes = _panels(len(panels))
    for ax, (title, zetas, times, point_time) in zip(axes, panels, strict=True):
        pts = [(z, t) for z, t in zip(zetas, times, strict=True) if t is not None]
        if pts:
            z, t = zip(*pts, strict=True)
            ax.semilogx(z, t, color="0.3", marker="o", ms=5, lw=1.4,
                        label="distributed law (RFT)")
        missed = [z for z, t in zip(zetas, times, strict=True) if t is None]
        if missed:  # on the bottom edge of the panel: a run has no time to draw it at
            ax.plot(missed, [0.04] * len(missed), transform=ax.get_xaxis_transform(),
                    ls="none", marker="x", color="#d62728", ms=8, clip_on=False,
                    label="no stop (drawn on the bottom edge)")
        if point_time is not None:
            ax.axhline(point_time, **_line("point"), lw=1.0, label=LAW_LABELS["point"])
        for law, zeta in marks.items():
            ax.axvline(zeta, color=LAW_STYLES[law]["color"], ls=LAW_STYLES[law]["ls"], lw=1.2,
                       label=f"zeta of {LAW_LABELS[law]}")
        ax.set_xscale("log")
        ax.set_title(title)
        ax.set_xlabel("scale factor zeta")
        ax.set_ylabel("stopping time [s]")
        ax.grid(True, which="both", alpha=0.3)
    _legend(fig, axes[-1], 2)
    return fig


def history_figure(panels):
    """The last link's angle against time, one panel per ``(title, {law: (t, q_deg)})``."""
    fig, axes = _panels(len(panels))
    for ax, (title, curves) in zip(axes, panels, strict=True):
        for law, (t, q) in curves.items():
            ax.plot(t, q, lw=1.6, label=LAW_LABELS[law], **_line(law))
        ax.set_title(title)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("angle of the striking link [deg]")
        ax.grid(True, alpha=0.4)
    _legend(fig, axes[0], 3)
    return fig


def moment_figure(panels):
    """The moment about E that the point force leaves out, beside the generalized force of the
    resultant at E on the striking link, one panel per ``(title, t, moment, at_E)``."""
    fig, axes = _panels(len(panels), height=3.6)
    for ax, (title, t, moment, at_e) in zip(axes, panels, strict=True):
        ax.plot(t, at_e, color="0.3", lw=1.4, label="resultant at E, on the striking link")
        ax.plot(t, moment, color="#d62728", lw=1.6, label="moment about E (left out by a "
                                                          "point force)")
        ax.set_title(title)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("generalized force [N m]")
        ax.grid(True, alpha=0.4)
    _legend(fig, axes[0], 2)
    return fig


def dem_depth_figure(panels):
    """The discrete-element forces against depth beside the two laws' forms, one panel per
    angle of :func:`granlib.studies.dem.depth_panels` (log-log): the binned plunging (filled)
    and withdrawing (open) forces, the free power fit through each, and the paper's form
    (exponent 1 + lambda) and RFT's (exponent 2) with their prefactors fitted to the same
    samples -- so that only the shape is compared."""
    fig, axes = _panels(len(panels), 3.7, 4.1, sharey=True)
    for ax, panel in zip(axes, panels, strict=True):
        for direction, marker in (("plunge", "o"), ("withdraw", "s")):
            if direction not in panel:
                continue
            d = panel[direction]
            z = np.geomspace(d["fit"].z_min, d["fit"].z_max, 50)
            filled = direction == "plunge"
            ax.loglog(1e3 * d["z"], d["force"], ls="none", marker=marker, ms=4.5,
                      color="0.35", mfc="0.35" if filled else "none",
                      label=f"grains, {direction} (binned means)")
            ax.loglog(1e3 * z, d["fit"](z), color="0.35", lw=1.0,
                      label=f"grains, {direction}: free power fit")
            for law, key in (("point", "paper"), ("sideways", "rft")):
                exponent, prefactor = d[key]
                if prefactor:
                    ax.loglog(1e3 * z, prefactor * z ** exponent, lw=1.3, **_line(law),
                              label=(f"{'paper' if key == 'paper' else 'RFT'}'s form, "
                                     f"{direction}: z^{exponent:g}"))
        ax.set_title(f"rod at {panel['angle_deg']:g}° from the vertical")
        ax.xaxis.set_major_locator(FixedLocator([2, 5, 10, 20, 50, 100]))
        ax.xaxis.set_major_formatter(FormatStrFormatter("%g"))
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("depth of the tip [mm]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("resisting force on the rod [N]")
    _legend(fig, axes[0], 2)
    return fig


#: The free link's two laws, styled as the pendulums' point law and sideways-calibrated RFT.
FREE_LINK_LAWS = {"point": ("point", "point force (the paper's law)"),
                  "rft": ("sideways", "RFT, calibrated sideways")}


def free_link_figure(measured, best, fits):
    """Stopping time against impact speed, one panel per angle of ``measured`` (``{angle:
    ((speed, time), ...)}``, m/s and s): the measured points, each law's closest sample
    (``best``: ``{law: FreeLinkRun or None}``) and, shaded, the range of the samples that fit
    all nine (``fits``: ``{law: [FreeLinkRun, ...]}``)."""
    angles = sorted(measured)
    fig, axes = _panels(len(angles), 3.7, 3.9, sharey=True)
    for i, (ax, angle) in enumerate(zip(axes, angles, strict=True)):
        speeds = [v for v, _ in measured[angle]]
        ax.plot(speeds, [1e3 * t for _, t in measured[angle]], ls="none", marker="X", ms=9,
                color="k", zorder=5, label="measured (Marghitu & Lee 2013)")
        for law, (style, label) in FREE_LINK_LAWS.items():
            runs = fits.get(law) or []
            if runs:
                times = np.array([[np.nan if t is None else 1e3 * t for t in r.times[i]]
                                  for r in runs])
                ax.fill_between(speeds, np.nanmin(times, axis=0), np.nanmax(times, axis=0),
                                color=LAW_STYLES[style]["color"], alpha=0.15, lw=0,
                                label=f"{label}: the samples that fit")
            run = best.get(law)
            if run is not None:
                pts = [(v, 1e3 * t) for v, t in zip(speeds, run.times[i], strict=True)
                       if t is not None]
                if pts:
                    ax.plot(*zip(*pts, strict=True), lw=1.5, ms=5, **LAW_STYLES[style],
                            label=f"{label}: the closest sample")
        ax.set_title(f"link at {angle:g}° from the vertical")
        ax.set_xlabel("impact speed [m/s]")
        ax.grid(True, alpha=0.4)
    axes[0].set_ylabel("stopping time [ms]")
    _legend(fig, axes[0], 2)
    return fig
