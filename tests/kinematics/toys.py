"""Build Toy objects straight from the model dataclasses (no spec loader): components from joint
definitions and joint-value arrays, world motion of a child = parent world motion o joint motion."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cadtoy.rigid import RigidMotion
from cadtoy.spec.model import Box, Component, Handle, Joint, Options, Printer, Region, Shape, Toy

_CUBE = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)], float) - 0.5
_FACES = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                   [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])


def box_shape(center, size) -> Shape:
    center, size = np.asarray(center, float), np.asarray(size, float)
    return Shape("box", center + _CUBE * size, _FACES.copy(), {"center": center, "size": size})


def hinge(origin, axis, limits=None) -> Joint:
    axis = np.asarray(axis, float)
    return Joint("hinge", np.asarray(origin, float), axis / np.linalg.norm(axis), limits)


def slider(axis, limits=None) -> Joint:
    axis = np.asarray(axis, float)
    return Joint("slider", np.zeros(3), axis / np.linalg.norm(axis), limits)


FIXED = Joint("fixed")
FREE = Joint("free")


@dataclass
class Part:
    """A component to build: ``values`` (N,) joint values, or ``motion`` for a free one; neither:
    static relative to its parent."""

    name: str
    parent: str
    joint: Joint
    center: tuple
    size: tuple = (10, 10, 10)
    values: np.ndarray | None = None
    motion: RigidMotion | None = None


def make_toy(parts, handles, frames, *, box=(200, 100, 200), decompose=()) -> Toy:
    """``handles``: (component, connection, point) triples."""
    world: dict[str, RigidMotion] = {"base": RigidMotion.identity(frames)}
    components = []
    for p in parts:
        if p.joint.type == "free":
            motion = p.motion if p.motion is not None else RigidMotion.identity(frames)
        else:
            values = np.zeros(frames) if p.values is None else np.asarray(p.values, float)
            motion = world[p.parent].compose(p.joint.motion(values))
        world[p.name] = motion
        animated = p.values is not None or p.motion is not None
        components.append(Component(p.name, p.parent, p.joint, box_shape(p.center, p.size), motion,
                                    None if p.values is None else np.asarray(p.values, float),
                                    animated))
    shapes = {c.name: c.shape for c in components}
    hs = tuple(Handle(c, kind, np.asarray(pt, float), Region.from_aabb(*shapes[c].bounds))
               for c, kind, pt in handles)
    return Toy("test-toy", frames, Box(np.zeros(3), np.asarray(box, float)), tuple(components), hs,
               Options(decompose=tuple(decompose)), Printer())


def cycle(frames: int) -> np.ndarray:
    """(N,) 2 pi t_j."""
    return 2 * np.pi * np.arange(frames) / frames
