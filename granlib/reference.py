"""The published numbers this book compares with, as published: used for comparison (and for
the frames of the paper's figures), never in a computation.

Sources:

* Lee & Marghitu, *Impact of a Planar Kinematic Chain with Granular Matter*, The Mathematica
  Journal -- the ``Print`` outputs of the single-pendulum section (q0 = 30 deg) and of the
  double-pendulum section (q10 = 75 deg, q20 = 45 deg), and the frames of their figures;
* Marghitu & Lee, *Analytical and Experimental Analysis of a Free Link in Contact with a
  Granular Medium*, The Scientific World Journal 2013, 808574 (doi 10.1155/2013/808574) -- the
  measured stopping times of a free link dropped into a granular bed
  (:data:`FREE_LINK_MEASURED`), the one experiment of this resistance law's family, and its
  eta_v and lambda (:data:`FREE_LINK_COEFFICIENTS`: the paper's own values, which is why the
  free-link study runs the paper's coefficients).
"""

from __future__ import annotations

#: Single pendulum, q0 = 30 deg: impact angular velocity (rad/s) -> the printed stopping time
#: (s), as the paper prints it (the text of its ``Print`` output).
SINGLE_PRINTED = {-3.0: "0.430259", -1.5: "0.474437", -0.1: "0.553072"}

#: Double pendulum, q10 = 75 deg, q20 = 45 deg: q10' = q20' (rad/s) -> the printed stopping time
#: (s), as printed: Mathematica drops the trailing zero of 0.539810, so the paper has 0.53981.
DOUBLE_PRINTED = {-5.0: "0.389631", -3.0: "0.457272", -1.0: "0.53981"}

#: The printed stopping times as numbers (s), for comparisons: ``SINGLE_PRINTED`` read as floats.
SINGLE_STOPPING_TIMES = {rate: float(text) for rate, text in SINGLE_PRINTED.items()}

#: The printed stopping times as numbers (s), for comparisons: ``DOUBLE_PRINTED`` read as floats.
DOUBLE_STOPPING_TIMES = {rate: float(text) for rate, text in DOUBLE_PRINTED.items()}

#: Number of significant digits the paper prints (Mathematica's default of six).
PRINTED_DIGITS = 6

#: Marghitu & Lee (2013): a free link striking a granular bed at angle q(0) from the vertical
#: (deg) -> its measured ``(impact speed (m/s), stopping time (s))`` pairs, as published (the
#: stopping time "from the moment of impact until the vertical velocity of the link end is
#: zero").  The public text gives neither the link's length, mass and diameter nor the bed's
#: medium and density.
FREE_LINK_MEASURED = {
    0.0: (("1.53", "0.033"), ("2.06", "0.029"), ("2.47", "0.027")),
    32.0: (("1.26", "0.027"), ("1.87", "0.022"), ("2.33", "0.020")),
    55.0: (("1.45", "0.017"), ("1.98", "0.015"), ("2.43", "0.013")),
}

#: Marghitu & Lee's (2013) resistance coefficients of the same law: eta_v and the depth
#: exponent lambda, plunging and withdrawing (the paper's own values, Eq. 4).
FREE_LINK_COEFFICIENTS = {"eta_v_plunge": 10.0, "lambda_plunge": 1.4, "eta_v_withdraw": 0.5,
                          "lambda_withdraw": 1.7}


def free_link_measured() -> dict:
    """:data:`FREE_LINK_MEASURED` as numbers: ``{angle (deg): ((speed (m/s), time (s)), ...)}``,
    slowest first."""
    return {q: tuple((float(v), float(t)) for v, t in pairs)
            for q, pairs in FREE_LINK_MEASURED.items()}


#: Plot frames (PlotRange) of the paper's figures: quantity -> (low, high).
SINGLE_FRAMES = {"q_deg": (-30.0, 33.0), "dq": (-3.8, 0.2)}
DOUBLE_FRAMES = {"q1_deg": (-44.0, 80.0), "q2_deg": (40.0, 72.0), "dq1": (-9.0, 0.4),
                 "dq2": (-5.5, 7.0)}


def printed(model: str, rate: float) -> str | None:
    """The paper's printed stopping time of one of its cases, as the paper prints it.

    Parameters
    ----------
    model : {"single", "double"}
        The single pendulum (q0 = 30 deg) or the double pendulum (q10 = 75, q20 = 45 deg).
    rate : float
        The impact angular velocity (rad/s): q0' of the single pendulum, q10' = q20' of the
        double pendulum.

    Returns
    -------
    str or None
        The text the paper prints (``"0.53981"``, not ``"0.539810"``), or None for a case the
        paper did not run.
    """
    table = {"single": SINGLE_PRINTED, "double": DOUBLE_PRINTED}.get(model)
    if table is None:
        raise ValueError(f"model must be 'single' or 'double' (got {model!r})")
    return table.get(float(rate))
