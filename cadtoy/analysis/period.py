"""Period of a trajectory by FFT of its x, y, z coordinates (paper 5.2).

A trajectory sampled at t_j = j / N over one cycle has period 1/k when it repeats k times per
cycle; k = 0 means it does not move.
"""

from __future__ import annotations

import numpy as np

from cadtoy.analysis.tolerance import DEFAULT, Tolerance


def amplitudes(points: np.ndarray) -> np.ndarray:
    """(N, 3) trajectory -> (N // 2,) amplitude, mm, of frequencies 1 .. N // 2 cycles per cycle.

    Each entry is the largest sinusoid amplitude over the x, y and z coordinates.
    """
    n = len(points)
    amp = np.abs(np.fft.rfft(points, axis=0))[1 : n // 2 + 1] * (2.0 / n)
    if n % 2 == 0:
        amp[-1] /= 2.0  # the Nyquist bin has no mirror image
    return amp.max(axis=1)


def is_static(points: np.ndarray, scale: float, tol: Tolerance = DEFAULT) -> bool:
    """True when the (N, 3) trajectory's peak-to-peak extent is at most ``tol.static * scale``."""
    return float(np.ptp(points, axis=0).max()) <= tol.static * scale


def peak_k(points: np.ndarray, scale: float, tol: Tolerance = DEFAULT) -> int:
    """The paper's rule: the frequency of largest modulus over x, y, z, DC excluded; 0 static."""
    if is_static(points, scale, tol):
        return 0
    return int(np.argmax(amplitudes(points))) + 1


def turns_k(points: np.ndarray, scale: float, tol: Tolerance = DEFAULT) -> int:
    """Repetitions per cycle (0 if static): the largest divisor d of :func:`peak_k` such that
    every frequency with amplitude >= ``tol.significant`` x the peak is a harmonic m d of it, or
    the alias N - m d of a harmonic below the sampling rate (m d < N).

    This equals :func:`peak_k` unless weaker frequencies that are not its harmonics are present
    (an eccentric ellipse cam: a strong 2nd harmonic over a weak 1st), where the motion repeats
    only d times per cycle and an axis turning ``peak_k`` times could not produce it.
    """
    n = len(points)
    peak = peak_k(points, scale, tol)
    if peak == 0:
        return 0
    amp = amplitudes(points)
    present = np.flatnonzero(amp >= tol.significant * amp.max()) + 1

    def explains(d: int) -> bool:
        harmonics = np.arange(d, n, d)
        return bool(np.all(np.isin(present, np.concatenate([harmonics, n - harmonics]))))

    return next(d for d in range(peak, 0, -1) if peak % d == 0 and explains(d))  # d = 1 always
