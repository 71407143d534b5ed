"""The assembly as data: solids placed at frame 0 with their motion over the cycle, the pairs
meant to touch, and the probes that compare the CAD with the kinematics.

Poses are 4 x 4 homogeneous matrices, mm. A solid's ``place`` takes its template frame to the
world at frame 0; its ``pose`` (N, 4, 4) moves the frame-0 world solid to frame j (identity for
a static solid), so a template point p is at ``pose[j] @ place @ p`` at frame j.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

# template (X, Y, Z) -> part local (y, z, x): parts on a driving axis turn about +Z (docs/cad.md)
AXLE = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])

COLOURS = {  # (r, g, b) in [0, 1] by solid kind
    "panel": (0.87, 0.76, 0.58), "top": (0.80, 0.68, 0.50), "support": (0.72, 0.60, 0.45),
    "axle": (0.62, 0.64, 0.68), "collar": (0.45, 0.47, 0.52), "handle": (0.80, 0.15, 0.15),
    "cam": (0.95, 0.55, 0.10), "follower": (0.15, 0.45, 0.85), "roller": (0.10, 0.30, 0.60),
    "pin": (0.30, 0.30, 0.30), "crank": (0.90, 0.35, 0.20), "rod": (0.20, 0.65, 0.55),
    "slider": (0.55, 0.35, 0.75), "guide": (0.60, 0.55, 0.50), "lever": (0.25, 0.60, 0.30),
    "gear": (0.20, 0.70, 0.30), "shaft": (0.55, 0.58, 0.62), "turntable": (0.95, 0.80, 0.20),
    "pulley": (0.60, 0.30, 0.70), "arbor": (0.50, 0.52, 0.58), "hub": (0.85, 0.30, 0.25),
    "belt": (0.10, 0.10, 0.10), "connector": (0.85, 0.20, 0.55),
}
FEATURE_COLOURS = ((0.30, 0.75, 0.95), (0.95, 0.45, 0.55), (0.55, 0.85, 0.35),
                   (0.98, 0.70, 0.30), (0.70, 0.55, 0.95), (0.40, 0.85, 0.80))


def rigid(R=None, t=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(4, 4) from a rotation (3, 3) and a translation (3,)."""
    M = np.eye(4)
    if R is not None:
        M[:3, :3] = R
    M[:3, 3] = t
    return M


