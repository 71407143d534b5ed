"""Snail cam: r = r0 + h * frac(n * angle / 2 pi) per lobe, a slow rise then a drop over a
finite ``drop_angle`` (a radial step would leave a zero-width ledge)."""

from __future__ import annotations

import numpy as np

from part_templates._geometry import require, require_positive
from part_templates.cam import ProfileCam
from part_templates.printer import DEFAULT_PRINTER, PrinterLike


def snail_profile(base_radius: float, rise: float, lobes: int = 1, drop_angle: float = 10.0,
                  turning: str = "ccw", samples: int = 256) -> np.ndarray:
    """(M, 2) float outline of a snail cam, CCW, mm.

    The cam turns ``turning`` ("ccw" or "cw" about +Z); a follower on +X (phase 0) then sees
    r0 + h * frac(n theta / 2 pi) of the turned angle theta: a rise over each lobe's
    ``360/n - drop_angle`` degrees and a fall over ``drop_angle``. In the body frame the radius
    therefore decreases with the polar angle for a "ccw" cam (the drop is on the trailing side).
    """
    period = 2 * np.pi / lobes
    drop = np.radians(drop_angle)
    per_lobe = max(8, samples // lobes)
    u = np.linspace(0.0, period, per_lobe, endpoint=False)  # turned angle within a lobe
    rise_part = u < period - drop
    frac = np.where(rise_part, u / (period - drop), (period - u) / drop)
    theta = (u[None, :] + period * np.arange(lobes)[:, None]).ravel()
    r = np.tile(base_radius + rise * frac, lobes)
    psi = -theta if turning == "ccw" else theta
    return np.column_stack([r * np.cos(psi), r * np.sin(psi)])


class SnailCam(ProfileCam):
    """A snail (drop) cam with ``lobes`` slow rises and sudden drops per turn.

    Args:
        base_radius: r0, smallest radius, mm.
        rise: h, lift of each lobe, mm.
        lobes: n >= 1.
        drop_angle: turned angle over which each drop happens, degrees, in (0, 180/n).
        turning: the cam's turning direction about +Z in use, "ccw" or "cw".
        thickness, axle_diameter, axle_flat, set_screw, phase, printer: as ``ProfileCam``.
        samples: profile vertices.

    Attributes:
        base_radius, rise, lobes, drop_angle, turning; plus the ``ProfileCam`` attributes.
    """

    def __init__(self, base_radius: float = 12.0, rise: float = 8.0, lobes: int = 1,
                 drop_angle: float = 10.0, turning: str = "ccw", thickness: float = 6.0,
                 axle_diameter: float = 6.0, axle_flat: float = 0.5, set_screw: float = 0.0,
                 phase: float = 0.0, printer: PrinterLike = DEFAULT_PRINTER,
                 samples: int = 256):
        require_positive("SnailCam", base_radius=base_radius, rise=rise)
        require(int(lobes) == lobes and lobes >= 1,
                f"SnailCam: lobes={lobes!r}; pass a whole number >= 1")
        require(0 < drop_angle < 180 / lobes,
                f"SnailCam: drop_angle={drop_angle!r}; pass degrees in (0, {180 / lobes:g})")
        require(turning in ("ccw", "cw"), f"SnailCam: turning={turning!r}; pass 'ccw' or 'cw'")
        self.base_radius, self.rise, self.lobes = base_radius, rise, int(lobes)
        self.drop_angle, self.turning = drop_angle, turning
        super().__init__(snail_profile(base_radius, rise, int(lobes), drop_angle, turning,
                                       samples),
                         thickness, axle_diameter, axle_flat, set_screw, phase, printer)
