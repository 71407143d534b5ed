"""The start's layout (issue 7): split axes stacked so rods do not cross axles, belts from an
axis each driven axis meets, a quick-return turned to fit the box, belts off other axles."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from cadtoy.analysis import analyze_toy
from cadtoy.mechanisms.belt_pulley import DIAMETERS
from cadtoy.mechanisms.ellipse_cam import EllipseCam
from cadtoy.mechanisms.fitting import FitResult
from cadtoy.mechanisms.quick_return import QuickReturn
from cadtoy.spec import load_toy
from cadtoy.synthesis.collision import proxy_aabbs
from cadtoy.synthesis.design import Design
from cadtoy.synthesis.evaluate import THROUGH_TOP, WALL
from cadtoy.synthesis.initialize import (
    AXLE_REACH,
    BELT_END,
    BELT_REACH,
    PLATE_GAP,
    _keeps_belts,
    axes_from,
    belt_room,
    initialize,
    place_belts,
    reparent,
    restack,
    shifted_fit,
)
from cadtoy.synthesis.moves import rebelt

SITE = Path(__file__).resolve().parents[2] / "examples" / "construction-site" / "toy.yaml"


@pytest.fixture(scope="module")
def site():
    toy = load_toy(SITE)
    return toy, analyze_toy(toy, frozenset())


def test_quick_return_twin_makes_the_same_motion():
    q = QuickReturn(follower="slider_z", r=34.2, d=68.4, pivot=np.pi, phase=0.3, guide=26.0,
                    ext=104.5, lat=2.0)
    theta = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    box = (300.0, 120.0, 180.0)
    (twin,) = q.twins(box)
    assert not twin.violations()
    assert np.allclose(twin.handle(theta), q.handle(theta), atol=1e-6)
    assert twin.d + twin.r < q.d + q.r  # the turned one is re-settled smaller
    assert QuickReturn(follower="lever_tip").twins(box) == []


def test_a_fit_is_carried_to_another_mount_by_its_x_offset():
    q = QuickReturn(follower="slider_z", r=34.2, d=68.4, pivot=np.pi, phase=0.3, guide=26.0,
                    ext=104.5, lat=2.0)
    theta = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    box = (300.0, 120.0, 180.0)
    local = q.handle(theta) + [0.0, 0.5, 0.0]  # a target the part misses by 0.5 mm
    fit = FitResult(q, 0.5, 100, "ftol", ())
    moved = shifted_fit(fit, -20.0, local + [-20.0, 0.0, 0.0], theta, box)
    assert moved.part.ox == q.ox - 20.0 and moved.evaluations == 0
    np.testing.assert_allclose(moved.part.handle(theta), q.handle(theta) - [20.0, 0, 0],
                               atol=1e-12)
    assert moved.rms_mm == pytest.approx(0.5)
    assert shifted_fit(fit, 200.0, local, theta, box) is None  # ox beyond its bounds
    rocker = EllipseCam(follower="rocker_z")  # no x offset: fitted afresh
    assert shifted_fit(FitResult(rocker, 0.0, 1, "", ()), 5.0, local, theta, box) is None


def test_every_driven_axis_meets_its_parent(site):
    _, analysis = site
    axes = reparent(axes_from(analysis), site[0].box)
    by_name = {a.name: a for a in axes}
    for a in axes:
        if a.parent is not None:
            p = by_name[a.parent]
            assert min(a.x_hi, p.x_hi) - max(a.x_lo, p.x_lo) >= 2 * BELT_END


def test_no_handle_sits_under_a_higher_axle_of_its_cluster(site):
    _, analysis = site
    axes = restack(reparent(axes_from(analysis), site[0].box), analysis)
    y = {a.name: a.y for a in axes}
    assert sorted(y[a.name] for a in analysis.axes) == sorted(a.y for a in analysis.axes)
    for a in analysis.axes:
        for b in analysis.axes:
            if a.cluster != b.cluster or y[a.name] >= y[b.name]:
                continue
            for h in a.handles:
                x = analysis.handle(h).center[0]
                assert not b.x_lo - AXLE_REACH <= x <= b.x_hi + AXLE_REACH, (h, b.name)


def test_a_stacked_axis_comes_down_until_its_start_part_clears_the_top_plate(site):
    """The pad's axis is stacked 17 mm under the plate; the 15 mm lift's cam fitted there
    pokes 2.5 mm into it, a start the annealer left only in some seeds (issue 5). The boom's
    axis, belted x1/4 from it by 12 and 48 mm pulleys, comes down with it: alone, the pad's
    axis would come too near it for that pair."""
    toy, analysis = site
    init = initialize(toy, np.random.default_rng(0))
    planned = restack(reparent(axes_from(analysis), toy.box), analysis)
    before = {a.name: a.y for a in planned}
    after = {a.name: a.y for a in init.design.axes}
    assert after["axis-2"] < before["axis-2"] - PLATE_GAP
    assert any("axis-2" in w and "lowered" in w for w in init.warnings)
    assert after["axis-4"] - after["axis-2"] == pytest.approx(before["axis-4"] - before["axis-2"])
    assert after["axis-1"] == before["axis-1"]  # not stacked: the paper's half height
    assert not any("no printable pulley" in w for w in init.warnings)  # exact ratios kept
    assert not _keeps_belts(planned, ("axis-2",), 6.0, 0, toy.box)
    assert _keeps_belts(planned, ("axis-2", "axis-4"), 6.0, 0, toy.box)
    plate = toy.box.max[1] - WALL
    a = init.design.axis("axis-2")
    pad = next(q for q in init.design.on_axis("axis-2") if q.drives == "pad")
    kept = [x for x in pad.part.placed_proxies(a.angles(toy.times), toy.box.max[1] - a.y)
            if x.name not in THROUGH_TOP]
    assert kept and proxy_aabbs(kept)[:, :, 1, 1].max() + a.y <= plate


def _clashes(design, belt):
    lo, hi = np.array(belt.part.x_extent()) + belt.s
    out = []
    for p in design.parts:
        if p.name != belt.name and {p.axis, p.to_axis} & {belt.axis, belt.to_axis}:
            plo, phi = np.array(p.part.x_extent()) + p.s
            if not (hi <= plo or phi <= lo):
                out.append(p.name)
    return out


def test_start_is_deterministic_and_belts_clear_other_axles(site):
    toy, _ = site
    one = initialize(toy, np.random.default_rng(0)).design
    two = initialize(toy, np.random.default_rng(0)).design
    assert [(p.name, p.s, p.part) for p in one.parts] == [(p.name, p.s, p.part) for p in two.parts]
    qr = next(p for p in one.parts if p.type == "quick_return")
    assert qr.part.pivot == pytest.approx(0.0, abs=1e-6)  # pivot above: inside the box
    # the right end is crowded (belts 1 and 3 and a cam share 28 mm of axis-2): belt 1 alone
    # has room once axis-2 is lengthened beside its cam
    assert not _clashes(one, one.part("belt_pulley-2"))
    alone = Design(one.axes, tuple(p for p in one.parts if p.name != "belt_pulley-3"))
    placed = place_belts(alone)
    belt = placed.part("belt_pulley-1")
    assert not _clashes(placed, belt)
    a2 = placed.axis("axis-2")
    assert a2.x_lo <= belt.s - BELT_END and a2.x_lo >= one.axis("axis-2").x_lo - BELT_REACH


def test_an_axis_move_never_changes_a_belts_ratio(site):
    """Moving a belt's axes so close that no printable pair gives the ratio is refused (the
    driven axis would turn at another speed than its motion needs: issue 7's construction-site
    ended with a 1/3 belt on a 1/4 axis)."""
    toy, _ = site
    design = initialize(toy, np.random.default_rng(0)).design
    belt = next(p for p in design.parts if p.to_axis is not None and abs(p.part.ratio) != 1)
    src, dst = design.axis(belt.axis), design.axis(belt.to_axis)
    # put the driven axis just beyond the smallest pulleys' reach of its source
    close = src.position + (dst.position - src.position) / np.linalg.norm(
        dst.position - src.position) * (min(DIAMETERS) + 1.5)
    moved = design.with_axis(dataclasses.replace(dst, y=float(close[0]), z=float(close[1])))
    assert rebelt(moved, dst.name, belt_room(toy.box)) is None
    kept = rebelt(design, dst.name, belt_room(toy.box))
    assert kept is not None and kept.part(belt.name).part.ratio == belt.part.ratio
