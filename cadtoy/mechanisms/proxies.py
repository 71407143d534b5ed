"""Collision proxies: boxes, cylinders and convex hulls posed per frame in a part's local frame.

A proxy's solid is defined in its own frame (box centred at the origin, cylinder along local z
centred at the origin, convex hull of ``vertices``); frame j places it at ``R[j] @ p + t[j]``.
The conventions follow python-fcl (``fcl.Box`` side lengths, ``fcl.Cylinder`` along z).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

KINDS = ("box", "cylinder", "convex")


@dataclass(frozen=True, eq=False, init=False)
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

    def __init__(self, name: str, kind: str, dims: tuple[float, ...], R: np.ndarray,
                 t: np.ndarray, vertices: np.ndarray | None = None, static: bool = False):
        if kind not in KINDS:
            raise ValueError(f"proxy {name}: kind {kind!r}; use one of {KINDS}")
        # the fields straight into the instance dict: one call, not one object.__setattr__
        # per field as in the generated __init__ of a frozen class (thousands per run)
        self.__dict__.update(name=name, kind=kind, dims=dims, R=R, t=t, vertices=vertices,
                             static=static)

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
        """(N, 2, 3) axis-aligned min and max corners per frame, local part frame: the bounds
        of ``local_points`` (in closed form for boxes and cylinders, whose points are
        symmetric about the centre; a static proxy is bounded once)."""
        R = self.R[:1] if self.static else self.R
        t = self.t[:1] if self.static else self.t
        if self.kind == "convex":
            pts = np.matmul(R, np.asarray(self.vertices, float).T) + t[:, :, None]
            box = np.stack([pts.min(2), pts.max(2)], axis=1)
        else:
            half = self._half(R)
            box = np.stack([t - half, t + half], axis=1)
        return np.broadcast_to(box, (len(self.t), 2, 3)) if self.static else box

    def _half(self, R: np.ndarray) -> np.ndarray:
        """(N, 3) half extents of a box or cylinder (outer 16-gon) posed by ``R`` (N, 3, 3)
        along each axis of the part frame; ``R`` may also be rows (N, 3) of one axis, giving
        (N,)."""
        if self.kind == "box":
            return np.abs(R) @ (np.array(self.dims) / 2)
        r, length = self.dims
        ring = _RING * (r / _COS16)  # (2, 16): the 16-gon is symmetric
        half = np.maximum.reduce(R[..., :2] @ ring, -1)
        half += np.abs(R[..., 2]) * (length / 2)
        return half

    def extent(self, axis: int) -> tuple[float, float]:
        """(lo, hi) of the solid along part-frame ``axis`` (0, 1, 2) over every frame, mm: the
        same numbers as ``aabb()[:, :, axis]``'s min and max, without the other axes."""
        if self.static and self.kind == "box":  # one frame: plain floats
            c, half = self._static_half(axis)
            return c - half, c + half
        lo, hi = self._reach(axis)
        return float(np.minimum.reduce(lo)), float(np.maximum.reduce(hi))

    def low(self, axis: int) -> float:
        """``extent(axis)[0]`` alone, mm."""
        if self.static and self.kind == "box":
            c, half = self._static_half(axis)
            return c - half
        return float(np.minimum.reduce(self._reach(axis, high=False)[0]))

    def _static_half(self, axis: int) -> tuple[float, float]:
        """A static box's centre and half size along ``axis``, plain floats, mm."""
        half = sum(abs(r) * h / 2 for r, h in zip(self.R[0, axis].tolist(), self.dims,
                                                  strict=True))
        return float(self.t[0, axis]), half

    def _reach(self, axis: int, high: bool = True):
        """Lowest and (when ``high``, else None) highest points along ``axis``, flat arrays over
        the distinct frames (a convex hull's: over its vertices too), mm."""
        frames = slice(1) if self.static else slice(None)
        R, t = self.R[frames, axis], self.t[frames, axis]
        if self.kind == "convex":
            s = (R @ np.asarray(self.vertices, float).T + t[:, None]).ravel()
            return s, s
        half = self._half(R)
        return t - half, (t + half if high else None)


# the 26 unit directions to a cube's faces, edges and corners: a convex hull's points pushed
# out along all of them by g are the hull grown by at least cos 30 deg of g everywhere
DIRECTIONS_26 = np.array([[i, j, k] for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)
                          if (i, j, k) != (0, 0, 0)], float)
DIRECTIONS_26 /= np.linalg.norm(DIRECTIONS_26, axis=1, keepdims=True)
DIRECTIONS_26.flags.writeable = False

_EYE = np.eye(3)
_EYE.flags.writeable = False
_A16 = np.linspace(0, 2 * np.pi, 16, endpoint=False)
_RING = np.array([np.cos(_A16), np.sin(_A16)])  # (2, 16) unit 16-gon, a cylinder's ring
_COS16 = float(np.cos(np.pi / 16))  # the 16-gon's inner radius over its outer one


