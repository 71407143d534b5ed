"""Cam followers and their guides: a flat-faced rod, a roller rod, a helical (turning) rod,
a rocker lever, and the guide bushing a rod slides in through the top plate.

Frames: a translating follower moves along +Z with its contact point at the origin (the cam
touches it from below) and its handle at the top; a rocker lies in the XY plane, pivots about
+Z at the origin and reaches along +X, thickness about z = 0. A follower stays on its cam by
gravity (the rod's weight plus its feature) or a rubber band; the template does not add a spring.
"""

from __future__ import annotations

from build123d import Align, BasePartObject, Box, Cylinder, Pos, Rot

from part_templates._geometry import bar, check_wall, require, require_positive
from part_templates.axles import Axle
from part_templates.printer import DEFAULT_PRINTER, PrinterLike

_UP = (Align.CENTER, Align.CENTER, Align.MIN)


def _roller(diameter: float, width: float, pin_diameter: float, printer: PrinterLike,
            owner: str):
    """A roller along +Z centred at the origin that turns on a pin (bore pin + clearance)."""
    bore = pin_diameter + printer.clearance
    check_wall(owner, "of the roller around its bore", (diameter - bore) / 2, printer,
               "pass a larger roller_diameter or a thinner pin_diameter")
    return Cylinder(diameter / 2, width) - Cylinder(bore / 2, width + 2)


class FlatFollower(BasePartObject):
    """A translating flat-faced follower: a round rod standing on a disc foot.

    Args:
        rod_diameter: rod diameter, mm (it slides in a ``GuideBushing``).
        length: contact face to rod top, mm.
        foot_diameter: diameter of the flat foot the cam pushes, mm.
        foot_thickness: foot thickness, mm.
        printer: printer profile.

    Attributes:
        contact_point, handle_point: (x, y, z) of the foot's centre and the rod top, mm;
        ``wall``: thinnest designed wall (foot or rod), mm.
    """

    def __init__(self, rod_diameter: float = 6.0, length: float = 60.0,
                 foot_diameter: float = 24.0, foot_thickness: float = 3.0,
                 printer: PrinterLike = DEFAULT_PRINTER):
        owner = type(self).__name__
        require_positive(owner, rod_diameter=rod_diameter, length=length,
                         foot_diameter=foot_diameter, foot_thickness=foot_thickness)
        require(foot_diameter > rod_diameter,
                f"{owner}: foot_diameter={foot_diameter!r} <= rod_diameter; pass a wider foot")
        require(length > foot_thickness + rod_diameter,
                f"{owner}: length={length!r} is too short; pass length > "
                f"{foot_thickness + rod_diameter:g} mm")
        self.rod_diameter, self.length = rod_diameter, length
        self.foot_diameter, self.foot_thickness = foot_diameter, foot_thickness
        self.contact_point = (0.0, 0.0, 0.0)
        self.handle_point = (0.0, 0.0, length)
        self.wall = min(foot_thickness, rod_diameter)
        check_wall(owner, "of the foot", foot_thickness, printer, "pass a thicker foot")
        foot = Cylinder(foot_diameter / 2, foot_thickness, align=_UP)
        rod = Pos(0, 0, foot_thickness) * Cylinder(rod_diameter / 2, length - foot_thickness,
                                                   align=_UP)
        super().__init__(foot + rod)


