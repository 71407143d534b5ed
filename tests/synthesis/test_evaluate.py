"""The evaluator's shortcuts (frame subsets, reused bodies, unscored designs) agree with a plain
evaluation on every frame."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

from cadtoy.spec import load_toy
from cadtoy.synthesis.evaluate import Evaluator
from cadtoy.synthesis.initialize import initialize
from tests.conftest import EXAMPLES


@pytest.fixture(scope="module")
def start():
    init = initialize(load_toy(EXAMPLES / "waving-flag" / "toy.yaml"), np.random.default_rng(0))
    return init.toy, init.design, {a.name: a.position for a in init.design.axes}


def test_a_subset_search_rescored_matches_every_frame(start):
    toy, design, axes = start
    full = Evaluator(toy, axes).evaluate(design)
    search = Evaluator(toy, axes, stride=2)
    e = search.evaluate(design)
    assert all(b.bounds.shape[1] == toy.frames // 2 for b in e.world.bodies.values())
    again = search.rescored(e)
    assert again.depths == full.depths
    assert again.terms == full.terms
    assert again.feasible == full.feasible


def test_a_moved_axis_reuses_the_proxies(start):
    toy, design, axes = start
    ev = Evaluator(toy, axes)
    before = ev.evaluate(design)
    a = design.axes[0]
    moved = design.with_axis(dataclasses.replace(a, y=a.y + 3.0))
    after, fresh = ev.evaluate(moved, before), ev.evaluate(moved)
    p = moved.on_axis(a.name)[0]
    assert after.world.bodies[p.name].proxies is before.world.bodies[p.name].proxies
    np.testing.assert_array_equal(after.world.bodies[p.name].bounds,
                                  fresh.world.bodies[p.name].bounds)
    assert after.depths == fresh.depths
    assert after.terms.layout == fresh.terms.layout


def test_feasible_only_leaves_a_broken_design_unscored(start):
    toy, design, axes = start
    ev = Evaluator(toy, axes)
    p = next(q for q in design.parts if q.drives is not None)
    broken = design.with_part(p.replace(s=p.s + 0.3 * toy.box.size[0]))
    scored, unscored = ev.evaluate(broken), ev.evaluate(broken, feasible_only=True)
    assert scored.problems and unscored.problems == scored.problems
    assert unscored.world is None and not unscored.feasible
    assert unscored.terms.with_collision == np.inf


def test_an_evaluation_with_collision_tests_pickles(start):
    toy, design, axes = start
    e = Evaluator(toy, axes).evaluate(design)
    for body in e.world.bodies.values():  # fcl objects and poses, as a collision test leaves
        body.object(0), body.transform(0, 0)
    again = pickle.loads(pickle.dumps(e))
    assert again.world.bodies.keys() == e.world.bodies.keys()
    assert again.world.depths() == e.world.depths()


def test_a_design_over_the_limit_is_not_tested_for_collisions(start):
    toy, design, axes = start
    full = Evaluator(toy, axes).evaluate(design)
    total = full.terms.total
    over = Evaluator(toy, axes).evaluate(design, limit=np.nextafter(total, -np.inf))
    assert not over.tested and not over.feasible and over.depths == {}
    assert (over.terms.motion, over.terms.layout, over.terms.topology) == (
        full.terms.motion, full.terms.layout, full.terms.topology)
    within = Evaluator(toy, axes).evaluate(design, limit=total)
    assert within.tested and within.depths == full.depths and within.terms == full.terms


def test_x_spans_stand_in_for_new_bodies_until_the_cost_check():
    """A cost check on the new parts' x spans (their bodies built only when it passes) keeps
    every number of an evaluation that passes and leaves one that fails untested."""
    init = initialize(load_toy(EXAMPLES / "lazy-drawer-2" / "toy.yaml"),
                      np.random.default_rng(0))
    toy, design = init.toy, init.design
    ev = Evaluator(toy, {a.name: a.position for a in design.axes})
    before = ev.evaluate(design)
    p = next(q for q in design.parts if q.part.x_span() is not None)
    v = p.part.vector()
    v[0] *= 1.01
    changed = design.with_part(p.replace(part=p.part.with_vector(v)))
    full = Evaluator(toy, ev.initial_axes).evaluate(changed, before)
    total = full.terms.total
    passed = ev.evaluate(changed, before, limit=total)
    assert passed.tested and passed.terms == full.terms and passed.depths == full.depths
    assert passed.world.bodies[p.name].swept_floats == full.world.bodies[p.name].swept_floats
    failed = ev.evaluate(changed, before, limit=0.99 * total)
    assert not failed.tested and p.name not in failed.world.bodies
    assert failed.terms.motion == full.terms.motion
