"""The printer's tolerances are really applied: holes, slots and bores measured on the solids."""

from __future__ import annotations

import numpy as np
import pytest
from build123d import Axis, GeomType

from cadtoy.spec.model import Printer as SpecPrinter
from part_templates.box import BoxWall, TopPlate
from part_templates.connectors import SlottedConnector
from part_templates.crank_slider import ConnectingRod, SliderBlock, SliderGuide
from part_templates.ellipse_cam import EllipseCam
from part_templates.followers import GuideBushing, RockerLever
from part_templates.gears import SpurGear
from part_templates.printer import Printer
from part_templates.pulleys import Pulley
from part_templates.quick_return import SlottedLever

LOOSE = Printer(clearance=0.45, hole_clearance=0.35)


@pytest.mark.parametrize("build", [
    lambda p: EllipseCam(axle_flat=0, printer=p),
    lambda p: SpurGear(axle_diameter=5, axle_flat=0, printer=p),
    lambda p: Pulley(axle_diameter=5, axle_flat=0, printer=p),
], ids=["cam", "gear", "pulley"])
def test_axle_bore_is_axle_plus_hole_clearance(build, radii_about_z):
    part = build(LOOSE)
    axle = part.bore_diameter - LOOSE.hole_clearance
    assert radii_about_z(part)[0] == pytest.approx((axle + LOOSE.hole_clearance) / 2)


def test_spec_printer_is_accepted_and_used(radii_about_z):
    cam = EllipseCam(axle_flat=0, printer=SpecPrinter(hole_clearance=0.4))
    assert radii_about_z(cam)[0] == pytest.approx(3.2)


def test_d_flat_bore_keys_a_d_flat_axle():
    cam = EllipseCam(axle_diameter=6, axle_flat=0.5)
    flats = [f for f in cam.faces().filter_by(GeomType.PLANE)
             if abs(f.normal_at().Y) > 0.99 and abs(f.center().Y) < 5]
    # the axle's flat is at y = 3 - 0.5; the bore's flat hole_clearance / 2 outside it
    assert [round(f.center().Y, 6) for f in flats] == [2.6]


def test_bushing_and_rod_eyes_and_pivots(radii_about_z):
    bushing = GuideBushing(rod_diameter=6, printer=LOOSE)
    assert radii_about_z(bushing)[0] == pytest.approx((6 + LOOSE.hole_clearance) / 2)
    rod = ConnectingRod(length=40, pin_diameter=4, printer=LOOSE)
    eye = (4 + LOOSE.clearance) / 2
    assert eye in [pytest.approx(r) for r in radii_about_z(rod)]
    assert eye in [pytest.approx(r) for r in radii_about_z(rod, x=40)]
    lever = RockerLever(pivot_diameter=4, printer=LOOSE)
    assert radii_about_z(lever)[0] == pytest.approx(eye)


def _slot_width(part, x: float) -> float:
    """Width across a slot along X at ``x``: between the flat walls nearest to y = 0."""
    ys = [f.center().Y for f in part.faces().filter_by(GeomType.PLANE)
          if abs(f.normal_at().Y) > 0.99
          and f.bounding_box().min.X <= x <= f.bounding_box().max.X]
    return min(y for y in ys if y > 0) - max(y for y in ys if y < 0)


def test_slots_are_pin_plus_clearance_and_cover_the_travel(radii_about_z):
    lever = SlottedLever(pivot_distance=40, crank_radius=15, pin_diameter=4, printer=LOOSE)
    assert _slot_width(lever, 40) == pytest.approx(4 + LOOSE.clearance)
    # round ends centred (2 r + clearance) / 2 either side of d
    ends = (2 * 15 + LOOSE.clearance) / 2
    assert radii_about_z(lever, x=40 + ends) == [pytest.approx((4 + LOOSE.clearance) / 2)]
    assert radii_about_z(lever, x=40 - ends) == [pytest.approx((4 + LOOSE.clearance) / 2)]
    connector = SlottedConnector(travel=20, pin_diameter=3, printer=LOOSE)
    assert connector.slot_length == pytest.approx(20 + LOOSE.clearance + 3 + LOOSE.clearance)
    assert _slot_width(connector, 0) == pytest.approx(3 + LOOSE.clearance)


def test_slider_guide_slides_with_hole_clearance():
    block = SliderBlock(length=16, width=10, height=10)
    guide = SliderGuide(block, stroke=30, printer=LOOSE)
    section = guide.faces().filter_by(Axis.X).sort_by(Axis.X)[0]  # the sleeve's end face
    lengths = sorted(round(e.length, 6) for e in section.inner_wires()[0].edges())
    assert lengths == [10 + LOOSE.hole_clearance] * 2 + [10 + LOOSE.hole_clearance] * 2


def test_wall_and_top_plate_holes_in_world_position():
    wall = BoxWall("left", (0, 0, 0), (160, 80, 100), holes=[(40, 50, 6)], printer=LOOSE)
    assert wall.hole_diameters == [pytest.approx(6 + LOOSE.hole_clearance)]
    r = (6 + LOOSE.hole_clearance) / 2
    assert not wall.is_inside((1.5, 40 + r - 0.02, 50))
    assert wall.is_inside((1.5, 40 + r + 0.02, 50))
    top = TopPlate((0, 0, 0), (160, 80, 100), cutouts=[(40, 60, "bushing", 6),
                                                       (100, 30, "hole", 5)], printer=LOOSE)
    bore = (6 + LOOSE.hole_clearance) / 2
    for y in (78.5, 70):  # in the plate and in the tube below it
        assert not top.is_inside((40 + bore - 0.02, y, 60))
        assert top.is_inside((40 + bore + 0.02, y, 60))
    slotted = TopPlate((0, 0, 0), (160, 80, 100), cutouts=[(80, 50, "slot", (30, 6), 90)],
                       printer=LOOSE)
    half = 15 + LOOSE.clearance
    assert not slotted.is_inside((80, 78.5, 50 + half - 0.02))  # turned 90 deg: along z
    assert slotted.is_inside((80, 78.5, 50 + half + 0.02))
    assert slotted.is_inside((80 + 3 + LOOSE.clearance + 0.02, 78.5, 50))
    hole = (5 + 2 * LOOSE.clearance) / 2
    assert not top.is_inside((100, 78.5, 30 + hole - 0.02))
    assert top.is_inside((100, 78.5, 30 + hole + 0.02))
    assert top.bounding_box().max.Y == pytest.approx(80)


def test_measured_wall_matches_the_designed_wall():
    from part_templates.checks import wall_thickness

    cam = EllipseCam(a=12, b=5, thickness=6, axle_flat=0)  # bore 6.2: 1.9 mm to the flanks
    assert cam.wall == pytest.approx(1.9, abs=1e-3)
    assert wall_thickness(cam)["min"] == pytest.approx(cam.wall, abs=0.02)
    assert np.isclose(wall_thickness(BoxWall("floor"))["min"], 3.0)
