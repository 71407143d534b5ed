"""Every part fits the bed: footprints turned about z, panels cut into dovetailed pieces, long
axles laid diagonally or coupled, and the plates of toy.3mf / plates/plate-<k>.3mf."""

from __future__ import annotations

import re
import shutil
import subprocess
import zipfile

import numpy as np
import pytest

from part_templates.axles import AxleCoupling
from part_templates.box import BoxWall, Cut, TopPlate, split_panel
from part_templates.export import (
    export_plates,
    footprint_fit,
    lay_flat,
    mesh_of,
    pack_plates,
    write_3mf,
)
from part_templates.printer import Printer

BED = (220.0, 220.0, 250.0)


def rect(w, h):
    return np.array([[-w / 2, -h / 2], [w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2]])


def test_footprint_fit_turns_a_long_axle_diagonally_only_when_it_must():
    assert footprint_fit(rect(200, 100), 3, BED) == {
        "fits": True, "angle": 0.0, "size": [200.0, 100.0], "turned": False}
    assert footprint_fit(rect(100, 210), 3, (220, 150, 250))["angle"] == 90.0
    axle = footprint_fit(rect(246.3, 6), 5.5, BED)  # the crocodile's main axle
    assert axle["fits"] and axle["turned"] and max(axle["size"]) <= 220
    assert not footprint_fit(rect(306.3, 6), 5.5, BED)["fits"]  # (306 + 6) / sqrt 2 > 220
    assert not footprint_fit(rect(160, 240), 3, BED)["fits"]
    assert not footprint_fit(rect(10, 10), 251, BED)["fits"]


def _corners(plate, items):
    out = {}
    for p in plate:
        a = np.radians(p["angle"])
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        q = items[p["name"]] @ R.T + [p["x"], p["y"]]
        out[p["name"]] = q
    return out


def test_plates_hold_every_part_once_on_the_bed_apart():
    items = {"axle": rect(246.3, 6), "floor-1": rect(124, 160), "floor-2": rect(124, 160),
             "back-1": rect(121, 84), "back-2": rect(121, 84)}
    items.update({f"small-{i}": rect(20 + 3 * i, 15 + 2 * i) for i in range(12)})
    plates = pack_plates(items, BED, gap=6.0)
    names = [p["name"] for plate in plates for p in plate]
    assert sorted(names) == sorted(items)
    assert [p["name"] for p in plates[0]] == ["axle"]  # a turned part keeps to itself
    for plate in plates:
        placed = _corners(plate, items)
        boxes = {n: (q.min(0), q.max(0)) for n, q in placed.items()}
        for n, (lo, hi) in boxes.items():
            assert np.all(lo >= -1e-6) and np.all(hi <= 220 + 1e-6), n
            if n != "axle":
                assert np.all(lo >= 6 - 1e-6) and np.all(hi <= 214 + 1e-6), n
        for a in boxes:
            for b in boxes:
                if a < b:
                    (la, ha), (lb, hb) = boxes[a], boxes[b]
                    apart = np.max(np.maximum(lb - ha, la - hb))
                    assert apart >= 6 - 1e-6, (a, b)
    assert len(plates) <= 5


def test_a_part_too_wide_for_the_edges_goes_alone_and_leaves_no_empty_plate():
    wide = rect(215, 100)  # 215 mm: no room for 6 mm edges
    assert [[p["name"] for p in plate] for plate in pack_plates({"wide": wide}, BED)] == [["wide"]]
    plates = pack_plates({"wide": wide, "small": rect(30, 20)}, BED, gap=6.0)
    assert sorted([p["name"] for p in plate] for plate in plates) == [["small"], ["wide"]]


def test_split_panel_keeps_the_holes_and_leaves_a_clearance_at_the_joint():
    printer = Printer()
    plate = TopPlate((0, 0, 0), (240, 90, 160), 3, [(60, 80, "bushing", 6),
                                                    (180, 40, "slot", (30, 8))])
    pieces = split_panel(plate, [Cut(0, 116.0, (40.0, 120.0))], 1, printer)
    assert len(pieces) == 2 and all(p.is_valid and len(p.solids()) == 1 for p in pieces)
    assert (pieces[0] & pieces[1]).volume == pytest.approx(0, abs=1e-6)
    lost = plate.volume - sum(p.volume for p in pieces)
    # the joint line (160 mm + the dovetails' flanks) x 3 mm x clearance / 2
    assert 0 < lost < 3 * (160 + 4 * 2 * 8.3) * printer.clearance / 2 * 1.05
    for p in pieces:
        size = lay_flat(p).bounding_box().size
        assert footprint_fit(np.array([[0, 0], [size.X, size.Y]]), size.Z, BED)["fits"]
    # the bushing's bore and the slot are where they were, in their pieces
    from build123d import Cylinder, Pos, Rot

    bore = Pos(60, 88.5, 80) * Rot(90, 0, 0) * Cylinder(3.05, 4)
    assert (pieces[0] & bore).volume == pytest.approx(0, abs=1e-3)
    assert (plate & bore).volume == pytest.approx(0, abs=1e-3)
    slot_centre = Pos(180, 88.5, 40) * Rot(90, 0, 0) * Cylinder(3.5, 4)
    assert (pieces[1] & slot_centre).volume == pytest.approx(0, abs=1e-3)


