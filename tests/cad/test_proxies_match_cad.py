"""The mechanisms' collision proxies cover what the CAD builds (issue 7), and feature spheres
export closed, measurable meshes."""

import dataclasses

import numpy as np
import pytest

from cadtoy.mechanisms.base import LINK
from cadtoy.mechanisms.crank_slider import CrankSlider
from cadtoy.mechanisms.quick_return import QuickReturn

THETA = np.linspace(0, 2 * np.pi, 36, endpoint=False)


def _names(part):
    return {p.name for p in part.proxies(THETA)}


def test_quick_return_proxies_hold_the_sleeve_posts_and_lever_below_the_pivot():
    # the construction site's barrow: the slider below the pivot, the pivot below the axis
    qr = QuickReturn(follower="slider_z", r=8.44, d=22.99, pivot=-np.pi, phase=-np.pi,
                     guide=-30.77, ext=116.4, lat=2.1)
    names = _names(qr)
    assert {"crank", "lever", "guide", "slider", "pivot_post"} <= names
    boxes = {p.name: p.aabb() for p in qr.proxies(THETA)}
    P_y = -qr.d
    # the printed lever reaches past the slider's slot, below the pivot
    assert boxes["lever"][:, 0, 1].min() < P_y + qr.guide / np.cos(qr.swing)
    # the sleeve is the CAD's (block 10 + clearance + walls), not a bar
    sleeve = boxes["guide"]
    assert sleeve[0, 1, 1] - (P_y + qr.guide) >= LINK.sleeve
    # the pivot post stands beyond the slider along x (it would cross the sleeve below it)
    assert qr.post_beyond_guide()
    assert boxes["pivot_post"][0, 0, 0] + LINK.pad > sleeve[0, 1, 0] - LINK.pad  # pads only
    # posts reach down past everything else of the part
    low = min(b[:, 0, 1].min() for n, b in boxes.items() if n != "pivot_post")
    assert boxes["pivot_post"][0, 0, 1] <= low + 1e-9


def test_quick_return_lever_span_matches_the_cad_lever():
    pytest.importorskip("build123d")
    from cadtoy.cad.linkages import _lever_by_hand
    from part_templates.printer import Printer

    qr = QuickReturn(follower="slider_z", r=8.44, d=22.99, pivot=-np.pi, guide=-30.77)
    lever = _lever_by_hand(qr.d, qr.r, qr.guide, qr.swing, Printer())
    box = lever.bounding_box()
    lo, hi = qr.lever_span()
    assert box.min.X == pytest.approx(lo, abs=0.05)
    assert box.max.X == pytest.approx(hi, abs=0.05)


def test_quick_return_sleeve_must_stay_under_its_handle():
    qr = QuickReturn(follower="slider_z", r=8.0, d=16.0, pivot=0.0, phase=np.pi,
                     guide=-26.0, ext=2.0, lat=0.0)
    assert any("sleeve" in v for v in qr.violations())  # the handle is level with the slider
    raised = dataclasses.replace(qr, ext=-20.0)  # a = -y here: the handle 20 mm above it
    assert not [v for v in raised.violations() if "sleeve" in v]


def test_crank_slider_proxies_place_the_sleeve_where_the_cad_does():
    cs = CrankSlider(follower="slider", r=10.0, l=50.0, e=0.0, guide=0.0, ext=30.0)
    boxes = {p.name: p.aabb() for p in cs.proxies(THETA)}
    assert {"crank", "rod", "guide", "slider", "link"} <= set(boxes)
    x_lo, x_hi = boxes["guide"][0, :, 0]
    # beyond the rod (and clear of the second web, whose reach it enters)
    assert x_lo >= LINK.x_rod + LINK.rod / 2 - LINK.pad - 1e-9
    assert x_hi - x_lo >= 2 * LINK.sleeve


def test_pin_crank_proxies_are_the_disc_and_its_pin():
    cs = CrankSlider(follower="pin", r=12.0, ox=20.0)
    assert _names(cs) == {"crank", "pin"}


def test_feature_spheres_export_closed_and_measure_their_walls(tmp_path):
    pytest.importorskip("build123d")
    import trimesh

    from cadtoy.cad import kernel
    from cadtoy.cad.checks import wall_measure
    from cadtoy.cad.features import closed_sphere
    from part_templates.export import export_stls

    ball = closed_sphere(8.0)
    assert ball.is_valid and ball.volume == pytest.approx(4 / 3 * np.pi * 8.0**3, rel=0.02)
    path = export_stls([("ball", ball)], tmp_path)["ball"]
    assert trimesh.load_mesh(path).is_watertight
    assert wall_measure(*kernel.mesh(ball, 0.05))["p01"] > 5.0
