"""Cam followers shared by the three cams: translating (flat or roller), rockers, helical.

A cam subclass supplies its profile: ``_lift(p, psi)``, the height along +y of the element the
follower rides (support function for a flat face, pitch-curve radius for a roller), with psi =
θ + phase (B, N); ``_r_max(p)``; its own margins; and the inversion ``_fit_lift`` used to
initialise fitting. The followers, all driven in the cam plane x = 0 (see docs/mechanisms.md):

- translating_flat / translating_roller: a rod along +y through a guide, handle
  (ox, rod + lift, oz).
- helical: a flat-faced rod that also turns, through a splined bevel pair of ``spin_teeth``
  (exact ratio); handle at ``spin_radius`` from the rod axis, rod + lift high.
- rocker_z: a plate lever hinged about a z-parallel pivot (pivot_x, pivot_y), its underside
  through the pivot, resting on the cam's top (ridged rim) or, for non-convex cams, on a roller
  push rod with a ball tip. Handle on an arm of length ``arm`` at ``arm_angle`` to the lever.
- rocker_x: a lever hinged about an x-parallel pivot (pivot_y, pivot_z) in the cam plane, its
  face through the pivot, tangent to a convex cam or resting on a push rod.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from fractions import Fraction
from functools import cache, cached_property
from typing import ClassVar

import numpy as np

from cadtoy.mechanisms import primitives as prim
from cadtoy.mechanisms import proxies as px
from cadtoy.mechanisms.base import FAB, ParamSpec, Part, undercut_free, wrap

FOLLOWER_PARAMS = {
    "translating_flat": ("rod", "ox", "oz"),
    "translating_roller": ("rod", "ox", "oz", "roller"),
    "rocker_z": ("pivot_x", "pivot_y", "arm", "arm_angle", "oz"),
    "rocker_x": ("pivot_y", "pivot_z", "arm", "arm_angle", "ox"),
    "helical": ("rod", "spin_radius", "spin_phase", "spin_module"),
}
GRID = np.linspace(0.0, 2 * np.pi, 120, endpoint=False)  # cam angles where margins are checked
_GRID_COS, _GRID_SIN = np.cos(-GRID), np.sin(-GRID)
TRANSLATING_PRESSURE = 30.0  # degrees
FORK_CHEEK, FORK_GAP = 2.4, 0.3  # a roller fork's cheeks and their gap to the roller, mm
# shortest printed translating followers (cadtoy/cad/cams.py): a roller's fork above its
# centre (gap + cheek) and one rod width, mm; a flat foot (3) and a rod width
ROLLER_FORK = FORK_GAP + FORK_CHEEK + FAB.bar + 0.1
FLAT_ROD = 3.0 + FAB.bar + 0.5
ROCKER_PRESSURE = 35.0


def _columns(x, y, z, shape) -> np.ndarray:
    """(*shape, 3) points from coordinates broadcast to ``shape`` (B, N)."""
    out = np.empty((*shape, 3))
    out[..., 0], out[..., 1], out[..., 2] = x, y, z
    return out


@cache
def unit_circle(m: int) -> tuple[np.ndarray, np.ndarray]:
    """(cos s, sin s), (m,) each, read-only, at s = 2π k / m for k = 0 .. m - 1."""
    s = np.linspace(0, 2 * np.pi, m, endpoint=False)
    c, sn = np.cos(s), np.sin(s)
    c.flags.writeable = sn.flags.writeable = False
    return c, sn


@cache
def _grid_turns(m: int) -> tuple[np.ndarray, np.ndarray]:
    """cos and sin of -GRID, (120, m) each, read-only: the grid's turns as whole arrays for
    m profile points (numpy multiplies them by a profile row faster than by a column)."""
    c, s = (np.repeat(a[:, None], m, 1) for a in (_GRID_COS, _GRID_SIN))
    c.flags.writeable = s.flags.writeable = False
    return c, s


def lever_elevation(dy, w, ball):
    """Elevation (rad) of a lever whose underside plane contains its pivot and rests on a ball of
    radius ``ball`` centred ``dy`` above the pivot height at horizontal distance ``w`` > 0:
    dy cos λ - w sin λ = -ball."""
    r = np.hypot(w, dy)
    return np.arccos(np.clip(-ball / r, -1.0, 1.0)) - np.arctan2(w, dy)


@cache
def _cam_names(cls: type, follower: str) -> tuple[str, ...]:
    """`Cam.names` of a cam class and follower: its profile, the phase, the follower's."""
    extra = ("roller",) if cls.PUSHROD and follower.startswith("rocker") else ()
    return cls.PROFILE + ("phase",) + FOLLOWER_PARAMS[follower] + extra


