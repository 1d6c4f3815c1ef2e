"""The experiment's input oscillation: peak to peak of the band-passed input, per joint."""

import numpy as np
import pytest

from armctl.analysis import input_oscillation


def _loop(t):
    """200 Hz samples: a slow trajectory torque, a 20 Hz oscillation of 2.3 N m peak to peak
    on u3, a 100 Hz alternation of 0.2 N m peak to peak on u2."""
    slow = 1.5 + 0.3 * np.sin(2 * np.pi * t / 15)
    u1 = slow
    u2 = slow + 0.1 * (-1.0) ** np.arange(t.size)
    u3 = slow + 1.15 * np.sin(2 * np.pi * 20 * t)
    return np.column_stack([u1, u2, u3])


def test_the_band_sees_20_hz_as_it_sees_100_hz():
    t = np.arange(0.0, 20.0, 0.005)
    osc = input_oscillation(t, _loop(t), (6.0, 20.0))
    p2p, f = osc["peak_to_peak"], osc["frequency_hz"]
    assert p2p[0] < 0.01 and np.isfinite(f[0])  # the trajectory itself is not an oscillation
    assert p2p[1] == pytest.approx(0.2, rel=0.02) and f[1] == pytest.approx(100.0, abs=0.1)
    sampled = np.ptp(1.15 * np.sin(2 * np.pi * 20 * t))  # 2.3 N m read at 200 Hz samples
    assert p2p[2] == pytest.approx(sampled, rel=0.02) and f[2] == pytest.approx(20.0, abs=0.1)
    # the second difference over 4 (the 100 Hz-weighted metric) reads the 20 Hz one ten
    # times smaller than its amplitude: the reason for this metric
    d2 = np.diff(_loop(t)[t >= 6.0], 2, axis=0) / 4
    rms = np.sqrt(np.mean(d2**2, axis=0))
    assert rms[2] < 0.15 * 1.15 and rms[1] == pytest.approx(0.1, rel=0.02)


def test_a_window_without_samples_gives_nan():
    t = np.arange(0.0, 1.0, 0.005)
    osc = input_oscillation(t, _loop(t), (6.0, 20.0))
    assert all(np.isnan(osc["peak_to_peak"]))