class HelicalFollower(FlatFollower):
    """A flat-faced follower that also turns: the cam touches its foot off the rod axis.

    Placement hint: set the rod axis ``axis_offset`` (the paper's r_d) from the cam's mid-plane
    along the axle, in a round bushing so the rod may turn. Friction at the contact, which lies
    wholly on one side of the rod axis, turns the rod while the cam lifts it: a helical motion.
    The turn rate is set by friction (cam surface speed / r_d at best), so it is approximate.

    Args:
        axis_offset: r_d, distance from the rod axis to the cam's mid-plane, mm, >= half the
            cam thickness.
        cam_thickness: thickness of the cam that drives it, mm.
        foot_diameter: default 2 * (axis_offset + cam_thickness / 2 + 2 * min_wall).
        rod_diameter, length, foot_thickness, printer: as ``FlatFollower``.

    Attributes:
        axis_offset, contact_span: (inner, outer) radii of the contact line on the foot, mm;
        plus the ``FlatFollower`` attributes.
    """

    def __init__(self, axis_offset: float = 8.0, cam_thickness: float = 6.0,
                 rod_diameter: float = 6.0, length: float = 60.0,
                 foot_diameter: float | None = None, foot_thickness: float = 3.0,
                 printer: PrinterLike = DEFAULT_PRINTER):
        require_positive("HelicalFollower", axis_offset=axis_offset,
                         cam_thickness=cam_thickness)
        require(axis_offset >= cam_thickness / 2,
                f"HelicalFollower: axis_offset={axis_offset!r} puts the contact across the rod "
                f"axis, which gives no net turn; pass axis_offset >= {cam_thickness / 2:g} mm")
        outer = axis_offset + cam_thickness / 2
        if foot_diameter is None:
            foot_diameter = 2 * (outer + 2 * printer.min_wall)
        require(foot_diameter / 2 >= outer + printer.clearance,
                f"HelicalFollower: foot_diameter={foot_diameter!r} does not cover the contact; "
                f"pass foot_diameter >= {2 * (outer + printer.clearance):.2f} mm")
        self.axis_offset = axis_offset
        self.contact_span = (axis_offset - cam_thickness / 2, outer)
        super().__init__(rod_diameter, length, foot_diameter, foot_thickness, printer)


class RollerFollower(BasePartObject):
    """A translating roller follower: a square rod (it must not turn) with a fork at its foot
    holding a roller on a pin. The roller's axis is X (parallel to the cam axle); its lowest
    point, the contact, is at the origin.

    The roller and the pin are separate printed pieces (``roller``, ``pin``) placed in position.
    The cam must be no wider than ``roller_width`` so that it clears the fork cheeks.

    Args:
        rod_width: side of the square rod (and depth of the fork), mm.
        length: contact point to rod top, mm.
        roller_diameter, roller_width: the roller, mm.
        pin_diameter: the roller's pin, mm (fork holes + hole_clearance, roller bore +
            clearance).
        cheek: fork cheek thickness (and material around the pin), mm.
        printer: printer profile.

    Attributes:
        contact_point, roller_center, handle_point: (x, y, z), mm; ``fork_width``: across the
        cheeks, mm; ``roller``, ``pin``: the companion pieces; ``wall``: thinnest designed wall.
    """

    def __init__(self, rod_width: float = 6.0, length: float = 60.0,
                 roller_diameter: float = 12.0, roller_width: float = 5.0,
                 pin_diameter: float = 3.0, cheek: float = 2.4,
                 printer: PrinterLike = DEFAULT_PRINTER):
        owner = "RollerFollower"
        require_positive(owner, rod_width=rod_width, length=length,
                         roller_diameter=roller_diameter, roller_width=roller_width,
                         pin_diameter=pin_diameter, cheek=cheek)
        radius = roller_diameter / 2
        pin_hole = pin_diameter + printer.hole_clearance
        gap = roller_width + 2 * printer.clearance
        self.fork_width = gap + 2 * cheek
        fork_bottom = radius - pin_hole / 2 - cheek
        fork_top = roller_diameter + printer.clearance + cheek
        check_wall(owner, "of the fork cheeks", cheek, printer, "pass a thicker cheek")
        check_wall(owner, "of the fork beside the pin hole", (rod_width - pin_hole) / 2, printer,
                   f"pass rod_width >= {pin_hole + 2 * printer.min_wall:.2f} mm")
        require(fork_bottom >= printer.clearance,
                f"{owner}: the fork reaches below the roller's contact point; pass "
                f"roller_diameter >= {2 * (pin_hole / 2 + cheek + printer.clearance):.2f} mm")
        require(length >= fork_top + rod_width,
                f"{owner}: length={length!r} is too short; pass length >= "
                f"{fork_top + rod_width:.2f} mm")
        self.contact_point = (0.0, 0.0, 0.0)
        self.roller_center = (0.0, 0.0, radius)
        self.handle_point = (0.0, 0.0, length)
        self.wall = min(cheek, (rod_width - pin_hole) / 2)
        fork = Pos(0, 0, fork_bottom) * Box(self.fork_width, rod_width, fork_top - fork_bottom,
                                            align=_UP)
        gap_cut = Pos(0, 0, fork_bottom - 1) * Box(
            gap, rod_width + 2, roller_diameter + printer.clearance - fork_bottom + 1, align=_UP)
        axis_x = Pos(0, 0, radius) * Rot(0, 90, 0)
        pin_cut = axis_x * Cylinder(pin_hole / 2, self.fork_width + 2)
        rod = Pos(0, 0, fork_top) * Box(rod_width, rod_width, length - fork_top, align=_UP)
        self.roller = axis_x * _roller(roller_diameter, roller_width, pin_diameter, printer,
                                       owner)
        self.pin = Pos(-self.fork_width / 2, 0, radius) * Rot(0, 90, 0) * Axle(
            pin_diameter, self.fork_width, pin_diameter / 10, printer)
        super().__init__(fork + rod - gap_cut - pin_cut)


