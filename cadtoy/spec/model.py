"""The typed, immutable model of a toy that the whole pipeline reads (TOYSPEC.md version 1).

All positions are world coordinates at frame 0, mm; angles inside the model are radians.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cadtoy.rigid import RigidMotion
from cadtoy.spec.gear_train import GearTrain
from part_templates.printer import Printer  # the one printer profile (build123d-free)

PART_TYPES = (
    "ellipse_cam", "snail_cam", "double_cam", "crank_slider", "quick_return", "gear", "belt_pulley",
)
JOINT_TYPES = ("hinge", "slider", "fixed", "free")
CONNECTIONS = ("rigid", "translational", "slotted")


@dataclass(frozen=True, eq=False)
class Box:
    """The assembly box; its top face (y = max[1]) is the feature base."""

    min: np.ndarray  # (3,)
    size: np.ndarray  # (3,)

    @property
    def max(self) -> np.ndarray:
        return self.min + self.size

    @property
    def center(self) -> np.ndarray:
        return self.min + self.size / 2

    @property
    def diagonal(self) -> float:
        return float(np.linalg.norm(self.size))


@dataclass(frozen=True, eq=False)
class Joint:
    """``type`` in JOINT_TYPES. Hinge and slider carry ``origin`` (3,), unit ``axis`` (3,) and
    optional ``limits`` (lo, hi) relative to frame 0: radians for a hinge, mm for a slider."""

    type: str
    origin: np.ndarray | None = None
    axis: np.ndarray | None = None
    limits: tuple[float, float] | None = None

    @property
    def dof(self) -> int:
        return 1 if self.type in ("hinge", "slider") else 0

    def motion(self, values: np.ndarray) -> RigidMotion:
        """Joint values (N,) (rad or mm) -> the joint's own motion in frame-0 world coordinates."""
        values = np.asarray(values, float)
        if self.type == "hinge":
            return RigidMotion.about_axis(self.origin, self.axis, values)
        if self.type == "slider":
            return RigidMotion.along_axis(self.axis, values)
        return RigidMotion.identity(len(values))


@dataclass(frozen=True, eq=False)
class Shape:
    """Frame-0 geometry as a triangle mesh. ``kind`` is mesh | box | cylinder | sphere;
    ``params`` keeps the primitive's spec values (center, size, axis, radius, height)."""

    kind: str
    vertices: np.ndarray  # (V, 3) float
    faces: np.ndarray  # (F, 3) int
    params: dict = field(default_factory=dict)
    source: Path | None = None

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) axis-aligned min and max corners."""
        return np.array([self.vertices.min(0), self.vertices.max(0)])

    @property
    def corners(self) -> np.ndarray:
        """(8, 3) corners of the axis-aligned bounding box (the error measure's points)."""
        lo, hi = self.bounds
        idx = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)])
        return np.where(idx == 1, hi, lo)


@dataclass(frozen=True, eq=False)
class Component:
    """One rigid piece of a feature. ``parent`` is "base" or another component's name.

    ``joint_values`` (N,) holds the target joint coordinate when the motion was given in joint
    space (or projected onto the joint); ``motion`` is the target world motion over the cycle.
    ``animated`` is False for a component whose spec gives no motion (static, or moved only by
    its parent)."""

    name: str
    parent: str
    joint: Joint
    shape: Shape
    motion: RigidMotion
    joint_values: np.ndarray | None
    animated: bool


@dataclass(frozen=True, eq=False)
class Region:
    """Where a handle point may move: an oriented box, frame 0.

    ``center`` (3,), ``axes`` (3, 3) rows are unit directions, ``half`` (3,) half extents."""

    center: np.ndarray
    axes: np.ndarray
    half: np.ndarray

    @classmethod
    def from_aabb(cls, lo: np.ndarray, hi: np.ndarray) -> Region:
        return cls((lo + hi) / 2, np.eye(3), (hi - lo) / 2)

    def contains(self, p: np.ndarray, tol: float = 1e-6) -> bool:
        local = self.axes @ (np.asarray(p, float) - self.center)
        return bool(np.logical_and.reduce(np.abs(local) <= self.half + tol, None))


@dataclass(frozen=True, eq=False)
class Handle:
    """Where the mechanism drives a component: ``connection`` in CONNECTIONS, ``point`` (3,)."""

    component: str
    connection: str
    point: np.ndarray
    region: Region

    @property
    def name(self) -> str:
        return self.component

    def target(self, toy: Toy) -> np.ndarray:
        """(N, 3) the target trajectory of the point, carried by its component's target motion."""
        return toy.component(self.component).motion.apply(self.point[None])[:, 0]


@dataclass(frozen=True)
class Options:
    seed: int = 0
    iterations: int = 3000
    parts: tuple[str, ...] = PART_TYPES
    decompose: tuple[str, ...] = ()  # components whose motion is driven in their parent's frame


@dataclass(frozen=True, eq=False)
class Toy:
    """A validated toy spec. ``components`` are ordered parents before children."""

    name: str
    frames: int
    box: Box
    components: tuple[Component, ...]
    handles: tuple[Handle, ...]
    options: Options
    printer: Printer
    path: Path | None = None
    warnings: tuple[str, ...] = ()
    gear_train: GearTrain | None = None  # the gear_train extension (docs/gear_train.md)

    def component(self, name: str) -> Component:
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(name)

    def children(self, name: str) -> list[Component]:
        return [c for c in self.components if c.parent == name]

    def chain(self, name: str) -> list[Component]:
        """The components from the root below "base" down to ``name``, root first."""
        out = []
        while name != "base":
            c = self.component(name)
            out.append(c)
            name = c.parent
        return out[::-1]

    @property
    def times(self) -> np.ndarray:
        """(N,) t_j = j / frames, cycles."""
        return np.arange(self.frames) / self.frames
