"""Ellipse cam: an ellipse with semi-axis ``a`` along its offset direction and ``b`` across, its
centre ``e`` from the axis along ``a`` (e = 0 gives two lifts per turn, e > 0 one).

Closed forms (cam angle psi, the cam's ``a`` direction at angle psi from +y):

- support in +y (flat face, ridged rim under a plate lever):
  h(psi) = e cos psi + sqrt(a² cos² psi + b² sin² psi);
- a roller rides the pitch ellipse itself (the printed profile is its inward offset by the
  roller radius): the radius along +y is the positive root of the ray-ellipse quadratic;
- a flat lever through a pivot is tangent to the ellipse: tangents from the pivot to the unit
  circle after the affine map that takes the ellipse to it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cadtoy.mechanisms.base import FAB, ParamSpec
from cadtoy.mechanisms.followers import GRID, TRANSLATING_PRESSURE, Cam, unit_circle

GRID_COS, GRID_SIN = np.cos(GRID), np.sin(GRID)


def support(a, b, e, psi):
    """Support of the ellipse in the direction at angle psi from its ``a`` axis."""
    return support_cs(a, b, e, np.cos(psi), np.sin(psi))


def support_cs(a, b, e, c, s):
    """``support`` from the direction's cosine ``c`` and sine ``s`` (arrays)."""
    h = a * c
    h *= h
    t = b * s
    t *= t
    h += t
    np.sqrt(h, out=h)
    h += e * c
    return h


def radius(a, b, e, psi):
    """Distance from the axis to the ellipse along the ray at angle psi from its ``a`` axis."""
    return radius_cs(a, b, e, np.cos(psi), np.sin(psi))


def radius_cs(a, b, e, c, s):
    """``radius`` from the ray's cosine ``c`` and sine ``s``."""
    A = (c / a) ** 2 + (s / b) ** 2
    B = e * c / a**2
    C = (e / a) ** 2 - 1.0
    return (B + np.sqrt(np.maximum(B * B - A * C, 0.0))) / A


def axle_distance(a, b, e):
    """Distance from the axis (``e`` from the centre along ``a``) to the ellipse, mm."""
    wide = a > b
    d2 = np.where(wide, a * a - b * b, 1.0)
    inner = wide & (a * e < d2)
    return np.where(inner, b * np.sqrt(np.maximum(1 - e * e / d2, 0.0)), a - np.abs(e))


def max_radius(a, b, e):
    """Largest distance from the axis to the ellipse, mm."""
    tall = b > a
    d2 = np.where(tall, b * b - a * a, 1.0)
    inner = tall & (a * e < d2)
    return np.where(inner, b * np.sqrt(1 + e * e / d2), a + np.abs(e))


def _profile_from(c: np.ndarray) -> list[dict]:
    """Recover (a, b, e, phase) from the coefficients (2e cos φ, 2e sin φ, K0, K2 cos 2φ,
    K2 sin 2φ) of the support equation; K0 = (a² + b² - e²)/2, K2 = (a² - b² - e²)/2."""
    e = np.hypot(c[0], c[1]) / 2
    if e > 1e-6:
        phi = np.arctan2(c[1], c[0])
        k2 = c[3] * np.cos(2 * phi) + c[4] * np.sin(2 * phi)
    else:
        phi = np.arctan2(c[4], c[3]) / 2
        k2 = np.hypot(c[3], c[4])
    a2, b2 = c[2] + k2 + e * e, c[2] - k2
    if not (a2 > 0 and b2 > 0):
        return []
    return [{"a": float(np.sqrt(a2)), "b": float(np.sqrt(b2)), "e": float(e),
             "phase": float(phi)}]


def fit_support(chi: np.ndarray, d: np.ndarray, offset: bool,
                harmonic: bool = True) -> list[dict]:
    """Ellipses whose support in cam directions chi - phase is ``d`` (N,) (+ an unknown
    ``offset`` when asked), best first, each with its model "rms": exact linear least squares
    on d² after lifting (docs; with an offset the data are first shifted to about the cam's
    size, for conditioning) and, robust to noise and with ``harmonic`` (the data should span
    most of a turn), the harmonic inversion. Without an offset the
    lifted system's own residual is also given ("lsq", mm²): smooth in the data, it is what a
    search over the data's unknowns minimises."""
    shift = float(d.min() - max(np.ptp(d), 10.0)) if offset else 0.0
    ds = d - shift
    c1, s1, c2, s2 = np.cos(chi), np.sin(chi), np.cos(2 * chi), np.sin(2 * chi)
    one = np.ones_like(chi)
    if offset:
        A = np.column_stack([ds, one, ds * c1, ds * s1, c1, s1, c2, s2])
    else:
        A = np.column_stack([ds * c1, ds * s1, one, c2, s2])
    sol, *_ = np.linalg.lstsq(A, ds * ds, rcond=None)
    if offset:
        L = sol[0] / 2
        out = _profile_from(np.array([sol[2], sol[3], sol[1] + L * L, sol[6], sol[7]]))
        for o in out:
            o["offset"] = float(L) + shift
        out += _harmonic(chi, d) if harmonic else []
    else:
        out = _profile_from(sol)
        for o in out:
            o["lsq"] = float(np.sqrt(np.mean((A @ sol - ds * ds) ** 2)))
    return _scored(out, chi, d, support)


