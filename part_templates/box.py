"""The assembly box as separate printable panels, built in world coordinates (TOYSPEC frame:
x along the main axis, y up, z toward the viewer) inside the spec's box.

The floor spans the whole box at its bottom; the left/right walls (perpendicular to x, carrying
the driving axes) and the back/front walls stand on it; the top plate's top face is the box top
(the feature base). Auxiliary walls hold the ends of partial axes. Panels are butt-joined:
glue them, or screw through the floor. Holes for turning axles are axle + hole_clearance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from build123d import Align, BasePartObject, Box, Cylinder, Location, Part, Plane, Pos, Rot

from part_templates._geometry import check_wall, require, require_positive, slot
from part_templates.printer import DEFAULT_PRINTER, PrinterLike

# side -> (normal axis, inward sign, the two in-plane axes used by its holes)
_SIDES = {"left": (0, 1, (1, 2)), "right": (0, -1, (1, 2)), "back": (2, 1, (0, 1)),
          "front": (2, -1, (0, 1)), "floor": (1, 1, (0, 2))}
_TO_AXIS = (Rot(0, 90, 0), Rot(90, 0, 0), Rot(0, 0, 0))  # +Z onto x, y, z


def _cylinder(axis: int, radius: float, length: float, start) -> Part:
    """A cylinder along world ``axis`` from ``start`` (3,) for ``length`` (either sign)."""
    centre = np.asarray(start, dtype=float)
    centre[axis] += length / 2
    return Pos(*centre) * _TO_AXIS[axis] * Cylinder(radius, abs(length))


def _block(lo, hi) -> Part:
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    return Pos(*(lo + hi) / 2) * Box(*(hi - lo))


def _check_box(owner: str, box_min, box_size, thickness: float):
    box_min = np.asarray(box_min, dtype=float)
    box_size = np.asarray(box_size, dtype=float)
    require(box_min.shape == (3,) and box_size.shape == (3,),
            f"{owner}: pass box_min and box_size as three numbers (x, y, z) mm")
    require(bool(np.all(box_size > 4 * thickness)),
            f"{owner}: box_size={box_size.tolist()} is too small for {thickness:g} mm panels; "
            f"pass every size > {4 * thickness:g} mm")
    return box_min, box_size


def _panel_extent(side: str, box_min, box_size, thickness: float):
    """(lo, hi) corners of a panel, mm."""
    lo, hi = box_min.copy(), box_min + box_size
    if side == "floor":
        hi[1] = lo[1] + thickness
        return lo, hi
    lo[1], hi[1] = lo[1] + thickness, hi[1] - thickness  # between floor and top plate
    axis, inward, _ = _SIDES[side]
    if inward > 0:
        hi[axis] = lo[axis] + thickness
    else:
        lo[axis] = hi[axis] - thickness
    if side in ("back", "front"):  # between the left and right walls
        lo[0], hi[0] = lo[0] + thickness, hi[0] - thickness
    return lo, hi


class BoxWall(BasePartObject):
    """One panel of the box (floor or wall) with axle holes and optional bearing bosses.

    Args:
        side: "left" (x = min), "right" (x = max), "back" (z = min), "front" (z = max) or
            "floor" (y = min).
        box_min, box_size: the spec's box, world, mm.
        thickness: panel thickness, mm.
        holes: (u, v, axle_diameter) per axle, world coordinates in the panel's plane: (y, z)
            for left/right, (x, y) for back/front, (x, z) for the floor; mm.
        boss_length: bearing bosses standing this far into the box around each hole, mm (0:
            none); a boss lengthens the bearing of an axle in a thin wall.
        boss_wall: boss wall around the hole, mm.
        printer: printer profile.

    Attributes:
        side; ``hole_diameters``: as cut, mm; ``extent``: ((x, y, z) min, max) of the plate,
        mm; ``wall``: thinnest designed wall, mm.
    """

    def __init__(self, side: str, box_min=(0.0, 0.0, 0.0), box_size=(160.0, 80.0, 100.0),
                 thickness: float = 3.0, holes=(), boss_length: float = 0.0,
                 boss_wall: float = 2.4, printer: PrinterLike = DEFAULT_PRINTER):
        owner = "BoxWall"
        require(side in _SIDES, f"{owner}: side={side!r}; pass one of {sorted(_SIDES)}")
        require_positive(owner, thickness=thickness)
        require(boss_length >= 0, f"{owner}: boss_length={boss_length!r}; pass >= 0 mm")
        box_min, box_size = _check_box(owner, box_min, box_size, thickness)
        check_wall(owner, "thickness", thickness, printer, "pass a thicker panel")
        lo, hi = _panel_extent(side, box_min, box_size, thickness)
        self.side = side
        self.extent = (tuple(lo), tuple(hi))
        axis, inward, (iu, iv) = _SIDES[side]
        face = lo[axis] if inward < 0 else hi[axis]  # the inner face
        body, cuts, walls = _block(lo, hi), [], [thickness]
        self.hole_diameters = []
        needed = max(printer.min_wall, boss_wall if boss_length > 0 else 0.0)
        for u, v, axle in holes:
            hole = axle + printer.hole_clearance
            margin = min(u - lo[iu], hi[iu] - u, v - lo[iv], hi[iv] - v) - hole / 2
            require(margin >= needed,
                    f"{owner} {side}: the hole at ({u:g}, {v:g}) for a Ø{axle:g} axle is "
                    f"{margin:.2f} mm from the panel's edge (needs {needed:g}); move the axle "
                    f"inward")
            walls.append(margin)
            at = np.zeros(3)
            at[iu], at[iv], at[axis] = u, v, lo[axis] - boss_length - 1
            cuts.append(_cylinder(axis, hole / 2, thickness + 2 * boss_length + 2, at))
            if boss_length > 0:
                at[axis] = face
                body = body + _cylinder(axis, hole / 2 + boss_wall, inward * boss_length, at)
                walls.append(boss_wall)
            self.hole_diameters.append(hole)
        self.wall = min(walls)
        check_wall(owner, "of the bearing bosses", boss_wall, printer, "pass a thicker boss_wall")
        super().__init__(body - cuts if cuts else body)


class AuxiliaryWall(BasePartObject):
    """A partial wall across the box at ``x`` that holds the hanging ends of partial axes: it
    stands on the floor on a foot and reaches ``margin`` above and beside its holes.

    Args:
        x: world x of the wall's mid-plane, mm.
        holes: (y, z, axle_diameter) per axle, world, mm.
        box_min, box_size: the spec's box, world, mm.
        thickness: wall (and foot) thickness, mm; the floor is assumed this thick too.
        margin: material above and beside the outermost holes, mm.
        foot: length of the foot along x (centred on the wall), mm.
        printer: printer profile.

    Attributes:
        hole_diameters; ``extent``: ((x, y, z) min, max) of the wall, mm; ``wall``.
    """

    def __init__(self, x: float, holes, box_min=(0.0, 0.0, 0.0),
                 box_size=(160.0, 80.0, 100.0), thickness: float = 3.0, margin: float = 8.0,
                 foot: float = 16.0, printer: PrinterLike = DEFAULT_PRINTER):
        owner = "AuxiliaryWall"
        require_positive(owner, thickness=thickness, margin=margin, foot=foot)
        require(len(holes) >= 1, f"{owner}: pass at least one (y, z, axle_diameter) hole")
        box_min, box_size = _check_box(owner, box_min, box_size, thickness)
        check_wall(owner, "thickness", thickness, printer, "pass a thicker wall")
        box_max = box_min + box_size
        require(box_min[0] + thickness + foot / 2 <= x <= box_max[0] - thickness - foot / 2,
                f"{owner}: x={x!r} puts the foot into a side wall; pass x in "
                f"[{box_min[0] + thickness + foot / 2:g}, {box_max[0] - thickness - foot / 2:g}]")
        holes = np.asarray(holes, dtype=float).reshape(-1, 3)
        floor_top = box_min[1] + thickness
        lo = np.array([x - thickness / 2, floor_top,
                       max(box_min[2] + thickness, holes[:, 1].min() - margin)])
        hi = np.array([x + thickness / 2, min(box_max[1] - thickness, holes[:, 0].max() + margin),
                       min(box_max[2] - thickness, holes[:, 1].max() + margin)])
        self.extent = (tuple(lo), tuple(hi))
        body = _block(lo, hi) + _block([x - foot / 2, floor_top, lo[2]],
                                       [x + foot / 2, floor_top + thickness, hi[2]])
        cuts, walls = [], [thickness]
        self.hole_diameters = []
        for y, z, axle in holes:
            hole = axle + printer.hole_clearance
            margin_left = min(y - floor_top - thickness, hi[1] - y, z - lo[2], hi[2] - z) - (
                hole / 2)
            require(margin_left >= printer.min_wall,
                    f"{owner}: the hole at (y={y:g}, z={z:g}) is {margin_left:.2f} mm from the "
                    f"wall's edge or foot; move the axle or the box walls")
            walls.append(margin_left)
            cuts.append(_cylinder(0, hole / 2, thickness + 2, (lo[0] - 1, y, z)))
            self.hole_diameters.append(hole)
        self.wall = min(walls)
        super().__init__(body - cuts)


@dataclass(frozen=True)
class Cutout:
    """A cut-out in the top plate, at world (x, z).

    ``kind`` and ``size``:
        "hole": size = diameter of what passes (shaft, rod); cut size + 2 * clearance.
        "bushing": size = rod diameter; bore size + hole_clearance with an integral guide tube
            below the plate (a round rod slides or turns in it).
        "square_bushing": size = side of a square rod (one that must not turn).
        "slot": size = (length, width) of the region a moving part sweeps (a lever, a
            connector); cut a stadium 2 * clearance larger, ``angle`` degrees from +x toward +z.
        "rect": size = (x, z) extent of a passing part; cut 2 * clearance larger, rotated the
            same way.
    """

    x: float
    z: float
    kind: str
    size: float | tuple[float, float]
    angle: float = 0.0


_KINDS = ("hole", "bushing", "square_bushing", "slot", "rect")


class TopPlate(BasePartObject):
    """The top plate (feature base): its top face is the box top; cut-outs let shafts, rods and
    levers through, bushings guide follower rods.

    Args:
        box_min, box_size: the spec's box, world, mm.
        thickness: plate thickness, mm.
        cutouts: ``Cutout`` records or (x, z, kind, size[, angle]) tuples.
        bushing_length: length of integral guide tubes below the plate, mm.
        bushing_wall: their wall, mm.
        printer: printer profile.

    Attributes:
        cutouts: the ``Cutout`` records; ``plane``: the plan frame (X = world x, Y = world z,
        Z = depth below the top face); ``wall``: thinnest designed wall, mm.
    """

    def __init__(self, box_min=(0.0, 0.0, 0.0), box_size=(160.0, 80.0, 100.0),
                 thickness: float = 3.0, cutouts=(), bushing_length: float = 10.0,
                 bushing_wall: float = 2.4, printer: PrinterLike = DEFAULT_PRINTER):
        owner = "TopPlate"
        require_positive(owner, thickness=thickness, bushing_length=bushing_length)
        box_min, box_size = _check_box(owner, box_min, box_size, thickness)
        check_wall(owner, "thickness", thickness, printer, "pass a thicker plate")
        check_wall(owner, "of the bushings", bushing_wall, printer, "pass a thicker "
                   "bushing_wall")
        top = box_min[1] + box_size[1]
        self.plane = Plane(origin=(0, top, 0), x_dir=(1, 0, 0), z_dir=(0, -1, 0))
        self.cutouts = tuple(c if isinstance(c, Cutout) else Cutout(*c) for c in cutouts)
        lo, hi = box_min[[0, 2]], (box_min + box_size)[[0, 2]]
        plate = Pos((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, thickness / 2) * Box(
            hi[0] - lo[0], hi[1] - lo[1], thickness)
        tubes, cuts, walls = [], [], [thickness, bushing_wall]
        depth = thickness + bushing_length
        for c in self.cutouts:
            require(c.kind in _KINDS, f"{owner}: cut-out kind {c.kind!r}; pass one of {_KINDS}")
            at = Pos(c.x, c.z, 0) * Rot(0, 0, float(c.angle))
            if c.kind in ("slot", "rect"):
                length, width = c.size
                length, width = length + 2 * printer.clearance, width + 2 * printer.clearance
                extent = (length, width)
                cut = (slot(max(length - width, 0.0), width, 2 * depth + 2) if c.kind == "slot"
                       else Box(length, width, 2 * depth + 2))
            elif c.kind == "hole":
                extent = (c.size + 2 * printer.clearance,) * 2
                cut = Cylinder(extent[0] / 2, 2 * depth + 2)
            else:
                bore = c.size + printer.hole_clearance
                outer = bore + 2 * bushing_wall
                extent = (outer, outer)
                up = (Align.CENTER, Align.CENTER, Align.MIN)
                if c.kind == "bushing":
                    tubes.append(at * Cylinder(outer / 2, depth, align=up))
                    cut = Cylinder(bore / 2, 2 * depth + 2)
                else:
                    tubes.append(at * Box(outer, outer, depth, align=up))
                    cut = Box(bore, bore, 2 * depth + 2)
            radius = float(np.hypot(*extent)) / 2
            edge = min(c.x - lo[0], hi[0] - c.x, c.z - lo[1], hi[1] - c.z) - radius
            require(edge >= printer.min_wall,
                    f"{owner}: cut-out {c.kind} at (x={c.x:g}, z={c.z:g}) comes within "
                    f"{edge:.2f} mm of the plate's edge; move it inward")
            walls.append(edge)
            cuts.append(at * cut)
        self.wall = min(walls)
        body = plate + tubes if tubes else plate
        super().__init__(Location(self.plane) * (body - cuts if cuts else body))


def box_panels(box_min=(0.0, 0.0, 0.0), box_size=(160.0, 80.0, 100.0), thickness: float = 3.0,
               left_holes=(), right_holes=(), cutouts=(), boss_length: float = 0.0,
               printer: PrinterLike = DEFAULT_PRINTER) -> dict[str, Part]:
    """The six panels of a box: floor, left, right, back, front and top (name -> part).

    ``left_holes`` / ``right_holes`` are (y, z, axle_diameter) for axles reaching each side wall;
    ``cutouts`` go to the ``TopPlate``.
    """
    holes = {"left": left_holes, "right": right_holes}
    panels = {side: BoxWall(side, box_min, box_size, thickness, holes.get(side, ()),
                            boss_length, printer=printer)
              for side in ("floor", "left", "right", "back", "front")}
    panels["top"] = TopPlate(box_min, box_size, thickness, cutouts, printer=printer)
    return panels


# --- panels larger than the bed: pieces joined by dovetails --------------------------------

JOINT_DEPTH = 8.0  # mm, how far a dovetail reaches across its cut
JOINT_NECK = 10.0  # mm, its width at the cut
JOINT_HEAD = 14.0  # mm, its width at the far end (wider: the joint locks along the cut)


@dataclass(frozen=True)
class Cut:
    """A cut across a panel, perpendicular to world ``axis`` (0 x, 1 y, 2 z) at ``at`` mm,
    with dovetail tabs centred at ``tabs`` (mm along the panel's other in-plane axis). The
    tabs stand out of the low side (coordinates below ``at``) into the high side."""

    axis: int
    at: float
    tabs: tuple[float, ...] = ()


def dovetail_line(at: float, tabs, lo: float, hi: float, depth: float = JOINT_DEPTH,
                  neck: float = JOINT_NECK, head: float = JOINT_HEAD) -> np.ndarray:
    """(P, 2) polyline (across, along) of a cut at ``at`` from ``lo`` to ``hi`` along it, with
    a dovetail at each of ``tabs``; the low side is on its left."""
    pts = [(at, lo)]
    for t in sorted(tabs):
        pts += [(at, t - neck / 2), (at + depth, t - head / 2), (at + depth, t + head / 2),
                (at, t + neck / 2)]
    pts.append((at, hi))
    return np.array(pts, float)


def offset_line(line: np.ndarray, distance: float) -> np.ndarray:
    """The polyline (P, 2) moved ``distance`` to its right (the high side), mitred."""
    d = np.diff(line, axis=0)
    u = d / np.linalg.norm(d, axis=1, keepdims=True)
    n = np.column_stack([u[:, 1], -u[:, 0]])  # right-hand normals
    out = [line[0] + distance * n[0]]
    for i in range(1, len(line) - 1):
        p1, p2 = line[i] + distance * n[i - 1], line[i] + distance * n[i]
        a = np.column_stack([u[i - 1], -u[i]])
        if abs(np.linalg.det(a)) < 1e-9:
            out.append(p2)
            continue
        s = np.linalg.solve(a, p2 - p1)
        out.append(p1 + s[0] * u[i - 1])
    out.append(line[-1] + distance * n[-1])
    return np.array(out)


def _low_side(cut: Cut, other: int, normal: int, lo, hi, distance: float) -> Part:
    """The prism (through the whole panel) on the low side of ``cut``, its boundary moved
    ``distance`` toward the high side (negative: away from it)."""
    from build123d import Face, Vector, Wire, extrude

    pad = 10.0
    line = dovetail_line(cut.at, cut.tabs, lo[other] - pad, hi[other] + pad)
    q = offset_line(line, distance)
    ring = np.vstack([q, [[lo[cut.axis] - pad, hi[other] + pad],
                          [lo[cut.axis] - pad, lo[other] - pad]]])
    points = []
    for s, t in ring:
        p = np.zeros(3)
        p[cut.axis], p[other], p[normal] = s, t, lo[normal] - pad
        points.append(Vector(*p))
    face = Face(Wire.make_polygon(points, close=True))
    direction = np.zeros(3)
    direction[normal] = 1.0
    return extrude(face, amount=float(hi[normal] - lo[normal]) + 2 * pad,
                   dir=tuple(direction))


def split_panel(panel: Part, cuts, normal: int, printer: PrinterLike = DEFAULT_PRINTER
                ) -> list[Part]:
    """A flat panel (a box wall, the floor, the top plate with its tubes) cut into pieces
    joined by dovetails, in world coordinates.

    Each dovetail is a jigsaw key through the panel's thickness (it prints flat with the
    piece): ``JOINT_NECK`` wide at the cut, ``JOINT_HEAD`` at its end ``JOINT_DEPTH`` across.
    Mating faces are ``printer.clearance / 2`` apart (the socket is a clearance wider than
    its tab); glue the joint.

    Args:
        panel: the panel, placed.
        cuts: ``Cut`` records (any of the two in-plane axes; a grid when both are used).
        normal: the world axis of the panel's thickness.
        printer: printer profile.

    Returns:
        The pieces, low to high along the first cut axis (then the second).
    """
    cuts = [c if isinstance(c, Cut) else Cut(*c) for c in cuts]
    box = panel.bounding_box()
    lo = np.array([box.min.X, box.min.Y, box.min.Z])
    hi = np.array([box.max.X, box.max.Y, box.max.Z])
    g = printer.clearance / 4  # each side's boundary moves this far: c / 2 between them
    axes = sorted({c.axis for c in cuts})
    require(all(a != normal for a in axes), "split_panel: a cut must cross the panel's plane")
    cells_per_axis = []
    for axis in axes:
        other = 3 - axis - normal
        line = sorted((c for c in cuts if c.axis == axis), key=lambda c: c.at)
        cells = []
        for i in range(len(line) + 1):
            keep = _low_side(line[i], other, normal, lo, hi, -g) if i < len(line) else None
            drop = _low_side(line[i - 1], other, normal, lo, hi, g) if i > 0 else None
            cells.append((keep, drop))
        cells_per_axis.append(cells)
    pieces = []
    combos = [[]]
    for cells in cells_per_axis:
        combos = [c + [cell] for c in combos for cell in cells]
    for combo in combos:
        piece = panel
        for keep, drop in combo:
            if keep is not None:
                piece = piece & keep
            if drop is not None:
                piece = piece - drop
        pieces.append(Part(piece.wrapped) if not isinstance(piece, Part) else piece)
    return pieces
