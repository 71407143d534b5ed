"""Fabrication checks on solids, returning plain dicts: validity, watertight meshes, fit on the
bed, wall thickness, and pairwise interference at a pose.

Wall thickness is measured, not assumed: the solid is tessellated, and from the centroid of
each sampled triangle a ray is cast along the inward normal; the distance to the first surface
it hits is the local thickness there (the "shape diameter"). A bore's wall, a plate's
thickness and a tooth's width all show up this way. The dense tessellation of small curved
features (bores, teeth, pins) weights the sample towards the places walls are thin.
"""

from __future__ import annotations

import tempfile
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import trimesh
from build123d import Location, Shape, export_stl

from part_templates.export import footprint_fit, lay_flat, mesh_of
from part_templates.printer import DEFAULT_PRINTER, PrinterLike

MESH_TOLERANCE = 0.01  # mm, linear deflection used by the checks
WALL_TOLERANCE = 0.05  # mm, slack allowed on min_wall for tessellation error


def to_mesh(shape: Shape, tolerance: float = MESH_TOLERANCE,
            angular_tolerance: float = 0.2) -> trimesh.Trimesh:
    """Tessellate a build123d shape into a trimesh with merged vertices, mm (through OCCT's
    STL writer, several times faster than ``Shape.tessellate``)."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "shape.stl"
        export_stl(shape, path, tolerance=tolerance, angular_tolerance=angular_tolerance)
        return trimesh.load_mesh(path)


def check_valid(parts: Iterable[tuple[str, Shape]]) -> dict[str, bool]:
    """name -> the shape is a valid solid with positive volume."""
    return {name: bool(shape.is_valid and shape.volume > 0) for name, shape in parts}


def check_watertight(stls: dict[str, Path]) -> dict[str, bool]:
    """name -> the STL file is a closed mesh: every edge shared by two triangles (trimesh)."""
    return {name: bool(trimesh.load_mesh(path).is_watertight) for name, path in stls.items()}


def check_fits_bed(parts: Iterable[tuple[str, Shape]],
                   printer: PrinterLike = DEFAULT_PRINTER) -> dict[str, dict]:
    """name -> ``part_templates.export.footprint_fit`` of the part lying flat (any rotation
    about z), its "size" [x, y, z] mm at the angle found."""
    out = {}
    for name, shape in parts:
        V, _ = mesh_of(lay_flat(shape), 0.05)
        height = float(np.ptp(V[:, 2]))
        fit = footprint_fit(V, height, printer.bed)
        out[name] = {**fit, "size": [*fit["size"], round(height, 3)]}
    return out


def _ray_hits(origins: np.ndarray, directions: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Distance along rays (N, 3) to triangles (N, 3, 3), pairwise; inf where a ray misses."""
    v0 = triangles[:, 0]
    e1, e2 = triangles[:, 1] - v0, triangles[:, 2] - v0
    p = np.cross(directions, e2)
    det = np.sum(e1 * p, axis=-1)
    ok = np.abs(det) > 1e-12
    inv = 1.0 / np.where(ok, det, 1.0)
    s = origins - v0
    u = np.sum(s * p, axis=-1) * inv
    q = np.cross(s, e1)
    v = np.sum(directions * q, axis=-1) * inv
    t = np.sum(e2 * q, axis=-1) * inv
    return np.where(ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-6), t, np.inf)


def _first_hits(origins: np.ndarray, directions: np.ndarray, triangles: np.ndarray,
                cap: float, chunk: int = 64) -> np.ndarray:
    """Distance along each ray (N, 3) to the nearest of ``triangles`` (M, 3, 3) ahead, at most
    ``cap``; only triangles whose bounding box meets the ray's first ``cap`` mm are tried."""
    tri_lo, tri_hi = triangles.min(axis=1), triangles.max(axis=1)
    out = np.full(len(origins), cap)
    for start in range(0, len(origins), chunk):
        o, d = origins[start:start + chunk], directions[start:start + chunk]
        seg_lo, seg_hi = np.minimum(o, o + cap * d), np.maximum(o, o + cap * d)
        meet = np.all((seg_lo[:, None] <= tri_hi[None]) & (tri_lo[None] <= seg_hi[:, None]),
                      axis=-1)
        ray, tri = np.nonzero(meet)
        np.minimum.at(out, start + ray, _ray_hits(o[ray], d[ray], triangles[tri]))
    return out


