"""Pulleys with a V-groove for a round rubber belt (an O-ring cord), and the belt length.

Frame: the pulley turns about +Z at the origin, mid-plane z = 0. The cord's centre runs on the
pitch circle; the groove's flanks are tangent to the cord, so the pitch diameter (and the speed
ratio d1 / d2) does not depend on how deep the cord sinks in.
"""

from __future__ import annotations

import numpy as np
from build123d import Axis, BasePartObject, Face, Vector, Wire, revolve

from part_templates._geometry import (
    bore_diameter,
    check_axle,
    check_wall,
    mount_on_axle,
    require,
    require_positive,
)
from part_templates.printer import DEFAULT_PRINTER, PrinterLike


def belt_length(pitch_diameter1: float, pitch_diameter2: float, centre_distance: float,
                crossed: bool = False) -> float:
    """Length of a round belt's centre line around two pulleys, mm (open or crossed).

    Choose an O-ring about 5-10 % shorter so that it is stretched onto the pulleys.
    """
    r1, r2, c = pitch_diameter1 / 2, pitch_diameter2 / 2, centre_distance
    s = (r1 + r2) if crossed else (r1 - r2)
    require(c > abs(s), f"belt_length: centre_distance={c!r} lets the pulleys overlap; pass "
                        f"centre_distance > {abs(s):g} mm")
    beta = np.arcsin(s / c)
    if crossed:
        return float(2 * np.sqrt(c**2 - s**2) + (r1 + r2) * (np.pi + 2 * beta))
    return float(2 * np.sqrt(c**2 - s**2) + r1 * (np.pi + 2 * beta) + r2 * (np.pi - 2 * beta))


class Pulley(BasePartObject):
    """A round-belt pulley: a disc with a V-groove around its rim, keyed on an axle.

    Args:
        pitch_diameter: diameter of the circle the cord's centre runs on, mm.
        cord_diameter: O-ring cord diameter, mm.
        groove_angle: included angle of the V, degrees (40-60 grips a round belt).
        land: flat rim beside the groove on each face, mm.
        axle_diameter, axle_flat, set_screw: the axle mount, as ``ProfileCam``.
        printer: printer profile.

    Attributes:
        pitch_diameter, cord_diameter; ``outer_diameter``: rim, mm; ``groove_bottom_diameter``:
        V apex circle, mm; ``width``: along the axle, mm; ``bore_diameter``; ``wall``: bore to
        groove bottom, mm.
    """

    def __init__(self, pitch_diameter: float = 30.0, cord_diameter: float = 3.0,
                 groove_angle: float = 50.0, land: float = 1.5, axle_diameter: float = 6.0,
                 axle_flat: float = 0.5, set_screw: float = 0.0,
                 printer: PrinterLike = DEFAULT_PRINTER):
        owner = "Pulley"
        require_positive(owner, pitch_diameter=pitch_diameter, cord_diameter=cord_diameter,
                         land=land)
        require(20 <= groove_angle <= 90,
                f"{owner}: groove_angle={groove_angle!r}; pass an included angle in [20, 90] "
                f"degrees")
        check_axle(owner, axle_diameter, axle_flat)
        half = np.radians(groove_angle) / 2
        rp, rc = pitch_diameter / 2, cord_diameter / 2
        r_out = rp + rc
        r_apex = rp - rc / np.sin(half)
        half_gap = (r_out - r_apex) * np.tan(half)
        self.pitch_diameter, self.cord_diameter = pitch_diameter, cord_diameter
        self.outer_diameter = 2 * r_out
        self.groove_bottom_diameter = 2 * r_apex
        self.width = float(2 * (half_gap + land))
        self.bore_diameter = bore_diameter(axle_diameter, printer)
        self.wall = float(r_apex - self.bore_diameter / 2)
        check_wall(owner, "between the bore and the groove bottom", self.wall, printer,
                   "pass a larger pitch_diameter or a thinner cord or axle")
        check_wall(owner, "of the groove's rim (land)", land * np.cos(half), printer,
                   f"pass land >= {printer.min_wall / np.cos(half):.2f} mm")
        w = self.width / 2
        section = [(0, -w), (r_out, -w), (r_out, -half_gap), (r_apex, 0), (r_out, half_gap),
                   (r_out, w), (0, w)]
        wire = Wire.make_polygon([Vector(float(r), 0, float(z)) for r, z in section], close=True)
        body = revolve(Face(wire), Axis.Z, 360)
        super().__init__(mount_on_axle(body, self.width, axle_diameter, axle_flat, set_screw,
                                       printer))
