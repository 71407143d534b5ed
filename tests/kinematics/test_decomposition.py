"""Motion decomposition: a child driven in its parent's frame, the parent by a part of its own."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from cadtoy.kinematics import (
    DELTA_F,
    HandleMotion,
    decompose,
    feature_chains,
    handle_targets,
    needs_decomposition,
    simulate,
)
from cadtoy.spec.model import Handle, Region

from .toys import Part, cycle, hinge, make_toy, slider

N = 50
W = cycle(N)
AXIS_Y = np.array([120.0, 100.0, 60.0])  # the turntable's vertical axis passes here
TURN = W  # one full turn per cycle
LIFT = 8 * (1 - np.cos(2 * W))  # mm, twice per cycle


def crocodile(**kw):
    """A turntable plate and a boy on it whose body lifts and falls along the table's axis."""
    parts = [Part("plate", "base", hinge(AXIS_Y, [0, 1, 0]), (120, 102, 60), (70, 4, 70), TURN),
             Part("boy", "plate", slider([0, 1, 0]), (140, 125, 60), (12, 40, 12), LIFT)]
    return make_toy(parts, [("boy", "translational", (140, 110, 60))], N, box=(240, 100, 160), **kw)


def test_rule_is_the_papers_threshold_on_chains_of_several_components():
    toy = crocodile()
    limit = N * DELTA_F * toy.box.diagonal
    assert not needs_decomposition(limit, toy, "boy")
    assert needs_decomposition(limit * 1.001, toy, "boy")
    assert not needs_decomposition(limit * 10, toy, "plate")  # nothing above it to share with


def test_decompose_adds_a_parent_handle_and_a_relative_child_target():
    toy = crocodile()
    assert feature_chains(toy).chain_of("plate").components == ("plate", "boy")  # one handle
    dec = decompose(toy, "boy")
    assert dec.parent == "plate" and dec.toy.options.decompose == ("boy",)
    (added,) = [h for h in dec.toy.handles if h.component == "plate"]
    assert added.connection == "rigid" and np.allclose(added.point, [120, 102, 60])
    # in the plate's frame the boy only goes up and down: one part (a cam) can do that
    rel = dec.child.points - dec.child.points[0]
    assert np.allclose(rel[:, [0, 2]], 0, atol=1e-9) and np.allclose(rel[:, 1], LIFT)
    assert np.allclose(dec.parent_target.points, [120, 102, 60])
    assert dec.parent_target.rotations is not None


def test_decomposed_toy_reproduces_the_target_and_the_child_rides_the_parent():
    dec = decompose(crocodile(), "boy")
    chains = feature_chains(dec.toy)
    assert chains.chain_of("boy").anchor == "plate" and chains.chain_of("boy").relative
    motions = {"boy": dec.child, "plate": dec.parent_target}
    sim = simulate(dec.toy, motions)
    assert sim.feasible
    assert max(e.max_error_mm for e in sim.errors().values()) < 1e-8
    slow = HandleMotion(dec.parent_target.points, _turn(0.5 * TURN))  # the plate lags
    sim = simulate(dec.toy, {**motions, "plate": slow}, previous=sim)
    assert np.allclose(sim.joint_values["plate"], 0.5 * TURN)
    assert np.allclose(sim.joint_values["boy"], LIFT)  # still lifting, now on the slower plate


def _turn(angles):
    return Rotation.from_rotvec(np.outer(angles, [0, 1, 0])).as_matrix()


def test_handle_targets_of_a_decomposed_component_are_in_its_parents_frame():
    dec = decompose(crocodile(), "boy")
    targets = handle_targets(dec.toy)
    assert np.allclose(targets["boy"].points, dec.child.points)
    world = handle_targets(crocodile())["boy"].points
    assert not np.allclose(targets["boy"].points, world)


def test_decompose_refuses_roots_and_handleless_components():
    toy = crocodile()
    with pytest.raises(ValueError, match="hangs from the base"):
        decompose(toy, "plate")
    bare = make_toy([Part("p", "base", hinge(AXIS_Y, [0, 1, 0]), (120, 102, 60), (70, 4, 70)),
                     Part("c", "p", slider([0, 1, 0]), (140, 125, 60)),
                     Part("d", "p", slider([1, 0, 0]), (100, 125, 60))],
                    [("d", "translational", (100, 125, 60))], N)
    with pytest.raises(ValueError, match="no handle"):
        decompose(bare, "c")


def test_spec_asked_decomposition_keeps_an_existing_parent_handle():
    toy = crocodile()
    handle = Handle("plate", "translational", np.array([150.0, 102, 60]),
                    Region.from_aabb(*toy.component("plate").shape.bounds))
    toy = replace(toy, handles=toy.handles + (handle,),
                  options=replace(toy.options, decompose=("boy",)))
    dec = decompose(toy, "boy")
    assert dec.toy.handles == toy.handles and dec.toy.options.decompose == ("boy",)
    assert dec.parent_target.rotations is None
    sim = simulate(dec.toy, {"boy": dec.child, "plate": dec.parent_target})
    assert max(e.max_error_mm for e in sim.errors().values()) < 1e-8
