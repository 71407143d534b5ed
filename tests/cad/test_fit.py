"""Parts that work together fit together: the follower touches the cam solid, pins ride in
their slots and eyes, companion pieces and box panels do not collide."""

from __future__ import annotations

import numpy as np
import pytest
from build123d import Box, Cylinder, Pos, Rot

from part_templates.box import AuxiliaryWall, box_panels
from part_templates.checks import interference
from part_templates.crank_slider import ConnectingRod, CrankDisc
from part_templates.ellipse_cam import EllipseCam
from part_templates.followers import RockerLever, RollerFollower
from part_templates.quick_return import SlottedLever
from part_templates.snail_cam import SnailCam


def _reach_x(cam) -> float:
    """How far the cam solid reaches along +X from the axle (a knife-edge follower's lift)."""
    probe = Pos(30, 0, 0) * Box(60, 0.02, 40)
    return (cam & probe).bounding_box().max.X


@pytest.mark.parametrize("theta", np.radians([0, 35, 90, 160, 250]))
def test_flat_follower_lift_is_the_ellipse_support_function(theta):
    a, b, e = 20.0, 15.0, 5.0
    cam = Rot(0, 0, np.degrees(theta)) * EllipseCam(a, b, e)
    lift = e * np.sin(theta) + np.sqrt(a**2 * np.sin(theta) ** 2 + b**2 * np.cos(theta) ** 2)
    assert cam.bounding_box().max.Y == pytest.approx(lift, abs=0.01)


def test_snail_cam_rises_slowly_and_drops_when_turning_its_way():
    cam = SnailCam(base_radius=12, rise=8, lobes=1, drop_angle=10, turning="ccw")
    turned = np.array([5, 90, 180, 270, 345])
    lifts = [_reach_x(Rot(0, 0, float(t)) * cam) for t in turned]
    expected = 12 + 8 * (turned / 350)
    assert lifts == pytest.approx(expected, abs=0.05)
    assert _reach_x(Rot(0, 0, 355) * cam) == pytest.approx(12 + 8 * 0.5, abs=0.05)


@pytest.mark.parametrize("theta", [0, 60, 135, 200, 300])
def test_crank_pin_and_slider_pin_stay_in_the_lever_slots(theta):
    d, r, h = 40.0, 15.0, 65.0
    lever = SlottedLever(d, r, pin_diameter=4, length=90, slider_distance=h)
    t = np.radians(theta)
    psi = np.arctan2(r * np.sin(t), d + r * np.cos(t))
    crank_pin = (d + r * np.cos(t), r * np.sin(t))
    slider_pin = (h, h * np.tan(psi))
    assert lever.crank_slot[0] <= np.hypot(*crank_pin) <= lever.crank_slot[1]
    assert lever.slider_slot[0] <= np.hypot(*slider_pin) <= lever.slider_slot[1] + 1e-9
    pins = [(f"pin{i}", Pos(x, y, 0) * Cylinder(2, 20)) for i, (x, y) in
            enumerate((crank_pin, slider_pin))]
    result = interference([("lever", Rot(0, 0, np.degrees(psi)) * lever), *pins])
    assert result["checked"] == 2 and result["pairs"] == {}


def test_connecting_rod_eye_turns_on_the_crank_pin_with_clearance():
    crank = CrankDisc(radius=15, pin_diameter=4, thickness=5, phase=40)
    x, y, z = crank.pin_center
    rod = ConnectingRod(length=40, pin_diameter=4, thickness=4)
    placed = Pos(x, y, z + 0.3 + 2) * Rot(0, 0, 75) * rod
    assert interference([("crank", crank), ("rod", placed)])["pairs"] == {}
    pushed = Pos(0.3, 0, 0) * placed  # beyond the 0.15 mm radial clearance
    assert interference([("crank", crank), ("rod", pushed)])["total"] > 0


@pytest.mark.parametrize("build", [RollerFollower, lambda: RockerLever(contact="roller")],
                         ids=["roller_follower", "rocker_roller"])
def test_companion_pieces_clear_the_body(build):
    part = build()
    result = interference([("body", part), ("roller", part.roller), ("pin", part.pin)])
    assert result["pairs"] == {}


def test_roller_touches_at_the_contact_point():
    follower = RollerFollower(roller_diameter=12)
    assert follower.roller.bounding_box().min.Z == pytest.approx(0, abs=1e-6)
    assert follower.bounding_box().min.Z > 0  # the fork stays above the cam


def test_box_panels_do_not_overlap_and_close_the_box():
    size = (160, 80, 100)
    panels = box_panels((0, 0, 0), size, left_holes=[(40, 50, 6)], right_holes=[(40, 50, 6)],
                        cutouts=[(40, 50, "bushing", 6)], boss_length=4)
    panels["aux"] = AuxiliaryWall(80, [(40, 50, 6)], (0, 0, 0), size)
    result = interference(list(panels.items()))
    assert result["checked"] > 10 and result["pairs"] == {}
    union_box = panels["floor"].bounding_box()
    for part in panels.values():
        union_box = union_box.add(part.bounding_box())
    assert tuple(union_box.size) == pytest.approx(size)
