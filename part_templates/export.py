"""Exports: one STEP of named, coloured solids; an STL per printable solid lying flat; 3MFs
with every printable solid laid out on bed-sized plates.

Parts are given as ``(name, colour, shape)`` for STEP and ``(name, shape)`` for STL and 3MF,
shapes already placed (STEP) or in any pose (STL, 3MF: they are laid flat). Every shape is
deep-copied before it is named or moved: ``Pos(...) * part`` shares geometry, and shared
geometry loses its own label and colour in STEP.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Iterable
from pathlib import Path

import numpy as np
from build123d import (
    Color,
    Compound,
    GeomType,
    Plane,
    Pos,
    Shape,
    export_stl,
)
from build123d import export_step as _export_step

from part_templates.printer import DEFAULT_PRINTER, PrinterLike

FIXED_TIMESTAMP = "2000-01-01T00:00:00"  # makes STEP files byte-reproducible
STL_TOLERANCE = 0.01  # mm, linear deflection of printed meshes


def _colour(colour) -> Color:
    if isinstance(colour, Color):
        return colour
    if isinstance(colour, str):
        return Color(colour)
    return Color(*colour)


def _single(shape: Shape) -> Shape:
    """A deep copy of ``shape``, unwrapped to its solid when it holds exactly one."""
    solids = shape.solids()
    return copy.deepcopy(solids[0] if len(solids) == 1 else shape)


def _unique(names: list[str]) -> None:
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ValueError(f"part names {duplicates} repeat; give every part its own name")


def export_step(parts: Iterable[tuple[str, object, Shape]], path,
                timestamp: str = FIXED_TIMESTAMP) -> Path:
    """Write one STEP assembly with a labelled, coloured solid per part.

    Args:
        parts: (name, colour, shape) per part, placed; colour is a build123d ``Color``, a
            colour name or an (r, g, b[, a]) tuple in [0, 1].
        path: the .step file.
        timestamp: header timestamp (fixed by default so the file is byte-reproducible).

    Returns:
        The path written.
    """
    children = []
    for name, colour, shape in parts:
        solid = _single(shape)
        solid.label, solid.color = name, _colour(colour)
        children.append(solid)
    _unique([c.label for c in children])
    path = Path(path)
    assembly = Compound(children=children, label=path.stem)
    if not _export_step(assembly, path, timestamp=timestamp):
        raise RuntimeError(f"export_step: writing {path} failed")
    _canonical_step(path)
    return path


_ENTITY = re.compile(r"^#(\d+) = (.*?);$\n", re.M | re.S)
_REF = re.compile(r"#(\d+)")
_COLOUR_BLOCK = "MECHANICAL_DESIGN_GEOMETRIC_PRESENTATION_REPRESENTATION"


def _block_key(block: list[tuple[int, str]]) -> str:
    """A colour block's content with its internal references made relative."""
    local = {ident: n for n, (ident, _) in enumerate(block)}

    def ref(m):
        return f"@{local[int(m[1])]}" if int(m[1]) in local else m[0]

    return "\n".join(_REF.sub(ref, body) for _, body in block)


def _canonical_step(path: Path) -> None:
    """Make OCCT's STEP output deterministic, in place.

    OCCT numbers assembly occurrences from a process-wide counter, and writes one colour block
    (a MECHANICAL_DESIGN_GEOMETRIC_PRESENTATION_REPRESENTATION and its styles, at the end of the
    data) per part in hash order. Number the occurrences 1, 2, ... in file order, sort the
    colour blocks by content and renumber them: the same parts then give the same bytes.
    """
    counter = iter(range(1, 1 << 30))
    text = re.sub(r"NEXT_ASSEMBLY_USAGE_OCCURRENCE\('\d+'",
                  lambda _: f"NEXT_ASSEMBLY_USAGE_OCCURRENCE('{next(counter)}'",
                  path.read_text())
    matches = list(_ENTITY.finditer(text))
    entities = [(int(m[1]), m[2]) for m in matches]
    starts = [i for i, (_, body) in enumerate(entities) if body.startswith(_COLOUR_BLOCK)]
    if starts:
        blocks = [entities[a:b] for a, b in zip(starts, [*starts[1:], len(entities)],
                                                strict=True)]
        first = entities[starts[0]][0]
        moved = [entity for block in sorted(blocks, key=_block_key) for entity in block]
        new_id = {old: first + n for n, (old, _) in enumerate(moved)}

        def ref(m):
            return f"#{new_id.get(int(m[1]), int(m[1]))}"

        data = "".join(f"#{new_id.get(ident, ident)} = {_REF.sub(ref, body)};\n"
                       for ident, body in entities[:starts[0]] + moved)
        text = text[:matches[0].start()] + data + text[matches[-1].end():]
    path.write_text(text)


