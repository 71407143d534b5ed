"""The printer profile that sizes every tolerance in the templates (TOYSPEC.md ``printer``).

Kept free of build123d so it imports instantly: the spec loader builds this ``Printer`` too
(``cadtoy.spec.model`` re-exports it). The templates accept it or any object with the same
fields.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol


class PrinterLike(Protocol):
    """Anything with the TOYSPEC printer fields, mm."""

    clearance: float
    hole_clearance: float
    nozzle: float
    layer: float
    min_wall: float
    bed: tuple[float, float, float]


@dataclass(frozen=True)
class Printer:
    """An FDM printer profile, all lengths mm (defaults: PLA, 0.4 mm nozzle).

    Attributes:
        clearance: gap between printed surfaces that move against each other; added to slot
            widths over their pin, to pin-joint eyes (connecting rods, lever pivots, rollers)
            and between a roller and its fork cheeks.
        hole_clearance: added to the diameter of holes that an axle turns or a rod slides in
            (wall holes, bores of parts on an axle, bushings, slider guides).
        nozzle: nozzle diameter.
        layer: layer height.
        min_wall: thinnest wall a template may have (3 perimeters).
        bed: printable volume (x, y, z).
    """

    clearance: float = 0.3
    hole_clearance: float = 0.2
    nozzle: float = 0.4
    layer: float = 0.2
    min_wall: float = 1.2
    bed: tuple[float, float, float] = (220.0, 220.0, 250.0)

    def __post_init__(self):
        for name in ("clearance", "hole_clearance", "nozzle", "layer", "min_wall"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"Printer.{name}={getattr(self, name)!r}: pass a length >= 0 mm")
        if len(self.bed) != 3 or not all(v > 0 for v in self.bed):
            raise ValueError(f"Printer.bed={self.bed!r}: pass three positive lengths (x, y, z) mm")


DEFAULT_PRINTER = Printer()


def printer_key(printer: PrinterLike) -> tuple:
    """A hashable key of a printer profile's values (for caches)."""
    return (printer.clearance, printer.hole_clearance, printer.nozzle, printer.layer,
            printer.min_wall, tuple(float(v) for v in printer.bed))


def fits_bed(size, printer: PrinterLike = DEFAULT_PRINTER) -> bool:
    """True if an (x, y, z) extent, mm, fits the bed, turned by 90 deg about z if need be
    (a diagonal placement is not tried)."""
    small, large = sorted(float(v) for v in size[:2])
    bed_small, bed_large = sorted(float(v) for v in printer.bed[:2])
    return small <= bed_small and large <= bed_large and float(size[2]) <= printer.bed[2]
