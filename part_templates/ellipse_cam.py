"""Ellipse cam: an ellipse with semi-axes a >= b whose centre sits ``offset`` from the axle
along the major axis (+X at phase 0). ``offset`` = 0 gives two lifts per turn, > 0 one."""

from __future__ import annotations

import numpy as np

from part_templates._geometry import require, require_positive
from part_templates.cam import ProfileCam
from part_templates.printer import DEFAULT_PRINTER, PrinterLike


def ellipse_profile(a: float, b: float, offset: float = 0.0, samples: int = 256) -> np.ndarray:
    """(samples, 2) float outline of the ellipse (x - offset)^2/a^2 + y^2/b^2 = 1, CCW, mm."""
    t = np.linspace(0.0, 2 * np.pi, samples, endpoint=False)
    return np.column_stack([offset + a * np.cos(t), b * np.sin(t)])


class EllipseCam(ProfileCam):
    """An ellipse plate cam.

    Args:
        a: semi-major axis (along +X at phase 0), mm.
        b: semi-minor axis, mm, b <= a.
        offset: distance from the axle to the ellipse centre along the major axis, mm, >= 0.
        thickness, axle_diameter, axle_flat, set_screw, phase, printer: as ``ProfileCam``.
        samples: profile vertices (chord error ~ a (pi / samples)^2 / 2 mm).

    Attributes:
        a, b, offset: the shape parameters; plus the ``ProfileCam`` attributes.
    """

    def __init__(self, a: float = 20.0, b: float = 15.0, offset: float = 0.0,
                 thickness: float = 6.0, axle_diameter: float = 6.0, axle_flat: float = 0.5,
                 set_screw: float = 0.0, phase: float = 0.0,
                 printer: PrinterLike = DEFAULT_PRINTER, samples: int = 256):
        require_positive("EllipseCam", a=a, b=b)
        require(a >= b, f"EllipseCam: b={b!r} > a={a!r}; a is the semi-major axis along which "
                        f"the centre is offset: swap a and b (and add 90 to phase)")
        require(offset >= 0, f"EllipseCam: offset={offset!r}; pass offset >= 0 mm (use phase "
                             f"+180 for the other side)")
        self.a, self.b, self.offset = a, b, offset
        super().__init__(ellipse_profile(a, b, offset, samples), thickness, axle_diameter,
                         axle_flat, set_screw, phase, printer)
