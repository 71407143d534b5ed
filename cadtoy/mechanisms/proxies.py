"""Collision proxies: boxes, cylinders and convex hulls posed per frame in a part's local frame.

A proxy's solid is defined in its own frame (box centred at the origin, cylinder along local z
centred at the origin, convex hull of ``vertices``); frame j places it at ``R[j] @ p + t[j]``.
The conventions follow python-fcl (``fcl.Box`` side lengths, ``fcl.Cylinder`` along z).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

KINDS = ("box", "cylinder", "convex")


@dataclass(frozen=True, eq=False)
class Proxy:
    """One simple solid over N frames.

    ``dims``: box (sx, sy, sz) side lengths; cylinder (radius, length); convex ().
    ``R`` (N, 3, 3), ``t`` (N, 3); ``vertices`` (V, 3) for a convex proxy. ``static`` means every
    frame is the same (a solid of revolution turning about its own axis, a fixed guide).
    """

    name: str
    kind: str
    dims: tuple[float, ...]
    R: np.ndarray
    t: np.ndarray
    vertices: np.ndarray | None = None
    static: bool = False

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"proxy {self.name}: kind {self.kind!r}; use one of {KINDS}")

    def local_points(self) -> np.ndarray:
        """(P, 3) points whose hull bounds the solid in its own frame (cylinder: outer 16-gon)."""
        if self.kind == "box":
            h = np.asarray(self.dims) / 2
            idx = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)]) * 2 - 1
            return idx * h
        if self.kind == "cylinder":
            r, length = self.dims
            a = np.linspace(0, 2 * np.pi, 16, endpoint=False)
            ring = np.column_stack([np.cos(a), np.sin(a)]) * r / np.cos(np.pi / 16)
            return np.vstack([np.column_stack([ring, np.full(16, z)]) for z in (-length / 2,
                                                                                   length / 2)])
        return self.vertices

    def aabb(self) -> np.ndarray:
        """(N, 2, 3) axis-aligned min and max corners per frame, local part frame."""
        pts = np.einsum("nij,pj->npi", self.R, self.local_points()) + self.t[:, None, :]
        return np.stack([pts.min(1), pts.max(1)], axis=1)


def frame_from_z(axis: np.ndarray) -> np.ndarray:
    """(..., 3) unit directions -> (..., 3, 3) rotations whose third column is that direction."""
    z = np.asarray(axis, float)
    z = z / np.linalg.norm(z, axis=-1, keepdims=True)
    helper = np.where(np.abs(z[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    return np.stack([x, np.cross(z, x), z], axis=-1)


def cylinder(name: str, centre, axis, radius: float, length: float, n: int) -> Proxy:
    """A cylinder turning about its own axis (static): ``centre`` (3,), ``axis`` (3,)."""
    R = np.broadcast_to(frame_from_z(axis), (n, 3, 3))
    t = np.broadcast_to(np.asarray(centre, float), (n, 3))
    return Proxy(name, "cylinder", (float(radius), float(length)), R, t, static=True)


def moving_cylinder(name: str, centre: np.ndarray, axis, radius: float, length: float) -> Proxy:
    """A cylinder along fixed ``axis`` (3,) whose centre moves, ``centre`` (N, 3)."""
    n = len(centre)
    R = np.broadcast_to(frame_from_z(axis), (n, 3, 3))
    return Proxy(name, "cylinder", (float(radius), float(length)), R, np.asarray(centre, float))


def segment_box(name: str, p0: np.ndarray, p1: np.ndarray, normal, width: float,
                thickness: float, pad: float = 0.0) -> Proxy:
    """A bar from ``p0`` to ``p1`` (N, 3) each, ``thickness`` along ``normal`` (3,) (kept
    perpendicular to the bar), ``width`` across; ``pad`` added at both ends. The bar keeps its
    longest length in every frame, centred on the segment's midpoint."""
    d = p1 - p0
    length = np.linalg.norm(d, axis=1)
    x = d / np.maximum(length, 1e-9)[:, None]
    z = np.asarray(normal, float) - (x @ np.asarray(normal, float))[:, None] * x
    z /= np.linalg.norm(z, axis=1, keepdims=True)
    R = np.stack([x, np.cross(z, x), z], axis=-1)
    size = (float(length.max() + 2 * pad), float(width), float(thickness))
    return Proxy(name, "box", size, R, (p0 + p1) / 2)


def prism_x(name: str, polygon: np.ndarray, thickness: float, angles: np.ndarray) -> Proxy:
    """A plate in the yz plane (``polygon`` (V, 2) of (y, z) in its own frame, convex hull taken
    by the consumer) of ``thickness`` along x, turned by ``angles`` (N,) about the x axis."""
    v = len(polygon)
    half = thickness / 2
    verts = np.vstack([np.column_stack([np.full(v, x), polygon]) for x in (-half, half)])
    return Proxy(name, "convex", (), rot_x(angles), np.zeros((len(angles), 3)), verts)


def _rot(a: np.ndarray, i: int, j: int) -> np.ndarray:
    """(...) angles -> (..., 3, 3) rotations taking axis i toward axis j."""
    c, s = np.cos(a), np.sin(a)
    R = np.zeros(np.shape(a) + (3, 3))
    k = 3 - i - j
    R[..., k, k] = 1.0
    R[..., i, i], R[..., j, j], R[..., j, i], R[..., i, j] = c, c, s, -s
    return R


def rot_x(a) -> np.ndarray:
    """(...) angles -> (..., 3, 3) rotations about +x (y toward z)."""
    return _rot(np.asarray(a, float), 1, 2)


def rot_y(a) -> np.ndarray:
    """(...) angles -> (..., 3, 3) rotations about +y (z toward x)."""
    return _rot(np.asarray(a, float), 2, 0)


def rot_z(a) -> np.ndarray:
    """(...) angles -> (..., 3, 3) rotations about +z (x toward y)."""
    return _rot(np.asarray(a, float), 0, 1)