def frame(x_dir, z_dir, origin=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(4, 4) placing a template: its X along ``x_dir``, Z along ``z_dir`` (made orthogonal),
    Y = Z x X, origin at ``origin``."""
    z = np.asarray(z_dir, float) / np.linalg.norm(z_dir)
    x = np.asarray(x_dir, float)
    x = x - (x @ z) * z
    x /= np.linalg.norm(x)
    return rigid(np.column_stack([x, np.cross(z, x), z]), origin)


def rotations(axis, angles, point=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(N, 4, 4) rotations by ``angles`` (N,) rad about the line through ``point`` along unit
    ``axis`` (right-handed)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    angles = np.asarray(angles, float)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    R = np.eye(3) + s * K + (1 - c) * (K @ K)
    out = np.broadcast_to(np.eye(4), (len(angles), 4, 4)).copy()
    out[:, :3, :3] = R
    p = np.asarray(point, float)
    out[:, :3, 3] = p - R @ p
    return out


def translations(d) -> np.ndarray:
    """(N, 4, 4) translations by ``d`` (N, 3)."""
    d = np.asarray(d, float)
    out = np.broadcast_to(np.eye(4), (len(d), 4, 4)).copy()
    out[:, :3, 3] = d
    return out


def from_motion(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(N, 4, 4) from a RigidMotion's (N, 3, 3) R and (N, 3) t."""
    out = np.broadcast_to(np.eye(4), (len(t), 4, 4)).copy()
    out[:, :3, :3] = R
    out[:, :3, 3] = t
    return out


def conjugate(local: np.ndarray, offset) -> np.ndarray:
    """(N, 4, 4) world motions of motions ``local`` (N, 4, 4) given in a frame translated by
    ``offset`` (3,) from the world (a part's local frame)."""
    T = rigid(t=offset)
    Ti = rigid(t=-np.asarray(offset, float))
    return T @ local @ Ti


def transform(M: np.ndarray, points) -> np.ndarray:
    """Points (..., 3) moved by M (4, 4) or by each of M (N, 4, 4) -> (N, ..., 3)."""
    p = np.asarray(points, float)
    if M.ndim == 2:
        return p @ M[:3, :3].T + M[:3, 3]
    return np.einsum("nij,...j->n...i", M[:, :3, :3], p) + M[:, None, :3, 3].reshape(
        (len(M),) + (1,) * (p.ndim - 1) + (3,))


@dataclass(eq=False)
class CadSolid:
    """One named solid of the toy.

    ``shape``: the build123d shape placed in the world at frame 0. ``kind``: a key of
    ``COLOURS`` or "feature". ``owner``: the part, axis, component or "box" it belongs to.
    ``template``: the template object (for its attributes, template frame); ``place`` (4, 4):
    template -> world at frame 0; ``pose`` (N, 4, 4) or None (static); ``wall``: the designed
    thinnest wall, mm (None for feature components).
    """

    name: str
    shape: object
    kind: str
    owner: str
    colour: tuple = (0.6, 0.6, 0.6)
    printable: bool = True
    template: object = None
    place: np.ndarray = field(default_factory=lambda: np.eye(4))
    pose: np.ndarray | None = None
    wall: float | None = None

    def at(self, frames) -> np.ndarray:
        """(F, 4, 4) poses at ``frames`` (F,) int."""
        frames = np.asarray(frames, int)
        if self.pose is None:
            return np.broadcast_to(np.eye(4), (len(frames), 4, 4))
        return self.pose[frames]

    def world(self, point, frames) -> np.ndarray:
        """(F, 3) world positions of a template-frame ``point`` (3,) at ``frames``."""
        p = transform(self.place, np.asarray(point, float))
        return np.einsum("nij,j->ni", self.at(frames)[:, :3, :3], p) + self.at(frames)[:, :3, 3]

    @property
    def moving(self) -> bool:
        return self.pose is not None


@dataclass(frozen=True, eq=False)
class Probe:
    """A kinematic-agreement measure: ``measure(frames (F,) int) -> (F,)`` deviations, mm (or
    degrees), which pass when every |value| <= ``tol``. ``kind`` groups probes in the report
    ("cam_contact", "pin_in_slot", "gear_mesh", "handle", ...)."""

    kind: str
    name: str
    measure: Callable[[np.ndarray], np.ndarray]
    tol: float
    what: str


@dataclass(eq=False)
class Assembly:
    """Every solid of a toy with the pairs meant to touch (frozensets of two names), the
    kinematic probes, notes on substitutions and simplifications, and build times."""

    frames: int
    solids: list[CadSolid] = field(default_factory=list)
    touching: set = field(default_factory=set)
    meshing: list[tuple[str, str]] = field(default_factory=list)
    ignored: set = field(default_factory=set)  # owner pairs whose clashes the design accepts
    probes: list[Probe] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    seconds: dict = field(default_factory=dict)

    def add(self, solid: CadSolid) -> CadSolid:
        if any(s.name == solid.name for s in self.solids):
            raise ValueError(f"two solids are called {solid.name!r}")
        self.solids.append(solid)
        return solid

    def solid(self, name: str) -> CadSolid:
        for s in self.solids:
            if s.name == name:
                return s
        raise KeyError(name)

    def touch(self, a: str, b: str) -> None:
        self.touching.add(frozenset((a, b)))

    @property
    def printable(self) -> list[CadSolid]:
        return [s for s in self.solids if s.printable]
