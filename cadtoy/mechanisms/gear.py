"""Gear system: a 90° bevel pair from the driving axis to a vertical shaft, optionally a spur
chain on vertical shafts carrying the output sideways, and a turntable on the last shaft.

The bevel axes meet at the local origin: the driving bevel (``bevel[0]`` teeth, pitch radius
r1 = m z1 / 2) sits at x = side * r2 and the vertical one (pitch radius r2) at height y = r1.
Turning the axis by θ turns the vertical shaft by -side (z1 / z2) θ about +y; each external spur
mesh multiplies by -z_i / z_(i+1). The ratio is an exact ``Fraction``; the chain runs along the
``heading`` direction in xz with centre distances m (z_i + z_(i+1)) / 2. The handle sits on the
turntable at ``radius`` from its shaft, ``height`` above the axis:
(cx + R sin(ω θ + phase), height, cz + R cos(ω θ + phase)).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from math import gcd
from typing import ClassVar

import numpy as np

from cadtoy.mechanisms import primitives as prim
from cadtoy.mechanisms import proxies as px
from cadtoy.mechanisms.base import FAB, ParamSpec, Part, check_choice, undercut_free

SHAFT_D = 6.0  # mm, the vertical shafts at most (cadtoy/cad/gears.py: the driving axle's stock)
BEVELS = tuple((a, b) for a in (18, 24, 30, 36, 42) for b in (18, 24, 30, 36))
SPURS = ((),) + tuple((a, b) for a in (18, 24, 30, 36) for b in (18, 24, 30, 36))
MAX_TEETH = 72


def gear_train_ratio(meshes) -> Fraction:
    """Output turns per input turn of a train of external meshes, each (z_driver, z_driven):
    the product of -z_driver / z_driven, exact."""
    out = Fraction(1)
    for z_in, z_out in meshes:
        out *= Fraction(-int(z_in), int(z_out))
    return out


@dataclass(frozen=True, kw_only=True)
class Gear(Part):
    """Gear system (mm, rad; teeth integers)."""

    TYPE: ClassVar[str] = "gear"
    FOLLOWERS: ClassVar[tuple[str, ...]] = ("turntable",)

    follower: str = "turntable"
    bevel: tuple[int, int] = (36, 24)  # (on the driving axis, on the vertical shaft)
    side: int = -1
    spur: tuple[int, ...] = ()  # teeth along the chain, first on the bevel's shaft
    shifts: tuple[float, ...] = ()  # profile shift per gear (bevel pair, then spur), modules
    module: float = 2.0
    heading: float = 0.0  # direction of the spur chain in xz: angle from +x toward +z
    radius: float = 20.0
    phase: float = 0.0
    height: float = 80.0

    MESSAGES: ClassVar[dict[str, str]] = {
        "teeth": "gears {p.undercut} have fewer than 18 teeth without enough profile shift: "
        "add teeth or a shift >= (17 - z) / 17",
        "module": "module = {p.module:.2f} is {m:.2f} below 1.5: use a larger module",
        "height": "the turntable at height {p.height:.1f} mm is {m:.1f} mm too low over the "
        "gears below it: raise height",
    }

    def __post_init__(self):
        super().__post_init__()
        check_choice("gear.side", self.side, (-1, 1))
        if len(self.bevel) != 2 or len(self.spur) == 1:
            raise ValueError(f"gear: bevel = {self.bevel}, spur = {self.spur}; give two bevel "
                             "counts and either no spur gears or at least two")
        if self.shifts and len(self.shifts) != 2 + len(self.spur):
            raise ValueError(f"gear.shifts has {len(self.shifts)} values; give none or one per "
                             f"gear ({2 + len(self.spur)})")

    def names(self):
        return ("module", "heading", "radius", "phase", "height")

    def _specs(self, box):
        X, Y, Z = box
        return [ParamSpec("module", FAB.min_module, 3.0),
                ParamSpec("heading", -2 * np.pi, 2 * np.pi, "angle"),
                ParamSpec("radius", 0.0, min(X, Z) / 3),
                ParamSpec("phase", -2 * np.pi, 2 * np.pi, "angle"),
                ParamSpec("height", 0.0, 2 * Y),
                ParamSpec("bevel", 0, 0, "choice", choices=BEVELS),
                ParamSpec("side", -1, 1, "choice", choices=(-1, 1)),
                ParamSpec("spur", 0, 0, "choice", choices=SPURS)]

    # --- derived values -------------------------------------------------------------------
    @property
    def teeth(self) -> tuple[int, ...]:
        """Every gear's teeth: the bevel pair, then the spur chain."""
        return tuple(self.bevel) + tuple(self.spur)

    @property
    def ratio(self) -> Fraction:
        """Turntable turns per axis turn about +y, exact."""
        z1, z2 = self.bevel
        bevel = Fraction(-self.side * z1, z2)
        return bevel * gear_train_ratio(zip(self.spur[:-1], self.spur[1:], strict=False))

    def period_turns(self) -> int:
        return self.ratio.denominator

    @property
    def pitch_radii(self) -> tuple[float, ...]:
        return tuple(self.module * z / 2 for z in self.teeth)

    @property
    def centre_distances(self) -> tuple[float, ...]:
        """Spur mesh centre distances along the chain, mm."""
        return tuple(self.module * (a + b) / 2 for a, b in zip(self.spur[:-1], self.spur[1:],
                                                               strict=False))

    @property
    def undercut(self) -> tuple[int, ...]:
        """Indices (into ``teeth``) of the gears that would be undercut."""
        shifts = self.shifts or (0.0,) * len(self.teeth)
        return tuple(i for i, (z, x) in enumerate(zip(self.teeth, shifts, strict=True))
                     if not undercut_free(z, x))

    @property
    def spur_height(self) -> float:
        """Height of the spur chain's mid-plane above the axis, mm."""
        return self.pitch_radii[0] + self.module + FAB.plate

    def _centre(self, p):
        """(B, 1) x and z of the turntable shaft."""
        c = p["module"] * sum(a + b for a, b in zip(self.spur[:-1], self.spur[1:],
                                                     strict=False)) / 2
        return c * np.cos(p["heading"]), c * np.sin(p["heading"])

    def _handles(self, p, theta):
        cx, cz = self._centre(p)
        chi = float(self.ratio) * theta + p["phase"]
        r = p["radius"]
        y = np.broadcast_to(p["height"], chi.shape)
        return np.stack([cx + r * np.sin(chi), y, cz + r * np.cos(chi)], -1)

    def _rotations(self, p, theta):
        return px.rot_y(np.broadcast_to(float(self.ratio) * theta, (len(p["phase"]),
                                                                     len(theta))))

    def _margins(self, p):
        m = p["module"][:, 0]
        top = m * self.bevel[0] / 2 + m + (FAB.plate if self.spur else 0.0)
        return {"teeth": np.full(len(m), -1.0 if self.undercut else 0.0),
                "module": m - FAB.min_module,
                "height": p["height"][:, 0] - top - FAB.plate - FAB.clearance}

    def proxies(self, theta):
        n = len(np.asarray(theta))
        r = self.pitch_radii
        m = self.module
        out = [px.cylinder("bevel_axis", [self.side * r[1], 0, 0], [1, 0, 0], r[0] + m, 4 * m, n),
               px.cylinder("bevel_shaft", [0, r[0], 0], [0, 1, 0], r[1] + m, 4 * m, n)]
        d = np.array([np.cos(self.heading), 0.0, np.sin(self.heading)])
        at = 0.0
        for i, z in enumerate(self.spur):
            if i:
                at += self.centre_distances[i - 1]
            out.append(px.cylinder(f"spur_{i}", at * d + [0, self.spur_height, 0], [0, 1, 0],
                                   m * z / 2 + m, FAB.plate, n))
        top = np.array([at * d[0], self.height - FAB.plate / 2, at * d[2]])
        out.append(px.cylinder("turntable", top, [0, 1, 0], self.radius + FAB.hub, FAB.plate, n))
        return out

    def placed_proxies(self, theta, plate):
        """``proxies`` and the vertical shafts ``cadtoy/cad/gears.py`` builds from under each
        gear up through the top plate (the box's top ``plate`` mm above the axis) or to the
        turntable's top face, whichever is higher."""
        out = self.proxies(theta)
        n, top = len(np.asarray(theta)), max(float(self.height), float(plate))
        r, m = self.pitch_radii, float(self.module)
        d = np.array([np.cos(self.heading), 0.0, np.sin(self.heading)])
        at = 0.0
        for i in range(max(1, len(self.spur))):
            if i:
                at += self.centre_distances[i - 1]
            lo = r[0] - 2 * m if i == 0 else self.spur_height - FAB.plate / 2 - 1.0
            if top > lo:
                out.append(px.cylinder(f"shaft_{i}", at * d + [0.0, (lo + top) / 2, 0.0],
                                       [0, 1.0, 0], SHAFT_D / 2, top - lo, n))
        return out

    @classmethod
    def guesses(cls, follower, target, theta, box_size):
        centre, radius = prim.fit_circle(target, np.array([0.0, 1, 0]))
        ang = prim.angles_about(target, centre, np.array([0.0, 0, 1]), np.array([1.0, 0, 0]))
        rate, _ = prim.linear_rate(theta, ang)
        dist = float(np.hypot(centre[0], centre[2]))
        out = []
        for ratio in prim.simple_ratios(rate):
            bevel, side, spur, module = teeth_for(ratio, dist, float(centre[1]))
            phase = float(np.angle(np.exp(1j * (ang - float(ratio) * theta)).mean()))
            out.append(cls(bevel=bevel, side=side, spur=spur, module=module,
                           heading=float(np.arctan2(centre[2], centre[0])), radius=radius,
                           phase=phase, height=float(centre[1])))
        return out


