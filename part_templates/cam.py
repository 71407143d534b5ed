"""Plate cams from a closed 2-D profile: the shared template of every cam type.

A cam turns about +Z through the origin (the axle); its profile lies in the XY plane and is
extruded to ``thickness`` about z = 0. The axle bore's D-flat faces +Y, so a profile given in the
axle's frame (flat facing +Y) is printed at its phase.
"""

from __future__ import annotations

import numpy as np
from build123d import BasePartObject

from part_templates._geometry import (
    bore_diameter,
    boundary_distance,
    check_axle,
    check_wall,
    contains_origin,
    mount_on_axle,
    polygon_ccw,
    prism,
    require,
    require_positive,
    rotate_points,
)
from part_templates.printer import DEFAULT_PRINTER, PrinterLike


class ProfileCam(BasePartObject):
    """A plate cam extruded from any closed profile polyline, with an axle bore and hub.

    Use it directly for a profile computed elsewhere (for example the kinematics module's exact
    double-cam profile); ``EllipseCam``, ``SnailCam`` and ``DoubleCam`` compute theirs.

    Args:
        profile: (M, 2) float outline in the cam frame, mm, axle at the origin; either winding.
        thickness: plate thickness along the axle, mm.
        axle_diameter: diameter of the axle the cam sits on, mm.
        axle_flat: depth of the axle's D-flat, mm (0 for a round bore, then use ``set_screw``).
        set_screw: tap-hole diameter of a radial set screw in a hub on the +Z face, mm
            (2.5 for M3; 0 for no hub).
        phase: counter-clockwise rotation of the profile relative to the bore's flat, degrees.
        printer: printer profile (tolerances, min_wall).

    Attributes:
        profile: (M, 2) float counter-clockwise outline as built (after ``phase``), mm.
        bore_diameter: axle_diameter + hole_clearance, mm.
        min_radius, max_radius: nearest and farthest profile distance from the axle, mm.
        wall: thinnest designed wall, between the bore and the profile, mm.

    Raises:
        ValueError: the profile is not a simple closed outline around the axle, or the wall
            between bore and profile is below ``printer.min_wall``.
    """

    def __init__(self, profile, thickness: float = 6.0, axle_diameter: float = 6.0,
                 axle_flat: float = 0.5, set_screw: float = 0.0, phase: float = 0.0,
                 printer: PrinterLike = DEFAULT_PRINTER):
        owner = type(self).__name__
        require_positive(owner, thickness=thickness)
        check_axle(owner, axle_diameter, axle_flat)
        require(set_screw >= 0, f"{owner}: set_screw={set_screw!r}; pass a diameter >= 0 mm")
        poly = rotate_points(polygon_ccw(profile, owner), phase)
        require(contains_origin(poly),
                f"{owner}: the axle (origin) lies outside the profile; give the profile in the "
                f"cam frame with the axle at (0, 0)")
        self.profile = poly
        self.thickness = thickness
        self.axle_diameter = axle_diameter
        self.bore_diameter = bore_diameter(axle_diameter, printer)
        self.min_radius = boundary_distance(poly)
        self.max_radius = float(np.max(np.linalg.norm(poly, axis=1)))
        self.wall = self.min_radius - self.bore_diameter / 2
        check_wall(owner, "between the axle bore and the profile", self.wall, printer,
                   f"keep the profile at least {self.bore_diameter / 2 + printer.min_wall:.2f} mm "
                   f"from the axle everywhere, or use a thinner axle")
        body = mount_on_axle(prism(poly, thickness), thickness, axle_diameter, axle_flat,
                             set_screw, printer)
        super().__init__(body)