def test_cuts_are_placed_away_from_holes():
    from cadtoy.cad.kernel import mesh
    from cadtoy.cad.layout import plan_cuts

    printer = Printer()
    # a hole where the even cut would go (x = 116) and a slot across the plate's middle
    plate = TopPlate((0, 0, 0), (240, 90, 160), 3, [(116, 80, "hole", 20),
                                                    (90, 30, "slot", (20, 8))])
    V, F = mesh(plate, 0.05)
    (cut,) = plan_cuts(V, F, 1, BED, printer)
    m = printer.min_wall + 1.0
    assert cut.axis == 0 and abs(cut.at - 116) >= 10.3 + m  # the line misses the hole
    assert abs(cut.at - 90) >= 10.3 + m  # and the slot's end
    assert len(cut.tabs) == 2  # the dovetails miss the hole and the slot
    for t in cut.tabs:
        if cut.at - m < 116 + 10.3 and 116 - 10.3 < cut.at + 8 + m:
            assert abs(t - 80) >= 10.3 + 7 + m
        if cut.at - m < 100.3 and 79.7 < cut.at + 8 + m:
            assert abs(t - 30) >= 4.3 + 7 + m
    pieces = split_panel(plate, [cut], 1, printer)
    assert len(pieces) == 2
    floor = BoxWall("floor", (0, 0, 0), (430, 90, 160), 3)
    V, F = mesh(floor, 0.05)
    cuts = plan_cuts(V, F, 1, BED, printer)
    assert len(cuts) == 2 and all(len(c.tabs) == 2 for c in cuts)
    edges = [0.0] + [c.at for c in cuts] + [430.0]
    assert all(b - a + 8 <= 220 - 14 for a, b in zip(edges, edges[1:], strict=False))


def test_a_coupling_keys_both_axle_ends():
    printer = Printer()
    c = AxleCoupling(6.0, 0.5, 20.0, printer=printer)
    assert c.wall >= printer.min_wall and c.bore_diameter == pytest.approx(6.2)
    box = c.bounding_box()
    assert box.size.Z == pytest.approx(20) and box.size.X == pytest.approx(6.2 + 4 * 1.2)
    flat = lay_flat(c).bounding_box().size
    assert flat.Z == pytest.approx(20)  # it stands on an end
    with pytest.raises(ValueError, match="length"):
        AxleCoupling(6.0, 0.5, 8.0)


def _model(path):
    with zipfile.ZipFile(path) as archive:
        text = archive.read("3D/3dmodel.model").decode()
        config = archive.read("Metadata/Slic3r_PE.config").decode()
    names = dict(re.findall(r'<object id="(\d+)" name="([^"]*)"', text))
    items = [(names[i], np.array(t.split(), float).reshape(4, 3))
             for i, t in re.findall(r'<item objectid="(\d+)" transform="([^"]+)"', text)]
    return items, config


def _small_build():
    from build123d import Box

    from part_templates.ellipse_cam import EllipseCam

    floor = BoxWall("floor", (0, 0, 0), (240, 60, 120), 3)
    pieces = split_panel(floor, [Cut(0, 116.0, (30.0, 90.0))], 1, Printer())
    parts = {"floor-1": pieces[0], "floor-2": pieces[1], "cam": EllipseCam(samples=64),
             "block": Box(150, 150, 10)}
    return {n: mesh_of(lay_flat(p), 0.05) for n, p in parts.items()}


def test_toy_3mf_puts_plate_k_k_beds_along_x_and_each_plate_file_is_one_bed(tmp_path):
    meshes = _small_build()
    layout = export_plates(meshes, tmp_path, Printer(), gap=6.0)
    assert layout["fits_bed"] and layout["parts"] == 4 and not layout["left_out"]
    assert sorted(n for p in layout["plates"] for n in p["parts"]) == sorted(meshes)
    items, config = _model(tmp_path / "toy.3mf")
    assert "bed_shape = 0x0,220x0,220x220,0x220" in config
    plate_of = {n: p["plate"] for p in layout["plates"] for n in p["parts"]}
    for name, T in items:
        V = meshes[name][0] @ T[:3] + T[3]
        k = plate_of[name] - 1
        assert V[:, 0].min() >= k * 226 - 1e-3 and V[:, 0].max() <= k * 226 + 220 + 1e-3
        assert V[:, 1].min() >= -1e-3 and V[:, 1].max() <= 220 + 1e-3
        assert V[:, 2].min() == pytest.approx(0, abs=1e-6)
    for p in layout["plates"]:
        items, _ = _model(tmp_path / p["file"])
        assert sorted(n for n, _ in items) == sorted(p["parts"])
        for name, T in items:
            V = meshes[name][0] @ T[:3] + T[3]
            assert V[:, :2].min() >= -1e-3 and V[:, :2].max() <= 220 + 1e-3


def test_write_3mf_is_reproducible(tmp_path):
    V = np.array([[0, 0, 0], [10, 0, 0], [0, 10, 0], [0, 0, 10]], float)
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    a = write_3mf(tmp_path / "a.3mf", [("t", V, F, (30.0, 50.0, 60.0))], Printer())
    b = write_3mf(tmp_path / "b.3mf", [("t", V, F, (30.0, 50.0, 60.0))], Printer())
    assert a.read_bytes() == b.read_bytes()


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("prusa-slicer") is None, reason="PrusaSlicer not installed")
def test_prusaslicer_slices_a_plate(tmp_path):
    layout = export_plates(_small_build(), tmp_path, Printer(), gap=6.0)
    plate = next(p for p in layout["plates"] if "floor-1" in p["parts"])
    gcode = tmp_path / "plate.gcode"
    run = subprocess.run(["prusa-slicer", "--dont-arrange", "--export-gcode", "--output",
                          str(gcode), str(tmp_path / plate["file"])], capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert gcode.stat().st_size > 10_000
