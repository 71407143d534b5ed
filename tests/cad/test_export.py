"""Exports and checks: a STEP of named coloured solids that re-imports with every label and
colour, watertight STLs lying flat, a 3MF on the bed, and the check dictionaries."""

from __future__ import annotations

import zipfile
from xml.etree import ElementTree

import numpy as np
import pytest
import trimesh
from build123d import Box, Color, Pos, import_step

from part_templates.axles import Axle, Collar
from part_templates.box import BoxWall
from part_templates.checks import (
    check_fits_bed,
    check_valid,
    check_walls,
    check_watertight,
    interference,
)
from part_templates.ellipse_cam import EllipseCam
from part_templates.export import export_3mf, export_step, export_stls, lay_flat
from part_templates.followers import GuideBushing, RockerLever
from part_templates.printer import Printer


@pytest.fixture(scope="module")
def parts():
    collar = Collar()
    return [("cam-1", "red", EllipseCam(offset=5, samples=96)),
            ("rocker-1", (0.2, 0.4, 0.8), RockerLever()),
            ("bushing-1", Color("green"), GuideBushing()),
            ("collar-1", "orange", Pos(0, 0, 10) * collar),
            ("collar-2", "purple", Pos(0, 0, 20) * collar)]  # shares collar's geometry


@pytest.mark.slow
def test_step_reimports_every_label_and_colour_and_is_reproducible(parts, tmp_path):
    path = export_step(parts, tmp_path / "toy.step")
    (tmp_path / "again").mkdir()
    again = export_step(parts, tmp_path / "again" / "toy.step")
    assert path.read_bytes() == again.read_bytes()
    found = {child.label: child for child in import_step(path).children}
    assert sorted(found) == sorted(name for name, _, _ in parts)
    for name, colour, shape in parts:
        expected = Color(colour) if isinstance(colour, str) else Color(*colour) if isinstance(
            colour, tuple) else colour
        assert tuple(found[name].color) == pytest.approx(tuple(expected), abs=1e-6)
        assert found[name].volume == pytest.approx(shape.volume, rel=1e-6)
        assert found[name].center().Z == pytest.approx(shape.center().Z, abs=1e-6)


def test_repeated_names_are_refused(parts, tmp_path):
    with pytest.raises(ValueError, match="give every part its own name"):
        export_step([parts[0], parts[0]], tmp_path / "x.step")


def test_stls_are_watertight_and_lie_flat(parts, tmp_path):
    stls = export_stls([(name, shape) for name, _, shape in parts[:3]], tmp_path / "stl")
    assert check_watertight(stls) == {name: True for name in stls}
    heights = {name: float(np.ptp(trimesh.load_mesh(p).vertices[:, 2])) for name, p in
               stls.items()}
    assert heights == pytest.approx({"cam-1": 6.0, "rocker-1": 5.0, "bushing-1": 14.0},
                                    abs=1e-3)
    for path in stls.values():
        assert trimesh.load_mesh(path).bounds[0, 2] == pytest.approx(0, abs=1e-6)


def test_lay_flat_picks_a_face_that_supports_the_part():
    bushing = lay_flat(GuideBushing(length=12, flange_thickness=2))
    box = bushing.bounding_box()
    assert box.min.Z == pytest.approx(0) and box.size.Z == pytest.approx(14)
    # the flange (wider than the tube) is on the bed
    assert (bushing & (Pos(0, 0, 0.5) * Box(30, 30, 1))).volume > np.pi * 8**2 * 0.9 - 40


def test_3mf_holds_every_part_on_the_bed(parts, tmp_path):
    pieces = [(name, shape) for name, _, shape in parts]
    report = export_3mf(pieces, tmp_path / "toy.3mf")
    assert report["parts"] == len(pieces) and report["fits_bed"]
    with zipfile.ZipFile(tmp_path / "toy.3mf") as archive:
        model = ElementTree.fromstring(archive.read("3D/3dmodel.model"))
    ns = {"m": model.tag[1:].split("}")[0]}
    names = [o.get("name") for o in model.iterfind(".//m:object", ns)
             if o.find("m:mesh", ns) is not None]
    built = {i.get("objectid") for i in model.iterfind(".//m:build/m:item", ns)}
    assert len(built) == len(pieces)
    assert sorted(names) == sorted(name for name, _ in pieces)
    z = [float(v.get("z")) for v in model.iterfind(".//m:vertex", ns)]
    assert min(z) == pytest.approx(0, abs=1e-4)


def test_check_dictionaries():
    big_floor = BoxWall("floor", box_size=(240, 80, 160))
    small_floor = BoxWall("floor", box_size=(200, 80, 160))
    thin = Axle(diameter=1.0, length=10, flat=0)
    cam = EllipseCam(samples=96)
    assert check_valid([("cam", cam), ("thin", thin)]) == {"cam": True, "thin": True}
    fits = check_fits_bed([("big", big_floor), ("small", small_floor)], Printer())
    assert fits["big"]["fits"] is False and fits["small"]["fits"] is True
    assert sorted(fits["small"]["size"]) == pytest.approx([3, 160, 200])
    walls = check_walls([("cam", cam), ("thin", thin)])
    assert walls["cam"]["ok"] and walls["cam"]["min"] == pytest.approx(6.0)
    assert walls["cam"]["designed"] == pytest.approx(cam.wall)
    assert not walls["thin"]["ok"] and walls["thin"]["min"] == pytest.approx(1.0, abs=0.01)


def test_interference_reports_overlap_volumes_at_a_pose():
    a, b = Box(10, 10, 10), Pos(5, 0, 0) * Box(10, 10, 10)
    result = interference([("a", a), ("b", b), ("far", Pos(50, 0, 0) * Box(1, 1, 1))])
    assert result["pairs"] == {"a|b": pytest.approx(500, rel=1e-6)}
    assert result["checked"] == 1
    apart = interference([("a", a), ("b", b)], poses={"b": Pos(6, 0, 0)})
    assert apart["pairs"] == {} and apart["total"] == 0
