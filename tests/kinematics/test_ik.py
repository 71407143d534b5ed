"""Inverse kinematics of feature chains: exact reproduction, branch keeping, infeasibility."""

import numpy as np
import pytest

from cadtoy.kinematics import HandleMotion, feature_chains, simulate, solve_chain

from .toys import Part, cycle, hinge, make_toy, slider

N = 60
O1 = np.array([60.0, 100.0, 100.0])
L1, L2, BEND = 50.0, 40.0, np.pi / 3  # links, mm; elbow bend at frame 0, rad
O2 = O1 + [L1, 0, 0]
TIP = O2 + L2 * np.array([np.cos(BEND), np.sin(BEND), 0])


def arm_toy(values=(None, None), limits=(None, None)):
    parts = [
        Part("upper", "base", hinge(O1, [0, 0, 1], limits[0]), O1 + [L1 / 2, 0, 0], (L1, 6, 6),
             values[0]),
        Part("fore", "upper", hinge(O2, [0, 0, 1], limits[1]), (O2 + TIP) / 2, (20, 30, 6),
             values[1]),
    ]
    return make_toy(parts, [("fore", "translational", TIP)], N)


def arm_tip(t1, t2):
    """(N, 3) tip of the two-link arm at joint values t1, t2 (planar forward kinematics)."""
    a = np.column_stack([np.cos(t1), np.sin(t1), 0 * t1])
    b = np.column_stack([np.cos(t1 + t2 + BEND), np.sin(t1 + t2 + BEND), 0 * t1])
    return O1 + L1 * a + L2 * b


T1 = 0.5 * np.sin(cycle(N))
T2 = 0.4 * np.sin(2 * cycle(N) + 0.3)
PATH = arm_tip(T1, T2)


def elbow_sides(t2):
    return np.sign(np.sin(BEND + t2))


def test_two_link_arm_is_reproduced_from_the_path_alone():
    toy = arm_toy()  # static target: the solver knows nothing but the path
    sim = simulate(toy, {"fore": HandleMotion(PATH)})
    assert sim.feasible
    tip = sim.motions["fore"].apply_each(np.broadcast_to(TIP, (N, 3)))
    assert np.abs(tip - PATH).max() < 1e-6
    assert np.abs(sim.joint_values["upper"] - T1).max() < 1e-8
    assert np.abs(sim.joint_values["fore"] - T2).max() < 1e-8
    assert set(elbow_sides(sim.joint_values["fore"])) == {1.0}


def test_reference_solver_keeps_the_elbow_and_matches():
    chain = feature_chains(arm_toy()).chain_of("fore")
    result = solve_chain(chain, (HandleMotion(PATH),))
    assert result.method == "sequential" and result.feasible
    assert np.abs(result.values - np.column_stack([T1, T2])).max() < 1e-8
    assert result.residuals.max() < 1e-6


def mirrored(t1, t2):
    """The other elbow that puts the tip at the same place."""
    phi = t1 + t2 + BEND  # forearm direction; mirror the elbow about the shoulder-tip line
    tip = arm_tip(t1, t2) - O1
    line = np.arctan2(tip[:, 1], tip[:, 0])
    t1m = 2 * line - t1
    return t1m, (2 * line - phi) - t1m - BEND


def test_batched_start_on_the_other_branch_keeps_that_branch():
    chain = feature_chains(arm_toy()).chain_of("fore")
    start = np.column_stack(mirrored(T1, T2))
    result = solve_chain(chain, (HandleMotion(PATH),), start=start)
    assert result.method == "batched"
    assert np.abs(result.values - start).max() < 1e-8
    assert set(elbow_sides(result.values[:, 1])) == {-1.0}


def test_a_start_drifting_to_the_other_branch_falls_back_to_the_warm_started_reference():
    chain = feature_chains(arm_toy()).chain_of("fore")
    blend = np.clip((np.arange(N) - 15) / 30, 0, 1)[:, None]  # smooth, from one elbow to the other
    start = (1 - blend) * np.column_stack([T1, T2]) + blend * np.column_stack(mirrored(T1, T2))
    fast = solve_chain(chain, (HandleMotion(PATH),), start=start)
    assert fast.method == "sequential"
    assert np.abs(fast.values - np.column_stack([T1, T2])).max() < 1e-8


def three_link(values, rigid=True):
    o = [np.array([40.0, 100, 100]), np.array([80.0, 100, 100]), np.array([110.0, 120, 100])]
    parts = [
        Part("l1", "base", hinge(o[0], [0, 0, 1]), (60, 100, 100), (40, 6, 6), values[0]),
        Part("l2", "l1", hinge(o[1], [0, 0, 1]), (95, 110, 100), (30, 20, 6), values[1]),
        Part("l3", "l2", hinge(o[2], [0, 0, 1]), (125, 125, 100), (30, 10, 6), values[2]),
    ]
    return make_toy(parts, [("l3", "rigid" if rigid else "translational", (140, 125, 100))], N)


def test_three_link_rigid_chain_batched_equals_reference():
    values = [0.3 * np.sin(cycle(N)), 0.2 * np.cos(cycle(N)) - 0.2, 0.2 * np.sin(2 * cycle(N))]
    toy = three_link(values)
    target = toy.component("l3").motion
    point = toy.handles[0].point
    motion = HandleMotion(target.apply(point[None])[:, 0], target.R)
    chain = feature_chains(toy).chain_of("l3")
    fast = solve_chain(chain, (motion,), start=chain.target_values)
    slow = solve_chain(chain, (motion,))
    assert fast.method == "batched" and slow.method == "sequential"
    assert np.abs(fast.values - np.column_stack(values)).max() < 1e-8
    assert np.abs(slow.values - fast.values).max() < 1e-8


