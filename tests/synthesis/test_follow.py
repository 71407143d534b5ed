"""An axis move keeps the motions of the parts on it: exactly where the handle offsets take it."""

from __future__ import annotations

import dataclasses

import numpy as np

from cadtoy.spec import load_toy
from cadtoy.synthesis.initialize import initialize
from cadtoy.synthesis.moves import Proposals
from tests.conftest import EXAMPLES


def test_follow_shifts_a_cam_follower_and_a_quick_return_slider_exactly():
    init = initialize(load_toy(EXAMPLES / "lazy-drawer-2" / "toy.yaml"), np.random.default_rng(0))
    design = init.design
    a = design.axes[0]
    on = design.on_axis(a.name)
    assert {(p.type, p.part.follower) for p in on} == {("double_cam", "translating_flat"),
                                                       ("quick_return", "slider_z")}
    moved = design.with_axis(dataclasses.replace(a, y=a.y + 3.0, z=a.z - 2.0))
    proposals = Proposals(init.toy, init.categories, {}, np.random.default_rng(1))
    new = proposals.follow(design, moved, a.name)
    theta = a.angles(init.toy.times)
    for p in on:
        q = new.part(p.name)
        assert q.part is not p.part
        np.testing.assert_allclose(q.part.handle(theta) + new.offset(q),
                                   p.part.handle(theta) + design.offset(p), atol=1e-9)
