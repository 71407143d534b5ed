"""Whole-toy simulation: every component's world motion, the fast path, chain layout."""

from dataclasses import replace

import numpy as np
import pytest

from cadtoy.kinematics import HandleMotion, feature_chains, handle_targets, simulate
from cadtoy.kinematics.chain import joint_motion
from cadtoy.rigid import RigidMotion

from .toys import FIXED, FREE, Part, cycle, hinge, make_toy, slider

N = 40
W = cycle(N)


def pad_motion():
    R = RigidMotion.about_axis(np.array([160.0, 75, 60]), np.array([0.0, 0, 1]), 0.2 * np.sin(W))
    return RigidMotion(R.R, R.t + np.outer(4 * (1 - np.cos(W)), [0, 1, 0]))


def knob_motion():
    return RigidMotion(RigidMotion.identity(N).R, np.outer(np.sin(W), [3.0, 0, 1]))


def mixed_toy(**kw):
    o1, o2 = np.array([20.0, 100, 40]), np.array([60.0, 100, 40])
    parts = [
        Part("arm", "base", hinge([60, 74, 60], [0, 0, 1]), (95, 74, 60), (70, 6, 6),
             0.3 * np.sin(W)),
        Part("flag", "arm", FIXED, (128, 90, 60), (2, 25, 20)),
        Part("pad", "base", FREE, (160, 75, 60), (20, 6, 20), motion=pad_motion()),
        Part("lid", "pad", hinge([150, 78, 60], [0, 0, 1]), (160, 80, 60), (20, 4, 20),
             0.25 * np.sin(2 * W)),
        Part("upper", "base", hinge(o1, [0, 0, 1]), (40, 100, 40), (40, 6, 6), 0.4 * np.sin(W)),
        Part("fore", "upper", hinge(o2, [0, 0, 1]), (75, 110, 40), (30, 20, 6),
             0.3 * np.cos(W) - 0.3),
        Part("pusher", "base", slider([0, 1, 0]), (120, 110, 150), (6, 30, 6), 10 * np.sin(W)),
        Part("idle", "base", hinge([30, 80, 150], [1, 0, 0]), (40, 80, 150), (20, 6, 6)),
        Part("knob", "base", FREE, (30, 75, 100), (8, 8, 8), motion=knob_motion()),
    ]
    handles = [("arm", "slotted", (90, 74, 60)), ("pad", "rigid", (160, 72, 60)),
               ("lid", "translational", (168, 80, 60)), ("fore", "translational", (85, 120, 40)),
               ("pusher", "translational", (120, 120, 150)),
               ("knob", "translational", (30, 75, 100))]
    return make_toy(parts, handles, N, **kw)


def test_perfect_handles_reproduce_every_target():
    toy = mixed_toy()
    sim = simulate(toy, handle_targets(toy))
    assert sim.feasible
    for name, err in sim.errors().items():
        assert err.max_error_mm < 1e-8, name
        assert err.rms_rotation_deg < 1e-8, name


def test_chains_are_solved_parents_first_with_the_right_methods():
    chains = feature_chains(mixed_toy())
    names = [c.name for c in chains.chains]
    assert names.index("lid") > 0 and chains.chain_of("lid").anchor == "pad"
    assert {c.name: c.dof for c in chains.chains} == {"arm": 1, "lid": 1, "fore": 2, "pusher": 1}
    assert chains.free == ("pad", "knob") and chains.undriven == ("idle",)
    sim = simulate(mixed_toy(), handle_targets(mixed_toy()))
    methods = {k: r.method for k, r in sim.results.items()}
    assert methods == {"arm": "closed-form", "lid": "closed-form", "fore": "batched",
                       "pusher": "closed-form"}


def test_free_translational_component_keeps_its_orientation():
    toy = mixed_toy()
    motions = handle_targets(toy)
    motions["knob"] = HandleMotion(motions["knob"].points, np.tile(np.eye(3), (N, 1, 1))[::-1])
    sim = simulate(toy, motions)
    assert np.allclose(sim.motions["knob"].R, np.eye(3))
    assert np.allclose(sim.motions["knob"].t, knob_motion().t)
    assert np.allclose(sim.motions["idle"].R, np.eye(3))  # undriven: held at frame 0


