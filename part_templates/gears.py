"""Involute spur and bevel gears built by py-gearworks (no hand-written involutes), with an
axle bore (and hub), and their meshing placement.

Frames: a gear turns about +Z at the origin; a spur gear's mid-plane is z = 0; a bevel gear's
pitch circle lies in z = 0 with its cone apex on +Z and its hub on -Z. Finished gears are
cached (``functools.lru_cache`` keyed by every parameter), since a bevel gear takes seconds.

Backlash is cut into the teeth: each gear is thinned by its share of the pair's normal backlash
(along the line of action), so a spur pair meshes at the plain centre distance m (z1 + z2) / 2
with that backlash; ``centre_allowance`` moves the gears apart on top of it (each 0.1 mm adds
about 0.07 mm of backlash).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import py_gearworks as pgw
from build123d import Align, BasePartObject, Cylinder, Location, Part, Plane, Pos

from part_templates._geometry import (
    bore_diameter,
    check_axle,
    check_wall,
    mount_on_axle,
    require,
    require_positive,
)
from part_templates.printer import DEFAULT_PRINTER, Printer, PrinterLike, printer_key

PRESSURE_ANGLE = 20.0  # degrees
_SIN2 = float(np.sin(np.radians(PRESSURE_ANGLE)) ** 2)


def undercut_limit(teeth: int) -> float:
    """Smallest profile shift (x module, may be negative) free of undercut: 1 - z sin^2(a)/2."""
    return 1.0 - teeth * _SIN2 / 2


def balanced_shifts(teeth1: int, teeth2: int) -> tuple[float, float]:
    """Profile shifts for a pair: a gear below 18 teeth gets ``undercut_limit``; when the
    other gear can take the opposite shift without undercut it does, so that the centre
    distance stays m (z1 + z2) / 2."""
    x1, x2 = max(0.0, undercut_limit(teeth1)), max(0.0, undercut_limit(teeth2))
    if x1 > 0 and x2 == 0 and undercut_limit(teeth2) <= -x1:
        x2 = -x1
    elif x2 > 0 and x1 == 0 and undercut_limit(teeth1) <= -x2:
        x1 = -x2
    return x1, x2


def _check_gear(owner: str, teeth: int, module: float, backlash: float) -> None:
    require(int(teeth) == teeth and teeth >= 6,
            f"{owner}: teeth={teeth!r}; pass a whole number >= 6 (18 or more without shift)")
    require(module >= 1.5, f"{owner}: module={module!r} prints poorly; pass module >= 1.5 mm")
    require(0 <= backlash < 0.1 * module,
            f"{owner}: backlash={backlash!r}; pass this gear's share of the pair's backlash in "
            f"[0, {0.1 * module:g}) mm (0.1 per gear for the usual 0.2 mm per pair)")


def _spur_gearworks(teeth, module, thickness, shift, backlash):
    return pgw.SpurGear(number_of_teeth=int(teeth), module=module, height=thickness,
                        profile_shift=shift, backlash=backlash / module,
                        pressure_angle=np.radians(PRESSURE_ANGLE), z_anchor=0.5)


def _bevel_gearworks(teeth, mate_teeth, module, face_width, backlash):
    cone = 2 * np.arctan2(teeth, mate_teeth)
    return pgw.BevelGear(number_of_teeth=int(teeth), cone_angle=cone, module=module,
                         height=face_width, backlash=backlash / module,
                         pressure_angle=np.radians(PRESSURE_ANGLE))


@lru_cache(maxsize=64)
def _spur_part(teeth, module, thickness, shift, backlash, axle_diameter, axle_flat, set_screw,
               pkey) -> Part:
    blank = _spur_gearworks(teeth, module, thickness, shift, backlash).build_part()
    return mount_on_axle(blank, thickness, axle_diameter, axle_flat, set_screw, Printer(*pkey))


@lru_cache(maxsize=32)
def _bevel_part(teeth, mate_teeth, module, face_width, hub_length, backlash, axle_diameter,
                axle_flat, pkey) -> Part:
    printer = Printer(*pkey)
    body = _bevel_gearworks(teeth, mate_teeth, module, face_width, backlash).build_part()
    if hub_length > 0:
        hub_r = bore_diameter(axle_diameter, printer) / 2 + 2 * printer.min_wall
        body = body + Pos(0, 0, body.bounding_box().min.Z - hub_length) * Cylinder(
            hub_r, hub_length + 0.5, align=(Align.CENTER, Align.CENTER, Align.MIN))
    box = body.bounding_box()
    reach = max(abs(box.min.Z), abs(box.max.Z))
    return mount_on_axle(body, 2 * reach, axle_diameter, axle_flat, 0.0, printer)


def _placement(gear) -> Location:
    """The build123d location of a py-gearworks gear after ``mesh_to`` (centre, orientation,
    turned angle)."""
    tr = gear.gearcore.transform
    c, s = np.cos(tr.angle), np.sin(tr.angle)
    m = np.asarray(tr.orientation) @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    return Location(Plane(origin=tuple(map(float, tr.center)), x_dir=tuple(map(float, m[:, 0])),
                          z_dir=tuple(map(float, m[:, 2]))))


class SpurGear(BasePartObject):
    """An involute spur gear (20 deg pressure angle) on an axle.

    Args:
        teeth: number of teeth (>= 18, or fewer with a profile shift).
        module: module m, mm (>= 1.5).
        thickness: face width along the axle (mid-plane z = 0), mm.
        profile_shift: x (x module); default ``max(0, undercut_limit(teeth))``.
        backlash: this gear's share of the pair's normal backlash, mm (0.1 per gear).
        axle_diameter, axle_flat, set_screw: the axle mount, as ``ProfileCam``.
        printer: printer profile.

    Attributes:
        teeth, module, profile_shift, backlash; ``pitch_radius``: m z / 2, ``tip_radius``,
        ``root_radius``, mm; ``bore_diameter``; ``wall``: root circle to bore, mm.
    """

    def __init__(self, teeth: int = 18, module: float = 2.0, thickness: float = 6.0,
                 profile_shift: float | None = None, backlash: float = 0.1,
                 axle_diameter: float = 6.0, axle_flat: float = 0.5, set_screw: float = 0.0,
                 printer: PrinterLike = DEFAULT_PRINTER):
        shift = max(0.0, undercut_limit(teeth)) if profile_shift is None else profile_shift
        _check_gear("SpurGear", teeth, module, backlash)
        require(shift >= undercut_limit(teeth) - 1e-9,
                f"SpurGear: {teeth} teeth with profile_shift={shift:.3f} are undercut; pass "
                f"profile_shift >= {undercut_limit(teeth):.3f} or more teeth")
        require_positive("SpurGear", thickness=thickness)
        check_axle("SpurGear", axle_diameter, axle_flat)
        self.teeth, self.module = int(teeth), float(module)
        self.profile_shift, self.backlash = float(shift), float(backlash)
        self.thickness = float(thickness)
        self.pitch_radius = module * teeth / 2
        self.tip_radius = self.pitch_radius + module * (1 + shift)
        self.root_radius = self.pitch_radius - module * (1.2 - shift)
        self.bore_diameter = bore_diameter(axle_diameter, printer)
        self.wall = self.root_radius - self.bore_diameter / 2
        check_wall("SpurGear", "between the root circle and the bore", self.wall, printer,
                   "pass more teeth, a larger module or a thinner axle")
        part = _spur_part(self.teeth, self.module, self.thickness, self.profile_shift,
                          self.backlash, axle_diameter, axle_flat, set_screw,
                          printer_key(printer))
        super().__init__(copy.copy(part))

    def gearworks(self):
        """A fresh py-gearworks ``SpurGear`` with this gear's tooth parameters (for meshing)."""
        return _spur_gearworks(self.teeth, self.module, self.thickness, self.profile_shift,
                               self.backlash)