@dataclass(frozen=True, kw_only=True)
class Cam(Part):
    """Follower fields shared by every cam (lengths mm, angles rad); the profile is the
    subclass's. Only the fields of the active ``follower`` enter ``vector()``."""

    follower: str = "translating_flat"
    phase: float = 0.0  # cam angle offset: psi = θ + phase
    rod: float = 60.0  # translating / helical: handle height above the follower's contact
    ox: float = 0.0  # handle offset along x (translating, rocker_x)
    oz: float = 0.0  # handle offset along z (translating, rocker_z)
    roller: float = 3.0  # roller radius (roller follower, push rod)
    pivot_x: float = -50.0  # rocker_z pivot
    pivot_y: float = 40.0  # rocker pivot height
    pivot_z: float = 50.0  # rocker_x pivot
    arm: float = 60.0  # rocker: pivot to handle
    arm_angle: float = 0.0  # rocker: handle direction relative to the lever
    spin_radius: float = 20.0  # helical: handle distance from the rod axis
    spin_phase: float = 0.0  # helical: handle angle about the rod at θ = 0
    spin_module: float = 1.5  # helical: module of the bevel pair
    spin_teeth: tuple[int, int] = (40, 40)  # helical: (on the driving axis, on the rod)
    spin_side: int = -1  # helical: driving bevel at x = spin_side * rod-gear pitch radius

    PROFILE: ClassVar[tuple[str, ...]]
    PUSHROD: ClassVar[bool] = False  # rockers ride a push rod (non-convex profile)

    def __post_init__(self):
        super().__post_init__()
        if self.spin_side not in (-1, 1):
            raise ValueError(f"{self.TYPE}.spin_side = {self.spin_side}; use -1 or +1")
        if len(self.spin_teeth) != 2 or min(self.spin_teeth) < 6:
            raise ValueError(f"{self.TYPE}.spin_teeth = {self.spin_teeth}; give two counts >= 6")

    # --- parameters -----------------------------------------------------------------------
    def names(self) -> tuple[str, ...]:
        return _cam_names(type(self), self.follower)

    def _follower_specs(self, box: np.ndarray) -> list[ParamSpec]:
        X, Y, Z = box
        return [
            ParamSpec("phase", -2 * np.pi, 2 * np.pi, "angle"),
            ParamSpec("rod", 0.0, 2.0 * Y),
            ParamSpec("ox", -X / 4, X / 4),
            ParamSpec("oz", -Z / 2, Z / 2),
            ParamSpec("roller", 2.0, 8.0),
            ParamSpec("pivot_x", -X / 4, X / 4),
            ParamSpec("pivot_y", -Y / 2, 1.5 * Y),
            ParamSpec("pivot_z", -Z / 2, Z / 2),
            ParamSpec("arm", 5.0, 1.5 * Y),
            ParamSpec("arm_angle", -2 * np.pi, 2 * np.pi, "angle"),
            ParamSpec("spin_radius", 0.0, min(X, Z) / 3),
            ParamSpec("spin_phase", -2 * np.pi, 2 * np.pi, "angle"),
            ParamSpec("spin_module", FAB.min_module, 3.0),
            ParamSpec("spin_teeth", 0, 0, "choice", choices=SPIN_TEETH),
            ParamSpec("spin_side", -1, 1, "choice", choices=(-1, 1)),
        ]

    # --- profile interface (subclasses) ---------------------------------------------------
    def _lift(self, p, psi):
        raise NotImplementedError

    def _lift_mid(self, p):
        """(B, 1) lift at which a push rod's ball sits level with the lever pivot."""
        raise NotImplementedError

    def _r_max(self, p):
        """(B,) largest radius of the cam solid."""
        raise NotImplementedError

    def _rocker_x_direct(self, p, psi):
        """(B, N) angle of a flat lever through the pivot tangent to the cam (convex cams)."""
        raise NotImplementedError

    def outline(self, m: int) -> np.ndarray:
        """(m, 2) the printed profile sampled at m points, (y, z) in the cam's frame, mm."""
        raise NotImplementedError

    @property
    def profile(self) -> np.ndarray:
        """(M, 2) closed profile polyline (y, z) in the cam's own frame (psi = 0), mm
        (read-only: computed once per part)."""
        return self._profile

    @cached_property
    def _profile(self) -> np.ndarray:
        pts = self.outline()
        pts.flags.writeable = False
        return pts

    # --- kinematics -----------------------------------------------------------------------
    @cached_property
    def spin_ratio(self) -> Fraction:
        """Helical: rod turns per axis turn, exact (sign: about +y)."""
        z1, z2 = self.spin_teeth
        return Fraction(-self.spin_side * z1, z2)

    def period_turns(self) -> int:
        return self.spin_ratio.denominator if self.follower == "helical" else 1

    def _push_top(self, p, psi):
        """(B, N) ball-centre height of the push rod under a lever."""
        return p["pivot_y"] + self._lift(p, psi) - self._lift_mid(p)

    def _rocker_angle(self, p, psi):
        """(B, N) absolute lever rotation: about z (rocker_z, x toward y) or x (rocker_x)."""
        if self.follower == "rocker_z":
            w, sigma = np.abs(p["pivot_x"]), np.where(p["pivot_x"] < 0, 1.0, -1.0)
            if self.PUSHROD:
                lam = lever_elevation(self._push_top(p, psi) - p["pivot_y"], w, FAB.ball)
            else:
                lam = lever_elevation(self._lift(p, psi) - p["pivot_y"], w, 0.0)
            return np.where(sigma > 0, lam, np.pi - lam)
        if not self.PUSHROD:
            return self._rocker_x_direct(p, psi)
        w, sigma = np.abs(p["pivot_z"]), np.where(p["pivot_z"] < 0, 1.0, -1.0)
        lam = lever_elevation(self._push_top(p, psi) - p["pivot_y"], w, FAB.ball)
        return sigma * (np.pi / 2 - lam)

    def _handles(self, p, theta):
        psi = theta + p["phase"]
        f = self.follower
        if f in ("translating_flat", "translating_roller"):
            lift = self._lift(p, psi)
            out = np.empty((*lift.shape, 3))
            out[..., 0], out[..., 2] = p["ox"], p["oz"]
            np.add(p["rod"], lift, out=out[..., 1])
            return out
        if f == "helical":
            y = p["rod"] + self._lift(p, psi)
            chi = float(self.spin_ratio) * theta + p["spin_phase"]
            r = p["spin_radius"]
            return _columns(r * np.sin(chi), y, r * np.cos(chi), y.shape)
        a = self._rocker_angle(p, psi) + p["arm_angle"]
        c, s = p["arm"] * np.cos(a), p["arm"] * np.sin(a)
        if f == "rocker_z":
            return _columns(p["pivot_x"] + c, p["pivot_y"] + s, p["oz"], c.shape)
        return _columns(p["ox"], p["pivot_y"] + c, p["pivot_z"] + s, c.shape)

    def _rotations(self, p, theta):
        f = self.follower
        if f == "helical":
            return px.rot_y(np.broadcast_to(float(self.spin_ratio) * theta, (1, len(theta))))
        if f == "rocker_z":
            return px.rot_z(self._rocker_angle(p, theta + p["phase"]))
        if f == "rocker_x":
            return px.rot_x(self._rocker_angle(p, theta + p["phase"]))
        return None

    def shifted(self, dy, dz):
        """A translating follower's handle (ox, rod + lift, oz): ``rod`` and ``oz`` take the
        move."""
        if self.follower not in ("translating_flat", "translating_roller"):
            return None
        return replace(self, rod=self.rod + dy, oz=self.oz + dz)

    # --- feasibility ----------------------------------------------------------------------
    FOLLOWER_MESSAGES: ClassVar[dict[str, str]] = {
        "lever_slope": "the lever tilts {m:.1f}° more than the 35° allowed from level (its "
        "contact force leans too far from the push direction): move the pivot level with the "
        "contact or farther out",
        "pivot_clear_x": "pivot_x = {p.pivot_x:.1f} mm is {m:.1f} mm too close to the cam plate: "
        "move the pivot farther along x",
        "pivot_clear_yz": "the rocker pivot is {m:.1f} mm inside the cam's swept circle: move "
        "(pivot_y, pivot_z) farther from the axis",
        "lever_clear": "the lever comes {m:.1f} mm too close to the cam: raise pivot_y",
        "spin_teeth": "spin_teeth = {p.spin_teeth} would be undercut: use >= 18 teeth",
        "spin_clear": "the rod's bevel gear (pitch radius {p.spin_radii[0]:.1f} mm above the "
        "axis) is {m:.1f} mm too low over the cam: raise spin_module or spin_teeth[0]",
        "rod_length": "the rod ({p.rod:.1f} mm from the contact to the handle) is {m:.1f} mm "
        "shorter than a printed follower (a roller's fork or a flat foot, then some rod): "
        "lower the axis or raise the handle",
    }

    def _follower_margins(self, p) -> dict[str, np.ndarray]:
        f, out = self.follower, {}
        if f == "translating_roller":  # the fork round the roller, then the rod (cadtoy/cad)
            out["rod_length"] = (p["rod"] - p["roller"] - ROLLER_FORK)[:, 0]
        elif f in ("translating_flat", "helical"):
            out["rod_length"] = p["rod"][:, 0] - FLAT_ROD
        if f.startswith("rocker"):
            lam = self._lever_slope(p, GRID + p["phase"])
            out["lever_slope"] = ROCKER_PRESSURE - np.degrees(np.abs(lam).max(1))
            if f == "rocker_z":
                out["pivot_clear_x"] = np.abs(p["pivot_x"][:, 0]) - (
                    FAB.plate / 2 + FAB.hub + FAB.clearance)
            else:
                out["pivot_clear_yz"] = np.hypot(p["pivot_y"], p["pivot_z"])[:, 0] - (
                    self._r_max(p) + FAB.hub + FAB.clearance)
            if self.PUSHROD:
                low = self._push_top(p, GRID + p["phase"]).min(1)
                out["lever_clear"] = low - FAB.ball - FAB.clearance - self._r_max(p)
        if f == "helical":
            z1, z2 = self.spin_teeth
            ok = undercut_free(z1) and undercut_free(z2)
            out["spin_teeth"] = np.full(len(p["phase"]), 0.0 if ok else -1.0)
            m = p["spin_module"][:, 0]
            out["spin_clear"] = m * z1 / 2 - 2.5 * m - FAB.clearance - self._r_max(p)
        return out

    def _lever_slope(self, p, psi):
        """(B, N) lever angle from level (rad): rockers' pressure-angle measure."""
        a = self._rocker_angle(p, psi)
        if self.follower == "rocker_z":
            return np.arctan2(np.sin(a), np.abs(np.cos(a)))
        return np.arctan2(np.cos(a), np.abs(np.sin(a)))

    # --- derived values -------------------------------------------------------------------
    @property
    def spin_radii(self) -> tuple[float, float]:
        """Helical: pitch radii (on the driving axis, on the rod), mm."""
        return tuple(self.spin_module * z / 2 for z in self.spin_teeth)

    @property
    def push_rod_length(self) -> float | None:
        """Roller centre to ball centre of a rocker's push rod, mm (None without one)."""
        if not (self.PUSHROD and self.follower.startswith("rocker")):
            return None
        return float(self.pivot_y - self._lift_mid(self.batch())[0, 0])

    def contact(self, theta) -> np.ndarray:
        """(N, 3) where the cam touches its follower (a push rod's roller for push-rod rockers),
        local frame, from the printed profile sampled every 0.1°: the highest point along a flat
        face's normal, or the profile point nearest the roller centre."""
        theta = np.asarray(theta, float)
        psi = theta + self.phase
        pts = self.outline(3600)
        c, s = np.cos(psi)[:, None], np.sin(psi)[:, None]
        y, z = pts[:, 0] * c - pts[:, 1] * s, pts[:, 0] * s + pts[:, 1] * c
        if self.follower == "translating_roller" or self.PUSHROD:
            score = -(y - self._lift(self.batch(), psi[None])[0][:, None]) ** 2 - z * z
        elif self.follower == "rocker_x":
            a = self._rocker_angle(self.batch(), psi[None])[0]
            up = np.column_stack([-np.sin(a), np.cos(a)])
            up *= np.where(up[:, :1] >= 0, 1.0, -1.0)
            score = y * up[:, :1] + z * up[:, 1:]
        else:
            score = y
        i = score.argmax(1)
        rows = np.arange(len(theta))
        return np.column_stack([np.zeros(len(theta)), y[rows, i], z[rows, i]])

    @property
    def lift_range(self) -> tuple[float, float]:
        """(min, max) of the follower's contact height over a turn, mm."""
        lift = self._lift(self.batch(), GRID[None])[0]
        return float(lift.min()), float(lift.max())

    @property
    def face_halfwidth(self) -> float:
        """Flat face: half width the face needs to hold the contact point over a turn, mm."""
        return self._face_halfwidth

    @cached_property
    def _face_halfwidth(self) -> float:
        y, z = self.profile.T.copy()
        c, s = _grid_turns(len(y))
        height = c * y
        height -= s * z
        i = height.argmax(1)
        return float(np.abs(_GRID_SIN * y[i] + _GRID_COS * z[i]).max())

    @property
    def foot_radius(self) -> float:
        """Flat face: radius of the round foot the CAD builds (``cadtoy/cad/cams.py``): the
        face's half width plus 2 mm, at least the cam's thickness plus 8 mm across, mm."""
        return max(self.face_halfwidth + 2.0, FAB.plate / 2 + 4.0, FAB.bar / 2 + 3.0)

    # --- envelope -------------------------------------------------------------------------
    def x_span(self) -> tuple[float, float] | None:
        """``Part.x_span`` of a translating flat or roller follower's proxies (below): the cam,
        the face or the roller and its fork, the rod, all centred on x = 0, and the arm out to
        the handle's (ox, oz) when there is one; None for the other followers."""
        f = self.follower
        if f == "translating_flat":
            half = max(FAB.plate / 2, self.foot_radius, FAB.bar / 2)
        elif f == "translating_roller":
            half = max(FAB.plate / 2 + FORK_GAP + FORK_CHEEK, FAB.bar / 2)
        else:
            return None
        lo, hi = -half, half
        ox, oz = float(self.ox), float(self.oz)
        if max(abs(ox), abs(oz)) > FAB.bar:  # the arm: a bar from x = z = 0 to (ox, oz)
            length = math.sqrt(ox * ox + oz * oz)
            arm = abs(ox) / length * (length + FAB.bar) / 2 + abs(oz) / length * FAB.bar / 2
            lo, hi = min(lo, ox / 2 - arm), max(hi, ox / 2 + arm)
        return lo, hi

    def proxies(self, theta) -> list[px.Proxy]:
        theta = np.asarray(theta, float)
        n, p = len(theta), self.batch()
        psi = theta + self.phase
        out = [px.prism_x("cam", self.profile, FAB.plate, psi)]
        f = self.follower
        if f in ("translating_flat", "translating_roller", "helical"):
            # (n, 3) each, on the rod's axis: the contact, the rod's top, the fork's or foot's
            # centre; then the handle
            foot, top, mid, end = np.zeros((4, n, 3))
            lift = foot[:, 1]
            lift[:] = self._lift(p, psi[None])[0]
            np.add(lift, self.rod, out=top[:, 1])
            if f == "translating_roller":
                out.append(px.moving_cylinder("roller", foot, [1, 0, 0], self.roller, FAB.plate))
                # the fork: cheeks beside the roller from below its pin (the largest pin's
                # hole, 3.2 mm, plus 0.2) to above the roller
                lo, hi = -1.8 - FORK_CHEEK, self.roller + FORK_GAP + FORK_CHEEK
                size = (FAB.plate + 2 * (FORK_GAP + FORK_CHEEK), hi - lo, FAB.bar)
                np.add(lift, (lo + hi) / 2, out=mid[:, 1])
                out.append(px.Proxy("fork", "box", size, px.rot_x(np.zeros(n)), mid))
            else:  # the round foot
                np.add(lift, 1.5, out=mid[:, 1])
                out.append(px.moving_cylinder("face", mid, [0, 1, 0], self.foot_radius, 3.0))
            out.append(px.segment_box("rod", foot, top, [1, 0, 0], FAB.bar, FAB.bar))
            # the handle: the rod's top moved out by (ox, oz), or on the helical's spin radius
            if f == "helical":
                end = self._handles(p, theta)[0]
            else:
                end[:, 0], end[:, 1], end[:, 2] = self.ox, top[:, 1], self.oz
            if np.abs(end - top).max() > FAB.bar:  # the arm, as the CAD pads it
                out.append(px.segment_box("link", top, end, [0, 1, 0], FAB.bar, FAB.bar,
                                          FAB.bar / 2))
            if f == "helical":
                out.extend(self._spin_proxies(n))
            return out
        a = self._rocker_angle(p, psi[None])[0]
        end = self._handles(p, theta)[0]
        if f == "rocker_z":
            piv = np.tile([self.pivot_x, self.pivot_y, 0.0], (n, 1))
            reach = abs(self.pivot_x) / np.abs(np.cos(a)).min() + FAB.bar
            tip = piv + reach * np.column_stack([np.cos(a), np.sin(a), np.zeros(n)])
            out.append(px.segment_box("lever", piv, tip, [0, 0, 1], FAB.bar,
                                      2 * self.face_halfwidth + FAB.bar))
            out.append(px.segment_box("arm", piv + [0, 0, self.oz], end, [0, 0, 1], FAB.bar,
                                      FAB.bar))
        else:
            piv = np.tile([0.0, self.pivot_y, self.pivot_z], (n, 1))
            reach = np.hypot(self.pivot_y, self.pivot_z) + FAB.bar
            tip = piv + reach * np.column_stack([np.zeros(n), np.cos(a), np.sin(a)])
            out.append(px.segment_box("lever", piv, tip, [1, 0, 0], FAB.bar, FAB.plate))
            out.append(px.segment_box("arm", piv + [self.ox, 0, 0], end, [1, 0, 0], FAB.bar,
                                      FAB.bar))
        if self.PUSHROD:
            lift = self._lift(p, psi[None])[0]
            foot = np.column_stack([np.zeros(n), lift, np.zeros(n)])
            ball = np.column_stack([np.zeros(n), self._push_top(p, psi[None])[0], np.zeros(n)])
            out.append(px.segment_box("push_rod", foot, ball, [1, 0, 0], FAB.bar, FAB.bar))
        return out

    def _spin_proxies(self, n: int) -> list[px.Proxy]:
        r1, r2 = self.spin_radii
        m = self.spin_module
        x1 = self.spin_side * r2
        return [px.cylinder("bevel_axis", [x1, 0, 0], [1, 0, 0], r1 + m, 4 * m, n),
                px.cylinder("bevel_rod", [0, r1, 0], [0, 1, 0], r2 + m, 4 * m, n)]

    # --- fitting --------------------------------------------------------------------------
    def _fit_lift(self, theta, values, mode: str) -> list[dict]:
        """Profile parameters (and "phase", and "offset" when ``mode`` is "offset") making
        ``values`` (N,) at ``theta`` equal the lift (+ offset); ``mode`` "centred" fits
        lift - lift_mid. Best first."""
        raise NotImplementedError

    def _lift_or_default(self, theta, values, mode: str) -> list[dict]:
        """``_fit_lift``, or when the inversion fails this cam's default profile with the
        offset that best matches (so the follower's own values are still fitted)."""
        found = self._fit_lift(theta, values, mode)
        if found or mode != "offset":
            return found or [{}]
        lift = self._lift(self.batch(), (theta + self.phase)[None])[0]
        return [{"offset": float(np.mean(values - lift))}]

    def _fit_tangent(self, theta, lever, pivot) -> list[dict]:
        """Profile parameters whose tangent from ``pivot`` (y, z) has angle ``lever`` (N,)."""
        raise NotImplementedError

    @classmethod
    def guesses(cls, follower, target, theta, box_size):
        box = np.asarray(box_size, float)
        proto = cls(follower=follower)
        out = []
        x, y, z = target.T
        if follower in ("translating_flat", "translating_roller"):
            for prof in proto._lift_or_default(theta, y, "offset"):
                off = prof.pop("offset")
                out.append(proto._build(prof, box, rod=off, ox=x.mean(), oz=z.mean()))
        elif follower == "helical":
            out = proto._guess_helical(target, theta, box)
        elif follower == "rocker_z":
            out = proto._guess_rocker(target, theta, box, np.array([0.0, 0, 1]))
        else:
            out = proto._guess_rocker(target, theta, box, np.array([1.0, 0, 0]))
        return out

    def _build(self, prof: dict, box: np.ndarray, **follower) -> Cam:
        """A part from fitted profile and follower values, free values settled."""
        values = {k: v for k, v in {**prof, **follower}.items() if k not in ("rms", "lsq")}
        values["phase"] = float(wrap(values.get("phase", 0.0)))
        part = type(self)(follower=self.follower, **{k: (float(v) if k in self.names() else v)
                                                     for k, v in values.items()})
        return part.settle(box)

    def _free_grid(self, box, keep):
        """A roller riding the pitch curve and the helical bevel's module leave the motion
        unchanged."""
        names, specs = self.names(), {s.name: s for s in self._specs(box)}
        return self._grid({n: np.linspace(specs[n].lo, specs[n].hi, 7)
                           for n in ("roller", "spin_module") if n in names and n not in keep})

    def _guess_helical(self, target, theta, box) -> list[Cam]:
        centre, radius = prim.fit_circle(target, np.array([0.0, 1, 0]))
        ang = prim.angles_about(target, centre, np.array([0.0, 0, 1]), np.array([1.0, 0, 0]))
        rate, _ = prim.linear_rate(theta, ang)
        out = []
        for prof in self._lift_or_default(theta, target[:, 1], "offset"):
            rod = prof.pop("offset")
            part = self._build(prof, box, rod=rod)
            need = part._r_max(part.batch())[0] + FAB.clearance + 0.5  # over the cam, mm
            for ratio in prim.simple_ratios(rate):
                teeth, side = spin_teeth_for(ratio, int(np.ceil(2 * need / 3.0 + 5)))
                m = float(np.clip(2 * need / (teeth[0] - 5), FAB.min_module, 3.0))
                phase = float(np.angle(np.exp(1j * (ang - float(ratio) * theta)).mean()))
                out.append(self._build(prof, box, rod=rod, spin_radius=radius, spin_phase=phase,
                                       spin_teeth=teeth, spin_side=side, spin_module=m))
        return out

    def _guess_rocker(self, target, theta, box, normal) -> list[Cam]:
        centre, arm = prim.fit_circle(target, normal)
        if self.follower == "rocker_z":
            lateral, u, v = centre[0], np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
            piv = {"pivot_x": centre[0], "pivot_y": centre[1], "oz": centre[2]}
        else:
            lateral, u, v = centre[2], np.array([0, 1.0, 0]), np.array([0, 0, 1.0])
            piv = {"pivot_y": centre[1], "pivot_z": centre[2], "ox": centre[0]}
        ang = prim.angles_about(target, centre, u, v)
        out = []
        if not self.PUSHROD and self.follower == "rocker_x":
            for prof, gamma in self._gamma_search(
                    lambda g: self._fit_tangent(theta, ang - g, centre[1:])):
                out.append(self._build(prof, box, arm=arm, arm_angle=gamma, **piv))
            return out
        # the lever's elevation is s (ang - gamma) + c (see _rocker_angle)
        w, sigma = abs(lateral), (1.0 if lateral < 0 else -1.0)
        if self.follower == "rocker_z":
            s, c = (1.0, 0.0) if sigma > 0 else (-1.0, np.pi)
        else:
            s, c = -sigma, np.pi / 2
        if self.PUSHROD:  # a push rod's height is centred on the pivot: solve for gamma
            mid = float(ang.mean())
            lam = _mean_zero_elevation(w, s * (ang - mid))
            heights = _push_height(w, lam + s * (ang - mid))
            for prof in self._lift_or_default(theta, heights, "centred"):
                out.append(self._build(prof, box, arm=arm, arm_angle=mid - s * (lam - c), **piv))
            return out
        for prof, gamma in self._gamma_search(lambda g: self._fit_lift(
                theta, centre[1] + w * np.tan(s * (ang - g) + c), "none")):
            out.append(self._build(prof, box, arm=arm, arm_angle=gamma, **piv))
        return out

    def _gamma_search(self, fit) -> list[tuple[dict, float]]:
        """The handle's angle on the lever: ``fit(gamma)`` -> candidates with "lsq" or "rms"."""
        def score(g):
            cands = fit(g)
            return cands[0].get("lsq", cands[0]["rms"]) if cands else np.inf

        return [(prof, g) for g in prim.search_angle(score) for prof in fit(g)]