def wall_thickness(shape: Shape, samples: int = 600, seed: int = 0,
                   cap: float = 6.0) -> dict[str, float]:
    """Measured local thickness of a solid (see the module docstring), mm.

    Args:
        shape: the solid.
        samples: triangles sampled (all if there are fewer).
        seed: sampling seed.
        cap: thicknesses above this are reported as ``cap``, mm.

    Returns:
        {"min", "p01" (1st percentile)} over the sampled triangles, mm.
    """
    return mesh_wall_thickness(to_mesh(shape), samples, seed, cap)


def mesh_wall_thickness(mesh, samples: int = 600, seed: int = 0,
                        cap: float = 6.0) -> dict[str, float]:
    """``wall_thickness`` of a trimesh mesh: {"min", "p01"} over the sampled triangles, mm."""
    rng = np.random.default_rng(seed)
    faces = np.arange(len(mesh.faces))
    if len(faces) > samples:
        faces = np.sort(rng.choice(faces, samples, replace=False))
    normals = mesh.face_normals[faces]
    origins = mesh.triangles_center[faces] - 1e-4 * normals
    t = _first_hits(origins, -normals, mesh.triangles, cap) + 1e-4
    return {"min": float(t.min()), "p01": float(np.percentile(t, 1))}


def check_walls(parts: Iterable[tuple[str, Shape]], printer: PrinterLike = DEFAULT_PRINTER,
                samples: int = 600) -> dict[str, dict]:
    """name -> ``wall_thickness`` plus "designed" (the template's ``wall`` attribute, if any)
    and "ok": the measured 1st percentile >= min_wall - WALL_TOLERANCE."""
    out = {}
    for name, shape in parts:
        measured = wall_thickness(shape, samples)
        measured["designed"] = getattr(shape, "wall", None)
        measured["ok"] = measured["p01"] >= printer.min_wall - WALL_TOLERANCE
        out[name] = measured
    return out


def interference(parts: Iterable[tuple[str, Shape]], poses: dict[str, Location] | None = None,
                 min_volume: float = 1e-3, tolerance: float = MESH_TOLERANCE) -> dict:
    """Pairwise intersection volumes of solids at a pose (mesh booleans, manifold3d).

    Args:
        parts: (name, shape) in their assembly positions.
        poses: optional name -> ``Location`` applied on top (for example one frame's motion).
        min_volume: smaller overlaps are tessellation noise and are not reported, mm^3.
        tolerance: tessellation deflection, mm.

    Returns:
        {"pairs": {"a|b": volume mm^3}, "total": mm^3, "checked": pairs tested}.
    """
    poses = poses or {}
    meshes = []
    for name, shape in parts:
        mesh = to_mesh(shape, tolerance)
        if name in poses:
            mesh.apply_transform(_matrix(poses[name]))
        meshes.append((name, mesh))
    pairs, checked = {}, 0
    for i, (name_a, a) in enumerate(meshes):
        for name_b, b in meshes[i + 1:]:
            if np.any(a.bounds[1] < b.bounds[0]) or np.any(b.bounds[1] < a.bounds[0]):
                continue
            checked += 1
            common = trimesh.boolean.intersection([a, b], engine="manifold")
            volume = _volume(common.triangles)
            if volume > min_volume:
                pairs[f"{name_a}|{name_b}"] = volume
    return {"pairs": pairs, "total": float(sum(pairs.values())), "checked": checked}


def _volume(triangles: np.ndarray) -> float:
    """Enclosed volume of closed triangles (M, 3, 3), mm^3 (0 for an empty or flat mesh)."""
    if len(triangles) == 0:
        return 0.0
    return float(np.sum(triangles[:, 0] * np.cross(triangles[:, 1], triangles[:, 2])) / 6)


def _matrix(location: Location) -> np.ndarray:
    """4 x 4 homogeneous matrix of a build123d ``Location``."""
    trsf = location.wrapped.Transformation()
    return np.array([[trsf.Value(r, c) for c in range(1, 5)] for r in range(1, 4)]
                    + [[0.0, 0.0, 0.0, 1.0]])
