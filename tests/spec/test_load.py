"""Valid specs: every motion and shape form, joint composition, defaults."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from cadtoy.spec import load_toy
from cadtoy.spec.model import Printer
from tests.conftest import EXAMPLES


def test_waving_flag_example_loads():
    toy = load_toy(EXAMPLES / "waving-flag" / "toy.yaml")
    assert [c.name for c in toy.components] == ["arm", "flag", "pad"]
    assert toy.frames == 40 and toy.options.seed == 1
    arm = toy.component("arm")
    assert arm.joint.limits == pytest.approx(np.radians([-5, 35]))
    # the flag is fixed to the arm: it moves exactly with it
    flag = toy.component("flag")
    np.testing.assert_allclose(flag.motion.R, arm.motion.R)
    # the pad rises as its CSV says
    pad = toy.component("pad")
    assert pad.motion.t[1, 1] == pytest.approx(0.049247)
    assert toy.printer.clearance == 0.3 and toy.printer.min_wall == Printer().min_wall


def test_hinge_keyframes_compose_into_world(base_spec, write_spec):
    toy = load_toy(write_spec(base_spec))
    arm = toy.component("arm")
    # linear keyframes 0 -> 30 deg at t = 0.5, back to 0 at t = 1
    np.testing.assert_allclose(np.degrees(arm.joint_values), [0, 7.5, 15, 22.5, 30, 22.5, 15,
                                                              7.5], atol=1e-9)
    # a point on the hinge axis stays; the arm tip turns about z through the origin
    tip = np.array([70.0, 55, 40])
    moved = arm.motion.apply(tip[None])[4, 0]
    a = np.radians(30)
    expected = np.array([30 + 40 * np.cos(a), 55 + 40 * np.sin(a), 40])
    np.testing.assert_allclose(moved, expected, atol=1e-9)
    # the child sphere moves with its parent
    np.testing.assert_allclose(toy.component("flag").motion.t, arm.motion.t)


def test_cubic_keyframes_are_periodic_and_pass_through_points(base_spec, write_spec):
    base_spec["frames"] = 20
    base_spec["components"][0]["joint"]["limits"] = [-30, 40]  # the spline overshoots -5
    base_spec["components"][0]["motion"] = {"keyframes": {"points": [[0, 0], [0.25, 20],
                                                                     [0.6, -5]]}}
    base_spec["components"][2]["motion"] = {"joint": [0] * 20}
    base_spec["components"][2]["joint"] = {"type": "slider", "origin": [85, 52, 40],
                                           "axis": [0, 2, 0]}
    toy = load_toy(write_spec(base_spec))
    v = np.degrees(toy.component("arm").joint_values)
    assert v[0] == pytest.approx(0) and v[5] == pytest.approx(20) and v[12] == pytest.approx(-5)
    assert np.allclose(toy.component("pad").joint.axis, [0, 1, 0])


def test_world_frames_are_projected_onto_a_hinge(base_spec, write_spec):
    # the arm's motion as world frames: rotation by 10 deg steps about the hinge axis
    ang = np.radians(np.arange(8) * 3.0)
    origin = np.array([30.0, 55, 40])
    rows = []
    for a in ang:
        R = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
        t = origin - R @ origin
        rows.append([*t, np.cos(a / 2), 0, 0, np.sin(a / 2)])
    base_spec["components"][0]["motion"] = {"frames": [[float(x) for x in r] for r in rows]}
    toy = load_toy(write_spec(base_spec))
    np.testing.assert_allclose(toy.component("arm").joint_values, ang, atol=1e-9)
    assert toy.warnings == ()


def test_frames_off_the_joint_warn(base_spec, write_spec):
    rows = [[0, 0, 0, 1, 0, 0, 0]] + [[0, 3.0 * i, 0, 1, 0, 0, 0] for i in range(1, 8)]
    base_spec["components"][0]["motion"] = {"frames": rows}  # a hinge cannot translate
    toy = load_toy(write_spec(base_spec))
    assert len(toy.warnings) == 1 and "components[0].motion.frames" in toy.warnings[0]


def test_csv_with_header_and_mesh_file(base_spec, write_spec, tmp_path):
    rows = "tx,ty,tz,qw,qx,qy,qz\n" + "\n".join(f"0,{i},0,1,0,0,0" for i in range(8)) + "\n"
    (tmp_path / "pad.csv").write_text(rows)
    trimesh.creation.box(extents=[10, 4, 10]).apply_translation([85, 52, 40]).export(
        tmp_path / "pad.stl")
    base_spec["components"][2]["motion"] = {"frames": "pad.csv"}
    base_spec["components"][2]["shape"] = {"mesh": "pad.stl"}
    toy = load_toy(write_spec(base_spec))
    pad = toy.component("pad")
    assert pad.motion.t[7, 1] == 7 and pad.shape.kind == "mesh"
    np.testing.assert_allclose(pad.shape.bounds, [[80, 50, 35], [90, 54, 45]])


def test_default_handle_region_is_the_oriented_bounding_box(base_spec, write_spec):
    toy = load_toy(write_spec(base_spec))
    region = toy.handles[0].region
    assert sorted(np.round(2 * region.half, 6)) == [4, 4, 40]
    assert region.contains([69, 56, 41]) and not region.contains([75, 55, 40])


def test_options_and_printer_defaults(base_spec, write_spec):
    base_spec["options"] = {"parts": ["gear", "snail_cam"], "decompose": ["flag"]}
    toy = load_toy(write_spec(base_spec))
    assert toy.options.parts == ("gear", "snail_cam") and toy.options.iterations == 3000
    assert toy.options.decompose == ("flag",)
    assert toy.printer.bed == (220, 220, 250)
