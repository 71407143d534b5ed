"""Motion decomposition (paper 5.2): drive a child in its parent's frame, the parent on its own.

When one part cannot produce a component's motion, two parts can: one drives the parent
component, the other the child *relative to the parent* (for the crocodile's boy, a turntable
turns the plate and a cam lifts the body on it). The decomposed component is listed in
``options.decompose``; its handle motion is then given in the parent's frame-0 coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from cadtoy.kinematics.chain import HandleMotion, feature_chains
from cadtoy.kinematics.simulate import handle_targets
from cadtoy.spec.model import Handle, Region, Toy

DELTA_F = 0.05  # the paper's delta_f, a fraction of the box diagonal


def needs_decomposition(sqrt_e: float, toy: Toy, component: str) -> bool:
    """The paper's rule: a part driving ``component`` with fit error ``sqrt_e`` = sqrt(E_i) (Eq. 3,
    mm) calls for decomposition if sqrt(E_i) > N * delta_f and the component has a parent
    component to share the motion with."""
    has_parent = toy.component(component).parent != "base"
    return has_parent and sqrt_e > toy.frames * DELTA_F * toy.box.diagonal


@dataclass(frozen=True, eq=False)
class Decomposition:
    """``toy``: the toy to synthesise, ``component`` listed in ``options.decompose`` and a handle
    on ``parent``. ``child``: the component's handle target in the parent's frame-0 coordinates
    (what its part must produce); ``parent_target``: the parent handle's world target."""

    toy: Toy
    component: str
    parent: str
    child: HandleMotion
    parent_target: HandleMotion


def decompose(toy: Toy, component: str) -> Decomposition:
    """Decompose ``component``'s motion into its parent's and its own relative to the parent.

    A parent without a handle gets a rigid one at the centre of its frame-0 bounding box, free
    to move within that box. ValueError if ``component`` has no handle or no parent component.
    """
    comp = toy.component(component)
    if comp.parent == "base":
        raise ValueError(f"{component!r} hangs from the base: only a child of a component can be "
                         "decomposed")
    handled = {h.component for h in toy.handles}
    if component not in handled:
        raise ValueError(f"{component!r} has no handle to drive it")
    handles = toy.handles
    if comp.parent not in handled:
        lo, hi = toy.component(comp.parent).shape.bounds
        handles += (Handle(comp.parent, "rigid", (lo + hi) / 2, Region.from_aabb(lo, hi)),)
    names = toy.options.decompose
    options = replace(toy.options, decompose=names + (component,) * (component not in names))
    out = replace(toy, handles=handles, options=options)
    feature_chains(out)  # validate the new layout
    targets = handle_targets(out)
    return Decomposition(out, component, comp.parent, targets[component], targets[comp.parent])
