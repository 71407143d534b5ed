"""The search sees the feature components: a part may not pass through a component other than
the one it drives and that one's ancestors, and a linkage driving a thin component by a peg
keeps room for the peg's bearing block (the CAD then need not carve the component)."""

from __future__ import annotations

import numpy as np
import pytest

from cadtoy.spec import load_toy
from cadtoy.synthesis.evaluate import FEATURE, PEG_ROOM, ROOM, thin_pegged
from cadtoy.synthesis.moves import Proposals
from tests.conftest import EXAMPLES
from tests.synthesis.realizable import pole_toy as _pole_toy


def test_thin_components_driven_through_a_translational_handle_need_room():
    assert thin_pegged(load_toy(EXAMPLES / "new-year" / "toy.yaml")) == {"head-pole",
                                                                          "tail-pole"}
    # the trolley (30 x 16 x 20) and the drawers' seats are thick enough to be carved
    assert not thin_pegged(load_toy(EXAMPLES / "construction-site" / "toy.yaml"))
    assert not thin_pegged(load_toy(EXAMPLES / "lazy-drawer-2" / "toy.yaml"))


def test_the_coupler_arm_is_a_collision_proxy(tmp_path):
    toy, design, _ = _pole_toy(tmp_path, ox=-40.0)
    part = design.parts[0].part
    theta = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    end = part.handle(theta)
    boxes = [p.aabb() for p in part.proxies(theta) if p.name == "rod"]
    x_rod = part.proxies(theta)[1].t[0, 0]  # the rod's mid-plane
    covered = [any((b[j, 0, 1:] <= end[j, 1:]).all() and (end[j, 1:] <= b[j, 1, 1:]).all()
                   and b[j, 0, 0] <= x_rod <= b[j, 1, 0] for b in boxes)
               for j in range(len(theta))]
    assert all(covered)  # the rod's proxies reach the coupler point, 17 mm off its line


def _feature_depths(e) -> dict:
    """``e``'s collisions with feature components and their rooms (this linkage also stands
    through the top plate, which is not what these tests are about)."""
    return {k: d for k, d in e.depths.items() if k[1].startswith((FEATURE, ROOM))}


def test_a_linkage_far_enough_from_a_thin_pole_keeps_its_room(tmp_path):
    toy, design, ev = _pole_toy(tmp_path, ox=-40.0)
    e = ev.evaluate(design)
    assert e.sim is not None and not e.sim.problems
    assert FEATURE + "pole" in e.world.bodies and ROOM + "pole" in e.world.bodies
    assert not _feature_depths(e)


def test_a_rod_too_close_to_a_thin_pole_breaks_its_room(tmp_path):
    # the pole's face 0.5 mm from the rod's proxy: less than PEG_ROOM, but the pole itself is
    # the driven component, whose own body the part may touch
    toy, design, ev = _pole_toy(tmp_path, ox=-(2.5 + 0.5 + 4.0))
    e = ev.evaluate(design)
    assert set(_feature_depths(e)) == {("crank_slider-1", ROOM + "pole")}, e.depths
    assert PEG_ROOM > 0.5


def test_a_part_through_another_component_collides(tmp_path):
    toy, design, ev = _pole_toy(tmp_path, ox=-40.0, block=True)
    e = ev.evaluate(design)
    assert set(_feature_depths(e)) == {("crank_slider-1", FEATURE + "block")}, e.depths


def test_the_decomposed_crocodile_rods_pass_through_their_components_ancestors():
    from cadtoy.synthesis.evaluate import Evaluator
    from cadtoy.synthesis.initialize import initialize

    init = initialize(load_toy(EXAMPLES / "crocodile-feeding" / "toy.yaml"),
                      np.random.default_rng(0))
    pairs = Evaluator(init.toy, {a.name: a.position for a in init.design.axes}).feature_pairs(
        init.design)
    jaw = next(p.name for p in init.design.parts if p.drives == "jaw")
    assert tuple(sorted((jaw, FEATURE + "croc-body"))) in pairs  # the jaw's parent
    assert tuple(sorted((jaw, FEATURE + "jaw"))) in pairs
    assert tuple(sorted((jaw, FEATURE + "boy"))) not in pairs


@pytest.mark.parametrize("seed", range(3))
def test_sliding_a_linkage_under_its_handle_keeps_the_handle(tmp_path, seed):
    toy, design, ev = _pole_toy(tmp_path, ox=-40.0)
    proposals = Proposals(toy, {"pole": "elliptical_yz"}, {}, np.random.default_rng(seed))
    p = design.parts[0]
    extents = {p.name: np.array(ev.evaluate(design).world.bodies[p.name].swept[:, 0])}
    theta = design.axis(p.axis).angles(toy.times)
    before = p.part.handle(theta) + design.offset(p)
    slid = flipped = 0
    for _ in range(100):
        new = proposals.layout(design, extents)
        if new is None or new.axes != design.axes:
            continue
        q = new.part(p.name)
        if q.part is not p.part:  # the slide under the handle: the peg took it up
            slid += 1
            flipped += q.part.ox == -p.part.ox  # to the mirror place across the handle
            assert q.s != p.s
            np.testing.assert_allclose(q.part.handle(theta) + new.offset(q), before,
                                       atol=1e-9)
    assert slid > flipped > 0


def test_a_part_past_an_end_of_its_axis_slides_only_back_toward_it(tmp_path):
    toy, design, ev = _pole_toy(tmp_path, ox=-40.0)
    p = design.parts[0]
    a = design.axis(p.axis)
    for extent, back in (((a.x_hi - 10.0, a.x_hi + 20.0), -1), ((a.x_lo - 20.0, a.x_lo + 10.0), 1)):
        proposals = Proposals(toy, {"pole": "elliptical_yz"}, {}, np.random.default_rng(0))
        moved = 0
        for _ in range(60):
            new = proposals.layout(design, {p.name: np.array(extent)})
            if new is not None and new.axes == design.axes:
                moved += 1
                assert np.sign(new.part(p.name).s - p.s) == back
        assert moved