class RockerLever(BasePartObject):
    """A rocker (oscillating) follower: a lever pivoting about +Z at the origin, touched by the
    cam at ``arm_length`` along +X, with a handle hole at ``tip_length``.

    ``contact="pad"`` gives a round pad of radius ``width/2 + pad_height`` centred on the lever;
    ``contact="roller"`` puts a roller on a pin beside the lever (on its +Z side); the roller and
    pin are companion pieces (``roller``, ``pin``).

    Args:
        arm_length: pivot to contact centre, mm.
        tip_length: pivot to handle hole, mm.
        pivot_diameter: pivot pin diameter, mm (hole + clearance).
        width, thickness: lever section, mm.
        contact: "pad" or "roller".
        pad_height: how far the pad stands out of the lever's edge, mm.
        roller_diameter, roller_width: roller size for ``contact="roller"``, mm.
        pin_diameter: roller pin diameter, mm.
        tip_hole: handle pin diameter at the tip, mm (0: no hole).
        printer: printer profile.

    Attributes:
        contact_center: (x, y, z) of the pad's or roller's centre, mm; ``contact_radius``: its
        radius, mm (the follower radius of the kinematics); ``tip_point``; ``wall``.
    """

    def __init__(self, arm_length: float = 40.0, tip_length: float = 60.0,
                 pivot_diameter: float = 4.0, width: float = 10.0, thickness: float = 5.0,
                 contact: str = "pad", pad_height: float = 3.0, roller_diameter: float = 12.0,
                 roller_width: float = 5.0, pin_diameter: float = 3.0, tip_hole: float = 3.0,
                 printer: PrinterLike = DEFAULT_PRINTER):
        owner = "RockerLever"
        require_positive(owner, arm_length=arm_length, tip_length=tip_length,
                         pivot_diameter=pivot_diameter, width=width, thickness=thickness)
        require(contact in ("pad", "roller"),
                f"{owner}: contact={contact!r}; pass 'pad' or 'roller'")
        require(tip_hole >= 0, f"{owner}: tip_hole={tip_hole!r}; pass a diameter >= 0 mm")
        pivot_hole = pivot_diameter + printer.clearance
        walls = [(width - pivot_hole) / 2]
        length = max(arm_length, tip_length)
        body = bar(length, width, thickness)
        cuts = [Cylinder(pivot_hole / 2, thickness + 2)]
        if tip_hole > 0:
            walls.append((width - tip_hole - printer.clearance) / 2)
            cuts.append(Pos(tip_length, 0, 0) * Cylinder((tip_hole + printer.clearance) / 2,
                                                         thickness + 2))
        if contact == "pad":
            require_positive(owner, pad_height=pad_height)
            self.contact_center = (arm_length, 0.0, 0.0)
            self.contact_radius = width / 2 + pad_height
            require(arm_length >= self.contact_radius + pivot_hole / 2 + printer.min_wall,
                    f"{owner}: the pad reaches the pivot hole; pass arm_length >= "
                    f"{self.contact_radius + pivot_hole / 2 + printer.min_wall:.2f} mm")
            require(tip_hole == 0 or abs(tip_length - arm_length) >= self.contact_radius + width,
                    f"{owner}: the tip hole lies in the pad; move tip_length at least "
                    f"{self.contact_radius + width:g} mm from arm_length or pass tip_hole=0")
            body = body + Pos(arm_length, 0, 0) * Cylinder(self.contact_radius, thickness)
        else:
            require_positive(owner, roller_diameter=roller_diameter, roller_width=roller_width,
                             pin_diameter=pin_diameter)
            pin_hole = pin_diameter + printer.hole_clearance
            walls.append((width - pin_hole) / 2)
            require(arm_length >= roller_diameter / 2 + pivot_diameter / 2 + printer.clearance,
                    f"{owner}: the roller overlaps the pivot pin; pass arm_length >= "
                    f"{roller_diameter / 2 + pivot_diameter / 2 + printer.clearance:.2f} mm")
            gap = (tip_hole + printer.clearance + pin_hole) / 2 + printer.min_wall
            require(tip_hole == 0 or abs(tip_length - arm_length) >= gap,
                    f"{owner}: the tip hole runs into the roller's pin hole; move tip_length at "
                    f"least {gap:.2f} mm from arm_length or pass tip_hole=0")
            z_roller = thickness / 2 + printer.clearance
            self.contact_center = (arm_length, 0.0, z_roller + roller_width / 2)
            self.contact_radius = roller_diameter / 2
            cuts.append(Pos(arm_length, 0, 0) * Cylinder(pin_hole / 2, thickness + 2))
            self.roller = Pos(*self.contact_center) * _roller(
                roller_diameter, roller_width, pin_diameter, printer, owner)
            self.pin = Pos(arm_length, 0, -thickness / 2) * Axle(
                pin_diameter, thickness + printer.clearance + roller_width + 1.0,
                pin_diameter / 10, printer)
        self.wall = min(walls)
        check_wall(owner, "around its holes", self.wall, printer, "pass a wider lever")
        self.tip_point = (tip_length, 0.0, 0.0)
        super().__init__(body - cuts)