class BevelGear(BasePartObject):
    """An involute (spherical, octoidal) bevel gear for a 90 deg shaft angle, with a hub.

    Args:
        teeth: number of teeth.
        mate_teeth: teeth of the gear it meshes with (sets the pitch cone).
        module: module at the heel (the pitch circle in z = 0), mm (>= 1.5).
        face_width: tooth length along the cone, mm.
        hub_length: length of a hub behind the gear (on -Z), mm; 0 for none, so that the gear
            prints on its flat back face (with a hub it needs support).
        backlash: this gear's share of the pair's normal backlash, mm.
        axle_diameter, axle_flat: the axle mount, as ``ProfileCam``.
        printer: printer profile.

    Attributes:
        teeth, mate_teeth, module; ``cone_angle``: pitch cone half-angle, degrees;
        ``pitch_radius``, mm; ``apex``: (x, y, z) of the cone apex, mm; ``bore_diameter``;
        ``wall``: thinnest designed wall (bore to the tooth root at the toe), mm.
    """

    def __init__(self, teeth: int = 18, mate_teeth: int = 18, module: float = 2.0,
                 face_width: float = 6.0, hub_length: float = 0.0, backlash: float = 0.1,
                 axle_diameter: float = 6.0, axle_flat: float = 0.5,
                 printer: PrinterLike = DEFAULT_PRINTER):
        _check_gear("BevelGear", teeth, module, backlash)
        _check_gear("BevelGear", mate_teeth, module, backlash)
        require_positive("BevelGear", face_width=face_width)
        require(hub_length >= 0, f"BevelGear: hub_length={hub_length!r}; pass >= 0 mm")
        check_axle("BevelGear", axle_diameter, axle_flat)
        self.teeth, self.mate_teeth, self.module = int(teeth), int(mate_teeth), float(module)
        self.backlash = float(backlash)
        self.face_width = float(face_width)
        gamma = np.arctan2(teeth, mate_teeth)
        virtual = teeth / np.cos(gamma)  # teeth of the equivalent spur gear (Tredgold)
        require(undercut_limit(virtual) <= 1e-9,
                f"BevelGear: {teeth} teeth against {mate_teeth} are undercut (virtual "
                f"{virtual:.1f} teeth); pass more teeth (a virtual 17.1 or more)")
        self.cone_angle = float(np.degrees(gamma))
        self.pitch_radius = module * teeth / 2
        self.apex = (0.0, 0.0, float(self.pitch_radius / np.tan(gamma)))
        require(face_width <= self.pitch_radius / np.sin(gamma) / 3,
                f"BevelGear: face_width={face_width!r} exceeds a third of the cone distance; "
                f"pass face_width <= {self.pitch_radius / np.sin(gamma) / 3:.2f} mm")
        self.bore_diameter = bore_diameter(axle_diameter, printer)
        toe = 1 - face_width * np.sin(gamma) / self.pitch_radius  # toe / heel scale
        self.wall = float(toe * (self.pitch_radius - 1.2 * module) - self.bore_diameter / 2)
        check_wall("BevelGear", "between the toe's root circle and the bore", self.wall, printer,
                   "pass more teeth, a narrower face_width or a thinner axle")
        part = _bevel_part(self.teeth, self.mate_teeth, self.module, self.face_width,
                           float(hub_length), self.backlash, axle_diameter, axle_flat,
                           printer_key(printer))
        super().__init__(copy.copy(part))

    def gearworks(self):
        """A fresh py-gearworks ``BevelGear`` with this gear's tooth parameters."""
        return _bevel_gearworks(self.teeth, self.mate_teeth, self.module, self.face_width,
                                self.backlash)


