"""Feature chains: which joints each handle drives, in which order they are solved (paper 4.3).

A handle on component ``c`` drives the hinge and slider joints on the path from ``c`` up to its
*anchor*: the nearest ancestor that is "base", a ``free`` component, or carries a handle of its
own. Handles whose paths share a joint are solved together as one chain. An anchor's motion is
known before its chain is solved (chains are ordered parents first), so a decomposed component
(``options.decompose``) is a one-joint chain whose handle motion is given in its parent's frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from cadtoy.rigid import RigidMotion, identities
from cadtoy.spec.model import Handle, Joint, Toy


@dataclass(frozen=True, eq=False)
class HandleMotion:
    """What a mechanism part's free end does over the cycle.

    ``points`` (N, 3) float: positions of the handle, mm, world (in the parent component's
    frame-0 coordinates for a decomposed component). ``rotations`` (N, 3, 3) float, rigid
    connections only: the rotation of the driven component relative to its frame-0 pose.
    ``point`` (3,) float: the attachment point on the component at frame 0, when the synthesis
    has moved it away from the spec's ``Handle.point``.
    """

    points: np.ndarray
    rotations: np.ndarray | None = None
    point: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class FeatureChain:
    """The joints a group of handles drives, solved in the frame-0 coordinates of ``anchor``.

    ``components`` are the hinge and slider components solved, parents first, with their
    ``joints``; ``parents[i]`` is the index of joint i's nearest solved ancestor (-1: the
    anchor). ``handles[h]`` sits on a component carried by joint ``nodes[h]`` (-1: the anchor
    itself, a zero-DOF chain). ``corners[h]`` (8, 3) are the frame-0 AABB corners of the handle's
    component (the points a rigid handle's residual is measured on). ``relative``: the handle
    motions are given in the anchor's frame (decomposition). ``scale``: the box diagonal, mm.
    ``target_values`` (N, dof): the components' target joint values (zeros where static).
    """

    anchor: str
    components: tuple[str, ...]
    joints: tuple[Joint, ...]
    parents: tuple[int, ...]
    handles: tuple[Handle, ...]
    nodes: tuple[int, ...]
    corners: tuple[np.ndarray, ...]
    relative: bool
    scale: float
    target_values: np.ndarray

    @cached_property
    def name(self) -> str:
        return "+".join(h.component for h in self.handles)

    @property
    def dof(self) -> int:
        return len(self.joints)

    def acts_on(self, joint: int, node: int) -> bool:
        """True if joint index ``joint`` moves the component carried by joint ``node``."""
        while node >= 0:
            if node == joint:
                return True
            node = self.parents[node]
        return False

    def forward(self, q: np.ndarray) -> list[RigidMotion]:
        """Each solved component's motion in the anchor's frame-0 coordinates, values (F, dof)."""
        out: list[RigidMotion] = []
        for i, (joint, parent) in enumerate(zip(self.joints, self.parents, strict=True)):
            own = joint_motion(joint, q[:, i])
            if parent >= 0:
                up = out[parent]
                own = RigidMotion(up.R @ own.R, (up.R @ own.t[..., None])[..., 0] + up.t)
            out.append(own)
        return out

    def jacobian(self, motions: list[RigidMotion], node: int, x: np.ndarray) -> np.ndarray:
        """(F, P, 3, dof) derivatives of points ``x`` (F, P, 3) carried by joint ``node`` (-1: the
        anchor) with respect to the joint values, at the configuration ``motions``."""
        out = np.zeros((*x.shape, self.dof))
        for i, (joint, parent) in enumerate(zip(self.joints, self.parents, strict=True)):
            if not self.acts_on(i, node):
                continue
            R = np.eye(3) if parent < 0 else motions[parent].R  # the joint's current frame
            axis = R @ joint.axis
            if joint.type == "slider":
                out[..., i] = axis[..., None, :]
                continue
            origin = joint.origin if parent < 0 else motions[parent].apply_each(
                np.broadcast_to(joint.origin, (len(x), 3)))
            out[..., i] = _cross(axis[..., None, :], x - origin[..., None, :])
        return out

    def free_dof(self) -> int:
        """Joints the handles leave undetermined: dof minus the Jacobian's generic rank (the
        largest over a few configurations, so a singular frame-0 pose does not count)."""
        if self.dof == 0 or self.handles[0].connection == "slotted":
            return 0
        rng = np.random.default_rng(0)
        rank = 0
        for q in (np.zeros((1, self.dof)), *rng.uniform(-0.5, 0.5, (3, 1, self.dof))):
            motions = self.forward(q)
            cols = []
            for h, node, corners in zip(self.handles, self.nodes, self.corners, strict=True):
                local = corners if h.connection == "rigid" else h.point[None]
                x = local[None] if node < 0 else motions[node].apply(local)
                cols.append(self.jacobian(motions, node, x).reshape(-1, self.dof))
            rank = max(rank, np.linalg.matrix_rank(np.concatenate(cols), tol=1e-6 * self.scale))
        return self.dof - rank


@dataclass(frozen=True, eq=False)
class FeatureChains:
    """Every chain of a toy in solve order, and the components nothing drives.

    ``free`` are the ``free`` components, posed directly by their handles. ``undriven`` are hinge
    and slider components no handle reaches: they keep their frame-0 joint value.
    """

    toy: Toy
    chains: tuple[FeatureChain, ...]
    free: tuple[str, ...]
    undriven: tuple[str, ...]

    def chain_of(self, component: str) -> FeatureChain:
        """The chain that solves ``component``'s joint or carries its handle."""
        for chain in self.chains:
            if component in chain.components or component in (h.component for h in chain.handles):
                return chain
        raise KeyError(f"{component!r} is in no feature chain (free, fixed or undriven)")


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross`` over the last axis, broadcast, without its overhead (the IK's inner loop)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def joint_motion(joint: Joint, values: np.ndarray) -> RigidMotion:
    """``joint.motion(values)`` for a hinge or slider, by Rodrigues' formula (no scipy: this is the
    IK's inner loop). ``values`` (F,) rad or mm."""
    a = joint.axis
    if joint.type == "slider":
        return RigidMotion(identities(len(values)), values[:, None] * a)
    eye, K, KK = _rodrigues(tuple(np.asarray(a, float).tolist()))
    R = eye + np.sin(values) * K + (1 - np.cos(values)) * KK  # (9, F)
    R = np.ascontiguousarray(R.T).reshape(-1, 3, 3)  # C order: matmul's sums follow the layout
    return RigidMotion(R, joint.origin - R @ joint.origin)


@lru_cache(maxsize=256)
def _rodrigues(a: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(I, K, K @ K) of Rodrigues' formula for the unit axis ``a``, once per axis, as (9, 1)
    columns (elementwise over frames, an (F, 3, 3) layout has inner loops of 3 elements)."""
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    out = tuple(m.reshape(9, 1) for m in (np.eye(3), K, K @ K))
    for m in out:
        m.flags.writeable = False
    return out


def slot_direction(joint: Joint, point: np.ndarray) -> np.ndarray:
    """(3,) unit direction of the slot for a handle at ``point`` on a one-hinge lever.

    The slot runs along the lever: from the hinge axis out through the handle point,
    perpendicular to the axis. A follower moving across the lever then slides radially in it.
    """
    q = np.asarray(point, float) - joint.origin
    radial = q - (q @ joint.axis) * joint.axis
    length = np.linalg.norm(radial)
    if length < 1e-9:
        raise ValueError("slotted handle on the hinge axis: move the handle point off the axis")
    return radial / length


@lru_cache(maxsize=32)
def feature_chains(toy: Toy) -> FeatureChains:
    """Build (once per Toy object) the feature chains of ``toy``; ValueError on a bad layout."""
    by_name = {c.name: c for c in toy.components}
    handled = {}
    for h in toy.handles:
        if h.component in handled:
            raise ValueError(f"component {h.component!r} has two handles: keep one")
        handled[h.component] = h
    decompose = set(toy.options.decompose)
    for name in decompose:
        comp = by_name.get(name)
        if comp is None or name not in handled:
            raise ValueError(f"options.decompose: {name!r} is no component with a handle")
        if comp.parent == "base" or comp.parent not in handled:
            raise ValueError(
                f"decomposed component {name!r} needs a handle on its parent {comp.parent!r}: "
                "build the toy with cadtoy.kinematics.decompose(toy, name)"
            )
    free = tuple(c.name for c in toy.components if c.joint.type == "free")
    for name in free:
        h = handled.get(name)
        if h is None or h.connection == "slotted":
            raise ValueError(f"free component {name!r} needs a rigid or translational handle")

    def stops(name: str) -> bool:
        return name == "base" or name in handled or by_name[name].joint.type == "free"

    paths = {}  # handle component -> (anchor, DOF components root first)
    for name in handled:
        if by_name[name].joint.type == "free":
            continue
        path, node = [], name
        while True:
            if by_name[node].joint.dof:
                path.append(node)
            node = by_name[node].parent
            if stops(node):
                break
        paths[name] = (node, path[::-1])

    groups: list[list[str]] = []  # handles whose paths share a joint
    for name in handled:
        if name not in paths:
            continue
        joined = [g for g in groups if set(paths[name][1]) & {c for n in g for c in paths[n][1]}]
        for g in joined:
            groups.remove(g)
        groups.append(sum(joined, []) + [name])

    order = {c.name: i for i, c in enumerate(toy.components)}
    chains = [_chain(toy, [handled[n] for n in g], paths, decompose) for g in groups]
    chains.sort(key=lambda ch: order.get(ch.anchor, -1))
    solved = {c for ch in chains for c in ch.components}
    undriven = tuple(c.name for c in toy.components if c.joint.dof and c.name not in solved)
    return FeatureChains(toy, tuple(chains), free, undriven)


def _chain(toy: Toy, handles: list[Handle], paths: dict, decompose: set) -> FeatureChain:
    anchor = paths[handles[0].component][0]
    order = {c.name: i for i, c in enumerate(toy.components)}
    names = sorted({c for h in handles for c in paths[h.component][1]}, key=order.__getitem__)
    index = {n: i for i, n in enumerate(names)}

    def carrier(name: str) -> int:  # index of the nearest solved ancestor-or-self, -1 the anchor
        while name != anchor:
            if name in index:
                return index[name]
            name = toy.component(name).parent
        return -1

    joints = tuple(toy.component(n).joint for n in names)
    parents = tuple(carrier(toy.component(n).parent) for n in names)
    nodes = tuple(carrier(h.component) for h in handles)
    for h in handles:
        if h.connection == "slotted":
            if len(handles) > 1 or len(joints) != 1 or joints[0].type != "hinge":
                raise ValueError(
                    f"slotted handle on {h.component!r} needs a chain of exactly one hinge and no "
                    "other handle (paper 4.3): use a translational or rigid connection"
                )
            slot_direction(joints[0], h.point)
    relative = any(h.component in decompose for h in handles)
    corners = tuple(toy.component(h.component).shape.corners for h in handles)
    target = [toy.component(n).joint_values for n in names]
    target = np.column_stack([np.zeros(toy.frames) if v is None else v for v in target] or
                             [np.zeros((toy.frames, 0))])
    chain = FeatureChain(
        anchor, tuple(names), joints, parents, tuple(handles), nodes, corners, relative,
        toy.box.diagonal, target,
    )
    if chain.free_dof():
        raise ValueError(
            f"the handles on {chain.name!r} leave {chain.free_dof()} of the {chain.dof} joints "
            f"{list(names)} undetermined (paper 4.3: handles must fix a feature's motion): make a "
            "joint fixed, add a handle or use a rigid connection"
        )
    return chain
