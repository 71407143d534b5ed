"""Synthetic handle trajectories for the target-analysis tests: exact curves over one cycle,
t_j = j / n, in a 240 x 90 x 160 mm box (a toy's handles sit above it, y > 90)."""

from types import SimpleNamespace

import numpy as np
import pytest

from cadtoy.spec.model import Box

PLANES = {"xy": (0, 1), "yz": (1, 2), "xz": (2, 0)}


def times(n=50):
    return np.arange(n) / n


def circle(center=(60, 120, 40), radius=20.0, plane="yz", k=1, n=50):
    i, j = PLANES[plane]
    a = 2 * np.pi * k * times(n)
    p = np.tile(np.asarray(center, float), (n, 1))
    p[:, i] += radius * np.cos(a)
    p[:, j] += radius * np.sin(a)
    return p


def arc(center=(60, 100, 40), radius=30.0, plane="xy", swing=0.7, k=1, n=50):
    """Swings ±``swing`` rad about the second in-plane axis (y for "xy", z for "yz")."""
    i, j = PLANES[plane]
    a = np.pi / 2 + swing * np.sin(2 * np.pi * k * times(n))
    p = np.tile(np.asarray(center, float), (n, 1))
    p[:, i] += radius * np.cos(a)
    p[:, j] += radius * np.sin(a)
    return p


def ellipse(center=(60, 120, 40), a=20.0, b=12.0, plane="yz", k=1, n=50):
    i, j = PLANES[plane]
    s = 2 * np.pi * k * times(n)
    p = np.tile(np.asarray(center, float), (n, 1))
    p[:, i] += a * np.cos(s)
    p[:, j] += b * np.sin(s)
    return p


def line(center=(60, 120, 40), direction=(0, 1, 0), amplitude=15.0, k=1, n=50):
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    return np.asarray(center, float) + np.outer(amplitude * np.sin(2 * np.pi * k * times(n)), d)


def helix(center=(60, 120, 40), radius=15.0, rise=10.0, swing=1.5, axis=1, k=1, n=50):
    """Up and down a helix about world ``axis`` through ``center``: rise mm per rad."""
    i, j = {0: (1, 2), 1: (2, 0), 2: (0, 1)}[axis]  # right-handed about the axis
    th = swing * np.sin(2 * np.pi * k * times(n))
    p = np.tile(np.asarray(center, float), (n, 1))
    p[:, i] += radius * np.cos(th)
    p[:, j] += radius * np.sin(th)
    p[:, axis] += rise * th
    return p


def noisy(points, rng, level=0.01):
    """``points`` plus Gaussian noise of ``level`` x the largest coordinate extent."""
    return points + rng.normal(0.0, level * np.ptp(points, axis=0).max(), points.shape)


def size(points):
    return float(np.ptp(points, axis=0).max())


@pytest.fixture
def curves():
    return SimpleNamespace(
        times=times, circle=circle, arc=arc, ellipse=ellipse, line=line, helix=helix,
        noisy=noisy, size=size,
    )


@pytest.fixture
def box():
    return Box(np.zeros(3), np.array([240.0, 90.0, 160.0]))


@pytest.fixture
def rng():
    return np.random.default_rng(20121106)
