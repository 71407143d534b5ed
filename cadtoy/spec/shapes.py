"""Component shapes as frame-0 triangle meshes: primitives, mesh files (trimesh) and STEP
(build123d, imported only when a STEP file is given)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cadtoy.spec.fields import Problems, join, mapping, number, one_of, string, vector
from cadtoy.spec.model import Shape

MESH_SUFFIXES = (".stl", ".obj", ".ply")
STEP_SUFFIXES = (".step", ".stp")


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
        return _primitive("box", {"center": center, "size": size})
    radius = number(p, spec["radius"], join(sub, "radius"), gt=0)
    if kind == "sphere":
        if len(p.lines) > before:
            return None
        return _primitive("sphere", {"center": center, "radius": radius})
    axis = vector(p, spec["axis"], join(sub, "axis"), nonzero=True)
    height = number(p, spec["height"], join(sub, "height"), gt=0)
    if len(p.lines) > before:
        return None
    return _primitive("cylinder", {"center": center, "axis": axis / np.linalg.norm(axis),
                                   "radius": radius, "height": height})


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
    file = (base_dir / name).resolve()
    suffix = file.suffix.lower()
    if suffix not in MESH_SUFFIXES + STEP_SUFFIXES:
        p.add(path, f"{name}: unsupported file type {suffix or '(none)'}, expected STL, OBJ, "
              "PLY or STEP")
        return None
    if not file.is_file():
        p.add(path, f"{name}: file not found")
        return None
    try:
        vertices, faces = _read_step(file) if suffix in STEP_SUFFIXES else _read_mesh(file)
    except Exception as exc:  # a corrupt file can fail anywhere inside the readers
        p.add(path, f"{name}: cannot read mesh ({type(exc).__name__}: {str(exc)[:80]})")
        return None
    if len(faces) == 0 or len(vertices) < 3:
        p.add(path, f"{name}: the mesh has no triangles")
        return None
    if not np.all(np.isfinite(vertices)):
        p.add(path, f"{name}: the mesh has non-finite vertex coordinates")
        return None
    extent = vertices.max(0) - vertices.min(0)
    if np.count_nonzero(extent > 1e-9) < 2:
        p.add(path, f"{name}: the mesh is degenerate (extent {extent.round(6).tolist()} mm)")
        return None
    return Shape("mesh", vertices, faces, {"file": name}, file)


def _read_mesh(file: Path) -> tuple[np.ndarray, np.ndarray]:
    import trimesh

    m = trimesh.load(file, force="mesh", process=True)
    return np.asarray(m.vertices, float), np.asarray(m.faces, int)


def _read_step(file: Path) -> tuple[np.ndarray, np.ndarray]:
    from build123d import import_step  # lazy: 4-6 s, only when a STEP shape is given

    shape = import_step(str(file))
    verts, tris = shape.tessellate(0.05)
    return np.array([[v.X, v.Y, v.Z] for v in verts], float), np.asarray(tris, int)