def lay_flat(shape: Shape) -> Shape:
    """A copy of ``shape`` lying on its largest flat face that supports it (no material below),
    that face on z = 0 and the part centred on the origin in x and y."""
    faces = sorted(shape.faces().filter_by(GeomType.PLANE), key=lambda f: -f.area)
    flat = copy.deepcopy(shape)
    for face in faces:
        plane = Plane(origin=face.center(), z_dir=-face.normal_at())
        candidate = plane.to_local_coords(flat)
        if candidate.bounding_box().min.Z >= -1e-4:
            flat = candidate
            break
    box = flat.bounding_box()
    return Pos(-box.center().X, -box.center().Y, -box.min.Z) * flat


def _file_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def export_stls(parts: Iterable[tuple[str, Shape]], folder,
                tolerance: float = STL_TOLERANCE, laid: bool = False) -> dict[str, Path]:
    """Write ``folder/<name>.stl`` per part, laid flat for printing (``laid``: the shapes lie
    flat already, as ``lay_flat`` leaves them); returns name -> path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    parts = list(parts)
    _unique([name for name, _ in parts])
    paths = {}
    for name, shape in parts:
        path = folder / f"{_file_name(name)}.stl"
        if not export_stl(shape if laid else lay_flat(shape), path, tolerance=tolerance):
            raise RuntimeError(f"export_stl: writing {path} failed")
        paths[name] = path
    return paths


def export_3mf(parts: Iterable[tuple[str, Shape]], path, printer: PrinterLike = DEFAULT_PRINTER,
               spacing: float = 5.0, tolerance: float = STL_TOLERANCE) -> dict:
    """Write a 3MF with every part laid flat and packed onto bed-sized plates (plate k moved
    along x by k (bed x + spacing)); see ``export_plates``, which also writes one 3MF per plate.

    Returns:
        {"path": str, "parts": int, "plates": [{"plate", "parts": [names]}], "left_out":
        [names too big for the bed], "fits_bed": bool (every part is on a plate)}.
    """
    parts = list(parts)
    _unique([name for name, _ in parts])
    meshes = {name: mesh_of(lay_flat(shape), tolerance) for name, shape in parts}
    path = Path(path)
    layout = export_plates(meshes, path.parent, printer, spacing, name=path.name, plates=False)
    layout.pop("fit")
    return {"path": str(path), **layout}


def mesh_of(shape: Shape, tolerance: float = STL_TOLERANCE) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3), triangles (T, 3)) of a shape, merged, through OCCT's STL writer."""
    import tempfile

    import trimesh

    with tempfile.TemporaryDirectory() as folder:
        file = Path(folder) / "part.stl"
        if not export_stl(shape, file, tolerance=tolerance):
            raise RuntimeError("export_stl: tessellating a part failed")
        mesh = trimesh.load_mesh(file)
    return np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)


# --- the bed: fit of a footprint, packing onto plates, 3MF plates ---------------------------

