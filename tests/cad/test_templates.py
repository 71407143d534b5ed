"""Every template builds one valid solid with small default parameters, its companion pieces
too, and each refuses bad parameters with a message that says what to change."""

from __future__ import annotations

import pytest

from part_templates.axles import Axle, Collar, CrankHandle
from part_templates.box import AuxiliaryWall, BoxWall, TopPlate
from part_templates.connectors import SlottedConnector
from part_templates.crank_slider import ConnectingRod, CrankDisc, SliderBlock, SliderGuide
from part_templates.double_cam import DoubleCam
from part_templates.ellipse_cam import EllipseCam
from part_templates.followers import (
    FlatFollower,
    GuideBushing,
    HelicalFollower,
    RockerLever,
    RollerFollower,
)
from part_templates.gears import BevelGear, SpurGear
from part_templates.printer import Printer
from part_templates.pulleys import Pulley
from part_templates.quick_return import SlottedLever
from part_templates.snail_cam import SnailCam

TEMPLATES = {
    "ellipse_cam": lambda: EllipseCam(offset=5),
    "ellipse_cam_set_screw": lambda: EllipseCam(axle_flat=0, set_screw=2.5, samples=96),
    "snail_cam_3_lobes": lambda: SnailCam(lobes=3, samples=96),
    "double_cam_union": lambda: DoubleCam(combine="union", samples=120),
    "flat_follower": FlatFollower,
    "helical_follower": HelicalFollower,
    "roller_follower": RollerFollower,
    "rocker_pad": RockerLever,
    "rocker_roller": lambda: RockerLever(contact="roller"),
    "bushing": GuideBushing,
    "square_bushing": lambda: GuideBushing(square=True),
    "crank_disc": CrankDisc,
    "crank_arm": lambda: CrankDisc(style="arm", phase=30),
    "connecting_rod": lambda: ConnectingRod(coupler=(0.5, 12)),
    "slider_block": SliderBlock,
    "slider_guide": lambda: SliderGuide(SliderBlock()),
    "slotted_lever": lambda: SlottedLever(slider_distance=65, length=90),
    "spur_gear": SpurGear,
    "spur_gear_12_shifted": lambda: SpurGear(12),
    "pulley": Pulley,
    "axle": Axle,
    "collar": Collar,
    "crank_handle": CrankHandle,
    "wall_with_boss": lambda: BoxWall("right", holes=[(40, 50, 6)], boss_length=4),
    "floor": lambda: BoxWall("floor"),
    "aux_wall": lambda: AuxiliaryWall(60, [(40, 50, 6)]),
    "top_plate": lambda: TopPlate(cutouts=[(40, 50, "bushing", 6), (80, 50, "slot", (30, 6))]),
    "slotted_connector": SlottedConnector,
}


@pytest.mark.parametrize("name", sorted(TEMPLATES))
def test_template_builds_one_valid_solid(name):
    part = TEMPLATES[name]()
    assert part.is_valid
    assert len(part.solids()) == 1
    assert part.volume > 0
    assert part.wall >= Printer().min_wall
    for piece in ("roller", "pin"):
        if hasattr(part, piece):
            assert getattr(part, piece).is_valid and getattr(part, piece).volume > 0


BAD = [
    (lambda: EllipseCam(a=10, b=20), "swap a and b"),
    (lambda: EllipseCam(a=8, b=4), "keep the profile at least 4.30 mm from the axle"),
    (lambda: EllipseCam(offset=-1), "offset >= 0"),
    (lambda: SnailCam(lobes=2, drop_angle=95), r"degrees in \(0, 90\)"),
    (lambda: DoubleCam(offset1=25), "offset1 < a1"),
    (lambda: SpurGear(12, profile_shift=0.0), "profile_shift >= 0.298"),
    (lambda: SpurGear(module=1.0), "module >= 1.5"),
    (lambda: BevelGear(12, 20), "virtual 14.0 teeth"),
    (lambda: SpurGear(18, axle_diameter=30), "thinner axle"),
    (lambda: SlottedLever(pivot_distance=10, crank_radius=15), "pass d > r"),
    (lambda: ConnectingRod(width=4.5), "wider rod"),
    (lambda: RollerFollower(roller_diameter=6), "roller_diameter >="),
    (lambda: HelicalFollower(axis_offset=2), "axis_offset >= 3"),
    (lambda: Pulley(pitch_diameter=10), "larger pitch_diameter"),
    (lambda: BoxWall("left", holes=[(2, 50, 6)]), "move the axle inward"),
    (lambda: BoxWall("left", holes=[(8, 50, 6)], boss_length=4), r"needs 2.4"),
    (lambda: BoxWall("roof"), "pass one of"),
    (lambda: TopPlate(cutouts=[(40, 50, "star", 6)]), "pass one of"),
    (lambda: Axle(flat=2), "D-flat depth"),
]


@pytest.mark.parametrize("build, fix", BAD, ids=[fix for _, fix in BAD])
def test_bad_parameters_say_how_to_fix_them(build, fix):
    with pytest.raises(ValueError, match=fix):
        build()
