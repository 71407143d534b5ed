"""Exports: one STEP of named, coloured solids; an STL per printable solid lying flat; a 3MF
with every printable solid laid out on the bed.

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

from build123d import (
    Color,
    Compound,
    GeomType,
    Mesher,
    Plane,
    Pos,
    Shape,
    export_stl,
    pack,
)
from build123d import export_step as _export_step

from part_templates.printer import DEFAULT_PRINTER, PrinterLike, fits_bed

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
                tolerance: float = STL_TOLERANCE) -> dict[str, Path]:
    """Write ``folder/<name>.stl`` per part, laid flat for printing; returns name -> path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    parts = list(parts)
    _unique([name for name, _ in parts])
    paths = {}
    for name, shape in parts:
        path = folder / f"{_file_name(name)}.stl"
        if not export_stl(lay_flat(shape), path, tolerance=tolerance):
            raise RuntimeError(f"export_stl: writing {path} failed")
        paths[name] = path
    return paths


def bed_layout(parts: Iterable[tuple[str, Shape]], spacing: float = 5.0) -> list[Shape]:
    """Every part laid flat and packed in the XY plane from the origin, labelled by name."""
    flat = []
    for name, shape in parts:
        part = lay_flat(shape)
        part.label = name
        flat.append(part)
    return list(pack(flat, padding=spacing, align_z=True))


def export_3mf(parts: Iterable[tuple[str, Shape]], path, printer: PrinterLike = DEFAULT_PRINTER,
               spacing: float = 5.0, tolerance: float = STL_TOLERANCE) -> dict:
    """Write a 3MF with every part laid flat and packed on the bed.

    Returns:
        {"path": str, "parts": int, "extent": [x, y, z] mm of the layout, "fits_bed": bool}.
        Parts that do not fit one bed are still written (the slicer shows them overhanging).
    """
    parts = list(parts)
    _unique([name for name, _ in parts])
    layout = bed_layout(parts, spacing)
    box = Compound(layout).bounding_box()
    mesher = Mesher()
    for part in layout:
        mesher.add_shape(part, linear_deflection=tolerance, part_number=part.label)
    path = Path(path)
    mesher.write(str(path))
    extent = [box.size.X, box.size.Y, box.size.Z]
    return {"path": str(path), "parts": len(layout), "extent": extent,
            "fits_bed": fits_bed(extent, printer)}