class GuideBushing(BasePartObject):
    """A tube a follower rod slides in, pushed down through a top-plate hole until its flange
    rests on the plate: the flange's underside is at z = 0, the tube reaches down to -length.

    Args:
        rod_diameter: the rod's diameter (or side, if ``square``), mm; bore + hole_clearance.
        length: tube length below the flange, mm.
        wall: tube wall, mm.
        flange_width: how far the flange stands out of the tube, mm.
        flange_thickness: flange thickness, mm.
        square: square bore for a square (non-turning) rod.
        printer: printer profile.

    Attributes:
        bore: bore diameter (or side), mm; ``outer_diameter``: tube outside (or side), mm;
        ``plate_hole``: the top-plate hole it fits, outer + hole_clearance, mm; ``wall``.
    """

    def __init__(self, rod_diameter: float = 6.0, length: float = 12.0, wall: float = 2.4,
                 flange_width: float = 3.0, flange_thickness: float = 2.0, square: bool = False,
                 printer: PrinterLike = DEFAULT_PRINTER):
        owner = "GuideBushing"
        require_positive(owner, rod_diameter=rod_diameter, length=length,
                         flange_width=flange_width, flange_thickness=flange_thickness)
        check_wall(owner, "of the tube", wall, printer, "pass a thicker wall")
        check_wall(owner, "of the flange", flange_thickness, printer,
                   "pass a thicker flange_thickness")
        self.bore = rod_diameter + printer.hole_clearance
        self.outer_diameter = self.bore + 2 * wall
        self.plate_hole = self.outer_diameter + printer.hole_clearance
        self.wall = min(wall, flange_thickness)
        flange = self.outer_diameter + 2 * flange_width
        total = length + flange_thickness
        down = Pos(0, 0, -length)
        if square:
            body = down * Box(self.outer_diameter, self.outer_diameter, length, align=_UP)
            body = body + Box(flange, flange, flange_thickness, align=_UP)
            hole = down * Box(self.bore, self.bore, total + 2, align=_UP)
        else:
            body = down * Cylinder(self.outer_diameter / 2, length, align=_UP)
            body = body + Cylinder(flange / 2, flange_thickness, align=_UP)
            hole = Cylinder(self.bore / 2, 2 * total + 4)
        super().__init__(body - hole)
