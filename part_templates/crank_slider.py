"""Crank-slider: a crank disc (or arm) with a pin, a connecting rod with two eyes and an
optional coupler point, and a slider block running in a slotted guide sleeve.

Frames: the crank turns about +Z at the origin, its pin at ``radius`` along the ``phase``
direction standing on the +Z face; the rod lies in the XY plane from (0, 0) to (length, 0);
the slider moves along X with its pin along +Z, centred at the origin (mid-stroke for the
guide). The crank must sit at an axle end, flush with its pin face, or the rod would hit the
axle at the dead centres.
"""

from __future__ import annotations

import numpy as np
from build123d import Align, BasePartObject, Box, Cylinder, Pos

from part_templates._geometry import (
    bar,
    bore_diameter,
    check_axle,
    check_wall,
    hub_radius,
    mount_on_axle,
    require,
    require_positive,
    slot,
)
from part_templates.printer import DEFAULT_PRINTER, PrinterLike

_UP = (Align.CENTER, Align.CENTER, Align.MIN)


class CrankDisc(BasePartObject):
    """A crank: a disc (or a bar-shaped arm) keyed on the axle with an integral crank pin.

    Args:
        radius: crank radius r, axle to pin centre, mm.
        pin_diameter, pin_length: the pin standing on the +Z face, mm.
        thickness: disc thickness (mid-plane z = 0), mm.
        style: "disc" or "arm".
        axle_diameter, axle_flat, set_screw: the axle mount, as ``ProfileCam``.
        phase: direction of the pin from +X, counter-clockwise, degrees (flat faces +Y).
        printer: printer profile.

    Attributes:
        radius; ``pin_center``: (x, y, z) of the pin's base centre, mm; ``bore_diameter``;
        ``wall``: thinnest designed wall (between bore and pin, or around the arm's ends), mm.
    """

    def __init__(self, radius: float = 15.0, pin_diameter: float = 4.0, pin_length: float = 6.0,
                 thickness: float = 5.0, style: str = "disc", axle_diameter: float = 6.0,
                 axle_flat: float = 0.5, set_screw: float = 0.0, phase: float = 0.0,
                 printer: PrinterLike = DEFAULT_PRINTER):
        owner = "CrankDisc"
        require_positive(owner, radius=radius, pin_diameter=pin_diameter,
                         pin_length=pin_length, thickness=thickness)
        check_axle(owner, axle_diameter, axle_flat)
        require(style in ("disc", "arm"), f"{owner}: style={style!r}; pass 'disc' or 'arm'")
        self.radius = radius
        self.bore_diameter = bore_diameter(axle_diameter, printer)
        inner = hub_radius(axle_diameter, set_screw, printer) if set_screw > 0 else (
            self.bore_diameter / 2)
        self.wall = radius - pin_diameter / 2 - inner
        check_wall(owner, "between the bore (or hub) and the pin", self.wall, printer,
                   f"pass radius >= {inner + pin_diameter / 2 + printer.min_wall:.2f} mm")
        c, s = np.cos(np.radians(phase)), np.sin(np.radians(phase))
        self.pin_center = (radius * c, radius * s, thickness / 2)
        rim = max(2 * printer.min_wall, 2.0)
        if style == "disc":
            body = Cylinder(radius + pin_diameter / 2 + rim, thickness)
        else:
            width = 2 * max(self.bore_diameter / 2, pin_diameter / 2) + 2 * rim
            body = slot(radius, width, thickness, at=(radius * c / 2, radius * s / 2),
                        angle=phase)
        pin = Pos(*self.pin_center) * Cylinder(pin_diameter / 2, pin_length, align=_UP)
        super().__init__(mount_on_axle(body + pin, thickness, axle_diameter, axle_flat,
                                       set_screw, printer))


