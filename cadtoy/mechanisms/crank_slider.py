"""Crank-slider: a crank of radius ``r`` on the axis, a rod of length ``l`` to a slider on a
straight guide in the yz plane (direction angle ``guide``, offset ``e`` from the axis).

With psi = θ + phase, u = (cos guide, sin guide), n = (-sin guide, cos guide) (y, z):

    pin P = r (cos psi, sin psi),
    slider S = e n + s u,   s = r cos(psi - guide) + sqrt(l² - (e - r sin(psi - guide))²),

which turns fully when l > r + |e|. Outputs: the crank ``pin`` (circle), the ``slider`` plus an
extension ``ext`` along the guide (line), or a ``coupler`` point P + lam (S - P) + mu perp(rod)
(approximately an ellipse). Handles sit ``ox`` along x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import ClassVar

import numpy as np

from cadtoy.mechanisms import primitives as prim
from cadtoy.mechanisms import proxies as px
from cadtoy.mechanisms.base import FAB, LINK, ParamSpec, Part, wrap

OUTPUT_PARAMS = {"pin": (), "slider": ("ext",), "coupler": ("lam", "mu")}
_NAMES = {f: ("r", "l", "e", "guide", "phase", "ox") + out for f, out in OUTPUT_PARAMS.items()}


@dataclass(frozen=True, kw_only=True)
class CrankSlider(Part):
    """Crank-slider (mm, rad)."""

    TYPE: ClassVar[str] = "crank_slider"
    FOLLOWERS: ClassVar[tuple[str, ...]] = ("pin", "slider", "coupler")
    BEARING_PEGS: ClassVar[tuple[str, ...]] = ("coupler",)

    follower: str = "slider"
    r: float = 15.0
    l: float = 50.0
    e: float = 0.0
    guide: float = 0.0  # guide direction: angle from +y toward +z
    phase: float = 0.0
    ox: float = 0.0
    ext: float = 40.0
    lam: float = 0.5
    mu: float = 0.0

    MESSAGES: ClassVar[dict[str, str]] = {
        "rod": "the rod l = {p.l:.1f} mm is {m:.1f} mm too short to turn the crank fully "
        "(it needs l > r + |e| + 1 = {p.r:.1f} + {p.e_abs:.1f} + 1): lengthen l, or reduce r "
        "or |e|",
    }

    @property
    def e_abs(self) -> float:
        return abs(self.e)

    def names(self):
        return _NAMES[self.follower]

    def _specs(self, box):
        X, Y, Z = box
        D = min(Y, Z)
        return [ParamSpec("r", FAB.hub + 3, 0.35 * D), ParamSpec("l", 10.0, 1.5 * Y),
                ParamSpec("e", -0.3 * D, 0.3 * D),
                ParamSpec("guide", -2 * np.pi, 2 * np.pi, "angle"),
                ParamSpec("phase", -2 * np.pi, 2 * np.pi, "angle"),
                ParamSpec("ox", -X / 4, X / 4), ParamSpec("ext", -Y, 1.5 * Y),
                ParamSpec("lam", -0.5, 1.5), ParamSpec("mu", -0.5 * Y, 0.5 * Y)]

    def _linkage(self, p, theta):
        """Pin (B, N, 2), slider (B, N, 2), guide direction u (B, 1, 2), all (y, z)."""
        psi = theta + p["phase"]
        g = p["guide"]
        u = np.stack([np.cos(g), np.sin(g)], -1)
        n = np.stack([-np.sin(g), np.cos(g)], -1)
        pin = p["r"][..., None] * np.stack([np.cos(psi), np.sin(psi)], -1)
        pu, pn = p["r"] * np.cos(psi - g), p["r"] * np.sin(psi - g)
        s = pu + np.sqrt(np.maximum(p["l"] ** 2 - (p["e"] - pn) ** 2, 0.0))
        slider = p["e"][..., None] * n + s[..., None] * u
        return pin, slider, u

    def _handles(self, p, theta):
        return self._output(p, *self._linkage(p, theta))

    def _output(self, p, pin, slider, u):
        """(B, N, 3) handles from the `_linkage` pin, slider and guide direction."""
        if self.follower == "pin":
            yz = pin
        elif self.follower == "slider":
            yz = slider + p["ext"][..., None] * u
        else:
            d = (slider - pin) / p["l"][..., None]
            perp = np.stack([-d[..., 1], d[..., 0]], -1)
            yz = pin + p["lam"][..., None] * (slider - pin) + p["mu"][..., None] * perp
        x = np.broadcast_to(p["ox"], yz.shape[:-1])
        return np.concatenate([x[..., None], yz], -1)

    def _rotations(self, p, theta):
        if self.follower == "slider":
            return None
        if self.follower == "pin":
            return px.rot_x(np.broadcast_to(theta + p["phase"], (len(p["r"]), len(theta))))
        pin, slider, _ = self._linkage(p, theta)
        d = slider - pin
        return px.rot_x(np.arctan2(d[..., 1], d[..., 0]))

    def _margins(self, p):
        return {"rod": (p["l"] - p["r"] - np.abs(p["e"]) - 1.0)[:, 0]}

    @cached_property
    def stroke(self) -> tuple[float, float]:
        """(min, max) slider position s along the guide, mm (the guide's travel)."""
        g = np.linspace(0, 2 * np.pi, 360, endpoint=False)
        _, slider, u = self._linkage(self.batch(), g)
        s = (slider[0] * u[0]).sum(-1)
        return float(s.min()), float(s.max())

    def proxies(self, theta):
        """The solids ``cadtoy/cad/linkages.py`` builds (``LINK`` sizes): web 1 (the crank
        disc), and for the slider and coupler the rod (and the coupler's arm), web 2, the slider
        block with its pin in the guide sleeve, the sleeve's post down past the part's lowest
        point (it stands on the floor in CAD), and the link or peg out to the handle."""
        theta = np.asarray(theta, float)
        n = len(theta)
        L, pad = LINK, LINK.pad
        p = self.batch()
        linkage = self._linkage(p, theta)
        end = self._output(p, *linkage)[0]
        pin, slider, u = (a[0] for a in linkage)
        u = u[0]
        if self.follower == "pin":  # a crank disc whose pin reaches out to the handle's x
            lo = L.web / 2
            hi = lo + max(float(self.ox) - lo, 6.0)
            peg = np.column_stack([np.full(n, (lo + hi) / 2), end[:, 1:]])
            return [px.cylinder("crank", [0, 0, 0], [1, 0, 0], self.r + FAB.hub,
                                L.web + 2 * pad, n),
                    px.moving_cylinder("pin", peg, [1, 0, 0], L.pin / 2 + pad,
                                       hi - lo + 2 * pad)]
        x_rod = L.x_rod
        lo, hi = self.stroke
        nrm = np.array([-u[1], u[0]])
        centre = self.e * nrm + (lo + hi) / 2 * u
        x_b = sleeve_x(x_rod + L.rod / 2, centre, u, hi - lo, L.web2_reach(self.r))
        # bar starts then ends (4, N, 3): the rod (a coupler point beyond an eye carries it on
        # to it, the CAD's rod extension), then the slider's link along the guide out to the
        # handle or the coupler arm across the rod to the coupler point (the rod template's
        # stadium, mu long)
        a, b = (min(self.lam, 0.0), max(self.lam, 1.0)) if self.follower == "coupler" else (0, 1)
        rod = slider - pin
        pts = np.empty((4, n, 3))
        pts[::2, :, 0] = x_rod
        np.add(pin, a * rod, out=pts[0, :, 1:])
        np.add(pin, b * rod, out=pts[2, :, 1:])
        bars = [("rod", L.rod_width + 2 * pad, L.rod + 2 * pad, L.rod_width / 2 + pad)]
        if self.follower == "slider" and abs(self.ext) > 1e-6:
            pts[1::2, :, 0] = x_b
            pts[1, :, 1:] = slider
            bars.append(("link", L.link + 2 * pad, L.link + 2 * pad, 3.0 + pad))
        elif self.follower == "coupler" and abs(self.mu) > 1e-6:
            pts[1::2, :, 0] = x_rod
            np.add(pin, self.lam * rod, out=pts[1, :, 1:])
            bars.append(bars[0])
        pts[3, :, 1:] = end[:, 1:]
        k = len(bars)
        boxes, lows = px.segment_boxes(bars, pts[:k], pts[2:2 + k], [1, 0, 0])
        out = [crankshaft(self.r, n)] + boxes
        low = min(out[0].low(1), lows[0])
        out[2:2] = slider_proxies(slider, u, centre, hi - lo, x_b, x_rod - L.rod / 2 + 0.5, low)
        if self.follower == "slider":  # then a peg to the handle's x
            return out + peg_proxies(end, x_b)
        return out + peg_proxies(end, x_rod, 1.5)  # the coupler's, from the rod

    @classmethod
    def guesses(cls, follower, target, theta, box_size):
        x, yz = target[:, 0].mean(), target[:, 1:]
        if follower == "pin":
            centre, r = prim.fit_circle(target, np.array([1.0, 0, 0]))
            ang = np.arctan2(yz[:, 1], yz[:, 0])
            phase = float(np.angle(np.exp(1j * (ang - theta)).mean()))
            return [cls(follower="pin", r=r, l=2 * r + 10, phase=phase, ox=x)]
        if follower == "slider":
            return _guess_slider(target, theta, x)
        return _guess_coupler(target, theta, x)


def _guess_slider(target, theta, x) -> list[CrankSlider]:
    """Line fit for the guide; then the slider equation, linear in 6 lifted unknowns (exact),
    and, robust to noise, r and phase from the first harmonic with ext and l by a 2-unknown
    solve of (q - r cos chi - ext)² + (e - r sin chi)² = l²."""
    yz = target[:, 1:]
    _, d = prim.fit_line(target)
    c, s = np.cos(theta), np.sin(theta)
    out = []
    for sign in (1.0, -1.0):
        g = np.arctan2(d[2], d[1]) + (0 if sign > 0 else np.pi)
        u, n = np.array([np.cos(g), np.sin(g)]), np.array([-np.sin(g), np.cos(g)])
        q, e = yz @ u, float((yz @ n).mean())
        sol, _ = prim.lstsq(np.column_stack([q, q * c, q * s, c, s, np.ones_like(q)]), q * q)
        rc, rs, ext = sol[1] / 2, -sol[2] / 2, sol[0] / 2
        starts = [(rc, rs, ext, sol[5] + ext * ext + rc * rc + rs * rs + e * e)]
        (rc, rs, _), _ = prim.lstsq(np.column_stack([c, -s, np.ones_like(q)]), q)
        chi = theta + np.arctan2(rs, rc)
        w, side = q - np.hypot(rc, rs) * np.cos(chi), e - np.hypot(rc, rs) * np.sin(chi)
        (ext, k), _ = prim.lstsq(np.column_stack([2 * w, np.ones_like(w)]), w * w + side * side)
        starts.append((rc, rs, ext, k + ext * ext))
        for rc, rs, ext, l2 in starts:
            r = float(np.hypot(rc, rs))
            if r <= 0 or l2 <= 0:
                continue
            out.append(CrankSlider(follower="slider", r=r, l=float(np.sqrt(l2)), e=e,
                                   guide=float(wrap(g)), phase=float(wrap(np.arctan2(rs, rc) + g)),
                                   ox=x, ext=float(ext)))
    return out


def _guess_coupler(target, theta, x) -> list[CrankSlider]:
    """|H - P| is constant (3 lifted unknowns give r, phase). The slider's line n.S = e with
    S = P + l R(-kappa)(H - P)/rho is one linear relation a.P + b.H = c, whose null vector
    gives n = (a + b)/|a + b|, l = rho |b|/|a + b| and kappa from the direction of b (docs)."""
    yz = target[:, 1:]
    hy, hz = yz.T
    c, s = np.cos(theta), np.sin(theta)
    A = np.column_stack([hy * c + hz * s, hz * c - hy * s, np.ones_like(hy)])
    sol, _ = prim.lstsq(A, hy * hy + hz * hz)
    r = float(np.hypot(sol[0], sol[1]) / 2)
    phase = float(np.arctan2(sol[1], sol[0]))
    rho = float(np.sqrt(max(sol[2] + r * r, 1e-12)))
    psi = theta + phase
    pin = r * np.column_stack([np.cos(psi), np.sin(psi)])
    M = np.column_stack([pin, yz, -np.ones(len(pin))])
    scale = np.linalg.norm(M, axis=0)
    v, _ = prim.null_vector(M / scale)
    v = v / scale
    k = 1.0 / np.hypot(*(v[:2] + v[2:4]))
    nv, b, e = k * (v[:2] + v[2:4]), k * v[2:4], k * v[4]
    l = rho * float(np.hypot(*b))
    kappa = float(np.arctan2(b[1], b[0]) - np.arctan2(nv[1], nv[0]))
    ck, sk = np.cos(kappa), np.sin(kappa)
    rel = (yz - pin) / rho
    slider = pin + l * np.column_stack([ck * rel[:, 0] + sk * rel[:, 1],
                                        -sk * rel[:, 0] + ck * rel[:, 1]])
    u = np.array([nv[1], -nv[0]])
    if ((slider - pin) @ u).mean() < 0:
        u, e = -u, -e
    if l <= 0:
        return []
    return [CrankSlider(follower="coupler", r=r, l=l, e=float(e),
                        guide=float(np.arctan2(u[1], u[0])), phase=float(wrap(phase)), ox=x,
                        lam=float(rho * ck / l), mu=float(rho * sk))]


def sleeve_x(x_lo: float, centre: np.ndarray, u: np.ndarray, stroke: float,
             avoid: float) -> float:
    """Local x of a slider sleeve's mid-plane, as ``cadtoy/cad/linkages.py`` places it: just
    beyond ``x_lo``, and beyond the second web when the sleeve comes within ``avoid`` (the
    web's reach) of the axis. ``centre`` (2,) the sleeve's centre and ``u`` (2,) its
    direction in yz, ``stroke`` the block's travel, mm."""
    L = LINK
    (cy, cz), (uy, uz) = centre.tolist(), u.tolist()  # floats: a few products, no numpy calls
    du = max(abs(cy * uy + cz * uz) - (stroke + L.block[0]) / 2, 0.0)
    dn = max(abs(cz * uy - cy * uz) - L.sleeve, 0.0)
    x_b = x_lo + L.gap + L.sleeve
    if math.hypot(du, dn) < avoid + L.gap:
        x_b = max(x_b, L.x_web2 + L.web / 2 + L.gap + L.sleeve)
    return x_b


def _box_along(u: np.ndarray, n: int) -> np.ndarray:
    """(n, 3, 3) the rotation whose box axes are x, the yz direction u (2,) and its normal."""
    R = np.zeros((n, 3, 3))
    R[:, 0, 0] = 1.0
    R[:, 1:, 1] = u
    R[:, 1, 2], R[:, 2, 2] = -u[1], u[0]
    return R


def crankshaft(r: float, n: int) -> px.Proxy:
    """Both crank webs (x = 0 and ``LINK.x_web2``) as one turning cylinder; the rod or lever
    between them is the part's own business."""
    L, pad = LINK, LINK.pad
    x0, x1 = -L.web / 2 - pad, L.x_web2 + L.web / 2 + pad
    return px.cylinder("crank", [(x0 + x1) / 2, 0, 0], [1, 0, 0],
                       max(r + FAB.hub, L.web2_reach(r)) + pad, x1 - x0, n)


def slider_proxies(S: np.ndarray, u: np.ndarray, centre: np.ndarray, stroke: float,
                   x_b: float, pin_tip: float, low: float) -> list[px.Proxy]:
    """The slider block at S (N, 2) with its pin reaching back (-x) to ``pin_tip`` (one box),
    and its guide sleeve (``stroke`` + block long) centred at ``centre`` (2,) along u (2,),
    at x_b, with the plate behind it (+x) that stands on the floor in CAD: the floor is not
    the part's to know, so sleeve and plate are one box from the sleeve's top down to
    ``low`` (the part's lowest point), keeping the space under the sleeve to the part."""
    L, pad = LINK, LINK.pad
    n = len(S)
    (uy, uz), (cy, cz) = np.abs(u).tolist(), centre.tolist()
    along = (stroke + L.block[0]) / 2
    half_y, half_z = uy * along + uz * L.sleeve, uz * along + uy * L.sleeve  # (y, z) AABB
    lo = (x_b - L.sleeve - pad, min(low, cy - half_y - pad), cz - half_z - pad)
    hi = (x_b + L.sleeve + L.back + pad, cy + half_y + pad, cz + half_z + pad)
    guide = px.fixed_box("guide", lo, hi, n)
    x0, x1 = min(pin_tip, x_b - L.block[2] / 2) - pad, x_b + L.block[2] / 2 + pad
    t = np.empty((n, 3))
    t[:, 0], t[:, 1:] = (x0 + x1) / 2, S
    block = px.Proxy("slider", "box", (x1 - x0, L.block[0] + 2 * pad, L.block[1] + 2 * pad),
                     _box_along(u, n), t)
    return [guide, block]


def peg_proxies(end: np.ndarray, x_from: float, radius: float = LINK.peg) -> list[px.Proxy]:
    """A peg along x from ``x_from`` to the handle ``end`` (N, 3), when they are apart."""
    length = float(np.abs(end[:, 0] - x_from).max())
    if length <= 1.0:
        return []
    mid = end.copy()
    mid[:, 0] += x_from
    mid[:, 0] /= 2
    return [px.moving_cylinder("peg", mid, [1, 0, 0], radius + LINK.pad,
                               length + 2 * LINK.pad)]


def lowest(proxies: list[px.Proxy]) -> float:
    """The lowest local y any of ``proxies`` reaches over the frames, mm."""
    return min((p.low(1) for p in proxies), default=np.inf)
