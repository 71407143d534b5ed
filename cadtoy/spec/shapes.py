"""Component shapes as frame-0 triangle meshes: primitives, mesh files (trimesh) and STEP
(build123d, imported only when a STEP file is given)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cadtoy.spec.fields import (
    MAX_MAGNITUDE,
    Problems,
    file_problem,
    join,
    mapping,
    name_text,
    number,
    one_of,
    string,
    vector,
)
from cadtoy.spec.model import Shape

MESH_SUFFIXES = (".stl", ".obj", ".ply")
STEP_SUFFIXES = (".step", ".stp")
MAX_MESH_BYTES = 256_000_000  # a binary STL of 2 million triangles is 100 MB
MAX_TRIANGLES = 2_000_000


def read_shape(p: Problems, raw: object, path: str, base_dir: Path) -> Shape | None:
    """``components[i].shape`` -> Shape, or None after recording problems."""
    raw = mapping(p, raw, path, optional=("mesh", "box", "cylinder", "sphere"))
    if raw is None:
        return None
    kind = one_of(p, raw, path, ("mesh", "box", "cylinder", "sphere"))
    if kind is None:
        return None
    sub = join(path, kind)
    if kind == "mesh":
        return _mesh_file(p, raw[kind], sub, base_dir)
    fields = {"box": (("center", "size"), ()), "cylinder": (("center", "axis", "radius", "height"),
              ()), "sphere": (("center", "radius"), ())}[kind]
    spec = mapping(p, raw[kind], sub, required=fields[0])
    if spec is None or any(k not in spec for k in fields[0]):
        return None
    before = len(p.lines)
    center = vector(p, spec["center"], join(sub, "center"))
    if kind == "box":
        size = vector(p, spec["size"], join(sub, "size"), gt=0)
        if len(p.lines) > before:
            return None
        return _solid(p, sub, _primitive("box", {"center": center, "size": size}))
    radius = number(p, spec["radius"], join(sub, "radius"), gt=0)
    if kind == "sphere":
        if len(p.lines) > before:
            return None
        return _solid(p, sub, _primitive("sphere", {"center": center, "radius": radius}))
    axis = vector(p, spec["axis"], join(sub, "axis"), nonzero=True)
    height = number(p, spec["height"], join(sub, "height"), gt=0)
    if len(p.lines) > before:
        return None
    return _solid(p, sub, _primitive("cylinder", {"center": center,
                                                  "axis": axis / np.linalg.norm(axis),
                                                  "radius": radius, "height": height}))


def _solid(p: Problems, path: str, shape: Shape) -> Shape | None:
    """A primitive whose size is below the precision of its coordinates (size 1e-12 at
    1e5 mm) comes out flat or as a point: refused."""
    extent = np.ptp(shape.vertices, axis=0)
    if not np.all(extent > 0) or not _has_area(shape.vertices, shape.faces):
        p.add(path, "the shape is degenerate: its size is below the precision of its "
              "coordinates")
        return None
    return shape


def _primitive(kind: str, params: dict) -> Shape:
    import trimesh

    if kind == "box":
        m = trimesh.creation.box(extents=params["size"])
    elif kind == "sphere":
        m = trimesh.creation.icosphere(subdivisions=2, radius=params["radius"])
    else:
        m = trimesh.creation.cylinder(radius=params["radius"], height=params["height"],
                                      sections=32)
        m.apply_transform(trimesh.geometry.align_vectors([0, 0, 1], params["axis"]))
    m.apply_translation(params["center"])
    return Shape(kind, np.asarray(m.vertices, float), np.asarray(m.faces, int), params)


def _mesh_file(p: Problems, raw: object, path: str, base_dir: Path) -> Shape | None:
    name = string(p, raw, path)
    if name is None:
        return None
    shown = name_text(name)
    if "\0" in name:
        p.add(path, f"{shown}: not a valid file name")
        return None
    file = (base_dir / name).resolve()
    suffix = file.suffix.lower()
    if suffix not in MESH_SUFFIXES + STEP_SUFFIXES:
        p.add(path, f"{shown}: unsupported file type {name_text(suffix or '(none)')}, expected "
              "STL, OBJ, PLY or STEP")
        return None
    problem = file_problem(file, MAX_MESH_BYTES)
    if problem is not None:
        p.add(path, f"{shown}: {problem}")
        return None
    try:
        vertices, faces = _read_step(file) if suffix in STEP_SUFFIXES else _read_mesh(file)
    except Exception as exc:  # a corrupt file can fail anywhere inside the readers
        p.add(path, f"{shown}: cannot read mesh ({type(exc).__name__}: {str(exc)[:120]})")
        return None
    if len(faces) == 0 or len(vertices) < 3:
        p.add(path, f"{shown}: the mesh has no triangles")
        return None
    if len(faces) > MAX_TRIANGLES:
        p.add(path, f"{shown}: the mesh has {len(faces)} triangles, more than {MAX_TRIANGLES} "
              "(simplify it)")
        return None
    if faces.ndim != 2 or faces.shape[1] != 3 or faces.min() < 0 or faces.max() >= len(vertices):
        p.add(path, f"{shown}: the mesh has triangles that refer to missing vertices")
        return None
    if not np.all(np.isfinite(vertices)):
        p.add(path, f"{shown}: the mesh has non-finite vertex coordinates")
        return None
    if np.abs(vertices).max() > MAX_MAGNITUDE:
        p.add(path, f"{shown}: the mesh has coordinates beyond {MAX_MAGNITUDE:g} mm (is it in "
              "millimetres?)")
        return None
    extent = vertices.max(0) - vertices.min(0)
    if np.count_nonzero(extent > 1e-9) < 2:
        p.add(path, f"{shown}: the mesh is degenerate (extent {extent.round(6).tolist()} mm)")
        return None
    if not _has_area(vertices, faces):
        p.add(path, f"{shown}: the mesh is degenerate (every triangle has zero area)")
        return None
    return Shape("mesh", vertices, faces, {"file": name}, file)


def _has_area(vertices: np.ndarray, faces: np.ndarray) -> bool:
    """True when some triangle has an area above round-off (not all points collinear)."""
    scale = float(np.abs(vertices).max()) or 1.0
    v = vertices / scale
    a, b, c = v[faces[:, 0]], v[faces[:, 1]], v[faces[:, 2]]
    area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    return bool(area.max() > 1e-12)


def _read_mesh(file: Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of a mesh file, merged as trimesh's ``process=True`` does, but
    refusing NaN and infinite coordinates instead of silently dropping their triangles (the
    caller refuses those, and absurd ones, from the unprocessed mesh)."""
    import trimesh

    m = trimesh.load(file, force="mesh", process=False)
    vertices = np.asarray(m.vertices, float)
    if len(vertices) and not np.abs(vertices).max() <= MAX_MAGNITUDE:
        return vertices, np.asarray(m.faces, int)
    m.process()
    return np.asarray(m.vertices, float), np.asarray(m.faces, int)


def _read_step(file: Path) -> tuple[np.ndarray, np.ndarray]:
    from cadtoy.cad.step_mesh import read_step  # lazy: the CAD kernel takes seconds to import

    return read_step(file)
