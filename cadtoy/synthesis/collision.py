"""Collisions between mechanism parts over the whole cycle (python-fcl on primitive proxies).

Each part's swept envelope is a few proxies (boxes, cylinders, convex hulls) with per-frame
world transforms. A swept-AABB test prunes pairs first, per-frame AABBs prune frames, and fcl
decides the rest, giving penetration depths for the soft collision term (paper 5.3). Pair results
are cached, so a move re-tests only the parts it touched.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import fcl
import numpy as np
from scipy.spatial import ConvexHull

_REQUEST = fcl.CollisionRequest(num_max_contacts=1, enable_contact=True)


@dataclass(frozen=True, eq=False)
class WorldProxy:
    """One proxy in world coordinates. ``kind`` box | cylinder | convex; ``dims`` (3,) full box
    extents, or (radius, height, 0) for a cylinder along its local z; ``vertices`` (V, 3) local
    points of a convex hull; ``R`` (N, 3, 3) and ``t`` (N, 3) per-frame pose."""

    kind: str
    dims: np.ndarray
    R: np.ndarray
    t: np.ndarray
    vertices: np.ndarray | None = None

    def local_points(self) -> np.ndarray:
        """(K, 3) points whose hull bounds the proxy in its local frame."""
        if self.kind == "convex":
            return self.vertices
        if self.kind == "box":
            h = self.dims / 2
        else:
            h = np.array([self.dims[0], self.dims[0], self.dims[1] / 2])
        return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h

    def frame_bounds(self) -> np.ndarray:
        """(N, 2, 3) per-frame world AABB."""
        pts = np.einsum("nij,kj->nki", self.R, self.local_points()) + self.t[:, None, :]
        return np.stack([pts.min(1), pts.max(1)], axis=1)

    def geometry(self):
        if self.kind == "box":
            return fcl.Box(*self.dims)
        if self.kind == "cylinder":
            return fcl.Cylinder(float(self.dims[0]), float(self.dims[1]))
        hull = ConvexHull(self.vertices)
        faces = np.hstack([np.full((len(hull.simplices), 1), 3), hull.simplices]).ravel()
        return fcl.Convex(self.vertices, len(hull.simplices), faces)


@dataclass(eq=False)
class Body:
    """A part's proxies, with their per-frame bounds computed once."""

    proxies: list[WorldProxy]
    bounds: np.ndarray = field(init=False)  # (P, N, 2, 3)
    objects: list = field(init=False)

    def __post_init__(self):
        self.bounds = np.stack([p.frame_bounds() for p in self.proxies])
        self.objects = [fcl.CollisionObject(p.geometry()) for p in self.proxies]

    @property
    def swept(self) -> np.ndarray:
        """(2, 3) AABB over every proxy and frame."""
        return np.array([self.bounds[:, :, 0].min((0, 1)), self.bounds[:, :, 1].max((0, 1))])


def _overlap(a: np.ndarray, b: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """AABBs (..., 2, 3) -> (...) bool overlap."""
    return np.all((a[..., 0, :] <= b[..., 1, :] + margin) & (b[..., 0, :] <= a[..., 1, :] + margin),
                  axis=-1)


def pair_depth(a: Body, b: Body) -> float:
    """Sum over frames of the deepest penetration between the two bodies (0 when apart), mm."""
    if not _overlap(a.swept, b.swept):
        return 0.0
    total = 0.0
    for i, pa in enumerate(a.proxies):
        for k, pb in enumerate(b.proxies):
            frames = np.flatnonzero(_overlap(a.bounds[i], b.bounds[k]))
            oa, ob = a.objects[i], b.objects[k]
            for j in frames:
                oa.setTransform(fcl.Transform(pa.R[j], pa.t[j]))
                ob.setTransform(fcl.Transform(pb.R[j], pb.t[j]))
                res = fcl.CollisionResult()
                if fcl.collide(oa, ob, _REQUEST, res):
                    total += max((c.penetration_depth for c in res.contacts), default=1e-6)
    return total


@dataclass
class CollisionWorld:
    """Parts' bodies and cached pairwise depths. ``ignored`` holds pairs (sorted name tuples)
    whose contact is intended (parts of one decomposed motion, meshing gears)."""

    bodies: dict[str, Body] = field(default_factory=dict)
    ignored: set[tuple[str, str]] = field(default_factory=set)
    _depth: dict[tuple[str, str], float] = field(default_factory=dict)

    def set(self, name: str, body: Body) -> None:
        self.bodies[name] = body
        for key in [k for k in self._depth if name in k]:
            del self._depth[key]

    def remove(self, name: str) -> None:
        self.bodies.pop(name, None)
        for key in [k for k in self._depth if name in k]:
            del self._depth[key]

    def depths(self) -> dict[tuple[str, str], float]:
        """Penetration depth per colliding pair (pairs with 0 left out)."""
        names = sorted(self.bodies)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                key = (a, b)
                if key in self.ignored or key in self._depth:
                    continue
                self._depth[key] = pair_depth(self.bodies[a], self.bodies[b])
        return {k: d for k, d in self._depth.items() if d > 0 and k not in self.ignored}

    def copy(self) -> CollisionWorld:
        return CollisionWorld(dict(self.bodies), set(self.ignored), dict(self._depth))
