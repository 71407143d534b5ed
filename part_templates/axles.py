"""Axles (round shafts with an optional D-flat), collars that hold parts in place along them,
couplings that join two axle lengths, and the crank handle that turns the main axle from
outside the box.

Frames: an axle runs along +Z from z = 0 to ``length``; a collar, a coupling and the handle's
hub turn about +Z with their mid-plane at z = 0.
"""

from __future__ import annotations

from build123d import Align, BasePartObject, Circle, Cylinder, Pos, Rectangle, Rot, extrude

from part_templates._geometry import (
    bar,
    bore_diameter,
    check_axle,
    check_wall,
    mount_on_axle,
    require,
    require_positive,
)
from part_templates.printer import DEFAULT_PRINTER, PrinterLike


class Axle(BasePartObject):
    """A round shaft along +Z with an optional D-flat along its whole length (flat facing +Y).

    The flat keys cams, gears and pulleys (their bores carry the matching flat) and lets the
    axle print lying on it. An axle longer than the bed prints diagonally, or in lengths
    joined by an ``AxleCoupling`` (or use a bought rod of the same diameter).

    Args:
        diameter: shaft diameter, mm.
        length: shaft length, mm.
        flat: D-flat depth, mm (0 for a round shaft).
        printer: printer profile (checked for min_wall across the flat).

    Attributes:
        diameter, length, flat; ``wall``: thickness across the flat, mm.
    """

    def __init__(self, diameter: float = 6.0, length: float = 100.0, flat: float = 0.5,
                 printer: PrinterLike = DEFAULT_PRINTER):
        require_positive("Axle", length=length)
        check_axle("Axle", diameter, flat)
        self.diameter, self.length, self.flat = diameter, length, flat
        self.wall = diameter - flat
        sketch = Circle(diameter / 2)
        if flat > 0:
            sketch = sketch - Pos(0, diameter - flat) * Rectangle(2 * diameter, diameter)
        super().__init__(extrude(sketch, amount=length))


class Collar(BasePartObject):
    """A ring that slips over an axle and locks with a radial set screw (tap hole facing +Y).

    Args:
        axle_diameter: diameter of the axle, mm.
        width: axial width, mm.
        outer_diameter: outer diameter, mm (default: bore + 2 * max(2 * min_wall, 1.5 *
            set_screw)).
        set_screw: tap-hole diameter, mm (2.5 for M3).
        printer: printer profile.

    Attributes:
        bore_diameter: axle_diameter + hole_clearance, mm; ``outer_diameter``; ``wall``.
    """

    def __init__(self, axle_diameter: float = 6.0, width: float = 6.0,
                 outer_diameter: float | None = None, set_screw: float = 2.5,
                 printer: PrinterLike = DEFAULT_PRINTER):
        require_positive("Collar", axle_diameter=axle_diameter, width=width,
                         set_screw=set_screw)
        self.bore_diameter = bore_diameter(axle_diameter, printer)
        if outer_diameter is None:
            outer_diameter = self.bore_diameter + 2 * max(2 * printer.min_wall, 1.5 * set_screw)
        self.outer_diameter = outer_diameter
        self.wall = (outer_diameter - self.bore_diameter) / 2
        check_wall("Collar", "around the bore", self.wall, printer, "pass a larger "
                   "outer_diameter")
        require(width >= set_screw + 2 * printer.min_wall,
                f"Collar: width={width!r} cannot hold a Ø{set_screw} set screw; pass width >= "
                f"{set_screw + 2 * printer.min_wall:.2f} mm")
        ring = Cylinder(outer_diameter / 2, width) - Cylinder(self.bore_diameter / 2, width + 2)
        screw = Pos(0, outer_diameter / 4, 0) * Rot(90, 0, 0) * Cylinder(
            set_screw / 2, outer_diameter / 2 + 1)
        super().__init__(ring - screw)


class AxleCoupling(BasePartObject):
    """A sleeve joining two lengths of a D-flat axle end to end: its D-bore keys both, so they
    turn as one; it prints standing on an end.

    Args:
        axle_diameter, axle_flat: the axle (D-flat facing +Y), mm.
        length: sleeve length (half on each axle end), mm.
        outer_diameter: mm (default: bore + 4 min_wall).
        printer: printer profile.

    Attributes:
        bore_diameter, outer_diameter, length; ``wall``: around the bore, mm.
    """

    def __init__(self, axle_diameter: float = 6.0, axle_flat: float = 0.5,
                 length: float = 20.0, outer_diameter: float | None = None,
                 printer: PrinterLike = DEFAULT_PRINTER):
        require_positive("AxleCoupling", axle_diameter=axle_diameter, length=length)
        check_axle("AxleCoupling", axle_diameter, axle_flat)
        require(length >= 2 * axle_diameter,
                f"AxleCoupling: length={length!r} grips each axle end too little; pass length "
                f">= {2 * axle_diameter:g} mm")
        self.bore_diameter = bore_diameter(axle_diameter, printer)
        if outer_diameter is None:
            outer_diameter = self.bore_diameter + 4 * printer.min_wall
        self.outer_diameter, self.length = outer_diameter, length
        self.wall = (outer_diameter - self.bore_diameter) / 2
        check_wall("AxleCoupling", "around the bore", self.wall, printer,
                   "pass a larger outer_diameter")
        super().__init__(mount_on_axle(Cylinder(outer_diameter / 2, length), length,
                                       axle_diameter, axle_flat, 0.0, printer))


class CrankHandle(BasePartObject):
    """The hand crank on the main axle: a keyed hub, an arm along +X and a knob along +Z.

    Args:
        arm_length: axle-to-knob distance, mm.
        axle_diameter, axle_flat: the axle it keys onto (D-flat facing +Y), mm.
        thickness: arm thickness (mid-plane z = 0), mm.
        knob_diameter, knob_length: the knob standing on the arm's +Z face, mm.
        printer: printer profile.

    Attributes:
        arm_length, bore_diameter; ``knob_center``: (x, y, z) of the knob's far end, mm;
        ``wall``: thinnest designed wall (around the bore), mm.
    """

    def __init__(self, arm_length: float = 30.0, axle_diameter: float = 6.0,
                 axle_flat: float = 0.5, thickness: float = 6.0, knob_diameter: float = 8.0,
                 knob_length: float = 20.0, printer: PrinterLike = DEFAULT_PRINTER):
        require_positive("CrankHandle", arm_length=arm_length, thickness=thickness,
                         knob_diameter=knob_diameter, knob_length=knob_length)
        check_axle("CrankHandle", axle_diameter, axle_flat)
        self.arm_length = arm_length
        self.bore_diameter = bore_diameter(axle_diameter, printer)
        width = max(self.bore_diameter + 4 * printer.min_wall, knob_diameter + 2 *
                    printer.min_wall)
        self.wall = (width - self.bore_diameter) / 2
        require(arm_length >= (width + knob_diameter) / 2,
                f"CrankHandle: arm_length={arm_length!r} puts the knob over the hub; pass "
                f"arm_length >= {(width + knob_diameter) / 2:.2f} mm")
        self.knob_center = (arm_length, 0.0, thickness / 2 + knob_length)
        knob = Pos(arm_length, 0, thickness / 2) * Cylinder(
            knob_diameter / 2, knob_length, align=(Align.CENTER, Align.CENTER, Align.MIN))
        body = bar(arm_length, width, thickness) + knob
        super().__init__(mount_on_axle(body, thickness, axle_diameter, axle_flat, 0.0, printer))