def frame_from_z(axis: np.ndarray) -> np.ndarray:
    """(..., 3) unit directions -> (..., 3, 3) rotations whose third column is that direction."""
    z = np.asarray(axis, float)
    z = z / np.linalg.norm(z, axis=-1, keepdims=True)
    helper = np.where(np.abs(z[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    return np.stack([x, np.cross(z, x), z], axis=-1)


@lru_cache(maxsize=256)
def _fixed_frame(axis: tuple[float, float, float]) -> np.ndarray:
    R = frame_from_z(np.array(axis))
    R.flags.writeable = False
    return R


@lru_cache(maxsize=1024)
def _frames(axis: tuple[float, float, float] | None, n: int) -> np.ndarray:
    R = _EYE if axis is None else _fixed_frame(axis)
    return np.broadcast_to(R, (n, 3, 3))


def fixed_frame(axis, n: int) -> np.ndarray:
    """(n, 3, 3) read-only: ``frame_from_z(axis)`` of one direction ``axis`` (3,) in every
    frame (computed once per direction and frame count)."""
    x, y, z = map(float, axis)
    return _frames((x, y, z), n)


def _repeat(point, n: int) -> np.ndarray:
    """(n, 3): the point (3,) in every frame."""
    out = np.empty((n, 3))
    out[:] = point
    return out


def cylinder(name: str, centre, axis, radius: float, length: float, n: int) -> Proxy:
    """A cylinder turning about its own axis (static): ``centre`` (3,), ``axis`` (3,)."""
    return Proxy(name, "cylinder", (float(radius), float(length)), fixed_frame(axis, n),
                 _repeat(centre, n), static=True)


def moving_cylinder(name: str, centre: np.ndarray, axis, radius: float, length: float) -> Proxy:
    """A cylinder along fixed ``axis`` (3,) whose centre moves, ``centre`` (N, 3)."""
    return Proxy(name, "cylinder", (float(radius), float(length)),
                 fixed_frame(axis, len(centre)), np.asarray(centre, float))


def fixed_box(name: str, lo, hi, n: int) -> Proxy:
    """An axis-aligned box from corner ``lo`` to ``hi`` (3,) that never moves (static)."""
    lo, hi = [float(a) for a in lo], [float(b) for b in hi]
    return Proxy(name, "box", tuple(b - a for a, b in zip(lo, hi, strict=True)), _frames(None, n),
                 _repeat([(a + b) / 2 for a, b in zip(lo, hi, strict=True)], n), static=True)


def segment_box(name: str, p0: np.ndarray, p1: np.ndarray, normal, width: float,
                thickness: float, pad: float = 0.0) -> Proxy:
    """A bar from ``p0`` to ``p1`` (N, 3) each, ``thickness`` along ``normal`` (3,) (kept
    perpendicular to the bar), ``width`` across; ``pad`` added at both ends. The bar keeps its
    longest length in every frame, centred on the segment's midpoint."""
    R, length = _bar_frames(p1 - p0, np.asarray(normal, float))
    size = (float(length.max() + 2 * pad), float(width), float(thickness))
    return Proxy(name, "box", size, R, (p0 + p1) / 2)


def segment_boxes(bars: list[tuple], p0: np.ndarray, p1: np.ndarray,
                  normal) -> tuple[list[Proxy], list[float]]:
    """``segment_box`` for K bars over the same N frames at once: from ``p0`` to ``p1`` (K, N,
    3), ``thickness`` along ``normal`` (3,) for all; ``bars`` holds K (name, width, thickness,
    pad) tuples. Also each bar's lowest local y over the frames (``Proxy.low(1)``), mm."""
    R, length = _bar_frames(p1 - p0, np.asarray(normal, float))
    t = p0 + p1
    t /= 2
    longest = length.max(1).tolist()
    dims = [(longest[k] + 2 * pad, float(width), float(thickness))
            for k, (_, width, thickness, pad) in enumerate(bars)]
    half = np.matmul(np.abs(R[:, :, 1]), (np.array(dims) / 2)[:, :, None])[..., 0]
    low = np.minimum.reduce(t[:, :, 1] - half, 1).tolist()
    return [Proxy(bar[0], "box", size, R[k], t[k]) for k, (bar, size) in
            enumerate(zip(bars, dims, strict=True))], low


def _bar_frames(d: np.ndarray, normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotations (..., 3, 3) with x along ``d`` (..., 3) and z along ``normal`` (3,) made
    perpendicular to it, and the lengths of d (...)."""
    m = d.size // 3
    # the columns x, y, z as rows of components (M,), whole-row numpy calls being fewer and
    # cheaper than calls over d's short last axis; rows 3, 4 repeat 0, 1 for the cross product
    cols = np.empty((3, 5, m))
    x, y, z = cols
    x3, z3 = x[:3], z[:3]
    x3[...] = d.reshape(m, 3).T
    sq = x3 * x3
    length = sq[0] + sq[1]
    length += sq[2]
    np.sqrt(length, out=length)
    x3 /= np.maximum(length, 1e-9)
    n = normal[:, None]
    xn = x3 * n
    dot = xn[0] + xn[1]
    dot += xn[2]
    np.multiply(dot, x3, out=z3)
    np.subtract(n, z3, out=z3)
    sq = z3 * z3
    norm = sq[0] + sq[1]
    norm += sq[2]
    z3 /= np.sqrt(norm)
    x[3:], z[3:] = x[:2], z[:2]
    np.multiply(z[1:4], x[2:5], out=y[:3])  # y = z × x
    y[:3] -= z[2:5] * x[1:4]
    R = np.empty(d.shape + (3,))
    R.reshape(m, 3, 3)[...] = cols[:, :3].transpose(2, 1, 0)
    return R, length.reshape(d.shape[:-1])


def prism_x(name: str, polygon: np.ndarray, thickness: float, angles: np.ndarray) -> Proxy:
    """A plate in the yz plane (``polygon`` (V, 2) of (y, z) in its own frame, convex hull taken
    by the consumer) of ``thickness`` along x, turned by ``angles`` (N,) about the x axis."""
    v = len(polygon)
    half = thickness / 2
    verts = np.empty((2 * v, 3))  # the polygon at x = -half, then at x = half
    verts[:v, 0], verts[v:, 0] = -half, half
    verts[:v, 1:] = verts[v:, 1:] = polygon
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
