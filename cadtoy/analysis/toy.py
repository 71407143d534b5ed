"""Target analysis of a loaded toy: its handles' target trajectories, as the paper analyses them."""

from __future__ import annotations

from cadtoy.analysis.analyze import Analysis, HandleProbe, analyze
from cadtoy.spec.model import Handle, Toy


def handle_source(toy: Toy, handle: Handle):
    """What to analyse for a handle: a probe for a rigid connection (the part drives the
    component's orientation, so a handle on a rotation centre is perturbed), the plain target
    trajectory (N, 3) for translational and slotted ones. A decomposed component's motion is
    taken relative to its parent (what its own part has to make, paper 5.2)."""
    comp = toy.component(handle.component)
    motion = comp.motion
    if comp.name in toy.options.decompose:
        motion = toy.component(comp.parent).motion.inverse().compose(motion)
    if handle.connection != "rigid":
        return motion.apply(handle.point[None])[:, 0]
    return HandleProbe(handle.point, lambda p: motion.apply(p[None])[:, 0])


def analyze_toy(toy: Toy, exclude: frozenset[str] = frozenset()) -> Analysis:
    """Analyse every handle of ``toy`` but those on the ``exclude`` components, and initialise
    their driving axes (paper 5.2)."""
    return analyze({h.name: handle_source(toy, h) for h in toy.handles
                    if h.component not in exclude}, toy.box)
