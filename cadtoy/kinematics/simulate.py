"""The simulated motion of every feature component, driven by the handles (paper 4.3).

``simulate(toy, motions)`` solves every chain (parents first: a chain's anchor moves before the
chain does) and composes the world motion of every component: a child's world motion is its
parent's composed with its own joint motion; a ``free`` component is posed by its handle (a
translational handle translates it and keeps its frame-0 orientation). Passing the previous
``Simulation`` re-solves only the chains whose handle motions changed (compared by identity, so
reuse unchanged ``HandleMotion`` objects) or whose anchors moved, warm-started from the previous
solution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cadtoy.kinematics.chain import FeatureChain, HandleMotion, feature_chains, joint_motion
from cadtoy.kinematics.errors import ComponentError, component_errors
from cadtoy.kinematics.ik import IKResult, Infeasibility, solve_chain
from cadtoy.kinematics.slot import Slot, slot_of
from cadtoy.rigid import RigidMotion
from cadtoy.spec.model import Toy


@dataclass(frozen=True, eq=False)
class Simulation:
    """``motions``: world motion of every component (what ``motion/<component>.csv`` holds);
    ``joint_values``: (N,) per hinge or slider component, rad or mm relative to frame 0;
    ``results``: the IK result per chain name; ``slots``: per slotted handle's component;
    ``inputs``: the handle motions simulated, by handle component."""

    toy: Toy
    inputs: dict[str, HandleMotion]
    motions: dict[str, RigidMotion]
    joint_values: dict[str, np.ndarray]
    results: dict[str, IKResult]
    slots: dict[str, Slot]

    @property
    def problems(self) -> tuple[Infeasibility, ...]:
        return tuple(p for r in self.results.values() for p in r.problems)

    @property
    def feasible(self) -> bool:
        return not self.problems

    def errors(self) -> dict[str, ComponentError]:
        """TOYSPEC error measures of every component against its target."""
        return component_errors(self.toy, self.motions)


def handle_targets(toy: Toy) -> dict[str, HandleMotion]:
    """What each handle would do if the mechanism were perfect: its point and rotation carried by
    its component's target motion (in the parent's frame for a decomposed component)."""
    out = {}
    for h in toy.handles:
        comp = toy.component(h.component)
        motion = comp.motion
        if h.component in toy.options.decompose:
            motion = toy.component(comp.parent).motion.inverse().compose(motion)
        rotations = motion.R if h.connection == "rigid" else None
        out[h.component] = HandleMotion(motion.apply(h.point[None])[:, 0], rotations)
    return out


def simulate(
    toy: Toy,
    motions: dict[str, HandleMotion],
    *,
    previous: Simulation | None = None,
    tol: float | None = None,
) -> Simulation:
    """Simulate ``toy`` driven by ``motions`` (one per handle, by component name; the same
    ``tol`` as any ``previous``). See ``solve_chain`` for ``tol``."""
    if previous is not None and previous.toy is not toy:
        raise ValueError("previous is a simulation of another toy: pass previous=None")
    chains = feature_chains(toy)
    missing = {h.component for h in toy.handles} - motions.keys()
    if missing:
        raise ValueError(f"no handle motion for {sorted(missing)}")
    n = toy.frames
    for name, m in motions.items():
        if np.shape(m.points) != (n, 3) or (m.rotations is not None
                                            and np.shape(m.rotations) != (n, 3, 3)):
            raise ValueError(f"handle motion of {name!r}: points must be ({n}, 3) and rotations "
                             f"({n}, 3, 3), one row per frame")
    relative = set(toy.options.decompose)
    changed = {k for k, m in motions.items() if previous is None or previous.inputs.get(k) is not m}
    values = {c.name: np.zeros(n) for c in toy.components if c.joint.dof}
    results, slots = {}, {}
    if previous is not None:
        values.update(previous.joint_values)
        results.update(previous.results)
        slots.update(previous.slots)
    dirty = {name for name in chains.free if name in changed}
    world: dict[str, RigidMotion] = {}

    def moved(name: str) -> bool:
        while name != "base":
            if name in dirty:
                return True
            comp = toy.component(name)
            if comp.joint.type == "free" and name not in relative:
                return False
            name = comp.parent
        return False

    def pose(name: str) -> RigidMotion | None:
        if name == "base":
            return None
        if name not in world:
            world[name] = (previous.motions[name] if previous is not None and not moved(name)
                           else _compose(toy, name, values, motions, relative, pose))
        return world[name]

    for chain in chains.chains:
        if previous is not None and not moved(chain.anchor) and not (
            changed & {h.component for h in chain.handles}
        ):
            continue
        anchor = None if chain.relative else pose(chain.anchor)
        targets = tuple(_in_frame(anchor, motions[h.component]) for h in chain.handles)
        result = solve_chain(chain, targets, start=_start(chain, results.get(chain.name)), tol=tol)
        results[chain.name] = result
        for name, v in zip(chain.components, result.values.T, strict=True):
            values[name] = v
        dirty.update(chain.components)
        if chain.handles[0].connection == "slotted":
            slots[chain.handles[0].component] = slot_of(chain, result.values, targets[0])
    for c in toy.components:
        pose(c.name)
    return Simulation(toy, dict(motions), world, values, results, slots)


def _compose(toy, name, values, motions, relative, pose) -> RigidMotion:
    comp = toy.component(name)
    parent = pose(comp.parent)
    if comp.joint.type == "free":
        own = _handle_pose(toy, name, motions[name])
        return parent.compose(own) if parent is not None and name in relative else own
    if comp.joint.type == "fixed":
        return parent if parent is not None else RigidMotion.identity(toy.frames)
    own = joint_motion(comp.joint, values[name])
    return own if parent is None else parent.compose(own)


def _handle_pose(toy: Toy, name: str, motion: HandleMotion) -> RigidMotion:
    """The pose a handle gives a free component: rotation (rigid only) about its point."""
    handle = next(h for h in toy.handles if h.component == name)
    point = handle.point if motion.point is None else np.asarray(motion.point, float)
    if handle.connection == "translational":
        R = np.broadcast_to(np.eye(3), (len(motion.points), 3, 3)).copy()
    elif motion.rotations is None:
        raise ValueError(f"rigid handle on {name!r} needs rotations (N, 3, 3)")
    else:
        R = np.asarray(motion.rotations, float)
    return RigidMotion(R, np.asarray(motion.points, float) - R @ point)


def _in_frame(anchor: RigidMotion | None, motion: HandleMotion) -> HandleMotion:
    """``motion`` expressed in the frame-0 coordinates of the moving ``anchor`` (None: world)."""
    if anchor is None:
        return motion
    inv = anchor.inverse()
    rotations = None if motion.rotations is None else inv.R @ motion.rotations
    return HandleMotion(inv.apply_each(np.asarray(motion.points, float)), rotations, motion.point)


def _start(chain: FeatureChain, previous: IKResult | None) -> np.ndarray:
    """(N, dof) initial guess: the previous solution if feasible, else the target joint values."""
    return previous.values if previous is not None and previous.feasible else chain.target_values
