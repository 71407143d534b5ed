"""Belt-pulley: a pulley of pitch diameter ``d1`` on the driving axis belts a pulley ``d2`` on a
parallel axle ``dist`` away in direction ``heading`` (yz, from +y toward +z); an open belt keeps
the direction, a crossed one reverses it, so the axle turns ω = ±d1/d2 per axis turn, exact
(diameters come from a small printable set). A round belt (O-ring) runs in V-grooves.

The handle is a crank pin on the driven axle: (ox, C cos heading + R cos(ω θ + phase),
C sin heading + R sin(ω θ + phase)).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import cache
from typing import ClassVar

import numpy as np

from cadtoy.mechanisms import primitives as prim
from cadtoy.mechanisms import proxies as px
from cadtoy.mechanisms.base import FAB, ParamSpec, Part, check_choice

DIAMETERS = (12, 16, 20, 24, 30, 36, 40, 48, 60)  # printable pitch diameters, mm
MIN_WRAP = 120.0  # degrees of belt contact on the small pulley
GROOVE_ANGLE, LAND = 50.0, 1.5  # the pulleys' V-groove (included, degrees) and rims, mm
RIM = 2.0  # the rim's reach past the pitch circle in the proxies (a 3 mm cord's is 1.5), mm


def belt_ratio(d1: int, d2: int, crossed: bool) -> Fraction:
    """Driven turns per driving turn, exact."""
    return Fraction(-d1 if crossed else d1, d2)


@dataclass(frozen=True, kw_only=True)
class BeltPulley(Part):
    """Belt-pulley (mm, rad; diameters integers in ``DIAMETERS``)."""

    TYPE: ClassVar[str] = "belt_pulley"
    FOLLOWERS: ClassVar[tuple[str, ...]] = ("crank",)

    follower: str = "crank"
    d1: int = 24
    d2: int = 24
    crossed: bool = False
    dist: float = 50.0
    heading: float = 0.0
    radius: float = 15.0
    phase: float = 0.0
    ox: float = 10.0

    MESSAGES: ClassVar[dict[str, str]] = {
        "distance": "the pulleys overlap by {m:.1f} mm: raise dist above (d1 + d2)/2 + 1",
        "wrap": "the belt wraps the small pulley {m:.0f}° short of 120°: raise dist or bring d1 "
        "and d2 closer",
    }

    def __post_init__(self):
        super().__post_init__()
        check_choice("belt_pulley.d1", self.d1, DIAMETERS)
        check_choice("belt_pulley.d2", self.d2, DIAMETERS)

    def names(self):
        return ("dist", "heading", "radius", "phase", "ox")

    def _specs(self, box):
        X, Y, Z = box
        return [ParamSpec("dist", 10.0, 0.8 * max(Y, Z)),
                ParamSpec("heading", -2 * np.pi, 2 * np.pi, "angle"),
                ParamSpec("radius", 0.0, 0.3 * min(Y, Z)),
                ParamSpec("phase", -2 * np.pi, 2 * np.pi, "angle"),
                ParamSpec("ox", -X / 4, X / 4),
                ParamSpec("d1", 0, 0, "choice", choices=DIAMETERS),
                ParamSpec("d2", 0, 0, "choice", choices=DIAMETERS),
                ParamSpec("crossed", 0, 0, "choice", choices=(False, True))]

    @property
    def ratio(self) -> Fraction:
        return belt_ratio(self.d1, self.d2, self.crossed)

    def period_turns(self) -> int:
        return self.ratio.denominator

    @classmethod
    def for_ratio(cls, ratio: Fraction, source, target, room=None) -> BeltPulley:
        """A belt from the axis at ``source`` (y, z) to the one at ``target`` turning it
        ``ratio`` times per turn: exact when a pair of ``DIAMETERS`` gives |ratio| and fits
        between the axes (the largest such pair, for grip), else the nearest ratio that fits.
        ``room`` (y lo, y hi), mm: where the pulleys (rim plus ``FAB.clearance``) must stay,
        the box's floor and top plate; pairs that leave it count as not fitting. The crank is
        left at radius 0 (the driven axle is the output)."""
        source, target = np.asarray(source, float), np.asarray(target, float)
        delta = target - source
        dist = float(np.hypot(*delta))
        crossed = Fraction(ratio) < 0
        want = abs(Fraction(ratio))

        def fits(a, b):
            part = cls(d1=a, d2=b, crossed=crossed, dist=dist, radius=0.0, ox=0.0)
            return not part.outside(source[0], target[0], room) and not part.violations()

        pairs = _pairs_for(want)
        d1, d2 = next((t for t in pairs if fits(*t)), pairs[0])
        return cls(d1=d1, d2=d2, crossed=crossed, dist=dist,
                   heading=float(np.arctan2(delta[1], delta[0])), radius=0.0, ox=0.0)

    def outside(self, y1: float, y2: float, room) -> bool:
        """Whether a pulley's rim (plus ``FAB.clearance``) leaves ``room`` (y lo, y hi; None:
        anywhere goes) with the driving axle at height ``y1`` and the driven one at ``y2``, mm."""
        if room is None:
            return False
        return any(y - r < room[0] or y + r > room[1] for y, r in (
            (y1, self.d1 / 2 + RIM + FAB.clearance), (y2, self.d2 / 2 + RIM + FAB.clearance)))

    @property
    def cord(self) -> float:
        """O-ring cord diameter: 3 mm when both pulleys are 16 mm or more, else 2 mm."""
        return 3.0 if min(self.d1, self.d2) >= 16 else 2.0

    @property
    def width(self) -> float:
        """Width of both pulleys along their axles as ``part_templates/pulleys.py`` builds
        them (the groove's flanks for the cord, a land each side), mm."""
        half = np.radians(GROOVE_ANGLE) / 2
        rc = self.cord / 2
        return float(2 * (rc * (1 + 1 / np.sin(half)) * np.tan(half) + LAND))

    @property
    def belt_length(self) -> float:
        """Pitch length of the belt, mm."""
        r1, r2, c = self.d1 / 2, self.d2 / 2, self.dist
        if self.crossed:
            s = r1 + r2
            return float(2 * np.sqrt(c * c - s * s) + s * (np.pi + 2 * np.arcsin(s / c)))
        dr = r2 - r1
        return float(2 * np.sqrt(c * c - dr * dr) + np.pi * (r1 + r2) + 2 * dr * np.arcsin(dr / c))

    def _handles(self, p, theta):
        chi = float(self.ratio) * theta + p["phase"]
        cy, cz = p["dist"] * np.cos(p["heading"]), p["dist"] * np.sin(p["heading"])
        r = p["radius"]
        x = np.broadcast_to(p["ox"], chi.shape)
        return np.stack([x, cy + r * np.cos(chi), cz + r * np.sin(chi)], -1)

    def _rotations(self, p, theta):
        return px.rot_x(np.broadcast_to(float(self.ratio) * theta, (len(p["phase"]),
                                                                     len(theta))))

    def _margins(self, p):
        c = p["dist"][:, 0]
        out = {"distance": c - (self.d1 + self.d2) / 2 - FAB.clearance}
        if self.crossed:
            out["wrap"] = np.full(len(c), 180.0 - MIN_WRAP)
        else:
            ratio = np.clip(abs(self.d2 - self.d1) / 2 / np.maximum(c, 1e-9), 0, 1)
            out["wrap"] = 180.0 - np.degrees(2 * np.arcsin(ratio)) - MIN_WRAP
        return out

    def proxies(self, theta):
        theta = np.asarray(theta, float)
        n = len(theta)
        c = self.dist * np.array([0.0, np.cos(self.heading), np.sin(self.heading)])
        a = np.linspace(0, 2 * np.pi, 16, endpoint=False)
        ring = np.column_stack([np.zeros(16), np.cos(a), np.sin(a)])
        pts = np.vstack([ring * self.d1 / 2, c + ring * self.d2 / 2])
        w = self.width
        belt = np.vstack([pts + [x, 0, 0] for x in (-w / 2, w / 2)])
        end = self.handle(theta)
        hub = np.tile(c + [self.ox, 0, 0], (n, 1))
        return [px.cylinder("pulley_1", [0, 0, 0], [1, 0, 0], self.d1 / 2 + RIM, w, n),
                px.cylinder("pulley_2", c, [1, 0, 0], self.d2 / 2 + RIM, w, n),
                px.Proxy("belt", "convex", (), px.rot_x(np.zeros(n)), np.zeros((n, 3)), belt,
                         static=True),
                px.segment_box("crank", hub, end, [1, 0, 0], FAB.bar, FAB.plate, pad=FAB.hub)]

    @classmethod
    def guesses(cls, follower, target, theta, box_size):
        centre, radius = prim.fit_circle(target, np.array([1.0, 0, 0]))
        ang = prim.angles_about(target, centre, np.array([0, 1.0, 0]), np.array([0, 0, 1.0]))
        rate, _ = prim.linear_rate(theta, ang)
        dist = float(np.hypot(*centre[1:]))
        d1, d2, crossed = pulleys_for(rate, dist)
        ratio = float(belt_ratio(d1, d2, crossed))
        phase = float(np.angle(np.exp(1j * (ang - ratio * theta)).mean()))
        return [cls(d1=d1, d2=d2, crossed=crossed, dist=dist,
                    heading=float(np.arctan2(centre[2], centre[1])), radius=radius,
                    phase=phase, ox=float(centre[0]))]


def pulleys_for(rate: float, dist: float) -> tuple[int, int, bool]:
    """The (d1, d2, crossed) whose ratio is nearest ``rate``, among those that fit ``dist``
    apart when any does (ties: the larger pulleys, for grip)."""
    pairs = sorted((abs(float(belt_ratio(a, b, x)) - rate), -(a + b), a, b, x)
                   for a in DIAMETERS for b in DIAMETERS for x in (False, True))
    for *_, a, b, x in pairs:
        if not BeltPulley(d1=a, d2=b, crossed=x, dist=dist, radius=0.0).violations():
            return a, b, x
    return pairs[0][2:]


@cache
def _pairs_for(want: Fraction) -> tuple[tuple[int, int], ...]:
    """(d1, d2) pairs of ``DIAMETERS`` by how near d1 / d2 is to ``want``, the larger pair first
    among equals (`BeltPulley.for_ratio` tries them in this order; once per ratio)."""
    pairs = sorted(((abs(Fraction(a, b) - want), -(a + b), a, b)
                    for a in DIAMETERS for b in DIAMETERS), key=lambda t: t[:2])
    return tuple((a, b) for *_, a, b in pairs)
