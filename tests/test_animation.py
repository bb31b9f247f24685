"""Tests of granlib/chapters/animation.py: the frames show the computed motion."""

import gc

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from granlib.chapters.animation import animate_double, animate_single, to_offline_html  # noqa: E402
from granlib.models.double import simulate_double  # noqa: E402
from granlib.models.single import simulate_single  # noqa: E402


# the frames are drawn one by one, never rendered as a whole: matplotlib warns about that
@pytest.mark.filterwarnings("ignore:Animation was deleted without rendering")
def test_single_frames_follow_the_rod():
    r = simulate_single(30.0, -3.0)
    anim = animate_single(r, 30.0, frames=12)
    artists = anim._func(11)  # the last frame: the paper's stopping time
    chain = artists[0]
    x, z = (np.asarray(a) for a in chain.get_data())
    q = r.sol(r.stopping_time)[0, 0]
    assert np.allclose([x[-1], z[-1]], [0.5 * np.sin(q), 0.5 * np.cos(q)])
    immersed = artists[1]
    assert len(immersed.get_xdata()) == 2  # the tip is in the bed
    del anim, artists, chain, immersed
    gc.collect()  # collect here, where the warning filter applies


def test_double_animation_renders():
    r = simulate_double(75.0, 45.0, -5.0, -5.0)
    anim = animate_double(r, 75.0, 45.0, frames=6)
    html = to_offline_html(anim)
    assert html.count("data:image/png;base64") >= 6
    assert "https://" not in html and "http://" not in html
    # the frame shrinks to its column on a narrow screen
    assert 'style="max-width: 100%; height: auto"' in html
    assert '<div class="animation" style="max-width: 100%">' in html
    assert 'class="anim-slider" style="max-width: 100%"' in html


@pytest.mark.filterwarnings("ignore:Animation was deleted without rendering")
def test_a_run_without_a_stopping_time_is_animated_to_its_end_with_alt_text():
    r = simulate_single(30.0, -4.0)  # the rod swings out of the bed
    assert r.stopping_time is None
    anim = animate_single(r, 30.0, frames=3)
    html = to_offline_html(anim, alt='rod & "bed"')
    assert 'alt="rod &amp; &quot;bed&quot;"' in html
    label = anim._func(2)[-1]
    assert label.get_text().startswith(f"t = {r.t[-1]:.3f} s")
    del anim
    gc.collect()


def test_frame_strip_draws_the_animation_from_impact_to_the_stop():
    import matplotlib.pyplot as plt

    from granlib.chapters.animation import frame_strip
    from granlib.params import ParameterError

    r = simulate_single(30.0, -3.0)
    fig = frame_strip(r, 30.0, count=5, columns=3)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 5 and len(fig.axes) == 6  # the sixth cell of the grid left empty
    times = np.linspace(0.0, r.stopping_time, 5)
    for ax, t in zip(axes, times, strict=True):
        assert ax.get_title().startswith(f"t = {t:.3f} s")
        x, z = (np.asarray(a) for a in ax.lines[2].get_data())  # surface, pivot, chain
        q = r.sol(t)[0, 0]
        assert np.allclose([x[-1], z[-1]], [0.5 * np.sin(q), 0.5 * np.cos(q)])
    # at impact the tip is at the surface: nothing immersed; at the stop it is in the bed
    assert len(axes[0].lines[3].get_xdata()) == 0
    assert len(axes[-1].lines[3].get_xdata()) == 2
    # one scale for every frame, as in the animation
    assert len({ax.get_xlim() for ax in axes}) == 1 and len({ax.get_ylim() for ax in axes}) == 1
    plt.close(fig)

    r2 = simulate_double(75.0, 45.0, -5.0, -5.0)
    fig = frame_strip(r2, (75.0, 45.0), count=2, columns=2)
    chain = fig.axes[1].lines[2]
    q1, q2 = r2.sol(r2.stopping_time)[:2, 0]
    tip = [0.3 * np.sin(q1) + 0.5 * np.sin(q2), 0.3 * np.cos(q1) + 0.5 * np.cos(q2)]  # L1, L2
    assert len(chain.get_xdata()) == 3  # O, A and the tip
    assert np.allclose([chain.get_xdata()[-1], chain.get_ydata()[-1]], tip)
    assert fig.get_suptitle() == "double pendulum, q10 = 75, q20 = 45 deg"
    plt.close(fig)
    with pytest.raises(ParameterError, match="count"):
        frame_strip(r, 30.0, count=1)
    with pytest.raises(ParameterError, match="q0_deg"):
        frame_strip(r, (1.0, 2.0, 3.0))
