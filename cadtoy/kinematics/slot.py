"""Slotted connections: the slot a lever needs, and the straight-line drive that gives its target.

The slot runs along the lever (``chain.slot_direction``): from the hinge axis out through the
handle's frame-0 point, perpendicular to the axis. The handle pin slides radially in it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cadtoy.kinematics.chain import FeatureChain, HandleMotion, feature_chains, slot_direction
from cadtoy.spec.model import Toy


@dataclass(frozen=True, eq=False)
class Slot:
    """The slot cut in ``component``: the line through ``point`` (3,) along unit ``direction``
    (3,), world at frame 0, fixed in the component. Over the cycle the handle runs from ``lo`` to
    ``hi`` mm along it, measured from ``point``; the cut must cover that plus the clearance."""

    component: str
    point: np.ndarray
    direction: np.ndarray
    lo: float
    hi: float

    @property
    def travel(self) -> float:
        """The handle's travel along the slot, mm."""
        return self.hi - self.lo


def slot_of(chain: FeatureChain, values: np.ndarray, target: HandleMotion) -> Slot:
    """The slot of a slotted one-hinge ``chain`` solved to ``values`` (N, 1) for ``target`` (in
    the anchor's frame-0 coordinates)."""
    handle, joint = chain.handles[0], chain.joints[0]
    point = handle.point if target.point is None else np.asarray(target.point, float)
    d = slot_direction(joint, point)
    lever = joint.motion(values[:, 0])
    local = lever.inverse().apply_each(np.asarray(target.points, float))
    s = (local - point) @ d
    return Slot(handle.component, point, d, float(s.min()), float(s.max()))


def slot_drive(toy: Toy, component: str, direction: np.ndarray) -> np.ndarray:
    """(N, 3) positions of a handle moving on the straight line through its frame-0 point along
    ``direction`` that turn the slotted lever ``component`` through exactly its target angles.

    World positions, or the parent's frame-0 coordinates for a decomposed component: what
    ``simulate`` expects. ValueError if the line leaves the plane the lever turns in, or runs
    along the lever at some frame.
    """
    chain = feature_chains(toy).chain_of(component)
    handle = chain.handles[0]
    if handle.connection != "slotted":
        raise ValueError(f"{component!r} has a {handle.connection} handle, not a slotted one")
    hinge = toy.component(chain.components[0])
    theta = np.zeros(toy.frames) if hinge.joint_values is None else hinge.joint_values
    a, o = hinge.joint.axis, hinge.joint.origin
    v = np.asarray(direction, float) / np.linalg.norm(direction)
    if abs(v @ a) > 1e-9:
        raise ValueError(f"the drive line of {component!r} must be perpendicular to its hinge axis")
    lever = hinge.joint.motion(theta)
    w = lever.R @ slot_direction(hinge.joint, handle.point)  # (N, 3) slot direction over the cycle
    across = np.cross(v, w) @ a
    if np.any(np.abs(across) < 1e-9):
        raise ValueError(f"the drive line of {component!r} runs along its slot: pick another one")
    s = -(np.cross(handle.point - o, w) @ a) / across
    points = handle.point + np.outer(s, v)
    if chain.relative or chain.anchor == "base":
        return points
    return toy.component(chain.anchor).motion.apply_each(points)
