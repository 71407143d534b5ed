"""Primitive fits of a trajectory (paper 5.2): line, circle or arc, ellipse (planar), helix (space).

Every fit takes the (N, 3) trajectory and its :class:`~cadtoy.analysis.pca.Pca` and reports
``rms``, the root-mean-square orthogonal distance of the points to the primitive, mm. Planar fits
work in the PCA plane; their residual includes the out-of-plane distance. Angles ``theta`` (N,)
are per frame, rad, unwrapped along the cycle. A fit that the data cannot support (too few or
collinear points) returns None.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np
from scipy.optimize import least_squares

from cadtoy.analysis.pca import Pca, flipped

TWO_PI = 2.0 * np.pi
_MAX_NFEV = 60  # Levenberg-Marquardt evaluations: ample for a good start, cheap for a bad one


@dataclass(frozen=True, eq=False)
class LineFit:
    """A straight back-and-forth motion: ``point`` (3,) centroid, ``direction`` (3,) unit
    (canonical sign), ``travel`` mm covered along it."""

    rms: float
    point: np.ndarray
    direction: np.ndarray
    travel: float
    kind: str = "line"


@dataclass(frozen=True, eq=False)
class CircleFit:
    """A circle through the trajectory: ``kind`` "circle" when the motion winds round the centre,
    "arc" when it swings back and forth (winding 0, so angular coverage < 2π).

    ``center`` (3,), ``normal`` (3,) unit canonical, ``radius`` mm, ``u`` (3,) unit in-plane
    reference: ``theta`` runs from ``u`` toward ``normal x u``. ``winding`` signed turns per
    cycle about ``normal``; ``coverage`` rad, 2π minus the largest angular gap between samples.
    """

    rms: float
    center: np.ndarray
    normal: np.ndarray
    radius: float
    u: np.ndarray
    theta: np.ndarray
    winding: int
    coverage: float
    kind: str

    @property
    def swing(self) -> float:
        """Angle swept back and forth, rad (of an arc; 2π|winding| for a circle)."""
        return float(np.ptp(self.theta))


@dataclass(frozen=True, eq=False)
class EllipseFit:
    """An ellipse: ``center`` (3,), ``normal`` (3,) unit canonical, ``major`` (3,) unit direction
    of the semi-axis ``a`` >= ``b`` (mm); the point of frame j is center + a cos θ_j major +
    b sin θ_j (normal x major). ``winding``: signed turns per cycle about ``normal``."""

    rms: float
    center: np.ndarray
    normal: np.ndarray
    major: np.ndarray
    a: float
    b: float
    theta: np.ndarray
    winding: int
    kind: str = "ellipse"


@dataclass(frozen=True, eq=False)
class HelixFit:
    """A helix traversed back and forth: ``point`` (3,) on the axis at mid-travel, ``axis`` (3,)
    unit canonical, ``radius`` mm, ``pitch`` mm of rise along ``axis`` per turn (signed, > 0
    right-handed). The point of frame j is point + radius (cos θ_j u + sin θ_j (axis x u)) +
    pitch (θ_j - θ_mid) / 2π axis, θ_mid the middle of the range of ``theta``."""

    rms: float
    point: np.ndarray
    axis: np.ndarray
    radius: float
    pitch: float
    u: np.ndarray
    theta: np.ndarray
    kind: str = "helix"

    @property
    def swing(self) -> float:
        """Angle turned back and forth, rad."""
        return float(np.ptp(self.theta))

    @property
    def rise(self) -> float:
        """Travel along the axis, mm."""
        return abs(self.pitch) * self.swing / TWO_PI


Fit = LineFit | CircleFit | EllipseFit | HelixFit


def _frozen(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.setflags(write=False)


def _plane(points: np.ndarray, pca: Pca):
    """In-plane basis u, v (u, v, normal right-handed), 2D coordinates q (N, 2), heights h (N,)."""
    n, u = pca.normal, pca.axes[0]
    v = np.cross(n, u)
    d = points - pca.center
    return u, v, np.column_stack([d @ u, d @ v]), d @ n


def _winding(theta: np.ndarray) -> int:
    """Signed turns of the closed sampled loop with unwrapped angles ``theta`` (N,)."""
    close = np.angle(np.exp(1j * (theta[0] - theta[-1])))
    return int(np.rint((theta[-1] - theta[0] + close) / TWO_PI))


def _coverage(theta: np.ndarray) -> float:
    """Angular extent of the samples, rad: 2π less the largest gap between their angles."""
    a = np.sort(np.mod(theta, TWO_PI))
    gaps = np.diff(np.concatenate([a, a[:1] + TWO_PI]))
    return float(TWO_PI - gaps.max())


def _solve(model, local, x0: np.ndarray, k: int, target: np.ndarray) -> np.ndarray:
    """Levenberg-Marquardt on ``model(x) - target`` ((N, D) points) where x = [k shared
    parameters, one parameter per point]. The Jacobian takes forward differences for the shared
    parameters and ``local(x)`` (N, D), each point's derivative in its own parameter."""
    n, dim = target.shape
    rows = np.arange(n * dim)

    def jac(x):
        f0 = model(x)
        J = np.zeros((n * dim, len(x)))
        for i in range(k):
            step = 1e-7 * max(1.0, abs(x[i]))
            xs = x.copy()
            xs[i] += step
            J[:, i] = ((model(xs) - f0) / step).ravel()
        J[rows, k + rows // dim] = local(x).ravel()
        return J

    def residual(x):
        return (model(x) - target).ravel()

    return least_squares(residual, x0, jac=jac, method="lm", max_nfev=_MAX_NFEV).x


def _circle_2d(q: np.ndarray) -> tuple[np.ndarray, float] | None:
    """Geometric circle fit to (N, 2) points: algebraic (Kasa) start, Levenberg-Marquardt refine."""
    s = float(np.abs(q).max())
    if len(q) < 3 or s == 0.0:
        return None
    p = q / s
    A = np.column_stack([2.0 * p, np.ones(len(p))])
    sol, *_ = np.linalg.lstsq(A, (p**2).sum(axis=1), rcond=None)
    r2 = sol[2] + sol[0] ** 2 + sol[1] ** 2
    if not np.isfinite(r2) or r2 <= 0.0:
        return None
    x0 = np.array([sol[0], sol[1], np.sqrt(r2)])
    res = least_squares(lambda x: np.hypot(*(p - x[:2]).T) - x[2], x0, method="lm")
    c, r = res.x[:2] * s, abs(res.x[2]) * s
    return (c, r) if np.all(np.isfinite(c)) and np.isfinite(r) else None


def fit_line(points: np.ndarray, pca: Pca) -> LineFit:
    """The principal line: RMS distance is sqrt(σ2² + σ3²)."""
    t = (points - pca.center) @ pca.direction
    rms = float(np.hypot(pca.sigma[1], pca.sigma[2]))
    return LineFit(rms, pca.center, pca.direction, float(np.ptp(t)))


def fit_circle(points: np.ndarray, pca: Pca) -> CircleFit | None:
    """Circle (or arc) in the PCA plane."""
    u, v, q, h = _plane(points, pca)
    fit = _circle_2d(q)
    if fit is None:
        return None
    c, r = fit
    rel = q - c
    radial = np.hypot(*rel.T) - r
    rms = float(np.sqrt(np.mean(radial**2 + h**2)))
    theta = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    w = _winding(theta)
    center = pca.center + c[0] * u + c[1] * v
    _frozen(center, theta)
    kind = "circle" if w != 0 else "arc"
    return CircleFit(rms, center, pca.normal, r, u, theta, w, _coverage(theta), kind)


def _direct_conic(p: np.ndarray) -> np.ndarray | None:
    """Direct least-squares ellipse (Fitzgibbon; Halir & Flusser's stable form) through (N, 2)
    points: conic coefficients A, B, C, D, E, F of A x² + B xy + C y² + D x + E y + F = 0."""
    x, y = p.T
    D1 = np.column_stack([x * x, x * y, y * y])
    D2 = np.column_stack([x, y, np.ones_like(x)])
    S1, S2, S3 = D1.T @ D1, D1.T @ D2, D2.T @ D2
    try:
        T = -np.linalg.solve(S3, S2.T)
    except np.linalg.LinAlgError:
        return None
    M = S1 + S2 @ T
    M = np.array([M[2] / 2.0, -M[1], M[0] / 2.0])
    w, vecs = np.linalg.eig(M)
    vecs = np.real(vecs)
    cond = 4.0 * vecs[0] * vecs[2] - vecs[1] ** 2
    ok = np.flatnonzero((cond > 0) & (np.abs(np.imag(w)) < 1e-12))
    if len(ok) == 0:
        return None
    a1 = vecs[:, ok[np.argmin(np.abs(np.real(w[ok])))]]
    return np.concatenate([a1, T @ a1])


def _conic_ellipse(coef: np.ndarray) -> tuple[np.ndarray, float, float, float] | None:
    """Conic coefficients -> centre (2,), semi-axes a >= b, angle φ of the major axis; None if not
    a real ellipse."""
    A, B, C, D, E, F = coef
    try:
        c = np.linalg.solve([[2 * A, B], [B, 2 * C]], [-D, -E])
    except np.linalg.LinAlgError:
        return None
    F0 = F + (D * c[0] + E * c[1]) / 2.0
    lam, vec = np.linalg.eigh([[A, B / 2], [B / 2, C]])
    if np.any(lam == 0):
        return None
    s2 = -F0 / lam
    if np.any(s2 <= 0) or not np.all(np.isfinite(s2)):
        return None
    i = int(np.argmax(s2))
    return c, float(np.sqrt(s2[i])), float(np.sqrt(s2[1 - i])), float(np.arctan2(*vec[::-1, i]))


def _ellipse_points(x: np.ndarray, t: np.ndarray) -> np.ndarray:
    cx, cy, a, b, phi = x
    ca, sa = np.cos(phi), np.sin(phi)
    ex, ey = a * np.cos(t), b * np.sin(t)
    return np.column_stack([cx + ca * ex - sa * ey, cy + sa * ex + ca * ey])


def _ellipse_tangents(x: np.ndarray) -> np.ndarray:
    """(N, 2) derivative of each ellipse point in its own parameter t."""
    _, _, a, b, phi = x[:5]
    t = x[5:]
    ca, sa = np.cos(phi), np.sin(phi)
    ex, ey = -a * np.sin(t), b * np.cos(t)
    return np.column_stack([ca * ex - sa * ey, sa * ex + ca * ey])


def fit_ellipse(points: np.ndarray, pca: Pca) -> EllipseFit | None:
    """Ellipse in the PCA plane: direct least squares, then a geometric (orthogonal-distance)
    refinement over the centre, semi-axes, angle and one parameter per point."""
    u, v, q, h = _plane(points, pca)
    n = len(q)
    s = float(np.abs(q).max())
    if n < 6 or s == 0.0:
        return None
    p = q / s
    coef = _direct_conic(p)
    start = None if coef is None else _conic_ellipse(coef)
    if start is None:
        return None
    c, a, b, phi = start
    ca, sa = np.cos(phi), np.sin(phi)
    rel = p - c
    t0 = np.arctan2((-sa * rel[:, 0] + ca * rel[:, 1]) / b, (ca * rel[:, 0] + sa * rel[:, 1]) / a)
    x0 = np.concatenate([c, [a, b, phi], t0])
    x = _solve(lambda x: _ellipse_points(x[:5], x[5:]), _ellipse_tangents, x0, 5, p)
    if not np.all(np.isfinite(x)):
        return None
    (cx, cy, a, b, phi), t = x[:5], x[5:].copy()
    in_plane = np.hypot(*(_ellipse_points(x[:5], t) - p).T) * s
    if a < 0:
        a, t = -a, np.pi - t
    if b < 0:
        b, t = -b, -t
    if b > a:
        a, b, phi, t = b, a, phi + np.pi / 2, t - np.pi / 2
    major = np.cos(phi) * u + np.sin(phi) * v
    if flipped(major):
        major, t = -major, t + np.pi
    theta = np.unwrap(t)
    center = pca.center + s * (cx * u + cy * v)
    rel = q - s * np.array([cx, cy])
    w = _winding(np.unwrap(np.arctan2(rel[:, 1], rel[:, 0])))
    rms = float(np.sqrt(np.mean(in_plane**2 + h**2)))
    _frozen(center, major, theta)
    return EllipseFit(rms, center, pca.normal, major, a * s, b * s, theta, w)


def _perpendicular(d: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to unit ``d`` (3,): the least-aligned world axis, projected."""
    e = np.eye(3)[np.argmin(np.abs(d))]
    e = e - (e @ d) * d
    return e / np.linalg.norm(e)


def _helix_start(points: np.ndarray, d: np.ndarray):
    """Helix about direction ``d``: circle fit of the projection, then rise linear in angle.

    Returns (cost, d, u, v, c0 (3,), height offset, radius, rise per radian, theta (N,)) or None.
    """
    u = _perpendicular(d)
    v = np.cross(d, u)
    m = points.mean(axis=0)
    rel = points - m
    fit = _circle_2d(np.column_stack([rel @ u, rel @ v]))
    if fit is None:
        return None
    c, r = fit
    c0 = m + c[0] * u + c[1] * v
    rel = points - c0
    x, y, h = rel @ u, rel @ v, rel @ d
    theta = np.unwrap(np.arctan2(y, x))
    (rho, h0), *_ = np.linalg.lstsq(np.column_stack([theta, np.ones_like(theta)]), h, rcond=None)
    cost = np.mean((np.hypot(x, y) - r) ** 2 + (h - h0 - rho * theta) ** 2)
    return cost, d, u, v, c0, h0, r, rho, theta


def _helix_points(x: np.ndarray, frame: tuple) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Model points (N, 3) for x = [α, β, s1, s2, h0, r, ρ, θ_1..θ_N] about the start
    ``frame`` (d0, u0, v0, c0); also the axis d and reference u."""
    d0, u0, v0, c0 = frame
    al, be, s1, s2, h0, r, rho = x[:7]
    theta = x[7:]
    d = d0 + al * u0 + be * v0
    d = d / np.linalg.norm(d)
    u = u0 - (u0 @ d) * d
    u = u / np.linalg.norm(u)
    v = np.cross(d, u)
    c = c0 + s1 * u0 + s2 * v0
    pts = (
        c
        + np.outer(h0 + rho * theta, d)
        + r * (np.outer(np.cos(theta), u) + np.outer(np.sin(theta), v))
    )
    return pts, d, u


def _helix_tangents(frame: tuple, x: np.ndarray) -> np.ndarray:
    """(N, 3) derivative of each helix point in its own angle θ."""
    _, d, u = _helix_points(x, frame)
    r, rho, theta = x[5], x[6], x[7:]
    v = np.cross(d, u)
    return rho * d + r * (np.outer(-np.sin(theta), u) + np.outer(np.cos(theta), v))


def fit_helix(points: np.ndarray, pca: Pca) -> HelixFit | None:
    """General helix: axis direction started from the world and principal axes (the best of six
    starts), then a joint geometric refinement of axis, radius, pitch and per-point angles."""
    if len(points) < 4:
        return None
    s = pca.extent
    p = points / s
    starts = [_helix_start(p, d) for d in (*np.eye(3), *pca.axes)]
    starts = [st for st in starts if st is not None]
    if not starts:
        return None
    _, d0, u0, v0, c0, h0, r, rho, theta = min(starts, key=lambda st: st[0])
    frame = (d0, u0, v0, c0)
    x0 = np.concatenate([[0.0, 0.0, 0.0, 0.0, h0, r, rho], theta])
    x = _solve(lambda x: _helix_points(x, frame)[0], partial(_helix_tangents, frame), x0, 7, p)
    if not np.all(np.isfinite(x)):
        return None
    model, d, u = _helix_points(x, frame)
    rms = float(np.sqrt(np.mean(((model - p) ** 2).sum(axis=1)))) * s
    r, rho, theta = x[5], x[6], x[7:]
    mid = (theta.min() + theta.max()) / 2.0
    point = s * (c0 + x[2] * u0 + x[3] * v0 + (x[4] + rho * mid) * d)
    if r < 0:  # the same points with θ + π
        r, theta = -r, theta + np.pi
    if flipped(d):  # flipping the axis (and v) negates θ and heights: ρ is unchanged
        d, theta = -d, -theta
    theta = theta.copy()
    _frozen(point, d, u, theta)
    return HelixFit(rms, point, d, float(r * s), float(TWO_PI * rho * s), u, theta)
