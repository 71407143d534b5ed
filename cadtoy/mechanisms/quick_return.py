"""Quick-return (slotted lever): a crank pin of radius ``r`` slides in the slot of a lever hinged
at P = d w, w = (cos pivot, sin pivot) in the yz plane, d > r. With a = -w (pivot toward axis),
v = (-a_z, a_y) and chi = θ + phase - angle(a), the lever's angle from a is

    psi = atan2(r sin chi, d + r cos chi),

so the lever swings between ±asin(r/d); the slow stroke takes (π + 2 asin(r/d)) / 2π of the
turn and the quick one the rest (ratio (π - acos(r/d)) / acos(r/d)). Outputs: the ``lever_tip``
(an arc about P: handle on an arm of length ``arm`` at ``arm_angle`` to the lever), or a slider
driven through the slot on a guide across the lever, ``guide`` from P along a: ``slider_z``
moves along v by guide * tan(psi) (handle = P + (guide + ext) a + (lat + guide tan psi) v).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cadtoy.mechanisms import primitives as prim
from cadtoy.mechanisms import proxies as px
from cadtoy.mechanisms.base import FAB, ParamSpec, Part, wrap

OUTPUT_PARAMS = {"lever_tip": ("arm", "arm_angle"), "slider_z": ("guide", "ext", "lat")}


@dataclass(frozen=True, kw_only=True)
class QuickReturn(Part):
    """Quick-return (mm, rad)."""

    TYPE: ClassVar[str] = "quick_return"
    FOLLOWERS: ClassVar[tuple[str, ...]] = ("lever_tip", "slider_z")

    follower: str = "slider_z"
    r: float = 15.0
    d: float = 35.0
    pivot: float = np.pi  # direction of the lever pivot from the axis (π: below it)
    phase: float = 0.0
    ox: float = 0.0
    arm: float = 80.0
    arm_angle: float = 0.0
    guide: float = 90.0
    ext: float = 20.0
    lat: float = 0.0

    MESSAGES: ClassVar[dict[str, str]] = {
        "pivot": "the lever pivot d = {p.d:.1f} mm is {m:.1f} mm too close to the crank pin "
        "circle r = {p.r:.1f} mm (it needs d >= r + 6): move the pivot out or shorten r",
        "guide": "the slider guide crosses the crank circle by {m:.1f} mm: put it farther from "
        "the axis (|guide - d| >= r + 6)",
    }

    def names(self):
        return ("r", "d", "pivot", "phase", "ox") + OUTPUT_PARAMS[self.follower]

    def _specs(self, box):
        X, Y, Z = box
        D = min(Y, Z)
        return [ParamSpec("r", FAB.hub + 3, 0.3 * D), ParamSpec("d", 10.0, 0.6 * D),
                ParamSpec("pivot", -2 * np.pi, 2 * np.pi, "angle"),
                ParamSpec("phase", -2 * np.pi, 2 * np.pi, "angle"),
                ParamSpec("ox", -X / 4, X / 4), ParamSpec("arm", 5.0, 1.5 * Y),
                ParamSpec("arm_angle", -2 * np.pi, 2 * np.pi, "angle"),
                ParamSpec("guide", -1.5 * Y, 1.5 * Y), ParamSpec("ext", -Y, 1.5 * Y),
                ParamSpec("lat", -Z / 2, Z / 2)]

    def _lever(self, p, theta):
        """Lever angle psi from a (B, N); pivot P (B, 1, 2); a and v (B, 1, 2)."""
        b = p["pivot"]
        w = np.stack([np.cos(b), np.sin(b)], -1)
        a, v = -w, np.stack([np.sin(b), -np.cos(b)], -1)
        chi = theta + p["phase"] - b - np.pi
        psi = np.arctan2(p["r"] * np.sin(chi), p["d"] + p["r"] * np.cos(chi))
        return psi, p["d"][..., None] * w, a, v

    def _handles(self, p, theta):
        psi, P, a, v = self._lever(p, theta)
        if self.follower == "lever_tip":
            ang = np.arctan2(a[..., 1], a[..., 0]) + psi + p["arm_angle"]
            yz = P + p["arm"][..., None] * np.stack([np.cos(ang), np.sin(ang)], -1)
        else:
            along = (p["guide"] + p["ext"])[..., None] * a
            yz = P + along + (p["lat"] + p["guide"] * np.tan(psi))[..., None] * v
        x = np.broadcast_to(p["ox"], yz.shape[:-1])
        return np.concatenate([x[..., None], yz], -1)

    def _rotations(self, p, theta):
        if self.follower == "slider_z":
            return None
        psi, _, a, _ = self._lever(p, theta)
        return px.rot_x(np.arctan2(a[..., 1], a[..., 0]) + psi)

    def _margins(self, p):
        out = {"pivot": (p["d"] - p["r"] - FAB.hub - FAB.clearance)[:, 0]}
        if self.follower == "slider_z":
            out["guide"] = (np.abs(p["guide"] - p["d"]) - p["r"] - FAB.hub - FAB.clearance)[:, 0]
        return out

    def _free_grid(self, box, keep):
        """Only d / r shapes a slider's motion: scale r and d together (ext making up for the
        pivot moving along a)."""
        if self.follower != "slider_z" or keep & {"r", "d", "ext"}:
            return None
        spec = next(s for s in self._specs(box) if s.name == "r")
        V = self._grid({"r": np.linspace(spec.lo, spec.hi, 16)})
        names = self.names()
        k = V[:, names.index("r")] / self.r
        V[:, names.index("d")] = k * self.d
        V[:, names.index("ext")] = self.ext + (k - 1) * self.d
        return V

    @property
    def swing(self) -> float:
        """Half the lever's swing, asin(r / d), rad."""
        return float(np.arcsin(self.r / self.d))

    @property
    def slow_fraction(self) -> float:
        """Fraction of a turn the slow stroke takes: (π - acos(r/d)) / π."""
        return float((np.pi - np.arccos(self.r / self.d)) / np.pi)

    @property
    def slot_range(self) -> tuple[float, float]:
        """(min, max) distance along the lever from the pivot that the slot must span, mm."""
        far = abs(self.guide) / np.cos(self.swing) if self.follower == "slider_z" else 0.0
        return self.d - self.r, max(self.d + self.r, far)

    def proxies(self, theta):
        theta = np.asarray(theta, float)
        n = len(theta)
        p = self.batch()
        psi, P, a, v = (t[0] for t in self._lever(p, theta))
        ang = np.arctan2(a[0, 1], a[0, 0]) + psi
        P3 = np.tile([FAB.plate, *P[0]], (n, 1))
        reach = self.slot_range[1] + FAB.bar
        tip = P3 + reach * np.column_stack([np.zeros(n), np.cos(ang), np.sin(ang)])
        out = [px.cylinder("crank", [0, 0, 0], [1, 0, 0], self.r + FAB.hub, FAB.plate, n),
               px.segment_box("lever", P3, tip, [1, 0, 0], 2 * FAB.bar, FAB.plate,
                              pad=FAB.hub)]
        end = self.handle(theta)
        if self.follower == "slider_z":
            base = np.array([FAB.plate * 2, *(P[0] + self.guide * a[0])])
            span = self.guide * np.tan(self.swing) + FAB.bar
            g = np.array([0.0, *v[0]])
            out.append(px.segment_box("guide", np.tile(base - span * g, (n, 1)),
                                      np.tile(base + span * g, (n, 1)), [1, 0, 0], FAB.bar,
                                      FAB.plate))
            slider = np.column_stack([np.full(n, FAB.plate * 2), P[0] + self.guide * a[0]
                                      + (self.guide * np.tan(psi))[:, None] * v[0]])
            out.append(px.segment_box("link", slider, end, [1, 0, 0], FAB.bar, FAB.bar))
        else:
            out.append(px.segment_box("arm", P3 + [self.ox - FAB.plate, 0, 0], end, [1, 0, 0],
                                      FAB.bar, FAB.bar))
        return out

    @classmethod
    def guesses(cls, follower, target, theta, box_size):
        if follower == "lever_tip":
            return _guess_lever(target, theta, np.asarray(box_size, float))
        return _guess_slider(target, theta, np.asarray(box_size, float))