def fit_radius(chi: np.ndarray, y: np.ndarray) -> list[dict]:
    """Ellipses whose radius along cam directions chi - phase is ``y - offset``, best first:
    the lifted ray-ellipse equation is linear in 12 coefficients (docs; y shifted first, as in
    ``fit_support``), and the harmonic inversion of the support as a noise-robust start."""
    shift = float(y.min() - max(np.ptp(y), 10.0))
    ys = y - shift
    c1, s1, c2, s2 = np.cos(chi), np.sin(chi), np.cos(2 * chi), np.sin(2 * chi)
    one = np.ones_like(chi)
    yy = ys * ys
    A = np.column_stack([ys, one, yy * c2, yy * s2, ys * c2, ys * s2, c2, s2, ys * c1, ys * s1,
                         c1, s1])
    sol, *_ = np.linalg.lstsq(A, yy, rcond=None)
    L = sol[0] / 2
    E = np.hypot(sol[8], sol[9])
    if E > 1e-9:
        phi = np.arctan2(sol[9], sol[8])
        q = sol[2] * np.cos(2 * phi) + sol[3] * np.sin(2 * phi)
    else:
        phi, q = np.arctan2(sol[3], sol[2]) / 2, np.hypot(sol[2], sol[3])
    out = _harmonic(chi, y)
    if -1 < q < 1:
        e = E / (2 * (1 - q))
        a2 = (sol[1] + L * L) / (1 - q) + e * e
        b2 = a2 * (1 - q) / (1 + q)
        if a2 > 0 and b2 > 0:
            out.append({"a": float(np.sqrt(a2)), "b": float(np.sqrt(b2)), "e": float(e),
                        "phase": float(phi), "offset": float(L) + shift})
    return _scored(out, chi, y, radius)


def _harmonic(chi: np.ndarray, y: np.ndarray) -> list[dict]:
    """Support inversion robust to noise: sqrt(a² cos² + b² sin²) is π-periodic, so the first
    harmonic of y is exactly e cos(chi - phase); the rest obeys (z - L)² = S + D cos 2(chi -
    phase), linear in (L, S - L², D), with S = (a² + b²)/2, D = (a² - b²)/2."""
    cols = [np.ones_like(chi)] + [f(k * chi) for k in (1, 2, 3, 4) for f in (np.cos, np.sin)]
    h, *_ = np.linalg.lstsq(np.column_stack(cols), y, rcond=None)
    e = float(np.hypot(h[1], h[2]))
    phi = np.arctan2(h[2], h[1]) if e > 1e-3 * max(np.ptp(y), 1.0) else np.arctan2(h[4], h[3]) / 2
    z = y - e * np.cos(chi - phi)
    c2 = np.cos(2 * (chi - phi))
    (L, K, D), *_ = np.linalg.lstsq(np.column_stack([2 * z, np.ones_like(z), c2]), z * z,
                                    rcond=None)
    S = K + L * L
    if not S > abs(D):  # a near-round cam leaves L and S apart undetermined: pick a size
        S = max(np.ptp(z), 10.0) ** 2
        L = float(z.mean() - np.sqrt(S))
        D = float(np.clip(np.linalg.lstsq(c2[:, None], (z - L) ** 2 - S, rcond=None)[0][0],
                          -0.9 * S, 0.9 * S))
    return [{"a": float(np.sqrt(S + D)), "b": float(np.sqrt(S - D)), "e": e,
             "phase": float(phi), "offset": float(L)}]


def _scored(cands: list[dict], chi, values, model) -> list[dict]:
    """Candidates with the RMS of their own model against ``values``, best first."""
    for c in cands:
        fit = model(c["a"], c["b"], c["e"], chi - c["phase"]) + c.get("offset", 0.0)
        c["rms"] = float(np.sqrt(np.mean((fit - values) ** 2)))
    return sorted((c for c in cands if np.isfinite(c["rms"])), key=lambda c: c["rms"])