class ConnectingRod(BasePartObject):
    """A connecting rod with an eye at each end (pin + clearance) and an optional coupler point.

    Args:
        length: eye-to-eye distance l, mm.
        pin_diameter: crank pin diameter (eye at the origin), mm.
        slider_pin_diameter: slider pin diameter (eye at (l, 0)), mm; default ``pin_diameter``.
        width, thickness: rod section, mm.
        coupler: (lambda, mu): a handle hole at lambda * l along the rod and mu mm to its left
            (+Y), or None.
        coupler_hole: pin diameter of the coupler hole, mm.
        printer: printer profile.

    Attributes:
        length; ``eye_diameters``: (crank end, slider end), mm; ``coupler_point``: (x, y, z) or
        None; ``wall``: thinnest designed wall around an eye, mm.
    """

    def __init__(self, length: float = 40.0, pin_diameter: float = 4.0,
                 slider_pin_diameter: float | None = None, width: float = 8.0,
                 thickness: float = 4.0, coupler: tuple[float, float] | None = None,
                 coupler_hole: float = 3.0, printer: PrinterLike = DEFAULT_PRINTER):
        owner = "ConnectingRod"
        slider_pin_diameter = pin_diameter if slider_pin_diameter is None else (
            slider_pin_diameter)
        require_positive(owner, length=length, pin_diameter=pin_diameter,
                         slider_pin_diameter=slider_pin_diameter, width=width,
                         thickness=thickness)
        require(length >= width, f"{owner}: length={length!r} makes the eyes overlap; pass "
                                 f"length >= width ({width:g} mm)")
        self.length = length
        self.eye_diameters = (pin_diameter + printer.clearance,
                              slider_pin_diameter + printer.clearance)
        walls = [(width - max(self.eye_diameters)) / 2]
        body = bar(length, width, thickness)
        cuts = [Cylinder(self.eye_diameters[0] / 2, thickness + 2),
                Pos(length, 0, 0) * Cylinder(self.eye_diameters[1] / 2, thickness + 2)]
        self.coupler_point = None
        if coupler is not None:
            lam, mu = coupler
            x = lam * length
            require(min(np.hypot(x, mu), np.hypot(x - length, mu)) >= width,
                    f"{owner}: coupler={coupler!r} puts the coupler hole on an eye; move it at "
                    f"least {width:g} mm from both eyes")
            self.coupler_point = (x, mu, 0.0)
            walls.append((width - coupler_hole - printer.clearance) / 2)
            body = body + slot(abs(mu), width, thickness, at=(x, mu / 2), angle=90)
            cuts.append(Pos(x, mu, 0) * Cylinder((coupler_hole + printer.clearance) / 2,
                                                 thickness + 2))
        self.wall = min(walls)
        check_wall(owner, "around its eyes", self.wall, printer, "pass a wider rod")
        super().__init__(body - cuts)


class SliderBlock(BasePartObject):
    """A slider block (moves along X, centred at the origin) with an integral pin along +Z.

    Args:
        length, width, height: block size along X, Y, Z, mm.
        pin_diameter, pin_length: the pin standing on the +Z face, mm.
        printer: printer profile.

    Attributes:
        dimensions: (length, width, height), mm; ``pin_diameter``, ``pin_length``;
        ``pin_top``: (x, y, z) of the pin's end, mm; ``wall``: the pin diameter, mm.
    """

    def __init__(self, length: float = 16.0, width: float = 10.0, height: float = 10.0,
                 pin_diameter: float = 4.0, pin_length: float = 8.0,
                 printer: PrinterLike = DEFAULT_PRINTER):
        owner = "SliderBlock"
        require_positive(owner, length=length, width=width, height=height,
                         pin_diameter=pin_diameter, pin_length=pin_length)
        require(pin_diameter <= min(length, width) - 2 * printer.min_wall,
                f"{owner}: pin_diameter={pin_diameter!r} overhangs the block; pass a pin no "
                f"wider than {min(length, width) - 2 * printer.min_wall:.2f} mm")
        self.dimensions = (length, width, height)
        self.pin_diameter, self.pin_length = pin_diameter, pin_length
        self.pin_top = (0.0, 0.0, height / 2 + pin_length)
        self.wall = pin_diameter
        check_wall(owner, "of the pin", pin_diameter, printer, "pass a thicker pin")
        pin = Pos(0, 0, height / 2) * Cylinder(pin_diameter / 2, pin_length, align=_UP)
        super().__init__(Box(length, width, height) + pin)


class SliderGuide(BasePartObject):
    """A sleeve along X that a ``SliderBlock`` slides in (hole_clearance on width and height),
    with a slot in its +Z wall for the block's pin; fix it by its -Z face.

    Args:
        block: the slider block it guides.
        stroke: travel of the block, mm (the sleeve is stroke + block length long).
        wall: sleeve wall, mm.
        printer: printer profile.

    Attributes:
        length: sleeve length, mm; ``slot_length``, ``slot_width``: the pin slot (overall),
        mm; ``pin_reach``: pin length left above the sleeve, mm; ``wall``.
    """

    def __init__(self, block: SliderBlock, stroke: float = 30.0, wall: float = 2.4,
                 printer: PrinterLike = DEFAULT_PRINTER):
        owner = "SliderGuide"
        require_positive(owner, stroke=stroke)
        check_wall(owner, "of the sleeve", wall, printer, "pass a thicker wall")
        block_length, block_width, block_height = block.dimensions
        inner_y = block_width + printer.hole_clearance
        inner_z = block_height + printer.hole_clearance
        self.length = stroke + block_length
        self.slot_width = block.pin_diameter + printer.clearance
        self.slot_length = stroke + self.slot_width + printer.clearance
        self.pin_reach = block.pin_length - printer.hole_clearance / 2 - wall
        self.wall = wall
        require(self.pin_reach >= printer.clearance + printer.min_wall,
                f"{owner}: the block's pin does not clear the sleeve; pass a SliderBlock with "
                f"pin_length >= {wall + printer.hole_clearance / 2 + printer.clearance + 2:.2f}"
                f" mm or a thinner wall")
        outer = Box(self.length, inner_y + 2 * wall, inner_z + 2 * wall)
        inner = Box(self.length + 2, inner_y, inner_z)
        pin_slot = Pos(0, 0, inner_z / 2 + wall / 2) * slot(
            stroke + printer.clearance, self.slot_width, wall + 2)
        super().__init__(outer - inner - pin_slot)
