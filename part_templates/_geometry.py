"""Shared helpers: parameter checks, polyline prisms, axle bores and hubs, slots and bars.

Conventions: lengths mm, angles degrees (the CAD boundary). Flat parts lie in the XY plane with
their mid-plane at z = 0; parts that turn on an axle turn about +Z through the origin.
"""

from __future__ import annotations

import numpy as np
from build123d import (
    Align,
    Circle,
    Cylinder,
    Face,
    Part,
    Pos,
    Rectangle,
    Rot,
    SlotCenterToCenter,
    Vector,
    Wire,
    extrude,
)

from part_templates.printer import PrinterLike


def require(ok: bool, message: str) -> None:
    """Raise ``ValueError(message)`` unless ``ok``; the message says what to change."""
    if not ok:
        raise ValueError(message)


def require_positive(owner: str, **values: float) -> None:
    """Check that every named length is a finite number > 0."""
    for name, value in values.items():
        require(bool(np.isfinite(value)) and value > 0,
                f"{owner}: {name}={value!r}; pass a length > 0 mm")


def check_wall(owner: str, what: str, wall: float, printer: PrinterLike, fix: str) -> None:
    """Refuse a designed wall thinner than ``printer.min_wall``; ``fix`` says how to thicken it."""
    require(wall >= printer.min_wall - 1e-9,
            f"{owner}: the wall {what} is {wall:.2f} mm, below min_wall {printer.min_wall} mm; "
            f"{fix}")


def polygon_ccw(points, owner: str) -> np.ndarray:
    """Validate a closed polyline and return it counter-clockwise.

    Args:
        points: (M, 2) float vertices, mm, M >= 3; a repeated closing vertex is dropped.
        owner: name used in error messages.

    Returns:
        (M, 2) float, counter-clockwise, without the closing vertex.
    """
    poly = np.asarray(points, dtype=float)
    require(poly.ndim == 2 and poly.shape[1] == 2,
            f"{owner}: profile has shape {poly.shape}; pass an (M, 2) array of x, y in mm")
    require(bool(np.isfinite(poly).all()), f"{owner}: profile has NaN or inf; pass finite mm")
    if len(poly) > 1 and np.allclose(poly[0], poly[-1]):
        poly = poly[:-1]
    require(len(poly) >= 3, f"{owner}: profile has {len(poly)} vertices; pass at least 3")
    x, y = poly.T
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    require(abs(area) > 1e-9, f"{owner}: profile encloses no area; pass a closed outline")
    poly = poly if area > 0 else poly[::-1]
    require(not _self_intersects(poly),
            f"{owner}: profile crosses itself; pass a simple (non-self-intersecting) outline")
    return poly


def _self_intersects(poly: np.ndarray) -> bool:
    """True if two non-adjacent edges of the closed polygon (M, 2) cross or touch."""
    a, b = poly, np.roll(poly, -1, axis=0)
    m = len(poly)

    def orient(p, q, r):
        return np.sign((q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1])
                       - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0]))

    for i in range(m - 2):
        j = np.arange(i + 2, m if i > 0 else m - 1)
        if len(j) == 0:
            continue
        o1 = orient(a[i], b[i], a[j])
        o2 = orient(a[i], b[i], b[j])
        o3 = orient(a[j], b[j], a[i])
        o4 = orient(a[j], b[j], b[i])
        if np.any((o1 * o2 < 0) & (o3 * o4 < 0)):
            return True
    return False


def boundary_distance(poly: np.ndarray, point=(0.0, 0.0)) -> float:
    """Smallest distance from ``point`` (2,) to the edges of the closed polygon (M, 2), mm."""
    a = poly - np.asarray(point, dtype=float)
    d = np.roll(a, -1, axis=0) - a
    t = np.clip(-np.sum(a * d, axis=1) / np.maximum(np.sum(d * d, axis=1), 1e-300), 0.0, 1.0)
    return float(np.min(np.linalg.norm(a + t[:, None] * d, axis=1)))


def contains_origin(poly: np.ndarray) -> bool:
    """True if the origin lies strictly inside the closed polygon (M, 2) (winding number)."""
    ang = np.arctan2(poly[:, 1], poly[:, 0])
    turn = np.angle(np.exp(1j * (np.roll(ang, -1) - ang)))
    return abs(float(np.sum(turn))) > np.pi


