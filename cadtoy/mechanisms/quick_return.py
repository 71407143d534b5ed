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

import dataclasses
import math
from dataclasses import dataclass
from functools import cached_property
from typing import ClassVar

import numpy as np

from cadtoy.mechanisms import primitives as prim
from cadtoy.mechanisms import proxies as px
from cadtoy.mechanisms.base import FAB, LINK, ParamSpec, Part, wrap
from cadtoy.mechanisms.crank_slider import (
    crankshaft,
    lowest,
    peg_proxies,
    sleeve_x,
    slider_proxies,
)

# the post_beyond_guide grid: along the guide (41, 1, 1), across it (9, 1) mm
_ALONG = np.linspace(-1, 1, 41)[:, None, None]
_ACROSS = (LINK.sleeve * np.linspace(-1, 1, 9))[:, None]
OUTPUT_PARAMS = {"lever_tip": ("arm", "arm_angle"), "slider_z": ("guide", "ext", "lat")}
_NAMES = {f: ("r", "d", "pivot", "phase", "ox") + out for f, out in OUTPUT_PARAMS.items()}


@dataclass(frozen=True, kw_only=True)
class QuickReturn(Part):
    """Quick-return (mm, rad)."""

    TYPE: ClassVar[str] = "quick_return"
    FOLLOWERS: ClassVar[tuple[str, ...]] = ("lever_tip", "slider_z")
    BEARING_PEGS: ClassVar[tuple[str, ...]] = ("lever_tip",)

    COMPACT: ClassVar[str | None] = "r"  # a larger scale only moves the pivot and slider out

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
        "guide_pivot": "the slider's sleeve covers the lever pivot (|guide| = {p.guide_abs:.1f} "
        "mm, short by {m:.1f} mm): put the slider farther from the pivot",
        "sleeve_under_handle": "the slider's sleeve reaches {m:.1f} mm too high: it must stay "
        "under the top plate, which its link to the handle passes (the handle at or above it): "
        "lower the axis, or raise the handle over the slider",
    }

    def names(self):
        return _NAMES[self.follower]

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

    def _slope(self, p, theta):
        """(r sin chi, d + r cos chi) (B, N), new arrays: psi = atan2 of them, tan psi their
        ratio."""
        chi = theta + p["phase"]
        chi -= p["pivot"]
        chi -= np.pi
        num = np.sin(chi)
        num *= p["r"]
        den = np.cos(chi)
        den *= p["r"]
        den += p["d"]
        return num, den

    def _angles(self, p, theta):
        """Lever angle psi from a (B, N), and the pivot direction's cos and sin (B, 1)."""
        b = p["pivot"]
        return np.arctan2(*self._slope(p, theta)), np.cos(b), np.sin(b)

    def _lever(self, p, theta):
        """Lever angle psi from a (B, N); pivot P (B, 1, 2); a and v (B, 1, 2)."""
        psi, c, s = self._angles(p, theta)
        w = np.stack([c, s], -1)
        return psi, p["d"][..., None] * w, -w, np.stack([s, -c], -1)

    def _handles(self, p, theta):
        if len(p["r"]) == 1:  # one vector (most calls): plain floats, fewer numpy calls
            return self._points({k: v.item() for k, v in p.items()}, theta)[None]
        return self._points(p, theta)

    def _points(self, p, theta):
        """(B, N, 3) handles for parameters ``p`` ((B, 1) arrays, or floats giving (N, 3)) at
        ``theta`` (N,)."""
        if self.follower == "lever_tip":
            return self._tip(p, *self._angles(p, theta))
        num, den = self._slope(p, theta)
        num /= den
        b = p["pivot"]
        return self._tip(p, None, np.cos(b), np.sin(b), num)

    def _tip(self, p, psi, c, s, tan=None):
        """(B, N, 3) handles for lever angles ``psi`` (B, N) (or, for the slider, their
        tangents ``tan``) and the pivot direction's cos ``c`` and sin ``s`` (B, 1): P = d (c,
        s), a = -(c, s), v = (s, -c)."""
        shape = (psi if tan is None else tan).shape
        out = np.empty(shape + (3,))
        out[..., 0] = p["ox"]
        d = p["d"]
        # the last sum of each coordinate written in place (the refits' inner loop)
        if self.follower == "lever_tip":
            ang = np.arctan2(-s, -c) + psi + p["arm_angle"]
            np.add(d * c, p["arm"] * np.cos(ang), out=out[..., 1])
            np.add(d * s, p["arm"] * np.sin(ang), out=out[..., 2])
        else:  # P + (guide + ext) a + (lat + guide tan psi) v
            g = p["guide"] + p["ext"]
            t = p["lat"] + p["guide"] * (np.tan(psi) if tan is None else tan)
            np.add(d * c - g * c, t * s, out=out[..., 1])
            np.subtract(d * s - g * s, t * c, out=out[..., 2])
        return out

    def _rotations(self, p, theta):
        if self.follower == "slider_z":
            return None
        psi, _, a, _ = self._lever(p, theta)
        return px.rot_x(np.arctan2(a[..., 1], a[..., 0]) + psi)

    @property
    def guide_abs(self) -> float:
        return abs(self.guide)

    def _margins(self, p):
        if len(p["r"]) == 1:  # one vector (violations): plain floats, fewer numpy calls
            m = self._margin_values({k: v.item() for k, v in p.items()})
            return {k: np.array([v]) for k, v in m.items()}
        return {k: v[:, 0] for k, v in self._margin_values(p).items()}

    def _margin_values(self, p):
        """``_margins`` for parameters ``p`` ((B, 1) arrays, giving (B, 1), or floats)."""
        out = {"pivot": p["d"] - p["r"] - FAB.hub - FAB.clearance}
        if self.follower == "slider_z":
            L = LINK
            out["guide"] = abs(p["guide"] - p["d"]) - p["r"] - FAB.hub - FAB.clearance
            # the pivot pin passes the sleeve's x range (cadtoy/cad/linkages.py)
            out["guide_pivot"] = abs(p["guide"]) - L.sleeve - L.pivot / 2 - 1.0
            # the sleeve stays a plate's thickness (and a gap) under the handle's lowest point
            b = p["pivot"]
            a_y, v_y = -np.cos(b), np.sin(b)
            q = p["r"] / p["d"]  # clipped to [0, 0.999]: np.clip's results, a float's in Python
            swing = np.arcsin(np.clip(q, 0.0, 0.999) if isinstance(q, np.ndarray) else
                              min(max(q, 0.0), 0.999))
            stroke = 2 * abs(p["guide"]) * np.tan(swing)
            rise = p["ext"] * a_y + p["lat"] * v_y - abs(v_y) * stroke / 2
            half_y = abs(v_y) * (stroke + L.block[0]) / 2 + abs(a_y) * L.sleeve
            out["sleeve_under_handle"] = rise - half_y - L.top - L.gap - L.pad
        return out

    def _free_grid(self, box, keep):
        """Only d / r shapes a slider's motion: scale r and d together (ext making up for the
        pivot moving along a)."""
        if self.follower != "slider_z" or keep & {"r", "d", "ext"}:
            return None
        spec = next(s for s in self._specs(box) if s.name == "r")
        V = self._grid({"r": np.linspace(spec.lo, spec.hi, 64)})
        names = self.names()
        k = V[:, names.index("r")] / self.r
        V[:, names.index("d")] = k * self.d
        V[:, names.index("ext")] = self.ext + (k - 1) * self.d
        return V

    @cached_property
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

    def lever_span(self) -> tuple[float, float]:
        """(lo, hi) of the printed lever along itself from the pivot, mm, round ends included
        (``cadtoy/cad/linkages.py``: ``SlottedLever`` when the slider's slot lies beyond the
        crank's, else the same slots on a bar built by hand, which reaches behind the pivot to
        a slider there; the bar's round ends, ``lever_width`` / 2 round the end holes' centres,
        leave 2.9 mm round each slot end)."""
        L = LINK
        d, r, swing = self.d, self.r, self.swing
        slot_w = L.pin + L.gap
        half = L.lever_width / 2
        if self.follower == "slider_z":
            g = self.guide
            ends = (g, g / np.cos(swing))
            if g > d and g - slot_w / 2 >= d + r + slot_w / 2 + L.wall:  # SlottedLever
                return -half, max(ends) + slot_w / 2 + L.wall + 2.0 + half
            return min(0.0, min(ends)) - half, max(d + r, max(ends)) + half
        return -half, d + r + slot_w / 2 + L.wall + 2.0 + half

    def shifted(self, dy, dz):
        """The slider's handle P + (guide + ext) a + (lat + guide tan psi) v: ``ext`` and
        ``lat`` take the move's components along a and v (the lever tip has no such terms)."""
        if self.follower != "slider_z":
            return None
        _, a, v, _, _ = self._guide_geometry()
        return dataclasses.replace(self, ext=self.ext + float(dy * a[0] + dz * a[1]),
                                   lat=self.lat + float(dy * v[0] + dz * v[1]))

    def _guide_geometry(self):
        """(P, a, v, centre, stroke) (2,), (2,), (2,), (2,), mm: the pivot, the lever's axis
        direction toward the crank, the guide's direction, the guide's centre and the
        slider's travel (read-only arrays)."""
        return self._geometry

    @cached_property
    def _geometry(self):
        c, s = float(np.cos(self.pivot)), float(np.sin(self.pivot))
        d, g = self.d, self.guide
        P, a, v = np.array([d * c, d * s]), np.array([-c, -s]), np.array([s, -c])
        stroke = 2 * abs(g) * np.tan(self.swing)
        centre = np.array([d * c + g * -c, d * s + g * -s])  # P + guide a
        for x in (P, a, v, centre):
            x.flags.writeable = False
        return P, a, v, centre, float(stroke)

    def post_beyond_guide(self) -> bool:
        """True when the pivot post, standing on the floor under the pivot, would pass
        through the slider's sleeve or its link (the slider on the far side of the pivot from
        the axis, between it and the floor): the CAD then puts the post beyond the sleeve's
        plate along +x, where nothing of the slider is (the pivot pin gets longer)."""
        return self._post_beyond

    @cached_property
    def _post_beyond(self) -> bool:
        if self.follower != "slider_z":
            return False
        L = LINK
        P, a, v, centre, stroke = self._guide_geometry()
        reach = (stroke + L.block[0]) / 2 + L.block[0] / 2 + 4.0 + L.link  # sleeve and link
        room = L.post_margin + L.gap + L.pad
        # most grids' bounds (grown past any rounding) already keep clear of the post
        (py, pz), (cy, cz), (vy, vz), (ay, az) = P.tolist(), centre.tolist(), v.tolist(), a.tolist()
        hy = reach * abs(vy) + L.sleeve * abs(ay) + 1e-6
        hz = reach * abs(vz) + L.sleeve * abs(az) + 1e-6
        if cy - hy > py + room or abs(cz - pz) > hz + room:
            return False
        yz = centre + reach * _ALONG * v  # a 41 x 9 grid over the sleeve and link (y, z)
        yz = yz + _ACROSS * a
        near = np.abs(yz[..., 1] - P[1]) <= room
        near &= yz[..., 0] <= P[0] + room
        return bool(near.any())

    def proxies(self, theta):
        """The solids ``cadtoy/cad/linkages.py`` builds (``LINK`` sizes): web 1, the slotted
        lever, web 2, the pivot post (down past the part's lowest point: it stands on the
        floor in CAD), and the slider block in its sleeve with the sleeve's post and the link
        to the handle, or the lever's arm and peg to the handle."""
        theta = np.asarray(theta, float)
        n = len(theta)
        L, pad = LINK, LINK.pad
        p = {k: float(getattr(self, k)) for k in self.names()}
        num, den = self._slope(p, theta)
        psi = np.arctan2(num, den)
        P, a, v, centre, stroke = self._guide_geometry()
        c, s = (-a).tolist()  # the pivot direction's cos and sin
        slider = self.follower == "slider_z"
        if slider:
            num /= den
        end = self._tip(p, psi, c, s, num if slider else None)
        dirs = np.empty((n, 2))
        ang = np.arctan2(a[1], a[0]) + psi
        dirs[:, 0], dirs[:, 1] = np.cos(ang), np.sin(ang)
        x_rod = L.x_rod
        lo, hi = self.lever_span()
        # bar ends (K, N, 3): the lever's two, then the slider's link corners (the slider,
        # out of the sleeve's end along v, along a to the handle's level, back along v to the
        # handle) or the arm's (the pivot, the handle at the lever's x)
        pts = np.empty((6 if slider else 4, n, 3))
        pts[:2, :, 0] = x_rod
        np.add(P, (lo + L.lever_width / 2) * dirs, out=pts[0, :, 1:])
        np.add(P, (hi - L.lever_width / 2) * dirs, out=pts[1, :, 1:])
        X = [1.0, 0.0, 0.0]
        bars = [("lever", L.lever_width + 2 * pad, L.rod + 2 * pad, L.lever_width / 2 + pad)]
        post_x = L.x_web2 + L.web / 2 + L.gap
        if slider:
            x_b = sleeve_x(L.x_web2 + L.web / 2, centre, v, stroke, L.web2_reach(self.r))
            pts[2:, :, 0] = x_b
            S, corner, turn = pts[2, :, 1:], pts[3, :, 1:], pts[4, :, 1:]
            np.add(centre, (self.guide * np.tan(psi))[:, None] * v, out=S)
            rel = end[0, 1:] - S[0]
            side = 1.0 if rel @ v >= 0 else -1.0
            out_v = side * ((stroke + L.block[0]) / 2 + L.block[0] / 2 + 4.0)
            np.add(S, out_v * v, out=corner)
            np.add(corner, (rel @ a) * a, out=turn)
            pts[5, :, 1:] = end[:, 1:]
            step = (pts[3:, 0, 1:] - pts[2:5, 0, 1:]).tolist()  # the links in the first frame
            kept = [k for k, (dy, dz) in enumerate(step) if math.sqrt(dy * dy + dz * dz) > 1e-6]
            bars += [(f"link{k}", L.link + 2 * pad, L.link + 2 * pad, 3.0 + pad) for k in kept]
            ends = [0] + [k + 2 for k in kept]
            (lever, *links), lows = px.segment_boxes(bars, pts[ends],
                                                     pts[[e + 1 for e in ends]], X)
            out = [crankshaft(self.r, n), lever]
            low = min(out[0].low(1), lows[0])
            more = slider_proxies(S, v, centre, stroke, x_b, x_rod - L.rod / 2 + 0.5, low)
            peg = peg_proxies(end, x_b)
            low_more = min(lowest(more), *lows[1:], lowest(peg))
            more += links + peg
            if self.post_beyond_guide():
                post_x = x_b + L.sleeve + L.back + L.gap
        else:  # an arm on the lever to the handle, then a peg to its x
            pts[2:, :, 0] = x_rod
            pts[2, :, 1:] = P
            pts[3, :, 1:] = end[:, 1:]
            bars.append(("arm", 8.0 + 2 * pad, L.rod + 2 * pad, 4.0 + pad))
            (lever, arm), lows = px.segment_boxes(bars, pts[[0, 2]], pts[[1, 3]], X)
            out = [crankshaft(self.r, n), lever]
            low = min(out[0].low(1), lows[0])
            peg = peg_proxies(end, x_rod)
            low_more = min(lows[1], lowest(peg))
            more = [arm] + peg
        out += more
        out.append(self._pivot_post(post_x, min(low, low_more), n))
        return out

    def x_span(self) -> tuple[float, float]:
        """``Part.x_span`` of the proxies above: the crank webs, the lever (or arm) at the
        rod's x, the slider's sleeve and block (its links lie within the sleeve's x range), the
        peg out to the handle's x and the pivot post."""
        L, pad = LINK, LINK.pad
        x_rod = L.x_rod
        spans = [(-L.web / 2 - pad, L.x_web2 + L.web / 2 + pad),
                 (x_rod - L.rod / 2 - pad, x_rod + L.rod / 2 + pad)]
        post_x, x_peg = L.x_web2 + L.web / 2 + L.gap, x_rod
        if self.follower == "slider_z":
            _, _, v, centre, stroke = self._guide_geometry()
            x_b = x_peg = sleeve_x(L.x_web2 + L.web / 2, centre, v, stroke, L.web2_reach(self.r))
            spans.append((x_b - L.sleeve - pad, x_b + L.sleeve + L.back + pad))
            spans.append((min(x_rod - L.rod / 2 + 0.5, x_b - L.block[2] / 2) - pad,
                          x_b + L.block[2] / 2 + pad))
            if self.post_beyond_guide():
                post_x = x_b + L.sleeve + L.back + L.gap
        length = abs(float(self.ox) - x_peg)
        if length > 1.0:  # ``peg_proxies``
            mid, half = (float(self.ox) + x_peg) / 2, length / 2 + pad
            spans.append((mid - half, mid + half))
        spans.append((post_x - pad, post_x + L.post_pin + pad))
        return min(lo for lo, _ in spans), max(hi for _, hi in spans)

    def _pivot_post(self, x0: float, low: float, n: int) -> px.Proxy:
        """The post holding the pivot pin (x from ``x0``): a block round the pin standing on
        the floor in CAD; here down past the part's lowest point ``low``."""
        L, pad = LINK, LINK.pad
        P = self._guide_geometry()[0]
        m = L.post_margin + pad
        py, pz = P.tolist()
        lo = (x0 - pad, min(low, py - m), pz - m)
        hi = (x0 + L.post_pin + pad, py + m, pz + m)
        return px.fixed_box("pivot_post", lo, hi, n)

    def twins(self, box_size) -> list[QuickReturn]:
        """The same motion with the mechanism turned half a turn about the axis (the pivot on
        the other side, the slider's guide beyond the pivot instead of toward the axis, or the
        reverse), re-settled for ``box_size``: both make the slider's motion exactly, and one
        may fit the box where the other does not. Empty for the lever tip."""
        if self.follower != "slider_z":
            return []
        twin = dataclasses.replace(self, pivot=float(wrap(self.pivot + np.pi)),
                                   phase=float(wrap(self.phase + np.pi)), guide=-self.guide,
                                   lat=-self.lat, ext=2 * self.d - self.ext)
        return [twin.settle(box_size)]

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
    # both orientations make the same motion: keep the feasible one whose slider sits lower,
    # nearer the floor, where the synthesis sees what is in its way (the top plate above is
    # not a collision body there: rods pass through it) rather than up against the top plate
    # under the handles
    def within(q):
        specs = q.param_specs(box)[:len(q.names())]
        return all(sp.lo <= v <= sp.hi for sp, v in zip(specs, q.vector(), strict=True))

    ok = [q for q in out if not q.violations() and within(q)]
    if len(ok) > 1:
        return [min(ok, key=lambda q: float(q._guide_geometry()[3][0]))]
    return ok + [q for q in out if q not in ok]
