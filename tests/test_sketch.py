"""The mechanism sketches: they draw, and what they draw is where granlib's kinematics put it.

The points come from the symbolic positions of :mod:`granlib.symbolic.derivation`; the depth
z_T and the distance L_E come from the generated kernels.  The two are independent code paths
(lambdified vectors against generated scalars), so agreement is a real check of the sketch's
geometry.
"""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from granlib.chapters import sketch  # noqa: E402
from granlib.params import DoublePendulum, SinglePendulum  # noqa: E402

#: Same quantity through two code paths, both in double precision.
TOL = 1e-12


def _drawn_vertices(ax):
    return np.vstack([line.get_xydata() for line in ax.lines])


def _is_drawn(ax, point):
    return np.any(np.all(np.abs(_drawn_vertices(ax) - point) < TOL, axis=1))


@pytest.mark.parametrize("q_deg, q0_deg, model", [
    (12.0, 30.0, None),
    (-20.0, 30.0, None),
    (40.0, 60.0, SinglePendulum(L=0.8)),
])
def test_single_sketch_tip_where_the_kinematics_say(q_deg, q0_deg, model):
    ax, pts = sketch.sketch_single(q_deg, q0_deg, model)
    L = (model or SinglePendulum()).L
    T, E, O = pts["T"], pts["E"], pts["O"]
    assert np.hypot(*(T - O)) == pytest.approx(L, abs=TOL)                 # the rod's length
    assert math.degrees(math.atan2(T[0], T[1])) == pytest.approx(q_deg)   # angle from +z
    assert T[1] - pts["surface"] == pytest.approx(pts["z_T"], abs=TOL)   # depth below surface
    assert np.hypot(*(E - O)) == pytest.approx(pts["L_E"], abs=TOL)
    assert _is_drawn(ax, T) and _is_drawn(ax, E) and _is_drawn(ax, O)
    assert ax.yaxis_inverted(), "z points downward, as in the paper's figures"
    labels = {t.get_text() for t in ax.texts}
    assert {"O", "E", "T", "$q$", "$L_E$", "$z_T$"} <= labels
    plt.close(ax.figure)


def test_single_sketch_at_impact_the_tip_touches_the_surface():
    ax, pts = sketch.sketch_single(30.0, 30.0)
    assert pts["z_T"] == pytest.approx(0.0, abs=TOL)
    assert pts["T"][1] == pytest.approx(pts["surface"], abs=TOL)
    plt.close(ax.figure)


@pytest.mark.parametrize("q1_deg, q2_deg, model", [
    (62.0, 30.0, None),
    (40.0, 10.0, DoublePendulum(L1=0.4, L2=0.3)),
])
def test_double_sketch_tip_where_the_kinematics_say(q1_deg, q2_deg, model):
    ax, pts = sketch.sketch_double(q1_deg, q2_deg, model=model)
    m = model or DoublePendulum()
    O, A, E, T = pts["O"], pts["A"], pts["E"], pts["T"]
    assert np.hypot(*(A - O)) == pytest.approx(m.L1, abs=TOL)
    assert np.hypot(*(T - A)) == pytest.approx(m.L2, abs=TOL)
    assert math.degrees(math.atan2(*(A - O))) == pytest.approx(q1_deg)
    assert math.degrees(math.atan2(*(T - A))) == pytest.approx(q2_deg)
    assert T[1] - pts["surface"] == pytest.approx(pts["z_T"], abs=TOL)
    assert np.hypot(*(E - A)) == pytest.approx(pts["L_E"], abs=TOL)
    assert all(_is_drawn(ax, p) for p in (O, A, E, T))
    labels = {t.get_text() for t in ax.texts}
    assert {"O", "A", "E", "T", "$q_1$", "$q_2$", "$L_E$", "$z_T$"} <= labels
    plt.close(ax.figure)