def perturbed(motions, name, offset):
    m = motions[name]
    return {**motions, name: HandleMotion(m.points + offset, m.rotations, m.point)}


def same_simulation(a, b):
    for name in a.motions:
        assert np.allclose(a.motions[name].R, b.motions[name].R, atol=1e-10), name
        assert np.allclose(a.motions[name].t, b.motions[name].t, atol=1e-8), name
    assert [str(p) for p in a.problems] == [str(p) for p in b.problems]


def test_fast_path_resolves_only_what_changed():
    toy = mixed_toy()
    first = simulate(toy, handle_targets(toy))
    motions = perturbed(first.inputs, "fore", [0.5, -0.3, 0])
    fast = simulate(toy, motions, previous=first)
    same_simulation(fast, simulate(toy, motions))
    assert fast.results["fore"] is not first.results["fore"]
    for name in ("arm", "lid", "pusher"):
        assert fast.results[name] is first.results[name]
    for name in ("arm", "flag", "pad", "lid", "pusher", "knob"):
        assert fast.motions[name] is first.motions[name]


def test_fast_path_resolves_chains_whose_anchor_moved():
    toy = mixed_toy()
    first = simulate(toy, handle_targets(toy))
    motions = perturbed(first.inputs, "pad", [0, 2.0, 0])
    fast = simulate(toy, motions, previous=first)
    same_simulation(fast, simulate(toy, motions))
    assert fast.results["lid"] is not first.results["lid"]  # its own handle did not change
    assert not fast.feasible  # the lid's handle stayed where the pad was


def test_missing_motion_and_foreign_previous_are_refused():
    toy = mixed_toy()
    motions = handle_targets(toy)
    with pytest.raises(ValueError, match="no handle motion"):
        simulate(toy, {k: v for k, v in motions.items() if k != "pad"})
    with pytest.raises(ValueError, match=r"points must be \(40, 3\)"):
        simulate(toy, {**motions, "pad": HandleMotion(motions["pad"].points[:-1])})
    with pytest.raises(ValueError, match="another toy"):
        simulate(toy, motions, previous=simulate(mixed_toy(), motions))


def test_handles_sharing_a_joint_are_one_chain():
    o = np.array([100.0, 100, 100])
    toy = make_toy([
        Part("plate", "base", hinge(o, [0, 1, 0]), (100, 100, 100), (60, 4, 60), 0.5 * np.sin(W)),
        Part("left", "plate", hinge(o + [-20, 0, 0], [0, 0, 1]), (75, 110, 100), (10, 20, 4),
             0.2 * np.sin(2 * W)),
        Part("right", "plate", hinge(o + [20, 0, 0], [0, 0, 1]), (125, 110, 100), (10, 20, 4),
             0.3 * np.cos(W)),
    ], [("left", "translational", (75, 120, 100)), ("right", "translational", (125, 120, 100))], N)
    (chain,) = feature_chains(toy).chains
    assert chain.name == "left+right" and chain.components == ("plate", "left", "right")
    assert chain.parents == (-1, 0, 0)
    sim = simulate(toy, handle_targets(toy))
    assert max(e.max_error_mm for e in sim.errors().values()) < 1e-8


@pytest.mark.parametrize("change, message", [
    (lambda t: replace(t, handles=t.handles[:1] + t.handles[2:]), "free component 'pad' needs"),
    (lambda t: replace(t, handles=t.handles + t.handles[:1]), "two handles"),
    (lambda t: replace(t, options=replace(t.options, decompose=("fore",))), "needs a handle on"),
    (lambda t: replace(t, options=replace(t.options, decompose=("flag",))), "no component with"),
])
def test_bad_layouts_say_how_to_fix_them(change, message):
    with pytest.raises(ValueError, match=message):
        feature_chains(change(mixed_toy()))


def test_fast_joint_motion_matches_the_model():
    values = np.linspace(-3, 3, 7)
    for joint in (hinge([1, 2, 3], [1, -2, 0.5]), slider([0.3, 1, 0])):
        ours, model = joint_motion(joint, values), joint.motion(values)
        assert np.allclose(ours.R, model.R, atol=1e-14) and np.allclose(ours.t, model.t)