@dataclass(frozen=True, eq=False)
class GearPair:
    """Two meshed gears: ``gear1`` at the origin in its own frame, ``gear2`` placed on it.

    Attributes:
        gear1, gear2: the gears (``gear2`` moved by ``placement``).
        placement: gear2's frame in gear1's frame.
        centre_distance: distance between the gear centres (spur: axle distance), mm.
        ratio: teeth2 / teeth1 (gear2 turns 1 / ratio per turn of gear1, the other way).
    """

    gear1: Part
    gear2: Part
    placement: Location
    centre_distance: float
    ratio: float


def spur_pair(teeth1: int = 18, teeth2: int = 25, module: float = 2.0, thickness: float = 6.0,
              backlash: float = 0.2, centre_allowance: float = 0.0,
              axle_diameter: float = 6.0, axle_flat: float = 0.5, set_screw: float = 0.0,
              printer: PrinterLike = DEFAULT_PRINTER) -> GearPair:
    """Two spur gears meshed along +X, with ``balanced_shifts`` and ``backlash`` mm (normal, per
    pair) split between them; ``centre_allowance`` mm is added to the centre distance."""
    shifts = balanced_shifts(teeth1, teeth2)
    gears = [SpurGear(z, module, thickness, x, backlash / 2, axle_diameter, axle_flat,
                      set_screw, printer) for z, x in zip((teeth1, teeth2), shifts, strict=True)]
    g1, g2 = gears[0].gearworks(), gears[1].gearworks()
    g2.mesh_to(g1, target_dir=pgw.RIGHT)
    g2.gearcore.transform.center = g2.gearcore.transform.center + np.array(
        [centre_allowance, 0.0, 0.0])
    placement = _placement(g2)
    return GearPair(gears[0], placement * gears[1], placement,
                    float(np.linalg.norm(g2.gearcore.transform.center)), teeth2 / teeth1)


def bevel_pair(teeth1: int = 18, teeth2: int = 18, module: float = 2.0,
               face_width: float = 6.0, hub_length: float = 0.0, backlash: float = 0.2,
               axle_diameter: float = 6.0, axle_flat: float = 0.5,
               printer: PrinterLike = DEFAULT_PRINTER) -> GearPair:
    """Two bevel gears at 90 deg: gear1 about +Z, gear2 meshed on its +X side (its axis along
    -X, pointing at the common apex)."""
    gears = [BevelGear(z, mate, module, face_width, hub_length, backlash / 2, axle_diameter,
                       axle_flat, printer) for z, mate in ((teeth1, teeth2), (teeth2, teeth1))]
    g1, g2 = gears[0].gearworks(), gears[1].gearworks()
    g2.mesh_to(g1, target_dir=pgw.RIGHT)
    placement = _placement(g2)
    return GearPair(gears[0], placement * gears[1], placement,
                    float(np.linalg.norm(g2.gearcore.transform.center)), teeth2 / teeth1)