SCAN_STEP = 0.5  # deg, rotations tried about z when a part fits neither straight nor turned


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (H, 2) of points (P, 2), counter-clockwise (monotone chain)."""
    pts = np.unique(np.round(np.asarray(points, float)[:, :2], 6), axis=0)
    if len(pts) < 3:
        return pts

    def chain(seq):
        out: list = []
        for p in seq:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-1] - out[-2], p - out[-2]
                if ax * by - ay * bx > 0:
                    break
                out.pop()
            out.append(p)
        return out[:-1]

    return np.array(chain(pts) + chain(pts[::-1]))


def _turned(hull: np.ndarray, degrees) -> np.ndarray:
    """Extents (A, 2) of ``hull`` (H, 2) turned by each of ``degrees`` (A,) about z."""
    a = np.radians(np.atleast_1d(np.asarray(degrees, float)))
    c, s = np.cos(a)[:, None], np.sin(a)[:, None]
    x = c * hull[None, :, 0] - s * hull[None, :, 1]
    y = s * hull[None, :, 0] + c * hull[None, :, 1]
    return np.stack([np.ptp(x, axis=1), np.ptp(y, axis=1)], axis=1)


def footprint_fit(points, height: float, bed) -> dict:
    """How a part lying flat fits the bed, any rotation about z allowed.

    Args:
        points: (P, 2) or (P, 3) points of the part lying flat (x, y used), mm.
        height: its height lying flat, mm.
        bed: the printer's (x, y, z) bed, mm.

    Returns:
        {"fits": bool, "angle": deg about z that fits (the straight angle, 0 or 90, when one
        does; else the turned one with the most room), "size": [x, y] mm at that angle,
        "turned": True when only a rotation other than 0 / 90 deg fits}.
    """
    hull = _hull(points)
    bx, by = float(bed[0]), float(bed[1])
    tall = float(height) <= float(bed[2]) + 1e-6
    if len(hull) < 2:
        return {"fits": tall, "angle": 0.0, "size": [0.0, 0.0], "turned": False}
    room = np.array([bx, by]) + 1e-6

    def best(angles):
        ext = _turned(hull, angles)
        slack = np.min(room - ext, axis=1)
        k = int(np.argmax(slack))
        return float(np.asarray(angles, float)[k]), ext[k], bool(slack[k] >= 0)

    angle, ext, ok = best([0.0, 90.0])
    turned = False
    if not ok:
        edges = np.diff(np.vstack([hull, hull[:1]]), axis=0)
        candidates = np.concatenate([np.arange(0.0, 180.0, SCAN_STEP),
                                     np.degrees(np.arctan2(edges[:, 1], edges[:, 0])) % 180])
        angle, ext, ok = best(candidates)
        turned = ok
    return {"fits": bool(ok and tall), "angle": round(angle, 3),
            "size": [round(float(ext[0]), 3), round(float(ext[1]), 3)], "turned": turned}


def _upright(hull: np.ndarray) -> float:
    """The rotation (deg) giving the hull its smallest axis-aligned rectangle (0 if that is
    within 1 % of the unturned one)."""
    edges = np.diff(np.vstack([hull, hull[:1]]), axis=0)
    angles = np.concatenate([[0.0], -np.degrees(np.arctan2(edges[:, 1], edges[:, 0])) % 90])
    area = np.prod(_turned(hull, angles), axis=1)
    k = int(np.argmin(area))
    return 0.0 if area[k] > 0.99 * area[0] else float(angles[k])


def _place(hull: np.ndarray, angle: float, corner) -> tuple[float, float]:
    """The translation putting ``hull`` turned by ``angle`` with its box's low corner at
    ``corner`` (2,)."""
    a = np.radians(angle)
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    low = (hull @ R.T).min(axis=0)
    return float(corner[0] - low[0]), float(corner[1] - low[1])


def _window_free(occupied: np.ndarray, ch: int, cw: int) -> np.ndarray:
    """(ny - ch + 1, nx - cw + 1) bool: the ch x cw cell windows with nothing in them."""
    ny, nx = occupied.shape
    if ch > ny or cw > nx:
        return np.zeros((0, 0), bool)
    S = np.zeros((ny + 1, nx + 1), np.int64)
    S[1:, 1:] = np.cumsum(np.cumsum(occupied, axis=0), axis=1)
    total = S[ch:, cw:] - S[:-ch, cw:] - S[ch:, :-cw] + S[:-ch, :-cw]
    return total == 0


def pack_plates(items: dict, bed, gap: float = 6.0, cell: float = 1.0,
                edge: float | None = None) -> list[list[dict]]:
    """Lay parts onto as few bed-sized plates as a bottom-left raster packer finds.

    Every part is packed by its footprint's rectangle, ``gap`` from its neighbours and
    ``edge`` (default ``gap``) from the bed's edges: PrusaSlicer's command line arranges a
    plate again (without turning parts) and fails on a plate packed to its edges; a part too
    wide for the edges goes alone on a plate. A part that fits only turned (a long axle laid
    diagonally) is placed by its hull on a plate of such parts only: a slicer that arranges
    the plate again (PrusaSlicer's command line does, without turning parts) could not put it
    back between others. Each plate is then centred on the bed.

    Args:
        items: name -> (P, 2) footprint points of the part lying flat (as exported), mm.
        bed: (x, y[, z]) mm.
        gap: mm between parts.
        cell: raster cell, mm.
        edge: mm from the bed's edges.

    Returns:
        plates: lists of {"name", "angle" (deg about z, applied first), "x", "y" (then this
        translation, mm), "size" [x, y] mm turned}. A part that fits no plate is left out.
    """
    bx, by = float(bed[0]), float(bed[1])
    edge = gap if edge is None else edge
    inner = edge - gap / 2  # the raster covers the bed less this; a window has gap / 2 round
    nx, ny = int((bx - 2 * inner) // cell), int((by - 2 * inner) // cell)
    origin = inner
    hulls = {n: _hull(p) for n, p in items.items()}
    plates: list[dict] = []

    def new_plate(turned=False):
        plates.append({"occupied": np.zeros((ny, nx), bool), "parts": [], "turned": turned})
        return plates[-1]

    def mark_polygon(plate, poly, grow):
        centres = origin + (np.indices((ny, nx)).transpose(1, 2, 0)[..., ::-1] + 0.5) * cell
        edges = np.diff(np.vstack([poly, poly[:1]]), axis=0)
        normals = np.column_stack([edges[:, 1], -edges[:, 0]])  # outward for ccw
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        dist = np.einsum("yxk,ek->yxe", centres, normals) - np.sum(normals * poly, axis=1)
        return np.max(dist, axis=-1) <= grow

    turned = {n: footprint_fit(h, 0.0, bed) for n, h in hulls.items()}
    diagonal = [n for n in hulls if turned[n]["turned"] and turned[n]["fits"]]
    straight = [n for n in hulls if n not in diagonal and turned[n]["fits"]]
    for name in diagonal:
        hull, angle = hulls[name], turned[name]["angle"]
        a = np.radians(angle)
        poly = hull @ np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]).T
        ext = poly.max(0) - poly.min(0)
        spare = np.array([bx, by]) - ext
        spare = np.where(spare >= 2 * edge, spare - edge, spare / 2)  # edge room if any
        low = np.minimum(edge, spare)
        placed = False
        for plate in plates + [None]:
            plate = plate or new_plate(turned=True)
            for corner in (low, (low + spare) / 2, [spare[0], low[1]], [low[0], spare[1]],
                           spare):
                shift = np.asarray(corner) - poly.min(0)
                mask = mark_polygon(plate, poly + shift, gap / 2 + 0.75 * cell)
                if not np.any(mask & plate["occupied"]):
                    plate["occupied"] |= mask
                    tx, ty = _place(hull, angle, corner)
                    plate["parts"].append({"name": name, "angle": angle, "x": tx, "y": ty,
                                           "size": [float(ext[0]), float(ext[1])]})
                    placed = True
                    break
            if placed:
                break
    rects = {}
    for name in straight:
        base = _upright(hulls[name])
        rects[name] = (base, _turned(hulls[name], base)[0])
    for name in sorted(straight, key=lambda n: (-float(np.prod(rects[n][1])), n)):
        base, (w, h) = rects[name]
        best = None
        for plate in [p for p in plates if not p["turned"]] + [None]:
            plate = plate or new_plate()
            for angle, (pw, ph) in ((base, (w, h)), (base + 90.0, (h, w))):
                if pw > bx + 1e-6 or ph > by + 1e-6:
                    continue
                cw, ch = int(np.ceil((pw + gap) / cell - 1e-9)), int(np.ceil((ph + gap) / cell
                                                                         - 1e-9))
                free = _window_free(plate["occupied"], ch, cw)
                hits = np.argwhere(free)
                if len(hits):
                    j, i = hits[0]  # lowest row, then leftmost
                    if best is None or (j + ch, i) < best[0]:
                        best = ((j + ch, i), plate, angle, (pw, ph), (i, j, cw, ch))
            if best is not None:
                break
        if best is None:  # it fits the bed, but not gap / 2 from its edges: alone, centred
            plate = new_plate()
            angle, (pw, ph) = (base, (w, h)) if w <= bx + 1e-6 and h <= by + 1e-6 else (
                base + 90.0, (h, w))
            plate["occupied"][:] = True
            tx, ty = _place(hulls[name], angle, (0.0, 0.0))
            plate["parts"].append({"name": name, "angle": angle % 360, "x": tx, "y": ty,
                                   "size": [float(pw), float(ph)]})
            continue
        _, plate, angle, (pw, ph), (i, j, cw, ch) = best
        plate["occupied"][j:j + ch, i:i + cw] = True
        tx, ty = _place(hulls[name], angle, (origin + i * cell + gap / 2,
                                             origin + j * cell + gap / 2))
        plate["parts"].append({"name": name, "angle": angle % 360, "x": tx, "y": ty,
                               "size": [float(pw), float(ph)]})
    out = []
    for plate in (p for p in plates if p["parts"]):  # a plate tried and left empty is dropped
        boxes = []
        for p in plate["parts"]:
            a = np.radians(p["angle"])
            R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
            q = hulls[p["name"]] @ R.T + [p["x"], p["y"]]
            boxes.append((q.min(0), q.max(0)))
        lo = np.min([b[0] for b in boxes], axis=0)
        hi = np.max([b[1] for b in boxes], axis=0)
        shift = (np.array([bx, by]) - (hi - lo)) / 2 - lo
        out.append([{**p, "x": round(p["x"] + shift[0], 4), "y": round(p["y"] + shift[1], 4)}
                    for p in plate["parts"]])
    return out


_CONTENT_TYPES = (
    '<?xml version="1.0" encoding="UTF-8"?>\n<Types xmlns="http://schemas.openxmlformats.org/'
    'package/2006/content-types"><Default Extension="rels" ContentType="application/vnd.'
    'openxmlformats-package.relationships+xml"/><Default Extension="model" ContentType='
    '"application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/><Default Extension="config" '
    'ContentType="text/plain"/></Types>')
_RELS = (
    '<?xml version="1.0" encoding="UTF-8"?>\n<Relationships xmlns="http://schemas.openxmlformats'
    '.org/package/2006/relationships"><Relationship Target="/3D/3dmodel.model" Id="rel0" Type='
    '"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>')


def _xml_name(name: str) -> str:
    return name.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")


def slicer_config(printer: PrinterLike) -> str:
    """PrusaSlicer's embedded profile (Metadata/Slic3r_PE.config) for the printer: its bed,
    height, nozzle and layer, so the slicer takes the plate on the bed it was laid out for."""
    bx, by, bz = (float(v) for v in printer.bed)
    return ("; cadtoy: the printer profile of the toy spec\n"
            f"; bed_shape = 0x0,{bx:g}x0,{bx:g}x{by:g},0x{by:g}\n"
            f"; max_print_height = {bz:g}\n"
            f"; nozzle_diameter = {float(printer.nozzle):g}\n"
            f"; layer_height = {float(printer.layer):g}\n")


def write_3mf(path, objects, printer: PrinterLike | None = None) -> Path:
    """Write a 3MF (core spec, mm): one mesh object per part, placed by its build item.

    Args:
        path: the .3mf file.
        objects: (name, vertices (V, 3), triangles (T, 3), (angle deg about z, x, y)) per part;
            the mesh lies flat (z >= 0), it is turned about z then moved by (x, y).
        printer: when given, its bed and nozzle are embedded for PrusaSlicer.

    Returns:
        The path written.
    """
    import zipfile

    resources, items = [], []
    for k, (name, V, F, (angle, x, y)) in enumerate(objects, start=1):
        V = np.asarray(V, float)
        F = np.asarray(F, np.int64)
        vertices = "".join(f'<vertex x="{a:.4f}" y="{b:.4f}" z="{c:.4f}"/>'
                           for a, b, c in V.tolist())
        triangles = "".join(f'<triangle v1="{a}" v2="{b}" v3="{c}"/>' for a, b, c in F.tolist())
        resources.append(f'<object id="{k}" name="{_xml_name(name)}" type="model"><mesh>'
                         f'<vertices>{vertices}</vertices><triangles>{triangles}</triangles>'
                         '</mesh></object>')
        c, s = np.cos(np.radians(angle)), np.sin(np.radians(angle))
        items.append(f'<item objectid="{k}" transform="{c:.9f} {s:.9f} 0 {-s:.9f} {c:.9f} 0 '
                     f'0 0 1 {x:.4f} {y:.4f} 0"/>')
    model = ('<?xml version="1.0" encoding="UTF-8"?>\n<model unit="millimeter" xml:lang="en-US" '
             'xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">'
             '<metadata name="Application">cadtoy</metadata>'
             f'<resources>{"".join(resources)}</resources><build>{"".join(items)}</build>'
             '</model>')
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        for member, text in (("[Content_Types].xml", _CONTENT_TYPES), ("_rels/.rels", _RELS),
                             ("3D/3dmodel.model", model)):
            archive.writestr(zipfile.ZipInfo(member, (2000, 1, 1, 0, 0, 0)), text,
                             zipfile.ZIP_DEFLATED)
        if printer is not None:
            archive.writestr(zipfile.ZipInfo("Metadata/Slic3r_PE.config", (2000, 1, 1, 0, 0, 0)),
                             slicer_config(printer), zipfile.ZIP_DEFLATED)
    return path


def export_plates(meshes: dict, folder, printer: PrinterLike = DEFAULT_PRINTER,
                  gap: float = 6.0, name: str = "toy.3mf", plates: bool = True) -> dict:
    """Pack parts lying flat onto bed-sized plates and write them.

    ``folder/<name>`` holds every part, plate k (from 0) moved along x by k (bed x + gap), as
    PrusaSlicer 2.9's multiple beds; ``folder/plates/plate-<k>.3mf`` (k from 1) holds one
    plate each, which any slicer takes as it is. Parts that fit no bed are left out.

    Args:
        meshes: name -> (vertices (V, 3), triangles (T, 3)) lying flat (z >= 0), mm.
        folder: output folder.
        printer: the printer profile (its bed).
        gap: mm between parts.

    Returns:
        {"parts": int placed, "plates": [{"plate", "file", "parts": [names], "extent"}],
        "left_out": [names], "fits_bed": bool (nothing left out), "fit": name ->
        ``footprint_fit``}. ``plates=False`` writes ``folder/<name>`` only.
    """
    folder, plates_too = Path(folder), plates
    _unique(list(meshes))
    fit = {n: footprint_fit(V, float(np.ptp(np.asarray(V)[:, 2])) if len(V) else 0.0,
                            printer.bed) for n, (V, _) in meshes.items()}
    left_out = sorted(n for n, f in fit.items() if not f["fits"])
    plates = pack_plates({n: np.asarray(V)[:, :2] for n, (V, _) in meshes.items()
                          if n not in left_out}, printer.bed, gap)
    pitch = float(printer.bed[0]) + gap
    everything, report = [], []
    for k, plate in enumerate(plates):
        objects = [(p["name"], *meshes[p["name"]], (p["angle"], p["x"], p["y"]))
                   for p in plate]
        file = f"plates/plate-{k + 1}.3mf" if plates_too else None
        if file:
            write_3mf(folder / file, objects, printer)
        everything += [(n, V, F, (a, x + k * pitch, y)) for n, V, F, (a, x, y) in objects]
        report.append({"plate": k + 1, "file": file, "parts": [p["name"] for p in plate]})
    write_3mf(folder / name, everything, printer)
    return {"parts": len(everything), "plates": report, "left_out": left_out,
            "fits_bed": not left_out, "fit": fit}