def prism(poly: np.ndarray, thickness: float) -> Part:
    """Extrude a CCW polygon (M, 2) to a prism of ``thickness`` centred on z = 0."""
    wire = Wire.make_polygon([Vector(float(x), float(y), 0.0) for x, y in poly], close=True)
    return extrude(Face(wire), amount=thickness / 2, both=True)


def rotate_points(points: np.ndarray, degrees: float) -> np.ndarray:
    """Rotate (M, 2) points counter-clockwise about the origin by ``degrees``."""
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return np.asarray(points, dtype=float) @ np.array([[c, s], [-s, c]])


def check_axle(owner: str, axle_diameter: float, axle_flat: float) -> None:
    """Validate an axle diameter and its D-flat depth."""
    require_positive(owner, axle_diameter=axle_diameter)
    require(0 <= axle_flat < axle_diameter / 4,
            f"{owner}: axle_flat={axle_flat!r}; pass a D-flat depth in [0, axle_diameter/4) mm "
            f"(0 for a round bore)")


def bore_diameter(axle_diameter: float, printer: PrinterLike) -> float:
    """Diameter of a hole an axle turns in or a part slips on: axle + hole_clearance, mm."""
    return axle_diameter + printer.hole_clearance


def axle_bore(axle_diameter: float, axle_flat: float, length: float,
              printer: PrinterLike) -> Part:
    """Cutter for a bore along Z centred on z = 0: round, or D-shaped with its flat facing +Y.

    The bore is ``axle_diameter + hole_clearance`` across; the flat sits ``hole_clearance / 2``
    outside the axle's own flat (which is ``axle_flat`` deep), so a D-flat axle keys the part.
    """
    radius = bore_diameter(axle_diameter, printer) / 2
    sketch = Circle(radius)
    if axle_flat > 0:
        flat_y = axle_diameter / 2 - axle_flat + printer.hole_clearance / 2
        sketch = sketch - Pos(0, flat_y + radius) * Rectangle(4 * radius, 2 * radius)
    return extrude(sketch, amount=length / 2, both=True)


def hub_radius(axle_diameter: float, set_screw: float, printer: PrinterLike) -> float:
    """Outer radius of a set-screw hub around an axle bore, mm."""
    return bore_diameter(axle_diameter, printer) / 2 + max(2 * printer.min_wall, 1.5 * set_screw)


def hub_height(set_screw: float, printer: PrinterLike) -> float:
    """Height of a set-screw hub above the part's face, mm."""
    return set_screw + 2 * max(printer.min_wall, 2.0)


def mount_on_axle(body: Part, thickness: float, axle_diameter: float, axle_flat: float,
                  set_screw: float, printer: PrinterLike) -> Part:
    """Cut the axle bore through ``body`` (mid-plane z = 0) and, if ``set_screw`` > 0, add a hub.

    The hub stands on the +Z face with a radial tap hole of diameter ``set_screw`` (2.5 for an
    M3 screw) facing +Y, so the screw bears on the axle's flat.
    """
    if set_screw > 0:
        radius, height = hub_radius(axle_diameter, set_screw, printer), hub_height(
            set_screw, printer)
        hub = Pos(0, 0, thickness / 2) * Cylinder(radius, height, align=(Align.CENTER,
                                                                          Align.CENTER,
                                                                          Align.MIN))
        screw = Pos(0, radius / 2, thickness / 2 + height / 2) * Rot(90, 0, 0) * Cylinder(
            set_screw / 2, radius + 1.0)
        body = body + hub - screw
        length = 2 * (thickness + height) + 2
    else:
        length = thickness + 2
    return body - axle_bore(axle_diameter, axle_flat, length, printer)


def slot(center_separation: float, width: float, thickness: float, at=(0.0, 0.0),
         angle: float = 0.0) -> Part:
    """A stadium prism (cutter or body) along X rotated by ``angle`` degrees, centred at ``at``.

    ``center_separation`` is between the centres of the two round ends (>= 0).
    """
    if center_separation <= 1e-9:
        sketch = Circle(width / 2)
    else:
        sketch = SlotCenterToCenter(center_separation, width)
    return Pos(at[0], at[1], 0) * Rot(0, 0, float(angle)) * extrude(sketch, amount=thickness / 2,
                                                             both=True)


def bar(length: float, width: float, thickness: float) -> Part:
    """A stadium bar from (0, 0) to (length, 0) with round ends of diameter ``width``."""
    return slot(length, width, thickness, at=(length / 2, 0.0))
