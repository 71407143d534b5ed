"""The simulated motion of every feature component, driven by the handles (paper 4.3).

``simulate(toy, motions)`` solves every chain (parents first: a chain's anchor moves before the
chain does) and composes the world motion of every component: a child's world motion is its
parent's composed with its own joint motion; a ``free`` component is posed by its handle (a
translational handle translates it and keeps its frame-0 orientation). Passing the previous
``Simulation`` re-solves only the chains whose handle motions changed (compared by identity, so
reuse unchanged ``HandleMotion`` objects) or whose anchors moved, warm-started from the previous
solution. A one-joint chain that would find its previous solution again keeps it: when its new
handle motions hold the same bits, or when only the anchor of a chain solved relative to it moved.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from cadtoy.kinematics.chain import (
    FeatureChain,
    FeatureChains,
    HandleMotion,
    feature_chains,
    joint_motion,
)
from cadtoy.kinematics.errors import ComponentError, component_errors
from cadtoy.kinematics.ik import IKResult, Infeasibility, solve_chain
from cadtoy.kinematics.slot import Slot, slot_of
from cadtoy.rigid import RigidMotion
from cadtoy.spec.model import Component, Handle, Toy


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
        motion = target_motion(toy, h)
        rotations = motion.R if h.connection == "rigid" else None
        out[h.component] = HandleMotion(motion.apply(h.point[None])[:, 0], rotations)
    return out


def target_motion(toy: Toy, handle: Handle) -> RigidMotion:
    """The target motion of the handle's component: world, or in the parent's frame-0
    coordinates for a decomposed component."""
    comp = toy.component(handle.component)
    if handle.component in toy.options.decompose:
        return toy.component(comp.parent).motion.inverse().compose(comp.motion)
    return comp.motion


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
    layout = _layout(toy)
    missing = layout.handles.keys() - motions.keys()
    if missing:
        raise ValueError(f"no handle motion for {sorted(missing)}")
    n = toy.frames
    inputs = {} if previous is None else previous.inputs
    changed = {k for k, m in motions.items() if inputs.get(k) is not m}
    new = {k for k in changed if not _same_motion(motions[k], inputs.get(k))}  # by value
    for name, m in motions.items():  # the unchanged ones were checked when first simulated
        if name in changed and (np.shape(m.points) != (n, 3) or (
                m.rotations is not None and np.shape(m.rotations) != (n, 3, 3))):
            raise ValueError(f"handle motion of {name!r}: points must be ({n}, 3) and rotations "
                             f"({n}, 3, 3), one row per frame")
    if previous is None:
        values = {name: np.zeros(n) for name in layout.dof}
        results, slots = {}, {}
    else:
        values, results, slots = (dict(previous.joint_values), dict(previous.results),
                                  dict(previous.slots))
    dirty = changed.intersection(layout.chains.free)
    world: dict[str, RigidMotion] = {}

    def pose(name: str) -> RigidMotion | None:
        if name == "base":
            return None
        if name not in world:
            world[name] = (previous.motions[name]
                           if previous is not None and dirty.isdisjoint(layout.up[name])
                           else _compose(layout, name, values, results, motions,
                                    pose(layout.parent[name])))
        return world[name]

    for chain, driven in zip(layout.chains.chains, layout.driven, strict=True):
        name = chain.name
        if previous is not None:
            still = dirty.isdisjoint(layout.up.get(chain.anchor, ()))  # the anchor has not moved
            if still and changed.isdisjoint(driven):
                continue
            if (new.isdisjoint(driven) and (still or chain.relative)
                    and _repeatable(chain, results[name])):  # the same solution again
                dirty.update(chain.components)
                continue
        anchor = None if chain.relative else pose(chain.anchor)
        targets = tuple(_in_frame(anchor, motions[h.component]) for h in chain.handles)
        result = solve_chain(chain, targets, start=_start(chain, results.get(name)), tol=tol)
        results[name] = result
        for component, v in zip(chain.components, result.values.T, strict=True):
            values[component] = v
        dirty.update(chain.components)
        if chain.handles[0].connection == "slotted":
            slots[chain.handles[0].component] = slot_of(chain, result.values, targets[0])
    for name in layout.parent:
        pose(name)
    return Simulation(toy, dict(motions), world, values, results, slots)


@dataclass(frozen=True, eq=False)
class _Layout:
    """What ``simulate`` looks up about a toy, once per Toy object. ``parent``: every
    component's, in the toy's order; ``up[c]``: the components whose new joint values or handle
    motions move ``c`` (itself and its ancestors up to a free component posed in the world);
    ``dof``: the hinge and slider components; ``own[c]``: (chain name, index) of a component whose
    joint motion is the chain's ``IKResult.motions[index]`` (the first joint of its chain); per
    chain, the handle components it is ``driven`` by."""

    frames: int
    chains: FeatureChains
    components: dict[str, Component]
    handles: dict[str, Handle]
    relative: frozenset[str]
    parent: dict[str, str]
    up: dict[str, frozenset[str]]
    dof: tuple[str, ...]
    own: dict[str, tuple[str, int]]
    driven: tuple[frozenset[str], ...]


@lru_cache(maxsize=32)
def _layout(toy: Toy) -> _Layout:
    components = {c.name: c for c in toy.components}
    relative = frozenset(toy.options.decompose)

    def posed(c: Component) -> bool:  # posed in the world, whatever its ancestors do
        return c.joint.type == "free" and c.name not in relative

    up = {}
    for name, node in components.items():
        path = [name]
        while node.parent != "base" and not posed(node):
            node = components[node.parent]
            path.append(node.name)
        up[name] = frozenset(path)
    chains = feature_chains(toy)
    return _Layout(
        toy.frames, chains, components, {h.component: h for h in toy.handles},
        relative, {name: c.parent for name, c in components.items()}, up,
        tuple(c.name for c in toy.components if c.joint.dof),
        {c: (ch.name, i) for ch in chains.chains for i, c in enumerate(ch.components)
         if ch.parents[i] < 0},
        tuple(frozenset(h.component for h in ch.handles) for ch in chains.chains),
    )


def _compose(layout: _Layout, name: str, values, results, motions, parent: RigidMotion | None
             ) -> RigidMotion:
    comp = layout.components[name]
    if comp.joint.type == "free":
        own = _handle_pose(layout.handles[name], motions[name])
        return parent.compose(own) if parent is not None and name in layout.relative else own
    if comp.joint.type == "fixed":
        return parent if parent is not None else RigidMotion.identity(layout.frames)
    chain, i = layout.own.get(name, (None, 0))
    own = joint_motion(comp.joint, values[name]) if chain is None else results[chain].motions[i]
    return own if parent is None else parent.compose(own)


def _handle_pose(handle: Handle, motion: HandleMotion) -> RigidMotion:
    """The pose a handle gives a free component: rotation (rigid only) about its point."""
    point = handle.point if motion.point is None else np.asarray(motion.point, float)
    if handle.connection == "translational":
        R = np.broadcast_to(np.eye(3), (len(motion.points), 3, 3)).copy()
    elif motion.rotations is None:
        raise ValueError(f"rigid handle on {handle.component!r} needs rotations (N, 3, 3)")
    else:
        R = np.asarray(motion.rotations, float)
    return RigidMotion(R, np.asarray(motion.points, float) - R @ point)


def _same_motion(a: HandleMotion, b: HandleMotion | None) -> bool:
    """True if ``a`` and ``b`` hold the same bits in the same memory layouts."""
    return (b is not None and _same(a.points, b.points) and _same(a.rotations, b.rotations)
            and _same(a.point, b.point))


def _same(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is b
    return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.dtype == b.dtype
            and a.shape == b.shape and a.strides == b.strides and a.tobytes() == b.tobytes())


def _repeatable(chain: FeatureChain, result: IKResult) -> bool:
    """True if solving ``chain`` again for the targets that gave ``result``, from ``result``,
    gives ``result`` bit for bit: a closed form that ignores its start (no joint, a slider), or
    a hinge's, whose start only picks the turn (not from 0: a zero's sign could flip)."""
    if chain.dof != 1:
        return chain.dof == 0
    return chain.joints[0].type == "slider" or (result.feasible and result.values[0, 0] != 0)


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
