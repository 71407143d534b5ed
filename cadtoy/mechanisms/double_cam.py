"""Double cam: the union of two eccentric ellipses turned ``delta`` apart, giving two unequal
lifts per turn. A flat face rests on the union, so its lift is the larger of the two support
functions: h(psi) = max(h1(psi), h2(psi + delta)) (see ``ellipse_cam.support``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cadtoy.mechanisms.base import FAB, ParamSpec, wrap
from cadtoy.mechanisms.ellipse_cam import (
    GRID_COS,
    GRID_SIN,
    axle_distance,
    fit_support,
    max_radius,
    support,
)
from cadtoy.mechanisms.followers import GRID, Cam, unit_circle

MIN_RISE = 1.0  # mm each lobe must stand above the other ellipse
MIN_ARC = 60.0  # degrees of the turn each lobe must carry the follower
WINDOW = 10  # consecutive frames fitted as one ellipse when initialising


@dataclass(frozen=True, kw_only=True)
class DoubleCam(Cam):
    """Double cam (mm, rad); ellipse i has semi-axes (a_i, b_i) and offset e_i; ellipse 2 is
    turned by ``delta`` from ellipse 1. Follower fields in ``Cam``."""

    TYPE: ClassVar[str] = "double_cam"
    FOLLOWERS: ClassVar[tuple[str, ...]] = ("translating_flat", "helical")
    PROFILE: ClassVar[tuple[str, ...]] = ("a1", "b1", "e1", "a2", "b2", "e2", "delta")

    a1: float = 30.0
    b1: float = 22.0
    e1: float = 8.0
    a2: float = 24.0
    b2: float = 18.0
    e2: float = 8.0
    delta: float = np.pi

    MESSAGES: ClassVar[dict[str, str]] = {
        "hub1": "ellipse 1 passes {m:.1f} mm too close to the axle: reduce e1 or enlarge a1, b1",
        "hub2": "ellipse 2 passes {m:.1f} mm too close to the axle: reduce e2 or enlarge a2, b2",
        "rise1": "lobe 1 stands {m:.1f} mm too little above ellipse 2: enlarge a1 + e1 or turn "
        "delta toward 180°",
        "rise2": "lobe 2 stands {m:.1f} mm too little above ellipse 1: enlarge a2 + e2 or turn "
        "delta toward 180°",
        "arc1": "lobe 1 carries the follower {m:.0f}° less than the 60° of the turn it must: "
        "enlarge it or turn delta toward 180°",
        "arc2": "lobe 2 carries the follower {m:.0f}° less than the 60° of the turn it must: "
        "enlarge it or turn delta toward 180°",
        **Cam.FOLLOWER_MESSAGES,
    }

    def _specs(self, box):
        D = min(box[1], box[2])
        lo, hi = FAB.hub + 3, 0.4 * D
        return [ParamSpec("a1", lo, hi), ParamSpec("b1", lo, hi), ParamSpec("e1", 0.0, 0.25 * D),
                ParamSpec("a2", lo, hi), ParamSpec("b2", lo, hi), ParamSpec("e2", 0.0, 0.25 * D),
                ParamSpec("delta", -2 * np.pi, 2 * np.pi, "angle"), *self._follower_specs(box)]

    @staticmethod
    def _ellipses(p) -> np.ndarray:
        """(3, 2 B, 1) semi-axes a, b and offset e of ellipse 1 (rows :B) and 2 (rows B:)."""
        abe = np.concatenate((p["a1"], p["a2"], p["b1"], p["b2"], p["e1"], p["e2"]))
        return abe.reshape(3, -1, 1)

    def _lobes(self, p, psi):
        """(2 B, N) supports of ellipse 1 (rows :B) and 2 (rows B:) at cam angles ``psi``
        (B or 1, N), both lobes in one pass."""
        abe = self._ellipses(p)
        B = abe.shape[1] // 2
        cs = np.empty((2, 2 * B, psi.shape[-1]))
        ang = cs[1]
        ang[:B] = psi
        np.add(psi, p["delta"], out=ang[B:])
        np.cos(ang, out=cs[0])
        np.sin(ang, out=ang)
        return _supports(abe, cs)

    def _lift(self, p, psi):
        h = self._lobes(p, psi)
        B = len(h) // 2
        return np.maximum(h[:B], h[B:])

    def _r_max(self, p):
        r = max_radius(*self._ellipses(p))
        B = len(r) // 2
        return np.maximum(r[:B], r[B:])[:, 0]

    def _margins(self, p):
        abe = self._ellipses(p)
        B = abe.shape[1] // 2
        cs = np.empty((2, 2 * B, len(GRID)))  # ellipse 1 on the grid, 2 turned by delta
        cs[0, :B], cs[1, :B] = GRID_COS, GRID_SIN
        ang = np.add(GRID, p["delta"], out=cs[1, B:])
        np.cos(ang, out=cs[0, B:])
        np.sin(ang, out=ang)
        h = _supports(abe, cs)
        h1, h2 = h[:B], h[B:]
        lead = h1 - h2
        hub = axle_distance(*abe)[:, 0] - FAB.hub
        out = {
            "hub1": hub[:B],
            "hub2": hub[B:],
            "rise1": np.maximum.reduce(lead, 1) - MIN_RISE,
            "rise2": -np.minimum.reduce(lead, 1) - MIN_RISE,
            "arc1": np.add.reduce(h1 >= h2, 1) / len(GRID) * 360 - MIN_ARC,
            "arc2": np.add.reduce(h2 > h1, 1) / len(GRID) * 360 - MIN_ARC,
        }
        out.update(self._follower_margins(p))
        return out

    def ellipses(self, m: int = 48) -> tuple[np.ndarray, np.ndarray]:
        """The two ellipses, (m, 2) each, cam frame (y, z), mm; the cam is their union."""
        pts = self.outline(m)
        return pts[:m], pts[m:]

    def outline(self, m: int = 48) -> np.ndarray:
        """(2 m, 2) both ellipses' points (the cam is their union; their hull bounds it)."""
        c, s = unit_circle(m)
        pts, two = np.empty((2 * m, 2)), np.empty((m, 2))
        pts[:m, 0], pts[:m, 1] = self.e1 + self.a1 * c, self.b1 * s
        two[:, 0], two[:, 1] = self.e2 + self.a2 * c, self.b2 * s
        cd, sd = math.cos(self.delta), math.sin(self.delta)
        np.matmul(two, np.array([[cd, sd], [-sd, cd]]), out=pts[m:])
        return pts

    def _fit_lift(self, theta, values, mode):
        """The larger lobe covers >= 180° of the turn, so some window of consecutive frames
        lies on one ellipse: fit every window, keep the best, take the frames standing above
        that ellipse as lobe 2 (the lift is the maximum) and fit it given the lift offset; then
        reassign frames to the higher lobe and refit, keeping the best (noisy data)."""
        offset = mode == "offset"
        order = np.argsort(np.mod(theta, 2 * np.pi))
        n, w = len(theta), WINDOW
        if n < 2 * w:
            return []
        rows = order[(np.arange(n)[:, None] + np.arange(w)) % n]
        fits = [fit_support(-theta[r], values[r], offset, harmonic=False) for r in rows]
        scored = sorted((f[0]["rms"], i) for i, f in enumerate(fits) if f)
        if not scored:
            return []
        one = fits[scored[0][1]][0]
        h1 = support(one["a"], one["b"], one["e"], theta + one["phase"])
        rest = values - h1 - one.get("offset", 0.0)
        lobe2 = rest > 1e-3 * np.ptp(values) + 3 * one["rms"]
        best = None
        for _ in range(4):
            if min(lobe2.sum(), n - lobe2.sum()) < 5:
                break
            one = fit_support(-theta[~lobe2], values[~lobe2], offset)
            if not one:
                break
            one = one[0]
            off = one.get("offset", 0.0)
            two = fit_support(-theta[lobe2], values[lobe2] - off, offset=False)
            if not two:
                break
            two = two[0]
            h1 = support(one["a"], one["b"], one["e"], theta + one["phase"])
            h2 = support(two["a"], two["b"], two["e"], theta + two["phase"])
            rms = float(np.sqrt(np.mean((np.maximum(h1, h2) + off - values) ** 2)))
            if best is None or rms < best["rms"]:
                best = {"a1": one["a"], "b1": one["b"], "e1": one["e"], "a2": two["a"],
                        "b2": two["b"], "e2": two["e"], "phase": one["phase"],
                        "delta": float(wrap(two["phase"] - one["phase"])), "rms": rms}
                if offset:
                    best["offset"] = off
            if ((h2 > h1) == lobe2).all():
                break
            lobe2 = h2 > h1
        return [best] if best else []


def _supports(abe: np.ndarray, cs: np.ndarray) -> np.ndarray:
    """(2 B, N) supports of the ellipses ``abe`` (3, 2 B, 1) (see ``DoubleCam._ellipses``) in
    the directions whose cosines and sines are ``cs`` (2, 2 B, N), which it overwrites:
    ``ellipse_cam.support_cs``, both lobes in one pass."""
    ec = abe[2] * cs[0]
    cs *= abe[:2]
    cs *= cs
    h = np.add(cs[0], cs[1], out=cs[0])
    np.sqrt(h, out=h)
    h += ec
    return h
