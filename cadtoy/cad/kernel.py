"""Small build123d helpers: placing shapes by 4 x 4 matrices, bars between points, meshes."""

from __future__ import annotations

import copy
import tempfile
from pathlib import Path

import numpy as np
from build123d import Box, Cylinder, Location, Part, Sphere, export_stl
from OCP.gp import gp_Trsf

from cadtoy.cad.model import frame, rigid


def location(M: np.ndarray) -> Location:
    """A build123d ``Location`` of a rigid (4, 4) matrix."""
    trsf = gp_Trsf()
    trsf.SetValues(*(float(v) for v in np.asarray(M, float)[:3].ravel()))
    return Location(trsf)


def located(shape, M: np.ndarray):
    """A copy of ``shape`` moved by the rigid matrix ``M`` (its own geometry, so it keeps its
    own label and colour in STEP)."""
    return location(M) * copy.copy(shape)


def bar(p0, p1, width: float, thickness: float, normal, pad: float = 0.0) -> Part:
    """A box from ``p0`` to ``p1`` (3,) each, ``thickness`` along ``normal`` (made
    perpendicular), ``width`` across, ``pad`` added at both ends."""
    M, length = _bar_frame(p0, p1, normal)
    return located(Box(length + 2 * pad, width, thickness), M)


def bar_corners(p0, p1, width: float, thickness: float, normal, pad: float = 0.0
                ) -> np.ndarray:
    """(8, 3) the corners of `bar`'s box."""
    M, length = _bar_frame(p0, p1, normal)
    half = np.array([length / 2 + pad, width / 2, thickness / 2])
    signs = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)]) * 2.0 - 1.0
    return (signs * half) @ M[:3, :3].T + M[:3, 3]


def _bar_frame(p0, p1, normal) -> tuple[np.ndarray, float]:
    """(4, 4) a bar's frame (X from ``p0`` to ``p1``, Z along ``normal``, at the midpoint; X
    across ``normal`` when the points coincide) and its length, mm."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    d = p1 - p0
    length = float(np.linalg.norm(d))
    if length < 1e-9:
        d, length = np.cross(normal, [1.0, 0.0, 0.0]), 0.0
        if np.linalg.norm(d) < 1e-9:
            d = np.cross(normal, [0.0, 1.0, 0.0])
    return frame(d, normal, (p0 + p1) / 2), length


def cylinder(p0, p1, radius: float) -> Part:
    """A cylinder of ``radius`` from ``p0`` to ``p1`` (3,) each."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    d = p1 - p0
    helper = [1.0, 0.0, 0.0] if abs(d[0]) < 0.9 * np.linalg.norm(d) else [0.0, 1.0, 0.0]
    M = frame(np.cross(helper, d), d, (p0 + p1) / 2)
    return located(Cylinder(radius, float(np.linalg.norm(d))), M)


def block(lo, hi) -> Part:
    """An axis-aligned box from corner ``lo`` to ``hi`` (3,) each."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return located(Box(*(hi - lo)), rigid(t=(lo + hi) / 2))


def sphere(centre, radius: float) -> Part:
    return located(Sphere(radius), rigid(t=centre))


def mesh(shape, tolerance: float = 0.05, angular: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3), triangles (T, 3)) of a shape, merged (OCCT's STL writer, then
    trimesh)."""
    import trimesh

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "shape.stl"
        export_stl(shape, path, tolerance=tolerance, angular_tolerance=angular)
        m = trimesh.load_mesh(path)
    return np.asarray(m.vertices, float), np.asarray(m.faces, np.int64)
