"""Collisions between mechanism parts over the whole cycle (python-fcl on primitive proxies).

Each part's swept envelope is a few `cadtoy.mechanisms.proxies.Proxy` solids (boxes, cylinders,
convex hulls) posed per frame in the part's local frame; a `Body` places them in the world. A
swept-AABB test prunes pairs, per-frame AABBs prune frames, and fcl decides the rest, giving
penetration depths for the soft collision term (paper 5.3). Pair results are cached, so a move
re-tests only the parts it touched.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import fcl
import numpy as np
from scipy.spatial import ConvexHull

from cadtoy.mechanisms.proxies import Proxy

_REQUEST = fcl.CollisionRequest(num_max_contacts=1, enable_contact=True)
_LOW = np.array([[1.0], [-1.0]])  # AABB rows (2, 3) times this: lo, -hi


def _geometry(p: Proxy):
    if p.kind == "box":
        return fcl.Box(*p.dims)
    if p.kind == "cylinder":
        return fcl.Cylinder(float(p.dims[0]), float(p.dims[1]))
    hull = ConvexHull(p.vertices)
    faces = np.hstack([np.full((len(hull.simplices), 1), 3), hull.simplices]).ravel()
    # python-fcl reads the faces one by one: Python ints, not numpy scalars
    return fcl.Convex(np.asarray(p.vertices, float), len(hull.simplices), faces.tolist())


@dataclass(eq=False)
class Body:
    """A part's proxies moved by ``offset`` (3,) from the part's local frame to the world.
    ``local`` (P, N, 2, 3): each proxy's per-frame AABB in the part's frame (computed when not
    given). ``skip``: names of other bodies' proxies this body is not tested against (the top
    plate lets follower rods and links through). ``fixed``: the box, what holds the axles and the
    feature components, which are not tested against one another."""

    proxies: list[Proxy]
    offset: np.ndarray
    local: np.ndarray | None = None
    _objects: dict = field(default_factory=dict)
    skip: frozenset[str] = frozenset()
    fixed: bool = False
    bounds: np.ndarray = field(init=False)  # (P, N, 2, 3) world AABB per proxy and frame
    swept: np.ndarray = field(init=False)  # (2, 3) AABB over every proxy and frame, world, mm
    # ``swept`` as six floats (lo x, y, z, hi x, y, z): the pair test that most pairs fail,
    # without numpy's per-call overhead
    swept_floats: tuple[float, ...] = field(init=False)
    _transforms: dict = field(init=False, default_factory=dict)
    _proxy_swept: tuple | None = field(init=False, default=None)

    def __post_init__(self):
        if self.local is None:
            self.local = proxy_aabbs(self.proxies)
        self.bounds = self.local + self.offset
        self.swept = np.empty((2, 3))  # (every body is tested: not lazy)
        np.minimum.reduce(self.bounds[:, :, 0], (0, 1), out=self.swept[0])
        np.maximum.reduce(self.bounds[:, :, 1], (0, 1), out=self.swept[1])
        self.swept_floats = tuple(self.swept.ravel().tolist())

    def __getstate__(self) -> dict:
        """Pickled (``--jobs`` returns results from processes) without the fcl objects and
        poses, which are rebuilt on demand."""
        return {**self.__dict__, "_objects": {}, "_transforms": {}}

    def moved(self, offset: np.ndarray) -> Body:
        """The same part at another ``offset``, sharing the proxies, bounds and fcl objects."""
        return Body(self.proxies, offset, self.local, self._objects, self.skip, self.fixed)

    def object(self, i: int):
        """The fcl object of proxy ``i``, built the first time a proxy's bounds meet another's
        (a convex hull costs a fraction of a millisecond)."""
        if i not in self._objects:
            self._objects[i] = fcl.CollisionObject(_geometry(self.proxies[i]))
        return self._objects[i]

    def transform(self, i: int, j: int) -> fcl.Transform:
        """The world pose of proxy ``i`` at frame ``j`` (cached; a static proxy has one)."""
        p = self.proxies[i]
        key = (i, 0 if p.static else j)
        if key not in self._transforms:
            self._transforms[key] = fcl.Transform(p.R[key[1]], p.t[key[1]] + self.offset)
        return self._transforms[key]

    @property
    def proxy_swept(self) -> tuple[np.ndarray, np.ndarray]:
        """Each proxy's AABB over every frame, world, mm, as rows (lo, -hi) (P, 1, 6) and (hi, -lo)
        (1, P, 6): proxy i of a body and k of another may meet where ``a.proxy_swept[0][i, 0] <
        b.proxy_swept[1][0, k]`` in all six (lo < hi both ways, in one comparison). Computed
        the first time a pair passes the ``swept`` test."""
        if self._proxy_swept is None:
            low = np.minimum.reduce(self.bounds * _LOW, 1)  # (P, 2, 3): lo, -hi
            self._proxy_swept = (low.reshape(-1, 1, 6),
                                 np.negative(low[:, ::-1]).reshape(1, -1, 6))
        return self._proxy_swept


def proxy_aabbs(proxies: list[Proxy]) -> np.ndarray:
    """(P, N, 2, 3) per-frame AABBs of ``proxies`` (N frames each), local frame: in closed form
    for boxes and cylinders (the exact bounds of the solid), all of a kind at once; a convex
    hull bounds its vertices."""
    n = len(proxies[0].t)
    t = np.array([p.t for p in proxies])  # (P, N, 3)
    half = np.zeros(t.shape)  # (P, N, 3) half extents of the boxes and cylinders
    for kind in ("box", "cylinder"):
        idx = [i for i, p in enumerate(proxies) if p.kind == kind]
        if not idx:
            continue
        k = len(idx)
        dims = np.array([proxies[i].dims for i in idx])
        if kind == "box":  # one (3N, 3) @ (3,) product per box: numpy's cost is per product
            R = np.array([proxies[i].R for i in idx])  # (K, N, 3, 3)
            block = (np.abs(R).reshape(k, 3 * n, 3) @ (dims[:, :, None] / 2)).reshape(k, n, 3)
        else:
            axis = np.array([proxies[i].R[..., 2] for i in idx])  # (K, N, 3), contiguous
            block = (np.abs(axis) * (dims[:, None, None, 1] / 2)
                     + dims[:, None, None, 0] * np.sqrt(np.maximum(1.0 - axis * axis, 0.0)))
        if idx[-1] - idx[0] == k - 1:  # a run: a slice, cheaper than fancy indexing
            idx = slice(idx[0], idx[0] + k)
        half[idx] = block
    out = np.empty((len(proxies), n, 2, 3))
    np.subtract(t, half, out=out[:, :, 0])
    np.add(t, half, out=out[:, :, 1])
    for i, p in enumerate(proxies):
        if p.kind == "convex":  # one (3N, 3) @ (3, V) product: much faster than einsum here
            R, t = (p.R[:1], p.t[:1]) if p.static else (p.R, p.t)
            pts = (R.reshape(-1, 3) @ p.local_points().T).reshape(len(R), 3, -1)
            # bounded, then moved: the moved points' bounds (x + t rounds monotonically in x)
            box = out[i, :len(R)]  # (N or 1, 2, 3)
            np.minimum.reduce(pts, 2, out=box[:, 0])
            np.maximum.reduce(pts, 2, out=box[:, 1])
            box += t[:, None]
            if p.static:
                out[i, 1:] = box
    return out


def _overlap(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """AABBs (..., 2, 3) -> (...) bool overlap."""
    return np.logical_and.reduce((a[..., 0, :] < b[..., 1, :]) & (b[..., 0, :] < a[..., 1, :]),
                                 -1)


def pair_depth(a: Body, b: Body) -> float:
    """Sum over frames of the deepest proxy penetration between two bodies (0 when apart), mm."""
    (a0, a1, a2, a3, a4, a5), (b0, b1, b2, b3, b4, b5) = a.swept_floats, b.swept_floats
    if not (a0 < b3 and b0 < a3 and a1 < b4 and b1 < a4 and a2 < b5 and b2 < a5):
        return 0.0
    near = np.logical_and.reduce(a.proxy_swept[0] < b.proxy_swept[1], -1)  # (P, Q) may meet
    total = 0.0
    for i, k in zip(*near.nonzero(), strict=True):
        if a.proxies[i].name in b.skip or b.proxies[k].name in a.skip:
            continue
        frames = _overlap(a.bounds[i], b.bounds[k]).nonzero()[0]  # the frames they may meet
        if not len(frames):
            continue
        oa, ob = a.object(i), b.object(k)
        deepest = None  # (frames,) once they meet: adding only zeros leaves the total alone
        for n, j in enumerate(frames):
            oa.setTransform(a.transform(i, j))
            ob.setTransform(b.transform(k, j))
            res = fcl.CollisionResult()
            if fcl.collide(oa, ob, _REQUEST, res):
                if deepest is None:
                    deepest = np.zeros(len(frames))
                deepest[n] = max((c.penetration_depth for c in res.contacts), default=1e-6)
        if deepest is not None:
            total += float(deepest.sum())
    return total


@dataclass
class CollisionWorld:
    """Parts' bodies and cached pairwise depths. ``ignored`` holds pairs (sorted name tuples)
    whose contact is intended (the two parts of a decomposed motion)."""

    bodies: dict[str, Body] = field(default_factory=dict)
    ignored: frozenset[tuple[str, str]] = frozenset()
    _depth: dict[tuple[str, str], float] = field(default_factory=dict)

    def set(self, name: str, body: Body) -> None:
        self.bodies[name] = body
        self._forget(name)

    def remove(self, name: str) -> None:
        self.bodies.pop(name, None)
        self._forget(name)

    def _forget(self, name: str) -> None:
        for key in [k for k in self._depth if name in k]:
            del self._depth[key]

    def depths(self, also_ignored: frozenset = frozenset()) -> dict[tuple[str, str], float]:
        """Penetration depth per colliding pair (pairs that do not collide left out; two
        ``fixed`` bodies are not tested)."""
        skip = also_ignored if self.ignored <= also_ignored else self.ignored | also_ignored
        bodies, depth = self.bodies, self._depth
        names = sorted(bodies)
        loose = [n for n in names if not bodies[n].fixed]
        for i, a in enumerate(names):
            body = bodies[a]
            # the names after a (in order), only the bodies not fixed when a is
            for b in [n for n in loose if n > a] if body.fixed else names[i + 1:]:
                key = (a, b)
                if key not in skip and key not in depth:
                    depth[key] = pair_depth(body, bodies[b])
        return {k: d for k, d in depth.items() if d > 0 and k not in skip}

    def copy(self) -> CollisionWorld:
        return CollisionWorld(dict(self.bodies), self.ignored, dict(self._depth))
