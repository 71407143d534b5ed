"""Every infeasible configuration is rejected with a message that says what to change."""

import numpy as np
import pytest

from cadtoy.mechanisms import (
    BeltPulley,
    CrankSlider,
    DoubleCam,
    EllipseCam,
    Gear,
    QuickReturn,
    SnailCam,
)

CASES = [  # (id, part, words the message must contain)
    ("rod shorter than crank + offset", CrankSlider(r=20, l=25, e=5),
     ["rod l = 25.0 mm", "lengthen l"]),
    ("lever pivot inside the crank", QuickReturn(follower="lever_tip", r=20, d=22),
     ["pivot d = 22.0", "move the pivot out or shorten r"]),
    ("slider guide over the crank", QuickReturn(follower="slider_z", r=15, d=40, guide=45),
     ["guide crosses the crank", "farther from the axis"]),
    ("roller pressure angle > 30°",
     EllipseCam(follower="translating_roller", a=40, b=16, e=14, roller=2),
     ["pressure angle exceeds 30°", "reduce the eccentricity"]),
    ("pitch curvature < 2.5 roller radii",
     EllipseCam(follower="translating_roller", a=35, b=15, e=2, roller=6),
     ["tighter than 2.5 roller radii", "smaller roller"]),
    ("cam too thin at the axle", EllipseCam(a=20, b=12, e=16),
     ["too close to the axle", "reduce e"]),
    ("snail rise too steep", SnailCam(r0=10, h=14, k=0.7, lobes=4, roller=2),
     ["rise's pressure angle exceeds 30°", "raise r0"]),
    ("snail drop too tight for the roller", SnailCam(r0=20, h=10, k=0.95, roller=7),
     ["2.5 roller radii", "lower k"]),
    ("rocker lever steeper than 35°",
     EllipseCam(follower="rocker_x", pivot_y=-20, pivot_z=45, a=30, b=25, e=5),
     ["more than the 35° allowed", "move the pivot"]),
    ("rocker pivot against the cam plate", EllipseCam(follower="rocker_z", pivot_x=-6),
     ["pivot_x = -6.0 mm", "farther along x"]),
    ("rocker pivot inside the cam's circle",
     EllipseCam(follower="rocker_x", pivot_y=20, pivot_z=25),
     ["inside the cam's swept circle", "farther from the axis"]),
    ("push-rod lever hits the cam",
     SnailCam(follower="rocker_z", pivot_x=-50, pivot_y=20, r0=20, h=10, k=0.6),
     ["too close to the cam", "raise pivot_y"]),
    ("gear under 18 teeth", Gear(bevel=(14, 24)), ["fewer than 18 teeth", "add teeth or a shift"]),
    ("module under 1.5", Gear(module=1.2), ["module = 1.20", "larger module"]),
    ("turntable inside the gears", Gear(height=30), ["too low", "raise height"]),
    ("pulleys overlap", BeltPulley(d1=40, d2=60, dist=40), ["overlap", "raise dist"]),
    ("belt wraps too little", BeltPulley(d1=12, d2=60, dist=40),
     ["short of 120°", "bring d1 and d2 closer"]),
    ("double cam lobe hidden", DoubleCam(a1=30, b1=25, e1=8, a2=15, b2=12, e2=2),
     ["lobe 2 stands", "enlarge a2 + e2"]),
    ("helical bevel under the cam", EllipseCam(follower="helical", spin_teeth=(24, 24)),
     ["too low over the cam", "raise spin_module"]),
    ("helical bevel undercut", EllipseCam(follower="helical", spin_teeth=(12, 40), spin_module=3),
     ["would be undercut", ">= 18 teeth"]),
]


@pytest.mark.parametrize(("part", "words"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_infeasible_part_is_rejected_with_a_fix(part, words):
    problems = part.violations()
    assert problems
    text = "\n".join(problems)
    for w in words:
        assert w in text, text
    with pytest.raises(ValueError) as err:
        part.validate()
    assert problems[0] in str(err.value)


def test_profile_shift_makes_a_small_gear_feasible():
    assert Gear(bevel=(14, 24), shifts=(0.2, 0.0)).violations() == []
    assert Gear(bevel=(14, 24), shifts=(0.1, 0.0)).violations()  # needs (17 - 14)/17 = 0.18


def test_feasible_defaults_validate():
    for part in (CrankSlider(), QuickReturn(), EllipseCam(), SnailCam(), DoubleCam(), Gear(),
                 BeltPulley()):
        assert part.validate() is part


@pytest.mark.parametrize(("make", "words"), [
    (lambda: EllipseCam(follower="roller"), ["ellipse_cam.follower", "translating_flat"]),
    (lambda: SnailCam(follower="translating_flat"), ["translating_roller"]),
    (lambda: SnailCam(lobes=5), ["lobes", "1..4"]),
    (lambda: Gear(spur=(20,)), ["at least two"]),
    (lambda: Gear(shifts=(0.1,)), ["one per gear"]),
    (lambda: Gear(side=0), ["gear.side", "(-1, 1)"]),
    (lambda: BeltPulley(d1=25), ["d1 = 25", "12, 16"]),
    (lambda: EllipseCam(follower="helical", spin_side=2), ["spin_side"]),
    (lambda: CrankSlider().with_vector(np.zeros(3)), ["vector has shape", "'r', 'l'"]),
])
def test_bad_construction_says_what_is_allowed(make, words):
    with pytest.raises(ValueError) as err:
        make()
    for w in words:
        assert w in str(err.value)