def teeth_for(rate: Fraction, dist: float, height: float = np.inf):
    """(bevel, side, spur, module) realising turntable turns ``rate`` per axis turn exactly,
    with the output shaft ``dist`` mm from the bevel shaft (no spur chain when dist < 0.5 mm)
    and the gears below a turntable at ``height``; the module is continuous in [1.5, 3] and sets
    the spur centre distance. Prefers equal spur gears and a small bevel pair."""
    q = abs(rate) if rate != 0 else Fraction(1)
    room = height - 2 * FAB.plate - FAB.clearance  # for the bevel pair's top (and spur plate)
    if dist < 0.5:
        bevel = _pair(q)
        m = float(np.clip(room / (bevel[0] / 2 + 1), FAB.min_module, 2.0))
        return bevel, (-1 if rate >= 0 else 1), (), m
    s = np.arange(FAB.min_teeth, MAX_TEETH + 1)
    s0, s1 = (a.ravel() for a in np.meshgrid(s, s, indexing="ij"))
    module = 2 * dist / (s0 + s1)
    num, den = q.numerator * s1, q.denominator * s0  # bevel z1 / z2 = q s1 / s0
    g = np.gcd(num, den)
    num, den = num // g, den // g
    j = np.ceil(FAB.min_teeth / np.minimum(num, den))
    top = module * (j * num / 2 + 1) + FAB.plate
    ok = ((module >= FAB.min_module) & (module <= 3.0) & (j * np.maximum(num, den) <= MAX_TEETH))
    if not ok.any():
        m = float(np.clip(2 * dist / 36, FAB.min_module, 3.0))
        return _pair(q), (1 if rate >= 0 else -1), (18, 18), m
    cost = (np.abs(s0 - s1) + 0.01 * (s0 + s1) + 0.01 * j * (num + den)
            + 1e3 * (top > room))
    i = int(np.argmin(np.where(ok, cost, np.inf)))
    bevel = (int(j[i] * num[i]), int(j[i] * den[i]))
    return bevel, (1 if rate >= 0 else -1), (int(s0[i]), int(s1[i])), float(module[i])


def _pair(q: Fraction) -> tuple[int, int]:
    """Smallest (z1, z2) >= 18 with z1 / z2 = q (q reduced first)."""
    a, b = q.numerator, q.denominator
    k = gcd(a, b)
    a, b = a // k, b // k
    j = -(-FAB.min_teeth // min(a, b))
    return a * j, b * j
