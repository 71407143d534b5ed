"""Slotted connections: a lever driven by a straight-line handle through a slot along it."""

import numpy as np
import pytest

from cadtoy.kinematics import HandleMotion, feature_chains, simulate, slot_drive

from .toys import FIXED, Part, cycle, hinge, make_toy

N = 48
O = np.array([60.0, 74.0, 60.0])  # the waving flag's hinge
L = 30.0  # handle's distance from the hinge along the lever, mm
THETA = np.radians(15) + np.radians(20) * np.sin(cycle(N))


def lever(theta=THETA, point=(90, 74, 60), axis=(0, 0, 1), limits=None):
    return make_toy([Part("arm", "base", hinge(O, axis, limits), (95, 74, 60), (70, 6, 6), theta),
                     Part("flag", "arm", FIXED, (128, 90, 60), (2, 25, 20))],
                    [("arm", "slotted", point)], N, box=(180, 70, 120))


def test_straight_line_drive_gives_the_exact_hinge_angles():
    toy = lever()
    follower = O + [L, 0, 0] + np.outer(L * np.tan(THETA), [0, 1, 0])  # a vertical rod at x = 90
    sim = simulate(toy, {"arm": HandleMotion(follower)})
    assert sim.feasible and sim.results["arm"].method == "closed-form"
    assert np.abs(sim.joint_values["arm"] - THETA).max() < 1e-12
    assert sim.errors()["flag"].max_error_mm < 1e-9  # the fixed child follows


def test_slot_runs_along_the_lever_and_covers_the_travel():
    toy = lever()
    follower = O + [L, 0, 0] + np.outer(L * np.tan(THETA), [0, 1, 0])
    slot = simulate(toy, {"arm": HandleMotion(follower)}).slots["arm"]
    assert np.allclose(slot.direction, [1, 0, 0]) and np.allclose(slot.point, O + [L, 0, 0])
    radial = L / np.cos(THETA) - L  # the pin slides out as the lever turns
    assert slot.lo == pytest.approx(radial.min()) and slot.hi == pytest.approx(radial.max())
    assert slot.travel == pytest.approx(np.ptp(radial))


def test_slot_drive_is_the_line_that_produces_the_target():
    toy = lever()
    drive = slot_drive(toy, "arm", [0, 1, 0])
    assert np.allclose(drive, O + [L, 0, 0] + np.outer(L * np.tan(THETA), [0, 1, 0]))


def test_inclined_drive_on_a_tilted_lever_round_trips():
    axis = np.array([0.0, 0.3, 1.0]) / np.linalg.norm([0, 0.3, 1])
    q = np.array([35.0, 0, 0])
    point = O + q - (q @ axis) * axis  # in the plane the lever turns in
    toy = lever(point=point, axis=axis)
    with pytest.raises(ValueError, match="perpendicular to its hinge axis"):
        slot_drive(toy, "arm", [0.2, 1.0, -0.1])
    v = np.array([0.2, 1.0, -0.1])
    drive = slot_drive(toy, "arm", v - (v @ axis) * axis)
    sim = simulate(toy, {"arm": HandleMotion(drive)})
    assert sim.feasible
    assert np.abs(sim.joint_values["arm"] - THETA).max() < 1e-12


def test_handle_crossing_the_hinge_axis_is_singular():
    follower = np.broadcast_to(O + [0, 0, 0.01], (N, 3))
    sim = simulate(lever(), {"arm": HandleMotion(follower)})
    assert [(p.frame, p.component, p.kind) for p in sim.problems] == [(0, "arm", "singular")]


def test_out_of_plane_handle_is_unreachable():
    follower = O + [L, 0, 0] + np.outer(L * np.tan(THETA), [0, 1, 0])
    follower[5:, 2] += 1.0  # leaves the lever's plane by 1 mm from frame 5
    sim = simulate(lever(), {"arm": HandleMotion(follower)})
    assert [(p.frame, p.kind) for p in sim.problems] == [(5, "unreachable")]


def test_slot_limits_are_checked():
    toy = lever(limits=(np.radians(-5), np.radians(30)))
    follower = O + [L, 0, 0] + np.outer(L * np.tan(THETA), [0, 1, 0])
    (problem,) = simulate(toy, {"arm": HandleMotion(follower)}).problems
    assert (problem.frame, problem.component, problem.kind) == (
        int(np.flatnonzero(THETA > np.radians(30))[0]), "arm", "limit")


def test_slotted_handle_needs_a_one_hinge_chain():
    toy = make_toy([Part("a", "base", hinge(O, [0, 0, 1]), (80, 74, 60), (40, 6, 6)),
                    Part("b", "a", hinge(O + [40, 0, 0], [0, 0, 1]), (110, 74, 60), (20, 6, 6))],
                   [("b", "slotted", (115, 74, 60))], N)
    with pytest.raises(ValueError, match="exactly one hinge"):
        feature_chains(toy)
