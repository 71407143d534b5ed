"""Closed-form primitive fits that initialise part fitting: line, plane circle (and arc), rate,
simple ratios, angle search.

All exact for noise-free data; arrays are (N, 3) points unless noted.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np


def fit_line(P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares line: (point (3,), unit direction (3,)) by PCA."""
    c = P.mean(0)
    _, _, Vt = np.linalg.svd(P - c, full_matrices=False)
    return c, Vt[0]


def plane_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors (u, v) spanning the plane of ``normal``, with u × v = normal."""
    n = normal / np.linalg.norm(normal)
    helper = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    u = np.cross(helper, n)
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


def fit_circle(P: np.ndarray, normal: np.ndarray) -> tuple[np.ndarray, float]:
    """Circle (or arc) about unit ``normal`` (3,) through the points: algebraic (Kasa) fit.

    Returns (centre (3,), radius); the centre lies in the points' mean plane."""
    u, v = plane_basis(normal)
    x, y = P @ u, P @ v
    A = np.column_stack([x, y, np.ones_like(x)])
    sol, *_ = np.linalg.lstsq(A, x * x + y * y, rcond=None)
    cx, cy = sol[0] / 2, sol[1] / 2
    r = float(np.sqrt(max(sol[2] + cx * cx + cy * cy, 0.0)))
    return cx * u + cy * v + (P @ normal).mean() * normal, r


def angles_about(P: np.ndarray, centre: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(N,) unwrapped angle of each point about ``centre``, measured from u toward v."""
    d = P - centre
    return np.unwrap(np.arctan2(d @ v, d @ u))


def linear_rate(theta: np.ndarray, angle: np.ndarray) -> tuple[float, float]:
    """Least-squares ``angle ≈ rate * theta + offset``: (rate, offset)."""
    A = np.column_stack([theta, np.ones_like(theta)])
    (rate, off), *_ = np.linalg.lstsq(A, angle, rcond=None)
    return float(rate), float(off)


def null_vector(A: np.ndarray) -> tuple[np.ndarray, float]:
    """Unit vector minimising |A x| (last right singular vector) and its singular value."""
    _, s, Vt = np.linalg.svd(A, full_matrices=False)
    return Vt[-1], float(s[-1])


def lstsq(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares solution of ``A x = b`` and its residual RMS."""
    x, *_ = np.linalg.lstsq(A, b, rcond=None)
    return x, float(np.sqrt(np.mean((A @ x - b) ** 2)))


def search_angle(score, grid: int = 48, keep: int = 2, iters: int = 25) -> list[float]:
    """Minimise ``score(angle)`` over a full turn: a ``grid`` scan, then golden-section
    refinement of the ``keep`` best cells. Returns the refined angles, best first."""
    g = np.linspace(-np.pi, np.pi, grid, endpoint=False)
    s = np.array([score(a) for a in g])
    s = np.where(np.isfinite(s), s, np.inf)
    out = []
    half = np.pi / grid
    for i in np.argsort(s)[:keep]:
        lo, hi = g[i] - half, g[i] + half
        for _ in range(iters):
            m1, m2 = hi - 0.618 * (hi - lo), lo + 0.618 * (hi - lo)
            if score(m1) < score(m2):
                hi = m2
            else:
                lo = m1
        out.append(((lo + hi) / 2, score((lo + hi) / 2)))
    return [a for a, _ in sorted(out, key=lambda t: t[1])]


def simple_ratios(rate: float, tol: float = 5e-3, max_den: int = 60,
                  count: int = 3) -> list[Fraction]:
    """The nearest fraction with denominator <= ``max_den`` to a measured turn rate, then up to
    ``count`` others within ``tol`` (relative, at least absolute), smallest denominators first.
    Turn rates are ratios of small integers: the simple ones keep noise from inventing huge
    tooth counts, the nearest one keeps an exact rate exact."""
    near = {}
    for q in range(1, max_den + 1):
        f = Fraction(round(rate * q), q)
        near.setdefault(f, abs(float(f) - rate))
    best = min(near, key=near.get)
    close = [f for f, err in near.items() if err <= tol * max(1.0, abs(rate)) and f != best]
    return [best] + close[:count]