def _guess_lever(target, theta, box) -> list[QuickReturn]:
    """Arc fit gives the pivot; for each handle angle on the lever the crank pin on the lever
    line is linear in (r cos phase, r sin phase): search that angle."""
    centre, arm = prim.fit_circle(target, np.array([1.0, 0, 0]))
    P = centre[1:]
    ang = prim.angles_about(target, centre, np.array([0, 1.0, 0]), np.array([0, 0, 1.0]))

    def solve(gamma):
        lev = ang - gamma
        A = np.column_stack([np.sin(theta - lev), np.cos(theta - lev)])
        sol, rms = prim.lstsq(A, np.cos(lev) * P[1] - np.sin(lev) * P[0])
        return sol, rms

    out = []
    for gamma in prim.search_angle(lambda g: solve(g)[1], keep=1):
        (rc, rs), _ = solve(gamma)
        r, phase = float(np.hypot(rc, rs)), float(np.arctan2(rs, rc))
        pin = r * np.column_stack([np.cos(theta + phase), np.sin(theta + phase)])
        lev = ang - gamma
        if ((pin - P) * np.column_stack([np.cos(lev), np.sin(lev)])).sum(1).mean() < 0:
            gamma += np.pi
        out.append(QuickReturn(follower="lever_tip", r=r, d=float(np.hypot(*P)),
                               pivot=float(np.arctan2(P[1], P[0])), phase=float(wrap(phase)),
                               ox=float(centre[0]), arm=arm, arm_angle=float(wrap(gamma))))
    return out


def _guess_slider(target, theta, box) -> list[QuickReturn]:
    """Line fit for the guide direction v; (x - lat)(rho + cos chi) = guide sin chi is linear
    and homogeneous in 6 lifted unknowns (rho = d / r is all the data fixes; r is chosen)."""
    _, dirn = prim.fit_line(target)
    yz = target[:, 1:]
    c, s = np.cos(theta), np.sin(theta)
    out = []
    for sign in (1.0, -1.0):
        v = sign * dirn[1:] / np.hypot(*dirn[1:])
        a = np.array([v[1], -v[0]])
        x, along = yz @ v, float((yz @ a).mean())
        M = np.column_stack([x, x * c, -x * s, np.ones_like(x), c, s])
        z, _ = prim.null_vector(M)
        z = z / np.hypot(z[1], z[2])
        if z[0] < 0:
            z = -z
        rho, cf, sf = z[0], z[1], z[2]
        if rho <= 1.0:
            continue
        k1, k2 = -z[4], z[5]
        lat, guide = cf * k1 + sf * k2, sf * k1 - cf * k2
        b = float(np.arctan2(-a[1], -a[0]))
        r = float(np.clip(box[1] / 6, FAB.hub + 3, 0.3 * min(box[1:])))
        d = rho * r
        phase = float(wrap(np.arctan2(sf, cf) + b + np.pi))
        part = QuickReturn(follower="slider_z", r=r, d=float(d), pivot=b, phase=phase,
                           ox=float(target[:, 0].mean()), guide=float(guide),
                           ext=float(along + d - guide), lat=float(lat))
        out.append(part.settle(box))
    return out
