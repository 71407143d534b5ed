"""Periods by FFT (paper 5.2): 1/k of the cycle, exact on sampled motions."""

import numpy as np
import pytest

from cadtoy.analysis.period import amplitudes, peak_k, turns_k

SCALE = 300.0


@pytest.mark.parametrize("n", [50, 8])
@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_periods_found_exactly(curves, k, n):
    if n == 8 and k == 4:
        pytest.skip("k = 4 of 8 frames is the Nyquist limit: only two distinct positions")
    for points in (curves.circle(k=k, n=n), curves.line(k=k, n=n), curves.arc(k=k, n=n)):
        assert peak_k(points, SCALE) == k
        assert turns_k(points, SCALE) == k


def test_nyquist_motion_is_seen(curves):
    t = curves.times(8)
    points = np.column_stack([t * 0, np.cos(2 * np.pi * 4 * t), t * 0])
    assert turns_k(points, SCALE) == 4
    assert amplitudes(points)[-1] == pytest.approx(1.0)


def test_amplitudes_are_mm(curves):
    amp = amplitudes(curves.line(amplitude=15.0, k=3))
    assert amp[2] == pytest.approx(15.0)
    assert np.delete(amp, 2).max() < 1e-9


def test_weak_fundamental_sets_the_period(curves):
    """An eccentric ellipse cam: the 2nd harmonic dominates, yet the motion repeats once."""
    t = curves.times()
    y = 10 * np.cos(4 * np.pi * t) + 2 * np.cos(2 * np.pi * t)
    points = np.column_stack([0 * t + 50, y + 120, 0 * t + 40])
    assert peak_k(points, SCALE) == 2
    assert turns_k(points, SCALE) == 1


def test_sawtooth_with_three_lobes(curves):
    """A three-lobe snail cam lift: slow rise, sudden drop, three times per cycle."""
    t = curves.times(60)
    y = 12 * np.mod(3 * t, 1.0)
    points = np.column_stack([0 * t, y, 0 * t])
    assert turns_k(points, SCALE) == 3


def test_static_is_zero(curves):
    points = np.tile([10.0, 20.0, 30.0], (50, 1))
    assert peak_k(points, SCALE) == turns_k(points, SCALE) == 0
    jitter = points + 1e-9 * np.sin(np.arange(50))[:, None]
    assert turns_k(jitter, SCALE) == 0