@dataclass(frozen=True, kw_only=True)
class EllipseCam(Cam):
    """Ellipse cam (mm, rad); follower fields in ``Cam``."""

    TYPE: ClassVar[str] = "ellipse_cam"
    FOLLOWERS: ClassVar[tuple[str, ...]] = (
        "translating_flat", "translating_roller", "rocker_z", "rocker_x", "helical")
    PROFILE: ClassVar[tuple[str, ...]] = ("a", "b", "e")

    a: float = 30.0
    b: float = 22.0
    e: float = 6.0

    MESSAGES: ClassVar[dict[str, str]] = {
        "hub": "the profile passes {m:.1f} mm too close to the axle (it needs "
        f"{FAB.hub:.0f} mm of material): reduce e = {{p.e:.1f}} or enlarge a and b",
        "curvature": "the pitch ellipse bends {m:.1f} mm tighter than 2.5 roller radii: "
        "use a smaller roller or a rounder ellipse (a closer to b)",
        "pressure": "the roller's pressure angle exceeds 30° by {m:.1f}°: reduce the "
        "eccentricity (a - b, e) or enlarge the ellipse",
        **Cam.FOLLOWER_MESSAGES,
    }

    def _specs(self, box):
        D = min(box[1], box[2])
        return [ParamSpec("a", FAB.hub + 3, 0.4 * D), ParamSpec("b", FAB.hub + 3, 0.4 * D),
                ParamSpec("e", 0.0, 0.25 * D), *self._follower_specs(box)]

    def _lift(self, p, psi):
        if self.follower == "translating_roller":
            return radius(p["a"], p["b"], p["e"], psi)
        return support(p["a"], p["b"], p["e"], psi)

    def _r_max(self, p):
        r = max_radius(p["a"], p["b"], p["e"])[:, 0]
        return r - p["roller"][:, 0] if self.follower == "translating_roller" else r

    def _rocker_x_direct(self, p, psi):
        a, b, e, Y, Z = p["a"], p["b"], p["e"], p["pivot_y"], p["pivot_z"]
        c, s = np.cos(psi), np.sin(psi)
        qy, qz = (Y * c + Z * s - e) / a, (-Y * s + Z * c) / b
        base = np.arctan2(qz, qy)
        off = np.arccos(np.clip(1 / np.hypot(qy, qz), -1.0, 1.0))
        best_up, best_ang = None, None
        for sgn in (1.0, -1.0):
            tau = base + sgn * off
            ty, tz = e + a * np.cos(tau), b * np.sin(tau)
            dy, dz = ty * c - tz * s - Y, ty * s + tz * c - Z
            ny, nz = -dz, dy
            away = ny * (e * c - Y) + nz * (e * s - Z)
            up = np.where(away > 0, -ny, ny) / np.hypot(dy, dz)
            ang = np.arctan2(dz, dy)
            if best_up is None:
                best_up, best_ang = up, ang
            else:
                best_ang = np.where(up > best_up, ang, best_ang)
        return best_ang

    def _margins(self, p):
        a, b, e = p["a"][:, 0], p["b"][:, 0], p["e"][:, 0]
        out = {}
        if self.follower == "translating_roller":
            rho = p["roller"][:, 0]
            out["hub"] = axle_distance(a, b, e) - rho - FAB.hub
            out["curvature"] = np.minimum(b * b / a, a * a / b) - 2.5 * rho
            out["pressure"] = TRANSLATING_PRESSURE - self._pressure(p).max(1)
        else:
            out["hub"] = axle_distance(a, b, e) - FAB.hub
        out.update(self._follower_margins(p))
        return out

    def _pressure(self, p):
        """(B, G) roller pressure angle (degrees) on the margin grid."""
        c, s = GRID_COS, GRID_SIN
        t = radius_cs(p["a"], p["b"], p["e"], c, s)
        ty, tz = t * c, t * s
        ny, nz = (ty - p["e"]) / p["a"] ** 2, tz / p["b"] ** 2
        cosang = (ny * c + nz * s) / np.hypot(ny, nz)
        return np.degrees(np.arccos(np.clip(cosang, -1, 1)))

    def outline(self, m: int = 48) -> np.ndarray:
        c, s = unit_circle(m)
        pts = np.empty((m, 2))
        pts[:, 0], pts[:, 1] = self.e + self.a * c, self.b * s
        if self.follower == "translating_roller":
            n = np.column_stack([self.b * c, self.a * s])
            pts -= self.roller * n / np.linalg.norm(n, axis=1, keepdims=True)
        return pts

    @property
    def pitch_curve(self) -> np.ndarray:
        """(48, 2) the roller centre's path (the ellipse itself), cam frame (y, z), mm."""
        c, s = unit_circle(48)
        return np.column_stack([self.e + self.a * c, self.b * s])

    def _fit_lift(self, theta, values, mode):
        if self.follower == "translating_roller":
            return fit_radius(-theta, values)
        return fit_support(-theta, values, offset=mode == "offset")

    def _fit_tangent(self, theta, lever, pivot):
        d = np.column_stack([np.cos(lever), np.sin(lever)])
        n = np.column_stack([-d[:, 1], d[:, 0]])
        n *= np.where(n[:, :1] >= 0, 1.0, -1.0)
        return fit_support(np.arctan2(n[:, 1], n[:, 0]) - theta, n @ pivot, offset=False)
