"""Quick-return: the crank's pin drives a slotted lever that swings about a pivot at distance
d > r from the axle. The lever's tip is the handle, or a second slot drives a slider pin moving
on a line at distance H from the pivot (linear motion, z = H tan psi).

The crank is ``crank_slider.CrankDisc``; the slider is ``crank_slider.SliderBlock`` in a
``SliderGuide``. Frame: the lever lies in the XY plane, pivots about +Z at the origin and points
along +X at mid-swing (towards the axle at (d, 0)), thickness about z = 0.
"""

from __future__ import annotations

import numpy as np
from build123d import BasePartObject, Cylinder, Pos

from part_templates._geometry import bar, check_wall, require, require_positive, slot
from part_templates.printer import DEFAULT_PRINTER, PrinterLike


class SlottedLever(BasePartObject):
    """The slotted lever of a quick-return.

    The crank-pin slot is centred at the axle distance d and is 2 r + clearance long between
    its end centres (the pin's distance from the pivot runs over [d - r, d + r]), pin +
    clearance wide.

    Args:
        pivot_distance: d, pivot to crank axle, mm, d > r.
        crank_radius: r, mm.
        pin_diameter: crank pin diameter, mm.
        pivot_diameter: pivot pin diameter, mm (hole + clearance).
        length: pivot to lever tip, mm.
        width, thickness: lever section, mm.
        slider_distance: H, distance from the pivot to a slider's line (perpendicular to the
            lever at mid-swing), mm; adds a slot covering [H, H / cos(psi_max)], or None.
        slider_pin_diameter: the slider's pin diameter, mm; default ``pin_diameter``.
        tip_hole: handle pin diameter at the tip when there is no slider, mm (0: none).
        printer: printer profile.

    Attributes:
        swing: psi_max = asin(r / d), degrees, either side of mid-swing; ``crank_slot`` and
        ``slider_slot``: (start, end) distances from the pivot covered by each slot's pin
        centre, mm (``slider_slot`` None without a slider); ``tip_point``; ``wall``.
    """

    def __init__(self, pivot_distance: float = 40.0, crank_radius: float = 15.0,
                 pin_diameter: float = 4.0, pivot_diameter: float = 4.0, length: float = 80.0,
                 width: float = 10.0, thickness: float = 4.0,
                 slider_distance: float | None = None,
                 slider_pin_diameter: float | None = None, tip_hole: float = 3.0,
                 printer: PrinterLike = DEFAULT_PRINTER):
        owner = "SlottedLever"
        require_positive(owner, pivot_distance=pivot_distance, crank_radius=crank_radius,
                         pin_diameter=pin_diameter, pivot_diameter=pivot_diameter,
                         length=length, width=width, thickness=thickness)
        d, r = pivot_distance, crank_radius
        require(d > r, f"{owner}: pivot_distance={d!r} <= crank_radius={r!r}; the pivot must "
                       f"lie outside the crank circle: pass d > r")
        slot_w = pin_diameter + printer.clearance
        pivot_hole = pivot_diameter + printer.clearance
        self.swing = float(np.degrees(np.arcsin(r / d)))
        self.crank_slot = (d - r, d + r)
        reach = d + r + slot_w / 2
        walls = [(width - slot_w) / 2, (width - pivot_hole) / 2,
                 d - r - slot_w / 2 - pivot_hole / 2]
        cuts = [Cylinder(pivot_hole / 2, thickness + 2),
                slot(2 * r + printer.clearance, slot_w, thickness + 2, at=(d, 0))]
        self.slider_slot = None
        if slider_distance is not None:
            pin2 = pin_diameter if slider_pin_diameter is None else slider_pin_diameter
            slot2_w = pin2 + printer.clearance
            start = slider_distance
            end = slider_distance / np.cos(np.radians(self.swing))
            require(start - slot2_w / 2 >= d + r + slot_w / 2 + printer.min_wall,
                    f"{owner}: slider_distance={start!r} overlaps the crank slot; pass "
                    f"slider_distance >= {d + r + (slot_w + slot2_w) / 2 + printer.min_wall:.2f}"
                    f" mm")
            self.slider_slot = (start, float(end))
            walls.append((width - slot2_w) / 2)
            cuts.append(slot(end - start + printer.clearance, slot2_w, thickness + 2,
                             at=((start + end) / 2, 0)))
            reach = end + slot2_w / 2
        elif tip_hole > 0:
            walls.append((width - tip_hole - printer.clearance) / 2)
            cuts.append(Pos(length, 0, 0) * Cylinder((tip_hole + printer.clearance) / 2,
                                                     thickness + 2))
            reach = max(reach, length - width / 2)
        require(length >= reach + printer.min_wall,
                f"{owner}: length={length!r} is too short for its slots; pass length >= "
                f"{reach + printer.min_wall:.2f} mm")
        self.tip_point = (length, 0.0, 0.0)
        self.wall = min(walls)
        check_wall(owner, "around its slots and holes", self.wall, printer,
                   "pass a wider lever, or move the pivot farther from the crank")
        super().__init__(bar(length, width, thickness) - cuts)