SPIN_TEETH = tuple((a, b) for a in range(18, 61, 6) for b in range(18, 61, 6))


def spin_teeth_for(ratio: Fraction, min_drive: int = 18) -> tuple[tuple[int, int], int]:
    """Teeth (z1, z2) >= 18, z1 >= ``min_drive``, and side giving the rod ``ratio`` turns per
    axis turn exactly (ratio = -side * z1 / z2)."""
    side = -1 if ratio >= 0 else 1
    fr = abs(Fraction(ratio)) or Fraction(1)
    j = int(np.ceil(max(FAB.min_teeth / fr.numerator, FAB.min_teeth / fr.denominator,
                        min_drive / fr.numerator)))
    return (fr.numerator * j, fr.denominator * j), side


def _push_height(w, lam):
    """Ball height above the pivot for a lever at elevation ``lam`` (inverse of
    ``lever_elevation``)."""
    return (w * np.sin(lam) - FAB.ball) / np.cos(lam)


def _mean_zero_elevation(w: float, swing: np.ndarray) -> float:
    """The mean elevation lam0 at which the push rod's heights for lam0 + swing (N,) average
    to zero (a push rod's lift is centred on its mean), by bisection."""
    lo = -np.pi / 2 + np.abs(swing).max() + 1e-6
    hi = -lo
    for _ in range(60):
        m = (lo + hi) / 2
        if np.mean(_push_height(w, m + swing)) > 0:
            hi = m
        else:
            lo = m
    return (lo + hi) / 2