def test_unreachable_target_is_reported_with_frame_and_component():
    path = PATH.copy()
    far = O1 + [L1 + L2 + 5, 0, 0]  # beyond the arm's reach
    path[17:21] = far
    sim = simulate(arm_toy(), {"fore": HandleMotion(path)})
    assert not sim.feasible
    (problem,) = sim.problems
    assert (problem.frame, problem.component, problem.kind) == (17, "fore", "unreachable")
    assert problem.value == pytest.approx(5.0, abs=0.05)  # the arm stretched toward it
    assert "frame 17: fore" in str(problem)


def test_limit_violation_is_reported_with_frame_and_joint_and_not_clamped():
    toy = arm_toy(limits=(None, (-0.3, 0.3)))  # T2 reaches 0.4
    sim = simulate(toy, {"fore": HandleMotion(PATH)})
    (problem,) = sim.problems
    first = int(np.flatnonzero(np.abs(T2) > 0.3)[0])
    assert (problem.frame, problem.component, problem.kind) == (first, "fore", "limit")
    assert problem.bound == (0.3 if T2[first] > 0 else -0.3)
    assert np.abs(sim.joint_values["fore"] - T2).max() < 1e-8  # the values are not clamped


def test_a_joint_passing_its_limit_by_less_than_the_tolerance_is_feasible():
    from cadtoy.kinematics.ik import limit_slack

    top = float(np.abs(T2).max())  # a target that touches its limit, matched to within rounding
    toy = arm_toy()
    chain = feature_chains(toy).chain_of("fore")
    slack = limit_slack("hinge", 1e-3 * toy.box.diagonal, chain.scale)
    assert slack == pytest.approx(1e-3)  # rad: 1e-3 of the diagonal at the diagonal's reach
    for over, feasible in ((0.5 * slack, True), (2.0 * slack, False)):
        limited = arm_toy(limits=(None, (-top, top - over)))
        assert simulate(limited, {"fore": HandleMotion(PATH)}).feasible == feasible


def test_one_hinge_lever_limits_closed_form():
    o = np.array([50.0, 100, 100])
    theta = 0.6 * np.sin(cycle(N))
    toy = make_toy([Part("lever", "base", hinge(o, [0, 0, 1], (-0.5, 0.7)), (70, 100, 100),
                         (40, 6, 6), theta)], [("lever", "translational", (90, 100, 100))], N)
    chain = feature_chains(toy).chain_of("lever")
    path = toy.handles[0].target(toy)
    result = solve_chain(chain, (HandleMotion(path),))
    assert result.method == "closed-form"
    assert np.abs(result.values[:, 0] - theta).max() < 1e-12
    (problem,) = result.problems
    assert (problem.frame, problem.kind, problem.bound) == (
        int(np.flatnonzero(theta < -0.5)[0]), "limit", -0.5)


def test_slider_translational_handle_is_a_projection():
    s = 12 * np.sin(cycle(N))
    toy = make_toy([Part("rod", "base", slider([0, 1, 1]), (100, 100, 100), (6, 30, 6), s)],
                   [("rod", "translational", (100, 110, 100))], N)
    path = toy.handles[0].target(toy)
    wobble = 0.05 * np.column_stack([np.cos(cycle(N)), np.zeros(N), np.zeros(N)])  # across: x
    result = solve_chain(feature_chains(toy).chain_of("rod"), (HandleMotion(path + wobble),))
    assert np.abs(result.values[:, 0] - s).max() < 1e-12
    assert np.abs(result.residuals[:, 0] - np.abs(wobble[:, 0])).max() < 1e-12
    assert result.feasible  # 0.05 mm is within the 1e-3 diagonal tolerance


def disc(handle):
    o = np.array([50.0, 100, 100])
    return make_toy([Part("disc", "base", hinge(o, [0, 1, 0]), o, (40, 6, 40))],
                    [("disc", "translational", o + handle)], N)


def test_a_handle_on_the_hinge_axis_is_refused():
    with pytest.raises(ValueError, match="undetermined"):
        feature_chains(disc([0, 2, 0]))


def test_a_handle_moved_onto_the_hinge_axis_is_singular():
    on_axis = np.array([50.0, 102, 100])
    motion = HandleMotion(np.broadcast_to(on_axis, (N, 3)), point=on_axis)
    result = solve_chain(feature_chains(disc([10, 2, 0])).chain_of("disc"), (motion,))
    assert [(p.frame, p.component, p.kind) for p in result.problems] == [(0, "disc", "singular")]


def test_a_chain_its_handles_do_not_determine_is_refused():
    toy = three_link([None] * 3, rigid=False)  # three hinges, a planar point: one DOF left over
    with pytest.raises(ValueError, match="leave 1 of the 3 joints"):
        feature_chains(toy)


def test_a_straight_arm_at_frame_0_is_not_mistaken_for_undetermined():
    o1, o2 = np.array([50.0, 100, 100]), np.array([90.0, 100, 100])
    toy = make_toy([Part("a", "base", hinge(o1, [0, 0, 1]), (70, 100, 100), (40, 6, 6)),
                    Part("b", "a", hinge(o2, [0, 0, 1]), (105, 100, 100), (30, 6, 6))],
                   [("b", "translational", (120, 100, 100))], N)
    assert feature_chains(toy).chain_of("b").free_dof() == 0
