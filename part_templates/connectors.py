"""Slotted connectors: the link between a part's handle and a feature component that has too
few degrees of freedom for a rigid or ball connection (paper Figure 4b).

Frame: the connector lies in the XY plane, thickness about z = 0; the slot runs along X centred
at the origin and the mounting end (a screw hole to fix it to the feature) is on +X.
"""

from __future__ import annotations

from build123d import BasePartObject, Cylinder, Pos

from part_templates._geometry import bar, check_wall, require_positive, slot
from part_templates.printer import DEFAULT_PRINTER, PrinterLike


class SlottedConnector(BasePartObject):
    """A bar with a slot the handle's pin slides in, fixed to the feature at its +X end.

    The slot's end centres are ``travel + clearance`` apart (the handle's travel along the slot
    plus clearance) and it is pin + clearance wide.

    Args:
        travel: how far the handle's pin moves along the slot over a cycle, mm.
        pin_diameter: the handle's pin, mm.
        width, thickness: bar section, mm.
        mount_length: from the slot's end to the mounting hole, mm.
        mount_hole: screw diameter of the mounting hole, mm (+ hole_clearance).
        printer: printer profile.

    Attributes:
        slot_length: overall slot length, mm; ``slot_width``; ``mount_point``: (x, y, z) of the
        mounting hole, mm; ``wall``: thinnest designed wall, mm.
    """

    def __init__(self, travel: float = 20.0, pin_diameter: float = 3.0, width: float = 8.0,
                 thickness: float = 3.0, mount_length: float = 10.0, mount_hole: float = 3.0,
                 printer: PrinterLike = DEFAULT_PRINTER):
        owner = "SlottedConnector"
        require_positive(owner, travel=travel, pin_diameter=pin_diameter, width=width,
                         thickness=thickness, mount_length=mount_length, mount_hole=mount_hole)
        centres = travel + printer.clearance
        self.slot_width = pin_diameter + printer.clearance
        self.slot_length = centres + self.slot_width
        hole = mount_hole + printer.hole_clearance
        mount_x = self.slot_length / 2 + mount_length
        self.mount_point = (mount_x, 0.0, 0.0)
        self.wall = min((width - self.slot_width) / 2, (width - hole) / 2,
                        mount_length - hole / 2)
        check_wall(owner, "around its slot and mounting hole", self.wall, printer,
                   "pass a wider bar or a longer mount_length")
        body = Pos(-centres / 2, 0, 0) * bar(centres / 2 + mount_x, width, thickness)
        cuts = [slot(centres, self.slot_width, thickness + 2),
                Pos(mount_x, 0, 0) * Cylinder(hole / 2, thickness + 2)]
        super().__init__(body - cuts)
